# SPDX-License-Identifier: GPL-3.0-or-later
"""Why is `robust` unstable on the dirty reconstruction soup (test/robustness/reconstruction_mesh_test.cpp)?

Rebuilds that test's scenes outside the test: a synthesized street (by default the test's 5,000 faces and 2 views
of 160 x 120) and its dirty polygon soup at UTM-like coordinates (holes every 97 faces, and every 500 faces a
third face on an edge, a face meeting the mesh at one vertex, a coincident face, a zero-area face, two faces with
repeated indices, a needle and an isolated face 500 m up), cameras moved with the mesh. Labels both with each
variant of the local and robust priors and prints, per variant, the clean-vs-dirty agreement on the kept faces
(the test's measure) and the cell size each run used.

  diagnose_robust_soup.py [--sml build-exp/demo/sml] [--faces 5000 --views 2 --width 160 --height 120]
"""
import argparse
import json
import os
import shutil
import subprocess
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIFT = np.array([4.5e6, 5.1e6, 250.0])


def read_ply_soup(path):
    """The synthesizer's PLY: double x y z, list uchar int vertex_indices, little endian."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    nv = int(header.split("element vertex ")[1].split()[0])
    nf = int(header.split("element face ")[1].split()[0])
    pts = np.frombuffer(data, dtype="<f8", count=3 * nv, offset=end).reshape(nv, 3)
    rec = np.frombuffer(data, dtype=np.dtype([("n", "u1"), ("v", "<i4", 3)]), count=nf, offset=end + 24 * nv)
    assert (rec["n"] == 3).all()
    return pts.copy(), rec["v"].astype(np.int64)


def quat_to_r(qw, qx, qy, qz):
    return np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                     [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                     [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])


def make_dirty(clean, dirty):
    shutil.copytree(clean, dirty)
    pts, tris = read_ply_soup(os.path.join(clean, "mesh.ply"))
    points = [p + SHIFT for p in pts]

    def add(p):
        points.append(p)
        return len(points) - 1

    faces, origin = [], []
    for f, v in enumerate(tris):
        if f % 97 == 50:
            continue
        faces.append(tuple(v))
        origin.append(f)
        if f % 500 != 7:
            continue
        a, b, c = points[v[0]], points[v[1]], points[v[2]]
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        faces.append((v[1], v[0], add((a + b) / 2 + n)))
        faces.append((v[2], add(c + n), add(c + 2 * (b - a))))
        faces.append((add(a), add(b), add(c)))
        faces.append((v[0], v[1], add((a + b) / 2)))
        faces.append((v[0], v[0], v[1]))
        faces.append((v[2], v[2], v[2]))
        faces.append((v[0], v[1], add(a + 1e-9 * (c - a) + 3.0 * (b - a))))
        far = a + np.array([0, 0, 500.0])
        faces.append((add(far), add(far + np.array([1.0, 0, 0])), add(far + np.array([0, 1.0, 0]))))
        origin += [-1] * 8
    os.remove(os.path.join(dirty, "mesh.ply"))
    with open(os.path.join(dirty, "mesh.ply"), "w") as f:
        f.write(f"ply\nformat ascii 1.0\nelement vertex {len(points)}\nproperty double x\nproperty double y\n"
                f"property double z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
        for p in points:
            f.write(f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        for t in faces:
            f.write(f"3 {t[0]} {t[1]} {t[2]}\n")
    os.remove(os.path.join(dirty, "gt_faces.txt"))
    # x = R (X' - shift) + t  =>  t' = t - R shift
    path = os.path.join(dirty, "sparse", "images.txt")
    out, lines = [], open(path).read().splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#") or not line.strip():
            out.append(line)
            i += 1
            continue
        w = line.split()
        q = [float(x) for x in w[1:5]]
        t = np.array([float(x) for x in w[5:8]]) - quat_to_r(*q) @ SHIFT
        w[5:8] = [f"{x:.17g}" for x in t]
        out.append(" ".join(w))
        out.append(lines[i + 1] if i + 1 < len(lines) else "")
        i += 2
    open(path, "w").write("\n".join(out) + "\n")
    return np.array(origin)


def label(args, scene, out, options):
    subprocess.run([args.sml, "--quiet", "--threads", str(args.threads), "label", "--scene", scene, "--out", out] +
                   options, check=True)
    labels = np.loadtxt(os.path.join(out, "labels.txt"), dtype=int)
    rep = json.load(open(os.path.join(out, "report.json")))
    return labels, rep["parameters"].get("local", {}).get("cell_size_used")


def seen_faces(args, scene, out):
    """view_count > 0 per face, from labeled.ply of `sml label --face-visibility` (4 classes)."""
    subprocess.run([args.sml, "--quiet", "--threads", str(args.threads), "label", "--scene", scene, "--out", out,
                    "--prior", "none", "--face-visibility"], check=True)
    data = open(os.path.join(out, "labeled.ply"), "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    nv = int(header.split("element vertex ")[1].split()[0])
    nf = int(header.split("element face ")[1].split()[0])
    rec = np.frombuffer(data, offset=end + 24 * nv, count=nf, dtype=np.dtype(
        [("n", "u1"), ("v", "<i4", 3), ("label", "<i4"), ("rgb", "u1", 3), ("m", "u1"), ("p", "<f4", 4),
         ("views", "<u4"), ("area", "<f4")]))
    assert (rec["n"] == 3).all() and (rec["m"] == 4).all()
    return rec["views"] > 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sml", default=os.path.join(REPO, "build-exp/demo/sml"))
    ap.add_argument("--faces", type=int, default=5000)
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--height", type=int, default=120)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="sml-soup-")
    try:
        clean, dirty = os.path.join(tmp, "clean"), os.path.join(tmp, "dirty")
        subprocess.run([args.sml, "--quiet", "synth", "--preset", "street", "--seed", str(args.seed), "--faces",
                        str(args.faces), "--views", str(args.views), "--width", str(args.width), "--height",
                        str(args.height), "--out", clean], check=True)
        origin = make_dirty(clean, dirty)
        kept = origin >= 0
        gt = np.loadtxt(os.path.join(clean, "gt_faces.txt"), dtype=int)
        variants = [("none", ["--prior", "none"]), ("local", ["--prior", "local"]),
                    ("robust", ["--prior", "robust"]),
                    ("robust_conf0", ["--prior", "robust", "--robust-confidence", "0"]),
                    ("robust_conf1", ["--prior", "robust", "--robust-confidence", "1"]),
                    ("robust_tau0", ["--prior", "robust", "--robust-pseudo-count", "0"]),
                    ("robust_scene_only", ["--prior", "robust", "--robust-multiscale", "off"])]
        seen = seen_faces(args, clean, os.path.join(tmp, "visibility"))[origin[kept]]
        print(f"scene: street seed {args.seed}, {args.faces} faces, {args.views} views of {args.width}x{args.height}; "
              f"dirty soup {len(origin)} faces ({kept.sum()} kept, {seen.sum()} of them seen by a view)")
        print("| variant | cell clean (m) | cell dirty (m) | agreement | seen | unseen | agreement, dirty at the clean "
              "cell size | accuracy clean | accuracy dirty (kept faces) | repeated-index faces with their origin's label |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for name, opts in variants:
            lc, cc = label(args, clean, os.path.join(tmp, "c_" + name), opts)
            ld, cd = label(args, dirty, os.path.join(tmp, "d_" + name), opts)
            same = ld[kept] == lc[origin[kept]]
            agree = float(same.mean())
            fixed = "-"
            if cc:
                ldf, _ = label(args, dirty, os.path.join(tmp, "f_" + name), opts + ["--cell-size", f"{cc:.17g}"])
                fixed = f"{(ldf[kept] == lc[origin[kept]]).mean():.3f}"
            # The test's second check: the repeated-index face 5 after each defect's face of origin.
            rep = [f for f in range(len(ld) - 5) if origin[f] >= 0 and origin[f] % 500 == 7]
            rep_agree = sum(1 for f in rep if ld[f + 5] == ld[f])
            acc_c = float((lc == gt).mean())
            acc_d = float((ld[kept] == gt[origin[kept]]).mean())
            print(f"| {name} | {cc if cc is None else f'{cc:.2f}'} | {cd if cd is None else f'{cd:.2f}'} | "
                  f"{agree:.3f} | {same[seen].mean():.3f} | {same[~seen].mean():.3f} | {fixed} | {acc_c:.3f} | {acc_d:.3f} | {rep_agree} of {len(rep)} |", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
