"""Small random instances for exactness tests, made here (not copied from anywhere).

A mix of the scenario generators and a generator of its own that produces the
situations the paper's ILP gets wrong: objects that stay, overhangs two layers up,
boxes of several sizes and yaws, goals that bury start objects.
"""

from __future__ import annotations

import math
import random

from mortplan.errors import InstanceError
from mortplan.model.geometry import Placed, Pose, Shape, footprints_overlap
from mortplan.model.instance import Instance, MortObject
from mortplan.model.io import check_arrangements
from mortplan.scenarios import pyramid2d, pyramid3d, random_pile


def _drop_pile(shapes: list[Shape], rng: random.Random, region: float, keep: dict[int, Pose]) -> list[Pose]:
    """Drop shapes (those in ``keep`` are pre-placed) at random spots, each landing on what it overlaps."""
    placed: dict[int, Placed] = {k: Placed(shapes[k], p) for k, p in keep.items()}
    order = [k for k in range(len(shapes)) if k not in keep]
    rng.shuffle(order)
    for k in order:
        sh = shapes[k]
        yaw = rng.choice([0.0, 0.0, math.pi / 2, math.pi / 6])
        x, y = round(rng.uniform(0, region), 3), round(rng.uniform(0, region * 0.6), 3)
        probe = Placed(sh, Pose(x, y, sh.height / 2, yaw))
        top = max((p.top for p in placed.values() if footprints_overlap(probe, p)), default=0.0)
        placed[k] = Placed(sh, Pose(x, y, top + sh.height / 2, yaw))
    return [placed[k].pose for k in range(len(shapes))]


def mixed(seed: int, n: int) -> Instance:
    """Random boxes in a small region; the goal keeps a random bottom-closed subset in place."""
    rng = random.Random(f"mixed-{seed}-{n}")
    sizes = [(1, 1, 1), (2, 1, 0.5), (1.5, 1.5, 1), (0.8, 0.8, 0.5)]
    shapes = [Shape.make_box(*rng.choice(sizes)) for _ in range(n)]
    region = 1.2 + 0.5 * n ** 0.5
    while True:
        starts = _drop_pile(shapes, rng, region, {})
        # keep objects in place: those on the table with some probability (the rest drop again)
        keep = {k: starts[k] for k in range(n) if abs(starts[k].z - shapes[k].height / 2) < 1e-9 and rng.random() < 0.4}
        goals = _drop_pile(shapes, rng, region, keep)
        objs = tuple(MortObject(f"b{k}", shapes[k], starts[k], goals[k]) for k in range(n))
        inst = Instance(f"mixed-{seed}-n{n}", objs)
        try:
            check_arrangements(inst)
        except InstanceError:
            continue
        return inst


def small_random(seed: int) -> Instance:
    """One small instance (n <= 9) of a kind chosen by ``seed``."""
    rng = random.Random(seed)
    kind = seed % 6
    layout = rng.choice(["in-place", "disjoint"])
    if kind == 0:
        return pyramid2d(rng.choice([2, 3]), layout, seed)
    if kind == 1:
        return pyramid3d(2, layout, seed)
    if kind == 2:
        return random_pile(rng.randint(3, 8), layout, seed)
    return mixed(seed, rng.randint(3, 7 if kind < 5 else 8))


def _stable(make, tag: str, seed: int, sizes: tuple[int, int], checker) -> Instance:
    """The first instance from ``make(seed', n)`` whose start and goal ``checker`` finds stable."""
    from mortplan.model.instance import Loc

    rng = random.Random(f"{tag}-{seed}")
    for k in range(1000):
        inst = make(seed * 1000 + k, rng.randint(*sizes))
        n = len(inst)
        if checker.check(inst, (Loc.START,) * n).stable and checker.check(inst, (Loc.GOAL,) * n).stable:
            return inst
    raise RuntimeError(f"no stable {tag} instance found")


def stable_small(seed: int, checker) -> Instance:
    """A :func:`mixed` instance (n <= 7) whose start and goal arrangements ``checker`` finds stable:
    boxes of several sizes, overhangs, objects that stay."""
    return _stable(mixed, "stable", seed, (3, 7), checker)


