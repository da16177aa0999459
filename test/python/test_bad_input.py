# SPDX-License-Identifier: GPL-3.0-or-later
"""Bad input raises sml.InputError (a ValueError) with the library's message; nothing is half-written."""

import re

import numpy as np
import pytest

import sml
from conftest import load_likelihoods


@pytest.fixture(scope="module")
def inputs(street):
    scene = sml.read_scene(street)
    return scene, load_likelihoods(scene)


def label(scene, **kw):
    args = dict(vertices=scene.vertices, faces=scene.faces, views=scene.views, classes=scene.classes)
    args.update(kw)
    return sml.label(args.pop("vertices"), args.pop("faces"), args.pop("views"), args.pop("classes"), **args)


def test_input_error_is_a_value_error():
    assert issubclass(sml.InputError, ValueError)


def test_likelihood_dtype(inputs):
    scene, arrays = inputs
    bad = [a.astype(np.float64) for a in arrays]
    with pytest.raises(sml.InputError, match=re.escape("likelihoods[0]: dtype float64, expected float32, float16 or uint8")):
        label(scene, likelihoods=bad)


def test_likelihood_shape(inputs):
    scene, arrays = inputs
    bad = [a[:, :, :2] for a in arrays]
    with pytest.raises(sml.InputError, match=re.escape("likelihoods[0]: shape (120, 160, 2), expected (H, W, 4)")):
        label(scene, likelihoods=bad)


def test_likelihood_nan(inputs):
    scene, arrays = inputs
    bad = [a.astype(np.float32) for a in arrays]
    bad[1][7, 5, 2] = np.nan
    with pytest.raises(sml.InputError,
                       match=re.escape("likelihoods[1]: value at pixel (x=5, y=7) class 2 is NaN, expected a finite score >= 0")):
        label(scene, likelihoods=bad)
    bad[1][7, 5, 2] = -1.0
    with pytest.raises(sml.InputError, match="is negative"):
        label(scene, likelihoods=bad)


def test_callable_returns_bad_array(inputs):
    scene, arrays = inputs
    with pytest.raises(sml.InputError, match=re.escape("likelihoods(2): shape (120, 160)")):
        label(scene, likelihoods=lambda i: arrays[i] if i != 2 else np.zeros((120, 160), np.float32))


def test_callable_raises(inputs):
    scene, _ = inputs

    def source(i):
        raise RuntimeError(f"no scores for view {i}")

    with pytest.raises(RuntimeError, match="no scores for view"):
        label(scene, likelihoods=source)


def test_view_size_mismatch(inputs):
    scene, arrays = inputs
    bad = list(arrays)
    bad[2] = np.zeros((100, 160, 4), np.uint8)
    with pytest.raises(sml.InputError, match=r"likelihoods: view 2 .*expected the same size or a uniform scaling"):
        label(scene, likelihoods=bad)


def test_number_of_arrays(inputs):
    scene, arrays = inputs
    with pytest.raises(sml.InputError, match=re.escape("likelihoods: 2 arrays for 3 views")):
        label(scene, likelihoods=arrays[:2])


def test_face_index_out_of_range(inputs):
    scene, arrays = inputs
    faces = scene.faces.copy()
    faces[10, 1] = len(scene.vertices) + 5
    with pytest.raises(sml.InputError,
                       match=re.escape(f"faces: row 10: vertex index {len(scene.vertices) + 5} out of range, "
                                       f"the mesh has {len(scene.vertices)} vertices")):
        label(scene, faces=faces, likelihoods=arrays)
    faces[10, 1] = -1
    with pytest.raises(sml.InputError, match="faces: row 10: vertex index -1 out of range"):
        label(scene, faces=faces, likelihoods=arrays)


def test_mesh_arrays_dtype_shape_nan(inputs):
    scene, arrays = inputs
    with pytest.raises(sml.InputError, match=re.escape("faces: dtype float64, expected an integer type")):
        label(scene, faces=scene.faces.astype(np.float64), likelihoods=arrays)
    with pytest.raises(sml.InputError, match=re.escape("vertices: shape")):
        label(scene, vertices=scene.vertices[:, :2], likelihoods=arrays)
    v = scene.vertices.copy()
    v[3, 0] = np.nan
    with pytest.raises(sml.InputError, match="vertices: row 3: coordinate is not a finite number"):
        label(scene, vertices=v, likelihoods=arrays)


def test_bad_cameras_and_classes(inputs):
    scene, arrays = inputs
    view = {"model": "PINHOLE", "width": 160, "height": 120, "params": [100.0, 80.0, 60.0],
            "qvec": [1, 0, 0, 0], "tvec": [0, 0, 0]}
    with pytest.raises(sml.InputError, match=re.escape("views[0]: camera model PINHOLE has 4 parameters, got 3")):
        label(scene, views=[view] * 3, likelihoods=arrays)
    view["model"] = "FISHEYE"
    with pytest.raises(sml.InputError, match="views\\[0\\]: camera model 'FISHEYE'"):
        label(scene, views=[view] * 3, likelihoods=arrays)
    with pytest.raises(sml.InputError, match="orientation 'sideways'"):
        label(scene, classes=[{"name": "ground", "orientation": "sideways"}], likelihoods=arrays)


def test_bad_options(inputs):
    scene, arrays = inputs
    with pytest.raises(TypeError, match="unexpected keyword argument 'priorr'"):
        label(scene, likelihoods=arrays, priorr="local")
    with pytest.raises(sml.InputError, match="prior: 'nope' is not a registered prior, expected one of local"):
        label(scene, likelihoods=arrays, prior="nope")
    with pytest.raises(sml.InputError, match="method: 'best', expected one of mrf, argmax"):
        label(scene, likelihoods=arrays, method="best")
    with pytest.raises(sml.InputError, match="max_sweeps"):
        label(scene, likelihoods=arrays, max_sweeps=0)


def test_bad_scene_and_nothing_written(street, tmp_path):
    with pytest.raises(sml.InputError, match="no_such_scene: "):
        sml.read_scene(str(tmp_path / "no_such_scene"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "labels.txt").write_text("old\n")
    scene = sml.read_scene(street)
    bad = [np.zeros((120, 160, 3), np.float32)] * 3
    with pytest.raises(sml.InputError):
        sml.label_scene(scene, out=str(out), likelihoods=bad)
    assert sorted(p.name for p in out.iterdir()) == ["labels.txt"]
    assert (out / "labels.txt").read_text() == "old\n"


def test_repeated_vertex_in_a_face(inputs):
    scene, arrays = inputs
    faces = scene.faces.copy()
    faces[4, 2] = faces[4, 0]
    with pytest.raises(sml.InputError, match=re.escape("faces: row 4: a vertex index is repeated")):
        label(scene, faces=faces, likelihoods=arrays)


def test_max_memory_refuses_a_job_over_the_bound(street, tmp_path):
    """label_scene(max_memory=...) is `sml label --max-memory`: refused before any work, nothing written."""
    with pytest.raises(MemoryError, match=r"this job needs about .* more than max_memory 1 MiB"):
        sml.label_scene(str(street), out=str(tmp_path / "out"), max_memory="1M")
    assert not (tmp_path / "out" / "labels.txt").exists()
    with pytest.raises(sml.InputError, match="max_memory"):
        sml.label_scene(str(street), max_memory="lots")
    assert sml.label_scene(str(street), max_memory=8 << 30).labels.shape[0] > 0
