"""Symbolic planners: unified-planning one-shot engines on the PDDL export.

Each run exports the instance (:mod:`mortplan.pddl.export`) into a fresh temporary directory and
starts ``python -m mortplan.planners.up_engine`` there, in its own process group. At the time
limit the whole group is killed (some engines ignore their timeout, and Fast Downward runs its
search as a grandchild), giving status ``timeout``; a crash gives ``error`` with a one-line
reason. The engine's plan comes back through the reverse name map
(:mod:`mortplan.pddl.plan_import`) and, like every plan, through the base class's validator.

Encodings: Fast Downward's satisficing configuration (LAMA) runs the lifted domain, whose
quantified preconditions it compiles to axioms; everything else gets the grounded STRIPS
encoding, which optimal engines (A* with LM-cut rejects axioms) and pyperplan (STRIPS only)
need. ``encoding=...`` in the planner options overrides the choice; ``memory_mb=...`` caps the
engine's memory (it then reports MEMOUT, status ``error``). Any other installed
unified-planning one-shot engine runs as backend ``up:<engine name>`` (grounded by default).

Stability: the encodings have no physics; with ``--stability static|pybullet`` the base class
replays the engine's plan and reports ``unsolved`` if the pile would topple (default ``none``).

Statuses: the engine's status maps through :data:`STATUS_MAP`; the problem carries the
plan-length metric, so an engine that proves optimality says ``SOLVED_OPTIMALLY`` and the result
is ``optimal`` (unit costs: fewest actions = fewest moves), a satisficing one ``feasible``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from ..errors import UnknownPlannerError
from ..graphs import Dependencies
from ..model.instance import Instance
from ..model.plan import Status
from ..pddl.export import ENCODINGS, export, write_task
from ..pddl.plan_import import PlanImportError, import_plan
from .base import Options, Outcome, Planner, PlannerOption
from .up_engine import MEMORY_ENV, PARENT_ENV, one_line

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

#: how long to wait for a killed process group to go away
_REAP_S = 5.0


@dataclass(frozen=True)
class ChildRun:
    """How a child process ended: its exit code (None when killed at the limit) and its stderr tail."""

    returncode: int | None
    timed_out: bool
    stderr: str
    seconds: float


def run_child(
    cmd: list[str], cwd: str | os.PathLike[str], timeout: float | None, env: dict[str, str] | None = None
) -> ChildRun:
    """Run ``cmd`` in its own process group in ``cwd``; at ``timeout`` seconds kill the whole group.

    The group is killed on every exit path, so no grandchild outlives the call. ``env`` adds to
    the inherited environment.
    """
    cwd = Path(cwd)
    t0 = time.perf_counter()
    with open(cwd / "child.out", "wb") as out, open(cwd / "child.err", "wb") as err:
        proc = subprocess.Popen(
            cmd,
            cwd=cwd,
            stdout=out,
            stderr=err,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, **(env or {})},
        )
        timed_out = False
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
        except BaseException:  # e.g. KeyboardInterrupt: do not leave the engine running
            _kill_group(proc)
            raise
        _kill_group(proc)
    elapsed = time.perf_counter() - t0
    stderr = (cwd / "child.err").read_text(encoding="utf-8", errors="replace")
    return ChildRun(None if timed_out else proc.returncode, timed_out, stderr, elapsed)


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass  # the group is gone already
    try:
        proc.wait(timeout=_REAP_S)
    except subprocess.TimeoutExpired:
        pass


def _last_line(text: str) -> str:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return one_line(lines[-1]) if lines else "no output"


class SymbolicPlanner(Planner):
    """A unified-planning one-shot engine on the PDDL export. Subclasses fix ``engine``."""

    name = "up"
    description = "any installed unified-planning one-shot engine (backend up:<engine>)"
    engine: ClassVar[str] = ""
    encoding: ClassVar[str] = "grounded"
    extra_options = (
        PlannerOption("encoding", None, "PDDL encoding (default: the backend's own)", ENCODINGS, str),
        PlannerOption("memory_mb", None, "memory cap of the engine process, MiB", kind=int),
    )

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
        encoding = options.get("encoding", self.encoding)
        if encoding not in ENCODINGS:
            return Outcome(
                Status.ERROR, (), {"error": f"encoding: expected one of {', '.join(ENCODINGS)}, got {encoding!r}"}
            )
        task = export(instance, encoding, deps)
        stats = {"engine": self.engine, "encoding": encoding}
        with tempfile.TemporaryDirectory(prefix="mortplan-up-") as tmp:
            domain, problem = write_task(task, tmp)
            out = Path(tmp) / "result.json"
            remaining = None
            if options.time_limit is not None:
                remaining = max(options.time_limit - (time.perf_counter() - t0), 0.0)
            memory_mb = options.get("memory_mb")
            env = {PARENT_ENV: str(os.getpid())}
            if memory_mb is not None:
                env[MEMORY_ENV] = str(int(memory_mb))
            run = run_child(self.child_command(domain, problem, out, remaining), tmp, remaining, env)
            stats["engine_time_s"] = round(run.seconds, 6)
            if run.timed_out:
                return Outcome(
                    Status.TIMEOUT, (), {**stats, "error": f"killed at the time limit ({options.time_limit} s)"}
                )
            try:
                res = json.loads(out.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                why = f"engine process exited with code {run.returncode} and no result: {_last_line(run.stderr)}"
                return Outcome(Status.ERROR, (), {**stats, "error": why})
        if "error" in res:
            return Outcome(Status.ERROR, (), {**stats, "error": one_line(res["error"])})
        stats["engine_status"] = res["status"]
        stats["engine_solve_s"] = res.get("solve_s")
        status = STATUS_MAP.get(res["status"], Status.ERROR)
        if not status.has_plan:
            if status is Status.ERROR:
                stats["error"] = f"engine reported {res['status']}"
            return Outcome(status, (), stats)
        try:
            moves = import_plan(task, [(a, tuple(args)) for a, args in res["steps"]])
        except PlanImportError as e:
            return Outcome(Status.ERROR, (), {**stats, "error": str(e)})
        return Outcome(status, moves, stats)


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


class FastDownward(SymbolicPlanner):
    name = "fast-downward"
    description = "Fast Downward, LAMA (satisficing) on the lifted PDDL encoding, via unified-planning"
    engine = "fast-downward"
    encoding = "lifted"


class FastDownwardOpt(SymbolicPlanner):
    name = "fast-downward-opt"
    description = "Fast Downward, A* with LM-cut (optimal) on the grounded PDDL encoding, via unified-planning"
    engine = "fast-downward-opt"


class Pyperplan(SymbolicPlanner):
    name = "pyperplan"
    description = "pyperplan, weighted A* with h_add (satisficing) on the grounded PDDL encoding"
    engine = "pyperplan"


class PyperplanOpt(SymbolicPlanner):
    name = "pyperplan-opt"
    description = "pyperplan, A* with LM-cut (optimal) on the grounded PDDL encoding"
    engine = "pyperplan-opt"