def wall(seed: int, n: int) -> Instance:
    """Cubes dropped along a line (a 2D pile): side contacts and overhangs held by neighbours,
    as in the paper's Fig. 1 and Fig. 3. Arrangements are not checked for stability."""
    rng = random.Random(f"wall-{seed}-{n}")
    shape = Shape.make_box(0.6, 0.6, 0.6)
    length = 0.6 * (1 + 0.5 * n)

    def pile() -> list[Pose]:
        placed: list[Placed] = []
        for _ in range(n):
            y = round(rng.uniform(0, length) / 0.2) * 0.2  # a coarse grid makes side contacts common
            probe = Placed(shape, Pose(0.0, y, 0.3))
            top = max((p.top for p in placed if footprints_overlap(probe, p)), default=0.0)
            placed.append(Placed(shape, Pose(0.0, round(y, 6), round(top + 0.3, 6))))
        return [p.pose for p in placed]

    while True:
        starts, goals = pile(), pile()
        objs = tuple(MortObject(f"w{k}", shape, starts[k], goals[k]) for k in range(n))
        inst = Instance(f"wall-{seed}-n{n}", objs)
        try:
            check_arrangements(inst)
        except InstanceError:
            continue
        return inst


def stable_wall(seed: int, checker) -> Instance:
    """A :func:`wall` (n <= 6) whose start and goal ``checker`` finds stable: intermediate
    arrangements are often unstable, the cases the physics loop is for."""
    return _stable(wall, "stable-wall", seed, (3, 6), checker)


def disjoint_wall(seed: int, n: int) -> Instance:
    """A :func:`wall` whose goal wall stands apart from the start wall (the disjoint layout):
    nothing at a goal ever touches a start, so each side has to stand on its own."""
    base = wall(seed, n)
    objs = tuple(
        MortObject(o.id, o.shape, o.start, Pose(3.0, o.goal.y, o.goal.z, o.goal.yaw)) for o in base.objects
    )
    return Instance(f"disjoint-wall-{seed}-n{n}", objs)


def stable_disjoint_wall(seed: int, checker) -> Instance:
    """A :func:`disjoint_wall` (n <= 7) whose start and goal ``checker`` finds stable."""
    return _stable(disjoint_wall, "stable-disjoint-wall", seed, (3, 7), checker)


def plank_on_cube(name: str, counterweight_y: float, loose: int) -> Instance:
    """A plank P on a cube C at the goal, cube O on one end (y = 1.2) and cube W at
    ``counterweight_y`` on the other; at start W stands on the table with O on it, P and C
    apart; ``loose`` cubes elsewhere, each moving by itself."""
    cube, plank = Shape.make_box(0.6, 0.6, 0.6), Shape.make_box(0.6, 3.0, 0.3)
    objs = [
        MortObject("C", cube, Pose(5, 0, 0.3), Pose(0, 0, 0.3)),
        MortObject("P", plank, Pose(5, 3, 0.15), Pose(0, 0, 0.75)),
        MortObject("W", cube, Pose(5, 8, 0.3), Pose(0, counterweight_y, 1.2)),
        MortObject("O", cube, Pose(5, 8, 0.9), Pose(0, 1.2, 1.2)),
    ]
    objs += [MortObject(f"E{k}", cube, Pose(10, 2 * k, 0.3), Pose(-5, 2 * k, 0.3)) for k in range(loose)]
    inst = Instance(name, tuple(objs))
    check_arrangements(inst)
    return inst


def towers(seed: int, n: int, layout: str = "in-place", pitch: float = 1.0) -> Instance:
    """Unit cubes stacked in the columns of a 3 x 2 grid (start and goal each a random filling):
    tall stacks beside low ones, the case the arm's access is about. ``layout`` ``"disjoint"``
    puts the goal columns 4 pitches beside the start's; a ``pitch`` over 1 leaves gaps between
    the columns (a simulated arm cannot put a block down between two touching ones)."""
    rng = random.Random(f"towers-{seed}-{n}-{layout}")
    shape = Shape.make_box(1.0, 1.0, 1.0)
    cols = [(round(x * pitch, 6), round(y * pitch, 6)) for x in range(3) for y in range(2)]
    dx = 4.0 * pitch if layout == "disjoint" else 0.0

    def fill(shift: float) -> list[Pose]:
        height = {c: 0 for c in cols}
        out = []
        for _ in range(n):
            c = rng.choice(cols)
            out.append(Pose(c[0] + shift, c[1], height[c] + 0.5))
            height[c] += 1
        return out

    starts, goals = fill(0.0), fill(dx)
    rng.shuffle(goals)
    objs = tuple(MortObject(f"t{k}", shape, starts[k], goals[k]) for k in range(n))
    return Instance(f"towers-{layout}-{seed}-n{n}", objs)
