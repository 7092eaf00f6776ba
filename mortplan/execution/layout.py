"""Where things are in the robot's world: the scaled workspace, the buffer slots, slot assignment.

Pure arithmetic, no simulation. World frame: metres, robot base at the origin on the
table plane z = 0, facing +x.

* **Scale.** ``scale`` metres per instance unit; :data:`DEFAULT_SCALE` (4 cm per unit,
  the pyramids' unit cube becomes a 4 cm block) is the largest round value at which
  the paper's largest pyramids (2D, 11 layers: 0.64 m long, 0.44 m tall; 3D, 5 layers:
  0.28 m square) and their buffers lie in the Panda's reach.
* **Workspace.** The instance's start and goal arrangements together are centred on
  y = 0 with their near edge :data:`WORKSPACE_NEAR_M` in front of the robot; when they
  are longer along the instance's x than its y, they are turned by 90 degrees so that
  their long side runs across the robot's front.
* **Buffer.** Slots on the table around the robot, one per object that is in the
  buffer at the same time (the plan's peak): the points of a square grid (pitch: the
  widest footprint plus :data:`SLOT_GAP_M`) in the ring :data:`BUFFER_R_MIN_M` to
  :data:`BUFFER_R_MAX_M` from the base, at least :data:`BUFFER_GAP_M` away from the
  workspace, numbered by their distance from the workspace's centre (nearest first).
  An object going to the buffer takes the free slot with the smallest number.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..model.geometry import Placed, Pose, Shape
from ..model.instance import Instance, Loc
from ..model.plan import Move, running_buffers
from ..model.tool import DEFAULT_SCALE, WORKSPACE_NEAR_M, Workspace, workspace
from ..model.tool import bounds as _bounds

__all__ = ["DEFAULT_SCALE", "WORKSPACE_NEAR_M", "WorldLayout", "assign_slots", "peak_buffer", "plan_layout",
           "scaled_shape"]
#: buffer slots keep this far from the workspace, so that the wrist never meets the pile beside a slot
BUFFER_GAP_M = 0.12
#: the buffer ring: slots lie this far from the robot's base (the Panda's comfortable top-down reach)
BUFFER_R_MIN_M = 0.28
BUFFER_R_MAX_M = 0.62
#: and not behind the base
BUFFER_X_MIN_M = -0.05
SLOT_GAP_M = 0.01


def scaled_shape(shape: Shape, s: float) -> Shape:
    """The same prism, ``s`` times larger."""
    box = None if shape.box is None else (shape.box[0] * s, shape.box[1] * s)
    return Shape(tuple((x * s, y * s) for x, y in shape.footprint), shape.height * s, box)


@dataclass(frozen=True, slots=True)
class WorldLayout:
    """The map from instance units to the world, and the buffer slots (world x, y in metres)."""

    scale: float
    turned: bool
    origin: tuple[float, float]
    offset: tuple[float, float]
    slots: tuple[tuple[float, float], ...]

    def pose(self, p: Pose) -> Pose:
        """An instance pose in the world (:meth:`mortplan.model.tool.Workspace.pose`)."""
        return Workspace(self.scale, self.turned, self.origin, self.offset).pose(p)

    def placed(self, shape: Shape, p: Pose) -> Placed:
        """An object of the instance at pose ``p``, in world units."""
        return Placed(scaled_shape(shape, self.scale), self.pose(p))


def plan_layout(
    instance: Instance, moves: Sequence[Move], scale: float = DEFAULT_SCALE, slots: int | None = None
) -> WorldLayout:
    """The world layout for executing ``moves`` on ``instance``: ``slots`` buffer slots, by default
    one per object the plan holds in the buffer at once (its running buffers)."""
    if not scale > 0:
        raise ValueError(f"scale must be positive, got {scale}")
    count = peak_buffer(instance, moves) if slots is None else slots
    ws = workspace(instance, scale)  # the same place in the world that the access regions assume
    probe = WorldLayout(scale, ws.turned, ws.origin, ws.offset, ())
    starts = [probe.placed(o.shape, o.start) for o in instance.objects]
    pitch = max(max(p.bounds[2] - p.bounds[0], p.bounds[3] - p.bounds[1]) for p in starts) + SLOT_GAP_M
    grid = _slot_grid(count, pitch, _bounds(starts + [probe.placed(o.shape, o.goal) for o in instance.objects]))
    return WorldLayout(scale, ws.turned, probe.origin, probe.offset, grid)


def _slot_grid(count: int, pitch: float, workspace: tuple[float, float, float, float]) -> tuple[tuple[float, float], ...]:
    """``count`` slot centres on a square grid of ``pitch`` in the buffer ring, nearest the workspace first."""
    x0, y0, x1, y1 = workspace
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    reach = math.ceil(BUFFER_R_MAX_M / pitch)
    spots = []
    for a in range(-reach, reach + 1):
        for b in range(-reach, reach + 1):
            x, y = a * pitch, b * pitch
            r = math.hypot(x, y)
            half = pitch / 2
            outside = (x + half < x0 - BUFFER_GAP_M or x - half > x1 + BUFFER_GAP_M
                       or y + half < y0 - BUFFER_GAP_M or y - half > y1 + BUFFER_GAP_M)
            if BUFFER_R_MIN_M <= r - half and r + half <= BUFFER_R_MAX_M and x >= BUFFER_X_MIN_M and outside:
                spots.append((round(math.hypot(x - cx, y - cy), 9), x, y))
    spots.sort()
    return tuple((x, y) for _, x, y in spots[:count])


def peak_buffer(instance: Instance, moves: Sequence[Move]) -> int:
    """The most objects the plan keeps in the buffer at the same time (:func:`running_buffers`)."""
    return running_buffers(moves)


def assign_slots(instance: Instance, moves: Sequence[Move]) -> tuple[int | None, ...]:
    """The buffer slot each move uses (the one it fills or empties), None for table-to-table moves.

    An object going to the buffer takes the free slot with the smallest number and keeps
    it until it leaves, so two objects never share a slot at the same time.
    """
    free: list[int] = []
    next_new = 0
    held: dict[str, int] = {}
    out: list[int | None] = []
    for m in moves:
        if m.dst is Loc.BUFFER:
            if free:
                free.sort()
                slot = free.pop(0)
            else:
                slot, next_new = next_new, next_new + 1
            held[m.object] = slot
            out.append(slot)
        elif m.src is Loc.BUFFER:
            slot = held.pop(m.object)
            free.append(slot)
            out.append(slot)
        else:
            out.append(None)
    return tuple(out)
