#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The real-scene table of doc/results.md: every method and prior of sml on a
real scene, scored two ways.

1. Against a hand annotation (SCENE/gt/<stem>.png, tools/real_scene/annotation.py):
   `sml evaluate` renders the labeled mesh into the annotated views and scores
   the pixels (per-class IoU, mean IoU in both conventions).
2. Against the views left out (no annotation needed): the views are split into
   F folds by their position in the COLMAP model (view i in fold i mod F); for
   each fold, the scene is labeled from the other views only, rendered into the
   fold's views and compared with the network's argmax there (pixels where the
   scores are all zero, the network's "no evidence", are void). The confusion
   matrices of all folds are summed before the IoUs are taken.

The scene needs its likelihoods (`sml segment --scene SCENE` writes them);
labeling from files gives the labels `sml label --images` gives (test
Segment_command.label_with_the_network_equals_segment_then_label_*).

  tools/real_scene/real_scene_table.py --sml build/demo/sml --scene SCENE --out DIR \
      [--up X Y Z] [--folds 3] [--methods argmax,none,local,gravity,global,robust,...]

Needs numpy, PIL, and COLMAP's `colmap model_converter` when SCENE/sparse is binary.
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

from left_out import fold_views, make_fold, write_argmax_views

METHODS = {
    "argmax": ["--method", "argmax"],
    "none": ["--prior", "none"],
    "local": ["--prior", "local"],
    "gravity": ["--prior", "gravity"],
    "global": ["--prior", "global"],
    "robust": ["--prior", "robust"],
    # issue 13's candidates (doc/results.md, "The prior table")
    "rounds5": ["--prior", "local", "--prior-rounds", "5"],
    "local_gravity": ["--prior", "local_gravity"],
    "local_gravity_rounds5": ["--prior", "local_gravity", "--prior-rounds", "5"],
    "robust_rounds5": ["--prior", "robust", "--prior-rounds", "5"],
}


def run(cmd, log):
    os.makedirs(os.path.dirname(log), exist_ok=True)
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit("failed (exit %d): %s\nsee %s" % (r.returncode, " ".join(cmd), log))


def read_classes(path):
    names = []
    for line in open(path):
        line = line.split("#", 1)[0].split()
        if line:
            names.append(line[1])
    return names


def text_model(scene, work):
    """cameras.txt and the (name, two lines) of each image of images.txt, in order."""
    sparse = os.path.join(scene, "sparse")
    if not os.path.exists(os.path.join(sparse, "images.txt")):
        txt = os.path.join(work, "sparse_txt")
        os.makedirs(txt, exist_ok=True)
        run(["colmap", "model_converter", "--input_path", sparse, "--output_path", txt, "--output_type", "TXT"],
            os.path.join(work, "model_converter.log"))
        sparse = txt
    lines = [l for l in open(os.path.join(sparse, "images.txt")) if not l.startswith("#")]
    images = []
    for i in range(0, len(lines) - 1, 2):
        name = lines[i].split()[9]
        images.append((name, lines[i], lines[i + 1]))
    return os.path.join(sparse, "cameras.txt"), images


def mesh_of(scene):
    for name in ("mesh.ply", "mesh.off", "mesh.obj"):
        if os.path.exists(os.path.join(scene, name)):
            return name
    sys.exit(scene + ": no mesh")


def confusion_of(evaluation_json):
    j = json.load(open(evaluation_json))
    m = j["pixels"] if "pixels" in j else j
    return np.array(m["confusion_matrix"]["counts"], dtype=np.int64), m


def scores(confusion):
    """Per-class IoU (None where the class is absent from both), both mean IoUs, accuracy."""
    tp = np.diag(confusion).astype(float)
    gt = confusion.sum(axis=1).astype(float)
    pred = confusion.sum(axis=0).astype(float)
    union = gt + pred - tp
    iou = [tp[c] / union[c] if union[c] > 0 else None for c in range(len(tp))]
    present = [v for v in iou if v is not None]
    in_gt = [iou[c] for c in range(len(tp)) if gt[c] > 0]
    total = confusion.sum()
    return {"iou": iou, "miou_present": float(np.mean(present)) if present else None,
            "miou_gt": float(np.mean(in_gt)) if in_gt else None,
            "accuracy": float(tp.sum() / total) if total else None, "pixels": int(total),
            "gt_pixels": gt.astype(int).tolist()}


def label(sml, scene, out, method, up, log):
    cmd = [sml, "--quiet", "label", "--scene", scene, "--out", out] + METHODS[method]
    if up:
        cmd += ["--up"] + [str(x) for x in up]
    run(cmd, log)


def evaluate(sml, scene, labels, out, log):
    run([sml, "--quiet", "evaluate", "--scene", scene, "--labels", labels, "--out", out, "--no-images"], log)
    return confusion_of(os.path.join(out, "evaluation.json"))[0]


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sml", required=True)
    p.add_argument("--scene", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--up", type=float, nargs=3)
    p.add_argument("--folds", type=int, default=3)
    p.add_argument("--methods", default=",".join(METHODS))
    a = p.parse_args(argv)
    methods = a.methods.split(",")
    scene = os.path.abspath(a.scene)
    sml = os.path.abspath(a.sml)
    os.makedirs(a.out, exist_ok=True)
    work = os.path.abspath(a.out)
    classes = read_classes(os.path.join(scene, "classes.txt"))
    mesh = mesh_of(scene)
    result = {"scene": scene, "up": a.up, "classes": classes, "methods": methods, "folds": a.folds}

    # 1. Against the hand annotation.
    if os.path.isdir(os.path.join(scene, "gt")):
        result["annotation"] = {}
        for m in methods:
            out = os.path.join(work, "full", m)
            label(sml, scene, out, m, a.up, out + ".label.log")
            c = evaluate(sml, scene, os.path.join(out, "labels.txt"), out + ".eval", out + ".eval.log")
            result["annotation"][m] = scores(c)
            print("annotation", m, json.dumps(result["annotation"][m]), flush=True)

    # 2. Against the network's argmax in the views left out.
    cameras, images = text_model(scene, work)
    argmax_dir = os.path.join(work, "argmax")
    write_argmax_views(scene, images, argmax_dir)
    pooled = {m: None for m in methods}
    for f in range(a.folds):
        left_out = fold_views(len(images), f, a.folds)
        fold = os.path.join(work, "fold%d" % f)
        reduced, scored = make_fold(scene, fold, mesh, cameras, images, left_out, argmax_dir)
        for m in methods:
            out = os.path.join(fold, m)
            label(sml, reduced, out, m, a.up, out + ".label.log")
            c = evaluate(sml, scored, os.path.join(out, "labels.txt"), out + ".eval", out + ".eval.log")
            pooled[m] = c if pooled[m] is None else pooled[m] + c
        print("fold", f, "left out", [images[i][0] for i in left_out], flush=True)
    result["left_out"] = {m: scores(pooled[m]) for m in methods}
    for m in methods:
        print("left out", m, json.dumps(result["left_out"][m]), flush=True)

    # The tables (markdown).
    def fmt(v):
        return "-" if v is None else "%.3f" % v

    lines = []
    for key, title in (("annotation", "hand annotation"), ("left_out", "left-out views vs the network's argmax")):
        if key not in result:
            continue
        lines.append("%s, pixels scored: %d" % (title, result[key][methods[0]]["pixels"]))
        lines.append("")
        lines.append("| method | " + " | ".join(classes) + " | mIoU (present) | mIoU (gt classes) | accuracy |")
        lines.append("|---|" + "---:|" * (len(classes) + 3))
        for m in methods:
            s = result[key][m]
            lines.append("| %s | %s | %s | %s | %s |" % (m, " | ".join(fmt(v) for v in s["iou"]),
                                                         fmt(s["miou_present"]), fmt(s["miou_gt"]),
                                                         fmt(s["accuracy"])))
        lines.append("")
    table = "\n".join(lines)
    print(table)
    json.dump(result, open(os.path.join(work, "real_scene_table.json"), "w"), indent=1)
    open(os.path.join(work, "real_scene_table.md"), "w").write(table + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
