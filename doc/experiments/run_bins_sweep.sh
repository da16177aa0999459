#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The bins check of issue 3 (doc/results.md, "Histogram bins"): the IoU of the local prior on
# street and fountain for several azimuth x inclination bin counts. 1x1 removes the
# orientation: per-class it only tells whether the class occurs in the cell, per-cell it is the
# local class frequency, so it separates what the frequency gives from what the normals give.
# Writes doc/experiments/bins_sweep.csv. Rerunnable (FORCE=1 redoes every step).

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"       # scenes and runs (large, not committed)
PRESETS="${PRESETS:-street fountain}"
SEEDS="${SEEDS:-1 2 3}"
FACES="${FACES:-200000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
THREADS="${THREADS:-2}"
BINS="${BINS:-1x1 4x2 8x4 16x8 32x16 64x32}"      # azimuth x inclination
VARIANTS=(
  "local|--prior local --normalization per-class"
  "local_per_cell|--prior local --normalization per-cell"
  "oracle|--prior local --normalization per-class --histograms-from gt"
)
# -----------------------------------------------------------------------------------------

source "${REPO}/doc/experiments/common.sh"

start=$(date +%s)
for preset in ${PRESETS}; do
  for seed in ${SEEDS}; do
    scene="${OUT_DIR}/scenes/${preset}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
    sml_synth "${preset}" "${seed}" "${scene}" "${FACES}" "${VIEWS}" "${WIDTH}" "${HEIGHT}"
    sml_run bins "${preset}" "${seed}" "${scene}" "${OUT_DIR}/bins/${preset}_s${seed}/none" none 0 --prior none
    for b in ${BINS}; do
      for entry in "${VARIANTS[@]}"; do
        name="${entry%%|*}"
        read -r -a args <<< "${entry#*|}"
        sml_run bins "${preset}" "${seed}" "${scene}" "${OUT_DIR}/bins/${preset}_s${seed}/${name}_${b}" "${name}" 0 \
          "${args[@]}" --azimuth-bins "${b%x*}" --inclination-bins "${b#*x}"
      done
    done
    echo "[bins] ${preset} seed ${seed} done ($(( $(date +%s) - start )) s)"
  done
done

/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" bins --runs "${OUT_DIR}/bins" \
  --csv "${REPO}/doc/experiments/bins_sweep.csv" --results "${REPO}/doc/results.md" \
  --scene-note "${FACES} faces, ${VIEWS} views of ${WIDTH}x${HEIGHT}"
