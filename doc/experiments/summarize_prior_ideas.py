#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Tables of run_prior_ideas.sh (issue 13, candidate priors).

Reads RUNS/<preset>_d<difficulty>_s<seed>/<method>/{meta.json, report.json, eval/evaluation.json}
and prints, in Markdown:
  1. mean IoU (pixels) per method x (preset, difficulty), mean over the seeds [per seed];
  2. the paired differences against `local` (same scene), mean [min, max] and the seeds won;
  3. the seconds of the labeling (prior + fine solve, report.json) and the rounds of `rounds*` runs;
  4. the share of the oracle gap closed (mean over seeds of method - local, over oracle - local).
The numbers come from those JSON files only. --csv writes one row per run.
"""
import argparse
import csv
import json
import os
import statistics
import sys

PRESETS = ["street", "fountain", "courtyard", "failure"]


def read_run(d, with_meta):
    """meta.json (when asked), report.json and eval/evaluation.json of run folder d; None if one is missing."""
    names = (["meta.json"] if with_meta else []) + ["report.json", os.path.join("eval", "evaluation.json")]
    try:
        out = []
        for name in names:
            with open(os.path.join(d, name)) as f:
                out.append(json.load(f))
        return out
    except (OSError, ValueError):
        return None


def run_row(preset, difficulty, seed, method, label_args, rep, ev):
    """One CSV row: the run's scores and stage times; the re-estimation rounds, if any, from report.json."""
    rounds = rep["result"].get("prior_rounds", [])
    return {
        "preset": preset, "difficulty": difficulty, "seed": seed, "method": method, "label_args": label_args,
        "mean_iou": ev["mean_iou"], "face_mean_iou": ev.get("face_mean_iou"),
        "prior_seconds": rep["seconds"]["prior"], "fine_seconds": rep["seconds"]["fine"],
        "coarse_seconds": rep["seconds"]["coarse"], "total_seconds": rep["seconds"]["total"],
        "rounds": len(rounds) or 1,
        "round_changes": " ".join(str(r["faces_changed"]) for r in rounds),
        "round_energies": " ".join(f"{r['energy']:.1f}" for r in rounds),
        "faces": rep["result"]["faces"]}


def load(runs):
    rows = []
    for scene in sorted(os.listdir(runs)):
        for method in sorted(os.listdir(os.path.join(runs, scene))):
            run = read_run(os.path.join(runs, scene, method), True)
            if run is None:
                continue
            meta, rep, ev = run
            rows.append(run_row(meta["preset"], str(meta["difficulty"]), int(meta["seed"]), meta["method"],
                                meta["label_args"], rep, ev))
    return rows


def load_prior_table(root, methods):
    """Runs of run_prior_table.sh (root/<preset>_<level>_s<seed>/<method>/), same scenes, renamed
    local_per_cell -> local and oracle_per_cell -> oracle, so that its default and oracle runs serve
    as the baseline when the program's default labels are the same bytes (checked by the caller)."""
    rows = []
    for scene in sorted(os.listdir(root)):
        preset, level, seed = scene.rsplit("_", 2)
        for theirs, ours in methods.items():
            run = read_run(os.path.join(root, scene, theirs), False)
            if run is None:
                continue
            rep, ev = run
            rows.append(run_row(preset, level, int(seed[1:]), ours, "(run_prior_table.sh " + theirs + ")", rep, ev))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs")
    ap.add_argument("--csv")
    ap.add_argument("--base", default="local")
    ap.add_argument("--prior-table", help="run_prior_table.sh's runs folder: its local_per_cell and "
                    "oracle_per_cell runs become local and oracle where this folder has none")
    args = ap.parse_args()
    rows = load(args.runs)
    if args.prior_table:
        have = {(r["preset"], r["difficulty"], r["method"], r["seed"]) for r in rows}
        rows += [r for r in load_prior_table(args.prior_table, {"local_per_cell": "local", "oracle_per_cell": "oracle"})
                 if (r["preset"], r["difficulty"], r["method"], r["seed"]) not in have
                 and any(q["preset"] == r["preset"] and q["difficulty"] == r["difficulty"] and q["seed"] == r["seed"]
                         for q in rows)]
    if not rows:
        sys.exit("no finished runs under " + args.runs)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            for r in sorted(rows, key=lambda r: (r["difficulty"], r["preset"], r["seed"], r["method"])):
                w.writerow(r)
    by = {(r["preset"], r["difficulty"], r["method"], r["seed"]): r for r in rows}
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    order = [args.base, "oracle"]
    methods = [m for m in order if m in methods] + sorted(m for m in methods if m not in order)
    cols = [(p, d) for d in sorted({r["difficulty"] for r in rows}) for p in PRESETS
            if any(r["preset"] == p and r["difficulty"] == d for r in rows)]
    seeds = sorted({r["seed"] for r in rows})
    head = "| method | " + " | ".join(f"{p} {d}" for p, d in cols) + " |"
    sep = "|---" * (len(cols) + 1) + "|"

    def values(m, p, d, key="mean_iou"):
        return {s: by[(p, d, m, s)][key] for s in seeds if (p, d, m, s) in by}

    print("Mean IoU (pixels), mean over seeds [per seed]\n")
    print(head)
    print(sep)
    for m in methods:
        cells = []
        for p, d in cols:
            v = values(m, p, d)
            cells.append(f"{statistics.mean(v.values()):.4f} [" + ", ".join(f"{v[s]:.3f}" for s in sorted(v)) + "]"
                         if v else "")
        print(f"| {m} | " + " | ".join(cells) + " |")

    print(f"\nPaired differences against {args.base} (same scene): mean [min, max], seeds better\n")
    print(head)
    print(sep)
    for m in methods:
        if m == args.base:
            continue
        cells = []
        for p, d in cols:
            a, b = values(m, p, d), values(args.base, p, d)
            diff = [a[s] - b[s] for s in seeds if s in a and s in b]
            cells.append(f"{statistics.mean(diff):+.4f} [{min(diff):+.3f}, {max(diff):+.3f}] "
                         f"{sum(x > 0 for x in diff)}/{len(diff)}" if diff else "")
        print(f"| {m} - {args.base} | " + " | ".join(cells) + " |")

    print(f"\nShare of the oracle gap closed: mean(method - {args.base}) / mean(oracle - {args.base})\n")
    print(head)
    print(sep)
    for m in methods:
        if m in (args.base, "oracle"):
            continue
        cells = []
        for p, d in cols:
            a, b, o = values(m, p, d), values(args.base, p, d), values("oracle", p, d)
            common = [s for s in seeds if s in a and s in b and s in o]
            gap = sum(o[s] - b[s] for s in common)
            cells.append(f"{sum(a[s] - b[s] for s in common) / gap:+.0%}" if common and gap > 0 else "")
        print(f"| {m} | " + " | ".join(cells) + " |")

    print("\nSeconds (mean over scenes): prior, fine solve, whole labeling; rounds used [min, max]\n")
    print("| method | prior s | fine s | total s | rounds |")
    print("|---|---|---|---|---|")
    for m in methods:
        rs = [r for r in rows if r["method"] == m]
        print(f"| {m} | {statistics.mean(r['prior_seconds'] for r in rs):.3f} | "
              f"{statistics.mean(r['fine_seconds'] for r in rs):.3f} | "
              f"{statistics.mean(r['total_seconds'] for r in rs):.2f} | "
              f"{min(r['rounds'] for r in rs)}-{max(r['rounds'] for r in rs)} |")


if __name__ == "__main__":
    main()
