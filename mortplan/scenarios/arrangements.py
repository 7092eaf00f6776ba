"""Seeded arrangements of the kind planners ask the stability checkers about.

They cross-validate the checkers against each other (docs/physics.md; the tests and
``benchmarks/physics_crossval.py``), drawn from seeded random piles in six families:

* ``removal``: a random pile (start or goal side of an in-place instance) after a
  random number of legal removals from the top (the prefixes of a plan's first half);
* ``walk``: an in-place random-pile instance after a random walk of legal moves of the
  rules engine (start and goal objects mixed, as in the middle of a plan);
* ``supported``: a random pile with a random subset of cubes taken away, and then
  every cube that no longer rests on anything (the hard cases: an overhang loses its
  counterweight or one of its supports);
* ``subset``: a random pile with a random subset of cubes taken away, floating cubes
  included (the easy unstable cases);
* ``mixed``: boxes of several sizes and yaws and convex polygon prisms, each dropped
  where its own center lies over what it lands on (loads from above ignored, so some
  piles are unstable), then thinned like ``removal`` or ``supported``;
* ``leaning``: the paper's Fig. 3 situation with random sizes and offsets: two blocks on
  two bases lean towards each other and touch face to face (side contacts), sometimes
  with a block added on top or one of the four taken away.

>>> a = arrangements(12, seed=3, sizes=(4, 6))
>>> len(a), [s.source for s in a] == [s.source for s in arrangements(12, seed=3, sizes=(4, 6))]
(12, True)
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from ..model.geometry import Placed, Pose, Shape, footprints_overlap, is_above, on_table, rests_on
from ..model.instance import Instance, Loc

FAMILIES = (
    ("removal", 0.23),
    ("walk", 0.18),
    ("supported", 0.23),
    ("subset", 0.08),
    ("mixed", 0.18),
    ("leaning", 0.1),
)


@dataclass(frozen=True)
class Sample:
    """One arrangement to judge, with where it came from."""

    family: str
    source: str
    placed: tuple[Placed, ...]


def _top_removals(placed: list[Placed], k: int, rng: random.Random) -> list[Placed]:
    """Remove ``k`` objects one by one, each with nothing above it (a legal removal order)."""
    left = list(placed)
    for _ in range(min(k, len(left) - 1)):
        free = [i for i, p in enumerate(left) if not any(j != i and is_above(q, p) for j, q in enumerate(left))]
        left.pop(rng.choice(free))
    return left


def _supported(placed: list[Placed]) -> list[Placed]:
    """Drop, repeatedly, every object that is neither on the table nor resting on another."""
    left = list(placed)
    while True:
        keep = [p for p in left if on_table(p) or any(q is not p and rests_on(p, q) for q in left)]
        if len(keep) == len(left):
            return left
        left = keep


def _walk(instance: Instance, steps: int, rng: random.Random) -> list[Placed]:
    """The table after a random walk of ``steps`` legal moves (goal moves preferred)."""
    from ..graphs import dependencies
    from ..rules import apply_move

    deps = dependencies(instance)
    state = deps.initial_locs()
    for _ in range(steps):
        move = random_move(deps, state, rng)
        if move is None:
            break
        state = apply_move(state, *move)
    return [o.placed(loc) for o, loc in zip(instance.objects, state) if loc is not Loc.BUFFER]


def random_move(deps, state: tuple[Loc, ...], rng: random.Random) -> tuple[int, Loc] | None:
    """A random legal move ``(object, destination)`` from ``state`` (goal moves preferred), or None."""
    from ..rules import move_error

    legal = [
        (i, dst)
        for i in range(len(state))
        for dst in (Loc.GOAL, Loc.BUFFER)
        if dst is not state[i] and move_error(deps, state, i, state[i], dst) is None
    ]
    if not legal:
        return None
    to_goal = [m for m in legal if m[1] is Loc.GOAL]
    return rng.choice(to_goal if to_goal and rng.random() < 0.6 else legal)


_BOXES = ((1.0, 1.0, 1.0), (2.0, 1.0, 0.5), (1.5, 1.0, 1.0), (0.8, 0.8, 0.5), (3.0, 0.6, 0.4))
_PRISMS = (
    ((0.0, 0.0), (1.2, 0.0), (0.0, 1.2)),
    ((0.5, 0.0), (0.25, 0.433), (-0.25, 0.433), (-0.5, 0.0), (-0.25, -0.433), (0.25, -0.433)),
    ((-0.9, -0.3), (0.9, -0.3), (0.4, 0.4), (-0.4, 0.4)),
)


def _center_supported(p: Placed, below: list[Placed]) -> bool:
    """p's own centroid lies inside the convex hull of where it touches what it rests on."""
    from ..physics.contacts import _hull, footprint_overlap
    from ..physics.static import centroid

    if on_table(p):
        return True
    hull = _hull([xy for q in below if rests_on(p, q) for xy in footprint_overlap(p, q)])
    cx, cy, _ = centroid(p)
    return len(hull) >= 3 and all(
        (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]) > 1e-9 for a, b in zip(hull, hull[1:] + hull[:1])
    )


