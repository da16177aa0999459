#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The cell-size sweep of issue 3 (doc/results.md, "Cell size"): on courtyard, the IoU of the
# local prior (per-class and per-cell normalisation, and the ground-truth-histogram oracle)
# against the lattice cell edge as a percentage of the largest extent of the scene, with the
# priors that have no cells (none, gravity, global) as horizontal lines. Writes
# doc/experiments/cell_size_sweep.csv (means), cell_size_sweep_runs.csv (every run) and
# doc/cell_size_sweep.png (PRESET=street etc.: the same sweep as an extra check, written to
# doc/experiments/cell_size_sweep_<preset>.csv/.png). Rerunnable: finished steps are skipped (FORCE=1 redoes them).

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"       # scenes and runs (large, not committed)
PRESET="${PRESET:-courtyard}"
SEEDS="${SEEDS:-1 2 3}"
FACES="${FACES:-200000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
THREADS="${THREADS:-2}"
PERCENTS="${PERCENTS:-2.5 5 10 15 20 30 40 60 80 100}"
SWEPT=(
  "local|--prior local --normalization per-class"
  "local_per_cell|--prior local --normalization per-cell"
  "oracle|--prior local --normalization per-class --histograms-from gt"
)
FLAT=(
  "none|--prior none"
  "gravity|--prior gravity"
  "global|--prior global"
)
# -----------------------------------------------------------------------------------------

source "${REPO}/doc/experiments/common.sh"

start=$(date +%s)
for seed in ${SEEDS}; do
  scene="${OUT_DIR}/scenes/${PRESET}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
  sml_synth "${PRESET}" "${seed}" "${scene}" "${FACES}" "${VIEWS}" "${WIDTH}" "${HEIGHT}"
  for entry in "${FLAT[@]}"; do
    name="${entry%%|*}"
    read -r -a args <<< "${entry#*|}"
    sml_run cells "${PRESET}" "${seed}" "${scene}" "${OUT_DIR}/cells/${PRESET}_s${seed}/${name}" "${name}" 0 "${args[@]}"
  done
  for pct in ${PERCENTS}; do
    fraction=$(awk -v p="${pct}" 'BEGIN { printf "%.4f", p / 100 }')
    for entry in "${SWEPT[@]}"; do
      name="${entry%%|*}"
      read -r -a args <<< "${entry#*|}"
      sml_run cells "${PRESET}" "${seed}" "${scene}" "${OUT_DIR}/cells/${PRESET}_s${seed}/${name}_${pct}" "${name}" 0 \
        "${args[@]}" --cell-fraction "${fraction}"
    done
  done
  echo "[cells] ${PRESET} seed ${seed} done ($(( $(date +%s) - start )) s)"
done

# courtyard is the sweep of issue 3 (doc/cell_size_sweep.png); other presets are extra checks
if [[ "${PRESET}" == courtyard ]]; then
  csv="${REPO}/doc/experiments/cell_size_sweep.csv" png="${REPO}/doc/cell_size_sweep.png"
else
  csv="${REPO}/doc/experiments/cell_size_sweep_${PRESET}.csv" png="${REPO}/doc/experiments/cell_size_sweep_${PRESET}.png"
fi
/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" cells --runs "${OUT_DIR}/cells" --preset "${PRESET}" \
  --csv "${csv}" --png "${png}" --results "${REPO}/doc/results.md" --scene-note "${FACES} faces, ${VIEWS} views of ${WIDTH}x${HEIGHT}"
