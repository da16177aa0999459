# SPDX-License-Identifier: GPL-3.0-or-later
# Shared by the run_*.sh scripts of doc/experiments: synthesize a scene once, label it with
# one set of options, evaluate the labels, and leave a meta.json beside the results so that
# summarize.py knows what the run was. Every step is skipped when its output already exists,
# so an interrupted script can be rerun and resumes where it stopped (FORCE=1 redoes all).
# Source this file after setting BUILD_DIR and THREADS.

set -euo pipefail

SML="${BUILD_DIR}/demo/sml"
FORCE="${FORCE:-0}"
if [[ ! -x "${SML}" ]]; then
  echo "no sml program at ${SML}: build it with" >&2
  echo "  cmake -S <repo> -B ${BUILD_DIR} -DCMAKE_BUILD_TYPE=Release && cmake --build ${BUILD_DIR} --target sml_program" >&2
  exit 1
fi

# sml_synth PRESET SEED DIR FACES VIEWS WIDTH HEIGHT
sml_synth() {
  local preset=$1 seed=$2 dir=$3 faces=$4 views=$5 width=$6 height=$7
  if [[ "${FORCE}" != 1 && -f "${dir}/.complete" ]]; then return 0; fi
  rm -rf "${dir}"
  "${SML}" --quiet --threads "${THREADS}" synth --preset "${preset}" --seed "${seed}" --faces "${faces}" \
    --views "${views}" --width "${width}" --height "${height}" --out "${dir}"
  printf '%s\n' "sml synth --preset ${preset} --seed ${seed} --faces ${faces} --views ${views} --width ${width} --height ${height}" \
    > "${dir}/.complete"
}

# sml_run EXPERIMENT PRESET SEED SCENE_DIR RUN_DIR METHOD_NAME KEEP_IMAGES [sml label options...]
# Labels SCENE_DIR into RUN_DIR, evaluates into RUN_DIR/eval, writes RUN_DIR/meta.json.
sml_run() {
  local experiment=$1 preset=$2 seed=$3 scene=$4 run=$5 method=$6 keep_images=$7
  shift 7
  if [[ "${FORCE}" != 1 && -f "${run}/meta.json" ]]; then return 0; fi
  rm -rf "${run}"
  mkdir -p "${run}"
  "${SML}" --quiet --threads "${THREADS}" label --scene "${scene}" --out "${run}" "$@"
  "${SML}" --quiet --threads "${THREADS}" evaluate --scene "${scene}" --labels "${run}/labels.txt" --out "${run}/eval" \
    > /dev/null
  if [[ "${keep_images}" != 1 ]]; then find "${run}/eval" -name '*_eval.png' -delete; fi
  rm -f "${run}/labeled.ply"  # the labels are in labels.txt; the PLY only doubles the disk use
  local args="" a
  for a in "$@"; do args+="${args:+ }${a}"; done
  cat > "${run}/meta.json" <<JSON
{"experiment": "${experiment}", "preset": "${preset}", "seed": ${seed}, "method": "${method}",
 "scene": "${scene}", "label_args": "${args}"}
JSON
}
