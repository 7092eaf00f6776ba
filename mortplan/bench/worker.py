"""One (instance, backend) run in its own process, with a hard wall-clock limit.

:func:`execute` (the parent side) starts ``python -m mortplan.bench.worker TASK RESULT`` in a
new session, waits up to ``time_limit + grace`` seconds, and kills the whole process group on
overrun, so an engine's own subprocesses (Fast Downward's search binary) die with it.
A run that is killed is a ``timeout``; one that dies without writing its result is an ``error``.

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
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

#: the sweep's pid, so a worker that outlives it (even by starting late) notices
_PARENT_ENV = "MORTPLAN_SWEEP_PID"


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
    tilt: float | None = None

    @property
    def kill_after(self) -> float:
        """Seconds of wall time after which the run is killed."""
        return self.time_limit + self.grace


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
        "stats": {"moves": 0, "buffer_moves": 0, "time_s": round(wall_s, 6), "error": error},
    }


def kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL the run's whole process group (it leads its own session)."""
    try:
        if hasattr(os, "killpg"):
            os.killpg(proc.pid, signal.SIGKILL)
        else:  # pragma: no cover - not POSIX
            proc.kill()
    except (ProcessLookupError, PermissionError):
        pass


def _log_tail(path: Path, limit: int = 300) -> str:
    try:
        lines = [ln.strip() for ln in path.read_text(encoding="utf-8", errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return lines[-1][:limit] if lines else ""


def execute(task: Task, on_start: Callable[[subprocess.Popen[bytes]], None] | None = None) -> RunOutcome:
    """Run ``task`` in a fresh worker process and return what it produced, never raising for its failures.

    ``on_start`` receives the process as soon as it exists (the local executor keeps it, to
    kill it on Ctrl-C).
    """
    with tempfile.TemporaryDirectory(prefix="mortplan-run-") as tmp:
        task_path, result_path, log_path = Path(tmp, "task.json"), Path(tmp, "result.json"), Path(tmp, "log.txt")
        task_path.write_text(json.dumps(asdict(task)), encoding="utf-8")
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p or os.getcwd() for p in sys.path)
        env.setdefault("OMP_NUM_THREADS", str(task.threads))
        env[_PARENT_ENV] = str(os.getpid())
        t0 = time.monotonic()
        with open(log_path, "wb") as log:
            proc = subprocess.Popen(
                [sys.executable, "-m", "mortplan.bench.worker", str(task_path), str(result_path)],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                start_new_session=True,
            )
            if on_start is not None:
                on_start(proc)
            try:
                rc = proc.wait(timeout=task.kill_after)
            except subprocess.TimeoutExpired:
                kill_group(proc)
                proc.wait()
                wall = time.monotonic() - t0
                msg = f"killed after {wall:.1f} s (time limit {task.time_limit:g} s + {task.grace:g} s grace)"
                return RunOutcome(failure_plan(task, "timeout", msg, wall), wall)
        wall = time.monotonic() - t0
        if result_path.is_file():
            try:
                return RunOutcome(json.loads(result_path.read_text(encoding="utf-8")), wall)
            except (OSError, json.JSONDecodeError) as e:
                return RunOutcome(failure_plan(task, "error", f"unreadable worker result: {e}", wall), wall)
        how = f"signal {signal.Signals(-rc).name}" if rc < 0 else f"exit code {rc}"
        tail = _log_tail(log_path)
        msg = f"worker died ({how})" + (f": {tail}" if tail else "")
        return RunOutcome(failure_plan(task, "error", msg, wall), wall)


def _watch_parent(parent: int, scratch: Path) -> None:
    """End this run (and its process group) when the sweep that started it is gone.

    ``scratch`` is the run's own temporary folder, which the dead parent can no longer remove.
    """
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            shutil.rmtree(scratch, ignore_errors=True)
            if hasattr(os, "killpg"):
                os.killpg(0, signal.SIGKILL)
            os._exit(1)


def _run(task: Task) -> dict[str, Any]:
    from ..api import solve
    from ..errors import PlannerBug
    from ..model.io import instance_from_json

    t0 = time.perf_counter()
    try:
        inst = instance_from_json(task.instance_json, task.instance)
        res = solve(
            inst,
            task.backend,
            time_limit=task.time_limit,
            threads=task.threads,
            seed=task.seed,
            stability=task.stability,
            tilt=task.tilt if task.stability != "none" else None,
        )
    except Exception as e:  # PlannerBug, bad input, or a crash outside the planner's own guard (its import)
        out = failure_plan(task, "error", f"{type(e).__name__}: {e}", time.perf_counter() - t0)
        if isinstance(e, PlannerBug):  # the planner's own validation refused its plan: a bug, flagged as such
            out["stats"]["illegal_plan"] = True
        return out
    return res.to_json()


def main(argv: list[str] | None = None) -> int:
    """Child entry: ``python -m mortplan.bench.worker TASK.json RESULT.json``."""
    args = sys.argv[1:] if argv is None else argv
    task_path, result_path = Path(args[0]), Path(args[1])
    parent = int(os.environ.get(_PARENT_ENV, os.getppid()))
    threading.Thread(target=_watch_parent, args=(parent, task_path.parent), daemon=True).start()
    task = Task(**json.loads(task_path.read_text(encoding="utf-8")))
    out = _run(task)
    tmp = result_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out), encoding="utf-8")
    os.replace(tmp, result_path)
    if os.getppid() != parent:  # nobody is left to read the result or remove the folder
        shutil.rmtree(task_path.parent, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
