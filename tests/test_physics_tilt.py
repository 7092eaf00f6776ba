"""The tilt margin: the static check is sound over every direction, pybullet with tilted gravity
agrees, and SIPP with a tilt is exact over the plans its proof covers.

Every physical claim here is confirmed by pybullet driven directly in the test (its own client,
gravity set by hand), not through mortplan's checker.
"""

from __future__ import annotations

import math

import pytest
from bfs import stable_optimum
from instances import stable_small, stable_wall

from mortplan import solve, validate
from mortplan.cli import main
from mortplan.model.geometry import Placed, Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import check_arrangements, save_instance
from mortplan.model.plan import Status
from mortplan.physics import make_checker, replay
from mortplan.physics.tilt import circumscribing_gravities, simulated_gravities

CUBE = Shape.make_box(0.6, 0.6, 0.6)
SLAB = Shape.make_box(0.3, 0.6, 0.6)  # half a cube


def obj(oid, shape, start, goal):
    return MortObject(oid, shape, Pose(*start), Pose(*goal))


# K goes onto A overhanging its edge; D and C (half cubes) go onto K, D over the overhang and
# C over A. D starts on top of C, so D must leave before C can. K + D alone has its centre of
# mass 8 mm inside A's edge: it stands under plain gravity, not at a 2 degree tilt. So at tilt 0
# the optimum is 3 moves (K, D, C straight home); at tilt 2, D must wait in the buffer: 4 moves.
KNIFE = Instance("knife-edge", (
    obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
    obj("K", CUBE, (3, 0, 0.3), (0.25, 0, 0.9)),
    obj("C", SLAB, (-3, 0, 0.3), (0, 0, 1.5)),
    obj("D", SLAB, (-3, 0, 0.9), (0.376, 0, 1.5)),
))


def bullet_stands(placed: list[Placed], gravity=(0.0, 0.0, -1.0), step=1 / 480, iterations=100, mu=0.5) -> bool:
    """pybullet driven by hand: build the boxes, run 2 s, nothing may drift more than 5 % of its size."""
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(*(9.81 * g for g in gravity), physicsClientId=cid)
        pb.setPhysicsEngineParameter(fixedTimeStep=step, numSolverIterations=iterations, physicsClientId=cid)
        plane = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        pb.changeDynamics(plane, -1, lateralFriction=math.sqrt(mu), physicsClientId=cid)
        bodies = []
        for p in placed:
            sx, sy = p.shape.box
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[sx / 2, sy / 2, p.shape.height / 2], physicsClientId=cid)
            b = pb.createMultiBody(sx * sy * p.shape.height, col, basePosition=[p.pose.x, p.pose.y, p.pose.z], physicsClientId=cid)
            pb.changeDynamics(b, -1, lateralFriction=math.sqrt(mu), restitution=0.0, physicsClientId=cid)
            bodies.append((b, [p.pose.x, p.pose.y, p.pose.z], 0.05 * min(sx, sy, p.shape.height)))
        for _ in range(round(2.0 / step)):
            pb.stepSimulation(physicsClientId=cid)
        return all(math.dist(pb.getBasePositionAndOrientation(b, physicsClientId=cid)[0], x0) <= lim for b, x0, lim in bodies)
    finally:
        pb.disconnect(cid)


def arrangements(inst: Instance, moves) -> list[list[Placed]]:
    state = [Loc.GOAL if o.same_pose else Loc.START for o in inst.objects]
    out = []
    for m in moves:
        state[inst.index[m.object]] = m.dst
        out.append([o.placed(l) for o, l in zip(inst.objects, state) if l is not Loc.BUFFER])
    return out


def test_circumscribing_gravities_contain_every_tilted_gravity():
    # every gravity at tilt <= 2 degrees, any direction, is a non-negative combination of the corners
    from scipy.optimize import linprog

    corners = circumscribing_gravities(2.0)
    assert all(abs(math.hypot(*g) - 1) < 1e-12 for g in corners)
    for k in range(36):
        a = 2 * math.pi * k / 36 + 0.01
        g = (math.sin(math.radians(2)) * math.cos(a), math.sin(math.radians(2)) * math.sin(a), -math.cos(math.radians(2)))
        res = linprog([0] * len(corners), A_eq=[[c[i] for c in corners] for i in range(3)], b_eq=g, bounds=(0, None))
        assert res.status == 0, a
    assert simulated_gravities(0.0) == ((0.0, 0.0, -1.0),) and len(simulated_gravities(2.0)) == 8


def test_knife_edge_optima_differ_and_pybullet_confirms():
    check_arrangements(KNIFE)
    flat = solve(KNIFE, "sipp", stability="static", tilt=0)
    tilted = solve(KNIFE, "sipp", stability="static", tilt=2)
    assert flat.status is Status.OPTIMAL and tilted.status is Status.OPTIMAL
    assert (flat.num_moves, tilted.num_moves) == (3, 4)
    assert validate(KNIFE, tilted.moves).ok
    # the same answers with pybullet in the loop
    assert solve(KNIFE, "sipp", stability="pybullet", tilt=0).num_moves == 3
    assert solve(KNIFE, "sipp", stability="pybullet", tilt=2).num_moves == 4
    # pybullet by hand: the flat plan stands under plain gravity, but after its second move
    # (D onto K before C) the pile falls with gravity tilted 2 degrees towards the overhang
    toward = (math.sin(math.radians(2)), 0.0, -math.cos(math.radians(2)))
    flat_piles = arrangements(KNIFE, flat.moves)
    assert all(bullet_stands(p) for p in flat_piles)
    assert not all(bullet_stands(p, toward) for p in flat_piles)
    # and the tilt-2 plan stands tilted in all 8 directions
    for g in simulated_gravities(2.0):
        assert all(bullet_stands(p, g) for p in arrangements(KNIFE, tilted.moves)), g


