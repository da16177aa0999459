#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Visual check of a scene: its mesh drawn over one photo with the COLMAP camera.

usage: overlay.py SCENE_DIR IMAGE_NAME OUT.png [--scale S] [--model DIR]

Reads SCENE_DIR/mesh.ply (the binary little-endian PLY written by points_to_mesh: double
x y z, uchar/int vertex_indices), the COLMAP text model SCENE_DIR/colmap/sparse_txt (or
--model DIR) and the photo SCENE_DIR/images/IMAGE_NAME (any size: the camera is scaled to it).
Writes two panels side by side at S times the photo's size (default 0.5): the photo with the
mesh blended over it, and the mesh alone, shaded by |cos| of the angle between the face
normal and the viewing ray; faces turned away from the camera are red. Faces are drawn back
to front (painter's algorithm, no z-buffer): good enough for a check of alignment and
orientation, not a renderer. numpy and PIL only (Debian: python3-numpy python3-pil).
"""

import os
import sys

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import strecha_to_colmap as s2c  # noqa: E402


def read_ply(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    if "format binary_little_endian 1.0" not in header:
        raise SystemExit(f"{path}: expected a binary little-endian PLY")
    nv = int(next(l for l in header if l.startswith("element vertex")).split()[2])
    nf = int(next(l for l in header if l.startswith("element face")).split()[2])
    if "property double x" not in header or "property list uchar int vertex_indices" not in header:
        raise SystemExit(f"{path}: expected double x y z and 'list uchar int vertex_indices' (points_to_mesh's PLY)")
    V = np.frombuffer(data, dtype="<f8", count=nv * 3, offset=end).reshape(nv, 3)
    faces = np.frombuffer(data, dtype=np.dtype([("n", "u1"), ("v", "<i4", 3)]), count=nf, offset=end + nv * 24)
    if np.any(faces["n"] != 3):
        raise SystemExit(f"{path}: expected triangles only")
    return V, faces["v"]


def main(argv):
    args = [a for a in argv[1:]]
    scale, model = 0.5, None
    if "--scale" in args:
        i = args.index("--scale")
        scale = float(args[i + 1])
        del args[i:i + 2]
    if "--model" in args:
        i = args.index("--model")
        model = args[i + 1]
        del args[i:i + 2]
    if len(args) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    scene, name, out = args
    V, F = read_ply(os.path.join(scene, "mesh.ply"))
    cameras, images, _ = s2c.read_text_model(model or os.path.join(scene, "colmap", "sparse_txt"))
    matches = [im for im in images.values() if im["name"] == name]
    if not matches:
        raise SystemExit(f"no image {name} in the model")
    im = matches[0]
    model_name, w, h, params = cameras[im["camera_id"]]
    if model_name != "PINHOLE":
        raise SystemExit(f"camera model {model_name}: only PINHOLE is drawn")
    fx, fy, cx, cy = params
    photo = Image.open(os.path.join(scene, "images", name)).convert("RGB")
    size = (max(1, round(photo.size[0] * scale)), max(1, round(photo.size[1] * scale)))
    sx, sy = size[0] / w, size[1] / h
    photo = photo.resize(size, Image.LANCZOS)
    R = s2c.matrix_from_quaternion(im["q"])
    Xc = V @ R.T + im["t"]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.stack([(fx * Xc[:, 0] / Xc[:, 2] + cx) * sx, (fy * Xc[:, 1] / Xc[:, 2] + cy) * sy], 1)
    tri = Xc[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-300
    centre = tri.mean(1)
    cosine = -(n * centre).sum(1) / (np.linalg.norm(centre, axis=1) + 1e-300)
    canvas = Image.new("RGB", size, (0, 0, 0))
    mask = Image.new("L", size, 0)
    draw, draw_mask = ImageDraw.Draw(canvas), ImageDraw.Draw(mask)
    front = back = 0
    for f in np.argsort(-centre[:, 2]):
        if (tri[f, :, 2] <= 0).any():
            continue
        polygon = [tuple(uv[v]) for v in F[f]]
        c = cosine[f]
        colour = (int(255 * c),) * 3 if c >= 0 else (int(-255 * c), 0, 0)
        front += c >= 0
        back += c < 0
        draw.polygon(polygon, fill=colour)
        draw_mask.polygon(polygon, fill=255)
    blended = Image.composite(Image.blend(photo, canvas, 0.6), photo, mask)
    Image.fromarray(np.concatenate([np.asarray(blended), np.asarray(canvas)], 1)).save(out)
    print(f"{out}: {len(F)} faces, {front} in front of the camera facing it, {back} facing away")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
