#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The stage times of issue 3 (doc/results.md, "Stage times"): `sml label` with the defaults
# and with --method argmax on a 1M-face street scene with 10 views of 1600x1200, each twice
# (the machine is shared, times are noisy). Seconds come from report.json. Writes
# doc/experiments/stage_times.csv. Times are remeasured on every call (the runs are redone).

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"       # scene and runs (large, not committed)
PRESET="${PRESET:-street}"
SEED="${SEED:-1}"
FACES="${FACES:-1000000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-1600}"
HEIGHT="${HEIGHT:-1200}"
THREADS="${THREADS:-2}"
REPEATS="${REPEATS:-1 2}"
# -----------------------------------------------------------------------------------------

source "${REPO}/doc/experiments/common.sh"

scene="${OUT_DIR}/scenes/${PRESET}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${SEED}"
sml_synth "${PRESET}" "${SEED}" "${scene}" "${FACES}" "${VIEWS}" "${WIDTH}" "${HEIGHT}"
rm -rf "${OUT_DIR}/times"
for rep in ${REPEATS}; do
  sml_run times "${PRESET}" "${SEED}" "${scene}" "${OUT_DIR}/times/defaults_run${rep}" "mrf-defaults" 0
  sml_run times "${PRESET}" "${SEED}" "${scene}" "${OUT_DIR}/times/argmax_run${rep}" "argmax" 0 --method argmax
done

/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" times --runs "${OUT_DIR}/times" \
  --csv "${REPO}/doc/experiments/stage_times.csv" --results "${REPO}/doc/results.md" \
  --scene-note "${PRESET} seed ${SEED}, ${FACES} faces, ${VIEWS} views of ${WIDTH}x${HEIGHT}: sml synth --preset ${PRESET} --seed ${SEED} --faces ${FACES} --views ${VIEWS} --width ${WIDTH} --height ${HEIGHT}"