def test_start_below_margin_is_infeasible_with_one_line(tmp_path, capsys):
    # K + D standing as the start: fine flat, below a 2 degree margin
    start_knife = Instance("start-knife", (
        obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
        obj("K", CUBE, (0.25, 0, 0.9), (3, 0, 0.3)),
        obj("D", SLAB, (0.376, 0, 1.5), (-3, 0, 0.3)),
    ))
    assert bullet_stands([o.at_start for o in start_knife.objects])
    toward = (math.sin(math.radians(2)), 0.0, -math.cos(math.radians(2)))
    assert not bullet_stands([o.at_start for o in start_knife.objects], toward)
    for backend in ("sipp", "greedy"):
        res = solve(start_knife, backend, stability="static", tilt=2)
        assert res.status is Status.INFEASIBLE and not res.moves, backend
        assert res.stats["reason"].startswith("the start arrangement is unstable at tilt 2 degrees"), res.stats
        assert "'K'" in res.stats["reason"]
        assert solve(start_knife, backend, stability="static", tilt=0).status.has_plan
    path = tmp_path / "start-knife.json"
    save_instance(start_knife, path)
    assert main(["solve", str(path), "--stability", "static", "--tilt", "2"]) == 1
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and "infeasible" in out[0] and "start arrangement is unstable" in out[0]


def test_tilt_needs_physics_and_a_sane_angle():
    from mortplan.errors import InputError

    with pytest.raises(InputError, match="needs physics"):
        solve(KNIFE, "sipp", stability="none", tilt=2)
    with pytest.raises(InputError, match="tilt"):
        solve(KNIFE, "sipp", stability="static", tilt=-1)


# ledges: a cube (or a cube with a half cube on it) overhanging a base cube by a swept offset
LEDGE_OFFSETS = (0.002, 0.006, 0.012, 0.02, 0.03, 0.045, 0.07, 0.1)


def _ledges():
    for d in LEDGE_OFFSETS:
        base = Placed(CUBE, Pose(0, 0, 0.3))
        top = Placed(CUBE, Pose(0.3 - d, 0.0, 0.9))
        yield [base, top]
        yield [base, Placed(CUBE, Pose(0.21 - d, 0.21 - d, 0.9))]  # diagonal: between two sampled directions
        yield [base, top, Placed(SLAB, Pose(0.3 - d, 0.0, 1.5))]


def test_static_tilt_agrees_with_tilted_pybullet_on_ledges():
    """Cross-validation at tilt 2: the static check never says stable where pybullet (driven by
    hand, 8 directions) sees a fall, and the two agree on most ledges."""
    agree = total = 0
    with make_checker("static", tilt=2.0) as static:
        for placed in _ledges():
            s = static.check_placed(placed).stable
            b = all(bullet_stands(placed, g) for g in simulated_gravities(2.0))
            assert b or not s, [p.pose for p in placed]  # sound: static "stable" => pybullet stands
            agree += s == b
            total += 1
    assert agree >= 0.8 * total, (agree, total)


def test_sipp_with_tilt_is_exact_against_exhaustive_search():
    """Also the check that the exposure cut never cuts off a stable plan: every ``infeasible``
    it proves must be confirmed by the exhaustive search."""
    counts = {"changed": 0, "infeasible": 0, "solved": 0, "exposure": 0}
    with make_checker("static") as flat, make_checker("static", tilt=2.0) as chk:
        cases = [stable_small(seed, flat) for seed in range(20)] + [stable_wall(seed, flat) for seed in range(60)]
        for inst in cases:
            truth = stable_optimum(inst, lambda locs, inst=inst: chk.check(inst, locs).stable)
            res = solve(inst, "sipp", stability="static", tilt=2.0)
            if truth is None:
                counts["infeasible"] += 1
                assert res.status is Status.INFEASIBLE, (inst.name, res.stats)
                counts["exposure"] += res.stats.get("reason", "").startswith("every plan leaves")
                continue
            counts["solved"] += 1
            assert res.status is Status.OPTIMAL, (inst.name, res.stats)
            assert res.num_moves == truth[0], (inst.name, res.num_moves, truth[0])
            assert replay(inst, res.moves, chk).stable
            flat_truth = stable_optimum(inst, lambda locs, inst=inst: flat.check(inst, locs).stable)
            counts["changed"] += flat_truth is None or flat_truth[0] != truth[0]
    # the generalised cut (planners/sipp/cuts.py) must have fired, or this proves nothing about it
    assert counts["solved"] >= 20 and counts["infeasible"] >= 3 and counts["exposure"] >= 2, counts


def test_suite_tilt_key_reaches_the_runs():
    from mortplan.bench.suites import SuiteError, load_suite, parse_suite

    base = {"backends": ["sipp"], "time_limit": 5.0, "stability": "static"}
    assert parse_suite(base).tilt is None  # solve's own default
    assert parse_suite({**base, "tilt": 2}).tilt == 2.0
    assert load_suite("paper").tilt == 0.0  # the paper's protocol: plain gravity
    with pytest.raises(SuiteError, match="tilt"):
        parse_suite({**base, "tilt": -1})
