# SPDX-License-Identifier: GPL-3.0-or-later
"""sml.label and sml.label_scene give the labels and files of `sml label`."""

import filecmp

import numpy as np
import pytest

import sml
from conftest import load_likelihoods, program_labels, run_program

CASES = [
    ("street", "local", 1),
    ("street", "gravity", 2),
    ("street", "robust", 2),
    ("fountain", "local", 2),
    ("fountain", "global", 1),
    ("courtyard", "gravity", 1),
    ("courtyard", "local", 2),
]


@pytest.mark.parametrize("preset,prior,threads", CASES)
def test_label_arrays_equal_program(scene_dirs, tmp_path, preset, prior, threads):
    scene_dir = scene_dirs(preset)
    out = tmp_path / "program"
    run_program("--threads", threads, "label", "--scene", scene_dir, "--out", out, "--prior", prior)
    expected = program_labels(out)

    scene = sml.read_scene(scene_dir)
    result = sml.label(scene.vertices, scene.faces, scene.views, scene.classes,
                       likelihoods=load_likelihoods(scene), prior=prior, threads=threads)
    assert result.labels.dtype == np.int32
    assert result.labels.shape == (scene.num_faces,)
    assert result.labels.tobytes() == expected.tobytes()
    assert result.posteriors.dtype == np.float32
    assert result.posteriors.shape == (scene.num_faces, len(scene.classes))
    assert result.report["parameters"]["prior"] == prior
    assert result.energy == pytest.approx(result.report["result"]["energy"]["total"])


@pytest.mark.parametrize("preset,prior", [("street", "local"), ("fountain", "gravity")])
def test_label_scene_writes_the_program_files(scene_dirs, tmp_path, preset, prior):
    scene_dir = scene_dirs(preset)
    run_program("label", "--scene", scene_dir, "--out", tmp_path / "program", "--prior", prior)
    result = sml.label_scene(str(scene_dir), out=str(tmp_path / "python"), prior=prior, threads=2)
    for name in ("labeled.ply", "labeled.obj", "labeled.mtl", "labels.txt"):
        assert filecmp.cmp(tmp_path / "program" / name, tmp_path / "python" / name, shallow=False), name
    assert (tmp_path / "python" / "report.json").is_file()
    assert result.labels.tobytes() == program_labels(tmp_path / "program").tobytes()
    # Without out nothing is written, and a loaded Scene gives the same labels.
    again = sml.label_scene(sml.read_scene(scene_dir), prior=prior)
    assert np.array_equal(again.labels, result.labels)
    assert np.array_equal(again.posteriors, result.posteriors)


def test_argmax_and_options_follow_the_program(street, tmp_path):
    out = tmp_path / "program"
    run_program("label", "--scene", street, "--out", out, "--method", "argmax")
    r = sml.label_scene(str(street), method="argmax")
    assert r.labels.tobytes() == program_labels(out).tobytes()
    out2 = tmp_path / "program2"
    run_program("label", "--scene", street, "--out", out2, "--mu1", "0.5", "--azimuth-bins", "8",
                "--orientation", "wall=horizontal", "--prior", "gravity", "--up", "0", "0", "1")
    r2 = sml.label_scene(str(street), mu1=0.5, azimuth_bins=8, orientation={"wall": "horizontal"},
                         prior="gravity", up=(0, 0, 1))
    assert r2.labels.tobytes() == program_labels(out2).tobytes()
    assert r2.report["parameters"]["mu1"] == 0.5


def test_defaults_are_the_library_defaults(street, tmp_path):
    d = sml.default_options()
    assert d["prior"] == "local" and d["method"] == "mrf"
    r = sml.label_scene(str(street))
    p = r.report["parameters"]
    assert p["local"]["azimuth_bins"] == d["azimuth_bins"]
    assert p["max_sweeps"] == d["max_sweeps"]
    local = [x for x in sml.priors() if x["name"] == "local"][0]
    assert p["mu1"] == local["mu1"]


def test_write_labeled_ply_equals_program(street, tmp_path):
    run_program("label", "--scene", street, "--out", tmp_path / "program")
    scene = sml.read_scene(street)
    r = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=load_likelihoods(scene))
    # The file's own coordinates (vertices + origin can differ from them in the last bit).
    sml.write_labeled_ply(str(tmp_path / "mine.ply"), scene.file_vertices, scene.faces, r.labels, scene.classes,
                          posteriors=r.posteriors)
    assert filecmp.cmp(tmp_path / "program" / "labeled.ply", tmp_path / "mine.ply", shallow=False)
    assert np.allclose(scene.file_vertices, scene.vertices + scene.origin, rtol=0, atol=1e-12)


def test_label_scene_glb_and_overlays_are_the_programs(scene_dirs, tmp_path):
    """label_scene(glb=True, overlays=True) writes what `sml label --glb --overlays` writes: the same overlay
    pictures byte for byte, and a GLB whose binary chunk (positions, colours, feature IDs) is the program's
    (the JSON chunk differs only in the generator's name)."""
    scene_dir = scene_dirs("street")
    run_program("label", "--scene", scene_dir, "--out", tmp_path / "program", "--glb", "--overlays")
    sml.label_scene(str(scene_dir), out=str(tmp_path / "python"), glb=True, overlays=True)
    program, python = tmp_path / "program", tmp_path / "python"
    pictures = sorted(p.name for p in (program / "overlays").iterdir())
    assert pictures and pictures == sorted(p.name for p in (python / "overlays").iterdir())
    for name in pictures:
        assert filecmp.cmp(program / "overlays" / name, python / "overlays" / name, shallow=False), name

    def chunks(path):
        data = path.read_bytes()
        assert data[:4] == b"glTF" and int.from_bytes(data[8:12], "little") == len(data)
        json_length = int.from_bytes(data[12:16], "little")
        return data[20:20 + json_length], data[20 + json_length + 8:]

    assert chunks(program / "labeled.glb")[1] == chunks(python / "labeled.glb")[1]
    assert (python / "tileset.json").exists()
    assert filecmp.cmp(program / "labels.txt", python / "labels.txt", shallow=False)
    # A later run without them removes them (the output set is the run's).
    sml.label_scene(str(scene_dir), out=str(python))
    assert not (python / "labeled.glb").exists() and not (python / "overlays").exists()
