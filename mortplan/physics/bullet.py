"""The pybullet checker: build the arrangement in a headless simulation, let it run, see what moved.

Model (all constants below are the documented defaults, see docs/physics.md):

* one DIRECT-mode client per checker, connected on first use and released by
  :meth:`BulletChecker.close` (or the ``with`` block); no module-global state;
* every simulation builds its bodies afresh in object order in a world that holds only the
  table: the first one after ``resetSimulation``, later ones after removing the previous
  one's bodies (``reuse_world``; cheaper than a reset and the settings, and bit for bit the
  same drifts, whatever was simulated before: a test checks it), so the same arrangement
  always gives the same answer;
* the table is a static plane at z = 0; boxes are ``GEOM_BOX``, polygon prisms are
  ``GEOM_MESH`` convex hulls of their corner points (a non-convex footprint is
  simulated as its convex hull); mass = :data:`DENSITY` x volume, center of mass at
  the prism's centroid;
* friction: Bullet multiplies the two bodies' coefficients, so every body (and the
  table) gets ``sqrt(MU)``, which makes the coefficient of every contact :data:`MU`;
  no restitution, no rolling or spinning friction;
* gravity 9.81 along -z, fixed time step :data:`TIME_STEP` with
  :data:`SOLVER_ITERATIONS` solver iterations (pybullet's 1/240 s and 50 iterations
  leave tall piles soft enough to creep and collapse), :data:`DURATION` seconds; at a
  positive ``tilt`` the arrangement is simulated once per direction of
  :func:`~mortplan.physics.tilt.simulated_gravities` and must stand in every one;
* unstable when some object's center of mass drifts more than :data:`DRIFT_FRACTION`
  x its own smallest dimension (5 %: 0.05 for a unit cube; falls drift 10 % and more,
  settling and the elastic sway of tall stacks stay under 4 %); the simulation stops
  as soon as that happens (``moved`` then lists the objects past their threshold at
  that moment), or half-way when everything is at rest (:data:`SETTLED_FRACTION`);
* bodies are pybullet's default for ``createMultiBody``, one-link multibodies (Featherstone),
  the referee's model. ``fast=True`` (the planners' local checker) first simulates them as
  plain rigid bodies (``useMaximalCoordinates``: the same shapes, masses, friction and
  solver settings; about 2-3x cheaper a step) and keeps that verdict only when it clearly
  stands (every drift under :data:`FAST_TRUST` x its threshold); a fall, or a drift above
  that, is simulated again as multibodies, whose verdict is returned. So every fall and every
  near-threshold stand is the referee model's own verdict; ``fast`` also stops a settled
  simulation earlier (``_settled``, with the half-way stop's guarantee); docs/physics.md
  ("Fast pybullet") gives the cross-validation of the rest.
"""

from __future__ import annotations

import math
from typing import Any

from ..model.geometry import Placed, Pose
from ..model.instance import Instance, Loc
from .base import StabilityChecker, StabilityReport, notify
from .contacts import smallest_dimension
from .static import MU, centroid
from .tilt import DIRECTIONS, Vector, check_tilt, simulated_gravities

DENSITY = 1.0
GRAVITY = 9.81
TIME_STEP = 1.0 / 480.0
DURATION = 2.0
SOLVER_ITERATIONS = 100
DRIFT_FRACTION = 0.05
#: the two simulator settings a plan must stand in (docs/physics.md): ours, and pybullet's
#: own default step and solver iterations with a higher friction
REFEREE_SETTINGS: dict[str, dict[str, float]] = {
    "mortplan": {"time_step": TIME_STEP, "solver_iterations": SOLVER_ITERATIONS, "mu": 0.5},
    "pybullet-default": {"time_step": 1.0 / 240.0, "solver_iterations": 50, "mu": 0.8},
}
#: how often (in steps) drifts are read, for the early stops
CHECK_EVERY = 24
#: stop half-way as stable when every object has drifted less than this fraction of its
#: threshold: an object tipping over the edge grows its drift about e^(3 t / s) (unit
#: cube: 12x from 0 to 1 s, 300x to 2 s), so one that would pass the threshold by the end
#: has passed 2 % of it half-way; resting piles stay under 0.2 %, swaying ones run to the end
SETTLED_FRACTION = 0.02
#: the earliest share of the duration at which a simulation may stop as settled (``_settled``)
SETTLE_FROM = 0.125
#: the slowest exponential tip (per share of the duration) that the half-way stop is sure to
#: see: its drift, e^(rate (u - 1)) x the threshold at share u if it reaches it at the end, is
#: at least SETTLED_FRACTION half-way
SETTLE_RATE = 2.0 * math.log(1.0 / SETTLED_FRACTION)


