#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 7 (doc/results.md, "Beyond the paper"): the robust orientation prior and each of its ideas
# alone, on every preset and three seeds, on the scenes of the ablation (run_ablation.sh first:
# its none / local / gravity / global / oracle runs are the baselines of the table). Rerunnable:
# finished runs are skipped (FORCE=1 redoes them). Prints the table preset x prior -> mean IoU.
#   doc/experiments/run_robust.sh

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
THREADS="${THREADS:-2}"
# name | sml label options; the defaults are confidence 2, agreement off, pseudo-count 20, multiscale on
# (mu1..mu3: the local prior's, the paper's tuning, for every variant but robust_mu2_1)
METHODS=(
  "robust|--prior robust"
  "robust_conf1|--prior robust --robust-confidence 1"
  "robust_conf0|--prior robust --robust-confidence 0"
  "robust_tau0|--prior robust --robust-pseudo-count 0"
  "robust_tau100|--prior robust --robust-pseudo-count 100"
  "robust_scene_only|--prior robust --robust-multiscale off"
  "robust_agreement|--prior robust --robust-agreement on"
  "robust_1x1|--prior robust --azimuth-bins 1 --inclination-bins 1"
  "robust_mu2_1|--prior robust --mu2 1.0 --mu3 1.0"
)
BASELINES="none local_per_cell global gravity oracle local_per_cell_mu2_1"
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
      sml_run robust "${preset}" "${seed}" "${scene}" "${OUT_DIR}/robust/${preset}_s${seed}/${name}" "${name}" 0 \
        "${args[@]}"
    done
    echo "[robust] ${preset} seed ${seed} done ($(( $(date +%s) - start )) s)"
  done
done

names="${BASELINES}"
for entry in "${METHODS[@]}"; do names+=" ${entry%%|*}"; done
/usr/bin/python3 - "${OUT_DIR}" "${PRESETS}" "${SEEDS}" "${names}" <<'PY'
import json, os, sys
out, presets, seeds, names = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()
def iou(preset, seed, name):
    for exp in ("robust", "ablation"):
        p = os.path.join(out, exp, f"{preset}_s{seed}", name, "eval", "evaluation.json")
        if os.path.exists(p):
            return json.load(open(p))["mean_iou"]
    return None
print("| prior | " + " | ".join(presets) + " |")
print("|---|" + "---|" * len(presets))
for n in names:
    cells = []
    for p in presets:
        v = [iou(p, s, n) for s in seeds]
        cells.append("n/a" if None in v else f"{sum(v) / len(v):.4f} [" + ", ".join(f"{x:.3f}" for x in v) + "]")
    print(f"| {n} | " + " | ".join(cells) + " |")
PY
