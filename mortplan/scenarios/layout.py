"""Turning one arrangement into an instance: the same poses with labels permuted, or set apart."""

from __future__ import annotations

import random

from ..model.geometry import Pose, Shape
from ..model.instance import Instance, MortObject


def check_layout(layout: str) -> None:
    if layout not in ("in-place", "disjoint"):
        raise ValueError(f"layout must be 'in-place' or 'disjoint', got {layout!r}")


def shift_clear(starts: list[Pose], goals: list[Pose], size: float) -> list[Pose]:
    """Move ``goals`` along +x so that the goal region lies apart from the start region by one object."""
    gap = max(p.x for p in starts) - min(p.x for p in goals) + 2 * size
    return [Pose(p.x + gap, p.y, p.z, p.yaw) for p in goals]


def build(
    name: str,
    shape: Shape,
    starts: list[Pose],
    goals: list[Pose],
    rng: random.Random,
) -> Instance:
    """Objects o0..o{n-1} at ``starts``, sent to a random permutation of ``goals``."""
    n = len(starts)
    perm = list(range(n))
    rng.shuffle(perm)
    objs = tuple(MortObject(f"o{k}", shape, starts[k], goals[perm[k]]) for k in range(n))
    return Instance(name, objs)
