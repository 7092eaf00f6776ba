"""Random piles: unit cubes dropped at random (x, y) in a 5 x 5 region, stacking on what they overlap.

Cube centers are drawn uniformly in [0, 5] x [0, 5] (cube side 1), as the paper
code does (side 0.6, centers in [0, 3]). A cube whose pose would leave the pile
unstable is drawn again. "Stable" is the shared static checker
(:mod:`mortplan.physics.static`, rigid-block equilibrium LP), judged on the group of
touching cubes that the new cube joins: the rest of the pile was stable before and
has not changed. The static checker agrees with the pybullet checker on the
cross-validation set (docs/benchmarks.md) and is fast enough to draw 40-cube piles in
well under a second; a pybullet pass per drawn cube would take minutes.
"""

from __future__ import annotations

import random

from ..model.geometry import Placed, Pose, Shape, footprints_overlap
from ..model.instance import Instance
from .layout import build, check_layout, shift_clear
from .naming import scenario_name

REGION = 5.0
SIDE = 1.0
MAX_TRIES = 100
TRIES_PER_CUBE = 1000


def _drop(shape: Shape, rng: random.Random, n: int) -> list[Placed] | None:
    """Drop ``n`` cubes one after another; a cube that would make the pile unstable is drawn again."""
    from ..physics.contacts import pair_contact, table_contact
    from ..physics.static import equilibrium

    placed: list[Placed] = []
    cs = []  # the contacts of the pile so far
    for _ in range(n):
        k = len(placed)
        for _ in range(TRIES_PER_CUBE):
            x = round(rng.uniform(0.0, REGION), 6)
            y = round(rng.uniform(0.0, REGION), 6)
            probe = Placed(shape, Pose(x, y, SIDE / 2))
            top = max((p.top for p in placed if footprints_overlap(probe, p)), default=0.0)
            cube = Placed(shape, Pose(x, y, top + SIDE / 2))
            new = [c for c in [table_contact(k, cube)] if c is not None]
            new += [c for j, p in enumerate(placed) if (c := pair_contact(k, cube, j, p)) is not None]
            if equilibrium(placed + [cube], cs + new, focus=k).stable:
                placed.append(cube)
                cs += new
                break
        else:
            return None
    return placed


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
    name = scenario_name("random-pile", objects, layout, seed)
    # the goal pile's drop order is already random, so the identity labelling is a random one
    return build(name, shape, starts, goals, rng)
