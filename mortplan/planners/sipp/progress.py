"""Anytime progress of the combinatorial solve: one incumbent and one bound over all components.

Components are solved one after another; each reports its own best buffer count and
lower bound. :class:`Progress` adds them up into the plan's move count and bound
(moves = movable objects + buffered objects), keeps the history of improvements for
the plan's stats, and hands every improvement to the user's callback (the CLI prints
one line per improvement on stderr).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any


class Progress:
    """Incumbent and bound of the whole instance, from per-component reports."""

    def __init__(
        self,
        base: int,
        upper: dict[int, int],
        callback: Callable[[dict[str, Any]], None] | None,
        t0: float,
    ) -> None:
        #: moves that no component decides: every movable object once, plus the forced buffer visits
        self.base = base
        self.upper = dict(upper)
        self.lower = dict.fromkeys(upper, 0)
        self.callback = callback
        self.t0 = t0
        self.history: list[dict[str, Any]] = []
        self._emit()

    def reporter(self, comp: int) -> Callable[[int, float], None]:
        """The ``report(incumbent, bound)`` function for component ``comp``."""

        def report(incumbent: int, bound: float) -> None:
            changed = False
            if incumbent < self.upper[comp]:
                self.upper[comp] = incumbent
                changed = True
            low = min(math.ceil(bound - 1e-6), self.upper[comp])
            if low > self.lower[comp]:
                self.lower[comp] = low
                changed = True
            if changed:
                self._emit()

        return report

    def _emit(self) -> None:
        inc = self.base + sum(self.upper.values())
        bound = self.base + sum(self.lower.values())
        event = {
            "incumbent": inc,
            "bound": bound,
            "gap": round((inc - bound) / inc, 6) if inc else 0.0,
            "elapsed_s": round(time.perf_counter() - self.t0, 3),
        }
        self.history.append(event)
        if self.callback:
            self.callback(dict(event))
