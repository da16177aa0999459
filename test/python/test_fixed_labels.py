# SPDX-License-Identifier: GPL-3.0-or-later
"""fixed_labels= (corrections by hand): the faces keep their class, as with
`sml label --fixed-labels`, from an array or from a file; bad input raises InputError."""

import numpy as np
import pytest

import sml

from conftest import program_labels, run_program


def corrections(labels, num_classes, seed=5):
    """1% of the faces at random (fixed seed), each set to another class; -1 elsewhere."""
    rng = np.random.default_rng(seed)
    fixed = np.full(labels.shape, -1, dtype=np.int64)
    faces = rng.choice(labels.size, size=max(1, labels.size // 100), replace=False)
    fixed[faces] = (labels[faces] + rng.integers(1, num_classes, size=faces.size)) % num_classes
    return fixed


def test_fixed_labels_are_kept_and_equal_the_programs(street, tmp_path):
    scene = sml.read_scene(street)
    before = sml.label_scene(scene)
    fixed = corrections(before.labels, len(scene.classes))
    after = sml.label_scene(scene, fixed_labels=fixed)
    kept = fixed >= 0
    assert np.array_equal(after.labels[kept], fixed[kept])
    assert after.report["result"]["fixed_faces"] == int(kept.sum())
    # The same corrections as a file, through the module and through the program.
    path = tmp_path / "fixed.txt"
    path.write_text("".join(f"{f} {fixed[f]}\n" for f in np.flatnonzero(kept)))
    from_file = sml.label_scene(scene, fixed_labels=str(path))
    assert np.array_equal(from_file.labels, after.labels)
    run_program("label", "--scene", street, "--out", tmp_path / "out", "--fixed-labels", path)
    assert np.array_equal(program_labels(tmp_path / "out"), after.labels)


def test_fixed_labels_bad_input(street, tmp_path):
    scene = sml.read_scene(street)
    with pytest.raises(sml.InputError, match="fixed_labels"):
        sml.label_scene(scene, fixed_labels=np.zeros(3, dtype=np.int32))
    bad = tmp_path / "bad.txt"
    bad.write_text("0 no_such_class\n")
    with pytest.raises(sml.InputError, match=r"bad.txt:1: unknown class 'no_such_class'"):
        sml.label_scene(scene, fixed_labels=bad)
