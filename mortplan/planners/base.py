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
from enum import Enum
from typing import Any, ClassVar

from ..errors import InputError, MortError, PlannerBug
from ..graphs import Dependencies, dependencies
from ..model.instance import Instance
from ..model.plan import Move, PlanResult, Status
from ..model.settings import Stability, StabilitySetting
from ..model.tool import Robot
from ..rules import validate


class Optimality(str, Enum):
    """What a planner guarantees about the plans it returns (unified-planning's optimality
    guarantee): compare and the benchmarks pick their reference planners by it, not by name."""

    #: a plan, with no promise about its length (status ``feasible``)
    SATISFICING = "satisficing"
    #: its ``optimal`` is a proof: no legal plan has fewer moves (within the planner's stated model)
    OPTIMAL = "optimal"


@dataclass(frozen=True)
class PlannerOption:
    """One planner-specific option: its name, default, a line of help, and its allowed values.

    ``kind`` is the value's type (the default's type unless given, for options whose
    default is None); text from the command line is converted to it. ``physics_default``,
    when given, is the default with physics on (``default`` is then the one without): the
    one place either is declared, read by :meth:`Planner.solve` and ``list-planners``.
    """

    name: str
    default: Any
    help: str
    choices: tuple[Any, ...] | None = None
    kind: type | None = None
    physics_default: Any = None

    @property
    def value_type(self) -> type | None:
        return self.kind or (None if self.default is None else type(self.default))

    def default_for(self, setting: StabilitySetting) -> Any:
        """The value that runs when the option is not given, under ``setting``."""
        if setting.physical and self.physics_default is not None:
            return self.physics_default
        return self.default

    def describe_default(self) -> str:
        """The default as ``list-planners --options`` prints it."""
        shown = "none" if self.default is None else str(self.default)
        if self.physics_default is None or self.physics_default == self.default:
            return shown
        return f"{shown}; with physics {self.physics_default}"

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

    ``stability`` is the whole stability setting (mode and tilt,
    :class:`~mortplan.model.settings.StabilitySetting`); a mode name or :class:`Stability`
    stands for that mode at its default test, and None for the planner's own default
    setting, so ``planner.solve(inst, Options(stability="pybullet"))`` asks what
    ``mortplan.solve(inst, stability="pybullet")`` asks. :meth:`Planner.solve` hands
    ``_solve`` options whose setting is resolved. ``extra`` holds only options the planner
    declares (:attr:`Planner.extra_options`); :meth:`Planner.check_options` refuses any other.
    """

    time_limit: float | None = None
    #: solver threads; None: each solver's declared default
    #: (:data:`~mortplan.model.settings.DEFAULT_THREADS`, :data:`~mortplan.model.settings.CORE_SEARCH_THREADS`)
    threads: int | None = None
    seed: int = 0
    stability: StabilitySetting | Stability | str | None = None
    extra: tuple[tuple[str, Any], ...] = ()
    #: called with {incumbent, bound, gap, elapsed_s} on every improvement (planners that can)
    progress: Callable[[dict[str, Any]], None] | None = field(default=None, compare=False)
    #: with a robot, the rule book includes the arm's access (docs/format.md, "Access")
    robot: Robot | None = None
    #: the robot-time model an objective of robot seconds is scored with (sipp ``objective=time``);
    #: :func:`mortplan.solve` supplies the executor's (:class:`mortplan.execution.timing.RobotTimeModel`)
    robot_time: Any = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.stability, (str, Stability)):
            object.__setattr__(self, "stability", StabilitySetting(Stability.parse(self.stability, "--stability")))
        elif self.stability is not None and not isinstance(self.stability, StabilitySetting):
            raise InputError(f"stability: expected a StabilitySetting or a mode name, got {self.stability!r}")
        if self.time_limit is not None and not self.time_limit > 0:
            raise InputError(f"time limit must be positive, got {self.time_limit}")
        if self.threads is not None and self.threads < 1:
            raise InputError(f"threads must be >= 1, got {self.threads}")

    @property
    def setting(self) -> StabilitySetting:
        """The resolved stability setting (inside ``_solve`` it always is)."""
        if self.stability is None:
            raise ValueError("options.stability is unresolved: Planner.solve resolves it")
        assert isinstance(self.stability, StabilitySetting)
        return self.stability

    @property
    def tilt(self) -> float | None:
        """The setting's tilt margin (degrees; None is the default test)."""
        return self.setting.tilt

    def get(self, key: str, default: Any = None) -> Any:
        """A planner-specific option's value. Inside ``_solve`` every declared option has one
        (:meth:`Planner.solve` fills in the declared defaults), so ``default`` is for callers
        outside a solve."""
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
    #: what its plans are guaranteed to be (compare's reference is the first OPTIMAL one that ran)
    optimality: ClassVar[Optimality] = Optimality.SATISFICING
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

    def stability_setting(self, stability: StabilitySetting | Stability | str | None = None,
                          tilt: float | None = None) -> StabilitySetting:
        """The setting ``stability`` and ``tilt`` name for this planner, checked against its modes.

        No mode means the planner's own default (the first of :attr:`stability_modes`).
        """
        if isinstance(stability, StabilitySetting):
            if tilt is not None and tilt != stability.tilt:
                raise InputError(f"tilt {tilt:g} given beside a stability setting with tilt {stability.tilt}")
            setting = stability
        else:
            mode = self.stability_modes[0] if stability is None else Stability.parse(stability, "--stability")
            setting = StabilitySetting(mode, tilt)
        if setting.mode not in self.stability_modes:
            raise InputError(
                f"backend {self.name!r} does not support --stability {setting.mode}; "
                f"it supports: {', '.join(m.value for m in self.stability_modes)}"
            )
        return setting

    def resolve(self, options: Options) -> Options:
        """``options`` as ``_solve`` gets them: the stability setting resolved, and every declared
        option present, at its default for the setting when not given."""
        setting = self.stability_setting(options.stability)
        given = dict(self.check_options(dict(options.extra)))
        extra = {o.name: o.default_for(setting) for o in self.extra_options} | given
        return replace(options, stability=setting, extra=tuple(sorted(extra.items())))

    def solve(self, instance: Instance, options: Options | None = None) -> PlanResult:
        options = self.resolve(options or Options())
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
            if options.setting.physical and not self.handles_physics:
                result = _physics_verdict(instance, deps, result, options.setting)
        # planning time includes validation and, for planners that do not search for stable
        # plans themselves, the physics replay that decides whether their plan stands
        result.stats["time_s"] = round(time.perf_counter() - t0, 6)
        result.stats.setdefault("stability", options.setting.mode.value)
        if result.status.has_plan:
            result.stats["running_buffers"] = result.running_buffers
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


def _physics_verdict(instance: Instance, deps: Dependencies, result: PlanResult, setting: StabilitySetting) -> PlanResult:
    """Replay a plan in the physics checker; a plan that topples is no plan (status ``unsolved``).

    When the start or the goal arrangement itself is unstable, no plan can help: status
    ``infeasible``, with the reason.
    """
    from ..physics import checker_for, ends_unstable, replay

    with checker_for(setting) as chk:
        why = ends_unstable(instance, deps, chk)
        rep = None if why else replay(instance, result.moves, chk, deps)
        stats = {**result.stats, "physics_checks": chk.checks, "tilt": setting.tilt}
    if why:
        stats.update(reason=why)
        return replace(result, status=Status.INFEASIBLE, stats=stats)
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
