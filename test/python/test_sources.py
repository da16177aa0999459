# SPDX-License-Identifier: GPL-3.0-or-later
"""The likelihood inputs: arrays, a callable, files, dict cameras; all give the same labels."""

import numpy as np
import pytest

import sml
from conftest import load_likelihoods


@pytest.fixture(scope="module")
def street_scene(street):
    scene = sml.read_scene(street)
    return scene, load_likelihoods(scene)


def test_read_scene_arrays(street_scene):
    scene, arrays = street_scene
    assert scene.vertices.dtype == np.float64 and scene.vertices.shape[1] == 3
    assert scene.faces.dtype == np.int32 and scene.faces.shape == (scene.num_faces, 3)
    assert scene.faces.min() >= 0 and scene.faces.max() < len(scene.vertices)
    assert [c.name for c in scene.classes][:2] == ["ground", "wall"]
    assert len(scene.views) == 3 and scene.views[0].camera.width == 160
    assert scene.origin.shape == (3,)
    assert scene.gt_faces is not None and scene.gt_faces.shape == (scene.num_faces,)
    assert arrays[0].shape == (120, 160, len(scene.classes))


def test_callable_equals_arrays_equals_files(street_scene):
    scene, arrays = street_scene
    args = (scene.vertices, scene.faces, scene.views, scene.classes)
    from_arrays = sml.label(*args, likelihoods=arrays, threads=2)
    calls = []

    def source(i):
        calls.append(i)
        return arrays[i]

    from_callable = sml.label(*args, likelihoods=source, threads=2)
    from_files = sml.label(*args)
    assert sorted(calls) == [0, 1, 2]
    assert from_callable.labels.tobytes() == from_arrays.labels.tobytes()
    assert from_files.labels.tobytes() == from_arrays.labels.tobytes()
    assert np.array_equal(from_callable.posteriors, from_arrays.posteriors)


def test_views_as_dicts_and_classes_as_names(street_scene):
    scene, arrays = street_scene
    reference = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays)
    views = []
    for v in scene.views:
        views.append({"model": v.camera.model, "width": v.camera.width, "height": v.camera.height,
                      "params": list(v.camera.params), "R": v.pose.R, "t": v.pose.t, "name": v.name})
    classes = [{"name": c.name, "rgb": c.rgb, "orientation": c.orientation} for c in scene.classes]
    r = sml.label(scene.vertices, scene.faces.astype(np.int64), views, classes, likelihoods=arrays)
    assert r.labels.tobytes() == reference.labels.tobytes()


def test_float_scores_and_non_contiguous_arrays(street_scene):
    scene, arrays = street_scene
    args = (scene.vertices, scene.faces, scene.views, scene.classes)
    floats = [a.astype(np.float32) for a in arrays]
    ref = sml.label(*args, likelihoods=floats)
    # A view of a larger array (not C-contiguous) gives the same labels as a compact copy.
    strided = [np.stack([f, f], axis=-1)[..., 0] for f in floats]
    assert not strided[0].flags["C_CONTIGUOUS"]
    assert np.array_equal(strided[0], floats[0])
    r = sml.label(*args, likelihoods=strided)
    assert r.labels.tobytes() == ref.labels.tobytes()
    halves = [f.astype(np.float16) for f in floats]
    assert sml.label(*args, likelihoods=halves).labels.shape == ref.labels.shape


def test_arrays_are_not_copied(street_scene):
    scene, arrays = street_scene
    import sys
    before = [sys.getrefcount(a) for a in arrays]
    seen = []

    def progress(stage, done, total):
        if stage == "data term" and not seen:
            seen.append([sys.getrefcount(a) for a in arrays])

    sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays, progress=progress)
    # During the run each array is referenced by the library's image (shared, not copied) ...
    assert all(d > b for d, b in zip(seen[0], before))
    # ... and released after it.
    assert [sys.getrefcount(a) for a in arrays] == before


def test_a_view_without_scores_is_skipped(street_scene):
    scene, arrays = street_scene
    r = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=[arrays[0], None, None])
    views = r.report["result"]["views"]
    assert [v["used"] for v in views] == [True, False, False]


