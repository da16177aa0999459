#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Face-level diagnosis of the local normal prior on one ablation scene (doc/results.md, "Diagnosis").

  diagnose_local_prior.py --sml BUILD/demo/sml --scene SCENE_DIR --runs RUNS_DIR [--cell-fraction 0.15]

RUNS_DIR is one scene's folder of run_ablation.sh (with coarse/, none/, local/, local_per_cell/,
oracle/ ... each holding labels.txt). The script

1. finds the faces that some view sees. Two `sml label` runs without any smoothing or prior
   (--prior none --mu1 0 --mu2 0 --mu3 0) take every face's argmin data cost; a face that no view
   sees has equal costs and keeps the solver's first label, class 0. The second run is on a copy
   of the scene whose likelihood channels and classes are in reverse order, where class 0 is the
   last class: a seen face gets the same class in both runs, an unseen one does not.
2. rebuilds, in numpy, the histograms of the local prior from the coarse labeling (coarse/
   labels.txt: the same problem as the pipeline's coarse stage) and from the ground truth, with
   the lattice and bins of src/priors/local_normal_prior.cpp (angles by atan2 here; a normal on
   a bin boundary may fall on the other side, which changes nothing measurable), and their
   per-class and per-cell costs;
3. prints, over the seen faces: the accuracy of every run, how often the prior alone (argmin
   of its cost) names the true class, and, where the coarse label is wrong, how often the prior
   prefers that wrong label to the true one (the prior learning the classifier's mistakes);
   the same split by the share of the prior's chosen class in the face's cell.
"""

import argparse
import os
import shutil
import subprocess
import sys

import numpy as np


def read_ply(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        nv = int(next(l for l in header if l.startswith("element vertex")).split()[-1])
        nf = int(next(l for l in header if l.startswith("element face")).split()[-1])
        assert "binary_little_endian" in header[1], "binary little-endian PLY expected"
        vprops = [l.split()[1] for l in header if l.startswith("property") and "list" not in l]
        assert vprops[:3] == ["double"] * 3, "double vertex coordinates expected"
        v = np.frombuffer(f.read(nv * 8 * len(vprops)), dtype="<f8").reshape(nv, len(vprops))[:, :3]
        rec = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
        faces = np.frombuffer(f.read(nf * rec.itemsize), dtype=rec)
        assert (faces["n"] == 3).all(), "triangles expected"
        return v, faces["i"]


def read_labels(path):
    return np.loadtxt(path, dtype=np.int64, comments="#")


def seen_faces(sml, scene, work):
    cache = os.path.join(work, "seen_faces.npy")
    if os.path.exists(cache):
        return np.load(cache)
    flat = ["--prior", "none", "--mu1", "0", "--mu2", "0", "--mu3", "0"]
    rev = os.path.join(work, "reversed_scene")
    shutil.rmtree(rev, ignore_errors=True)
    os.makedirs(os.path.join(rev, "likelihoods"))
    for name in ("mesh.ply", "sparse", "gt", "gt_faces.txt"):
        os.symlink(os.path.abspath(os.path.join(scene, name)), os.path.join(rev, name))
    lines = [l for l in open(os.path.join(scene, "classes.txt")) if l.strip() and not l.startswith("#")]
    n = len(lines)
    with open(os.path.join(rev, "classes.txt"), "w") as f:
        for k, l in enumerate(reversed(lines)):
            f.write(" ".join([str(k)] + l.split()[1:]) + "\n")
    for name in sorted(os.listdir(os.path.join(scene, "likelihoods"))):
        a = np.load(os.path.join(scene, "likelihoods", name))
        np.save(os.path.join(rev, "likelihoods", name), np.ascontiguousarray(a[..., ::-1]))
    labels = []
    for s, out in ((scene, "flat_a"), (rev, "flat_b")):
        subprocess.run([sml, "--quiet", "--threads", "2", "label", "--scene", s, "--out", os.path.join(work, out)] + flat,
                       check=True)
        labels.append(read_labels(os.path.join(work, out, "labels.txt")))
    seen = labels[0] == (n - 1 - labels[1])
    np.save(cache, seen)
    shutil.rmtree(rev)
    for out in ("flat_a", "flat_b"):
        shutil.rmtree(os.path.join(work, out))
    return seen


def local_costs(normals, centroids, labels, C, fraction, A=16, I=8, eps=1e-3):
    lo, hi = centroids.min(0), centroids.max(0)
    d = fraction * (hi - lo).max()
    dims = np.floor((hi - lo) / d).astype(np.int64) + 1
    q = np.minimum(np.maximum(((centroids - lo) / d).astype(np.int64), 0), dims - 1)
    key = (q[:, 2] * dims[1] + q[:, 1]) * dims[0] + q[:, 0]
    cells, cell = np.unique(key, return_inverse=True)
    az = np.arctan2(normals[:, 1], normals[:, 0])
    inc = np.arctan2(np.hypot(normals[:, 0], normals[:, 1]), normals[:, 2])
    ab = np.clip(np.floor((az + np.pi) / (2 * np.pi) * A).astype(np.int64), 0, A - 1)
    ib = np.clip(np.floor(inc / np.pi * I).astype(np.int64), 0, I - 1)
    K = len(cells)
    haz = np.zeros((K, C, A))
    hin = np.zeros((K, C, I))
    ok = labels >= 0
    np.add.at(haz, (cell[ok], labels[ok], ab[ok]), 1)
    np.add.at(hin, (cell[ok], labels[ok], ib[ok]), 1)
    n_kl = haz.sum(2)                       # K x C
    n_k = n_kl.sum(1, keepdims=True)        # K x 1
    with np.errstate(divide="ignore", invalid="ignore"):
        cls = np.arange(C)[None, :]
        pa = haz[cell[:, None], cls, ab[:, None]] / n_kl[cell]
        pi = hin[cell[:, None], cls, ib[:, None]] / n_kl[cell]
        per_class = pa * pi
        per_cell = per_class * n_kl[cell] / n_k[cell]
    cap = -np.log(eps)
    to_cost = lambda p: np.minimum(cap, -np.log(np.maximum(np.nan_to_num(p, nan=0.0), 1e-300)))
    with np.errstate(divide="ignore", invalid="ignore"):
        share = n_kl[cell] / n_k[cell]        # share of each class in the face's cell
    return to_cost(per_class), to_cost(per_cell), share, d


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--cell-fraction", type=float, default=0.15)
    ap.add_argument("--json", help="also write the key numbers to this file")
    args = ap.parse_args()
    summary = {}

    v, tri = read_ply(os.path.join(args.scene, "mesh.ply"))
    p0, p1, p2 = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    normals = np.cross(p1 - p0, p2 - p0)
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    centroids = (p0 + p1 + p2) / 3
    gt = read_labels(os.path.join(args.scene, "gt_faces.txt"))
    names = [l.split()[1] for l in open(os.path.join(args.scene, "classes.txt")) if l.strip() and not l.startswith("#")]
    C = len(names)
    seen = seen_faces(args.sml, args.scene, args.runs)
    print(f"faces {len(gt)}, seen by some view {seen.sum()} ({seen.mean():.1%})")
    summary["seen_fraction"] = float(seen.mean())
    print("seen faces per class (gt): " + ", ".join(f"{n} {np.sum(seen & (gt == k))}" for k, n in enumerate(names)))

    runs = {}
    for m in ("argmax", "coarse", "none", "local", "local_per_cell", "gravity", "global", "oracle", "oracle_per_cell"):
        path = os.path.join(args.runs, m, "labels.txt")
        if os.path.exists(path):
            runs[m] = read_labels(path)
    print("\nface accuracy over the seen faces, per-class recall (" + ", ".join(names) + "), and accuracy over the "
          "unseen faces (labelled by the neighbours and the prior only):")
    for m, lab in runs.items():
        rec = [np.mean(lab[seen & (gt == k)] == k) for k in range(C)]
        unseen_acc = np.mean(lab[~seen] == gt[~seen]) if (~seen).any() else float("nan")
        print(f"  {m:16s} acc {np.mean(lab[seen] == gt[seen]):.4f}  recall " + " ".join(f"{r:.3f}" for r in rec) +
              f"  unseen acc {unseen_acc:.3f}")
        summary[f"seen_accuracy_{m}"] = float(np.mean(lab[seen] == gt[seen]))
        summary[f"unseen_accuracy_{m}"] = float(unseen_acc)

    coarse = runs["coarse"]
    cc_class, cc_cell, share, d = local_costs(normals, centroids, coarse, C, args.cell_fraction)
    gc_class, gc_cell, gshare, _ = local_costs(normals, centroids, gt, C, args.cell_fraction)
    # The pipeline counts every face in the histograms, also the faces no view sees, whose coarse
    # label is only copied from their neighbours; this variant leaves them out (label -1).
    sc_class, sc_cell, _, _ = local_costs(normals, centroids, np.where(seen, coarse, -1), C, args.cell_fraction)
    print(f"\ncell size {d:.2f} (fraction {args.cell_fraction})")
    wrong = seen & (coarse != gt)
    idx = np.arange(len(gt))
    print(f"coarse labeling wrong on {wrong.sum()} seen faces ({wrong.sum() / seen.sum():.1%})")
    summary["coarse_error_rate"] = float(wrong.sum() / seen.sum())
    print("\nprior alone (argmin of its cost) vs the truth, over the seen faces; and where the coarse label is wrong,")
    print("how often the prior costs the wrong coarse label less than the true label (it has learned the mistake):")
    for name, cost in (("coarse per-class", cc_class), ("coarse per-cell", cc_cell),
                       ("seen coarse per-class", sc_class), ("seen coarse per-cell", sc_cell),
                       ("gt per-class (oracle)", gc_class), ("gt per-cell (oracle)", gc_cell)):
        am = np.argmin(cost, axis=1)
        learned = cost[idx, coarse] < cost[idx, gt]
        margin = (cost[idx, gt] - cost[idx, coarse])[wrong]
        key = name.replace(" (oracle)", "").replace(" ", "_").replace("-", "_")
        summary[f"prior_argmin_truth_{key}"] = float(np.mean(am[seen] == gt[seen]))
        summary[f"learned_mistake_{key}"] = float(np.mean(learned[wrong]))
        print(f"  {name:22s} argmin = truth {np.mean(am[seen] == gt[seen]):.3f}; on coarse errors: prefers the wrong "
              f"label {np.mean(learned[wrong]):.3f}, median cost(true) - cost(wrong) {np.median(margin):+.2f}")

    print("\nper-class costs from the coarse labeling: where the prior's argmin is a minority class of the cell")
    am = np.argmin(cc_class, axis=1)
    am_share = share[idx, am]
    for lo_s, hi_s in ((0, 0.02), (0.02, 0.1), (0.1, 0.3), (0.3, 1.01)):
        sel = seen & (am_share >= lo_s) & (am_share < hi_s)
        if sel.sum():
            print(f"  share of the argmin class in the cell [{lo_s:.2f}, {hi_s:.2f}): {sel.sum():7d} seen faces, "
                  f"argmin = truth {np.mean(am[sel] == gt[sel]):.3f}")
    minority = seen & (am_share < 0.10)
    summary["per_class_argmin_minority_fraction"] = float(minority.sum() / seen.sum())
    summary["per_class_argmin_minority_truth"] = float(np.mean(am[minority] == gt[minority])) if minority.any() else None
    print("\ncoarse labeling confusion over the seen faces (rows gt, columns coarse label):")
    print("            " + " ".join(f"{n[:10]:>10s}" for n in names))
    for g in range(C):
        print(f"  {names[g][:10]:10s}" + " ".join(f"{np.sum(seen & (gt == g) & (coarse == p)):10d}" for p in range(C)))
    for m in ("none", "local", "local_per_cell"):
        if m in runs:
            lab = runs[m]
            print(f"\n{m}: confusion over the seen faces (rows gt, columns label):")
            for g in range(C):
                print(f"  {names[g][:10]:10s}" + " ".join(f"{np.sum(seen & (gt == g) & (lab == p)):10d}" for p in range(C)))
    if args.json:
        import json
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    sys.exit(main())
