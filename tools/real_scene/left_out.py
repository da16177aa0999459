# SPDX-License-Identifier: GPL-3.0-or-later
"""The left-out folds of the real-scene table (real_scene_table.py), shared with
doc/experiments/run_mu1_selection.py.

The views of a scene are split into F folds by their position in the model (view i
in fold i mod F). For each fold, make_fold() writes two scenes of symbolic links:
the reduced scene (every view but the fold's, to label from) and the scoring scene
(every camera, with gt/ only for the fold's views: the network's argmax there, as
written by write_argmax_views()). Labeling the reduced scene and evaluating its
labels on the scoring scene compares the labeling with the views it did not see.
"""

import os
import shutil

import numpy as np
from PIL import Image


def link(src, dst):
    os.symlink(os.path.abspath(src), dst)


def argmax_png(npy, png):
    """The argmax of one view's likelihoods (H x W x C); 255 (void) where the scores are all zero."""
    scores = np.load(npy, mmap_mode="r")
    best = np.argmax(scores, axis=2).astype(np.uint8)
    best[np.asarray(scores, dtype=np.float32).sum(axis=2) <= 0] = 255
    Image.fromarray(best).save(png)


def write_argmax_views(scene, images, argmax_dir):
    """argmax_dir/<stem>.png for every view of images (text_model()'s list), unless it exists."""
    os.makedirs(argmax_dir, exist_ok=True)
    for name, _, _ in images:
        stem = os.path.splitext(name)[0]
        png = os.path.join(argmax_dir, stem + ".png")
        if not os.path.exists(png):
            os.makedirs(os.path.dirname(png), exist_ok=True)
            argmax_png(os.path.join(scene, "likelihoods", stem + ".npy"), png)


def fold_views(n_images, f, folds):
    """The positions of the views fold f leaves out."""
    return [i for i in range(n_images) if i % folds == f]


def make_fold(scene, fold, mesh, cameras, images, left_out, argmax_dir):
    """Writes fold/scene (the views not in left_out) and fold/eval_scene (every camera, gt of
    the views in left_out from argmax_dir), removing fold first; returns both paths."""
    shutil.rmtree(fold, ignore_errors=True)
    reduced, scored = os.path.join(fold, "scene"), os.path.join(fold, "eval_scene")
    for d in (reduced, scored):
        os.makedirs(os.path.join(d, "sparse"))
        link(os.path.join(scene, "classes.txt"), os.path.join(d, "classes.txt"))
        link(os.path.join(scene, mesh), os.path.join(d, mesh))
    link(os.path.join(scene, "likelihoods"), os.path.join(reduced, "likelihoods"))
    shutil.copy(cameras, os.path.join(reduced, "sparse", "cameras.txt"))
    with open(os.path.join(reduced, "sparse", "images.txt"), "w") as out:
        for i, (_, l1, l2) in enumerate(images):
            if i not in left_out:
                out.write(l1 + l2)
    # The scoring scene: every view (the renderer needs the cameras), gt only for the views left out.
    shutil.copy(cameras, os.path.join(scored, "sparse", "cameras.txt"))
    with open(os.path.join(scored, "sparse", "images.txt"), "w") as out:
        for _, l1, l2 in images:
            out.write(l1 + l2)
    link(os.path.join(scene, "likelihoods"), os.path.join(scored, "likelihoods"))
    for i in left_out:
        stem = os.path.splitext(images[i][0])[0]
        dst = os.path.join(scored, "gt", stem + ".png")
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        link(os.path.join(argmax_dir, stem + ".png"), dst)
    return reduced, scored
