"""The fast pybullet path (rigid bodies, multibodies where it is not clear) against pybullet driven
by hand with its default multibodies: the same verdicts, tilted and not, falls included."""

from __future__ import annotations

import math
import random

import pytest

from mortplan.scenarios.arrangements import arrangements
from mortplan.model.geometry import Placed, Pose, Shape
from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker
from mortplan.physics.tilt import simulated_gravities

CUBE = Shape.make_box(0.6, 0.6, 0.6)
SLAB = Shape.make_box(0.3, 0.6, 0.6)
#: clearance of the top cube's edge past its centre of mass: from knife-edges to clear falls
OFFSETS = (-0.05, -0.002, 0.002, 0.006, 0.012, 0.1)


def by_hand(placed, gravity, fixed=frozenset(), time_step=1 / 480, solver_iterations=100, mu=0.5) -> bool:
    """pybullet driven directly, its default bodies: 2 s, nobody watched drifts past 5 % of its size."""
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(*(9.81 * g for g in gravity), physicsClientId=cid)
        # the engine parameters the checker documents (docs/physics.md), set here independently
        engine = {"fixedTimeStep": time_step, "numSubSteps": 0, "numSolverIterations": solver_iterations}
        pb.setPhysicsEngineParameter(**engine, deterministicOverlappingPairs=1, physicsClientId=cid)
        plane = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        pb.changeDynamics(plane, -1, lateralFriction=math.sqrt(mu), physicsClientId=cid)
        watched = []
        for k, p in enumerate(placed):
            sx, sy = p.shape.box
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[sx / 2, sy / 2, p.shape.height / 2], physicsClientId=cid)
            mass = 0.0 if k in fixed else sx * sy * p.shape.height
            b = pb.createMultiBody(mass, col, basePosition=[p.pose.x, p.pose.y, p.pose.z], physicsClientId=cid)
            pb.changeDynamics(b, -1, lateralFriction=math.sqrt(mu), restitution=0.0, physicsClientId=cid)
            if k not in fixed:
                watched.append((b, [p.pose.x, p.pose.y, p.pose.z], 0.05 * min(sx, sy, p.shape.height)))
        worst = dict.fromkeys(range(len(watched)), 0.0)
        for _ in range(round(2.0 / time_step)):
            pb.stepSimulation(physicsClientId=cid)
            for j, (b, x0, _lim) in enumerate(watched):
                worst[j] = max(worst[j], math.dist(pb.getBasePositionAndOrientation(b, physicsClientId=cid)[0], x0))
        return all(worst[j] <= lim for j, (_b, _x0, lim) in enumerate(watched))
    finally:
        pb.disconnect(cid)


def ledges():
    """A cube on a cube at each offset (along x, and diagonally), and with a slab on top."""
    base = Placed(CUBE, Pose(0, 0, 0.3))
    for d in OFFSETS:
        yield [base, Placed(CUBE, Pose(0.3 - d, 0.0, 0.9))]
        yield [base, Placed(CUBE, Pose(0.21 - d, 0.21 - d, 0.9))]
        yield [base, Placed(CUBE, Pose(0.3 - d, 0.0, 0.9)), Placed(SLAB, Pose(0.3 - d, 0.0, 1.5))]


@pytest.mark.parametrize("setting", sorted(REFEREE_SETTINGS))
def test_fast_verdicts_equal_pybullet_by_hand_tilted_and_not(setting):
    kw = REFEREE_SETTINGS[setting]
    gravities = simulated_gravities(0.0) + simulated_gravities(2.0)[::2]  # plain, and 4 of the 8 tilted
    verdicts = []
    with BulletChecker(fast=True, **kw) as fast:  # type: ignore[arg-type]
        for placed in ledges():
            limits = fast.drift_limits(placed)
            for g in gravities:
                got = all(d <= lim for d, lim in zip(fast.simulate(placed, g), limits))
                want = by_hand(placed, g, **kw)  # type: ignore[arg-type]
                assert got == want, (setting, g, [p.pose for p in placed])
                verdicts.append(want)
        fallbacks = fast.fallbacks
    assert any(verdicts) and not all(verdicts)  # stands and falls both met
    assert 0 < fallbacks < len(verdicts)  # both the rigid-body verdict and the multibody one decided some


def test_fast_frames_with_fixed_bodies_equal_pybullet_by_hand():
    """The local checker's frames: the base immovable (mass 0), the top watched."""
    verdicts = []
    with BulletChecker(fast=True, tilt=2.0) as fast:
        for placed in ledges():
            got = fast._run(placed, [str(k) for k in range(len(placed))], frozenset({0})).stable
            want = all(by_hand(placed, g, frozenset({0})) for g in simulated_gravities(2.0))
            assert got == want, [p.pose for p in placed]
            verdicts.append(want)
    assert any(verdicts) and not all(verdicts)


def test_fast_drifts_do_not_depend_on_what_was_simulated_before():
    samples = [list(s.placed) for s in arrangements(6, seed=5, sizes=(4, 9))] + [next(iter(ledges()))]
    order = list(range(len(samples)))
    random.Random(2).shuffle(order)
    with BulletChecker(fast=True, reuse_world=False) as fresh, BulletChecker(fast=True) as reused:
        want = {k: fresh._world_drifts(samples[k], maximal=True) for k in range(len(samples))}
        reused._world_drifts(samples[0])  # a multibody world before: no trace in the rigid-body drifts
        got = {k: reused._world_drifts(samples[k], maximal=True) for k in order}
    assert got == want


@pytest.mark.parametrize("steps", [960, 480])
def test_early_settled_stop_never_stops_a_tip_the_half_way_stop_would_see(steps):
    """An exponential tip that reaches its threshold at the end, at any rate up to the one the
    half-way stop is sure to see, plus a settling jump of up to SETTLED_FRACTION / 2 in the first
    check: never stopped as settled before half-way (the drifts here are made up, not simulated)."""
    import mortplan.physics.bullet as B

    ck = BulletChecker(fast=True)
    limits, watched = [1.0], [0]
    for rate in [0.5 * k for k in range(1, 16)]:  # per duration, up to 7.5 < SETTLE_RATE = 7.82
        for jump in (0.0, 0.004, 0.01):
            history, stopped = [], None
            for step in range(B.CHECK_EVERY, steps // 2, B.CHECK_EVERY):
                history.append([max(jump, jump + math.exp(rate * (step / steps - 1)) - math.exp(-rate))])
                if ck._settled(step, steps, history, limits, watched):
                    stopped = step
                    break
            assert stopped is None, (rate, jump, stopped)
    # and a pile at rest does stop early: one settling jump, then nothing grows
    rest = [[0.003]] * 8
    assert ck._settled(8 * B.CHECK_EVERY, 960, rest, limits, watched)


def test_a_resting_pile_stops_before_half_way_and_the_referee_does_not():
    import pybullet as pb

    steps = []
    step = pb.stepSimulation

    def counted(*a, **k):
        steps.append(1)
        return step(*a, **k)

    pile = [Placed(CUBE, Pose(0, 0, 0.3)), Placed(CUBE, Pose(0.05, 0, 0.9))]
    with BulletChecker(fast=True) as ck, BulletChecker() as referee:
        pb.stepSimulation = counted
        try:
            assert ck.check_placed(pile).stable
            fast_steps = len(steps)
            assert referee.check_placed(pile).stable  # the referee keeps the half-way stop alone
        finally:
            pb.stepSimulation = step
    full = round(ck.duration / ck.time_step)
    assert fast_steps < 0.4 * full and len(steps) - fast_steps >= full // 2
