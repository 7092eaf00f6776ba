"""Contact polygons between rigid prisms and the table: the input of the static checker.

Two kinds of contact, both found with the rule book's tolerance :data:`EPS`:

* **support**: a's bottom face lies on b's top face (the rule book's ``rests_on``), or on
  the table plane z = 0. The contact polygon is the convex hull of the footprint
  intersection (the convex hull carries the same set of resultant forces as the exact
  region, so nothing is lost for non-convex prisms) at the height of the touching faces.
* **side**: two vertical faces touch: an edge of a's footprint and an edge of b's lie
  on one line with opposite outward normals, overlap along it by more than EPS, and the
  two height ranges overlap by more than EPS. The polygon is that segment times the
  shared height range. These hold up the paper's Fig. 3 pairs (two blocks leaning
  together), and are rare elsewhere.

Each contact carries the unit normal of the force that b exerts on a (a is pushed
away from b). Contacts are pure geometry: no forces, no physics parameters.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..model.geometry import EPS, Placed, Shape, rests_on
from ..model.instance import Instance, Loc

Point3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Contact:
    """A contact polygon between body ``a`` and body ``b`` (``None`` = the table).

    ``normal`` is the direction of the force b exerts on a; ``points`` are the polygon's
    corners (world frame); ``side`` marks a vertical-face contact.
    """

    a: int
    b: int | None
    points: tuple[Point3, ...]
    normal: Point3
    side: bool = False


def smallest_dimension(shape: Shape) -> float:
    """The smallest extent of a prism: its height or the narrower side of its footprint's bounds."""
    if shape.box is not None:
        return min(shape.height, *shape.box)
    xs = [x for x, _ in shape.footprint]
    ys = [y for _, y in shape.footprint]
    return min(shape.height, max(xs) - min(xs), max(ys) - min(ys))


def _interval(lo: float, hi: float, delta: float) -> tuple[float, float]:
    if hi - lo <= 2 * delta:
        mid = (lo + hi) / 2
        return mid, mid
    return lo + delta, hi - delta


def shrunk(c: Contact, delta: float) -> Contact:
    """The contact with its polygon moved inward by ``delta`` (collapsing to its middle when narrower).

    Rectangles (every side contact, and axis-aligned support contacts) shrink exactly,
    a too-narrow one to its center line; other polygons shrink with shapely's inward
    buffer, a too-narrow one to its centroid.
    """
    if delta <= 0:
        return c
    pts = c.points
    if c.side:
        (x0, y0, zlo), (x1, y1, _), _, (_, _, zhi) = pts
        length = math.hypot(x1 - x0, y1 - y0)
        s0, s1 = _interval(0.0, length, delta)
        z0, z1 = _interval(zlo, zhi, delta)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        a = (x0 + s0 * ux, y0 + s0 * uy)
        b = (x0 + s1 * ux, y0 + s1 * uy)
        return Contact(
            c.a, c.b, ((a[0], a[1], z0), (b[0], b[1], z0), (b[0], b[1], z1), (a[0], a[1], z1)), c.normal, True
        )
    z = pts[0][2]
    xs = sorted({p[0] for p in pts})
    ys = sorted({p[1] for p in pts})
    if len(pts) == 4 and len(xs) == 2 and len(ys) == 2:
        x0, x1 = _interval(xs[0], xs[1], delta)
        y0, y1 = _interval(ys[0], ys[1], delta)
        new = ((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z))
    else:
        from shapely.geometry import Polygon

        poly = Polygon([p[:2] for p in pts])
        inner = poly.buffer(-delta, join_style=2)
        if inner.is_empty or inner.geom_type != "Polygon":
            cen = poly.centroid
            new = ((cen.x, cen.y, z),)
        else:
            new = tuple((x, y, z) for x, y in _hull(list(inner.exterior.coords)[:-1]))
    return Contact(c.a, c.b, new, c.normal, False)


