#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs diagnose_local_prior.py on every scene of the ablation (run_ablation.sh first) and keeps
# its reports in doc/experiments/diagnosis/<preset>_s<seed>.txt (doc/results.md, "Diagnosis").

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"
PRESETS="${PRESETS:-street fountain courtyard failure}"
SEEDS="${SEEDS:-1 2 3}"
FACES="${FACES:-200000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
CELL_FRACTION="${CELL_FRACTION:-0.15}"   # the cell fraction the ablation's local runs used
# -----------------------------------------------------------------------------------------
set -euo pipefail
mkdir -p "${REPO}/doc/experiments/diagnosis"
for preset in ${PRESETS}; do
  for seed in ${SEEDS}; do
    scene="${OUT_DIR}/scenes/${preset}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
    /usr/bin/python3 "${REPO}/doc/experiments/diagnose_local_prior.py" --sml "${BUILD_DIR}/demo/sml" \
      --scene "${scene}" --runs "${OUT_DIR}/ablation/${preset}_s${seed}" --cell-fraction "${CELL_FRACTION}" \
      --json "${REPO}/doc/experiments/diagnosis/${preset}_s${seed}.json" > "${REPO}/doc/experiments/diagnosis/${preset}_s${seed}.txt"
    echo "[diagnosis] ${preset} seed ${seed}"
  done
done
/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" diagnosis --runs "${REPO}/doc/experiments/diagnosis" \
  --csv "${REPO}/doc/experiments/diagnosis.csv" --results "${REPO}/doc/results.md"
