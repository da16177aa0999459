#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Hand-drawn polygon annotations of photos -> ground-truth label images.

usage:
  annotation.py rasterize ANNOTATION_DIR SCENE_DIR
      writes SCENE_DIR/gt/<stem>.png for each ANNOTATION_DIR/<stem>.json: 8-bit single
      channel, class index per pixel, 255 = void (doc/scene_format.md, "gt/<stem>.png");
      class names are resolved through SCENE_DIR/classes.txt. Prints the class pixel shares.
  annotation.py overlay ANNOTATION_DIR IMAGES_DIR OUT_DIR [--scale S] [--classes FILE]
      writes OUT_DIR/<stem>.png for each JSON: the photo IMAGES_DIR/<image> with the class
      colours blended over it and the polygon outlines, at S times the size (default 0.5).
      Colours come from FILE (default: ANNOTATION_DIR/../classes.txt if it exists, else the
      classes.txt of IMAGES_DIR/..).

Annotation file (one per view, named <stem>.json after the image's stem):
  {"image": "0005.jpg", "width": 3072, "height": 2048, "annotator": "...",
   "polygons": [{"class": "wall", "points": [[x, y], ...]}, ...]}
Points are full-resolution pixel coordinates, x to the right, y down, in PIL's pixel grid
(the point (c, r) is the pixel of column c, row r). Polygons are painted in order with PIL's
ImageDraw.polygon (outline included), a later one painting over earlier ones; pixels no
polygon covers are void (255). The class "void" paints 255, to cut a hole in earlier polygons.
numpy and PIL only.
"""

import json
import os
import sys

import numpy as np
from PIL import Image, ImageDraw

VOID = 255


def read_classes(path):
    """classes.txt -> list of (index, name, (r, g, b)) in file order."""
    classes = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            fields = line.split()
            if len(fields) < 5:
                raise SystemExit(f"{path}:{n}: expected '<index> <name> <r> <g> <b> [orientation]'")
            try:
                index, r, g, b = int(fields[0]), int(fields[2]), int(fields[3]), int(fields[4])
            except ValueError:
                raise SystemExit(f"{path}:{n}: index and r g b must be integers")
            if index != len(classes):
                raise SystemExit(f"{path}:{n}: class index {index}, expected {len(classes)}")
            classes.append((index, fields[1], (r, g, b)))
    if not classes:
        raise SystemExit(f"{path}: no classes")
    return classes


def read_annotation(path):
    try:
        with open(path) as f:
            a = json.load(f)
    except (OSError, ValueError) as e:
        raise SystemExit(f"{path}: {e}")
    for key in ("image", "width", "height", "polygons"):
        if key not in a:
            raise SystemExit(f"{path}: missing field '{key}'")
    for i, p in enumerate(a["polygons"]):
        if "class" not in p or "points" not in p:
            raise SystemExit(f"{path}: polygon {i}: expected fields 'class' and 'points'")
        pts = p["points"]
        if len(pts) < 3 or any(len(q) != 2 for q in pts):
            raise SystemExit(f"{path}: polygon {i} ({p['class']}): expected at least 3 [x, y] points")
    return a


def annotation_files(annotation_dir):
    files = sorted(f for f in os.listdir(annotation_dir) if f.endswith(".json"))
    if not files:
        raise SystemExit(f"{annotation_dir}: no .json annotation")
    return [os.path.join(annotation_dir, f) for f in files]


def paint(a, path, index_of):
    """The label image (H, W) uint8 of annotation a; index_of maps a class name to its index."""
    img = Image.new("L", (int(a["width"]), int(a["height"])), VOID)
    draw = ImageDraw.Draw(img)
    for i, p in enumerate(a["polygons"]):
        name = p["class"]
        if name == "void":
            value = VOID
        elif name in index_of:
            value = index_of[name]
        else:
            raise SystemExit(f"{path}: polygon {i}: unknown class '{name}' "
                             f"(not in classes.txt: {', '.join(sorted(index_of))})")
        draw.polygon([(float(x), float(y)) for x, y in p["points"]], fill=value, outline=value)
    return np.asarray(img)


def shares(label, classes):
    n = label.size
    parts = [f"{name} {100.0 * np.count_nonzero(label == index) / n:.1f}%" for index, name, _ in classes]
    parts.append(f"void {100.0 * np.count_nonzero(label == VOID) / n:.1f}%")
    return ", ".join(parts)


def rasterize(annotation_dir, scene_dir):
    classes = read_classes(os.path.join(scene_dir, "classes.txt"))
    index_of = {name: index for index, name, _ in classes}
    os.makedirs(os.path.join(scene_dir, "gt"), exist_ok=True)
    for path in annotation_files(annotation_dir):
        a = read_annotation(path)
        label = paint(a, path, index_of)
        stem = os.path.splitext(a["image"])[0]
        if stem != os.path.splitext(os.path.basename(path))[0]:
            raise SystemExit(f"{path}: image '{a['image']}' does not match the file's name")
        out = os.path.join(scene_dir, "gt", stem + ".png")
        if os.path.lexists(out):
            os.remove(out)  # a new file, never written through a hard link
        Image.fromarray(label, "L").save(out)
        print(f"{out}: {shares(label, classes)}")


def overlay(annotation_dir, images_dir, out_dir, scale=0.5, classes_path=None):
    if classes_path is None:
        for c in (os.path.join(annotation_dir, "..", "classes.txt"),
                  os.path.join(images_dir, "..", "classes.txt")):
            if os.path.exists(c):
                classes_path = c
                break
        else:
            raise SystemExit("no classes.txt found: give --classes FILE")
    classes = read_classes(classes_path)
    index_of = {name: index for index, name, _ in classes}
    lut = np.zeros((256, 3), np.uint8)
    for index, _, rgb in classes:
        lut[index] = rgb
    os.makedirs(out_dir, exist_ok=True)
    for path in annotation_files(annotation_dir):
        a = read_annotation(path)
        label = paint(a, path, index_of)
        photo = Image.open(os.path.join(images_dir, a["image"])).convert("RGB")
        if photo.size != (label.shape[1], label.shape[0]):
            raise SystemExit(f"{path}: size {label.shape[1]}x{label.shape[0]}, "
                             f"the photo is {photo.size[0]}x{photo.size[1]}")
        w, h = int(round(photo.size[0] * scale)), int(round(photo.size[1] * scale))
        photo = np.asarray(photo.resize((w, h), Image.BILINEAR)).astype(np.float32)
        small = np.asarray(Image.fromarray(label).resize((w, h), Image.NEAREST))
        colour = lut[small].astype(np.float32)
        alpha = np.where(small == VOID, 0.0, 0.45)[..., None]
        out = Image.fromarray((photo * (1 - alpha) + colour * alpha).astype(np.uint8))
        draw = ImageDraw.Draw(out)
        for p in a["polygons"]:
            rgb = (255, 255, 255) if p["class"] == "void" else tuple(
                min(255, c + 80) for c in lut[index_of[p["class"]]])
            pts = [(x * scale, y * scale) for x, y in p["points"]]
            draw.line(pts + [pts[0]], fill=rgb, width=2)
        stem = os.path.splitext(a["image"])[0]
        target = os.path.join(out_dir, stem + ".png")
        out.save(target)
        print(f"{target}: {shares(label, classes)}")


def main(argv):
    if len(argv) >= 1 and argv[0] == "rasterize" and len(argv) == 3:
        rasterize(argv[1], argv[2])
    elif len(argv) >= 4 and argv[0] == "overlay":
        scale, classes_path, rest = 0.5, None, argv[4:]
        while rest:
            if rest[0] == "--scale" and len(rest) >= 2:
                scale = float(rest[1])
            elif rest[0] == "--classes" and len(rest) >= 2:
                classes_path = rest[1]
            else:
                raise SystemExit(__doc__)
            rest = rest[2:]
        overlay(argv[1], argv[2], argv[3], scale, classes_path)
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
