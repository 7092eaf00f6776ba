"""Physical stability of arrangements: a pybullet simulation, a static LP, and both combined.

Every checker implements :class:`StabilityChecker`; get one by name with
:func:`make_checker`, or for a planner's stability setting with :func:`checker_for`, and use it
as a context manager. See docs/physics.md.
"""

from __future__ import annotations

from ..model.settings import Stability, StabilitySetting
from .base import CheckEvent, StabilityChecker, StabilityReport, observing, table_key
from .replay import Replay, ends_unstable, replay
from .tilt import DEFAULT_TILT

#: the checker names :func:`make_checker` accepts
CHECKERS = ("static", "pybullet", "combined", "margin")


def checker_for(setting: StabilitySetting) -> StabilityChecker:
    """A new checker for a planner's stability setting (mode ``static`` or ``pybullet``).

    ``pybullet`` runs the combined checker with every "unstable" confirmed by pybullet: the
    static LP answers alone only when it finds a stable equilibrium with a clear margin and no
    side contacts (never wrong on the cross-validation set, docs/physics.md); pybullet decides
    everything else, so no plan is refused on the LP's word alone. That keeps the verdicts
    pybullet's while most arrangements of a plan cost milliseconds; pybullet simulates only
    what a move from a stable arrangement can disturb (``local=True``,
    :mod:`mortplan.physics.local`). A tilt (degrees) asks for stability with gravity turned
    that far towards any direction (:mod:`mortplan.physics.tilt`); at a positive tilt the LP's
    friction is the default test's lowered one. The default test (``setting.tilt is None``):
    ``pybullet`` runs the margin checker (:mod:`mortplan.physics.margin`: static at
    :data:`DEFAULT_TILT`, else pybullet in both referee settings), ``static`` the LP at
    :data:`DEFAULT_TILT`.
    """
    mode, tilt = setting.mode, setting.tilt
    if mode is Stability.STATIC:
        return make_checker("static", tilt=DEFAULT_TILT if tilt is None else tilt)
    if mode is Stability.PYBULLET:
        if tilt is None:
            return make_checker("margin", local=True)
        from .margin import STATIC_MU
        from .tree import MU

        mu = STATIC_MU if tilt > 0 else MU  # tilted: the default test's friction, no levers (combined.py)
        return make_checker("combined", confirm_unstable=True, tilt=tilt, local=True, mu=mu)
    raise ValueError(f"stability mode {mode} has no checker")


def make_checker(mode: str, **options: object) -> StabilityChecker:
    """A new checker: ``"static"`` (LP), ``"pybullet"`` (simulation), ``"combined"`` or ``"margin"``.

    ``pybullet``, ``combined`` and ``margin`` simulate the whole pile (the referee) unless ``local=True``."""
    if mode == "static":
        from .static import StaticChecker

        return StaticChecker(**options)  # type: ignore[arg-type]
    if mode == "pybullet":
        from .bullet import BulletChecker
        from .local import LocalBulletChecker

        kind = LocalBulletChecker if options.pop("local", False) else BulletChecker
        return kind(**options)  # type: ignore[arg-type]
    if mode == "combined":
        from .combined import CombinedChecker

        return CombinedChecker(**options)  # type: ignore[arg-type]
    if mode == "margin":
        from .margin import MarginChecker

        return MarginChecker(**options)  # type: ignore[arg-type]
    raise ValueError(f"unknown stability checker {mode!r}, expected one of {', '.join(CHECKERS)}")


__all__ = ["CHECKERS", "DEFAULT_TILT", "CheckEvent", "Replay", "StabilityChecker", "StabilityReport", "checker_for", "ends_unstable", "make_checker", "observing", "replay", "table_key"]
