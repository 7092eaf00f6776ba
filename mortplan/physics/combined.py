"""The combined checker: the static LP answers what it answers reliably, pybullet the rest.

What is trusted (decided by the cross-validation run, docs/benchmarks.md):

* arrangements with **side contacts** (blocks touching face to face) -> pybullet decides:
  there the LP may assume a squeeze that a simulation starting at rest does not produce,
  and it misses the wedging of two blocks that tip into each other (in the
  cross-validation all its disagreements with side contacts are "unstable" verdicts on
  friction-held pairs that pybullet keeps up);
* static says **unstable** -> unstable, no simulation;
* static says **stable** with support margin >= :data:`TRUST_MARGIN` -> stable;
* static says stable with a smaller margin -> pybullet decides;
* at a positive tilt, static **stable** (no side contacts) -> stable whatever its margin:
  standing under every tilted gravity is itself the margin, and stricter than pybullet's
  tilted verdict on the cross-validation set (docs/benchmarks.md). pybullet, when asked,
  simulates first the direction in which the LP found no equilibrium. The planners ask this
  LP with the default test's lowered friction (``mu``,
  :data:`~mortplan.physics.margin.STATIC_MU`): with the simulator's 0.5 it can hold a body
  back by a friction lever no simulation produces, far beyond 2 degrees (docs/physics.md,
  "Why friction 0.2 in the static half").

Whenever pybullet decides, its report is returned. At a positive tilt both halves ask the
tilted question: the LP over the circumscribing gravities (sound for every direction), pybullet
in each of the simulated directions.

``confirmed`` counts the arrangements pybullet was asked about. With ``local=True`` (the
planners' ``--stability pybullet``) pybullet simulates only the frame of a move from an
arrangement this checker already found stable (:mod:`mortplan.physics.local`); without it,
the whole pile (the referee of ``validate --physics``).
"""

from __future__ import annotations

from ..model.geometry import Placed
from ..model.instance import Instance, Loc
from .base import StabilityChecker, StabilityReport
from .bullet import BulletChecker
from .local import LocalBulletChecker
from .static import StaticChecker
from .tilt import check_tilt
from .tree import MU

#: a static "stable" with at least this support margin (and no side contacts) is trusted
TRUST_MARGIN = 0.05


class CombinedChecker(StabilityChecker):
    """Static pre-filter, pybullet confirmation (see the module docstring)."""

    name = "combined"

    def __init__(
        self,
        trust_margin: float = TRUST_MARGIN,
        confirm_unstable: bool = False,
        tilt: float = 0.0,
        local: bool = False,
        mu: float = MU,
    ) -> None:
        super().__init__()
        self.trust_margin = trust_margin
        self.confirm_unstable = confirm_unstable
        self.tilt = check_tilt(tilt, "tilt")
        self.static = StaticChecker(with_margin=True, tilt=tilt, mu=mu)
        self.bullet = LocalBulletChecker.following(self, tilt=tilt) if local else BulletChecker(tilt=tilt)
        self.confirmed = 0

    def close(self) -> None:
        self.bullet.close()

    @property
    def stats(self) -> dict[str, object]:
        out = {**super().stats, "confirmed": self.confirmed, "pybullet_s": self.bullet.time_s}
        if isinstance(self.bullet, LocalBulletChecker):  # how many confirmations simulated a frame, the whole pile
            out.update(pybullet_local=self.bullet.local, pybullet_whole=self.bullet.whole)
        if self.bullet.fast:  # simulations run again as multibodies (bullet.py, ``fast``)
            out.update(pybullet_fast_fallbacks=self.bullet.fallbacks)
        return out

    def _static_answer(self, eq, side: bool) -> bool | None:
        """The static verdict when it is trusted (module docstring), else None."""
        if side:
            return None
        if not eq.stable and not self.confirm_unstable:
            return False
        if eq.stable and (self.tilt > 0 or eq.margin >= self.trust_margin):
            return True
        return None

    def _cheap(self, instance: Instance, items: tuple[tuple[int, Loc], ...]) -> bool | None:
        placed = [instance.objects[i].placed(loc) for i, loc in items]
        return self._static_answer(*self.static.equilibrium_of(placed, instance, items))

    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        eq, side = self.static.equilibrium_of(placed, instance, items)
        answer = self._static_answer(eq, side)
        if answer is False:
            return StabilityReport(False, tuple(ids[k] for k in eq.unstable), 0.0, 0.0)
        if answer:
            return StabilityReport(True, (), 0.0, eq.margin)
        self.confirmed += 1
        first = 0
        if self.tilt > 0 and not eq.stable:
            first = self.static.failing_direction(placed, instance, items, eq.unstable) or 0
        if isinstance(self.bullet, LocalBulletChecker) and instance is not None and items is not None:
            rep = self.bullet.check_arrangement(instance, items, placed, ids, first)
        else:
            rep = self.bullet.check_placed(placed, ids, first)
        return StabilityReport(rep.stable, rep.moved, rep.max_drift, eq.margin)
