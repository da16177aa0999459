#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The tiled solve against the serial (untiled) one, end to end (doc/scale_out.md).

Runs `sml label` on one scene in paired, alternated runs: A = the tiled solve
(by default `--threads 2` with the automatic tile size), B = the serial solve
(`--tile-size 0`, same threads otherwise), and optional further tiled
configurations C, D, ... (`--c`), REPEAT times each, A B C A B C ...
Prints, per configuration, the medians of the coarse and fine solve seconds,
of the end-to-end wall seconds (the program's own `seconds.total` and the
process's wall time) and of the peak memory (/usr/bin/time %M), then for every tiled
configuration the energy ratio to B of the coarse and fine solves, the label
agreement with B (by face count), whether its runs gave the same labels, the
tiles and the energy after every step, and `uptime` before and after. A benchmark
printing numbers, not a test: the machine may be shared.

  bench_tiled_label.py --sml BUILD/demo/sml --scene /tmp/s1m [--repeat 3]
      [--a "--threads 2"] [--b "--threads 2 --tile-size 0"] [--json out.json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from label_command import split_options, uptime


def run_label(sml, scene, out, extra):
    """One `sml label` run: report.json, the wall seconds and the peak KiB."""
    global_args, label_args = split_options(extra)
    cmd = ["/usr/bin/time", "-f", "%M", sml, "--quiet"] + global_args + \
          ["label", "--scene", scene, "--out", out] + label_args
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr))
    peak_kib = int(p.stderr.strip().splitlines()[-1])
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    return report, wall, peak_kib


def read_labels(path):
    return np.loadtxt(path, dtype=np.int64)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--a", default="--threads 2", help="options of the tiled runs")
    ap.add_argument("--b", default="--threads 2 --tile-size 0", help="options of the serial-solve runs (the reference)")
    ap.add_argument("--c", action="append", default=[], help="options of further tiled runs (C, D, ...), compared with B")
    ap.add_argument("--json", help="write the figures here too")
    args = ap.parse_args()

    work = tempfile.mkdtemp(prefix="sml-tiled-bench-")
    configs = {"A": args.a, "B": args.b}
    for k, extra in enumerate(args.c):
        configs[chr(ord("C") + k)] = extra
    names = list(configs)
    runs = {n: [] for n in names}
    load_before = uptime()
    for r in range(args.repeat):
        for name in names:
            out = os.path.join(work, "%s%d" % (name, r))
            report, wall, peak = run_label(args.sml, args.scene, out, configs[name])
            runs[name].append({"report": report, "wall": wall, "peak_kib": peak, "out": out})
            s = report["seconds"]
            print("run %d %s: coarse %.3f s, fine %.3f s, total %.3f s, wall %.3f s, peak %.0f MiB" %
                  (r + 1, name, s["coarse"], s["fine"], s["total"], wall, peak / 1024.0), flush=True)
    load_after = uptime()

    def med(name, f):
        return statistics.median(f(x) for x in runs[name])

    figures = {"configs": configs, "repeat": args.repeat, "uptime_before": load_before, "uptime_after": load_after}
    for name in names:
        figures[name] = {
            "coarse_seconds": med(name, lambda x: x["report"]["seconds"]["coarse"]),
            "fine_seconds": med(name, lambda x: x["report"]["seconds"]["fine"]),
            "solve_seconds": med(name, lambda x: x["report"]["seconds"]["coarse"] + x["report"]["seconds"]["fine"]),
            "data_term_seconds": med(name, lambda x: x["report"]["seconds"]["data_term"]),
            "total_seconds": med(name, lambda x: x["report"]["seconds"]["total"]),
            "wall_seconds": med(name, lambda x: x["wall"]),
            "peak_mib": med(name, lambda x: x["peak_kib"] / 1024.0),
        }
    rb = runs["B"][0]["report"]["result"]
    lb = read_labels(os.path.join(runs["B"][0]["out"], "labels.txt"))
    for name in [n for n in names if n != "B"]:
        ra = runs[name][0]["report"]["result"]
        la = read_labels(os.path.join(runs[name][0]["out"], "labels.txt"))
        f = figures[name]
        f["runs_identical"] = all(np.array_equal(la, read_labels(os.path.join(x["out"], "labels.txt")))
                                  for x in runs[name])
        f["coarse_energy_ratio"] = ra["coarse"]["energy"] / rb["coarse"]["energy"]
        f["fine_energy_ratio"] = ra["fine"]["energy"] / rb["fine"]["energy"]
        f["label_agreement"] = float(np.mean(la == lb))
        f["tiling"] = {k: ra["tiling"][k] for k in ("tile_size", "halo", "seam_width", "tiles", "largest_tile",
                                                      "largest_region", "seam_strips", "seam_batches")}
        for stage in ("coarse", "fine"):
            f[stage + "_steps"] = ra["tiling"][stage]["steps"] if ra["tiling"][stage] else None
    print()
    print("%d runs each, alternated; medians" % args.repeat)
    for name in names:
        print("  %s = %s" % (name, configs[name]))
    print("%-4s %10s %10s %10s %10s %10s %10s %10s" % ("", "coarse s", "fine s", "solve s", "data s", "total s",
                                                       "wall s", "peak MiB"))
    for name in names:
        f = figures[name]
        print("%-4s %10.3f %10.3f %10.3f %10.3f %10.3f %10.3f %10.0f" %
              (name, f["coarse_seconds"], f["fine_seconds"], f["solve_seconds"], f["data_term_seconds"],
               f["total_seconds"], f["wall_seconds"], f["peak_mib"]))
    for name in [n for n in names if n != "B"]:
        f = figures[name]
        print("%s vs B: energy ratio coarse %.6f, fine %.6f; label agreement %.4f%%; runs identical: %s; tiling %s" %
              (name, f["coarse_energy_ratio"], f["fine_energy_ratio"], 100 * f["label_agreement"],
               f["runs_identical"], json.dumps(f["tiling"])))
        for stage in ("coarse", "fine"):
            if f[stage + "_steps"]:
                print("  %s steps: %s" % (stage, ", ".join("%s %.1f (%.3f s%s)" % (
                    x["step"], x["energy"], x["seconds"], "" if x["accepted"] else ", undone")
                    for x in f[stage + "_steps"])))
    print("uptime before: %s\nuptime after:  %s" % (load_before, load_after))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=1)


if __name__ == "__main__":
    main()
