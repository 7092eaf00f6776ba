"""Suites are data: the shipped ones say what the docs say, and a bad suite file is refused with its key."""

from __future__ import annotations

import pytest

from mortplan.bench.suites import SuiteError, load_suite, parse_suite, shipped_suites, suite_entries, with_overrides


def _pyramid_n(kind: str, layers: int) -> int:
    # layer i (1-based) of an m-layer pyramid holds m-i+1 cubes (2D) or (m-i+1)^2 (3D)
    return sum(k if kind == "pyramid2d" else k * k for k in range(1, layers + 1))


def test_the_shipped_suites():
    assert shipped_suites() == ["paper", "quick"]


def test_paper_suite_is_the_papers_protocol():
    s = load_suite("paper")
    assert s.time_limit == 300
    by = {g.scenario: g for g in s.groups}
    assert set(by) == {"pyramid2d", "pyramid3d", "random-pile"}
    for g in s.groups:
        assert set(g.layouts) == {"in-place", "disjoint"}
    assert max(_pyramid_n("pyramid2d", m) for m in by["pyramid2d"].sizes) == 66
    assert max(_pyramid_n("pyramid3d", m) for m in by["pyramid3d"].sizes) == 55
    assert by["random-pile"].sizes == (10, 20, 30, 40)
    assert len(by["pyramid2d"].seeds) == len(by["pyramid3d"].seeds) == 30
    assert len(by["random-pile"].seeds) == 20
    # the paper runs stability checks on random piles only
    assert by["random-pile"].stability == "pybullet" and s.stability == "none"
    assert {"sipp", "greedy"} <= set(s.backends)


def test_quick_suite_covers_every_scenario_and_layout_small():
    s = load_suite("quick")
    entries = suite_entries(s)
    assert {(e.scenario, e.layout) for e in entries} == {
        (sc, lay) for sc in ("pyramid2d", "pyramid3d", "random-pile") for lay in ("in-place", "disjoint")
    }
    assert max(len(e.instance) for e in entries) <= 14
    assert set(s.backends) == {"sipp", "greedy", "fast-downward-opt"}
    assert len({e.instance.name for e in entries}) == len(entries)


def test_generation_is_deterministic():
    s = load_suite("quick")
    a = [(e.instance.name, e.instance.objects) for e in suite_entries(s)]
    b = [(e.instance.name, e.instance.objects) for e in suite_entries(s)]
    assert a == b


def test_a_users_suite_file(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text(
        'backends = ["naive"]\ntime_limit = 3\n'
        '[[group]]\nscenario = "random-pile"\nlayouts = ["disjoint"]\nobjects = [4]\nseeds = [5, 9]\n'
        '[[group]]\nscenario = "pyramid2d"\nlayers = [2]\ninstances = 2\nfirst_seed = 3\ntime_limit = 1.5\n'
    )
    s = load_suite(str(p))
    assert s.name == "mine"
    entries = suite_entries(s)
    assert [(e.instance.name, e.time_limit) for e in entries] == [
        ("random-pile-n4-disjoint-s5", 3.0),
        ("random-pile-n4-disjoint-s9", 3.0),
        ("pyramid2d-m2-in-place-s3", 1.5),
        ("pyramid2d-m2-in-place-s4", 1.5),
        ("pyramid2d-m2-disjoint-s3", 1.5),
        ("pyramid2d-m2-disjoint-s4", 1.5),
    ]
    # command-line values beat the suite's and every group's own
    o = suite_entries(with_overrides(s, ("a", "b"), 7.0, "static"))
    assert {(e.backends, e.time_limit, e.stability) for e in o} == {(("a", "b"), 7.0, "static")}


BASE = {"backends": ["naive"], "time_limit": 1}


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"backends": ["naive"]}, "s.toml: time_limit: missing"),
        ({**BASE, "time_limit": 0}, "s.toml: time_limit: expected a positive number, got 0"),
        ({**BASE, "backends": []}, "s.toml: backends: expected a non-empty list of strings, got []"),
        ({**BASE, "stability": "wobbly"}, "s.toml: stability: expected one of none, static, pybullet, got 'wobbly'"),
        ({**BASE, "colour": 1}, "s.toml: unexpected key(s) ['colour']"),
        (
            {**BASE, "group": [{"scenario": "tower", "layers": [2]}]},
            "s.toml: group[0].scenario: expected one of pyramid2d, pyramid3d, random-pile, got 'tower'",
        ),
        (
            {**BASE, "group": [{"scenario": "pyramid2d", "objects": [2]}]},
            "s.toml: group[0].objects: pyramid2d takes 'layers', not 'objects'",
        ),
        ({**BASE, "group": [{"scenario": "random-pile"}]}, "s.toml: group[0].objects: missing (the random-pile sizes)"),
        (
            {**BASE, "group": [{"scenario": "pyramid3d", "layers": [0]}]},
            "s.toml: group[0].layers: expected integers >= 1, got [0]",
        ),
        (
            {**BASE, "group": [{"scenario": "pyramid3d", "layers": [2], "layouts": ["inplace"]}]},
            "s.toml: group[0].layouts: expected values among in-place, disjoint, got 'inplace'",
        ),
        (
            {**BASE, "group": [{"scenario": "pyramid3d", "layers": [2], "seeds": [1], "instances": 2}]},
            "s.toml: group[0]: give either 'seeds' or 'instances' (+ 'first_seed'), not both",
        ),
        (
            {**BASE, "group": [{"scenario": "pyramid3d", "layers": [2], "instances": 0}]},
            "s.toml: group[0].instances: expected a positive integer, got 0",
        ),
    ],
)
def test_bad_suites_name_the_key(data, message):
    with pytest.raises(SuiteError) as e:
        parse_suite(data, "s.toml")
    assert str(e.value).startswith(message)


def test_unknown_suite_and_bad_toml(tmp_path):
    with pytest.raises(SuiteError, match="unknown suite 'nope': expected one of paper, quick or a suite TOML file"):
        load_suite("nope")
    p = tmp_path / "broken.toml"
    p.write_text("backends = [\n")
    with pytest.raises(SuiteError, match=r"broken.toml: not TOML: "):
        load_suite(str(p))
