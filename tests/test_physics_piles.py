"""Hand-built piles where order matters, each checked against pybullet driven directly here.

The expected verdicts come from hand statics (centers of mass against support edges,
worked out in the comments), the independent simulation below confirms them, and
both mortplan checkers must agree with it. The simulation uses pybullet's own API
only, not mortplan.physics: boxes on a plane, friction 0.5 per contact, 2 s at 240 Hz,
"falls" when a box's center moves more than 5 % of the smallest side.
"""

from __future__ import annotations

import math

import pybullet as pb
import pytest

from mortplan.graphs import dependencies
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.plan import Move
from mortplan.physics import make_checker, replay
from mortplan.rules import apply_move, move_error

Box = tuple[tuple[float, float, float], tuple[float, float, float]]  # (size, center)


def falls(boxes: list[Box]) -> bool:
    """Simulate axis-aligned boxes on a table in a fresh pybullet client; did any move?"""
    cid = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=cid)
        pb.setPhysicsEngineParameter(fixedTimeStep=1 / 240, physicsClientId=cid)
        plane = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        bodies = [plane]
        for (sx, sy, sz), pos in boxes:
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sz / 2], physicsClientId=cid)
            bodies.append(pb.createMultiBody(sx * sy * sz, shape, basePosition=list(pos), physicsClientId=cid))
        for b in bodies:  # pybullet multiplies the two coefficients of a contact
            pb.changeDynamics(b, -1, lateralFriction=math.sqrt(0.5), physicsClientId=cid)
        for _ in range(480):
            pb.stepSimulation(physicsClientId=cid)
        limit = 0.05 * min(min(size) for size, _ in boxes)
        return any(
            math.dist(pb.getBasePositionAndOrientation(b, physicsClientId=cid)[0], pos) > limit
            for b, (_, pos) in zip(bodies[1:], boxes)
        )
    finally:
        pb.disconnect(physicsClientId=cid)


def instance(name: str, spec: dict[str, tuple[tuple[float, float, float], tuple, tuple]]) -> Instance:
    """Boxes id -> (size, start center, goal center)."""
    return Instance(
        name, tuple(MortObject(k, Shape.make_box(*size), Pose(*s), Pose(*g)) for k, (size, s, g) in spec.items())
    )


def boxes_of(inst: Instance, state: tuple[Loc, ...]) -> list[Box]:
    out = []
    for o, loc in zip(inst.objects, state):
        if loc is not Loc.BUFFER:
            p = o.placed(loc).pose
            out.append(((*o.shape.box, o.shape.height), (p.x, p.y, p.z)))
    return out


@pytest.fixture(scope="module")
def checkers():
    with make_checker("pybullet") as bullet, make_checker("static") as static, make_checker("combined") as both:
        yield {"pybullet": bullet, "static": static, "combined": both}


def agree(checkers, inst: Instance, state: tuple[Loc, ...], expected_stable: bool) -> None:
    """The hand statics, the direct simulation and every checker give the same verdict."""
    assert falls(boxes_of(inst, state)) is (not expected_stable)
    for name, chk in checkers.items():
        assert chk.check(inst, state).stable is expected_stable, name


# (a) removal order. A: cube on the table, x in [-0.5, 0.5]. B: plank 3 x 1 x 0.5 (mass 1.5)
# on A, x in [-1.2, 1.8], center 0.3. C, D: cubes on B at x = -0.7 and x = 1.3.
# Centers of mass over A's edge at 0.5: B+C+D 1.05/3.5 = 0.3 (stands), B+C -0.25/2.5 = -0.1
# (stands), B alone 0.3 (stands), B+D 1.75/2.5 = 0.7 (tips over the edge by 0.2).
REMOVAL = instance(
    "removal-order",
    {
        "A": ((1, 1, 1), (0, 0, 0.5), (0, 4, 0.5)),
        "B": ((3, 1, 0.5), (0.3, 0, 1.25), (3, 4, 0.25)),
        "C": ((1, 1, 1), (-0.7, 0, 2.0), (6, 4, 0.5)),
        "D": ((1, 1, 1), (1.3, 0, 2.0), (8, 4, 0.5)),
    },
)


def test_removal_order_matters(checkers):
    s, b = Loc.START, Loc.BUFFER
    agree(checkers, REMOVAL, (s, s, s, s), True)
    agree(checkers, REMOVAL, (s, s, b, s), False)  # C first: B tips under D
    agree(checkers, REMOVAL, (s, s, s, b), True)  # D first
    agree(checkers, REMOVAL, (s, s, b, b), True)


