#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 13, the candidate priors (doc/results.md, "Issue 13: candidate priors"): every idea against
# today's default (`local`, per-cell) on the same scenes, the four presets at the synthesizer's
# default difficulty and at --difficulty 1.6, three seeds each; the oracle (ground-truth histograms,
# per-cell) for the gap. Rerunnable: finished runs are skipped (FORCE=1 redoes them). Prints the
# tables (summarize_prior_ideas.py) and writes doc/experiments/prior_ideas.csv.
#   doc/experiments/run_prior_ideas.sh
#   METHODS_ONLY="local rounds5" doc/experiments/run_prior_ideas.sh   # a subset of the labelings

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-${REPO}/build-ideas}"
OUT_DIR="${OUT_DIR:-/tmp/sml-ideas}"
PRESETS="${PRESETS:-street fountain courtyard failure}"
SEEDS="${SEEDS:-1 2 3}"
DIFFICULTIES="${DIFFICULTIES:-1 1.6}"
FACES="${FACES:-100000}"
VIEWS="${VIEWS:-10}"
WIDTH="${WIDTH:-800}"
HEIGHT="${HEIGHT:-600}"
THREADS="${THREADS:-2}"
METHODS_ONLY="${METHODS_ONLY:-}"
# LEVELS (e.g. "base hard"): label the scenes of run_prior_table.sh (sml synth --level, in
# ${SCENES_FROM}/scenes, 200k faces) instead of synthesizing --difficulty scenes; they are only read.
LEVELS="${LEVELS:-}"
SCENES_FROM="${SCENES_FROM:-/tmp/sml-experiments}"
# name | sml label options (mu1..mu3: the local prior's defaults, the paper's tuning, for every row)
METHODS=(
  "local|--prior local"
  "oracle|--prior local --histograms-from gt"
  "rounds5|--prior local --prior-rounds 5"
  "freq0.5|--prior local --frequency-weight 0.5"
  "freq2|--prior local --frequency-weight 2"
  "orient0.5|--prior local --orientation-weight 0.5"
  "orient2|--prior local --orientation-weight 2"
  "freq_only|--prior local --orientation-weight 0"
  # soft_posterior / soft_conditional (--histogram-counting posterior|conditional): measured worse on
  # every seed and removed from the program (doc/results.md); their rows in prior_ideas.csv are the record.
  "local_gravity|--prior local_gravity"
)
# -----------------------------------------------------------------------------------------

set -euo pipefail
SML="${BUILD_DIR}/demo/sml"
FORCE="${FORCE:-0}"
if [[ ! -x "${SML}" ]]; then
  echo "no sml program at ${SML}: cmake --build ${BUILD_DIR} --target sml_program" >&2
  exit 1
fi

start=$(date +%s)
for difficulty in ${LEVELS:-${DIFFICULTIES}}; do
  for preset in ${PRESETS}; do
    for seed in ${SEEDS}; do
      scene="${OUT_DIR}/scenes/${preset}_d${difficulty}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
      if [[ -n "${LEVELS}" ]]; then
        suffix="_${difficulty}"
        [[ "${difficulty}" == base ]] && suffix=""
        scene="${SCENES_FROM}/scenes/${preset}${suffix}_f${FACES}_v${VIEWS}_${WIDTH}x${HEIGHT}_s${seed}"
        [[ -f "${scene}/.complete" ]] || { echo "no scene ${scene}: run run_prior_table.sh first" >&2; exit 1; }
      elif [[ "${FORCE}" == 1 || ! -f "${scene}/.complete" ]]; then
        rm -rf "${scene}"
        "${SML}" --quiet --threads "${THREADS}" synth --preset "${preset}" --seed "${seed}" --faces "${FACES}" \
          --views "${VIEWS}" --width "${WIDTH}" --height "${HEIGHT}" --difficulty "${difficulty}" --out "${scene}"
        echo "sml synth --preset ${preset} --seed ${seed} --faces ${FACES} --views ${VIEWS} --width ${WIDTH}" \
          "--height ${HEIGHT} --difficulty ${difficulty}" > "${scene}/.complete"
      fi
      for entry in "${METHODS[@]}"; do
        name="${entry%%|*}"
        if [[ -n "${METHODS_ONLY}" && " ${METHODS_ONLY} " != *" ${name} "* ]]; then continue; fi
        read -r -a args <<< "${entry#*|}"
        run="${OUT_DIR}/runs/${preset}_d${difficulty}_s${seed}/${name}"
        if [[ "${FORCE}" != 1 && -f "${run}/meta.json" ]]; then continue; fi
        rm -rf "${run}"
        mkdir -p "${run}"
        # The visibility of every view is cached per scene: the labels are the uncached ones (issue 18).
        "${SML}" --quiet --threads "${THREADS}" label --scene "${scene}" --out "${run}" \
          --visibility-cache "${OUT_DIR}/visibility/$(basename "${scene}")" "${args[@]}"
        "${SML}" --quiet --threads "${THREADS}" evaluate --scene "${scene}" --labels "${run}/labels.txt" \
          --out "${run}/eval" > /dev/null
        find "${run}/eval" -name '*_eval.png' -delete
        rm -f "${run}/labeled.ply" "${run}/labeled.obj" "${run}/labeled.mtl"
        printf '{"preset": "%s", "difficulty": "%s", "seed": %s, "method": "%s", "label_args": "%s"}\n' \
          "${preset}" "${difficulty}" "${seed}" "${name}" "${entry#*|}" > "${run}/meta.json"
      done
      echo "[prior ideas] ${preset} difficulty ${difficulty} seed ${seed} done ($(( $(date +%s) - start )) s)"
    done
  done
done

extra=()
[[ -n "${LEVELS}" && -d "${SCENES_FROM}/prior_table" ]] && extra=(--prior-table "${SCENES_FROM}/prior_table")
/usr/bin/python3 "${REPO}/doc/experiments/summarize_prior_ideas.py" "${OUT_DIR}/runs" \
  --csv "${REPO}/doc/experiments/prior_ideas.csv" "${extra[@]}"