def _mixed_pile(n: int, rng: random.Random) -> list[Placed]:
    """Boxes and convex prisms of several sizes and yaws, each dropped where its center is supported."""
    region = 1.0 + 0.6 * math.sqrt(n)
    placed: list[Placed] = []
    for _ in range(n):
        if rng.random() < 0.3:
            sh = Shape.make_prism(rng.choice(_PRISMS), rng.choice((0.4, 0.6)))
        else:
            sh = Shape.make_box(*rng.choice(_BOXES))
        for _ in range(50):
            yaw = rng.choice((0.0, 0.0, math.pi / 2, math.pi / 6, round(rng.uniform(0, math.pi), 4)))
            x, y = round(rng.uniform(0, region), 4), round(rng.uniform(0, region), 4)
            probe = Placed(sh, Pose(x, y, sh.height / 2, yaw))
            top = max((p.top for p in placed if footprints_overlap(probe, p)), default=0.0)
            new = Placed(sh, Pose(x, y, top + sh.height / 2, yaw))
            if _center_supported(new, placed):
                placed.append(new)
                break
    return placed


def _q(x: float) -> float:
    """Round to a multiple of 1/64, so that faces meant to touch touch exactly."""
    return round(x * 64) / 64


def _leaning(rng: random.Random) -> tuple[list[Placed], str]:
    """Two bases, two blocks leaning over their inner edges by eL, eR and touching face to face."""
    e_l, e_r = _q(rng.uniform(-0.3, 0.45)), _q(rng.uniform(-0.3, 0.45))
    h_l, h_r = rng.choice((0.5, 1.0, 1.5)), rng.choice((0.5, 1.0, 1.5))
    x_l, x_r = _q(rng.uniform(-0.3, 0.3)), _q(rng.uniform(-0.3, 0.3))
    base = Shape.make_box(1.0, 1.0, 1.0)
    y_l = 0.5 + e_l  # the left block's center lies e_l past its base's edge at y = 0.5
    y_r = y_l + 1.0  # faces touch at y_l + 0.5
    y_rb = y_r + e_r + 0.5
    placed = [
        Placed(base, Pose(0.0, 0.0, 0.5)),
        Placed(base, Pose(0.0, y_rb, 0.5)),
        Placed(Shape.make_box(1.0, 1.0, h_l), Pose(x_l, y_l, 1.0 + h_l / 2)),
        Placed(Shape.make_box(1.0, 1.0, h_r), Pose(x_r, y_r, 1.0 + h_r / 2)),
    ]
    what = f"leaning e=({e_l},{e_r}) h=({h_l},{h_r})"
    u = rng.random()
    if u < 0.3:
        k = rng.randrange(4)
        placed.pop(k)
        what += f" without {k}"
    elif u < 0.6:
        k = rng.choice((2, 3))
        top = placed[k]
        dy = _q(rng.uniform(-0.5, 0.5))
        probe = Placed(base, Pose(top.pose.x, top.pose.y + dy, 0.5))
        z = max(p.top for p in placed if footprints_overlap(probe, p))  # dropped: lands on the higher one
        placed.append(Placed(base, Pose(top.pose.x, top.pose.y + dy, z + 0.5)))
        what += f" +cube over {k} at {dy}"
    return placed, what


def arrangements(count: int, seed: int = 0, sizes: tuple[int, int] = (5, 40)) -> list[Sample]:
    """``count`` seeded arrangements, mixed over :data:`FAMILIES` (deterministic).

    They are drawn from ``max(4, count // 20)`` random piles of ``sizes`` cubes (and
    mixed piles of 3 to 16 objects).
    """
    from .random_pile import random_pile

    rng = random.Random(f"crossval-{seed}")
    pool_size = max(4, count // 20)
    pool = [random_pile(rng.randint(*sizes), "in-place", 1000 * seed + k) for k in range(pool_size)]
    names, weights = zip(*FAMILIES)
    out = []
    for _ in range(count):
        family = rng.choices(names, weights)[0]
        inst = rng.choice(pool)
        side = rng.choice(("start", "goal"))
        pile = [o.at_start if side == "start" else o.at_goal for o in inst.objects]
        n = len(pile)
        if family == "removal":
            k = rng.randint(1, n - 1)
            placed, source = _top_removals(pile, k, rng), f"{inst.name}:{side}:remove{k}"
        elif family == "walk":
            k = rng.randint(1, 2 * n)
            placed, source = _walk(inst, k, rng), f"{inst.name}:walk{k}"
        elif family in ("subset", "supported"):
            p = rng.uniform(0.05, 0.5)
            placed = [q for q in pile if rng.random() >= p]
            if family == "supported":
                placed = _supported(placed)
            placed = placed or pile[:1]
            source = f"{inst.name}:{side}:{family}{p:.2f}"
        elif family == "leaning":
            placed, source = _leaning(rng)
        else:
            m = rng.randint(3, 16)
            pile = _mixed_pile(m, rng)
            if rng.random() < 0.5:
                k = rng.randint(0, len(pile) - 1)
                placed, source = _top_removals(pile, k, rng), f"mixed{m}:remove{k}"
            else:
                p = rng.uniform(0.0, 0.4)
                placed = _supported([q for q in pile if rng.random() >= p]) or pile[:1]
                source = f"mixed{m}:supported{p:.2f}"
        out.append(Sample(family, source, tuple(placed)))
    return out
