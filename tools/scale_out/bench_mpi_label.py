#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""One process against several (`mpirun -np P sml label`), end to end (doc/scale_out.md, "MPI").

Runs configurations of `sml label` on one scene in paired, alternated runs
(A B A B ...), REPEAT times each. A configuration is "NP:OPTIONS": NP 0 runs
the program alone, NP >= 1 under `mpirun --oversubscribe --allow-run-as-root
-np NP`; OPTIONS are the program's (global and label options). Every process
runs under /usr/bin/time, so the peak resident memory of each is known.
Prints, per configuration, the medians of the wall seconds (of the whole
command), of report.json's seconds (total, data_term, coarse, fine), of the
the CPU seconds (user + system) of all processes, of the largest and the sum
of the processes' peaks, then whether labels.txt and
labeled.ply are the same bytes as those of the first configuration with the
same options but --threads, and `uptime`
before and after. A benchmark printing numbers, not a test: the machine may
be shared.

  bench_mpi_label.py --sml BUILD/demo/sml --scene /tmp/s1m --repeat 2 \\
      --config "0:--threads 2" --config "2:--threads 1"
"""
import argparse
import filecmp
import json
import os
import shlex
import statistics
import subprocess
import tempfile
import time

from label_command import split_options, uptime


def run(sml, scene, out, np_, options, workdir, index):
    words = shlex.split(options)
    peaks = os.path.join(workdir, f"peaks{index}")
    if os.path.exists(peaks):
        os.remove(peaks)
    timed = ["/usr/bin/time", "-a", "-o", peaks, "-f", "%M %U %S"]
    program = timed + [sml]
    g, rest = split_options(words)
    command = program + g + ["label", "--scene", scene, "--out", out] + rest
    if np_ > 0:
        command = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np", str(np_)] + command
    t0 = time.monotonic()
    p = subprocess.run(command, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise SystemExit(f"failed ({p.returncode}): {' '.join(command)}\n{p.stderr[-2000:]}")
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    kib, cpu = [], []
    with open(peaks) as f:
        for line in f:
            words = line.split()
            if len(words) == 3 and words[0].isdigit():
                kib.append(int(words[0]))
                cpu.append(float(words[1]) + float(words[2]))
    return wall, report, kib, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--config", action="append", required=True, help="NP:OPTIONS (NP 0: without mpirun)")
    ap.add_argument("--json", help="also write the raw runs here")
    args = ap.parse_args()
    configs = []
    for c in args.config:
        np_, _, options = c.partition(":")
        configs.append((int(np_), options))
    def key(options):  # the label options without --threads: runs that must give the same bytes
        return split_options(options)[1]
    first_same = [next(j for j in range(len(configs)) if key(configs[j][1]) == key(configs[i][1]))
                  for i in range(len(configs))]
    before = uptime()
    runs = {i: [] for i in range(len(configs))}
    with tempfile.TemporaryDirectory(prefix="bench_mpi_") as work:
        outs = [os.path.join(work, f"out{i}") for i in range(len(configs))]
        same = {}
        for r in range(args.repeat):
            for i, (np_, options) in enumerate(configs):
                wall, report, kib, cpu = run(args.sml, args.scene, outs[i], np_, options, work, i)
                runs[i].append({"wall": wall, "seconds": report["seconds"], "peaks_kib": kib, "cpu": cpu,
                                "processes": report.get("processes", {}).get("count")})
                # Compared with the first configuration of the same options but --threads.
                j = first_same[i]
                if j != i:
                    same[i] = all(filecmp.cmp(os.path.join(outs[j], f), os.path.join(outs[i], f), shallow=False)
                                  for f in ("labels.txt", "labeled.ply"))
        after = uptime()
    med = statistics.median
    print(f"uptime before: {before}\nuptime after:  {after}")
    print("| processes | options | wall s | total s | load s | data term s | graph s | coarse s | prior s | fine s "
          "| write s | CPU s (all processes) | peak MiB (largest process) | peak MiB (sum) | outputs = first of the same options |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for i, (np_, options) in enumerate(configs):
        rs = runs[i]
        print(f"| {np_ if np_ else '1 (no mpirun)'} | `{options}` | {med(r['wall'] for r in rs):.2f} "
              + "".join(f"| {med(r['seconds'][k] for r in rs):.2f} "
                        for k in ("total", "load", "data_term", "graph", "coarse", "prior", "fine", "write")) +
              f"| {med(sum(r['cpu']) for r in rs):.1f} | {med(max(r['peaks_kib']) for r in rs) / 1024:.0f} | {med(sum(r['peaks_kib']) for r in rs) / 1024:.0f} "
              f"| {('yes' if same[i] else 'NO') if i in same else '-'} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"configs": configs, "runs": runs, "uptime": [before, after]}, f, indent=1)


if __name__ == "__main__":
    main()
