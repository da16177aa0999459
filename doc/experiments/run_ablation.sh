#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The ablation of issue 3 (doc/results.md, "Ablation"): every synthesizer preset, three seeds,
# each scene synthesized once and labeled with argmax, the coarse labeling alone, the MRF with
# every prior, and the ground-truth-histogram oracle; each labeling evaluated; then
# summarize.py writes doc/experiments/ablation.csv and the tables of doc/results.md.
# Rerunnable: finished steps are skipped (FORCE=1 redoes them). Usage:
#   doc/experiments/run_ablation.sh            (from the repository root, or anywhere)

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"       # scenes and runs (large, not committed)
PRESETS="${PRESETS:-street fountain courtyard failure}"
SEEDS="${SEEDS:-1 2 3}"
FACES="${FACES:-200000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
THREADS="${THREADS:-2}"
# name | sml label options (mu1..mu3 are each prior's defaults, the paper's tuning)
METHODS=(
  "argmax|--method argmax"
  "coarse|--prior none --mu1 0 --mu2 0 --mu3 1"
  "none|--prior none"
  "local|--prior local --normalization per-class"
  "local_per_cell|--prior local --normalization per-cell"
  "gravity|--prior gravity"
  "global|--prior global"
  "oracle|--prior local --normalization per-class --histograms-from gt"
  "oracle_per_cell|--prior local --normalization per-cell --histograms-from gt"
  # diagnosis of the gravity baseline: its pairwise weights without its prior, its prior with the
  # pairwise weights of none and local (mu2 0.2, mu3 1.0), and per-cell local with gravity's weights
  "none_mu2_1|--prior none --mu2 1.0 --mu3 1.0"
  "gravity_mu2_02|--prior gravity --mu2 0.2 --mu3 1.0"
  "local_per_cell_mu2_1|--prior local --normalization per-cell --mu2 1.0 --mu3 1.0"
)
# -----------------------------------------------------------------------------------------

source "${REPO}/doc/experiments/common.sh"

start=$(date +%s)
for preset in ${PRESETS}; do
  for seed in ${SEEDS}; do
    scene="${OUT_DIR}/scenes/${preset}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
    sml_synth "${preset}" "${seed}" "${scene}" "${FACES}" "${VIEWS}" "${WIDTH}" "${HEIGHT}"
    for entry in "${METHODS[@]}"; do
      name="${entry%%|*}"
      read -r -a args <<< "${entry#*|}"
      sml_run ablation "${preset}" "${seed}" "${scene}" "${OUT_DIR}/ablation/${preset}_s${seed}/${name}" "${name}" 1 \
        "${args[@]}"
    done
    echo "[ablation] ${preset} seed ${seed} done ($(( $(date +%s) - start )) s)"
  done
done

/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" ablation --runs "${OUT_DIR}/ablation" \
  --csv "${REPO}/doc/experiments/ablation.csv" --results "${REPO}/doc/results.md" \
  --scene-note "${FACES} faces, ${VIEWS} views of ${WIDTH}x${HEIGHT}, seeds ${SEEDS}"
