# SPDX-License-Identifier: GPL-3.0-or-later
"""The GIL is released during a labeling, progress is reported, Ctrl-C interrupts, threads map to TBB."""

import os
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import sml
from conftest import load_likelihoods


@pytest.fixture(scope="module")
def bigger(scene_dirs):
    scene = sml.read_scene(scene_dirs("street", faces=60000, views=4, width=480, height=360))
    return scene, load_likelihoods(scene)


def test_another_python_thread_runs_during_label(bigger):
    scene, arrays = bigger
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.05)
    before = counter[0]
    start = time.perf_counter()
    sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays, threads=1)
    elapsed = time.perf_counter() - start
    during = counter[0] - before
    stop.set()
    t.join()
    # With the GIL held for the call, the counter would stand still (or nearly:
    # the interpreter hands the GIL over at most every 5 ms, and not to a thread
    # blocked in C++). Released, it counts at full speed: millions per second.
    assert elapsed > 0.05
    assert during > 20000 * elapsed, (during, elapsed)


def test_progress_reports_the_stages(bigger):
    scene, arrays = bigger
    events = []
    threads = set()

    def progress(stage, done, total):
        events.append((stage, done, total))
        threads.add(threading.get_ident())

    r = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays, progress=progress)
    stages = [s for s, _, _ in events if s not in ("data term", "sweep")]
    assert stages == ["visibility+data", "graph", "coarse solve", "prior", "fine solve"]
    views = [(d, t) for s, d, t in events if s == "data term"]
    assert sorted(views) == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert any(s == "sweep" for s, _, _ in events)
    assert r.labels.shape == (scene.num_faces,)


def test_progress_true_prints_without_tqdm(bigger, capsys):
    scene, arrays = bigger
    sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=arrays, progress=True)
    captured = capsys.readouterr()  # stderr without tqdm; tqdm.write prints to stdout
    assert "fine solve" in captured.err + captured.out


def test_ctrl_c_interrupts_a_long_run(bigger, tmp_path):
    # A slow source (0.4 s per view, 40 views: 8 s on 2 workers); SIGINT 0.3 s after the first view is asked for.
    scene_dir = scene_dir_of(bigger)
    script = textwrap.dedent(f"""
        import os, signal, sys, threading, time
        import numpy as np
        import sml
        scene = sml.read_scene({str(scene_dir)!r})
        arrays = [np.load(v.likelihood_path) for v in scene.views]
        views = scene.views * 10
        calls = []
        def slow(i):
            calls.append(i)
            time.sleep(0.4)
            return arrays[i % len(arrays)]
        scene.views = views
        # The signal comes once the labeling runs (the first view was asked for).
        def interrupt():
            while not calls:
                time.sleep(0.01)
            time.sleep(0.3)
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=interrupt, daemon=True).start()
        start = time.perf_counter()
        try:
            sml.label_scene(scene, out={str(tmp_path / 'out')!r}, likelihoods=slow, threads=2)
        except KeyboardInterrupt:
            print("views asked", len(calls), "interrupted after", time.perf_counter() - start)
            sys.exit(0)
        print("not interrupted")
        sys.exit(1)
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ))
    assert p.returncode == 0, p.stdout + p.stderr
    print(p.stdout)
    words = p.stdout.split()
    elapsed, asked = float(words[-1]), int(words[2])
    # 40 views of 0.4 s on 2 workers would take 8 s; interrupted, a few views were asked for.
    assert elapsed < 4.0 and 1 <= asked < 40, p.stdout
    # Nothing was written (the outputs appear together or not at all).
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def scene_dir_of(bigger):
    return bigger[0].root


def test_threads_do_not_change_the_result(bigger):
    scene, arrays = bigger
    args = (scene.vertices, scene.faces, scene.views, scene.classes)
    one = sml.label(*args, likelihoods=arrays, threads=1)
    two = sml.label(*args, likelihoods=arrays, threads=2)
    assert one.labels.tobytes() == two.labels.tobytes()
    assert np.array_equal(one.posteriors, two.posteriors)
