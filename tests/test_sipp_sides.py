"""The side search: a side of a pile with no stable order proves that no plan exists.

Two claims of mortplan/planners/sipp/sides.py are checked against searches that do not share
its reasoning: its depth-first search (refuted sets remembered, an object that touches nothing
moved at once) answers as trying every order of the part's moves does; and whenever it calls a
side unbuildable, the exhaustive search of tests/bfs.py finds no stable plan in the two-move
class. Then the loop: it answers ``infeasible`` with the side's reason where its schedule
searches would have to meet the same fall under every buffer set.
"""

from __future__ import annotations

import itertools
from collections import Counter

import pytest
from bfs import stable_optimum
from instances import plank_on_cube, stable_disjoint_wall, stable_small

from mortplan import api
from mortplan.graphs import dependencies
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import check_arrangements
from mortplan.physics import make_checker
from mortplan.planners.sipp.sides import _PartSearch, parts, unbuildable


@pytest.fixture(scope="module")
def static():
    with make_checker("static") as chk:
        yield chk


def _cases(static):
    return [stable_disjoint_wall(seed, static) for seed in range(150)] + [stable_small(seed, static) for seed in range(40)]


def _every_order_fails(inst, deps, part, static) -> bool:
    """Brute force: no order of the part's moves (each after what its pose needs) keeps the
    part alone stable after every move."""
    objs = sorted(part.objects)
    goal = part.loc is Loc.GOAL

    def table(done):
        if goal:
            return tuple(Loc.GOAL if i in done else Loc.BUFFER for i in range(len(inst)))
        return tuple(Loc.START if i in part.objects and i not in done else Loc.BUFFER for i in range(len(inst)))

    for perm in itertools.permutations(objs):
        done: set[int] = set()
        for k in perm:
            # a goal pose after everything under it; a start pose after everything over it
            needs = deps.goal_below[k] if goal else {j for j in objs if k in deps.start_below[j]}
            if not (needs & part.objects) <= done:
                break
            done.add(k)
            if not static.check(inst, table(done)).stable:
                break
        else:
            return False
    return True


def test_part_search_equals_trying_every_order(static):
    seen: Counter = Counter()
    for inst in _cases(static):
        deps = dependencies(inst)
        for part in parts(deps):
            if len(part.objects) > 7:
                continue
            found = _PartSearch(deps, static, part, 0.0).run(float("inf"))
            assert found is not None
            assert found is not _every_order_fails(inst, deps, part, static), (inst.name, part)
            seen[(part.loc, found)] += 1
    # both answers on both sides, or this proves little about either
    assert all(seen[(loc, ok)] >= 3 for loc in (Loc.START, Loc.GOAL) for ok in (True, False)), seen


def test_an_unbuildable_side_means_no_stable_plan(static):
    seen: Counter = Counter()
    for inst in _cases(static):
        deps = dependencies(inst)
        res = unbuildable(deps, static, float("inf"))
        assert res.decided
        if res.reason is None:
            continue
        seen["goal" if res.reason.startswith("the goal") else "start"] += 1
        assert stable_optimum(inst, lambda locs, inst=inst: static.check(inst, locs).stable) is None, inst.name
    assert seen["goal"] >= 3 and seen["start"] >= 3, seen


def _seesaw() -> Instance:
    """A plank on a cube at the goal with a cube on each end, far enough out that either end
    alone tips it: the goal stands, but no order of placing it does. Four loose cubes beside
    it multiply the orders a schedule search meets the same fall in."""
    return plank_on_cube("seesaw", -1.2, 4)


def test_the_loop_answers_infeasible_with_the_sides_reason(static):
    inst = _seesaw()
    n = len(inst)
    # the goal stands, and each half-built seesaw tips (the premise of the case)
    assert static.check(inst, (Loc.GOAL,) * n).stable
    idx = inst.index
    for end in ("W", "O"):
        locs = [Loc.BUFFER] * n
        for name in ("C", "P", end):
            locs[idx[name]] = Loc.GOAL
        assert not static.check(inst, tuple(locs)).stable, end
    assert stable_optimum(inst, lambda locs: static.check(inst, locs).stable) is None
    out = api.solve(inst, "sipp", stability="static", tilt=0.0, time_limit=60)
    assert out.status.value == "infeasible"
    reason = out.stats["reason"]
    assert reason.startswith("the goal pile cannot be built"), reason
    assert "'O', 'W' are never placed" in reason, reason


class _HeldByAStart:
    """A stub checker for :func:`test_a_side_that_a_start_pose_touches_is_not_judged_alone`:
    the half-built seesaw stands while the tall start pose of 'S' touches the plank's end (a
    verdict of the plank's contact group, as the physical assumption allows), else it tips."""

    name = "stub"
    tilt = 0.0

    def __init__(self, inst: Instance) -> None:
        self.idx = inst.index

    def cheap_verdict(self, inst, locs):
        return None

    def check(self, inst, locs):
        from mortplan.physics import StabilityReport

        def at(name, loc):
            return locs[self.idx[name]] is loc

        half = at("P", Loc.GOAL) and at("W", Loc.GOAL) != at("O", Loc.GOAL)
        return StabilityReport(not (half and not at("S", Loc.START)))


def test_a_side_that_a_start_pose_touches_is_not_judged_alone():
    """The seesaw again, with a tall box 'S' whose start stands against the plank's end: its goal
    side is unbuildable alone, but with 'S' still at its start it can be built, and the plan
    exists. The side search must not claim that goal pile (it is not a part)."""
    base = _seesaw()
    tall = Shape.make_box(0.6, 0.6, 1.2)
    inst = Instance("seesaw-held", base.objects + (MortObject("S", tall, Pose(0, 1.8, 0.6), Pose(5, -5, 0.6)),))
    check_arrangements(inst)
    deps = dependencies(inst)
    stub = _HeldByAStart(inst)
    assert stable_optimum(inst, lambda locs: stub.check(inst, locs).stable) is not None
    assert not any(inst.index["P"] in p.objects for p in parts(deps) if p.loc is Loc.GOAL)
    res = unbuildable(deps, stub, float("inf"))
    assert res.decided and res.reason is None, res.reason


def test_a_side_search_cut_short_goes_on_where_it_stopped(static):
    """Runs with deadlines a few checks away reach the same answer, after the same sets and
    checks, as one run without a deadline."""
    import time

    from mortplan.planners.sipp.sides import SideSearch

    inst = _seesaw()
    deps = dependencies(inst)
    whole = unbuildable(deps, static, float("inf"))
    search = SideSearch(deps, static)
    runs, step = 0, 0.0
    while True:
        runs += 1
        res = search.run(time.perf_counter() + step)
        if res.decided or runs > 10000:
            break
        if search.current is not None:
            step = 1.2 * max(search.current.longest_check, 1e-5)  # room for about one check
    assert res.decided and res.reason == whole.reason, res.reason
    assert (res.sets, res.checks) == (whole.sets, whole.checks)
    assert runs >= 3, runs
