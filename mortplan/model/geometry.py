"""The geometry of the rule book: one tolerance, footprints and the three relations.

Everything in mortplan that asks "does i rest on j", "is j above i" or "do i and j
collide" asks this module (through :mod:`mortplan.graphs` for whole arrangements).

Conventions: a pose is the (x, y, z) of an object's center plus its yaw about z;
an object is a prism — a footprint polygon in the object's own frame extruded by
a height, centered on the pose. Boxes are the common, fast case.

A unit cube on the table, and one on it shifted half its width (they share half a footprint):

>>> cube = Shape.make_box(1, 1, 1)
>>> base, top = Placed(cube, Pose(0, 0, 0.5)), Placed(cube, Pose(0.5, 0, 1.5))
>>> rests_on(top, base), is_above(top, base), on_table(base), on_table(top)
(True, True, True, False)
>>> overlap_area(top, base), collides(top, base)
(0.5, False)
>>> collides(Placed(cube, Pose(0.5, 0, 0.5)), base)  # side by side, overlapping by half
True
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

from ..errors import InstanceError

#: The one tolerance of the rule book, in instance length units (areas use EPS too).
EPS = 1e-6


@dataclass(frozen=True, slots=True)
class Pose:
    """Center position and yaw (radians, about z) of an object."""

    x: float
    y: float
    z: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        if not all(_finite(v) for v in (self.x, self.y, self.z, self.yaw)):
            raise InstanceError(f"pose: expected 4 finite numbers (x, y, z, yaw), got {self.as_list()}")

    def same_as(self, other: Pose) -> bool:
        """Whether two poses coincide within :data:`EPS` (yaw modulo 2*pi)."""
        dyaw = math.remainder(self.yaw - other.yaw, 2 * math.pi)
        return (
            abs(self.x - other.x) < EPS
            and abs(self.y - other.y) < EPS
            and abs(self.z - other.z) < EPS
            and abs(dyaw) < EPS
        )

    def as_list(self) -> list[float]:
        return [self.x, self.y, self.z, self.yaw]


@dataclass(frozen=True, slots=True)
class Shape:
    """A generalized cylinder: a footprint polygon (object frame, counter-clockwise) and a height.

    ``box`` is set for rectangular footprints centered on the origin, which allows
    the fast axis-aligned path in :func:`overlap_area`.
    """

    footprint: tuple[tuple[float, float], ...]
    height: float
    box: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        # thinner than the tolerance, two objects could rest on each other (and "above" cycle)
        if not _finite(self.height) or self.height <= EPS:
            raise InstanceError(f"shape: expected a height above EPS = {EPS:g}, got {self.height!r}")
        fp = self.footprint
        if not isinstance(fp, tuple) or len(fp) < 3 or not all(len(p) == 2 and all(map(_finite, p)) for p in fp):
            raise InstanceError(f"shape: expected a footprint of 3 or more (x, y) points, got {fp!r}")
        if polygon_area(fp) <= EPS:
            raise InstanceError("shape: expected a counter-clockwise footprint with an area above EPS")
        if self.box is not None and not (len(self.box) == 2 and all(_finite(v) and v > 0 for v in self.box)):
            raise InstanceError(f"shape: expected box sizes (sx, sy) > 0, got {self.box!r}")

    @staticmethod
    def make_box(sx: float, sy: float, sz: float) -> Shape:
        if not all(_finite(v) and v > 0 for v in (sx, sy, sz)):
            raise InstanceError(f"box: expected 3 positive sizes, got {[sx, sy, sz]}")
        hx, hy = sx / 2, sy / 2
        return Shape(((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)), sz, (sx, sy))

    @staticmethod
    def make_prism(footprint: tuple[tuple[float, float], ...], height: float) -> Shape:
        pts = tuple((float(x), float(y)) for x, y in footprint)
        if polygon_area(pts) < 0:
            pts = tuple(reversed(pts))
        return Shape(pts, float(height))

    @property
    def volume(self) -> float:
        return polygon_area(self.footprint) * self.height


def _finite(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def polygon_area(points: tuple[tuple[float, float], ...]) -> float:
    """Signed area (positive when counter-clockwise)."""
    s = 0.0
    n = len(points)
    for k in range(n):
        x1, y1 = points[k]
        x2, y2 = points[(k + 1) % n]
        s += x1 * y2 - x2 * y1
    return s / 2


@dataclass(frozen=True, slots=True)
class Placed:
    """A shape at a pose: the unit every relation below is computed on.

    The world footprint and its bounds are computed once at construction, since
    the dependency graphs ask for them O(n^2) times.
    """

    shape: Shape
    pose: Pose
    polygon: tuple[tuple[float, float], ...] = field(init=False, repr=False, compare=False)
    bounds: tuple[float, float, float, float] = field(init=False, repr=False, compare=False)
    axis_aligned: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        pts = tuple((self.pose.x + c * px - s * py, self.pose.y + s * px + c * py) for px, py in self.shape.footprint)
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        object.__setattr__(self, "polygon", pts)
        object.__setattr__(self, "bounds", (min(xs), min(ys), max(xs), max(ys)))
        object.__setattr__(self, "axis_aligned", self.shape.box is not None and (abs(s) < 1e-12 or abs(c) < 1e-12))

    @property
    def bottom(self) -> float:
        return self.pose.z - self.shape.height / 2

    @property
    def top(self) -> float:
        return self.pose.z + self.shape.height / 2


def overlap_area(a: Placed, b: Placed) -> float:
    """Area of the intersection of two world footprints."""
    ax0, ay0, ax1, ay1 = a.bounds
    bx0, by0, bx1, by1 = b.bounds
    w = min(ax1, bx1) - max(ax0, bx0)
    h = min(ay1, by1) - max(ay0, by0)
    if w <= 0 or h <= 0:
        return 0.0
    if a.axis_aligned and b.axis_aligned:
        return w * h
    from shapely.geometry import Polygon

    return Polygon(a.polygon).intersection(Polygon(b.polygon)).area


def footprints_overlap(a: Placed, b: Placed) -> bool:
    """Footprints share more than :data:`EPS` of area (touching edges do not count)."""
    return overlap_area(a, b) > EPS


def rests_on(a: Placed, b: Placed) -> bool:
    """a's bottom face lies on b's top face and their footprints overlap."""
    return abs(a.bottom - b.top) < EPS and footprints_overlap(a, b)


def is_above(a: Placed, b: Placed) -> bool:
    """a lies over b: footprints overlap and a's bottom is at or over b's top (overhead blockage)."""
    return a.bottom >= b.top - EPS and footprints_overlap(a, b)


def collides(a: Placed, b: Placed) -> bool:
    """The volumes overlap with positive volume (touching is not colliding)."""
    dz = min(a.top, b.top) - max(a.bottom, b.bottom)
    return dz > EPS and footprints_overlap(a, b)


def on_table(a: Placed) -> bool:
    """The bottom face lies on the table plane z = 0."""
    return abs(a.bottom) < EPS


def candidate_pairs(items: Sequence[Placed], others: Sequence[Placed]) -> Iterator[tuple[int, int]]:
    """Index pairs (i, j) whose footprint bounds overlap: the only candidates for any relation."""
    order = sorted(range(len(others)), key=lambda j: others[j].bounds[0])
    xs = [others[j].bounds[0] for j in order]
    for i, a in enumerate(items):
        ax0, ay0, ax1, ay1 = a.bounds
        hi = bisect.bisect_left(xs, ax1)
        for jj in range(hi):
            j = order[jj]
            bx0, by0, bx1, by1 = others[j].bounds
            if bx1 > ax0 and by1 > ay0 and by0 < ay1:
                yield i, j
