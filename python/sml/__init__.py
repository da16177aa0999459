# SPDX-License-Identifier: GPL-3.0-or-later
"""sml: semantic mesh labeling (Romanoni & Matteucci, 3DV 2018) for Python scripts.

numpy in, numpy out, the same pipeline as the ``sml`` program (doc/python.md):

    import sml
    scene = sml.read_scene("scene_folder")
    result = sml.label(scene.vertices, scene.faces, scene.views, scene.classes,
                       likelihoods=[scores_of_view_0, scores_of_view_1, ...], prior="local")
    result.labels      # (F,) int32
    result.posteriors  # (F, C) float32

Bad input raises sml.InputError (a ValueError) with the library's message.
"""

import functools as _functools
import sys as _sys

from ._sml import (  # noqa: F401
    Camera,
    ClassInfo,
    InputError,
    OutputError,
    Pose,
    Result,
    Scene,
    View,
    data_costs as _data_costs,
    default_options,
    evaluate,
    label as _label,
    label_scene as _label_scene,
    prior_costs,
    priors,
    read_scene,
    render,
    solve_potts,
    synthesize,
    write_labeled_ply,
)

__all__ = [
    "Camera", "ClassInfo", "InputError", "OutputError", "Pose", "Result", "Scene", "View",
    "data_costs", "default_options", "evaluate", "label", "label_scene", "prior_costs", "priors",
    "read_scene", "render", "solve_potts", "synthesize", "write_labeled_ply",
]


class _Stage_printer:
    """progress=True without tqdm: one line per stage on stderr."""

    def __call__(self, stage, done, total):
        if stage in ("data term", "sweep"):
            if done == total:
                print(f"[sml] {stage}: {done}/{total}", file=_sys.stderr)
        else:
            print(f"[sml] {stage} done", file=_sys.stderr)


class _Tqdm_progress:
    """progress=True with tqdm installed: a bar for the views, one line per stage."""

    def __init__(self, tqdm):
        self._tqdm = tqdm
        self._bar = None

    def __call__(self, stage, done, total):
        if stage == "data term":
            if self._bar is None:
                self._bar = self._tqdm(total=total, desc="sml data term", unit="view")
            self._bar.n = done
            self._bar.refresh()
            if done == total:
                self._bar.close()
                self._bar = None
        elif stage != "sweep":
            self._tqdm.write(f"[sml] {stage} done", file=_sys.stderr)


def _progress_of(options):
    progress = options.get("progress")
    if progress is True:
        try:
            from tqdm import tqdm
            options["progress"] = _Tqdm_progress(tqdm)
        except ImportError:
            options["progress"] = _Stage_printer()
    elif progress is False:
        options["progress"] = None
    return options


@_functools.wraps(_label)
def label(vertices, faces, views, classes, *, likelihoods=None, ground_truth=None, **options):
    return _label(vertices, faces, views, classes, likelihoods=likelihoods, ground_truth=ground_truth,
                  **_progress_of(options))


@_functools.wraps(_label_scene)
def label_scene(scene, *, out=None, likelihoods=None, cameras=None, classes=None, **options):
    return _label_scene(scene, out=out, likelihoods=likelihoods, cameras=cameras, classes=classes,
                        **_progress_of(options))


@_functools.wraps(_data_costs)
def data_costs(vertices, faces, views, classes, *, likelihoods=None, **options):
    return _data_costs(vertices, faces, views, classes, likelihoods=likelihoods, **_progress_of(options))
