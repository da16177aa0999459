#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Strecha ground-truth cameras (<image>.camera) to COLMAP text models, and checks.

A Strecha .camera file holds, one number per field, whitespace separated:
  K (3x3, row by row), 3 radial distortion terms (zero in the 2008 benchmark),
  R (3x3, row by row), the camera centre C (3), then width and height.
R is the camera-to-world rotation (its columns are the camera axes in world
coordinates), so a world point X projects as x ~ K R^T (X - C). COLMAP's
world-to-camera pose is x_cam = R(q) X + t, hence q = quaternion(R^T) and
t = -R^T C. (openMVG reads the same files as Pose3(R^T, C).)

Sub-commands (numpy and the standard library only):
  groups GT_DIR OUT_DIR   one image list per distinct K and size, OUT_DIR/group_<k>.txt,
                          and one line per group on stdout: "<w> <h> fx,fy,cx,cy <list>"
  model GT_DIR DB OUT     a COLMAP text model (cameras.txt, images.txt with empty
                          POINTS2D lines, empty points3D.txt) with the camera and image
                          ids that COLMAP's feature_extractor stored in the database DB
  up GT_DIR               the mean "up" direction of the cameras (minus the mean image-down axis
                          in world coordinates), for sml's --up option, and the largest angle
                          (degrees) between it and one camera's up axis
  check GT_DIR MODEL      reads a COLMAP text model written by COLMAP (model_converter
                          --output_type TXT): checks that poses and intrinsics are still
                          the ground truth, and reprojects every 3D point with the
                          ground-truth cameras, independently of COLMAP
"""

import math
import os
import sqlite3
import sys

import numpy as np


def parse_camera_file(path):
    values = open(path).read().split()
    if len(values) != 26:
        raise SystemExit(f"{path}: expected 26 numbers (K 9, distortion 3, R 9, C 3, width, height), found {len(values)}")
    v = [float(x) for x in values]
    K = np.array(v[0:9]).reshape(3, 3)
    dist = np.array(v[9:12])
    R = np.array(v[12:21]).reshape(3, 3)
    C = np.array(v[21:24])
    w, h = v[24], v[25]
    if w != int(w) or h != int(h) or w <= 0 or h <= 0:
        raise SystemExit(f"{path}: width and height must be positive integers, found {w} {h}")
    if np.any(dist != 0):
        raise SystemExit(f"{path}: non-zero distortion {dist.tolist()}: PINHOLE cannot represent it")
    if abs(K[0, 1]) > 1e-9 or np.any(K[2] != [0, 0, 1]) or K[1, 0] != 0:
        raise SystemExit(f"{path}: K is not [fx 0 cx; 0 fy cy; 0 0 1] (skew or scale): {K.tolist()}")
    if np.abs(R @ R.T - np.eye(3)).max() > 1e-4 or np.linalg.det(R) < 0:
        raise SystemExit(f"{path}: R is not a rotation (R R^T - I = {np.abs(R @ R.T - np.eye(3)).max():.2g}, det {np.linalg.det(R):.6f})")
    # Re-orthonormalise: the files keep 6 digits.
    u, _, vt = np.linalg.svd(R)
    R = u @ vt
    return {"K": K, "R_c2w": R, "C": C, "width": int(w), "height": int(h)}


def read_gt(gt_dir):
    cams = {}
    for f in sorted(os.listdir(gt_dir)):
        if f.endswith(".camera"):
            cams[f[: -len(".camera")]] = parse_camera_file(os.path.join(gt_dir, f))
    if not cams:
        raise SystemExit(f"{gt_dir}: no <image>.camera file")
    return cams


def intrinsics_key(cam):
    K = cam["K"]
    return (cam["width"], cam["height"], K[0, 0], K[1, 1], K[0, 2], K[1, 2])


def fmt(x):
    return repr(float(x))


def quaternion_from_matrix(R):
    """Hamilton quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def matrix_from_quaternion(q):
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def colmap_pose(cam):
    R_w2c = cam["R_c2w"].T
    return quaternion_from_matrix(R_w2c), -R_w2c @ cam["C"]