def test_mesh_library_arrays(street_scene):
    trimesh = pytest.importorskip("trimesh", reason="python3-trimesh is not packaged for Debian 12")
    scene, arrays = street_scene
    mesh = trimesh.Trimesh(vertices=scene.vertices, faces=scene.faces, process=False)
    r = sml.label(mesh.vertices, mesh.faces, scene.views, scene.classes, likelihoods=arrays)
    ref = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays)
    assert r.labels.tobytes() == ref.labels.tobytes()


def test_pieces_for_own_mrf(street_scene):
    scene, arrays = street_scene
    args = (scene.vertices, scene.faces, scene.views, scene.classes)
    costs, posteriors, seen = sml.data_costs(*args, likelihoods=arrays)
    F, C = scene.num_faces, len(scene.classes)
    assert costs.shape == (F, C) and posteriors.shape == (F, C) and seen.shape == (F,)
    full = sml.label(*args, likelihoods=arrays)
    assert np.array_equal(posteriors, full.posteriors)
    argmax = sml.label(*args, likelihoods=arrays, method="argmax")
    seen_faces = seen > 0
    assert np.array_equal(argmax.labels[seen_faces], np.argmin(costs, axis=1)[seen_faces]) or \
        np.mean(argmax.labels[seen_faces] == np.argmin(costs, axis=1)[seen_faces]) > 0.99
    gravity = sml.prior_costs("gravity", scene.vertices, scene.faces, scene.classes, costs)
    assert gravity.shape == (F, C) and np.isfinite(gravity).all()
    assert sml.prior_costs("none", scene.vertices, scene.faces, scene.classes, costs).shape == (0, C)
    with pytest.raises(sml.InputError, match="needs the coarse labeling"):
        sml.prior_costs("local", scene.vertices, scene.faces, scene.classes, costs)
    local = sml.prior_costs("local", scene.vertices, scene.faces, scene.classes, costs,
                            coarse_labels=argmax.labels)
    assert local.shape == (F, C)
    face_ids, depth = sml.render(scene.vertices, scene.faces, scene.views[0])
    assert face_ids.shape == (120, 160) and depth.shape == (120, 160)
    assert face_ids.max() < F and face_ids.min() >= -1 and (face_ids >= 0).any()


def test_solve_potts_small_problem():
    # A chain of 4 nodes: the two ends prefer label 1, the middle weakly label 0;
    # strong edges make the whole chain take label 1.
    unary = np.array([[5.0, 0.0], [0.0, 0.5], [0.0, 0.5], [5.0, 0.0]])
    edges = np.array([[0, 1], [1, 2], [2, 3]])
    labels, energy, info = sml.solve_potts(unary, edges, np.full(3, 10.0))
    assert labels.tolist() == [1, 1, 1, 1] and energy == pytest.approx(1.0)
    labels, energy, _ = sml.solve_potts(unary, edges, np.zeros(3))
    assert labels.tolist() == [1, 0, 0, 1] and energy == pytest.approx(0.0)
    with pytest.raises(sml.InputError, match="edges: row 1: node 7 out of range"):
        sml.solve_potts(unary, np.array([[0, 1], [1, 7]]), np.ones(2))
    with pytest.raises(sml.InputError, match="weights"):
        sml.solve_potts(unary, edges, np.ones(2))


def test_synthesize_and_evaluate(tmp_path):
    summary = sml.synthesize(str(tmp_path / "s"), preset="fountain", faces=2000, views=2, width=64, height=48)
    assert summary["views"] == 2 and summary["faces"] > 1000
    scene = sml.read_scene(str(tmp_path / "s"))
    r = sml.label_scene(scene)
    ev = sml.evaluate(scene, r.labels)
    assert 0.0 <= ev["faces"]["accuracy"] <= 1.0
    assert "pixels" in ev


def test_open3d_mesh_arrays(street_scene):
    o3d = pytest.importorskip("open3d", reason="python3-open3d is not installed (optional; Debian 12 has it)")
    scene, arrays = street_scene
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(scene.vertices),
                                     o3d.utility.Vector3iVector(scene.faces.astype(np.int32)))
    r = sml.label(np.asarray(mesh.vertices), np.asarray(mesh.triangles), scene.views, scene.classes,
                  likelihoods=arrays)
    ref = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays)
    assert r.labels.tobytes() == ref.labels.tobytes()
