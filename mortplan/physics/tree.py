"""Exact stability verdicts without an LP, for groups in which every body rests on one thing.

Then the forces are determined (each body carries everything above it), so the verdict is
geometry: the line of gravity through the centre of mass of each body and all it carries must
meet its support polygon, at a tilt θ towards any direction the whole disk of radius
``h tan θ`` around the plumb point (docs/physics.md, "Tilt margin"). Kept apart from the LP
(static.py), which decides every other group.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .contacts import Contact

#: Coulomb friction coefficient of the static model (the pybullet checker's effective one)
MU = 0.5


def inside(x: float, y: float, pts: Sequence[tuple[float, float, float]], tol: float = 1e-9) -> bool:
    """(x, y) lies in the convex polygon ``pts`` (counter-clockwise), on its boundary, or on a
    degenerate one (a segment or a point, from a shrunk sliver)."""
    if len(pts) == 1:
        return abs(x - pts[0][0]) <= tol and abs(y - pts[0][1]) <= tol
    if len(pts) == 2 or len({(p[0], p[1]) for p in pts}) <= 2:
        (ax, ay, _), (bx, by, _) = (
            pts[0],
            pts[-1] if len(pts) == 2 else max(pts, key=lambda p: (p[0] - pts[0][0]) ** 2 + (p[1] - pts[0][1]) ** 2),
        )
        dx, dy = bx - ax, by - ay
        t = ((x - ax) * dx + (y - ay) * dy) / max(dx * dx + dy * dy, 1e-300)
        return -tol <= t <= 1 + tol and abs((x - ax) * dy - (y - ay) * dx) <= tol * max(1.0, abs(dx) + abs(dy))
    return all(
        (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= -tol for a, b in zip(pts, list(pts[1:]) + [pts[0]])
    )


def clearance(x: float, y: float, pts: Sequence[tuple[float, float, float]]) -> float:
    """How far (x, y) lies inside the convex polygon ``pts`` (counter-clockwise): the least
    distance to an edge line, negative outside; 0 on a degenerate polygon that holds it."""
    if len(pts) <= 2 or len({(p[0], p[1]) for p in pts}) <= 2:
        return 0.0 if inside(x, y, pts) else -1.0
    out = math.inf
    for a, b in zip(pts, list(pts[1:]) + [pts[0]]):
        ex, ey = b[0] - a[0], b[1] - a[1]
        out = min(out, (ex * (y - a[1]) - ey * (x - a[0])) / math.hypot(ex, ey))
    return out


def tree_verdict(
    group: list[int],
    by_body: list[list[Contact]],
    mass: Sequence[float],
    com: np.ndarray,
    tilt: float = 0.0,
    mu: float = MU,
) -> bool | None:
    """The exact verdict without an LP when every body of the group rests on exactly one thing.

    Then the forces are determined: each body carries everything above it, and the pile
    stands iff, for every body, the line of gravity through the center of mass of the body
    and all it carries meets its one support polygon. At tilt θ towards any direction that
    point sweeps the circle of radius ``h tan θ`` around the plumb point (h: the height of
    that center of mass over the contact plane), so the exact condition is that the polygon
    holds the whole disk: the plumb point lies at least ``h tan θ`` inside every edge
    (forces parallel to gravity then balance, and they stay in the inscribed friction
    pyramid while ``tan θ <= mu / sqrt 2``; beyond that the LP decides). None when the
    group is not such a tree (several supports somewhere, or side contacts): the LP decides.
    """
    slope = math.tan(math.radians(tilt))
    if slope > mu / math.sqrt(2.0):
        return None
    parent: dict[int, int | None] = {}
    for k in group:
        cs = by_body[k]
        if len(cs) != 1 or cs[0].side or abs(cs[0].normal[2] - 1.0) > 1e-12:
            return None
        parent[k] = cs[0].b
    weight = {k: mass[k] for k in group}
    moment = {k: (mass[k] * com[k][0], mass[k] * com[k][1], mass[k] * com[k][2]) for k in group}
    for k in sorted(group, key=lambda k: -com[k][2]):  # from the top down: children before parents
        p = parent[k]
        if p is not None:
            weight[p] += weight[k]
            moment[p] = tuple(a + b for a, b in zip(moment[p], moment[k]))  # type: ignore[assignment]
    for k in group:
        x, y, z = (m / weight[k] for m in moment[k])
        pts = by_body[k][0].points
        if slope == 0.0:
            if not inside(x, y, pts):
                return False
        elif clearance(x, y, pts) < (z - pts[0][2]) * slope - 1e-12:
            return False
    return True


def lone_stands(cs: list[Contact], com: np.ndarray, tilt: float, mu: float = MU) -> bool:
    """A body alone on the table at a positive tilt: its footprint holds the disk of radius
    ``h tan θ`` around its plumb point (the tree condition of a one-body tree)."""
    slope = math.tan(math.radians(tilt))
    if slope > mu / math.sqrt(2.0):
        return False  # beyond what the friction pyramid holds for sure; conservative
    pts = cs[0].points
    return clearance(com[0], com[1], pts) >= (com[2] - pts[0][2]) * slope - 1e-12