def cmd_groups(gt_dir, out_dir):
    cams = read_gt(gt_dir)
    groups = {}
    for name, cam in cams.items():
        groups.setdefault(intrinsics_key(cam), []).append(name)
    os.makedirs(out_dir, exist_ok=True)
    for k, (key, names) in enumerate(sorted(groups.items(), key=lambda kv: kv[1][0])):
        path = os.path.join(out_dir, f"group_{k}.txt")
        with open(path, "w") as f:
            f.write("".join(n + "\n" for n in names))
        w, h, fx, fy, cx, cy = key
        print(w, h, ",".join(fmt(p) for p in (fx, fy, cx, cy)), path)


def cmd_model(gt_dir, db_path, out_dir):
    cams = read_gt(gt_dir)
    db = sqlite3.connect(db_path)
    db_cams = {}
    for cid, model, w, h, blob in db.execute("SELECT camera_id, model, width, height, params FROM cameras"):
        db_cams[cid] = (model, w, h, np.frombuffer(blob, dtype=np.float64))
    db_images = list(db.execute("SELECT image_id, name, camera_id FROM images ORDER BY image_id"))
    db.close()
    if len(db_images) != len(cams):
        names = {n for _, n, _ in db_images}
        raise SystemExit(f"{db_path}: {len(db_images)} images in the database, {len(cams)} .camera files;"
                         f" missing from the database: {sorted(set(cams) - names)}")
    PINHOLE = 1  # COLMAP's model id
    used = {}
    lines = []
    for image_id, name, camera_id in db_images:
        if name not in cams:
            raise SystemExit(f"{db_path}: image {name} has no {name}.camera in {gt_dir}")
        cam = cams[name]
        model, w, h, params = db_cams[camera_id]
        fx, fy, cx, cy = cam["K"][0, 0], cam["K"][1, 1], cam["K"][0, 2], cam["K"][1, 2]
        if model != PINHOLE or len(params) != 4:
            raise SystemExit(f"{db_path}: camera {camera_id} of {name} is model {model}, expected PINHOLE (1)")
        if (w, h) != (cam["width"], cam["height"]):
            raise SystemExit(f"{name}: the image is {w}x{h}, its .camera says {cam['width']}x{cam['height']}")
        if np.abs(params - [fx, fy, cx, cy]).max() > 1e-6:
            raise SystemExit(f"{name}: database camera {camera_id} has {params.tolist()}, its .camera K gives {[fx, fy, cx, cy]}")
        used[camera_id] = (w, h, fx, fy, cx, cy)
        q, t = colmap_pose(cam)
        lines.append(" ".join([str(image_id)] + [fmt(x) for x in q] + [fmt(x) for x in t] + [str(camera_id), name]))
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "cameras.txt"), "w") as f:
        f.write("# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n")
        f.write(f"# Number of cameras: {len(used)}\n")
        for cid in sorted(used):
            w, h, fx, fy, cx, cy = used[cid]
            f.write(f"{cid} PINHOLE {w} {h} {fmt(fx)} {fmt(fy)} {fmt(cx)} {fmt(cy)}\n")
    with open(os.path.join(out_dir, "images.txt"), "w") as f:
        f.write("# Image list with two lines of data per image:\n"
                "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                "#   POINTS2D[] as (X, Y, POINT3D_ID)\n")
        f.write(f"# Number of images: {len(lines)}, mean observations per image: 0\n")
        for line in lines:
            f.write(line + "\n\n")
    with open(os.path.join(out_dir, "points3D.txt"), "w") as f:
        f.write("# 3D point list with one line of data per point:\n"
                "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                "# Number of points: 0, mean track length: 0\n")
    print(f"{out_dir}: {len(used)} camera(s), {len(lines)} images with ground-truth poses")


def cmd_up(gt_dir):
    cams = read_gt(gt_dir)
    down = sum(cam["R_c2w"][:, 1] for cam in cams.values())
    up = -down / np.linalg.norm(down)
    spread = max(math.degrees(math.acos(min(1.0, -cam["R_c2w"][:, 1] @ up))) for cam in cams.values())
    print(" ".join(f"{x:.4f}" for x in up), f"{spread:.1f}")


def read_text_model(model_dir):
    cameras = {}
    for line in open(os.path.join(model_dir, "cameras.txt")):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        cameras[int(f[0])] = (f[1], int(f[2]), int(f[3]), [float(x) for x in f[4:]])
    images = {}
    with open(os.path.join(model_dir, "images.txt")) as fh:
        rows = [l for l in fh if not l.startswith("#")]
    for i in range(0, len(rows) - 1, 2):
        f = rows[i].split()
        if not f:
            continue
        p = rows[i + 1].split()
        xy = np.array([float(x) for x in p], dtype=float).reshape(-1, 3) if p else np.zeros((0, 3))
        images[int(f[0])] = {"q": [float(x) for x in f[1:5]], "t": np.array([float(x) for x in f[5:8]]),
                             "camera_id": int(f[8]), "name": " ".join(f[9:]), "points2d": xy}
    points = {}
    for line in open(os.path.join(model_dir, "points3D.txt")):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        track = [int(x) for x in f[8:]]
        points[int(f[0])] = (np.array([float(x) for x in f[1:4]]), float(f[7]), list(zip(track[0::2], track[1::2])))
    return cameras, images, points


def cmd_check(gt_dir, model_dir):
    cams = read_gt(gt_dir)
    cameras, images, points = read_text_model(model_dir)
    worst_rot = worst_centre = worst_intr = 0.0
    for im in images.values():
        gt = cams[im["name"]]
        R = matrix_from_quaternion(im["q"])
        worst_rot = max(worst_rot, np.abs(R - gt["R_c2w"].T).max())
        worst_centre = max(worst_centre, np.linalg.norm(-R.T @ im["t"] - gt["C"]))
        model, w, h, params = cameras[im["camera_id"]]
        K = gt["K"]
        worst_intr = max(worst_intr, np.abs(np.array(params) - [K[0, 0], K[1, 1], K[0, 2], K[1, 2]]).max())
    print(f"registered images: {len(images)} of {len(cams)} ground-truth cameras")
    print(f"largest difference to the ground truth: rotation entry {worst_rot:.2e}, centre {worst_centre:.2e},"
          f" intrinsics {worst_intr:.2e} px")
    # Reprojection with the ground-truth cameras (x ~ K R^T (X - C)), COLMAP's model not used.
    errors = []
    track_lengths = []
    behind = 0
    for X, _, track in points.values():
        track_lengths.append(len(track))
        for image_id, idx in track:
            im = images[image_id]
            gt = cams[im["name"]]
            xc = gt["R_c2w"].T @ (X - gt["C"])
            if xc[2] <= 0:
                behind += 1
                continue
            uv = (gt["K"] @ (xc / xc[2]))[:2]
            errors.append(np.linalg.norm(uv - im["points2d"][idx, :2]))
    e = np.array(errors)
    if len(e):
        print(f"3D points: {len(points)}, observations: {len(e)}, mean track length {np.mean(track_lengths):.2f}")
        print(f"reprojection error with the ground-truth cameras (px): mean {e.mean():.3f}, median {np.median(e):.3f},"
              f" 95% {np.percentile(e, 95):.3f}, max {e.max():.3f}; behind a camera: {behind}")
    else:
        print("no 3D point")
    ok = worst_rot < 1e-6 and worst_centre < 1e-6 and worst_intr < 1e-6 and len(e) > 0 and behind == 0
    if not ok:
        print("CHECK FAILED: the model is not the ground truth, or has no point", file=sys.stderr)
        return 1
    return 0


def main(argv):
    if len(argv) == 4 and argv[1] == "groups":
        cmd_groups(argv[2], argv[3])
    elif len(argv) == 5 and argv[1] == "model":
        cmd_model(argv[2], argv[3], argv[4])
    elif len(argv) == 3 and argv[1] == "up":
        cmd_up(argv[2])
    elif len(argv) == 4 and argv[1] == "check":
        return cmd_check(argv[2], argv[3])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
