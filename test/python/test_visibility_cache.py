# SPDX-License-Identifier: GPL-3.0-or-later
"""visibility_cache= (`sml label --visibility-cache`): the same labels and
posteriors as without it, views read back on a second run, a moved vertex
recomputes every view, a folder that cannot be written raises OutputError."""

import json
import pathlib

import numpy as np
import pytest

import sml
from conftest import load_likelihoods, run_program


def cache_counts(result):
    return result.report["result"]["visibility_cache"]


def test_cached_label_equals_uncached_and_reads_back(street, tmp_path):
    scene = sml.read_scene(street)
    likelihoods = load_likelihoods(scene)
    plain = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods)
    assert plain.report["result"]["visibility_cache"] is None

    cache = tmp_path / "made" / "cache"  # a pathlib.Path, created when missing
    first = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                      visibility_cache=cache)
    assert cache.is_dir()
    assert cache_counts(first)["missing"] == len(scene.views)
    assert first.report["parameters"]["visibility_cache"] == str(cache)
    second = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                       visibility_cache=str(cache), mu2=0.5)
    assert cache_counts(second)["views_from_cache"] == len(scene.views)
    again_plain = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                            mu2=0.5)
    for a, b in ((plain, first), (again_plain, second)):
        assert a.labels.tobytes() == b.labels.tobytes()
        assert a.posteriors.tobytes() == b.posteriors.tobytes()
        assert a.energy == b.energy

    # data_costs: the same bits, from the cache.
    costs = sml.data_costs(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods)
    cached = sml.data_costs(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                            visibility_cache=cache)
    for a, b in zip(costs, cached):
        assert a.tobytes() == b.tobytes()


def test_a_moved_vertex_recomputes_every_view(street, tmp_path):
    scene = sml.read_scene(street)
    likelihoods = load_likelihoods(scene)
    cache = tmp_path / "cache"
    sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
              visibility_cache=cache)
    moved = np.array(scene.vertices, dtype=np.float64, copy=True)
    moved[int(scene.faces[0][0])] += 1e-3
    cached = sml.label(moved, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                       visibility_cache=cache)
    counts = cache_counts(cached)
    assert counts["stale"] == len(scene.views)
    assert counts["views_from_cache"] == 0
    plain = sml.label(moved, scene.faces, scene.views, scene.classes, likelihoods=likelihoods)
    assert plain.posteriors.tobytes() == cached.posteriors.tobytes()
    assert cache_counts(sml.label(moved, scene.faces, scene.views, scene.classes, likelihoods=likelihoods,
                                  visibility_cache=cache))["views_from_cache"] == len(scene.views)


def test_label_scene_shares_the_programs_cache(street, tmp_path):
    cache = tmp_path / "cache"
    out = tmp_path / "program"
    run_program("label", "--scene", street, "--out", out, "--visibility-cache", cache)
    result = sml.label_scene(str(street), visibility_cache=cache)
    assert cache_counts(result)["views_from_cache"] == 3
    expected = np.loadtxt(out / "labels.txt", dtype=np.int32).reshape(-1)
    assert result.labels.tobytes() == expected.tobytes()
    report = json.loads((out / "report.json").read_text())
    assert report["result"]["visibility_cache"]["missing"] == 3


def test_a_folder_that_cannot_be_written_raises_output_error(street, tmp_path):
    scene = sml.read_scene(street)
    (tmp_path / "a_file").write_text("x")
    bad = tmp_path / "a_file" / "cache"
    with pytest.raises(sml.OutputError, match="visibility cache folder"):
        sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=load_likelihoods(scene),
                  visibility_cache=bad)
    assert sml.default_options()["visibility_cache"] is None
