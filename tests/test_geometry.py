"""Hand-built geometry checks: rests on, above, collides, footprints, and the tolerance EPS.

Overlap areas are compared with a second implementation written here (convex
clipping on world corners computed here), and with shapely on polygons built here.
"""

from __future__ import annotations

import math
import random

import pytest
from shapely.geometry import Polygon

from mortplan.model.geometry import (
    EPS,
    Placed,
    Pose,
    Shape,
    candidate_pairs,
    collides,
    footprints_overlap,
    is_above,
    on_table,
    overlap_area,
    rests_on,
)

CUBE = Shape.make_box(1, 1, 1)


def at(x: float, y: float, z: float, yaw: float = 0.0, shape: Shape = CUBE) -> Placed:
    return Placed(shape, Pose(x, y, z, yaw))


# --- rests on ---------------------------------------------------------------------------------


def test_rests_on_a_cube_on_a_cube() -> None:
    low, high = at(0, 0, 0.5), at(0.3, -0.2, 1.5)
    assert rests_on(high, low)
    assert not rests_on(low, high)
    assert not collides(high, low)  # touching faces do not collide


@pytest.mark.parametrize("dz,expected", [(0.5 * EPS, True), (-0.5 * EPS, True), (2 * EPS, False), (-2 * EPS, False)])
def test_rests_on_within_eps_of_contact(dz: float, expected: bool) -> None:
    assert rests_on(at(0, 0, 1.5 + dz), at(0, 0, 0.5)) is expected


def test_rests_on_needs_footprint_overlap() -> None:
    low = at(0, 0, 0.5)
    assert not rests_on(at(1, 0, 1.5), low)  # edges touch: overlap area 0
    assert not rests_on(at(1.0 - 0.5 * EPS, 0, 1.5), low)  # a sliver of area EPS / 2
    assert rests_on(at(1.0 - 2 * EPS, 0, 1.5), low)  # a sliver of area 2 EPS
    assert not rests_on(at(1.0 - 2 * EPS, 1.0 - 2 * EPS, 1.5), low)  # a corner of area 4 EPS^2


# --- above (overhead blockage) ----------------------------------------------------------------


def test_above_two_layers_up() -> None:
    """A plank on a pillar overhangs a cube with a gap of one unit: it is above, not on, the cube."""
    cube = at(0.5, 0, 0.5)
    pillar = at(2, 0, 1, shape=Shape.make_box(1, 1, 2))
    plank = at(2, 0, 2.25, shape=Shape.make_box(3, 1, 0.5))
    assert is_above(plank, cube) and not rests_on(plank, cube)
    assert is_above(plank, pillar) and rests_on(plank, pillar)
    assert not is_above(cube, plank)
    assert not is_above(pillar, cube) and not is_above(cube, pillar)  # side by side
    assert not collides(plank, cube)


def test_above_is_footprint_and_height() -> None:
    low = at(0, 0, 0.5)
    assert is_above(at(0, 0, 7.5), low)
    assert not is_above(at(1, 0, 7.5), low)  # high up, but beside it
    assert is_above(at(0, 0, 1.5 - 0.5 * EPS), low)  # sunk by less than EPS: still above
    assert not is_above(at(0, 0, 1.5 - 2 * EPS), low)  # sunk by 2 EPS: they collide instead
    assert collides(at(0, 0, 1.5 - 2 * EPS), low)


# --- collides ---------------------------------------------------------------------------------


def test_collides_versus_touching() -> None:
    a = at(0, 0, 0.5)
    assert collides(at(0.5, 0.5, 0.5), a)
    assert collides(a, at(0.5, 0.5, 0.5))
    assert not collides(at(1, 0, 0.5), a)  # side faces touch
    assert not collides(at(1, 1, 0.5), a)  # corners touch
    assert not collides(at(0, 0, 1.5), a)  # stacked
    assert not collides(at(0, 3, 0.5), a)
    assert collides(at(1 - 2 * EPS, 0, 0.5), a)  # interpenetrate by 2 EPS (area 2 EPS)
    assert not collides(at(1 - 0.5 * EPS, 0, 0.5), a)  # by EPS / 2: within tolerance
    assert collides(at(0, 0, 0.5), a)  # the same pose


