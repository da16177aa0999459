# SPDX-License-Identifier: GPL-3.0-or-later
"""A mesh that reading repairs (issue 17): label_scene's report carries
input_repairs as the program's report.json does, and Scene.vertices / faces
(the mesh as labeled) map back to the file's vertices and faces through
Scene.input_vertex and Scene.input_faces, as labeled.ply writes them."""

import json
import shutil

import numpy as np

import sml
from conftest import program_labels, run_program


def read_ply_ascii(path):
    lines = path.read_text().split("\n")
    end = lines.index("end_header")
    nv = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
    nf = int(next(l for l in lines if l.startswith("element face")).split()[2])
    v = np.array([[float(x) for x in l.split()] for l in lines[end + 1:end + 1 + nv]])
    f = np.array([[int(x) for x in l.split()[1:]] for l in lines[end + 1 + nv:end + 1 + nv + nf]])
    return v, f


def write_ply_ascii(path, v, f):
    with open(path, "w") as out:
        out.write(f"ply\nformat ascii 1.0\nelement vertex {len(v)}\nproperty double x\nproperty double y\n"
                  f"property double z\nelement face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
        for p in v:
            out.write("%.17g %.17g %.17g\n" % tuple(p))
        for t in f:
            out.write("3 %d %d %d\n" % tuple(t))


def troubled_scene(street, tmp_path):
    """The street scene with two fins on the edge (a, b) of face 0 (a non-manifold edge) and a bow-tie."""
    scene = tmp_path / "troubled"
    shutil.copytree(street, scene)
    (scene / "gt_faces.txt").unlink()
    s = sml.read_scene(street)
    v = s.vertices + s.origin
    f = s.faces.astype(np.int64)
    a, b = f[0, 0], f[0, 1]
    extra = v[a] + np.array([[0.1, 0.2, 0.5], [-0.1, 0.3, 0.6], [0, 0, 2], [1, 0, 2], [1, 1, 2], [-1, 0, 2],
                             [-1, -1, 2]])
    n = len(v)
    v = np.vstack([v, extra])
    f = np.vstack([f, [[a, b, n], [b, a, n + 1], [n + 2, n + 3, n + 4], [n + 2, n + 5, n + 6]]])
    write_ply_ascii(scene / "mesh.ply", v, f)
    return scene


def test_label_scene_reports_input_repairs_as_the_program_does(street, tmp_path):
    scene = troubled_scene(street, tmp_path)
    out = tmp_path / "program"
    run_program("label", "--scene", scene, "--out", out)
    expected = json.loads((out / "report.json").read_text())["input_repairs"]
    assert expected["repaired"] and expected["non_manifold_edges"] == 1

    r = sml.label_scene(str(scene), out=str(tmp_path / "python"))
    assert r.report["input_repairs"] == expected
    assert json.loads((tmp_path / "python" / "report.json").read_text())["input_repairs"] == expected
    assert r.labels.tobytes() == program_labels(out).tobytes()
    # A Scene read once carries the same.
    s = sml.read_scene(scene)
    assert s.input_repairs == expected
    assert sml.label_scene(s).report["input_repairs"] == expected
    # A clean mesh: nothing repaired.
    assert sml.label_scene(str(street)).report["input_repairs"]["repaired"] is False


def test_scene_vertices_are_the_labeled_mesh_and_map_back_to_the_file(street, tmp_path):
    scene = troubled_scene(street, tmp_path)
    file_v, file_f = read_ply_ascii(scene / "mesh.ply")
    s = sml.read_scene(scene)
    rep = s.input_repairs
    # Scene.vertices is the repaired mesh's: more vertices than the file, the duplicates appended.
    assert s.vertices.shape == (rep["internal_vertices"], 3)
    assert rep["internal_vertices"] == len(file_v) + rep["vertices_duplicated"] + rep["vertices_copied"] > len(file_v)
    assert s.faces.shape == (len(file_f), 3)
    # The map: every vertex is or copies a file vertex at the same position.
    m = s.input_vertex
    assert m.dtype == np.int64 and m.shape == (len(s.vertices),)
    assert m.min() == 0 and m.max() == len(file_v) - 1
    assert np.allclose(s.vertices + s.origin, file_v[m], rtol=0, atol=1e-9)
    back = np.empty((rep["file_vertices"], 3))
    back[m] = s.vertices
    assert np.allclose(back + s.origin, file_v, rtol=0, atol=1e-9)
    # The faces as the file has them, and as labeled.ply writes them.
    assert np.array_equal(s.input_faces, file_f)
    # Scene.faces index Scene.vertices; through the map they are the file's, some reversed by the repair.
    through = m[s.faces]
    same = np.all(through == file_f, axis=1)
    assert np.all(same | np.all(through[:, [2, 1, 0]] == file_f, axis=1))
    assert int((~same).sum()) == rep["faces_reversed"]
    out = tmp_path / "out"
    sml.label_scene(s, out=str(out))
    run_program("label", "--scene", scene, "--out", tmp_path / "program")
    assert (out / "labeled.ply").read_bytes() == (tmp_path / "program" / "labeled.ply").read_bytes()

    # A clean scene: the identity map and the same faces.
    c = sml.read_scene(street)
    assert np.array_equal(c.input_vertex, np.arange(len(c.vertices)))
    assert np.array_equal(c.input_faces, c.faces)
