"""Random piles: unit cubes dropped at random (x, y) in a 5 x 5 region, stacking on what they overlap.

Cube centers are drawn uniformly in [0, 5] x [0, 5] (cube side 1), as the paper
code does (side 0.6, centers in [0, 3]). A cube whose pose would not be stable is
drawn again. Until the physics issue (#4) brings the shared physical checker,
"stable" is a center-over-support test: the cube's center must lie inside the
convex hull of its contact area with what it rests on.
"""

from __future__ import annotations

import random

from ..model.geometry import Placed, Pose, Shape, candidate_pairs, footprints_overlap, rests_on
from ..model.instance import Instance
from .layout import build, check_layout, shift_clear

REGION = 5.0
SIDE = 1.0
MAX_TRIES = 100
TRIES_PER_CUBE = 1000


def _drop(shape: Shape, rng: random.Random, n: int) -> list[Placed] | None:
    """Drop ``n`` cubes one after another; a cube whose pose would be unstable is drawn again."""
    placed: list[Placed] = []
    for _ in range(n):
        for _ in range(TRIES_PER_CUBE):
            x = round(rng.uniform(0.0, REGION), 6)
            y = round(rng.uniform(0.0, REGION), 6)
            probe = Placed(shape, Pose(x, y, SIDE / 2))
            top = max((p.top for p in placed if footprints_overlap(probe, p)), default=0.0)
            cube = Placed(shape, Pose(x, y, top + SIDE / 2))
            if com_stable(placed + [cube], only=len(placed)):
                placed.append(cube)
                break
        else:
            return None
    return placed


def com_stable(placed: list[Placed], only: int | None = None) -> bool:
    """Each cube's center lies inside the convex hull of its contact area with what it rests on.

    A stand-in for the physical checker (issue #4): it ignores loads from above.
    With ``only``, just that object is tested.
    """
    from shapely.geometry import Point, Polygon
    from shapely.ops import unary_union

    n = len(placed)
    below: list[list[int]] = [[] for _ in range(n)]
    for i, j in candidate_pairs(placed, placed):
        if i != j and rests_on(placed[i], placed[j]):
            below[i].append(j)
    for i in range(n) if only is None else (only,):
        if not below[i]:
            continue
        contact = unary_union([Polygon(placed[i].polygon).intersection(Polygon(placed[j].polygon)) for j in below[i]])
        if not contact.convex_hull.buffer(-1e-3).contains(Point(placed[i].pose.x, placed[i].pose.y)):
            return False
    return True


def random_pile(objects: int, layout: str = "in-place", seed: int = 0) -> Instance:
    """``objects`` unit cubes; the goal is an independent random pile (same region, or set apart)."""
    if objects < 1:
        raise ValueError(f"objects must be >= 1, got {objects}")
    check_layout(layout)
    rng = random.Random(f"random-pile-{objects}-{layout}-{seed}")
    shape = Shape.make_box(SIDE, SIDE, SIDE)
    piles = []
    for _ in range(2):
        for _ in range(MAX_TRIES):
            pile = _drop(shape, rng, objects)
            if pile is not None:
                piles.append(pile)
                break
        else:
            raise RuntimeError(f"no stable pile of {objects} cubes found in {MAX_TRIES} tries")
    starts = [p.pose for p in piles[0]]
    goals = [p.pose for p in piles[1]]
    if layout == "disjoint":
        goals = shift_clear(starts, goals, SIDE)
    name = f"random-pile-n{objects}-{layout}-s{seed}"
    # the goal pile's drop order is already random, so the identity labelling is a random one
    return build(name, shape, starts, goals, rng)