def test_on_table() -> None:
    assert on_table(at(0, 0, 0.5))
    assert on_table(at(0, 0, 0.5 + 0.5 * EPS)) and on_table(at(0, 0, 0.5 - 0.5 * EPS))
    assert not on_table(at(0, 0, 0.5 + 2 * EPS)) and not on_table(at(0, 0, 0.5 - 2 * EPS))
    assert on_table(at(0, 0, 0.25, shape=Shape.make_box(2, 2, 0.5)))


def test_same_pose() -> None:
    p = Pose(1, 2, 0.5, 0.3)
    assert p.same_as(Pose(1 + 0.5 * EPS, 2, 0.5, 0.3))
    assert not p.same_as(Pose(1 + 2 * EPS, 2, 0.5, 0.3))
    assert not p.same_as(Pose(1, 2, 0.5 + 2 * EPS, 0.3))
    assert p.same_as(Pose(1, 2, 0.5, 0.3 + 2 * math.pi))
    assert p.same_as(Pose(1, 2, 0.5, 0.3 - 4 * math.pi))
    assert not p.same_as(Pose(1, 2, 0.5, 0.3 + math.pi))  # a half turn is another pose


# --- rotated rectangles and polygons ----------------------------------------------------------


def test_yaw_turns_counter_clockwise() -> None:
    plank = at(0, 0, 0.5, math.pi / 2, Shape.make_box(2, 1, 1))
    x0, y0, x1, y1 = plank.bounds
    assert (x0, y0, x1, y1) == pytest.approx((-0.5, -1, 0.5, 1))
    corner = at(0, 0, 0.5, math.pi / 2, Shape.make_prism(((0, 0), (1, 0), (0, 0.5)), 1))
    # (1, 0) turned a quarter counter-clockwise lands on (0, 1)
    assert any(p == pytest.approx((0, 1)) for p in corner.polygon)


def test_square_and_diamond_overlap_in_an_octagon() -> None:
    """A unit square and the same square turned 45 degrees share a regular octagon of area 2 (sqrt 2 - 1)."""
    sq, diamond = at(0, 0, 0.5), at(0, 0, 0.5, math.pi / 4)
    assert overlap_area(sq, diamond) == pytest.approx(2 * (math.sqrt(2) - 1), abs=1e-12)


def test_turned_box_misses_what_its_bounds_touch() -> None:
    """A diamond off the square's corner (0.5, 0.5) along the diagonal, by d: its lower-left edge is the
    line x + y = 1 + 2 d - h (h = sqrt(2) / 2, its half diagonal), so it clears the corner iff d > h / 2,
    while the bounding boxes overlap for every d < 0.5 + h."""
    sq = at(0, 0, 0.5)
    h = math.sqrt(2) / 2
    apart = at(0.5 + h / 2 + 0.01, 0.5 + h / 2 + 0.01, 0.5, math.pi / 4)
    assert list(candidate_pairs([apart], [sq])) == [(0, 0)]  # bounds overlap
    assert overlap_area(apart, sq) == 0.0 and not collides(apart, sq)
    closer = at(0.5 + h / 2 - 0.01, 0.5 + h / 2 - 0.01, 0.5, math.pi / 4)
    # the square's corner cut off by x + y = 0.98: a right triangle with legs 0.02
    assert overlap_area(closer, sq) == pytest.approx(0.02**2 / 2, rel=1e-6)
    assert collides(closer, sq)


def test_polygon_footprint_l_shape() -> None:
    """An L of three unit cells (corners (0,0), (2,0), (2,1), (1,1), (1,2), (0,2)) around its origin."""
    ell = Shape.make_prism(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)), 1)
    assert ell.volume == pytest.approx(3)
    placed = Placed(ell, Pose(0, 0, 0.5))
    # a unit cube in the notch of the L overlaps nothing, though it is inside the L's bounds
    notch = at(1.5, 1.5, 0.5)
    assert overlap_area(placed, notch) == pytest.approx(0) and not collides(placed, notch)
    # shifted by half a cell towards the L it covers half of a cell ...
    assert overlap_area(placed, at(1.5, 1.0, 0.5)) == pytest.approx(0.5)
    # ... and a cube on top of the L's corner cell rests on it
    assert rests_on(at(0.5, 0.5, 1.5), placed)
    # clockwise input is turned counter-clockwise: same shape, same overlaps
    cw = Shape.make_prism(tuple(reversed(ell.footprint)), 1)
    assert overlap_area(Placed(cw, Pose(0, 0, 0.5)), at(1.5, 1.0, 0.5)) == pytest.approx(0.5)