def settle_growth(u: float) -> float:
    """The least growth, as a fraction of the threshold, over the second half of the time up to
    share ``u`` of the duration, of an exponential tip e^(r (u - 1)) at rate r = SETTLE_RATE
    (one that would just reach the threshold at the end): a simulation whose drifts grew less
    than this may stop as settled, with the half-way stop's guarantee (docs/physics.md)."""
    return math.exp(-SETTLE_RATE * (1.0 - u)) * (1.0 - math.exp(-SETTLE_RATE * u / 2.0))


#: with ``fast``, a rigid-body simulation in which every drift stays under this fraction of its
#: threshold is the verdict (stable); any other is simulated again as multibodies, which decide
FAST_TRUST = 0.5


class BulletChecker(StabilityChecker):
    """Stability by simulation in pybullet (parameters default to the module constants).

    :data:`REFEREE_SETTINGS` names the two settings a plan must stand in to count as standing
    (docs/physics.md, "The default margin"), so that no plan rests on one setting's knife-edge; ``BulletChecker(**REFEREE_SETTINGS["pybullet-default"])`` is pybullet's own.
    """

    name = "pybullet"

    def __init__(
        self,
        duration: float = DURATION,
        time_step: float = TIME_STEP,
        drift_fraction: float = DRIFT_FRACTION,
        mu: float = MU,
        stop_early: bool = True,
        solver_iterations: int = SOLVER_ITERATIONS,
        tilt: float = 0.0,
        directions: int = DIRECTIONS,
        reuse_world: bool = True,
        fast: bool = False,
    ) -> None:
        super().__init__()
        self.duration = duration
        self.time_step = time_step
        self.drift_fraction = drift_fraction
        self.mu = mu
        self.stop_early = stop_early
        self.solver_iterations = solver_iterations
        self.tilt = check_tilt(tilt, "tilt")
        #: unit gravity vectors tried one after another: straight down, or ``directions`` at ``tilt``
        self.gravities = simulated_gravities(self.tilt, directions)
        self._client: int | None = None
        #: the bodies of the last simulation, removed before the next (None: no world built yet)
        self._bodies: list[int] | None = None
        self.reuse_world = reuse_world
        self.fast = fast
        #: simulations that ``fast`` ran again as multibodies (a fall, or a drift near the threshold)
        self.fallbacks = 0
        #: simulation steps run so far (for measurements: what a mode costs in steps, not seconds)
        self.steps = 0
        self._first = 0  # the direction tried first by the current check (check_placed's ``first``)

    def check_placed(self, placed, ids=None, first: int = 0) -> StabilityReport:
        """As :meth:`StabilityChecker.check_placed`; at a tilt, simulate direction ``first`` first
        (a hint from the static LP: a fall then costs one simulation, not up to eight). The
        verdict does not depend on it; which objects ``moved`` names may."""
        self._first = first % len(self.gravities)
        try:
            return super().check_placed(placed, ids)
        finally:
            self._first = 0

    @property
    def stats(self) -> dict[str, Any]:
        return {**super().stats, "fast_fallbacks": self.fallbacks} if self.fast else super().stats

    def _connect(self) -> int:
        if self._client is None:
            import pybullet

            self._client = pybullet.connect(pybullet.DIRECT)
        return self._client

    def close(self) -> None:
        if self._client is not None:
            import pybullet

            pybullet.disconnect(physicsClientId=self._client)
            self._client = None
            self._bodies = None

    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        return self._run(placed, ids)

    def _run(self, placed: list[Placed], ids: list[str], fixed: frozenset[int] = frozenset()) -> StabilityReport:
        """Simulate ``placed`` under each gravity in turn; bodies whose index is in ``fixed`` are
        immovable (mass 0) and neither watched nor reported (the local checker's frame)."""
        if len(fixed) >= len(placed):
            return StabilityReport(True)
        limits = self.drift_limits(placed)
        worst = 0.0
        order = self.gravities[self._first :] + self.gravities[: self._first]
        for g in order:  # stable only when it stands under every one; stop at the first fall
            drifts = self.simulate(placed, g, fixed)
            worst = max(worst, max(drifts))
            moved = tuple(ids[k] for k, d in enumerate(drifts) if d > limits[k])
            if moved:
                return StabilityReport(False, moved, round(worst, 9))
        return StabilityReport(True, (), round(worst, 9))

    def drift_limits(self, placed: list[Placed]) -> list[float]:
        """How far each object may drift: a fraction of its own smallest dimension."""
        return [self.drift_fraction * smallest_dimension(p.shape) for p in placed]

    def simulate(
        self, placed: list[Placed], gravity: Vector = (0.0, 0.0, -1.0), fixed: frozenset[int] = frozenset()
    ) -> list[float]:
        """One simulation under ``gravity`` (a unit vector): the largest drift of each center of
        mass (0.0 for the ``fixed`` bodies, which are immovable and not watched). With ``fast``,
        the rigid-body run's when it stands clearly (every drift under :data:`FAST_TRUST` x its
        threshold), else the multibody run's (module docstring)."""
        notify("simulated", self, placed=tuple(placed), gravity=gravity, fixed=fixed)
        if self.fast:
            drifts = self._world_drifts(placed, gravity, fixed, maximal=True)
            if all(d < FAST_TRUST * lim for d, lim in zip(drifts, self.drift_limits(placed))):
                return drifts
            self.fallbacks += 1
        return self._world_drifts(placed, gravity, fixed)

    def _world_drifts(
        self,
        placed: list[Placed],
        gravity: Vector = (0.0, 0.0, -1.0),
        fixed: frozenset[int] = frozenset(),
        maximal: bool = False,
    ) -> list[float]:
        """Build, run under ``gravity`` (a unit vector), return the largest drift of each center of
        mass (0.0 for the ``fixed`` bodies, which are immovable and not watched); ``maximal``:
        rigid bodies instead of pybullet's default one-link multibodies (``fast``)."""
        import pybullet as pb

        cid = self._connect()
        if self._bodies is None or not self.reuse_world:
            pb.resetSimulation(physicsClientId=cid)
            setup_world(pb, cid, self.time_step, self.mu, solver_iterations=self.solver_iterations)
        else:  # the table and the settings stay; only the last check's bodies go
            for b in self._bodies:
                pb.removeBody(b, physicsClientId=cid)
        pb.setGravity(*(GRAVITY * c for c in gravity), physicsClientId=cid)
        bodies = [add_prism(pb, cid, p, self.mu, fixed=k in fixed, maximal=maximal) for k, p in enumerate(placed)]
        self._bodies = bodies
        watched = [k for k in range(len(bodies)) if k not in fixed]
        start = [pb.getBasePositionAndOrientation(b, physicsClientId=cid)[0] for b in bodies]
        limits = self.drift_limits(placed)
        drift = [0.0] * len(bodies)
        steps = round(self.duration / self.time_step)
        history: list[list[float]] = []  # drift at each check, for the early settled stop
        for step in range(1, steps + 1):
            pb.stepSimulation(physicsClientId=cid)
            if step % CHECK_EVERY and step != steps:
                continue
            for k in watched:
                d = math.dist(pb.getBasePositionAndOrientation(bodies[k], physicsClientId=cid)[0], start[k])
                drift[k] = max(drift[k], d)
            history.append(list(drift))
            if not self.stop_early:
                continue
            if any(drift[k] > limits[k] for k in watched):
                break  # unstable: no need to watch it fall
            if self._settled(step, steps, history, limits, watched):
                break
        self.steps += step
        return drift

    def _settled(self, step: int, steps: int, history: list[list[float]], limits: list[float], watched: list[int]) -> bool:
        """Whether to stop as stable at this check (the last of ``history``): half-way with every
        drift under :data:`SETTLED_FRACTION` of its threshold, or, with ``fast``, from
        :data:`SETTLE_FROM` of the way on with every drift also grown by less than
        :func:`settle_growth` of it since half the time so far (docs/physics.md, "Fast pybullet", says why both are the same guarantee)."""
        drift = history[-1]
        if not all(drift[k] < SETTLED_FRACTION * limits[k] for k in watched):
            return False
        if 2 * step >= steps:
            return True
        if not self.fast or step < SETTLE_FROM * steps or len(history) < 2:
            return False  # the referee (not ``fast``) keeps the half-way stop alone
        before = history[len(history) // 2 - 1]  # the check at or before half the time so far
        eps = settle_growth(step / steps)
        return all(drift[k] - before[k] < eps * limits[k] for k in watched)


def setup_world(
    pb,
    cid: int,
    time_step: float = TIME_STEP,
    mu: float = MU,
    gravity: float = GRAVITY,
    direction: tuple[float, float, float] = (0.0, 0.0, -1.0),
    solver_iterations: int = SOLVER_ITERATIONS,
) -> int:
    """Gravity (``direction`` a unit vector, tilted for a tilt check), the solver settings and
    the table plane (returned) in client ``cid``.

    Shared with :mod:`mortplan.execution`, which builds its piles the same way."""
    pb.setGravity(*(gravity * c for c in direction), physicsClientId=cid)
    pb.setPhysicsEngineParameter(
        fixedTimeStep=time_step,
        numSubSteps=0,
        numSolverIterations=solver_iterations,
        deterministicOverlappingPairs=1,
        physicsClientId=cid,
    )
    plane = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
    pb.changeDynamics(plane, -1, lateralFriction=math.sqrt(mu), restitution=0.0, physicsClientId=cid)
    return plane


def add_prism(
    pb, cid: int, p: Placed, mu: float = MU, density: float = DENSITY, fixed: bool = False, maximal: bool = False
) -> int:
    """One object as a rigid body at its pose (see the module docstring for the model); its id.

    ``fixed``: mass 0, so the body never moves (the local checker's frame around what it watches)."""
    shape, com = _collision_shape(pb, cid, p)
    friction = math.sqrt(mu)
    body = pb.createMultiBody(
        baseMass=0.0 if fixed else density * p.shape.volume,
        baseCollisionShapeIndex=shape,
        basePosition=[p.pose.x, p.pose.y, p.pose.z],
        baseOrientation=pb.getQuaternionFromEuler([0.0, 0.0, p.pose.yaw]),
        baseInertialFramePosition=com,
        useMaximalCoordinates=maximal,
        physicsClientId=cid,
    )
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=friction,
        restitution=0.0,
        rollingFriction=0.0,
        spinningFriction=0.0,
        physicsClientId=cid,
    )
    return body


def _collision_shape(pb, cid: int, p: Placed) -> tuple[int, list[float]]:
    """A collision shape in the object's frame, and its center of mass in that frame."""
    sh = p.shape
    if sh.box is not None:
        sx, sy = sh.box
        idx = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sh.height / 2], physicsClientId=cid)
        return idx, [0.0, 0.0, 0.0]
    h = sh.height / 2
    verts = [[x, y, z] for z in (-h, h) for x, y in sh.footprint]
    idx = pb.createCollisionShape(pb.GEOM_MESH, vertices=verts, physicsClientId=cid)
    cx, cy, _ = centroid(Placed(sh, Pose(0.0, 0.0, 0.0)))
    return idx, [cx, cy, 0.0]
