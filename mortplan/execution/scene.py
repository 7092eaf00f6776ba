"""The executor's pybullet world: table, pile, robot and tool in one DIRECT client, and its queries.

The pile is built as :mod:`mortplan.physics.bullet` builds it (same friction, solver
settings and time step, :func:`~mortplan.physics.bullet.setup_world` and
:func:`~mortplan.physics.bullet.add_prism`), in metres, with gravity 9.81 m/s^2 and the
density of wood (:data:`DENSITY`). The robot moves kinematically (joint angles are set,
not driven), so a move costs collision queries, not simulation; the world is simulated
(full dynamics, the arm holding its posture with its joint motors) only while the pile
settles after a release.

Contacts: two bodies *touch* when pybullet's narrow phase finds them closer than
:data:`TOUCH_M` (a penetration of 0.5 mm): resting contacts (distance about zero)
do not count, hits do.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from ..model.geometry import Placed
from ..physics.bullet import CHECK_EVERY, DRIFT_FRACTION, TIME_STEP, add_prism, setup_world
from ..physics.contacts import smallest_dimension
from .robot import Arm, RobotSpec, Tool

#: kg / m^3 (pine); masses matter only to the arm's motors, the pile's statics do not depend on them
DENSITY = 500.0
#: a contact closer than this (metres, negative: penetration) is a touch
TOUCH_M = -5e-4
#: settling: at least this long, at most ``SETTLE_MAX_S``; at rest when every object is slower than REST_SPEED
SETTLE_MIN_S = 0.05
SETTLE_MAX_S = 1.0
REST_SPEED = 0.002

Transform = tuple[tuple[float, ...], tuple[float, ...]]


class Scene:
    """One execution world. Use as a context manager: the client is released on exit."""

    def __init__(self, placed: Sequence[Placed], ids: Sequence[str], spec: RobotSpec, tool: Tool) -> None:
        import pybullet as pb

        self.pb = pb
        self.cid = pb.connect(pb.DIRECT)
        self.ids = tuple(ids)
        try:
            self.plane = setup_world(pb, self.cid, TIME_STEP)
            self.bodies = [add_prism(pb, self.cid, p, density=DENSITY) for p in placed]
            self.limits = [DRIFT_FRACTION * smallest_dimension(p.shape) for p in placed]
            self.heights = [p.shape.height for p in placed]
            self.arm = Arm(pb, self.cid, spec, tool)
            pb.createConstraint(self.arm.body, spec.flange_link, self.arm.tool_body, -1, pb.JOINT_FIXED,
                                [0, 0, 0], [0, 0, tool.length / 2], [0, 0, 0], physicsClientId=self.cid)
        except BaseException:
            pb.disconnect(physicsClientId=self.cid)
            raise
        self._grip: int | None = None

    def close(self) -> None:
        if self.cid is not None:
            self.pb.disconnect(physicsClientId=self.cid)
            self.cid = None

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- object state ------------------------------------------------------------------

    def pose(self, k: int) -> Transform:
        return self.pb.getBasePositionAndOrientation(self.bodies[k], physicsClientId=self.cid)

    def top(self, k: int) -> float:
        """The highest point of object k (its AABB), metres."""
        return self.pb.getAABB(self.bodies[k], physicsClientId=self.cid)[1][2]

    def highest_top(self, on_table: Iterable[int]) -> float:
        return max((self.top(k) for k in on_table), default=0.0)

    def frame(self, k: int) -> Transform:
        """Object k's own frame (its pose, not its centre of mass), for comparison with the instance."""
        pb = self.pb
        pos, orn = self.pose(k)
        com = pb.getDynamicsInfo(self.bodies[k], -1, physicsClientId=self.cid)[3]
        return pb.multiplyTransforms(pos, orn, [-c for c in com], [0, 0, 0, 1])

    # --- carrying ----------------------------------------------------------------------

    def attach(self, k: int) -> Transform:
        """Hold object k by the cup (a fixed constraint, as a vacuum does); the grasp transform."""
        pb, cid = self.pb, self.cid
        tip = self.arm.tip()
        inv = pb.invertTransform(*tip)
        grasp = pb.multiplyTransforms(inv[0], inv[1], *self.pose(k))
        child = pb.invertTransform(*grasp)  # the cup's frame seen from the object
        self._grip = pb.createConstraint(self.arm.tool_body, -1, self.bodies[k], -1, pb.JOINT_FIXED, [0, 0, 0],
                                         [0, 0, self.arm.tool.length / 2], child[0],
                                         childFrameOrientation=child[1], physicsClientId=cid)
        return grasp

    def release(self) -> None:
        if self._grip is not None:
            self.pb.removeConstraint(self._grip, physicsClientId=self.cid)
            self._grip = None

    def carry(self, k: int, grasp: Transform) -> None:
        """Put the held object where the cup holds it (kinematically, with the arm)."""
        pos, orn = self.pb.multiplyTransforms(*self.arm.tip(), *grasp)
        self.pb.resetBasePositionAndOrientation(self.bodies[k], pos, orn, physicsClientId=self.cid)
        self.pb.resetBaseVelocity(self.bodies[k], [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)

    # --- contacts ----------------------------------------------------------------------

    def hits(self, held: int | None, picked: int | None) -> str | None:
        """What the arm, the tool or the held object touches, as a phrase; None when nothing.

        ``picked`` is the object the tool may touch (the one it is about to pick or has just
        released); the held object may touch the tool only.
        """
        pb, cid = self.pb, self.cid
        pb.performCollisionDetection(physicsClientId=cid)
        arm, tool = self.arm.body, self.arm.tool_body
        ok_for_arm = {arm, tool} | ({self.bodies[picked]} if picked is not None else set())
        for who, body in (("the arm", arm), ("the tool", tool)):
            for c in pb.getContactPoints(bodyA=body, physicsClientId=cid):
                if c[8] < TOUCH_M and c[2] not in ok_for_arm and not (body == arm and c[3] == -1 and c[2] == self.plane):
                    return f"{who} hits {self._name(c[2])}"
        if held is not None:
            mine = self.bodies[held]
            for c in pb.getContactPoints(bodyA=mine, physicsClientId=cid):
                if c[8] < TOUCH_M and c[2] not in (arm, tool):
                    return f"the carried object hits {self._name(c[2])}"
        return None

    def _name(self, body: int) -> str:
        if body == self.plane:
            return "the table"
        if body in self.bodies:
            return repr(self.ids[self.bodies.index(body)])
        return "the robot"

    # --- dynamics ----------------------------------------------------------------------

    def settle(self, on_table: Sequence[int]) -> tuple[float, list[int]]:
        """Simulate until the pile is at rest (or :data:`SETTLE_MAX_S`); the largest drift and who drifted too far.

        Drift is each object's centre of mass against where it was when settling began;
        the arm holds its joints with its motors meanwhile.
        """
        pb, cid, arm = self.pb, self.cid, self.arm
        q = arm.q()
        pb.setJointMotorControlArray(arm.body, list(arm.spec.arm_joints), pb.POSITION_CONTROL, targetPositions=q,
                                     forces=[500.0] * len(q), physicsClientId=cid)
        start = {k: self.pose(k)[0] for k in on_table}
        drift = {k: 0.0 for k in on_table}
        steps_min, steps_max = round(SETTLE_MIN_S / TIME_STEP), round(SETTLE_MAX_S / TIME_STEP)
        for step in range(1, steps_max + 1):
            pb.stepSimulation(physicsClientId=cid)
            if step % CHECK_EVERY:
                continue
            for k in on_table:
                drift[k] = max(drift[k], math.dist(self.pose(k)[0], start[k]))
            bad = [k for k in on_table if drift[k] > self.limits[k]]
            if bad:
                return max(drift.values()), bad
            if step >= steps_min and all(
                math.hypot(*pb.getBaseVelocity(self.bodies[k], physicsClientId=cid)[0]) < REST_SPEED for k in on_table
            ):
                break
        return max(drift.values(), default=0.0), []

    def camera(self, width: int, height: int, target: Sequence[float], distance: float, yaw: float,
               pitch: float) -> Any:
        """An RGB picture from pybullet's headless TinyRenderer (an (h, w, 3) uint8 array)."""
        import numpy as np

        pb, cid = self.pb, self.cid
        view = pb.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0.0, 2,
                                                    physicsClientId=cid)
        proj = pb.computeProjectionMatrixFOV(45.0, width / height, 0.05, 10.0, physicsClientId=cid)
        img = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=cid)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[..., :3].copy()

    def color(self, k: int, rgb: Sequence[float]) -> None:
        self.pb.changeVisualShape(self.bodies[k], -1, rgbaColor=[*rgb, 1.0], physicsClientId=self.cid)
