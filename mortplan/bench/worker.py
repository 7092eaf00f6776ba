"""One (instance, backend) run in its own process, with a hard wall-clock limit.

:func:`execute` (the parent side) starts ``python -m mortplan.bench.worker TASK RESULT`` through
:func:`mortplan.procs.run`: in a new session, killed with its whole process group after
``time_limit + grace`` seconds, so an engine's own subprocesses (Fast Downward's search binary)
die with it. The worker calls :func:`mortplan.procs.die_with_parent`, so a killed sweep takes
its runs down. A run that is killed is a ``timeout``; one that dies without writing its result
is an ``error``.

Why a fresh interpreter (``subprocess``) and not ``multiprocessing``: a Dask worker process is
daemonic by default and may not start multiprocessing children, engines that print would
share the parent's stdout, and a new session lets one ``killpg`` end everything the run
started. The child sees the parent's ``sys.path`` (as a spawned multiprocessing child
would), so a planner given as ``module:Class`` imports there too.

The child writes the planner's mort-plan/1 JSON to RESULT. It is not trusted: the parent
validates every plan again before it is recorded (:mod:`mortplan.bench.runner`).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..procs import die_with_parent, kill_group, orphaned
from ..procs import run as run_process

__all__ = ["RunOutcome", "Task", "failure_plan", "kill_group", "run_task"]


@dataclass(frozen=True)
class Task:
    """Everything a worker needs, as plain data (it travels to Dask workers, too)."""

    instance: str
    backend: str
    instance_json: dict[str, Any]
    time_limit: float
    stability: str = "none"
    threads: int = 1
    seed: int = 0
    grace: float = 5.0
    execute: bool = False
    tilt: float | None = None
    #: the robot whose access the rule book includes (``--robot``), and its scale; None: the paper's
    robot: str | None = None
    robot_scale: float | None = None

    @property
    def kill_after(self) -> float:
        """Seconds of wall time after which the run is killed (executing the plan gets its own allowance)."""
        extra = execution_allowance(len(self.instance_json.get("objects", ()))) if self.execute else 0.0
        return self.time_limit + self.grace + extra


def execution_allowance(n: int) -> float:
    """Wall seconds allowed for executing a plan of an n-object instance (a 66-cube pyramid takes ~20 s)."""
    return 30.0 + 2.0 * n


@dataclass(frozen=True)
class RunOutcome:
    """The raw result of one run: the plan JSON (as the child wrote it, or made up here) and wall time."""

    plan_json: dict[str, Any]
    wall_s: float


def failure_plan(task: Task, status: str, error: str, wall_s: float) -> dict[str, Any]:
    """The mort-plan/1 JSON of a run that produced no plan of its own (killed, crashed)."""
    return {
        "format": "mort-plan/1",
        "instance": task.instance,
        "planner": task.backend,
        "status": status,
        "moves": [],
        # no planner clock: the planner never answered (results.planner_seconds reads None)
        "stats": {"moves": 0, "buffer_moves": 0, "time_s": round(wall_s, 6), "planner_s": None, "error": error},
    }


def run_task(task: Task, on_start: Callable[[subprocess.Popen[bytes]], None] | None = None) -> RunOutcome:
    """Run ``task`` in a fresh worker process and return what it produced, never raising for its failures.

    ``on_start`` receives the process as soon as it exists (the local runner keeps it, to
    kill it on Ctrl-C).
    """
    with tempfile.TemporaryDirectory(prefix="mortplan-run-") as tmp:
        task_path, result_path, log_path = Path(tmp, "task.json"), Path(tmp, "result.json"), Path(tmp, "log.txt")
        task_path.write_text(json.dumps(asdict(task)), encoding="utf-8")
        env = {
            "PYTHONPATH": os.pathsep.join(p or os.getcwd() for p in sys.path),
            "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", str(task.threads)),
        }
        cmd = [sys.executable, "-m", "mortplan.bench.worker", str(task_path), str(result_path)]
        done = run_process(cmd, log=log_path, timeout=task.kill_after, env=env, on_start=on_start)
        wall = done.wall_s
        if done.timed_out:
            msg = f"killed after {wall:.1f} s (time limit {task.time_limit:g} s + {task.grace:g} s grace)"
            return RunOutcome(failure_plan(task, "timeout", msg, wall), wall)
        if result_path.is_file():
            try:
                return RunOutcome(json.loads(result_path.read_text(encoding="utf-8")), wall)
            except (OSError, json.JSONDecodeError) as e:
                return RunOutcome(failure_plan(task, "error", f"unreadable worker result: {e}", wall), wall)
        msg = f"worker died ({done.how()})" + (f": {done.tail}" if done.tail else "")
        return RunOutcome(failure_plan(task, "error", msg, wall), wall)


def _run(task: Task) -> dict[str, Any]:
    from ..api import solve
    from ..errors import PlannerBug
    from ..model.io import instance_from_json
    from ..model.settings import StabilitySetting

    t0 = time.perf_counter()
    try:
        inst = instance_from_json(task.instance_json, task.instance)
        res = solve(
            inst,
            task.backend,
            time_limit=task.time_limit,
            threads=task.threads,
            seed=task.seed,
            stability=StabilitySetting.physics_tilt(task.stability, task.tilt),
            robot=task.robot,
            scale=task.robot_scale,
        )
    except Exception as e:  # PlannerBug, bad input, or a crash outside the planner's own guard (its import)
        out = failure_plan(task, "error", f"{type(e).__name__}: {e}", time.perf_counter() - t0)
        if isinstance(e, PlannerBug):  # the planner's own validation refused its plan: a bug, flagged as such
            out["stats"]["illegal_plan"] = True
        return out
    out = res.to_json()
    if task.execute and res.status.has_plan:
        out["stats"].update(_execution_stats(inst, res.moves, task.robot_scale))
    return out


def _execution_stats(inst: Any, moves: Any, scale: float | None = None) -> dict[str, Any]:
    """Execute the plan with the simulated arm (at the robot setting's scale, if any); what
    results.csv and the report need."""
    from ..api import execute
    from ..errors import MortError

    try:
        rep = execute(inst, moves, scale=scale)
    except MortError as e:  # out of reach at the default scale, or an illegal plan
        return {"execution_ok": False, "execution_failure": str(e)}
    stats: dict[str, Any] = {
        "execution_ok": rep.ok,
        "exec_time_s": rep.execution_time_s,
        "tool_path_m": rep.tool_path_m,
    }
    if rep.failure is not None:
        stats["execution_failure"] = rep.describe()
    return stats


def main(argv: list[str] | None = None) -> int:
    """Child entry: ``python -m mortplan.bench.worker TASK.json RESULT.json``."""
    args = sys.argv[1:] if argv is None else argv
    task_path, result_path = Path(args[0]), Path(args[1])
    # the run's own temporary folder, which a dead sweep can no longer remove
    die_with_parent(cleanup=lambda: shutil.rmtree(task_path.parent, ignore_errors=True))
    task = Task(**json.loads(task_path.read_text(encoding="utf-8")))
    out = _run(task)
    tmp = result_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out), encoding="utf-8")
    os.replace(tmp, result_path)
    if orphaned():  # nobody is left to read the result or remove the folder
        shutil.rmtree(task_path.parent, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
