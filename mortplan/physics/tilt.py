"""The tilt margin: gravity turned by an angle towards any horizontal direction.

An arrangement is *stable at tilt* θ when it stays in equilibrium with gravity turned by
θ degrees towards **any** horizontal direction (every direction at once is the question a
robot's pile asks: placements are off by millimetres and the table is not level). θ = 0 is
plain gravity.

Both checkers reduce "every direction" to finitely many gravity vectors, in two ways:

* :func:`simulated_gravities`: ``k`` directions at exactly θ, for pybullet, which can only
  try some (8 by default, at the same azimuths as the static LP's octagon below);
* :func:`circumscribing_gravities`: ``k`` directions at the *larger* tilt
  ``atan(tan θ / cos(π / k))``, for the static LP. Scaled to a unit vertical part, these
  ``k`` vectors are the corners of a regular k-gon that circumscribes the circle of radius
  ``tan θ`` traced by every gravity vector at tilt θ. The gravity vectors the LP can balance
  form a convex cone (the loads are linear in gravity, and the contact forces that balance
  two loads add up to forces that balance their sum), so balancing the k corners proves
  balance for every vector in their cone: every direction at every tilt up to θ, plain
  gravity included. Sound, not fooled between sampled directions, and conservative by the
  factor ``1 / cos(π / k)`` on tan θ (8 % for k = 8).
"""

from __future__ import annotations

import math

from ..model.settings import DEFAULT_TILT, check_tilt

#: how many gravity directions the static LP and pybullet try at a positive tilt
DIRECTIONS = 8

Vector = tuple[float, float, float]

__all__ = ["DEFAULT_TILT", "DIRECTIONS", "Vector", "check_tilt", "circumscribing_gravities", "simulated_gravities"]


def _ring(tilt_rad: float, k: int) -> tuple[Vector, ...]:
    s, c = math.sin(tilt_rad), math.cos(tilt_rad)
    return tuple((s * math.cos(2 * math.pi * j / k), s * math.sin(2 * math.pi * j / k), -c) for j in range(k))


def simulated_gravities(tilt: float, k: int = DIRECTIONS) -> tuple[Vector, ...]:
    """Unit gravity vectors to simulate: straight down at tilt 0, else ``k`` directions at ``tilt``."""
    if tilt <= 0:
        return ((0.0, 0.0, -1.0),)
    return _ring(math.radians(tilt), k)


def circumscribing_gravities(tilt: float, k: int = DIRECTIONS) -> tuple[Vector, ...]:
    """Unit gravity vectors whose cone contains every gravity at tilt <= ``tilt`` (module docstring)."""
    if tilt <= 0:
        return ((0.0, 0.0, -1.0),)
    wide = math.atan(math.tan(math.radians(tilt)) / math.cos(math.pi / k))
    return _ring(wide, k)
