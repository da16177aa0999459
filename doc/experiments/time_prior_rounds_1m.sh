#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 13, re-estimation's cost at 1M faces (doc/results.md, "Issue 13: re-estimation's cost at 1M
# faces"): the default, --prior-rounds 3 and 5, and the tiled solve (--tile-size auto --halo 0) with
# and without rounds, each REPEAT times with two programs (BEFORE and AFTER, alternating, so that a
# change of the machine's load falls on both). One line per run: report.json's seconds (total,
# coarse, prior, fine, each round's solve), user + system CPU, page faults and peak resident memory
# from /usr/bin/time -v, the md5 of labels.txt (the same code must give the same labels) and the
# load average. The scene is made once (sml synth, 1M faces, 10 views of 1600x1200).
#   BEFORE=/path/to/old/sml AFTER=build/demo/sml doc/experiments/time_prior_rounds_1m.sh
#   AFTER_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=2147483647 ...  # one program,
#       the allocator settings of demo/sml/keep_freed_memory.h given to the AFTER runs as glibc tunables

# ---- parameters -------------------------------------------------------------------------
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BEFORE="${BEFORE:-${REPO}/build/demo/sml}"
AFTER="${AFTER:-${BEFORE}}"
AFTER_TUNABLES="${AFTER_TUNABLES:-}"
OUT_DIR="${OUT_DIR:-/tmp/sml-rounds-1m}"
SCENE="${SCENE:-${OUT_DIR}/scene}"
REPEAT="${REPEAT:-2}"
THREADS="${THREADS:-2}"
# name | sml label options
CONFIGS=(
  "default|"
  "rounds3|--prior-rounds 3"
  "rounds5|--prior-rounds 5"
  "rounds5_tiled|--prior-rounds 5 --tile-size auto --halo 0"
  "tiled|--tile-size auto --halo 0"
)
# -----------------------------------------------------------------------------------------

set -euo pipefail
mkdir -p "${OUT_DIR}"
if [[ ! -f "${SCENE}/mesh.ply" ]]; then
  "${BEFORE}" -q synth --preset street --faces 1000000 --views 10 --width 1600 --height 1200 --out "${SCENE}"
fi

run() {  # name program tunables options...
  local name="$1" program="$2" tunables="$3"
  shift 3
  local out="${OUT_DIR}/${name}"
  GLIBC_TUNABLES="${tunables}" /usr/bin/time -v "${program}" -q --threads "${THREADS}" label --scene "${SCENE}" \
    --out "${out}" "$@" 2> "${out}.time"
  /usr/bin/python3 - "${name}" "${out}" "$(cut -d' ' -f1 /proc/loadavg)" <<'PY'
import hashlib, json, re, sys
name, out, load = sys.argv[1:]
t = open(out + ".time").read()
field = lambda label: re.search(re.escape(label) + r".*?:\s*([0-9.]+)\s*$", t, re.M).group(1)
r = json.load(open(out + "/report.json"))
s, rounds = r["seconds"], r["result"].get("prior_rounds", [])
md5 = hashlib.md5(open(out + "/labels.txt", "rb").read()).hexdigest()[:8]
print(f"{name} total {s['total']:.2f} coarse {s['coarse']:.2f} prior {s['prior']:.2f} fine {s['fine']:.2f} "
      f"rounds {[round(x['solve_seconds'], 2) for x in rounds]} "
      f"cpu {float(field('User time (seconds)')) + float(field('System time (seconds)')):.2f} "
      f"faults {field('Minor (reclaiming a frame) page faults')} rss_kb {field('Maximum resident set size (kbytes)')} "
      f"md5 {md5} load {load}", flush=True)
PY
}

for rep in $(seq 1 "${REPEAT}"); do
  for config in "${CONFIGS[@]}"; do
    name="${config%%|*}"
    read -r -a options <<< "${config#*|}"
    run "${name}_before_${rep}" "${BEFORE}" "" "${options[@]}"
    run "${name}_after_${rep}" "${AFTER}" "${AFTER_TUNABLES}" "${options[@]}"
  done
done
