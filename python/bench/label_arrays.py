# SPDX-License-Identifier: GPL-3.0-or-later
"""Times sml.label on a scene folder with the likelihoods passed as numpy arrays
(doc/python.md, "Time and memory"); run under /usr/bin/time -v for the peak RSS.

    python3 python/bench/label_arrays.py SCENE arrays          # sml.label(vertices, faces, ...), no files written
    python3 python/bench/label_arrays.py SCENE scene OUT       # sml.label_scene(SCENE, out=OUT, likelihoods=arrays)
"""

import sys
import time

import numpy as np

import sml


def main():
    scene_dir, mode = sys.argv[1], sys.argv[2]
    start = time.perf_counter()
    if mode == "arrays":
        scene = sml.read_scene(scene_dir)
        arrays = [np.load(v.likelihood_path) for v in scene.views]
        vertices, faces, views, classes = scene.vertices, scene.faces, scene.views, scene.classes
        del scene  # only the arrays stay: the mesh is built again from them
        loaded = time.perf_counter()
        result = sml.label(vertices, faces, views, classes, likelihoods=arrays)
    elif mode == "scene":
        scene = sml.read_scene(scene_dir)
        arrays = [np.load(v.likelihood_path) for v in scene.views]
        loaded = time.perf_counter()
        result = sml.label_scene(scene, out=sys.argv[3], likelihoods=arrays)
    else:
        raise SystemExit("mode: arrays | scene")
    done = time.perf_counter()
    print(f"faces {len(result.labels)} load {loaded - start:.2f} s label {done - loaded:.2f} s "
          f"total {done - start:.2f} s energy {result.energy:.6f}")


if __name__ == "__main__":
    main()