def test_replay_names_the_removal_that_tips(checkers):
    bad = [Move("C", Loc.START, Loc.GOAL), Move("D", Loc.START, Loc.GOAL), Move("B", Loc.START, Loc.GOAL)]
    good = [Move("D", Loc.START, Loc.GOAL), Move("C", Loc.START, Loc.GOAL), Move("B", Loc.START, Loc.GOAL)]
    good.append(Move("A", Loc.START, Loc.GOAL))
    for chk in checkers.values():
        assert replay(REMOVAL, bad, chk).first_unstable == 0
        assert replay(REMOVAL, good, chk).first_unstable is None


# (b) placement order, the goal side. A: cube at x = 10, edge at 10.5. B: plank 4 x 1 x 0.4
# (mass 1.6) at x = 10.3 on A. C: counterweight cube at x = 8.8 on B. D: box 1.5 x 1 x 0.5
# (mass 0.75) at x = 11.55 on B, over the edge. B alone 10.3 (stands), B+D 25.14/2.35 = 10.70
# (tips by 0.2), B+C 25.28/2.6 = 9.72 (stands), B+C+D 33.94/3.35 = 10.13 (stands).
PLACEMENT = instance(
    "placement-order",
    {
        "A": ((1, 1, 1), (0, 0, 0.5), (10, 0, 0.5)),
        "B": ((4, 1, 0.4), (0, 3, 0.2), (10.3, 0, 1.2)),
        "C": ((1, 1, 1), (0, 5, 0.5), (8.8, 0, 1.9)),
        "D": ((1.5, 1, 0.5), (0, 7, 0.25), (11.55, 0, 1.65)),
    },
)


def test_placement_order_matters(checkers):
    g, b = Loc.GOAL, Loc.BUFFER
    agree(checkers, PLACEMENT, (g, g, b, b), True)
    agree(checkers, PLACEMENT, (g, g, b, g), False)  # the overhang before its counterweight
    agree(checkers, PLACEMENT, (g, g, g, b), True)
    agree(checkers, PLACEMENT, (g, g, g, g), True)


def test_replay_names_the_placement_that_tips(checkers):
    first = [Move(k, Loc.START, Loc.GOAL) for k in "AB"]
    bad = first + [Move("D", Loc.START, Loc.GOAL), Move("C", Loc.START, Loc.GOAL)]
    good = first + [Move("C", Loc.START, Loc.GOAL), Move("D", Loc.START, Loc.GOAL)]
    for chk in checkers.values():
        assert replay(PLACEMENT, bad, chk).first_unstable == 2
        assert replay(PLACEMENT, good, chk).first_unstable is None


# (c) the paper's Fig. 3: two bases (L at y = 0, R at y = 2.3) each carry a cube that leans
# out over the inner edge by 0.15 (LT at y = 0.65 on L, RT at y = 1.65 on R); the two top
# cubes touch at y = 1.15 and hold each other up (side push, friction on the bases: the
# torque 0.15 * weight needs a side force of 0.15 weight, well within friction 0.5). The
# goal swaps R and RT, so RT must move first, and either top cube alone topples.
FIG3 = instance(
    "leaning-pair",
    {
        "L": ((1, 1, 1), (0, 0, 0.5), (0, 0, 0.5)),
        "R": ((1, 1, 1), (0, 2.3, 0.5), (0, 1.65, 1.5)),
        "LT": ((1, 1, 1), (0, 0.65, 1.5), (0, 0.65, 1.5)),
        "RT": ((1, 1, 1), (0, 1.65, 1.5), (0, 2.3, 0.5)),
    },
)


def test_leaning_pair_stands_and_every_first_move_topples_it(checkers):
    deps = dependencies(FIG3)
    start = deps.initial_locs()
    agree(checkers, FIG3, start, True)
    firsts = [
        (i, dst)
        for i in range(len(FIG3))
        for dst in (Loc.GOAL, Loc.BUFFER)
        if dst is not start[i] and move_error(deps, start, i, start[i], dst) is None
    ]
    assert {FIG3.objects[i].id for i, _ in firsts} == {"LT", "RT"}
    for i, dst in firsts:
        agree(checkers, FIG3, apply_move(start, i, dst), False)


def test_leaning_pair_goal_also_stands(checkers):
    agree(checkers, FIG3, tuple(Loc.GOAL for _ in FIG3.objects), True)
