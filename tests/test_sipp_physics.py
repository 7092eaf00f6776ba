"""The SIPP stability loop is exact over the plans its proof covers.

Ground truth: a breadth-first search over every plan in which each object moves at most
twice (tests/bfs.py: stable_optimum, independent of SIPP's model and schedule search),
asking the same stability checker about every arrangement it visits.
"""

from __future__ import annotations

import pytest
from bfs import stable_optimum
from instances import stable_small, stable_wall

from mortplan import solve, validate
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, MortObject
from mortplan.model.io import check_arrangements
from mortplan.model.plan import Status
from mortplan.physics import make_checker, replay

CUBE = Shape.make_box(0.6, 0.6, 0.6)


def cube(oid, start, goal):
    return MortObject(oid, CUBE, Pose(*start), Pose(*goal))


# The paper's Fig. 1 situation: "2" overhangs its support "0" and is held by "3" beside it;
# taking "3" away first drops "2". Combinatorially 4 moves suffice ("0" and "2" may stay);
# a stable plan must lift "2" as well: 6 moves, objects 1-3 twice each (as the paper says).
FIG1 = Instance("fig1", (
    cube("0", (0, 0, 0.3), (0, 0, 0.3)),
    cube("1", (0, 1.2, 0.3), (0, 1.0, 0.9)),
    cube("2", (0, 0.4, 0.9), (0, 0.4, 0.9)),
    cube("3", (0, 1.0, 0.9), (0, 1.2, 0.3)),
))
# The paper's Fig. 3 situation: the two top blocks hold each other up; whichever goes first,
# the other falls, so no stable plan exists.
FIG3 = Instance("fig3", (
    cube("0", (0, 0, 0.3), (0, 0, 0.3)),
    cube("1", (0, 1.4, 0.3), (0, 1.0, 0.9)),
    cube("2", (0, 0.4, 0.9), (0, 0.4, 0.9)),
    cube("3", (0, 1.0, 0.9), (0, 1.4, 0.3)),
))


@pytest.fixture(scope="module")
def static():
    with make_checker("static") as chk:
        yield chk


def test_figures_are_well_formed():
    check_arrangements(FIG1)
    check_arrangements(FIG3)


def test_matches_exhaustive_stable_search(static):
    counts = {"changed": 0, "reordered": 0, "infeasible": 0, "generalised": 0}
    cases = [stable_small(seed, static) for seed in range(40)] + [stable_wall(seed, static) for seed in range(160)]
    for inst in cases:
        truth = stable_optimum(inst, lambda locs: static.check(inst, locs).stable)
        res = solve(inst, "sipp", stability="static")
        plain = solve(inst, "sipp", stability="none")
        counts["generalised"] += bool(res.stats.get("generalised_cuts"))
        if truth is None:
            counts["infeasible"] += 1
            assert res.status is Status.INFEASIBLE, inst.name
            continue
        assert res.status is Status.OPTIMAL, inst.name
        assert res.num_moves == truth[0], (inst.name, res.num_moves, truth[0])
        assert validate(inst, res.moves).ok
        assert replay(inst, res.moves, static).stable
        if truth[0] > plain.num_moves:
            counts["changed"] += 1
        elif not replay(inst, plain.moves, static).stable:
            counts["reordered"] += 1
    # physics must matter on this set, and conditional generalised cuts (planners/sipp/cuts.py)
    # must have refuted buffer sets, or the test proves nothing about the loop
    assert counts["changed"] >= 2 and counts["reordered"] >= 1 and counts["infeasible"] >= 5, counts
    assert counts["generalised"] >= 2, counts


@pytest.mark.parametrize("mode", ["static", "pybullet"])
def test_paper_figures(mode):
    assert solve(FIG1, "sipp", stability="none").num_moves == 4
    res = solve(FIG1, "sipp", stability=mode)
    assert res.status is Status.OPTIMAL and res.num_moves == 6
    assert sorted(m.object for m in res.moves) == ["1", "1", "2", "2", "3", "3"]
    with make_checker("pybullet") as chk:
        assert replay(FIG1, res.moves, chk).stable
        truth = stable_optimum(FIG1, lambda locs: chk.check(FIG1, locs).stable)
    assert truth[0] == 6
    res3 = solve(FIG3, "sipp", stability=mode)
    assert res3.status is Status.INFEASIBLE
    assert "at most twice" in res3.stats["reason"]


def test_placement_order_counterweight_first():
    """A plank balanced on a cube: the overhang load O tips it unless the counterweight W is
    already there. Both become placeable at once; the plain decoder takes O first."""
    plank = Shape.make_box(0.6, 3.0, 0.3)
    inst = Instance("counterweight", (
        MortObject("C", CUBE, Pose(5, 0, 0.3), Pose(0, 0, 0.3)),
        MortObject("O", CUBE, Pose(5, 6, 0.3), Pose(0, 1.2, 1.2)),
        MortObject("P", plank, Pose(5, 3, 0.15), Pose(0, 0, 0.75)),
        MortObject("W", CUBE, Pose(5, 8, 0.3), Pose(0, -0.6, 1.2)),
    ))
    check_arrangements(inst)
    plain = solve(inst, "sipp", stability="none")
    order = [m.object for m in plain.moves]
    assert order.index("O") < order.index("W")
    with make_checker("pybullet") as chk:
        assert not replay(inst, plain.moves, chk).stable  # pybullet itself: O first topples
        res = solve(inst, "sipp", stability="pybullet")
        assert res.status is Status.OPTIMAL and res.num_moves == 4
        order = [m.object for m in res.moves]
        assert order.index("W") < order.index("O")
        assert replay(inst, res.moves, chk).stable


def test_greedy_reports_a_toppling_plan_as_unsolved(static):
    seen = 0
    for seed in range(100):
        inst = stable_wall(seed, static)
        plain = solve(inst, "greedy", stability="none")
        rep = replay(inst, plain.moves, static)
        res = solve(inst, "greedy", stability="static")
        if rep.stable:
            assert res.status is Status.FEASIBLE and res.moves == plain.moves
        else:
            seen += 1
            assert res.status is Status.UNSOLVED and res.moves == ()
            assert res.stats["first_unstable_move"] == rep.first_unstable
    assert seen >= 3


def test_sliced_schedule_searches_stay_exact(static, monkeypatch):
    """With slices so short that schedule searches run out of them, skipped buffer sets are
    searched again (twice the slice each time) before any dearer one: the answers are still
    the exhaustive search's."""
    from mortplan.planners.sipp import physics_loop

    monkeypatch.setattr(physics_loop, "MIN_SLICE_S", 1e-6)
    monkeypatch.setattr(physics_loop, "SLICE_FRACTION", 0.0)
    revisited = 0
    cases = [stable_wall(seed, static) for seed in range(50)]
    for inst in cases:
        truth = stable_optimum(inst, lambda locs, inst=inst: static.check(inst, locs).stable)
        res = solve(inst, "sipp", stability="static", tilt=0, time_limit=60)
        revisited += res.stats.get("revisited", 0)
        if truth is None:
            assert res.status is Status.INFEASIBLE, (inst.name, res.stats)
            continue
        assert res.status is Status.OPTIMAL, (inst.name, res.stats)
        assert res.num_moves == truth[0], (inst.name, res.num_moves, truth[0])
    assert revisited >= 5, revisited
