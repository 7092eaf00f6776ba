"""The arm: a robot model from the pybullet wheel, its published limits, a suction tool, IK and FK.

The robot stands with its base at the world origin on the table plane, facing +x. Its
gripper links are switched off (no collision, not drawn): a suction tool, a short
cylinder on the flange, takes their place. A pose of the tool is the position of the
cup's centre (the tip of the cylinder) with the tool pointing straight down, plus a yaw.

Inverse kinematics is pybullet's damped least squares with the null space pulled to the
robot's home posture turned to face the target, always started from there (so the same
target gives the same joints, whatever the arm did before) and refined until the cup is within
:data:`IK_TOLERANCE_M` of the target or :data:`IK_ROUNDS` rounds have passed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..model.tool import PANDA_TOOL

#: how close IK must bring the cup to its target: under 1 mm, well inside the cup's grip on a block
REACH_TOLERANCE_M = 1e-3
#: IK stops refining below this error
IK_TOLERANCE_M = 1e-4
IK_ROUNDS = 8
#: the tool's axis may tilt at most this far from straight down (radians)
TILT_TOLERANCE = math.radians(1.0)


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """A robot model that ships inside the pybullet wheel (``pybullet_data``), with its limits.

    ``v_max`` and ``a_max`` are the manufacturer's published joint velocity (rad/s) and
    acceleration (rad/s^2) limits, one per arm joint.
    """

    name: str
    urdf: str
    arm_joints: tuple[int, ...]
    flange_link: int
    hidden_links: tuple[int, ...]
    home: tuple[float, ...]
    v_max: tuple[float, ...]
    a_max: tuple[float, ...]
    reach_m: float

    def __post_init__(self) -> None:
        n = len(self.arm_joints)
        if not (len(self.home) == len(self.v_max) == len(self.a_max) == n):
            raise ValueError(f"robot {self.name!r}: home, v_max and a_max need one entry per arm joint ({n})")


#: Franka Emika Panda. Limits: Franka's "Robot and interface specifications" (velocity
#: 2.175 / 2.61 rad/s, acceleration 15, 7.5, 10, 12.5, 15, 20, 20 rad/s^2); the URDF
#: carries the same velocities. The hand (links 8-11) gives way to the suction tool.
PANDA = RobotSpec(
    name="panda",
    urdf="franka_panda/panda.urdf",
    arm_joints=(0, 1, 2, 3, 4, 5, 6),
    flange_link=7,
    hidden_links=(8, 9, 10, 11),
    home=(0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4),
    v_max=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
    a_max=(15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    reach_m=0.855,
)

ROBOTS: dict[str, RobotSpec] = {PANDA.name: PANDA}


@dataclass(frozen=True, slots=True)
class Tool:
    """The suction tool: a cylinder of ``length`` and ``radius`` (metres) along the flange axis.

    Its size is the rule book's (:data:`mortplan.model.tool.PANDA_TOOL`), so the access regions
    the planners leave free are the ones this tool needs.
    """

    length: float = PANDA_TOOL.tool_length_m
    radius: float = PANDA_TOOL.cup_radius_m
    mass: float = 0.2

    def __post_init__(self) -> None:
        for name in ("length", "radius", "mass"):
            if not getattr(self, name) > 0:
                raise ValueError(f"tool {name} must be positive, got {getattr(self, name)}")


class Arm:
    """One robot in one pybullet client: joints, the tool body, FK and IK (no simulation here)."""

    def __init__(self, pb: Any, cid: int, spec: RobotSpec, tool: Tool) -> None:
        import pybullet_data

        self.pb, self.cid, self.spec, self.tool = pb, cid, spec, tool
        self.body = pb.loadURDF(
            f"{pybullet_data.getDataPath()}/{spec.urdf}",
            [0, 0, 0],
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=cid,
        )
        for link in spec.hidden_links:
            pb.setCollisionFilterGroupMask(self.body, link, 0, 0, physicsClientId=cid)
            pb.changeVisualShape(self.body, link, rgbaColor=[0, 0, 0, 0], physicsClientId=cid)
        movable = [j for j in range(pb.getNumJoints(self.body, physicsClientId=cid))
                   if pb.getJointInfo(self.body, j, physicsClientId=cid)[2] != pb.JOINT_FIXED]
        self._dof = movable  # IK answers for every movable joint, the hidden fingers too
        info = [pb.getJointInfo(self.body, j, physicsClientId=cid) for j in movable]
        self.lower = [i[8] for i in info]
        self.upper = [i[9] for i in info]
        self._ranges = [u - lo for lo, u in zip(self.lower, self.upper)]
        self._rest = list(spec.home) + [0.0] * (len(movable) - len(spec.home))
        self.tool_body = self._make_tool()
        self.set_q(spec.home)
        self.home_yaw = tool_yaw(pb, self.tip()[1])

    def _make_tool(self) -> int:
        pb, cid, t = self.pb, self.cid, self.tool
        col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=t.radius, height=t.length, physicsClientId=cid)
        vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=t.radius, length=t.length,
                                   rgbaColor=[0.25, 0.25, 0.28, 1], physicsClientId=cid)
        return pb.createMultiBody(t.mass, col, vis, physicsClientId=cid)

    # --- kinematics --------------------------------------------------------------------

    def set_q(self, q: Sequence[float]) -> None:
        """Put the arm at joint angles ``q`` (no dynamics) and carry the tool along."""
        for j, v in zip(self.spec.arm_joints, q):
            self.pb.resetJointState(self.body, j, v, 0.0, physicsClientId=self.cid)
        pos, orn = self.flange()
        c = self.pb.multiplyTransforms(pos, orn, [0, 0, self.tool.length / 2], [0, 0, 0, 1])
        self.pb.resetBasePositionAndOrientation(self.tool_body, c[0], c[1], physicsClientId=self.cid)

    def flange(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        st = self.pb.getLinkState(self.body, self.spec.flange_link, computeForwardKinematics=True,
                                  physicsClientId=self.cid)
        return st[4], st[5]

    def tip(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """World position and orientation of the cup (the tool's far end), at the current joints."""
        pos, orn = self.flange()
        return self.pb.multiplyTransforms(pos, orn, [0, 0, self.tool.length], [0, 0, 0, 1])

    def q(self) -> tuple[float, ...]:
        return tuple(self.pb.getJointState(self.body, j, physicsClientId=self.cid)[0] for j in self.spec.arm_joints)

    def down(self, yaw: float) -> tuple[float, ...]:
        """The orientation of a tool pointing straight down, turned by ``yaw`` about z."""
        return self.pb.getQuaternionFromEuler([math.pi, 0.0, yaw])

    def seed(self, tip: Sequence[float]) -> tuple[float, ...]:
        """Where IK starts (and what its null space pulls towards): home, turned to face ``tip``."""
        return (math.atan2(tip[1], tip[0]), *self.spec.home[1:])

    def natural_yaw(self, tip: Sequence[float]) -> float:
        """The tool's yaw at :meth:`seed` for ``tip``: home's, turned with the base joint."""
        return self.home_yaw + math.atan2(tip[1], tip[0])

    def track(self, q: Sequence[float], tip: Sequence[float], yaw: float) -> tuple[tuple[float, ...], float]:
        """Like :meth:`ik`, but started from ``q`` with no null-space pull: for the next point of a
        path whose last point ``q`` reached, so the arm follows the path without switching posture."""
        self.set_q(q)
        return self._refine(tip, yaw, {})

    def ik(self, tip: Sequence[float], yaw: float) -> tuple[tuple[float, ...], float]:
        """Joint angles that put the cup at ``tip`` pointing down with ``yaw``, and the error left.

        The error is the cup's distance from ``tip`` in metres, or ``inf`` when the best
        answer breaks a joint limit or tilts the tool by more than :data:`TILT_TOLERANCE`.
        """
        seed = self.seed(tip)
        self.set_q(seed)
        rest = list(seed) + self._rest[len(seed):]
        pull = {"lowerLimits": self.lower, "upperLimits": self.upper, "jointRanges": self._ranges, "restPoses": rest}
        return self._refine(tip, yaw, pull)

    def _refine(self, tip: Sequence[float], yaw: float, pull: dict[str, Any]) -> tuple[tuple[float, ...], float]:
        # the first round may pull the null space towards a posture; plain rounds then remove
        # the residual that pull leaves (a few millimetres)
        pb, cid = self.pb, self.cid
        orn = self.down(yaw)
        flange = pb.multiplyTransforms(list(tip), orn, [0, 0, -self.tool.length], [0, 0, 0, 1])[0]
        n = len(self.spec.arm_joints)
        q: tuple[float, ...] = self.q()
        err = math.inf
        for k in range(IK_ROUNDS):
            sol = pb.calculateInverseKinematics(
                self.body, self.spec.flange_link, flange, orn,
                maxNumIterations=100, residualThreshold=1e-7, physicsClientId=cid, **(pull if k == 0 else {}),
            )
            q = tuple(sol[:n])
            self.set_q(q)
            err = math.dist(self.tip()[0], tip)
            if err < IK_TOLERANCE_M:
                break
        if any(v < lo - 1e-6 or v > hi + 1e-6 for v, lo, hi in zip(q, self.lower, self.upper)):
            return q, math.inf
        if _tilt(pb, self.tip()[1]) > TILT_TOLERANCE:
            return q, math.inf
        return q, err


def _tilt(pb: Any, orn: Sequence[float]) -> float:
    """Angle between the tool's axis and straight down."""
    axis_z = pb.getMatrixFromQuaternion(orn)[8]  # z component of the tool's z axis
    return math.acos(max(-1.0, min(1.0, -axis_z)))


def tool_yaw(pb: Any, orn: Sequence[float]) -> float:
    """The yaw of a (roughly downward) tool orientation: the heading of its x axis."""
    m = pb.getMatrixFromQuaternion(orn)
    return math.atan2(m[3], m[0])
