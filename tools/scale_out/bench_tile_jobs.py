#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The tile jobs (`sml tiles plan / run / merge`) against one `sml label` run (doc/scale_out.md, "Tile jobs").

For one scene and one set of label options, REPEAT times, alternated:
  A = `sml --threads T label OPTIONS` (one process),
  B = `sml tiles plan`, then every `sml --threads J tiles run --tile K` (JOBS of them at a time, as a job array
      on one machine would run them), then `sml --threads T tiles merge`.
Prints the medians of A's wall seconds, of B's plan, jobs (wall of the whole array), merge and total, the jobs'
summed CPU seconds and the largest job's and the merge's peak memory (/usr/bin/time), the views each job read,
and whether B's labels.txt, labeled.ply and labeled.obj are A's bytes. `uptime` before and after. A benchmark
printing numbers, not a test: the machine may be shared.

  bench_tile_jobs.py --sml BUILD/demo/sml --scene /tmp/s1m --options "--tile-size auto --halo 0" [--repeat 2]
      [--threads 2] [--job-threads 1] [--jobs 2] [--json out.json]
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

from label_command import uptime


def timed(cmd, cwd=None):
    """Runs cmd under /usr/bin/time: (wall s, user + sys s, peak KiB, stderr)."""
    full = ["/usr/bin/time", "-f", "%e %U %S %M"] + cmd
    t0 = time.monotonic()
    p = subprocess.run(full, capture_output=True, text=True, cwd=cwd)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr))
    last = p.stderr.strip().splitlines()[-1].split()
    return wall, float(last[1]) + float(last[2]), int(last[3]), p.stderr


def same_bytes(a, b):
    for name in ("labels.txt", "labeled.ply", "labeled.obj"):
        with open(os.path.join(a, name), "rb") as fa, open(os.path.join(b, name), "rb") as fb:
            if fa.read() != fb.read():
                return False
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--options", default="--tile-size auto --halo 0", help="sml label options of both")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2, help="threads of the single run and of the merge")
    ap.add_argument("--job-threads", type=int, default=1, help="threads of each tile job")
    ap.add_argument("--jobs", type=int, default=2, help="tile jobs at a time")
    ap.add_argument("--json")
    args = ap.parse_args()
    sml = os.path.abspath(args.sml)
    scene = os.path.abspath(args.scene)
    options = shlex.split(args.options)
    print("before:", uptime())
    rows = {"single": [], "plan": [], "jobs": [], "merge": [], "total": [], "jobs_cpu": [], "job_peak": [],
            "merge_peak": [], "single_peak": []}
    identical, views_read, tiles = [], [], 0
    with tempfile.TemporaryDirectory(prefix="sml_tile_jobs_") as tmp:
        for r in range(args.repeat):
            single = os.path.join(tmp, "single")
            wall, _, peak, _ = timed([sml, "--quiet", "--threads", str(args.threads), "label", "--scene", scene,
                                      "--out", single] + options)
            rows["single"].append(wall)
            rows["single_peak"].append(peak / 1024)
            work, merged = os.path.join(tmp, "work"), os.path.join(tmp, "merged")
            subprocess.run(["rm", "-rf", work, merged])
            t0 = time.monotonic()
            wall, _, _, _ = timed([sml, "--quiet", "tiles", "plan", "--work", work, "--scene", scene, "--out",
                                   merged] + options)
            rows["plan"].append(wall)
            with open(os.path.join(work, "plan.json")) as f:
                tiles = json.load(f)["tiles"]
            t1 = time.monotonic()
            # Jobs print their "views read" line: not --quiet.
            job = lambda k: timed([sml, "--threads", str(args.job_threads), "tiles", "run", "--work", work, "--tile",
                                   str(k)])
            with ThreadPoolExecutor(max_workers=args.jobs) as pool:
                results = list(pool.map(job, range(tiles)))
            rows["jobs"].append(time.monotonic() - t1)
            rows["jobs_cpu"].append(sum(x[1] for x in results))
            rows["job_peak"].append(max(x[2] for x in results) / 1024)
            if r == 0:
                for x in results:
                    line = [l for l in x[3].splitlines() if "views read" in l]
                    views_read.append(int(line[-1].split(" views read")[0].split()[-1]) if line else -1)
            wall, _, peak, _ = timed([sml, "--quiet", "--threads", str(args.threads), "tiles", "merge", "--work",
                                      work])
            rows["merge"].append(wall)
            rows["merge_peak"].append(peak / 1024)
            rows["total"].append(time.monotonic() - t0)
            identical.append(same_bytes(single, merged))
    print("after:", uptime())
    med = {k: statistics.median(v) for k, v in rows.items() if v}
    print("scene %s, options %s; %d tiles, %d jobs at a time of %d thread(s), merge and single run %d threads; "
          "%d runs, medians" % (scene, args.options, tiles, args.jobs, args.job_threads, args.threads, args.repeat))
    print("| run | wall s | peak MiB |")
    print("|---|---|---|")
    print("| sml label | %.2f | %.0f |" % (med["single"], med["single_peak"]))
    print("| tiles plan | %.2f | |" % med["plan"])
    print("| %d tile jobs (%d at a time) | %.2f (CPU %.1f s summed) | %.0f (largest job) |"
          % (tiles, args.jobs, med["jobs"], med["jobs_cpu"], med["job_peak"]))
    print("| tiles merge | %.2f | %.0f |" % (med["merge"], med["merge_peak"]))
    print("| plan + jobs + merge | %.2f (%.2fx the single run) | |" % (med["total"], med["total"] / med["single"]))
    print("views read per job:", views_read)
    print("outputs = sml label's bytes in every run:", all(identical))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "medians": med, "tiles": tiles, "views_read": views_read,
                       "identical": identical}, f, indent=1)


if __name__ == "__main__":
    main()
