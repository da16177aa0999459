#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 15's seam-agreement figure (doc/experiments/seam_agreement_4m.md).

On a 4M-facet, 30-view street scene (synthesized when SCENE has no mesh:
`sml synth --preset street --faces 4000000 --views 30 --width 1600 --height 1200`),
runs `sml --threads 2 label` untiled (`--tile-size 0`, the reference) and tiled
(`--tile-size auto`, one configuration per --halos entry) in paired, alternated
runs (U H0 H1 ... U H0 H1 ..., REPEAT times), each under `/usr/bin/time` for its
peak memory and CPU seconds, and one more untiled run with `--unseen void`
(not timed in the table: its -1 labels say which faces no view sees, and its
other labels are the untiled ones). Then calls bench_seam_agreement (the
program's tile plan, the seam distance of every face) on the labels of the
first run of each configuration and prints one table: wall seconds (median),
report.json's stage seconds (medians), peak MiB, the energy ratios tiled /
untiled of the coarse and the fine solve, the agreement with the untiled labels
by count and by area (all faces, and the seen faces), the worst seam-distance
bin, and the tiled solve's regions (result.tiling); `uptime` before and after.

A run that takes longer than --max-seconds is stopped and reported as such
(with the seconds it ran), not measured. Only labels.txt and report.json of
every run are kept (the meshes of a 4M-facet run are large).

  bench_seam_agreement.py --sml BUILD/demo/sml --bench BUILD/test/bench/bench_seam_agreement \\
      --scene /tmp/s4m --work /tmp/seam-runs [--repeat 2] [--halos 0,1,2,4] [--json out.json]
"""
import argparse
import filecmp
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time

from label_command import split_options, uptime

STAGES = ("load", "data_term", "graph", "coarse", "prior", "fine", "write", "total")


def df_root():
    return subprocess.run(["df", "-h", "/"], capture_output=True, text=True).stdout.strip()


def synthesize(sml, scene, faces, views, width, height):
    command = [sml, "synth", "--preset", "street", "--faces", str(faces), "--views", str(views),
               "--width", str(width), "--height", str(height), "--out", scene]
    print("synthesizing: " + " ".join(command), flush=True)
    subprocess.run(command, check=True)


def run_label(sml, scene, out, options, max_seconds):
    """One `sml label` run: (report, wall s, peak KiB, CPU s), or None with the seconds it ran when stopped."""
    if os.path.exists(out):
        shutil.rmtree(out)
    os.makedirs(out)
    timing = out + ".time"
    global_args, label_args = split_options(options)
    command = ["/usr/bin/time", "-o", timing, "-f", "%M %U %S", sml, "--quiet"] + global_args + \
              ["label", "--scene", scene, "--out", out] + label_args
    t0 = time.monotonic()
    p = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _, err = p.communicate(timeout=max_seconds)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)  # the session of this run only: /usr/bin/time and its sml
        p.communicate()
        return None, time.monotonic() - t0, command
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(command), err[-2000:]))
    with open(timing) as f:
        words = f.read().split()
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    for name in os.listdir(out):  # keep what the figures need: drop the large output files
        path = os.path.join(out, name)
        if name.startswith(".") or name in ("labels.txt", "report.json") or not os.path.isfile(path):
            continue
        target = os.path.realpath(path)  # the program's outputs are links into its staged output set
        os.remove(target)
        if os.path.lexists(path):
            os.remove(path)
    return {"report": report, "wall": wall, "peak_kib": int(words[-3]),
            "cpu": float(words[-2]) + float(words[-1]), "out": out}, wall, command


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", required=True)
    ap.add_argument("--bench", required=True, help="the bench_seam_agreement program")
    ap.add_argument("--scene", required=True, help="scene folder (synthesized when it has no mesh.ply)")
    ap.add_argument("--work", required=True, help="folder of the runs' outputs")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--tile-size", default="auto")
    ap.add_argument("--halos", default="0,1,2,4")
    ap.add_argument("--max-seconds", type=float, default=900.0, help="stop a run after this many seconds")
    ap.add_argument("--faces", type=int, default=4000000)
    ap.add_argument("--views", type=int, default=30)
    ap.add_argument("--width", type=int, default=1600)
    ap.add_argument("--height", type=int, default=1200)
    ap.add_argument("--json", help="write the figures here too")
    args = ap.parse_args()

    print(df_root(), flush=True)
    if not os.path.exists(os.path.join(args.scene, "mesh.ply")):
        synthesize(args.sml, args.scene, args.faces, args.views, args.width, args.height)
    os.makedirs(args.work, exist_ok=True)

    threads = "--threads %d" % args.threads
    configs = {"untiled": threads + " --tile-size 0"}
    for h in args.halos.split(","):
        configs["halo %s" % h] = "%s --tile-size %s --halo %s" % (threads, args.tile_size, h)
    names = list(configs)
    runs = {n: [] for n in names}
    stopped = {}
    load_before = uptime()
    print("uptime before: " + load_before, flush=True)
    for r in range(args.repeat):
        for name in names:
            if name in stopped:
                continue
            out = os.path.join(args.work, "%s-%d" % (name.replace(" ", ""), r + 1))
            run, wall, command = run_label(args.sml, args.scene, out, configs[name], args.max_seconds)
            if run is None:
                stopped[name] = wall
                print("run %d %s: stopped after %.0f s (--max-seconds): %s" % (r + 1, name, wall, " ".join(command)),
                      flush=True)
                continue
            runs[name].append(run)
            s = run["report"]["seconds"]
            print("run %d %s: wall %.2f s, coarse %.2f s, fine %.2f s, total %.2f s, peak %.0f MiB, CPU %.1f s; %s" %
                  (r + 1, name, wall, s["coarse"], s["fine"], s["total"], run["peak_kib"] / 1024.0, run["cpu"],
                   uptime()), flush=True)
    load_after = uptime()
    print("uptime after: " + load_after, flush=True)

    # The seen faces: an untiled run with --unseen void (its other labels are the untiled ones).
    void_out = os.path.join(args.work, "untiled-void")
    void_run, _, _ = run_label(args.sml, args.scene, void_out, configs["untiled"] + " --unseen void", args.max_seconds)
    if void_run is None:
        sys.exit("the --unseen void run was stopped")
    if not runs["untiled"]:
        sys.exit("no untiled run finished: nothing to compare with")

    reference = runs["untiled"][0]
    tiled = [n for n in names if n != "untiled" and runs[n]]
    command = [args.bench, "--scene", args.scene, "--reference", os.path.join(reference["out"], "labels.txt"),
               "--seen", os.path.join(void_out, "labels.txt"), "--tile-size", args.tile_size, "--json"] + \
              [os.path.join(runs[n][0]["out"], "labels.txt") for n in tiled]
    print(" ".join(command), flush=True)
    agreement = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
    bins = agreement["bins"]

    def med(name, f):
        return statistics.median(f(x) for x in runs[name])

    rb = reference["report"]["result"]
    figures = {"configs": configs, "repeat": args.repeat, "uptime_before": load_before, "uptime_after": load_after,
               "scene": args.scene, "faces": agreement["faces"], "seen_faces": agreement["seen_faces"],
               "tiling_plan": agreement["tiling"], "bins": bins, "stopped": stopped, "results": {}}
    for name in names:
        if not runs[name]:
            continue
        f = {"runs": len(runs[name]),
             "wall_seconds": med(name, lambda x: x["wall"]),
             "seconds": {s: med(name, lambda x, s=s: x["report"]["seconds"][s]) for s in STAGES},
             "peak_mib": med(name, lambda x: x["peak_kib"] / 1024.0),
             "cpu_seconds": med(name, lambda x: x["cpu"]),
             "runs_identical": all(filecmp.cmp(os.path.join(runs[name][0]["out"], "labels.txt"),
                                               os.path.join(x["out"], "labels.txt"), shallow=False)
                                   for x in runs[name]),
             "walls": [x["wall"] for x in runs[name]]}
        ra = runs[name][0]["report"]["result"]
        f["coarse_energy"] = ra["coarse"]["energy"]
        f["fine_energy"] = ra["fine"]["energy"]
        f["coarse_energy_ratio"] = ra["coarse"]["energy"] / rb["coarse"]["energy"]
        f["fine_energy_ratio"] = ra["fine"]["energy"] / rb["fine"]["energy"]
        if name != "untiled":
            t = ra["tiling"]
            f["tiling"] = {k: t[k] for k in ("tile_size", "halo", "seam_width", "tiles", "largest_tile",
                                             "largest_region", "seam_strips", "seam_batches")}
            for stage in ("coarse", "fine"):
                f[stage + "_steps"] = t[stage]["steps"] if t[stage] else None
            f["region_facets"] = t["coarse"]["steps"][0]["nodes"] if t["coarse"] else None  # the tiles step
            a = next(x for x in agreement["files"] if x["path"] == os.path.join(runs[name][0]["out"], "labels.txt"))
            f["agreement"] = a
        figures["results"][name] = f

    print()
    print("%d runs each, alternated; medians. Scene %s: %d facets (%d seen), tile plan %s" %
          (args.repeat, args.scene, agreement["faces"], agreement["seen_faces"], json.dumps(agreement["tiling"])))
    for name in names:
        print("  %-8s = %s" % (name, configs[name]))
    header = ("config", "wall s", "load", "data", "graph", "coarse", "prior", "fine", "write", "total", "peak MiB",
              "E coarse", "E fine", "agree #", "agree area", "seen #", "seen area", "worst bin (#, seen #)",
              "region facets")
    print(" | ".join(header))
    for name in names:
        if name in stopped and not runs[name]:
            print("%s | stopped after %.0f s (--max-seconds %.0f)" % (name, stopped[name], args.max_seconds))
            continue
        f = figures["results"][name]
        s = f["seconds"]
        row = [name, "%.2f" % f["wall_seconds"]] + ["%.2f" % s[k] for k in STAGES] + ["%.0f" % f["peak_mib"],
               "%.6f" % f["coarse_energy_ratio"], "%.6f" % f["fine_energy_ratio"]]
        if name == "untiled":
            row += ["-"] * 5 + ["-"]
        else:
            a = f["agreement"]
            wb = a["all"]["worst_bin_by_count"]
            ws = a["seen"]["worst_bin_by_count"]
            row += ["%.4f%%" % (100 * a["all"]["overall"]["by_count"]), "%.4f%%" % (100 * a["all"]["overall"]["by_area"]),
                    "%.4f%%" % (100 * a["seen"]["overall"]["by_count"]),
                    "%.4f%%" % (100 * a["seen"]["overall"]["by_area"]),
                    "%s: %.4f%%, %s: %.4f%%" % (wb, 100 * a["all"]["bins"][bins.index(wb)]["by_count"],
                                              ws, 100 * a["seen"]["bins"][bins.index(ws)]["by_count"]),
                    "%s (largest %d)" % (f["region_facets"], f["tiling"]["largest_region"])]
        print(" | ".join(row))
    print()
    print("agreement by seam distance (hops), by count / by area, all faces; then seen faces")
    print("config | " + " | ".join(bins))
    for name in tiled:
        a = figures["results"][name]["agreement"]
        for part in ("all", "seen"):
            print("%s %s | " % (name, part) + " | ".join(
                "%.3f / %.3f" % (100 * b["by_count"], 100 * b["by_area"]) for b in a[part]["bins"]))
    for name in names:
        if name in figures["results"]:
            f = figures["results"][name]
            print("%s: walls %s, runs identical: %s, CPU %.1f s" %
                  (name, ", ".join("%.2f" % w for w in f["walls"]), f["runs_identical"], f["cpu_seconds"]))
    print("uptime before: %s\nuptime after:  %s" % (load_before, load_after))
    print(df_root())
    if args.json:
        with open(args.json, "w") as out:
            json.dump(figures, out, indent=1)


if __name__ == "__main__":
    main()
