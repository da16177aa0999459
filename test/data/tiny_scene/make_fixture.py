#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the tiny scene used by test/io (run from this folder; standard library only).

The .npy and .png files are produced here byte by byte, independently of sml's
writers, so that the readers are tested against files sml did not write.
Scene: a 2 m x 2 m ground square (class 0) and a wall behind it (class 1),
4 triangles; one camera 8x6 PINHOLE and one SIMPLE_RADIAL, two views.
"""
import os, struct, zlib

def npy(path, descr, shape, values, fmt):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        descr, ", ".join(str(s) for s in shape))
    pad = (64 - (10 + len(header) + 1) % 64) % 64
    header = header + " " * pad + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode())
        f.write(struct.pack("<%d%s" % (len(values), fmt), *values))

def png_gray8(path, width, height, pixels):
    raw = b"".join(b"\x00" + bytes(pixels[r * width:(r + 1) * width]) for r in range(height))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw)))
        f.write(chunk(b"IEND", b""))

os.makedirs("sparse", exist_ok=True)
os.makedirs("likelihoods/sub", exist_ok=True)
os.makedirs("gt", exist_ok=True)

with open("mesh.ply", "w") as f:
    f.write("ply\nformat ascii 1.0\ncomment tiny scene: ground square and a wall\n"
            "element vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 4\nproperty list uchar int vertex_indices\nend_header\n")
    for v in [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0), (-1, 1, 2), (1, 1, 2)]:
        f.write("%g %g %g\n" % v)
    for t in [(0, 1, 2), (0, 2, 3), (3, 2, 5), (3, 5, 4)]:
        f.write("3 %d %d %d\n" % t)

with open("classes.txt", "w") as f:
    f.write("# index name r g b [orientation]\n0 ground 128 64 128 up\n1 wall 70 70 70   # facades\n")

with open("sparse/cameras.txt", "w") as f:
    f.write("# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "1 PINHOLE 8 6 4 4.5 4 3\n"
            "7 SIMPLE_RADIAL 8 6 4 4 3 0.01\n")

# View 0 looks along +y from (0, -4, 1); view 1 the same from (0.5, -4, 1).
# World-to-camera rotation: camera x = world x, camera y = -world z, camera z = world y:
# a rotation of +90 degrees about x: (w, x, y, z) = (sqrt(0.5), sqrt(0.5), 0, 0); t = -R C.
# View 1 writes the same quaternion scaled by 2 (readers must normalise it).
with open("sparse/images.txt", "w") as f:
    f.write("# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n")
    f.write("3 0.7071067811865476 0.7071067811865476 0 0 0 1 4 1 view0.jpg\n")
    f.write("1.5 2.5 -1 4.0 3.0 12\n")
    f.write("5 1.4142135623730951 1.4142135623730951 0 0 -0.5 1 4 7 sub/view1.png\n")
    f.write("\n")

W, H, C = 8, 6, 2
scores = []
for y in range(H):
    for x in range(W):
        wall = 1.0 if y < 3 else 0.0   # upper half sees the wall
        scores += [0.25 + 0.5 * (1 - wall), 0.25 + 0.5 * wall]
scores[2 * (2 * W + 5) + 1] = 0.125  # pixel (5, 2): wall score lowered, ground wins
npy("likelihoods/view0.npy", "<f4", (H, W, C), scores, "f")
labels = [1 if y < 3 else 0 for y in range(H) for x in range(W)]
labels[0] = 255                          # pixel (0, 0) unknown
png_gray8("likelihoods/sub/view1.png", W, H, labels)
png_gray8("gt/view0.png", W, H, [1 if y < 3 else 0 for y in range(H) for x in range(W)])
with open("gt_faces.txt", "w") as f:
    f.write("0\n0\n1\n1\n")
