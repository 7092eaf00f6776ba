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

from ..errors import InputError, MortError, PlannerBug
from ..graphs import Dependencies, dependencies
from ..model.instance import Instance
from ..model.plan import Move, PlanResult, Status
from ..model.settings import Stability
from ..model.tool import Robot
from ..rules import validate


@dataclass(frozen=True)
class PlannerOption:
    """One planner-specific option: its name, default, a line of help, and its allowed values.

    ``kind`` is the value's type (the default's type unless given, for options whose
    default is None); text from the command line is converted to it.
    """

    name: str
    default: Any
    help: str
    choices: tuple[Any, ...] | None = None
    kind: type | None = None

    @property
    def value_type(self) -> type | None:
        return self.kind or (None if self.default is None else type(self.default))

    def coerce(self, value: Any, where: str) -> Any:
        """``value`` as this option's type (text from the command line is converted), checked."""
        kind = self.value_type
        if value is None or kind is None:
            return value
        if isinstance(value, str) and kind is not str:
            value = _from_text(value, kind, f"{where} {self.name}")
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
            raise InputError(f"{where} {self.name}: expected {kind.__name__}, got {value!r}")
        if self.choices is not None and value not in self.choices:
            choices = ", ".join(map(str, self.choices))
            raise InputError(f"{where} {self.name}: got {value!r}; choose one of: {choices}")
        return value


def _from_text(text: str, kind: type, where: str) -> Any:
    if kind is bool:
        low = text.strip().lower()
        if low in ("1", "true", "yes", "on"):
            return True
        if low in ("0", "false", "no", "off"):
            return False
        raise InputError(f"{where}: expected true or false, got {text!r}")
    try:
        return kind(text)
    except ValueError:
        raise InputError(f"{where}: expected {kind.__name__}, got {text!r}") from None


@dataclass(frozen=True)
class Options:
    """Options every planner accepts, plus the planner-specific ones in ``extra``.

    ``extra`` holds only options the planner declares (:attr:`Planner.extra_options`);
    :meth:`Planner.check_options` refuses any other.
    """

    time_limit: float | None = None
    threads: int | None = None
    seed: int = 0
    stability: Stability = Stability.NONE
    extra: tuple[tuple[str, Any], ...] = ()
    #: degrees: with physics on, arrangements must stand with gravity turned this far towards
    #: any direction (docs/physics.md, "Tilt margin"); 0 is plain gravity; None (physics
    #: only) is the default test of :mod:`mortplan.physics.margin`
    tilt: float | None = 0.0
    #: called with {incumbent, bound, gap, elapsed_s} on every improvement (planners that can)
    progress: Callable[[dict[str, Any]], None] | None = field(default=None, compare=False)
    #: with a robot, the rule book includes the arm's access (docs/format.md, "Access")
    robot: Robot | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "stability", Stability.parse(self.stability))
        if self.time_limit is not None and not self.time_limit > 0:
            raise InputError(f"time limit must be positive, got {self.time_limit}")
        if self.threads is not None and self.threads < 1:
            raise InputError(f"threads must be >= 1, got {self.threads}")
        if self.tilt is not None and not 0.0 <= self.tilt < 30.0:
            raise InputError(f"tilt must be in [0, 30) degrees, got {self.tilt}")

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
    stability_modes: ClassVar[tuple[Stability, ...]] = (Stability.NONE, Stability.STATIC, Stability.PYBULLET)
    #: the planner-specific options it accepts (anything else is refused)
    extra_options: ClassVar[tuple[PlannerOption, ...]] = ()
    #: True when the planner searches for stable plans itself; otherwise, with physics on,
    #: the base class replays its plan and reports ``unsolved`` if the pile would topple
    handles_physics: ClassVar[bool] = False

    def check_options(self, extra: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
        """``extra`` checked against :attr:`extra_options` and converted; unknown names are refused."""
        declared = {o.name: o for o in self.extra_options}
        out = []
        for key, value in sorted(extra.items()):
            if key not in declared:
                valid = ", ".join(declared) or "none"
                raise InputError(f"backend {self.name!r} has no option {key!r}; its options are: {valid}")
            out.append((key, declared[key].coerce(value, f"backend {self.name!r} option")))
        return tuple(out)

    def solve(self, instance: Instance, options: Options | None = None) -> PlanResult:
        options = options or Options()
        self.check_options(dict(options.extra))
        self.prepare(options)
        t0 = time.perf_counter()
        deps = dependencies(instance, options.robot)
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
            if options.stability.physical and not self.handles_physics:
                result = _physics_verdict(instance, deps, result, options.stability, options.tilt)
        if not result.status.has_plan and result.moves:
            result = replace(result, moves=())
        # planning time includes validation and, for planners that do not search for stable
        # plans themselves, the physics replay that decides whether their plan stands
        result.stats["time_s"] = round(time.perf_counter() - t0, 6)
        result.stats.setdefault("stability", options.stability.value)
        if options.robot is not None:
            result.stats.setdefault("robot", {"name": options.robot.name, "scale_m": options.robot.scale})
        return result

    @classmethod
    def missing(cls) -> str | None:
        """None when the planner can run here; else one line saying what to install (external engines)."""
        return None

    def prepare(self, options: Options) -> None:
        """Load heavy libraries before the clock starts (``time_s`` is planning, not importing)."""

    @abstractmethod
    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        """Plan for ``instance``; ``deps`` holds every relation the planner may read."""


def _physics_verdict(
    instance: Instance, deps: Dependencies, result: PlanResult, mode: Stability, tilt: float | None = 0.0
) -> PlanResult:
    """Replay a plan in the physics checker; a plan that topples is no plan (status ``unsolved``).

    When the start or the goal arrangement itself is unstable, no plan can help: status
    ``infeasible``, with the reason.
    """
    from ..physics import checker_for_mode, ends_unstable, replay

    with checker_for_mode(mode, tilt) as chk:
        why = ends_unstable(instance, deps, chk)
        rep = None if why else replay(instance, result.moves, chk, deps)
        stats = {**result.stats, "physics_checks": chk.checks, "tilt": tilt}
    if why:
        stats.update(reason=why)
        return replace(result, status=Status.INFEASIBLE, moves=(), stats=stats)
    assert rep is not None
    if rep.stable:
        return replace(result, stats=stats)
    k = rep.first_unstable
    where = (
        "the start arrangement is unstable"
        if k == -1
        else f"the pile is unstable after move {k + 1} ({result.moves[k]})"
    )
    stats.update(first_unstable_move=k, reason=where)
    return replace(result, status=Status.UNSOLVED, stats=stats)
