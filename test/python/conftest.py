# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared fixtures of the Python module's tests: small synthesized scenes (made
by the real `sml synth`) and the `sml label` program's outputs on them."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import sml

PROGRAM = os.environ.get("SML_PROGRAM", "")


def run_program(*args):
    """Runs the sml program; returns the completed process (check=True)."""
    if not PROGRAM or not os.path.exists(PROGRAM):
        pytest.skip("SML_PROGRAM is not set to the built sml program")
    return subprocess.run([PROGRAM, "-q", *map(str, args)], check=True, capture_output=True, text=True)


@pytest.fixture(scope="session")
def scene_dirs(tmp_path_factory):
    """One small scene per preset (5000 faces, 3 views of 160x120), made once."""
    root = tmp_path_factory.mktemp("scenes")
    made = {}

    def make(preset, faces=5000, views=3, width=160, height=120):
        key = (preset, faces, views, width, height)
        if key not in made:
            out = root / f"{preset}_{faces}_{views}_{width}x{height}"
            run_program("synth", "--preset", preset, "--faces", faces, "--views", views,
                        "--width", width, "--height", height, "--out", out)
            made[key] = out
        return made[key]

    return make


@pytest.fixture(scope="session")
def street(scene_dirs):
    return scene_dirs("street")


def load_likelihoods(scene):
    """The scene's likelihood files as numpy arrays, view order."""
    return [np.load(v.likelihood_path) for v in scene.views]


def program_labels(out_dir):
    return np.loadtxt(pathlib.Path(out_dir) / "labels.txt", dtype=np.int32).reshape(-1)
