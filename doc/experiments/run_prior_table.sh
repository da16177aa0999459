#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 13 (doc/results.md, "The prior table"): every synthesizer preset at every difficulty level
# (sml synth --level base|hard|harder, doc/synthesizer.md "Harder scenes"), three seeds, each scene
# synthesized once and labeled with every prior, argmax and the ground-truth-histogram oracles;
# each labeling evaluated; then summarize.py writes doc/experiments/prior_table.csv and the
# "prior table" section of doc/results.md (mean IoU, paired differences of the default against
# every other method, the share of the oracle gap each closes).
# Rerunnable: finished steps are skipped (FORCE=1 redoes them). Usage:
#   doc/experiments/run_prior_table.sh                       (from the repository root, or anywhere)
#   FACES=100000 DIFFICULTIES="hard" doc/experiments/run_prior_table.sh
#
# Adding a row (a candidate prior or option): append "name|sml label options" to METHODS below,
# or, for a program built elsewhere (another build folder with options this one lacks), to
# CANDIDATES, which are run with ${CANDIDATE_BUILD_DIR}/demo/sml on the same scenes. The name is
# the row's key in prior_table.csv and doc/results.md; summarize.py compares every row with the
# default (DEFAULT_METHOD) and the oracle (ORACLE_METHOD) without further edits (give the row a
# label in summarize.py's METHOD_LABEL if the name is not self-explanatory).

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-exp}"
CANDIDATE_BUILD_DIR="${CANDIDATE_BUILD_DIR:-${BUILD_DIR}}"
OUT_DIR="${OUT_DIR:-/tmp/sml-experiments}"       # scenes and runs (large, not committed)
PRESETS="${PRESETS:-street fountain courtyard failure}"
DIFFICULTIES="${DIFFICULTIES:-base hard harder}"  # sml synth --level
SEEDS="${SEEDS:-1 2 3}"
FACES="${FACES:-200000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
THREADS="${THREADS:-2}"
DEFAULT_METHOD="${DEFAULT_METHOD:-local_per_cell}"   # the library's default, compared with every row
ORACLE_METHOD="${ORACLE_METHOD:-oracle_per_cell}"    # the gap: ORACLE_METHOD - DEFAULT_METHOD
# name | sml label options (mu1..mu3 are each prior's defaults)
METHODS=(
  "argmax|--method argmax"
  "none|--prior none"
  "local|--prior local --normalization per-class"
  "local_per_cell|--prior local --normalization per-cell"
  "gravity|--prior gravity"
  "global|--prior global"
  "robust|--prior robust"
  "oracle|--prior local --normalization per-class --histograms-from gt"
  "oracle_per_cell|--prior local --normalization per-cell --histograms-from gt"
  # issue 13's candidates (doc/results.md, "Issue 13: candidate priors") and their combinations
  "rounds5|--prior local --normalization per-cell --prior-rounds 5"
  "local_gravity|--prior local_gravity"
  "local_gravity_rounds5|--prior local_gravity --prior-rounds 5"
  "local_gravity_rounds5_freq2|--prior local_gravity --prior-rounds 5 --frequency-weight 2"
  "robust_rounds5|--prior robust --prior-rounds 5"
)
# Candidates run with ${CANDIDATE_BUILD_DIR}/demo/sml; same format as METHODS, e.g.
#   CANDIDATES=("reestimate_3|--prior local --reestimate 3")
CANDIDATES=()
# -----------------------------------------------------------------------------------------

source "${REPO}/doc/experiments/common.sh"
SML_MAIN="${SML}"
SML_CANDIDATE="${CANDIDATE_BUILD_DIR}/demo/sml"

# synth_level PRESET LEVEL SEED DIR: sml synth at a difficulty level, skipped when done. The
# base level is the plain preset (the scene of run_ablation.sh, whose folder name it shares).
synth_level() {
  local preset=$1 level=$2 seed=$3 dir=$4
  if [[ "${FORCE}" != 1 && -f "${dir}/.complete" ]]; then return 0; fi
  rm -rf "${dir}"
  local extra=()
  if [[ "${level}" != base ]]; then extra=(--level "${level}"); fi
  "${SML_MAIN}" --quiet --threads "${THREADS}" synth --preset "${preset}" --seed "${seed}" --faces "${FACES}" \
    --views "${VIEWS}" --width "${WIDTH}" --height "${HEIGHT}" "${extra[@]}" --out "${dir}"
  printf '%s\n' "sml synth --preset ${preset} --seed ${seed} --faces ${FACES} --views ${VIEWS} --width ${WIDTH} --height ${HEIGHT} ${extra[*]}" \
    > "${dir}/.complete"
}

# run_entry PRESET LEVEL SEED SCENE "name|options": one labeling, its meta.json marked with the level.
run_entry() {
  local preset=$1 level=$2 seed=$3 scene=$4 entry=$5
  local name="${entry%%|*}" args
  read -r -a args <<< "${entry#*|}"
  local run="${OUT_DIR}/prior_table/${preset}_${level}_s${seed}/${name}"
  # Every method of a scene shares its visibility cache (the cached outputs are the uncached ones, byte
  # for byte: doc/manual.md, --visibility-cache); it only saves the rendering.
  sml_run prior_table "${preset}" "${seed}" "${scene}" "${run}" "${name}" 0 "${args[@]}" \
    --visibility-cache "${scene}/.visibility_cache"
  if ! grep -q '"difficulty"' "${run}/meta.json"; then
    sed -i "s/^{\"experiment\"/{\"difficulty\": \"${level}\", \"experiment\"/" "${run}/meta.json"
  fi
}

start=$(date +%s)
for level in ${DIFFICULTIES}; do
  for preset in ${PRESETS}; do
    for seed in ${SEEDS}; do
      if [[ "${level}" == base ]]; then
        scene="${OUT_DIR}/scenes/${preset}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
      else
        scene="${OUT_DIR}/scenes/${preset}_${level}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
      fi
      synth_level "${preset}" "${level}" "${seed}" "${scene}"
      SML="${SML_MAIN}"
      for entry in "${METHODS[@]}"; do run_entry "${preset}" "${level}" "${seed}" "${scene}" "${entry}"; done
      SML="${SML_CANDIDATE}"
      for entry in "${CANDIDATES[@]}"; do run_entry "${preset}" "${level}" "${seed}" "${scene}" "${entry}"; done
      SML="${SML_MAIN}"
      echo "[prior table] ${preset} ${level} seed ${seed} done ($(( $(date +%s) - start )) s)"
    done
  done
done

/usr/bin/python3 "${REPO}/doc/experiments/summarize.py" prior_table --runs "${OUT_DIR}/prior_table" \
  --csv "${REPO}/doc/experiments/prior_table.csv" --results "${REPO}/doc/results.md" \
  --default "${DEFAULT_METHOD}" --oracle "${ORACLE_METHOD}" \
  --scene-note "${FACES} faces, ${VIEWS} views of ${WIDTH}x${HEIGHT}, seeds ${SEEDS}"