def test_polygon_footprint_turned_about_the_pose() -> None:
    """The footprint is in the object frame: yaw turns it about the pose's (x, y), not about its centroid."""
    tri = Shape.make_prism(((0, 0), (2, 0), (0, 2)), 1)
    turned = Placed(tri, Pose(5, 5, 0.5, math.pi))  # now the triangle (5,5), (3,5), (5,3)
    assert overlap_area(turned, at(4.5, 4.5, 0.5)) == pytest.approx(1.0)
    assert overlap_area(turned, at(5.5, 5.5, 0.5)) == pytest.approx(0.0)


def _corners(sx: float, sy: float, x: float, y: float, yaw: float) -> list[tuple[float, float]]:
    c, s = math.cos(yaw), math.sin(yaw)
    return [
        (x + c * px - s * py, y + s * px + c * py)
        for px, py in ((-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2))
    ]


def _clip_area(subject: list[tuple[float, float]], clip: list[tuple[float, float]]) -> float:
    """Sutherland-Hodgman: the area of two convex counter-clockwise polygons' intersection."""
    out = subject
    for k in range(len(clip)):
        (ax, ay), (bx, by) = clip[k], clip[(k + 1) % len(clip)]
        pts, out = out, []
        for j in range(len(pts)):
            p, q = pts[j], pts[(j + 1) % len(pts)]
            # > 0: left of the clip edge a -> b, i.e. inside a counter-clockwise polygon
            fp = (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax)
            fq = (bx - ax) * (q[1] - ay) - (by - ay) * (q[0] - ax)
            if fp >= 0:
                out.append(p)
            if (fp >= 0) != (fq >= 0):
                t = fp / (fp - fq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if not out:
            return 0.0
    return (
        abs(
            sum(
                out[i][0] * out[(i + 1) % len(out)][1] - out[(i + 1) % len(out)][0] * out[i][1] for i in range(len(out))
            )
        )
        / 2
    )


def test_overlap_area_of_random_turned_boxes() -> None:
    rng = random.Random(7)
    yaws = [0.0, math.pi / 2, math.pi, -math.pi / 2, 3 * math.pi / 2]
    checked = nonzero = 0
    for _ in range(600):
        boxes = []
        for _ in range(2):
            sx, sy = rng.uniform(0.2, 3), rng.uniform(0.2, 3)
            x, y = rng.uniform(0, 3), rng.uniform(0, 3)
            yaw = rng.choice(yaws) if rng.random() < 0.4 else rng.uniform(-4, 4)
            boxes.append((sx, sy, x, y, yaw))
        (a, b) = (Placed(Shape.make_box(sx, sy, 1), Pose(x, y, 0.5, yaw)) for sx, sy, x, y, yaw in boxes)
        pa, pb = (_corners(*bx) for bx in boxes)
        mine = _clip_area(pa, pb)
        ref = Polygon(pa).intersection(Polygon(pb)).area
        got = overlap_area(a, b)
        assert got == pytest.approx(mine, abs=1e-9) and got == pytest.approx(ref, abs=1e-9)
        assert overlap_area(b, a) == pytest.approx(got, abs=1e-12)
        assert footprints_overlap(a, b) == (mine > EPS) or abs(mine - EPS) < 1e-9
        checked += 1
        nonzero += mine > 0
    assert checked == 600 and nonzero > 150


def test_candidate_pairs_miss_no_overlapping_pair() -> None:
    rng = random.Random(3)
    items = [at(rng.uniform(0, 6), rng.uniform(0, 6), 0.5, rng.uniform(0, 3)) for _ in range(40)]
    others = [at(rng.uniform(0, 6), rng.uniform(0, 6), 0.5) for _ in range(40)]
    pairs = set(candidate_pairs(items, others))
    for i, a in enumerate(items):
        for j, b in enumerate(others):
            if overlap_area(a, b) > 0:
                assert (i, j) in pairs
