# SPDX-License-Identifier: GPL-3.0-or-later
"""Calibrates and measures the synthesizer's difficulty levels (doc/synthesizer.md, "Harder scenes").

  calibrate_levels.py calibrate [--presets ...] [--targets 0.70 0.55] [--seed 1]
      finds by secant steps, per preset, the --confusion factor whose argmax pixel accuracy (synth.json,
      the likelihood argmax against gt/ over the labelled pixels) is each target; writes
      doc/experiments/level_calibration.csv.
  calibrate_levels.py measure [--presets ...] [--seeds 1 2 3]
      synthesizes every preset at --level base, hard and harder for every seed and writes
      the pixel and face accuracies to doc/experiments/levels.csv (the scenes of
      run_prior_table.sh under --scenes are read instead when they exist).

Scenes: --faces 200000 --views 10 --width 800 --height 600 (the ablation's size) unless told.
Each scene is written to a temporary folder and deleted; only synth.json is read.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def synth(args, preset, seed, extra):
    """Runs sml synth and returns its synth.json."""
    tmp = tempfile.mkdtemp(prefix="sml-level-")
    try:
        out = os.path.join(tmp, "scene")
        cmd = [args.sml, "--quiet", "--threads", str(args.threads), "synth", "--preset", preset, "--seed", str(seed),
               "--faces", str(args.faces), "--views", str(args.views), "--width", str(args.width),
               "--height", str(args.height), "--out", out] + extra
        subprocess.run(cmd, check=True)
        with open(os.path.join(out, "synth.json")) as f:
            return json.load(f)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def calibrate(args):
    rows = []
    for preset in args.presets:
        cache = {}

        def accuracy(c):
            c = round(c, 3)
            if c not in cache:
                j = synth(args, preset, args.seed, ["--confusion", f"{c:g}"])
                cache[c] = (j["argmax_pixel_accuracy"], j["argmax_face_accuracy"])
                print(f"{preset}: confusion {c:g} -> pixel {cache[c][0]:.4f} face {cache[c][1]:.4f}", flush=True)
            return cache[c][0]

        accuracy(1.0)
        for target in args.targets:
            # Secant steps on the two measured factors closest to the target (the accuracy falls
            # smoothly and monotonically with the factor), kept within [0, max].
            for _ in range(args.steps):
                pts = sorted(cache.items(), key=lambda kv: abs(kv[1][0] - target))
                if abs(pts[0][1][0] - target) < args.tolerance:
                    break
                if len(pts) == 1:
                    nxt = pts[0][0] + 1.0
                else:
                    (c0, (a0, _)), (c1, (a1, _)) = pts[0], pts[1]
                    nxt = c0 + (target - a0) * (c1 - c0) / (a1 - a0) if a1 != a0 else c0 + 0.5
                accuracy(min(max(nxt, 0.0), args.max_confusion))
            c, (a, fa) = min(cache.items(), key=lambda kv: abs(kv[1][0] - target))
            rows.append([preset, target, c, a, fa])
            print(f"{preset}: target {target}: confusion {c:g} (pixel {a:.4f}, face {fa:.4f})", flush=True)
    path = os.path.join(REPO, "doc/experiments/level_calibration.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "target_pixel_accuracy", "confusion", "pixel_accuracy", "face_accuracy"])
        for r in rows:
            w.writerow([r[0], r[1], f"{r[2]:g}", f"{r[3]:.4f}", f"{r[4]:.4f}"])
    print("wrote", path)


def measure(args):
    rows = []
    for preset in args.presets:
        for level in ["base", "hard", "harder"]:
            for seed in args.seeds:
                # The scenes of run_prior_table.sh when they exist (same command), else a new one.
                name = (f"{preset}" + ("" if level == "base" else f"_{level}") +
                        f"_f{args.faces}_v{args.views}_{args.width}x{args.height}_s{seed}")
                found = os.path.join(args.scenes, name, "synth.json") if args.scenes else ""
                if found and os.path.exists(found):
                    with open(found) as f:
                        j = json.load(f)
                else:
                    j = synth(args, preset, seed, ["--level", level])
                rows.append([preset, level, seed, j["parameters"]["confusion"], j["argmax_pixel_accuracy"],
                             j["argmax_face_accuracy"]])
                print(preset, level, seed, f"confusion {j['parameters']['confusion']}",
                      f"pixel {j['argmax_pixel_accuracy']:.4f} face {j['argmax_face_accuracy']:.4f}", flush=True)
    path = os.path.join(REPO, "doc/experiments/levels.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "level", "seed", "confusion", "pixel_accuracy", "face_accuracy"])
        for r in rows:
            w.writerow([r[0], r[1], r[2], r[3], f"{r[4]:.4f}", f"{r[5]:.4f}"])
    print("wrote", path)
    print("\n| preset | level | confusion | pixel accuracy (seeds) | face accuracy (seeds) |\n|---|---|---|---|---|")
    for preset in args.presets:
        for level in ["base", "hard", "harder"]:
            rs = [r for r in rows if r[0] == preset and r[1] == level]
            pix = " ".join(f"{r[4]:.3f}" for r in rs)
            face = " ".join(f"{r[5]:.3f}" for r in rs)
            print(f"| {preset} | {level} | {rs[0][3]:g} | {pix} | {face} |")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=["calibrate", "measure"])
    p.add_argument("--sml", default=os.path.join(REPO, "build-exp/demo/sml"))
    p.add_argument("--presets", nargs="+", default=["street", "fountain", "courtyard", "failure"])
    p.add_argument("--targets", nargs="+", type=float, default=[0.70, 0.55])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    p.add_argument("--faces", type=int, default=200000)
    p.add_argument("--views", type=int, default=10)
    p.add_argument("--width", type=int, default=800)
    p.add_argument("--height", type=int, default=600)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--scenes", default="/tmp/sml-experiments/scenes",
                   help="measure: read synth.json of the scenes of run_prior_table.sh found here")
    p.add_argument("--steps", type=int, default=6)
    p.add_argument("--tolerance", type=float, default=0.005)
    p.add_argument("--max-confusion", type=float, default=6.0)
    args = p.parse_args()
    if not os.access(args.sml, os.X_OK):
        sys.exit(f"no sml program at {args.sml} (--sml)")
    calibrate(args) if args.mode == "calibrate" else measure(args)


if __name__ == "__main__":
    main()
