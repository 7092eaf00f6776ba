"""Hand-built cases, one per point of the paper notes, with the optimum worked out by hand.

Each case also states what the paper's ILP, read literally, would answer, and the
BFS (independent of the planners) must agree with the hand-worked optimum.
"""

from __future__ import annotations

import pytest
from bfs import optimum

from mortplan import solve, validate
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import check_arrangements
from mortplan.model.plan import Status

CUBE = Shape.make_box(1, 1, 1)
PLANK = Shape.make_box(2, 1, 1)


def obj(oid, start, goal, shape=CUBE):
    return MortObject(oid, shape, Pose(*start), Pose(*goal))


def inst(name, *objs):
    i = Instance(name, tuple(objs))
    check_arrangements(i)
    return i


CASES = {
    # Note 1 (b_j -> b_i): two-block tower reversed. b (on top) must leave first, its goal is
    # where a stands, so b is buffered; a's goal is on b's goal, so a is buffered too: 4 moves.
    # The literal ILP buffers a only and answers 3 with b placed onto a's spot.
    "two-tower-reversed": (
        inst("two-tower-reversed", obj("a", (0, 0, 0.5), (0, 0, 1.5)), obj("b", (0, 0, 1.5), (0, 0, 0.5))),
        4,
    ),
    # Note 2 (closure): three-block tower reversed onto itself, the middle block keeps its pose.
    # c -> buffer, b -> buffer, a -> buffer (c's goal is a's spot), c, b, a to goals: 6 moves.
    "three-tower-reversed": (
        inst(
            "three-tower-reversed",
            obj("a", (0, 0, 0.5), (0, 0, 2.5)),
            obj("b", (0, 0, 1.5), (0, 0, 1.5)),
            obj("c", (0, 0, 2.5), (0, 0, 0.5)),
        ),
        6,
    ),
    # Note 3a (i's goal covers j's start): plank p's goal rests on a settled cube k and overhangs
    # j's start spot; j's goal is on the plank. j must leave before p lands and come back after:
    # j -> buffer, p -> goal, j -> goal: 3 moves. The literal ILP (no overhead blockage) says 2
    # and buries j under p.
    "overhang-covers-start": (
        inst(
            "overhang-covers-start",
            obj("k", (0, 0, 0.5), (0, 0, 0.5)),
            obj("j", (1.2, 0, 0.5), (0.2, 0, 1.5 + 1)),
            obj("p", (6, 0, 0.5), (0.5, 0, 1.5), PLANK),
        ),
        3,
    ),
    # Note 3b (j's start lies over i's goal): plank q starts on cube k overhanging spot X; cube i's
    # goal is X, under the overhang; q's goal is on i's goal. q must leave before i goes under it
    # and land after: q -> buffer, i -> goal, q -> goal: 3 moves.
    "overhang-covered-goal": (
        inst(
            "overhang-covered-goal",
            obj("k", (0, 0, 0.5), (0, 0, 0.5)),
            obj("q", (0.5, 0, 1.5), (1.6, 0, 1.5), PLANK),
            obj("i", (6, 0, 0.5), (1.6, 0, 0.5)),
        ),
        3,
    ),
    # Note 2/3 (overhang, not support): plank t's goal rests on the settled stack k, s and overhangs
    # cube m's goal two layers up without touching it, so m must be placed before t. At start t lies
    # on m, so t leaves first and must wait in the buffer: t -> buffer, m -> goal, t -> goal: 3
    # moves. Support pairs alone (the literal ILP) see no relation between t and m and answer 2.
    "overhang-two-layers": (
        inst(
            "overhang-two-layers",
            obj("k", (0, 0, 0.5), (0, 0, 0.5)),
            obj("s", (0, 0, 1.5), (0, 0, 1.5)),
            obj("t", (8, 0, 1.5), (0.5, 0, 2.5), PLANK),
            obj("m", (8, 0, 0.5), (1.2, 0, 0.5)),
        ),
        3,
    ),
    # Note 2 (closure): a staircase in the goal: i on plank m on cube k, with i not over k.
    # i starts on a settled cube z, overhanging k's goal spot. i must leave before k lands, and
    # land after m, which lands after k: i -> buffer, k, m, i -> goal: 4 moves. Only the closure
    # of "below in the goal" (i above m above k) connects i with k.
    "staircase-closure": (
        inst(
            "staircase-closure",
            obj("z", (-1.2, 0, 0.5), (-1.2, 0, 0.5)),
            obj("i", (-0.4, 0, 1.5), (1.7, 0, 2.5)),
            obj("k", (5, 0, 0.5), (0, 0, 0.5)),
            obj("m", (8, 0, 0.5), (1.2, 0, 1.5), PLANK),
        ),
        4,
    ),
    # Note 4 (objects that stay): the bottom cube keeps its pose and what lies under it does not
    # change; b leaves the top, c takes its place: 2 moves, where n + sum(b) would charge 3.
    "stay-bottom": (
        inst(
            "stay-bottom",
            obj("a", (0, 0, 0.5), (0, 0, 0.5)),
            obj("b", (0, 0, 1.5), (3, 0, 0.5)),
            obj("c", (6, 0, 0.5), (0, 0, 1.5)),
        ),
        2,
    ),
    # Nothing moves: 0 moves.
    "all-stay": (inst("all-stay", obj("a", (0, 0, 0.5), (0, 0, 0.5)), obj("b", (0, 0, 1.5), (0, 0, 1.5))), 0),
    # Swap two table cubes: one must visit the buffer: 3 moves.
    "swap": (inst("swap", obj("a", (0, 0, 0.5), (3, 0, 0.5)), obj("b", (3, 0, 0.5), (0, 0, 0.5))), 3),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_hand_worked_optimum(name):
    instance, expected = CASES[name]
    assert optimum(instance)[0] == expected, "the independent BFS disagrees with the hand-worked optimum"
    for backend in ("sipp",):
        res = solve(instance, backend, stability="none")
        assert res.status is Status.OPTIMAL
        assert res.num_moves == expected
        assert validate(instance, res.moves).ok
    g = solve(instance, "greedy", stability="none")
    assert validate(instance, g.moves).ok and g.num_moves >= expected


def test_same_pose_object_that_must_move_is_buffered():
    instance, _ = CASES["three-tower-reversed"]
    res = solve(instance, "sipp", stability="none")
    b_moves = [m for m in res.moves if m.object == "b"]
    assert [(m.src, m.dst) for m in b_moves] == [(Loc.GOAL, Loc.BUFFER), (Loc.BUFFER, Loc.GOAL)]


def test_stats_report_buffer_moves_and_bound():
    instance, expected = CASES["overhang-covers-start"]
    res = solve(instance, "sipp", stability="none")
    assert res.buffer_moves == 1
    assert res.to_json()["stats"]["buffer_moves"] == 1
    assert res.stats["best_bound"] == expected
