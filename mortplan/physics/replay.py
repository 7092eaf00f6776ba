"""Replaying a plan through a stability checker: which move first leaves an unstable pile."""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..graphs import Dependencies, dependencies
from ..model.instance import Instance, Loc
from ..model.plan import Move
from .base import StabilityChecker, StabilityReport


@dataclass(frozen=True, slots=True)
class Replay:
    """The arrangements of a plan, judged one after another.

    ``first_unstable`` is the 0-based index of the first move after which the table is
    unstable, -1 when the start arrangement itself is unstable, None when every
    arrangement is stable. ``reports[0]`` judges the start, ``reports[k + 1]`` the
    table after move k; the replay stops at the first unstable arrangement.
    """

    first_unstable: int | None
    reports: tuple[StabilityReport, ...]
    checks: int
    cache_hits: int
    #: False when a ``deadline`` stopped the replay before the last arrangement
    complete: bool = True

    @property
    def stable(self) -> bool:
        """Every arrangement was judged, and every one stands."""
        return self.first_unstable is None and self.complete

    def describe(self, moves: Sequence[Move], checker: str) -> str:
        """One line: stable throughout, or where the pile first topples and what moved."""
        if self.stable:
            return f"every arrangement is stable ({checker}, {len(self.reports)} arrangements)"
        moved = ", ".join(repr(x) for x in self.reports[-1].moved) or "objects"
        if self.first_unstable == -1:
            return f"the start arrangement is unstable ({checker}): {moved} move"
        k = self.first_unstable
        return f"after move {k + 1} (1-based; {moves[k]}) the pile is unstable ({checker}): {moved} move"


def replay(
    instance: Instance,
    moves: Iterable[Move],
    checker: StabilityChecker,
    deps: Dependencies | None = None,
    deadline: float | None = None,
) -> Replay:
    """Judge the start and the table after every move (the moves are assumed legal: validate first).

    With ``deadline`` (a ``time.perf_counter()`` value) the replay stops when it passes, and the
    result is not ``complete`` (so not ``stable``).
    """
    checks0, hits0 = checker.checks, checker.cache_hits
    state: list[Loc] = list((deps or dependencies(instance)).initial_locs())
    reports = [checker.check(instance, tuple(state))]
    first: int | None = None if reports[0].stable else -1
    complete = True
    if first is None:
        for k, m in enumerate(moves):
            if deadline is not None and time.perf_counter() > deadline:
                complete = False
                break
            i = instance.index.get(m.object)
            if i is None:
                raise ValueError(f"move {k + 1}: unknown object {m.object!r}")
            state[i] = m.dst
            rep = checker.check(instance, tuple(state))
            reports.append(rep)
            if not rep.stable:
                first = k
                break
    return Replay(first, tuple(reports), checker.checks - checks0, checker.cache_hits - hits0, complete)


def ends_unstable(instance: Instance, deps: Dependencies, checker: StabilityChecker) -> str | None:
    """Why no plan can be stable: one line naming the start or goal arrangement and what moves
    in it, or None when both stand (every plan starts and ends in these two)."""
    ends = (("start", deps.initial_locs()), ("goal", tuple(Loc.GOAL for _ in instance.objects)))
    for what, state in ends:
        rep = checker.check(instance, state)
        if not rep.stable:
            moved = ", ".join(repr(x) for x in rep.moved) or "objects"
            at = f" at tilt {checker.tilt:g} degrees" if checker.tilt else ""
            return f"the {what} arrangement is unstable{at} ({checker.name}): {moved} move"
    return None
