"""The robot in the rule book: its tool's geometry, the instance's scale, and the access region of a pose.

An arm picks an object straight down onto the centre of its top face and places it the
same way. On the way down it needs more room than the column over the object: the tool,
the wrist above the flange and the forearm that reaches back towards the robot's base.
The *access region* of a pose is that room, in instance units, as vertical prisms:

* the **cup**: the tool's cylinder, ``cup_radius_m`` wide, from the object's top up;
* the **wrist**: a disc of ``wrist_radius_m`` around the tool's axis, from the flange
  (``tool_length_m`` above the top) up;
* the **forearm**: a strip ``2 * forearm_half_width_m`` wide that runs ``forearm_reach_m``
  from the axis towards the robot's base, from ``forearm_rise_m`` above the flange up.

Each part reaches up to a ceiling above the whole instance (the straight-down approach
sweeps everything over the grasp). The numbers are the Franka Panda's of the pybullet wheel
with the suction tool of :mod:`mortplan.execution` (its hand switched off), measured from the
collision meshes of ``franka_panda/panda.urdf`` over the executor's workspace and every wrist
yaw, plus 5 mm; ``tests/test_tool.py`` checks them against the URDF again.

The direction of the robot's base depends on where the instance stands in the robot's
world, so the workspace arithmetic (the scale, the turn, the offset) lives here too; the
executor's layout (:mod:`mortplan.execution.layout`) builds on :func:`workspace`.

>>> Robot("panda").scale
0.04
>>> Robot("kuka")
Traceback (most recent call last):
...
mortplan.errors.InputError: --robot: unknown robot 'kuka'; known: panda
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from .geometry import Placed, Pose, Shape
from .instance import Instance

#: metres per instance unit unless told: the largest round value at which the paper's largest
#: pyramids and their buffers lie in the Panda's reach (docs/execute.md, "Scale and workspace")
DEFAULT_SCALE = 0.04
#: the instance's near edge stands this far in front of the robot's base (metres)
WORKSPACE_NEAR_M = 0.45
#: sides of the polygon that stands for a disc (circumscribed, so it holds the disc)
DISC_SIDES = 16


@dataclass(frozen=True, slots=True)
class ToolGeometry:
    """The room an arm with its tool needs over a grasp, in metres (module docstring)."""

    name: str
    cup_radius_m: float
    tool_length_m: float
    wrist_radius_m: float
    forearm_rise_m: float
    forearm_half_width_m: float
    forearm_reach_m: float

    def __post_init__(self) -> None:
        for f in ("cup_radius_m", "tool_length_m", "wrist_radius_m", "forearm_half_width_m", "forearm_reach_m"):
            if not getattr(self, f) > 0:
                raise ValueError(f"tool {self.name!r}: {f} must be positive, got {getattr(self, f)}")
        if self.forearm_rise_m < 0:
            raise ValueError(f"tool {self.name!r}: forearm_rise_m must be >= 0, got {self.forearm_rise_m}")


#: the Panda with the executor's suction tool: a cylinder 10 cm long, 1.2 cm in radius, on the
#: flange; link 7 is a disc of 9 cm around the axis from the flange up; from 4 cm over the flange,
#: links 5 and 6 reach back towards the base, 14 cm to either side of the axis at most
PANDA_TOOL = ToolGeometry(
    name="panda",
    cup_radius_m=0.012,
    tool_length_m=0.10,
    wrist_radius_m=0.095,
    forearm_rise_m=0.035,
    forearm_half_width_m=0.15,
    forearm_reach_m=0.75,
)

TOOLS: dict[str, ToolGeometry] = {PANDA_TOOL.name: PANDA_TOOL}


@dataclass(frozen=True, slots=True)
class Robot:
    """The robot setting of a run (``--robot NAME [--scale M]``): which arm, at which scale.

    With a robot, the rule book gains the access dependency (docs/format.md, "Access");
    without one (``None`` wherever a robot is asked for), it is the paper's.
    """

    name: str = "panda"
    scale: float = DEFAULT_SCALE

    def __post_init__(self) -> None:
        if self.name not in TOOLS:
            raise InputError(f"--robot: unknown robot {self.name!r}; known: {', '.join(sorted(TOOLS))}")
        if not (isinstance(self.scale, (int, float)) and math.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"--scale must be positive (metres per instance unit), got {self.scale}")

    @property
    def tool(self) -> ToolGeometry:
        return TOOLS[self.name]

    def __str__(self) -> str:
        return f"{self.name} at {self.scale:g} m/unit"


@dataclass(frozen=True, slots=True)
class Workspace:
    """Where an instance stands in the robot's world: metres, base at the origin facing +x.

    Instance point p maps to ``offset + scale * R(p - origin)``, with R a quarter turn
    when ``turned`` (the long side then runs across the robot's front).
    """

    scale: float
    turned: bool
    origin: tuple[float, float]
    offset: tuple[float, float]

    def world_xy(self, x: float, y: float) -> tuple[float, float]:
        u, v = x - self.origin[0], y - self.origin[1]
        if self.turned:
            u, v = -v, u
        return self.offset[0] + self.scale * u, self.offset[1] + self.scale * v

    def pose(self, p: Pose) -> Pose:
        """An instance pose in the world."""
        wx, wy = self.world_xy(p.x, p.y)
        return Pose(wx, wy, self.scale * p.z, p.yaw + (math.pi / 2 if self.turned else 0.0))

    def heading_to_base(self, x: float, y: float) -> float:
        """The direction (radians, instance frame) from instance point (x, y) towards the robot's base."""
        wx, wy = self.world_xy(x, y)
        a = math.atan2(-wy, -wx)
        return a - math.pi / 2 if self.turned else a


def bounds(placed: list[Placed]) -> tuple[float, float, float, float]:
    """The axis-aligned box (x0, y0, x1, y1) around the footprints of ``placed``."""
    return (min(p.bounds[0] for p in placed), min(p.bounds[1] for p in placed),
            max(p.bounds[2] for p in placed), max(p.bounds[3] for p in placed))


def workspace(instance: Instance, scale: float = DEFAULT_SCALE) -> Workspace:
    """The instance's place in the world: its start and goal arrangements together centred on
    y = 0, their near edge :data:`WORKSPACE_NEAR_M` in front of the base, turned when longer
    along x than along y."""
    every = [o.at_start for o in instance.objects] + [o.at_goal for o in instance.objects]
    x0, y0, x1, y1 = bounds(every)
    turned = (x1 - x0) > (y1 - y0)
    depth = (y1 - y0 if turned else x1 - x0) * scale
    return Workspace(scale, turned, ((x0 + x1) / 2, (y0 + y1) / 2), (WORKSPACE_NEAR_M + depth / 2, 0.0))


def _disc(r: float) -> tuple[tuple[float, float], ...]:
    R = r / math.cos(math.pi / DISC_SIDES)
    return tuple((R * math.cos(2 * math.pi * k / DISC_SIDES), R * math.sin(2 * math.pi * k / DISC_SIDES))
                 for k in range(DISC_SIDES))


def _column(footprint: tuple[tuple[float, float], ...], x: float, y: float, yaw: float,
            z0: float, z1: float) -> Placed:
    h = z1 - z0
    return Placed(Shape(footprint, h), Pose(x, y, z0 + h / 2, yaw))


@dataclass(frozen=True)
class AccessModel:
    """The access regions of one instance's poses for one robot (module docstring).

    ``ceiling`` (instance units) is where every part of a region ends: above every pose.
    """

    robot: Robot
    space: Workspace
    ceiling: float

    def region(self, p: Placed) -> tuple[Placed, ...]:
        """The access region of ``p``: the room the arm sweeps coming straight down onto p's top."""
        t, s = self.robot.tool, self.robot.scale
        x, y, top = p.pose.x, p.pose.y, p.top
        hi = max(self.ceiling, top + (t.tool_length_m + t.forearm_rise_m) / s + 1.0)
        flange = top + t.tool_length_m / s
        w, reach = t.forearm_half_width_m / s, t.forearm_reach_m / s
        strip = ((0.0, -w), (reach, -w), (reach, w), (0.0, w))
        return (
            _column(_disc(t.cup_radius_m / s), x, y, 0.0, top, hi),
            _column(_disc(t.wrist_radius_m / s), x, y, 0.0, flange, hi),
            _column(strip, x, y, self.space.heading_to_base(x, y), flange + t.forearm_rise_m / s, hi),
        )


def access_model(instance: Instance, robot: Robot) -> AccessModel:
    """The access regions of ``instance``'s poses for ``robot``."""
    tops = [p.top for o in instance.objects for p in (o.at_start, o.at_goal)]
    return AccessModel(robot, workspace(instance, robot.scale), max(tops) + 1.0)
