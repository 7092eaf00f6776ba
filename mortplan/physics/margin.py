"""The default stability test: a static tilt margin, or pybullet in both referee settings.

An arrangement passes when

* the static checker proves it stable at tilt :data:`~mortplan.physics.tilt.DEFAULT_TILT`
  (every gravity turned up to that far towards any direction; sound, docs/physics.md) with the
  LP's friction lowered to :data:`STATIC_MU` and no side contacts, or, failing that,
* it stands in pure whole-pile pybullet in **both** referee settings
  (:data:`~mortplan.physics.bullet.REFEREE_SETTINGS`: pybullet's own 1/240 s, 50 iterations,
  friction 0.8, tried first because it is cheaper and softer; then ours, 1/480 s, 100
  iterations, friction 0.5), at plain gravity.

Why not one fixed tilt: measured on the paper code's 40-object piles (docs/physics.md, "The
default margin"), no angle both excludes the knife-edge of ``upstream-rp40-5`` (tilted pybullet holds it at
0.25 degree) and keeps the ends of every pile that stands in both settings feasible (every
candidate from 0.25 degree refuses some). Why 0.5 degree for the static half: on a sweep of ledges
it is the smallest candidate whose every "stable" stands in both settings (0.25 accepted 4 that
fall at pybullet's own step). Why friction 0.2 there: with the simulator's 0.5 the LP held up a
knife-edge of ``upstream-rp40-10-disjoint`` by a friction lever (a body on several supports
holding another's top back beyond its tipping edge), up to 3 degrees of tilt, which pybullet's
own step drops; measured on every group of touching objects the planners met on the target
piles (``benchmarks/margin_rules.py``), friction 0.2 at 0.5 degree accepts none that
falls in either setting. A knife-edge
falls in the softer referee setting, so it is refused either way; an arrangement that only an
ideal rigid body would hold is refused unless it stands in two different simulations. Every
arrangement the pybullet half accepts stands in both settings by construction; what the static
half accepts has a proven margin of that many degrees.

With ``local=True`` (what the planners get, :func:`mortplan.physics.checker_for`) each
referee setting simulates only the frame of a move from an arrangement this checker already
passed (:mod:`mortplan.physics.local`; the whole pile when none is known); without it, the
whole pile (``make_checker("margin")``, the referee of ``validate --physics`` and the
benchmarks). The whole-pile verdict is a fixed predicate of the arrangement, so the SIPP proof
("optimal among the plans whose every arrangement passes", docs/algorithms.md) is the same
proof as for any other checker; the local one equals it wherever the frame has no fixed body
and agreed with it on every cross-validated question elsewhere (docs/physics.md, "Local
simulation").
"""

from __future__ import annotations

import time

from ..model.geometry import Placed
from ..model.instance import Instance, Loc
from .base import StabilityChecker, StabilityReport, notify
from .bullet import REFEREE_SETTINGS, BulletChecker
from .local import LocalBulletChecker
from .static import StaticChecker
from .tilt import DEFAULT_TILT, check_tilt

#: the referee settings in the order the pybullet half tries them (cheapest and softest first)
ORDER = ("pybullet-default", "mortplan")
#: the friction coefficient of the static half's LP: enough to carry gravity tilted by the margin
#: (tan 0.54 degrees = 0.0094 per unit of weight), too little for a body braced on several
#: supports to hold another back by the friction on its face (the lever the simulations do not
#: produce; docs/physics.md, "The default margin", chose it from measurement)
STATIC_MU = 0.2


class MarginChecker(StabilityChecker):
    """Static stability at ``static_tilt`` degrees of tilt with friction ``mu``, else pybullet in both
    referee settings."""

    name = "margin"

    def __init__(self, static_tilt: float = DEFAULT_TILT, local: bool = False, mu: float = STATIC_MU) -> None:
        super().__init__()
        #: the static half's tilt (degrees); the checker's own question has no single tilt (``tilt`` = 0)
        self.static_tilt = check_tilt(static_tilt, "static_tilt")
        self.static = StaticChecker(tilt=self.static_tilt, mu=mu)
        self.local = local
        if local:  # what this checker passed counts as known to stand
            self.referees: tuple[BulletChecker, ...] = tuple(
                LocalBulletChecker.following(self, **REFEREE_SETTINGS[n]) for n in ORDER  # type: ignore[arg-type]
            )
        else:
            self.referees = tuple(BulletChecker(**REFEREE_SETTINGS[n]) for n in ORDER)  # type: ignore[arg-type]
        self.confirmed = 0

    def close(self) -> None:
        for b in self.referees:
            b.close()

    @property
    def stats(self) -> dict[str, object]:
        out = {**super().stats, "confirmed": self.confirmed, "pybullet_s": sum(b.time_s for b in self.referees)}
        if self.local:  # frames and whole piles judged, parts simulated and reused, over both settings
            names = (("local", "local"), ("whole", "whole"), ("parts", "simulated_parts"), ("part_hits", "part_hits"))
            for key, attr in names:
                out[f"pybullet_{key}"] = sum(getattr(b, attr) for b in self.referees)
        return out

    def _certified(self, placed: list[Placed], instance: Instance | None, items) -> bool:
        """The static half: stable at the margin, no side contacts (looked for first: with one,
        the LP need not run)."""
        if self.static.has_side_contact(placed, instance, items):
            ok = False
        else:
            eq, _ = self.static.equilibrium_of(placed, instance, items)
            ok = eq.stable
        notify("certify", self, instance=instance, items=items, placed=tuple(placed), report=StabilityReport(ok))
        return ok

    def _cheap(self, instance: Instance, items: tuple[tuple[int, Loc], ...]) -> bool | None:
        placed = [instance.objects[i].placed(loc) for i, loc in items]
        return True if self._certified(placed, instance, items) else None

    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        if self._certified(placed, instance, items):
            return StabilityReport(True, (), 0.0, None)
        self.confirmed += 1
        t0 = time.perf_counter()
        rep = StabilityReport(True)
        for b in self.referees:
            if isinstance(b, LocalBulletChecker) and instance is not None and items is not None:
                rep = b.check_arrangement(instance, items, placed, ids)
            else:
                rep = b.check_placed(placed, ids)
            if not rep.stable:
                break
        seconds = time.perf_counter() - t0
        notify("confirmed", self, instance=instance, items=items, placed=tuple(placed), report=rep, seconds=seconds)
        return rep
