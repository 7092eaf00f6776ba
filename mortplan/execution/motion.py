"""Timing of point-to-point joint motions under velocity and acceleration limits.

A segment moves every joint along a straight line in joint space, from rest to rest.
Each joint alone would follow a trapezoidal velocity profile (accelerate at its limit,
cruise at its limit, brake at its limit; a triangle when the distance is too short to
reach the cruise speed). The segment lasts as long as its slowest joint; the others are
slowed to finish together, so every joint stays within its own limits. This is what a
robot controller's synchronized PTP motion does, and it makes execution time a number
of seconds that depends on how far each joint turns, not a count of moves.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def joint_time(distance: float, v_max: float, a_max: float) -> float:
    """Rest-to-rest time of one joint over ``distance`` (rad) with a trapezoidal profile."""
    d = abs(distance)
    if d == 0.0:
        return 0.0
    if d <= v_max * v_max / a_max:  # triangle: the cruise speed is never reached
        return 2.0 * math.sqrt(d / a_max)
    return d / v_max + v_max / a_max


def segment_time(
    q0: Sequence[float], q1: Sequence[float], v_max: Sequence[float], a_max: Sequence[float], speed: float
) -> float:
    """Duration of the synchronized joint-space motion q0 -> q1.

    ``speed`` in (0, 1] scales the published limits: velocities by ``speed`` and
    accelerations by ``speed`` squared, so the same motion takes 1 / speed as long.
    """
    return max(
        (joint_time(b - a, v * speed, acc * speed * speed) for a, b, v, acc in zip(q0, q1, v_max, a_max)),
        default=0.0,
    )


def interpolate(q0: Sequence[float], q1: Sequence[float], max_step: float) -> list[tuple[float, ...]]:
    """Configurations along the joint-space line q0 -> q1, no joint turning more than ``max_step``
    between two of them; both ends included."""
    span = max((abs(b - a) for a, b in zip(q0, q1)), default=0.0)
    n = max(1, math.ceil(span / max_step))
    return [tuple(a + (b - a) * k / n for a, b in zip(q0, q1)) for k in range(n + 1)]


def path_time(
    qs: Sequence[Sequence[float]], v_max: Sequence[float], a_max: Sequence[float], speed: float
) -> float:
    """Duration of a rest-to-rest motion through the joint configurations ``qs`` (a polyline).

    The arm moves along the polyline with one scalar speed, accelerating and braking in a
    trapezoid; the path speed and acceleration are capped so that on its steepest piece
    no joint exceeds its (``speed``-scaled) limits. For two configurations this is
    :func:`segment_time`. The direction changes at the corners are ignored: the corners of
    the straight-line approaches it is used for are a few milliradians.
    """
    lengths = [math.dist(a, b) for a, b in zip(qs, qs[1:])]
    total = sum(lengths)
    if total == 0.0:
        return 0.0
    v_path = a_path = math.inf
    for (a, b), ell in zip(zip(qs, qs[1:]), lengths):
        if ell == 0.0:
            continue
        for x, y, v, acc in zip(a, b, v_max, a_max):
            slope = abs(y - x) / ell  # joint radians per unit of path
            if slope > 0:
                v_path = min(v_path, v * speed / slope)
                a_path = min(a_path, acc * speed * speed / slope)
    return joint_time(total, v_path, a_path)
