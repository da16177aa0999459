# SPDX-License-Identifier: GPL-3.0-or-later
"""unseen='void', face_visibility=True and vertex_labels=True give what
`sml label --unseen void --face-visibility --vertex-labels` gives."""

import filecmp

import numpy as np
import pytest

import sml
from conftest import load_likelihoods, program_labels, run_program


def test_void_view_counts_and_vertex_labels_are_the_programs(street, tmp_path):
    out = tmp_path / "program"
    run_program("label", "--scene", street, "--out", out, "--unseen", "void", "--face-visibility",
                "--vertex-labels")
    expected = program_labels(out)
    assert (expected == -1).any(), "the scene has unseen faces"

    # label_scene: the same files, byte for byte, and the arrays.
    r = sml.label_scene(str(street), out=str(tmp_path / "python"), unseen="void", face_visibility=True,
                        vertex_labels=True)
    for name in ("labeled.ply", "labeled.obj", "labeled.mtl", "labels.txt"):
        assert filecmp.cmp(out / name, tmp_path / "python" / name, shallow=False), name
    assert r.labels.tobytes() == expected.tobytes()
    assert r.view_count.dtype == np.uint32 and r.view_count.shape == r.labels.shape
    assert r.visible_area.dtype == np.float32 and r.visible_area.shape == r.labels.shape
    assert np.array_equal(r.labels == -1, r.view_count == 0)
    assert np.array_equal(r.view_count == 0, r.visible_area == 0)
    assert r.report["parameters"]["unseen"] == "void"
    assert r.report["result"]["faces_unseen"] == int((r.labels == -1).sum())

    # The data term's seen area is the visible area.
    scene = sml.read_scene(street)
    _, _, seen = sml.data_costs(scene.vertices, scene.faces, scene.views, scene.classes,
                                likelihoods=load_likelihoods(scene))
    assert seen.tobytes() == r.visible_area.tobytes()

    # label() on arrays: the same labels, counts and, in the order of the vertices given, vertex labels.
    a = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=load_likelihoods(scene),
                  unseen="void", face_visibility=True, vertex_labels=True)
    assert a.labels.tobytes() == expected.tobytes()
    assert a.view_count.tobytes() == r.view_count.tobytes()
    assert a.vertex_labels.dtype == np.int32 and a.vertex_labels.shape == (len(scene.vertices),)
    assert a.vertex_labels.tobytes() == r.vertex_labels.tobytes()

    # Without the keywords: nothing counted, every face labeled, the default labels on the seen faces.
    d = sml.label_scene(str(street))
    assert d.view_count is None and d.visible_area is None and d.vertex_labels is None
    assert (d.labels >= 0).all()
    seen_faces = expected >= 0
    assert np.array_equal(d.labels[seen_faces], expected[seen_faces])


def test_bad_unseen_keyword_is_named(street):
    with pytest.raises(Exception, match="unseen"):
        sml.label_scene(str(street), unseen="nothing")
