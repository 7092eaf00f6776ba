"""The scenario generators: counts, well-formed arrangements, determinism, layouts, and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mortplan.cli import main
from mortplan.model.geometry import EPS, Placed, footprints_overlap, on_table, rests_on
from mortplan.model.instance import Instance
from mortplan.model.io import instance_from_json, instance_to_json, load_instance
from mortplan.scenarios import pyramid2d, pyramid3d, random_pile

SEEDS = range(25)
LAYOUTS = ("in-place", "disjoint")


def _dump(inst: Instance) -> str:
    return json.dumps(instance_to_json(inst), sort_keys=True)


def _arrangements(inst: Instance) -> list[list[Placed]]:
    return [[o.at_start for o in inst.objects], [o.at_goal for o in inst.objects]]


def _supports(placed: list[Placed]) -> list[list[int]]:
    """For each object, the objects it rests on (all pairs, no shortcuts)."""
    return [[j for j, q in enumerate(placed) if j != i and rests_on(p, q)] for i, p in enumerate(placed)]


def _well_formed(inst: Instance) -> None:
    # the full input checks accept it (collisions, floating, sinking), after a JSON round trip
    again = instance_from_json(json.loads(_dump(inst)), inst.name)
    assert _dump(again) == _dump(inst)
    ids = inst.ids
    assert len(set(ids)) == len(ids)
    for placed in _arrangements(inst):
        sup = _supports(placed)
        for k, p in enumerate(placed):
            assert on_table(p) or sup[k], (inst.name, ids[k])
            assert not (on_table(p) and sup[k])


def _generated(kind: str, size: int, layout: str, seed: int) -> Instance:
    return {"pyramid2d": pyramid2d, "pyramid3d": pyramid3d, "random-pile": random_pile}[kind](size, layout, seed)


# --- counts and shapes ------------------------------------------------------------------------


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("m", [1, 2, 3, 5, 8])
def test_pyramid2d(m: int, layout: str) -> None:
    for seed in range(5):
        inst = pyramid2d(m, layout, seed)
        assert len(inst) == m * (m + 1) // 2
        _well_formed(inst)
        for placed in _arrangements(inst):
            sup = _supports(placed)
            layers = sorted({round(p.bottom, 9) for p in placed})
            assert layers == [float(i) for i in range(m)]
            for i in range(m):
                assert sum(1 for p in placed if round(p.bottom, 9) == i) == m - i
            # every upper cube on exactly two below
            for p, s in zip(placed, sup):
                assert len(s) == (0 if on_table(p) else 2)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("m", [1, 2, 3, 4, 6])
def test_pyramid3d(m: int, layout: str) -> None:
    for seed in range(3):
        inst = pyramid3d(m, layout, seed)
        assert len(inst) == sum(k * k for k in range(1, m + 1))
        _well_formed(inst)
        for placed in _arrangements(inst):
            sup = _supports(placed)
            for i in range(m):
                assert sum(1 for p in placed if round(p.bottom, 9) == i) == (m - i) ** 2
            for p, s in zip(placed, sup):
                assert len(s) == (0 if on_table(p) else 4)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize(("n", "seeds"), [(1, 25), (3, 25), (8, 25), (15, 10), (30, 4)])
def test_random_pile(n: int, seeds: int, layout: str) -> None:
    for seed in range(seeds):
        inst = random_pile(n, layout, seed)
        assert len(inst) == n
        _well_formed(inst)
        for o in inst.objects:
            assert 0 <= o.start.x <= 5 and 0 <= o.start.y <= 5
        for placed in _arrangements(inst):
            sup = _supports(placed)
            for k, p in enumerate(placed):
                assert p.shape.box == (1.0, 1.0) and p.shape.height == 1.0 and p.pose.yaw == 0.0
                # stacked on what it overlaps: the cube lies on the highest thing under it
                under = [
                    q.top
                    for j, q in enumerate(placed)
                    if j != k and footprints_overlap(p, q) and q.top <= p.bottom + EPS
                ]
                assert abs(p.bottom - max(under, default=0.0)) < EPS
                if sup[k]:
                    # a necessary condition of the center-over-support test: the center lies in the
                    # bounding box of the contact rectangles
                    x0 = max(min(placed[j].bounds[0] for j in sup[k]), p.bounds[0])
                    x1 = min(max(placed[j].bounds[2] for j in sup[k]), p.bounds[2])
                    y0 = max(min(placed[j].bounds[1] for j in sup[k]), p.bounds[1])
                    y1 = min(max(placed[j].bounds[3] for j in sup[k]), p.bounds[3])
                    assert x0 < p.pose.x < x1 and y0 < p.pose.y < y1, (inst.name, k)


# --- determinism ------------------------------------------------------------------------------


@pytest.mark.parametrize(("kind", "size"), [("pyramid2d", 4), ("pyramid3d", 3), ("random-pile", 8)])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_same_seed_same_instance_other_seed_other_instance(kind: str, size: int, layout: str) -> None:
    dumps = [_dump(_generated(kind, size, layout, seed)) for seed in range(10)]
    assert dumps == [_dump(_generated(kind, size, layout, seed)) for seed in range(10)]
    # seeds differ in name; they differ in content too (labels or poses)
    bodies = [json.dumps(json.loads(d)["objects"]) for d in dumps]
    assert len(set(bodies)) == len(bodies)
    names = [json.loads(d)["name"] for d in dumps]
    assert all(name.endswith(f"-{layout}-s{seed}") for seed, name in zip(range(10), names))


# --- layouts ----------------------------------------------------------------------------------


@pytest.mark.parametrize(("kind", "size"), [("pyramid2d", 2), ("pyramid2d", 5), ("pyramid3d", 3), ("random-pile", 8)])
def test_disjoint_layouts_are_disjoint(kind: str, size: int) -> None:
    for seed in SEEDS:
        inst = _generated(kind, size, "disjoint", seed)
        starts, goals = _arrangements(inst)
        for s in starts:
            for g in goals:
                assert not footprints_overlap(s, g), inst.name
        # the goal region lies wholly apart: no start footprint reaches into its x range
        assert max(p.bounds[2] for p in starts) < min(p.bounds[0] for p in goals)


@pytest.mark.parametrize(("kind", "size"), [("pyramid2d", 4), ("pyramid3d", 3)])
def test_in_place_pyramids_permute_labels(kind: str, size: int) -> None:
    permuted = 0
    for seed in SEEDS:
        inst = _generated(kind, size, "in-place", seed)
        starts = sorted(tuple(o.start.as_list()) for o in inst.objects)
        goals = sorted(tuple(o.goal.as_list()) for o in inst.objects)
        assert starts == goals
        permuted += any(not o.same_pose for o in inst.objects)
    assert permuted == len(SEEDS)


def test_in_place_random_piles_share_the_region() -> None:
    for seed in SEEDS:
        inst = random_pile(8, "in-place", seed)
        for o in inst.objects:
            for p in (o.start, o.goal):
                assert 0 <= p.x <= 5 and 0 <= p.y <= 5
        starts, goals = _arrangements(inst)
        assert any(footprints_overlap(s, g) for s in starts for g in goals)


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="layout"):
        pyramid2d(3, "sideways", 0)
    with pytest.raises(ValueError, match="layers"):
        pyramid3d(0, "in-place", 0)
    with pytest.raises(ValueError, match="objects"):
        random_pile(0, "in-place", 0)


# --- the CLI ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "count"),
    [
        (["pyramid2d", "--layers", "4"], 10),
        (["pyramid3d", "--layers", "3", "--layout", "disjoint", "--seed", "4"], 14),
        (["random-pile", "--objects", "7", "--seed", "2"], 7),
    ],
)
def test_cli_generate_writes_a_loadable_file(
    argv: list[str], count: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sub" / "p.json"
    assert main(["generate", *argv, "-o", str(out)]) == 0
    inst = load_instance(out)
    assert len(inst) == count
    assert capsys.readouterr().out == f"wrote {out}: {inst.name}, {count} objects\n"
    # the same command gives the same bytes
    again = tmp_path / "again.json"
    assert main(["generate", *argv, "-o", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["random-pile", "--layers", "3"], "random-pile takes --objects N (and no --layers)"),
        (["random-pile", "--objects", "3", "--layers", "3"], "random-pile takes --objects N (and no --layers)"),
        (["pyramid2d", "--objects", "3"], "pyramid2d takes --layers M (and no --objects)"),
        (["pyramid3d"], "pyramid3d takes --layers M (and no --objects)"),
        (["pyramid2d", "--layers", "0"], "Invalid value for '--layers'"),
        (["pyramid2d", "--layers", "2", "--layout", "sideways"], "Invalid value for '--layout'"),
        (["hexagon", "--layers", "2"], "'hexagon' is not one of 'pyramid2d', 'pyramid3d', 'random-pile'"),
    ],
)
def test_cli_generate_usage_errors(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p.json"
    assert main(["generate", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mortplan: error: ") and message in err and err.count("\n") == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_cli_generate_needs_an_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["generate", "pyramid2d", "--layers", "2"]) == 2
    assert "Missing option '-o'" in capsys.readouterr().err
