"""Physical stability of arrangements: a pybullet simulation, a static LP, and both combined.

Every checker implements :class:`StabilityChecker`; get one by name with
:func:`make_checker` and use it as a context manager. See docs/physics.md.
"""

from __future__ import annotations

from .base import StabilityChecker, StabilityReport, table_key
from .replay import Replay, replay

#: the checker names :func:`make_checker` accepts
CHECKERS = ("static", "pybullet", "combined")


def make_checker(mode: str, **options: object) -> StabilityChecker:
    """A new checker: ``"static"`` (LP), ``"pybullet"`` (simulation) or ``"combined"``."""
    if mode == "static":
        from .static import StaticChecker

        return StaticChecker(**options)  # type: ignore[arg-type]
    if mode == "pybullet":
        from .bullet import BulletChecker

        return BulletChecker(**options)  # type: ignore[arg-type]
    if mode == "combined":
        from .combined import CombinedChecker

        return CombinedChecker(**options)  # type: ignore[arg-type]
    raise ValueError(f"unknown stability checker {mode!r}, expected one of {', '.join(CHECKERS)}")


__all__ = ["CHECKERS", "Replay", "StabilityChecker", "StabilityReport", "make_checker", "replay", "table_key"]
