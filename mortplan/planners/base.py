"""The one small planner interface.

A planner implements only :meth:`Planner._solve`. The public :meth:`Planner.solve`
times the run, turns unexpected exceptions into status ``error``, adds the move
counts, and runs every returned plan through the shared validator: an illegal plan
is a :class:`~mortplan.errors.PlannerBug`, never a result.
"""

from __future__ import annotations

import os
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

from ..errors import MortError, PlannerBug
from ..graphs import Dependencies, dependencies
from ..model.instance import Instance
from ..model.plan import Move, PlanResult, Status
from ..model.rules import validate


@dataclass(frozen=True)
class Options:
    """Options every planner accepts; a planner ignores what does not apply to it."""

    time_limit: float | None = None
    threads: int | None = None
    seed: int = 0
    stability: str = "none"
    extra: tuple[tuple[str, Any], ...] = ()
    #: called with {incumbent, bound, gap, elapsed_s} on every improvement (planners that can)
    progress: Callable[[dict[str, Any]], None] | None = field(default=None, compare=False)

    def get(self, key: str, default: Any = None) -> Any:
        return dict(self.extra).get(key, default)


@dataclass(frozen=True)
class Outcome:
    """What ``_solve`` hands back: a status, the moves, and planner-specific stats."""

    status: Status
    moves: tuple[Move, ...] = ()
    stats: dict[str, Any] | None = None


class Planner(ABC):
    """Base class of every planner. Subclasses set ``name`` and implement ``_solve``."""

    name: ClassVar[str]
    description: ClassVar[str] = ""
    #: stability modes this planner accepts; the first is its default
    stability_modes: ClassVar[tuple[str, ...]] = ("none", "static", "pybullet")
    #: True when the planner searches for stable plans itself; otherwise, with physics on,
    #: the base class replays its plan and reports ``unsolved`` if the pile would topple
    handles_physics: ClassVar[bool] = False

    def solve(self, instance: Instance, options: Options | None = None) -> PlanResult:
        options = options or Options()
        self.prepare(options)
        t0 = time.perf_counter()
        deps = dependencies(instance)
        try:
            out = self._solve(instance, deps, options)
        except MortError:
            raise
        except Exception as e:  # a planner crash is a result, not a traceback
            if os.environ.get("MORTPLAN_DEBUG"):
                raise
            out = Outcome(Status.ERROR, (), {"error": f"{type(e).__name__}: {e}"})
        result = PlanResult(instance.name, self.name, out.status, tuple(out.moves), dict(out.stats or {}))
        if result.status.has_plan:
            verdict = validate(instance, result.moves, deps)
            if not verdict.ok:
                raise PlannerBug(f"planner {self.name!r} returned an illegal plan for {instance.name!r}: {verdict}")
            if options.stability != "none" and not self.handles_physics:
                result = _physics_verdict(instance, deps, result, options.stability)
        if not result.status.has_plan and result.moves:
            result = replace(result, moves=())
        # planning time includes validation and, for planners that do not search for stable
        # plans themselves, the physics replay that decides whether their plan stands
        result.stats["time_s"] = round(time.perf_counter() - t0, 6)
        result.stats.setdefault("stability", options.stability)
        return result

    def prepare(self, options: Options) -> None:
        """Load heavy libraries before the clock starts (``time_s`` is planning, not importing)."""

    @abstractmethod
    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        """Plan for ``instance``; ``deps`` holds every relation the planner may read."""


def _physics_verdict(instance: Instance, deps: Dependencies, result: PlanResult, mode: str) -> PlanResult:
    """Replay a plan in the physics checker; a plan that topples is no plan (status ``unsolved``)."""
    from ..physics import checker_for_mode, replay

    with checker_for_mode(mode) as chk:
        rep = replay(instance, result.moves, chk, deps)
        stats = {**result.stats, "physics_checks": chk.checks}
    if rep.stable:
        return replace(result, stats=stats)
    k = rep.first_unstable
    where = "the start arrangement is unstable" if k == -1 else f"the pile is unstable after move {k + 1} ({result.moves[k]})"
    stats.update(first_unstable_move=k, reason=where)
    return replace(result, status=Status.UNSOLVED, stats=stats)