def _hull(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Convex hull (counter-clockwise, collinear points dropped) by the monotone chain."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def footprint_overlap(a: Placed, b: Placed) -> list[tuple[float, float]]:
    """Corners of the convex hull of the two footprints' intersection (empty if none)."""
    ax0, ay0, ax1, ay1 = a.bounds
    bx0, by0, bx1, by1 = b.bounds
    x0, y0, x1, y1 = max(ax0, bx0), max(ay0, by0), min(ax1, bx1), min(ay1, by1)
    if x1 - x0 <= 0 or y1 - y0 <= 0:
        return []
    if a.axis_aligned and b.axis_aligned:
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    from shapely.geometry import Polygon

    inter = Polygon(a.polygon).intersection(Polygon(b.polygon))
    if inter.is_empty or inter.area <= EPS:
        return []
    return _hull(list(inter.convex_hull.exterior.coords)[:-1])


def table_contact(k: int, a: Placed) -> Contact | None:
    """The support contact of body ``k`` with the table, when its bottom lies on z = 0."""
    if abs(a.bottom) >= EPS:
        return None
    pts = a.polygon if a.axis_aligned else _hull(a.polygon)
    return Contact(k, None, tuple((x, y, 0.0) for x, y in pts), (0.0, 0.0, 1.0))


def _side(ka: int, a: Placed, kb: int, b: Placed) -> Contact | None:
    zlo, zhi = max(a.bottom, b.bottom), min(a.top, b.top)
    if zhi - zlo <= EPS:
        return None
    pa, pb = a.polygon, b.polygon
    for i in range(len(pa)):
        p0, p1 = pa[i], pa[(i + 1) % len(pa)]
        dx, dy = p1[0] - p0[0], p1[1] - p0[1]
        length = math.hypot(dx, dy)
        ux, uy = dx / length, dy / length
        nx, ny = uy, -ux  # outward normal of a counter-clockwise polygon
        for j in range(len(pb)):
            q0, q1 = pb[j], pb[(j + 1) % len(pb)]
            ex, ey = q1[0] - q0[0], q1[1] - q0[1]
            elen = math.hypot(ex, ey)
            # b's edge runs the other way (outward normals opposite) on the same line
            if (ex * ux + ey * uy) / elen > -1 + 1e-9:
                continue
            if abs((q0[0] - p0[0]) * nx + (q0[1] - p0[1]) * ny) >= EPS:
                continue
            if abs((q1[0] - p0[0]) * nx + (q1[1] - p0[1]) * ny) >= EPS:
                continue
            s0 = max(0.0, min((q0[0] - p0[0]) * ux + (q0[1] - p0[1]) * uy, (q1[0] - p0[0]) * ux + (q1[1] - p0[1]) * uy))
            s1 = min(
                length, max((q0[0] - p0[0]) * ux + (q0[1] - p0[1]) * uy, (q1[0] - p0[0]) * ux + (q1[1] - p0[1]) * uy)
            )
            if s1 - s0 <= EPS:
                continue
            c0 = (p0[0] + s0 * ux, p0[1] + s0 * uy)
            c1 = (p0[0] + s1 * ux, p0[1] + s1 * uy)
            pts = ((c0[0], c0[1], zlo), (c1[0], c1[1], zlo), (c1[0], c1[1], zhi), (c0[0], c0[1], zhi))
            return Contact(ka, kb, pts, (-nx, -ny, 0.0), side=True)
    return None


def pair_contact(ka: int, a: Placed, kb: int, b: Placed) -> Contact | None:
    """The contact between two bodies, oriented so that ``a`` of the result is the upper one."""
    ax0, ay0, ax1, ay1 = a.bounds
    bx0, by0, bx1, by1 = b.bounds
    if bx0 > ax1 + EPS or ax0 > bx1 + EPS or by0 > ay1 + EPS or ay0 > by1 + EPS:
        return None
    for (ku, u), (kl, low) in (((ka, a), (kb, b)), ((kb, b), (ka, a))):
        if rests_on(u, low):
            pts = footprint_overlap(u, low)
            z = u.bottom
            return Contact(ku, kl, tuple((x, y, z) for x, y in pts), (0.0, 0.0, 1.0))
    return _side(ka, a, kb, b)


def contacts(placed: Sequence[Placed]) -> list[Contact]:
    """Every contact of an arrangement (bodies are indices into ``placed``), table first."""
    out = [c for k, p in enumerate(placed) if (c := table_contact(k, p)) is not None]
    order = sorted(range(len(placed)), key=lambda k: placed[k].bounds[0])
    for ii, i in enumerate(order):
        x1 = placed[i].bounds[2]
        for j in order[ii + 1 :]:
            if placed[j].bounds[0] > x1 + EPS:
                break
            c = pair_contact(i, placed[i], j, placed[j])
            if c is not None:
                out.append(c)
    return out


class InstanceContacts:
    """Every possible contact among the poses of one instance, computed once.

    Nodes are ``(object index, loc)``; a query picks the contacts whose two ends are
    both on the table, so a check costs no geometry after the first. ``verdicts`` caches
    group verdicts (see :func:`equilibrium`) for the checker that owns this table.
    """

    def __init__(self, instance: Instance) -> None:
        objs = instance.objects
        nodes = [
            (i, loc) for i, o in enumerate(objs) for loc in ((Loc.GOAL,) if o.same_pose else (Loc.START, Loc.GOAL))
        ]
        placed = {u: objs[u[0]].placed(u[1]) for u in nodes}
        self.verdicts: dict[frozenset, tuple[bool, float]] = {}
        #: (group, direction j) -> whether that tilted gravity alone holds the group (failing_direction)
        self.directions: dict[tuple[frozenset, int], bool] = {}
        self._adjacent: dict | None = None
        self.table = {u: table_contact(0, placed[u]) for u in nodes}
        self.pairs: dict[tuple[int, Loc], list[tuple[tuple[int, Loc], Contact]]] = {u: [] for u in nodes}
        order = sorted(nodes, key=lambda u: placed[u].bounds[0])
        for k, u in enumerate(order):
            x1 = placed[u].bounds[2]
            for v in order[k + 1 :]:
                if placed[v].bounds[0] > x1 + EPS:
                    break
                if u[0] == v[0]:
                    continue
                c = pair_contact(0, placed[u], 1, placed[v])
                if c is not None:
                    self.pairs[u].append((v, c))

    def neighbours(self, u: tuple[int, Loc]) -> list[tuple[tuple[int, Loc], Contact]]:
        """Every pose that makes contact with pose ``u`` (both directions of the pair table)."""
        if self._adjacent is None:
            adj: dict[tuple[int, Loc], list[tuple[tuple[int, Loc], Contact]]] = {w: [] for w in self.pairs}
            for w, lst in self.pairs.items():
                for v, c in lst:
                    adj[w].append((v, c))
                    adj[v].append((w, c))
            self._adjacent = adj
        return self._adjacent.get(u, [])

    def select(self, items: tuple[tuple[int, Loc], ...]) -> list[Contact]:
        pos = {u: k for k, u in enumerate(items)}
        out = []
        for k, u in enumerate(items):
            t = self.table[u]
            if t is not None:
                out.append(Contact(k, None, t.points, t.normal))
            for v, c in self.pairs[u]:
                kv = pos.get(v)
                if kv is None:
                    continue
                a, b = (k, kv) if c.a == 0 else (kv, k)
                out.append(Contact(a, b, c.points, c.normal, c.side))
        return out
