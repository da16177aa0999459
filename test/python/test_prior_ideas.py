# SPDX-License-Identifier: GPL-3.0-or-later
"""Issue 13's kept candidates as keywords: prior_rounds, prior_rounds_settle, frequency_weight,
orientation_weight and prior="local_gravity" give the labels of `sml label --prior-rounds`,
`--prior-rounds-settle`, `--frequency-weight`, `--orientation-weight` and `--prior local_gravity` on the
same scene, change the default's labels, and are checked like the program's flags."""

import pytest

import sml
from conftest import load_likelihoods, program_labels, run_program

# keywords -> the program's flags
CASES = [
    ({"prior_rounds": 4}, ["--prior-rounds", "4"]),
    ({"prior_rounds": 4, "prior_rounds_settle": 1.0}, ["--prior-rounds", "4", "--prior-rounds-settle", "1"]),
    ({"frequency_weight": 2.0}, ["--frequency-weight", "2"]),
    ({"orientation_weight": 0.5}, ["--orientation-weight", "0.5"]),
    ({"prior": "local_gravity"}, ["--prior", "local_gravity"]),
]


@pytest.fixture(scope="module")
def default_labels(street, tmp_path_factory):
    out = tmp_path_factory.mktemp("default")
    run_program("label", "--scene", street, "--out", out)
    return program_labels(out)


@pytest.mark.parametrize("keywords,flags", CASES, ids=[" ".join(f) for _, f in CASES])
def test_keywords_give_the_programs_labels(street, tmp_path, default_labels, keywords, flags):
    out = tmp_path / "program"
    run_program("label", "--scene", street, "--out", out, *flags)
    expected = program_labels(out)
    assert expected.tobytes() != default_labels.tobytes(), "the option changes the default's labels on this scene"

    r = sml.label_scene(str(street), **keywords)
    assert r.labels.tobytes() == expected.tobytes()
    scene = sml.read_scene(street)
    a = sml.label(scene.vertices, scene.faces, scene.views, scene.classes, likelihoods=load_likelihoods(scene),
                  **keywords)
    assert a.labels.tobytes() == expected.tobytes()


def test_rounds_are_reported(street):
    # settle 0: every round runs; settle 1: the second round stops them
    r = sml.label_scene(str(street), prior_rounds=4, prior_rounds_settle=0.0)
    rounds = r.report["result"]["prior_rounds"]
    assert r.report["parameters"]["prior_rounds"] == 4
    assert r.report["parameters"]["prior_rounds_settle"] == 0.0
    assert len(rounds) == 4
    assert all(k["faces_changed"] >= 0 for k in rounds)
    assert len(sml.label_scene(str(street), prior_rounds=4, prior_rounds_settle=1.0).report["result"]
               ["prior_rounds"]) == 2
    one = sml.label_scene(str(street))
    assert len(one.report["result"]["prior_rounds"]) == 1


def test_defaults_are_the_librarys():
    d = sml.default_options()
    assert d["prior_rounds"] == 1
    assert d["prior_rounds_settle"] == 0.001
    assert d["frequency_weight"] == 1.0
    assert d["orientation_weight"] == 1.0


def test_explicit_defaults_are_the_default(street, default_labels):
    r = sml.label_scene(str(street), prior_rounds=1, prior_rounds_settle=0.001, frequency_weight=1.0,
                        orientation_weight=1.0)
    assert r.labels.tobytes() == default_labels.tobytes()


@pytest.mark.parametrize("keywords", [{"prior_rounds": 0}, {"prior_rounds": 1001}, {"prior_rounds": 2.5},
                                      {"prior_rounds_settle": 1.5}, {"prior_rounds_settle": float("nan")},
                                      {"frequency_weight": -1.0}, {"orientation_weight": float("inf")},
                                      {"orientation_weight": "much"}])
def test_bad_values_are_named(street, keywords):
    (name,) = keywords
    with pytest.raises(Exception, match=name):
        sml.label_scene(str(street), **keywords)


def test_soft_statistics_are_gone(street):
    assert "counting" not in sml.default_options()
    with pytest.raises(TypeError, match="histogram_counting"):
        sml.label_scene(str(street), histogram_counting="posterior")
