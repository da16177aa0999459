# SPDX-License-Identifier: GPL-3.0-or-later
"""label_scene(images=...): scores from the photos by the segmentation network,
as `sml label --images DIR --segmentation-model M` makes them."""

import numpy as np
import pytest

import sml
from conftest import program_labels, run_program


def write_photo(path, width, height, seed):
    """A binary PPM (OpenCV finds the decoder from the bytes, not the name): sky, a wall, a road."""
    rng = np.random.default_rng(seed)
    img = np.zeros((height, width, 3), np.uint8)
    img[: height // 3] = (150, 180, 230)
    img[height // 3: 2 * height // 3] = (170, 150, 130)
    img[2 * height // 3:] = (90, 90, 90)
    img = np.clip(img.astype(np.int16) + rng.integers(-20, 20, img.shape), 0, 255).astype(np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"P6 %d %d 255\n" % (width, height) + img.tobytes())


@pytest.fixture(scope="module")
def photo_scene(scene_dirs, tmp_path_factory):
    scene_dir = scene_dirs("street", faces=3000, views=2, width=240, height=160)
    images = tmp_path_factory.mktemp("photos")
    scene = sml.read_scene(scene_dir)
    for i, v in enumerate(scene.views):
        write_photo(images / v.name, v.camera.width, v.camera.height, seed=i)
    return scene_dir, images


def test_label_scene_from_photos_equals_the_program(photo_scene, tmp_path):
    scene_dir, images = photo_scene
    run_program("label", "--scene", scene_dir, "--images", images, "--segmentation-model", "espnet_cityscapes",
                "--out", tmp_path / "program")
    r = sml.label_scene(str(scene_dir), images=str(images), segmentation_model="espnet_cityscapes",
                        out=str(tmp_path / "py"))
    np.testing.assert_array_equal(r.labels, program_labels(tmp_path / "program"))
    assert (tmp_path / "py" / "labels.txt").read_bytes() == (tmp_path / "program" / "labels.txt").read_bytes()
    assert all(v["used"] for v in r.report["result"]["views"])


def test_photos_and_arrays_are_exclusive(photo_scene):
    scene_dir, images = photo_scene
    with pytest.raises(sml.InputError, match="either images= .* or likelihoods="):
        sml.label_scene(str(scene_dir), images=str(images), likelihoods=[])
    with pytest.raises(sml.InputError, match="segmentation_model: needs images="):
        sml.label_scene(str(scene_dir), segmentation_model="espnet_cityscapes")


def test_a_missing_photo_is_named(photo_scene, tmp_path):
    scene_dir, images = photo_scene
    with pytest.raises(sml.InputError, match=r"view_00[01]\.jpg: missing"):
        sml.label_scene(str(scene_dir), images=str(tmp_path), segmentation_model="espnet_cityscapes")
