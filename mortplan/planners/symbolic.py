"""Symbolic planners: unified-planning one-shot engines on the PDDL export.

Each run exports the instance (:mod:`mortplan.pddl.export`) into a fresh temporary directory and
starts ``python -m mortplan.planners.up_engine`` there through :func:`mortplan.procs.run`, in its
own process group. At the time limit the whole group is killed (some engines ignore their
timeout, and Fast Downward runs its search as a grandchild), giving status ``timeout``; a crash
gives ``error`` with a one-line reason. ``stats["planner_s"]`` is the engine's own translate +
search time (see :mod:`mortplan.planners.up_engine`), without the child's start-up and imports.
The engine's plan comes back through the reverse name map (:mod:`mortplan.pddl.plan_import`)
and, like every plan, through the base class's validator.

Engines (docs/pddl.md has the table and what was tried): Fast Downward (LAMA; A* + LM-cut),
pyperplan, SymK (bidirectional symbolic search), LPG, ENHSP (Java) and Tamer. Each class names
the pip package that brings its engine; :meth:`SymbolicPlanner.missing` says what to install
when it is absent, and a run without it is an ``error`` with that one line.

Encodings: the lifted domain (quantified negative preconditions, compiled to axioms by Fast
Downward and SymK) where the engine runs it well (LAMA, SymK); the grounded STRIPS encoding
everywhere else (A* with LM-cut rejects axioms, pyperplan is STRIPS only, Tamer refuses the
quantifiers, LPG's plans on the lifted one are long). ``encoding=...`` in the planner options
overrides the choice; ``memory_mb=...`` caps the engine's memory (it then reports MEMOUT or
dies, status ``error``). Any other installed unified-planning one-shot engine runs as backend
``up:<engine name>`` (grounded by default).

Stability: the encodings have no physics; with ``--stability static|pybullet`` the base class
replays the engine's plan and reports ``unsolved`` if the pile would topple (default ``none``).

Statuses: the engine's status maps through :data:`STATUS_MAP`; the problem carries the
plan-length metric, so an engine that proves optimality says ``SOLVED_OPTIMALLY`` and the result
is ``optimal`` (unit costs: fewest actions = fewest moves), a satisficing one ``feasible``.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import ClassVar

from ..errors import UnknownPlannerError
from ..graphs import Dependencies
from ..model.instance import Instance
from ..model.plan import Status
from ..pddl.export import ENCODINGS, export, write_task
from ..pddl.plan_import import PlanImportError, import_plan
from ..procs import one_line, run
from .base import Optimality, Options, Outcome, Planner, PlannerOption

#: unified-planning's PlanGenerationResultStatus name -> ours (the one place they are mapped)
STATUS_MAP: dict[str, Status] = {
    "SOLVED_OPTIMALLY": Status.OPTIMAL,
    "SOLVED_SATISFICING": Status.FEASIBLE,
    "INTERMEDIATE": Status.FEASIBLE,
    "UNSOLVABLE_PROVEN": Status.INFEASIBLE,
    "UNSOLVABLE_INCOMPLETELY": Status.UNSOLVED,
    "TIMEOUT": Status.TIMEOUT,
    "MEMOUT": Status.ERROR,
    "INTERNAL_ERROR": Status.ERROR,
    "UNSUPPORTED_PROBLEM": Status.ERROR,
}


class SymbolicPlanner(Planner):
    """A unified-planning one-shot engine on the PDDL export. Subclasses fix ``engine``."""

    name = "up"
    description = "any installed unified-planning one-shot engine (backend up:<engine>)"
    engine: ClassVar[str] = ""
    encoding: ClassVar[str] = "grounded"
    #: the module that registers the engine with unified-planning, and the command that installs it
    module: ClassVar[str] = ""
    install: ClassVar[str] = ""
    #: an executable the engine runs (ENHSP: java), and how to get it
    needs: ClassVar[tuple[str, str] | None] = None
    #: True for engines on the JVM: a memory cap is the JVM's heap limit (``-Xmx`` through
    #: ``JAVA_TOOL_OPTIONS``), since an address-space cap makes the JVM fail at start-up
    #: (it reserves far more address space than it uses)
    java: ClassVar[bool] = False

    @property
    def extra_options(self) -> tuple[PlannerOption, ...]:  # type: ignore[override]
        """The options, with this backend's own encoding as the encoding's default."""
        return (
            PlannerOption("encoding", self.encoding, "PDDL encoding", ENCODINGS, str),
            PlannerOption("memory_mb", None, "memory cap of the engine process, MiB", kind=int),
        )

    @classmethod
    def missing(cls) -> str | None:
        """None when the engine can run here; else one line saying what is missing and how to install it."""
        if cls.module and importlib.util.find_spec(cls.module) is None:
            return f"{cls.engine} is not installed ({cls.module} not found): {cls.install}"
        if cls.needs is not None and shutil.which(cls.needs[0]) is None:
            return f"{cls.engine} needs {cls.needs[0]}, which is not on PATH: {cls.needs[1]}"
        return None

    def __init__(self, engine: str | None = None) -> None:
        if engine is not None:
            _check_installed(engine)
            self.engine = engine  # type: ignore[misc]
            self.name = f"up:{engine}"  # type: ignore[misc]

    def child_command(self, domain: Path, problem: Path, out: Path, timeout: float | None) -> list[str]:
        """The command that solves the PDDL pair and writes its JSON result to ``out``."""
        cmd = [sys.executable, "-m", "mortplan.planners.up_engine", self.engine, str(domain), str(problem), str(out)]
        return cmd + ([f"{timeout:.3f}"] if timeout is not None else [])

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        t0 = time.perf_counter()
        why = self.missing()
        if why is not None:
            return Outcome(Status.ERROR, (), {"engine": self.engine, "error": why})
        encoding = options.get("encoding")
        task = export(instance, encoding, deps)
        stats = {"engine": self.engine, "encoding": encoding}
        with tempfile.TemporaryDirectory(prefix="mortplan-up-") as tmp:
            domain, problem = write_task(task, tmp)
            status, res, stats = self.run_files(domain, problem, Path(tmp), options, t0, stats)
        if not status.has_plan:
            return Outcome(status, (), stats)
        try:
            moves = import_plan(task, [(a, tuple(args)) for a, args in res["steps"]])
        except PlanImportError as e:
            return Outcome(Status.ERROR, (), {**stats, "error": str(e)})
        return Outcome(status, moves, stats)

    def run_files(
        self, domain: Path, problem: Path, tmp: Path, options: Options, t0: float, stats: dict
    ) -> tuple[Status, dict, dict]:
        """Run the engine on a PDDL pair in ``tmp``: our status, the engine's result, and the stats.

        The time limit counts from ``t0``. The result holds ``steps`` (action, args) when the
        status has a plan; every other outcome carries its one-line reason in ``stats["error"]``.
        """
        remaining = None
        if options.time_limit is not None:
            remaining = max(options.time_limit - (time.perf_counter() - t0), 0.0)
        memory_mb = options.get("memory_mb")
        memory_mb = None if memory_mb is None else int(memory_mb)
        env = {}
        if memory_mb is not None and self.java:
            env["JAVA_TOOL_OPTIONS"] = f"-Xmx{memory_mb}m"
            memory_mb = None
        out = tmp / "result.json"
        cmd = self.child_command(domain, problem, out, remaining)
        done = run(cmd, log=tmp / "child.log", timeout=remaining, memory_mb=memory_mb, cwd=tmp, env=env)
        stats["engine_time_s"] = round(done.wall_s, 6)
        if done.timed_out:
            return Status.TIMEOUT, {}, {**stats, "error": f"killed at the time limit ({options.time_limit} s)"}
        try:
            res = json.loads(out.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            why = f"engine process ended ({done.how()}) with no result: {done.tail or 'no output'}"
            return Status.ERROR, {}, {**stats, "error": why}
        if "error" in res:
            return Status.ERROR, res, {**stats, "error": one_line(res["error"])}
        stats["engine_status"] = res["status"]
        stats["engine_solve_s"] = res.get("solve_s")
        if res.get("planner_s") is not None:
            stats["planner_s"] = res["planner_s"]
            stats["planner_s_from"] = res.get("planner_s_from", "solve call")
        status = STATUS_MAP.get(res["status"], Status.ERROR)
        if status is Status.ERROR:
            stats["error"] = f"engine reported {res['status']}"
        return status, res, stats


def _check_installed(engine: str) -> None:
    """Refuse an engine name unified-planning does not know, listing the one-shot planners it has."""
    from unified_planning.shortcuts import get_environment

    factory = get_environment().factory
    names = factory.engines
    oneshot = [n for n in names if factory.engine(n).is_oneshot_planner()]
    if engine not in oneshot:
        raise UnknownPlannerError(
            f"unknown unified-planning one-shot engine {engine!r}; installed: {', '.join(oneshot) or 'none'}"
        )


_FD = ("up_fast_downward", "pip install up-fast-downward")
_PYPERPLAN = ("up_pyperplan", "pip install up-pyperplan")
_SYMK = ("up_symk", "pip install up-symk")
_LPG = ("up_lpg", "pip install up-lpg")
_ENHSP = ("up_enhsp", "pip install 'mortplan[enhsp]'")
_TAMER = ("up_tamer", "pip install up-tamer")
_JAVA = ("java", "apt-get install openjdk-17-jre-headless (ENHSP needs Java >= 17)")


class FastDownward(SymbolicPlanner):
    name = "fast-downward"
    description = "Fast Downward, LAMA (satisficing) on the lifted PDDL encoding, via unified-planning"
    engine = "fast-downward"
    encoding = "lifted"
    module, install = _FD


class FastDownwardOpt(SymbolicPlanner):
    name = "fast-downward-opt"
    description = "Fast Downward, A* with LM-cut (optimal) on the grounded PDDL encoding, via unified-planning"
    engine = "fast-downward-opt"
    optimality = Optimality.OPTIMAL
    module, install = _FD


class Pyperplan(SymbolicPlanner):
    name = "pyperplan"
    description = "pyperplan, weighted A* with h_add (satisficing) on the grounded PDDL encoding"
    engine = "pyperplan"
    module, install = _PYPERPLAN


class PyperplanOpt(SymbolicPlanner):
    name = "pyperplan-opt"
    description = "pyperplan, A* with LM-cut (optimal) on the grounded PDDL encoding"
    engine = "pyperplan-opt"
    optimality = Optimality.OPTIMAL
    module, install = _PYPERPLAN


class SymkOpt(SymbolicPlanner):
    name = "symk-opt"
    description = "SymK, bidirectional symbolic search (optimal) on the lifted PDDL encoding"
    engine = "symk-opt"
    optimality = Optimality.OPTIMAL
    encoding = "lifted"
    module, install = _SYMK


class Symk(SymbolicPlanner):
    name = "symk"
    description = "SymK's top-k engine asked for one plan: the same symbolic search, so also optimal (lifted)"
    engine = "symk"
    encoding = "lifted"
    module, install = _SYMK


class Lpg(SymbolicPlanner):
    name = "lpg"
    description = "LPG, local search on planning graphs (satisficing) on the grounded PDDL encoding"
    engine = "lpg"
    module, install = _LPG


class Enhsp(SymbolicPlanner):
    name = "enhsp"
    description = "ENHSP, greedy best-first search with h_add (satisficing, Java) on the grounded PDDL encoding"
    engine = "enhsp"
    module, install = _ENHSP
    needs = _JAVA
    java = True


class EnhspOpt(SymbolicPlanner):
    name = "enhsp-opt"
    description = "ENHSP, A* with h_max (optimal, Java) on the grounded PDDL encoding"
    engine = "enhsp-opt"
    optimality = Optimality.OPTIMAL
    module, install = _ENHSP
    needs = _JAVA
    java = True


class Tamer(SymbolicPlanner):
    name = "tamer"
    description = "Tamer, weighted A* with h_add (satisficing) on the grounded PDDL encoding"
    engine = "tamer"
    module, install = _TAMER
