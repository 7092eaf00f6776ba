"""2D and 3D pyramids of unit cubes, as in the paper's evaluation.

Cubes of side 1 sit 1.5 apart (center to center) in a layer, so each upper cube
rests on two (2D) or four (3D) cubes below with a gap between them, as in the
paper code's own pyramids (side 0.6, spacing 0.9).
"""

from __future__ import annotations

import random

from ..model.geometry import Pose, Shape
from ..model.instance import Instance
from .layout import build, check_layout, shift_clear
from .naming import scenario_name

SIDE = 1.0
SPACING = 1.5


def _layers_2d(m: int) -> list[Pose]:
    poses = []
    for layer in range(m):  # layer 0 is the bottom, with m cubes
        for k in range(m - layer):
            poses.append(Pose(SPACING * (k + layer / 2), 0.0, SIDE * (layer + 0.5)))
    return poses


def _layers_3d(m: int) -> list[Pose]:
    poses = []
    for layer in range(m):
        w = m - layer
        for a in range(w):
            for b in range(w):
                poses.append(Pose(SPACING * (a + layer / 2), SPACING * (b + layer / 2), SIDE * (layer + 0.5)))
    return poses


def _pyramid(kind: str, poses: list[Pose], layers: int, layout: str, seed: int) -> Instance:
    if layers < 1:
        raise ValueError(f"layers must be >= 1, got {layers}")
    check_layout(layout)
    rng = random.Random(f"{kind}-{layers}-{layout}-{seed}")
    goals = list(poses) if layout == "in-place" else shift_clear(poses, poses, SIDE)
    name = scenario_name(kind, layers, layout, seed)
    return build(name, Shape.make_box(SIDE, SIDE, SIDE), poses, goals, rng)


def pyramid2d(layers: int, layout: str = "in-place", seed: int = 0) -> Instance:
    """m layers, m - i + 1 cubes in layer i; the goal is the same pyramid with labels permuted."""
    return _pyramid("pyramid2d", _layers_2d(layers), layers, layout, seed)


def pyramid3d(layers: int, layout: str = "in-place", seed: int = 0) -> Instance:
    """m layers, (m - i + 1)^2 cubes in layer i, each upper cube on four below."""
    return _pyramid("pyramid3d", _layers_3d(layers), layers, layout, seed)
