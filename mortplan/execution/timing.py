"""The executor's robot-time model: how many robot seconds a move sequence takes, without simulating it.

``mortplan execute`` times every motion with :mod:`.motion` (synchronized joint motions
from rest to rest, under the robot's published limits) between IK solutions of its
waypoints (:mod:`.executor`), plus the vacuum's dwells. :class:`RobotTimeModel` predicts
those seconds by running the executor's own waypoint, IK and timing code in its
kinematic mode (every object exactly at its planned pose, no settling, no contact
checks), so the model is not a second copy of the rules: the only difference from a
full execution is how far the pile settles away from its planned poses.

That prediction costs IK for every waypoint, too slow to score thousands of orders, so
the model also gives an :class:`Estimate` for searches: each pose the arm stops above is
solved once at one reference height, the across motions are timed between those
solutions (:func:`.motion.segment_time`), and the vertical ones by the same trapezoid
along the joint-space line to the object's top. A search ranks orders with the
estimate and confirms its choice with :meth:`RobotTimeModel.predict`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..model.instance import Instance, Loc, State
from ..model.plan import Move
from .executor import ATTACH_S, RELEASE_S, ExecuteSettings, execute
from .layout import WorldLayout, plan_layout
from .motion import joint_time, segment_time

__all__ = ["Estimate", "RobotTimeModel"]


@dataclass(frozen=True, slots=True)
class RobotTimeModel:
    """The robot seconds ``mortplan execute`` spends on a plan, under its settings."""

    settings: ExecuteSettings = field(default_factory=ExecuteSettings)

    def predict(self, instance: Instance, moves: Sequence[Move], slots: int | None = None) -> float:
        """Predicted robot seconds of ``moves`` (the executor's kinematic replay), with ``slots`` buffer slots."""
        st = self.settings
        if slots is not None:
            st = ExecuteSettings(st.robot, st.scale, st.speed, st.clearance_m, st.tool, st.travel_height_m, slots)
        return execute(instance, moves, st, kinematic=True).execution_time_s

    def estimate(self, instance: Instance, slots: int) -> Estimate:
        """A cheap per-move cost for ranking orders of moves on ``instance`` with ``slots`` buffer slots."""
        return Estimate(instance, self.settings, slots)


class Estimate:
    """Seconds of one move from the state it starts in, from IK solved once per stop pose."""

    def __init__(self, instance: Instance, st: ExecuteSettings, slots: int) -> None:
        import pybullet as pb

        from .robot import ROBOTS, Arm

        self.inst, self.st = instance, st
        self.layout: WorldLayout = plan_layout(instance, [], st.scale, slots)
        self.spec = ROBOTS[st.robot]
        s = self.layout.scale
        self.height = [o.shape.height * s for o in instance.objects]
        self.tops = {}  # (i, loc, slot) -> (x, y, top z) of the object there
        for i, o in enumerate(instance.objects):
            for loc, p in ((Loc.START, o.start), (Loc.GOAL, o.goal)):
                w = self.layout.pose(p)
                self.tops[(i, loc, None)] = (w.x, w.y, w.z + self.height[i] / 2)
            for k, (x, y) in enumerate(self.layout.slots):
                self.tops[(i, Loc.BUFFER, k)] = (x, y, self.height[i])
        every = [t[2] for key, t in self.tops.items() if key[1] is not Loc.BUFFER]
        self.z_ref = max(every) + st.clearance_m + max(self.height)
        cid = pb.connect(pb.DIRECT)
        try:
            arm = Arm(pb, cid, self.spec, st.tool)
            self.q_ref: dict[tuple[int, Loc, int | None], tuple[float, ...]] = {}
            self.rate: dict[tuple[int, Loc, int | None], tuple[float, float, float]] = {}
            solved: dict[tuple[float, float, float], tuple] = {}  # a buffer slot is the same pose for equal heights
            for key, (x, y, top) in self.tops.items():
                where = (round(x, 9), round(y, 9), round(top, 9))
                if where not in solved:
                    yaw = arm.natural_yaw((x, y, top))
                    hi, _ = arm.ik((x, y, self.z_ref), yaw)
                    lo, _ = arm.ik((x, y, top), yaw)
                    solved[where] = (hi, _line_rate(hi, lo, self.z_ref - top, self.spec.v_max, self.spec.a_max,
                                                    st.speed))
                self.q_ref[key], self.rate[key] = solved[where]
            self.home = self.spec.home
        finally:
            pb.disconnect(physicsClientId=cid)

    def travel_z(self, state: State, i: int, src: tuple, dst: tuple) -> float:
        """The executor's travel height for moving i from ``src`` to ``dst`` in ``state``."""
        highest = max((self.tops[(j, loc, None)][2] for j, loc in enumerate(state)
                       if j != i and loc is not Loc.BUFFER), default=0.0)
        return max(highest, self.tops[src][2], self.tops[dst][2]) + self.st.clearance_m + self.height[i]

    def height_of(self, key: tuple) -> float:
        """How high (metres) the top of the object stands at the stop ``key``."""
        return self.tops[key][2]

    def vertical(self, key: tuple, z: float) -> float:
        """One straight motion between the object's top at ``key`` and the travel height ``z``."""
        per_m, v, a = self.rate[key]
        return joint_time(per_m * max(0.0, z - self.tops[key][2]), v, a)

    def move(self, state: State, prev: tuple | None, i: int, src: tuple, dst: tuple) -> float:
        """Seconds of moving i from the stop ``src`` to ``dst`` (keys (i, loc, slot)) after a move that ended at ``prev``."""
        sp = self.st.speed
        q0 = self.home if prev is None else self.q_ref[prev]
        z = self.travel_z(state, i, src, dst)
        return (segment_time(q0, self.q_ref[src], self.spec.v_max, self.spec.a_max, sp)
                + segment_time(self.q_ref[src], self.q_ref[dst], self.spec.v_max, self.spec.a_max, sp)
                + 2 * self.vertical(src, z) + 2 * self.vertical(dst, z) + ATTACH_S + RELEASE_S)


def _line_rate(hi: Sequence[float], lo: Sequence[float], dz: float, v_max: Sequence[float],
               a_max: Sequence[float], speed: float) -> tuple[float, float, float]:
    """Joint-space length per metre of the vertical line, and the path speed and acceleration
    :func:`.motion.path_time` allows along it."""
    ell = math.dist(hi, lo)
    if dz <= 0 or ell == 0:
        return 0.0, 1.0, 1.0
    v = a = math.inf
    for x, y, vm, am in zip(hi, lo, v_max, a_max):
        slope = abs(y - x) / ell
        if slope > 0:
            v, a = min(v, vm * speed / slope), min(a, am * speed * speed / slope)
    return ell / dz, v, a
