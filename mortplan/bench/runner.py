"""The sweep: every (instance, backend) pair of a suite, each in its own worker, results kept as they come.

Layout of an output folder ``DIR``::

    DIR/run.json          what was asked (suite, backends, limits), for the record and the report
    DIR/instances/*.json  every instance of the sweep (mort-instance/1)
    DIR/plans/*.json      one mort-plan/1 file per run, also for runs without a plan (status, error)
    DIR/results.csv       one row per finished run, appended + fsynced as it finishes

Re-running the same command resumes: pairs with a trusted row are skipped. A row is trusted
only when it parses, its plan file exists and agrees with it, and the plan (if any) passes
the validator again; anything else is reported in one line, moved to
``results.rejected.csv`` and its run redone.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..errors import InputError, Notify, PlanFormatError, warn
from ..model.io import instance_to_json, load_instance, plan_from_json, save_instance, save_plan
from ..model.plan import PlanResult, Status
from ..model.tool import DEFAULT_SCALE, Robot
from ..rules import validate
from .jobs import Job, SweepSummary, build_jobs, plan_filename, safe_name
from .progress import Progress
from .results import RESULTS_CSV, Row, append_row, planner_seconds
from .suites import Entry, Suite, SuiteError, folder_entries, load_suite, suite_entries, with_overrides
from .trust import load_trusted
from .worker import RunOutcome, Task, failure_plan, kill_group, run_task


def _write_instances(entries: list[Entry], out_dir: Path) -> None:
    """Write each instance to DIR/instances/, refusing a folder whose instances differ from this sweep's."""
    folder = out_dir / "instances"
    names: dict[str, str] = {}
    todo = []
    for e in entries:
        fname = safe_name(e.instance.name) + ".json"
        if fname in names and names[fname] != e.instance.name:
            raise SuiteError(f"instances {names[fname]!r} and {e.instance.name!r} map to the same file {fname}")
        names[fname] = e.instance.name
        path = folder / fname
        if path.exists():
            try:
                same = instance_to_json(load_instance(path)) == instance_to_json(e.instance)
            except InputError:
                same = False
            if not same:
                raise SuiteError(f"{path}: differs from this sweep's instance {e.instance.name!r}; use a fresh -o DIR")
        else:
            todo.append((e.instance, path))
    for inst, path in todo:
        save_instance(inst, path)


def _record(job: Job, outcome: RunOutcome, out_dir: Path, optimum: dict[tuple[str, str], int]) -> tuple[Row, bool]:
    """Validate the worker's plan, keep the plan file, append the row. Returns the row and whether it was illegal."""
    t = job.task
    try:
        res = plan_from_json(outcome.plan_json, f"worker result for {t.instance} / {t.backend}")
    except PlanFormatError as e:
        res = PlanResult(t.instance, t.backend, Status.ERROR, (), {"error": str(e)})
    illegal = bool(res.stats.get("illegal_plan"))
    if res.instance != t.instance:
        res = PlanResult(t.instance, t.backend, Status.ERROR, (), {"error": f"worker answered for {res.instance!r}"})
    elif res.status.has_plan:
        robot = None if t.robot is None else Robot(t.robot, t.robot_scale or DEFAULT_SCALE)
        verdict = validate(job.entry.instance, res.moves, robot=robot)
        if not verdict.ok:
            illegal = True
            stats = dict(
                res.stats,
                error=f"illegal plan rejected by the validator: {verdict}",
                rejected_moves=[m.to_json() for m in res.moves],
            )
            res = PlanResult(t.instance, res.planner, Status.ERROR, (), stats)
    fname = plan_filename(t.instance, t.backend)
    save_plan(res, out_dir / "plans" / fname)
    okey = (t.instance, t.stability)
    if res.status is Status.OPTIMAL:
        optimum.setdefault(okey, res.num_moves)
    err = " ".join(str(res.stats.get("error", "")).split())[:300]
    row = Row(
        instance=t.instance,
        scenario=job.entry.scenario,
        layout=job.entry.layout,
        n=len(job.entry.instance),
        seed=job.entry.seed,
        backend=t.backend,
        status=res.status.value,
        moves=res.num_moves if res.status.has_plan else None,
        buffer_moves=res.buffer_moves if res.status.has_plan else None,
        time_s=float(res.stats.get("time_s", outcome.wall_s)),
        optimum=res.num_moves if res.status is Status.OPTIMAL else optimum.get(okey),
        stability=t.stability,
        time_limit=t.time_limit,
        wall_s=round(outcome.wall_s, 3),
        planner_s=planner_seconds(res.stats),
        plan=f"plans/{fname}",
        error=err,
        running_buffers=res.running_buffers if res.status.has_plan else None,
        **_execution_columns(res),
        plan_length=res.num_moves if res.status.has_plan else None,
    )
    append_row(out_dir / RESULTS_CSV, row)
    return row, illegal


def _execution_columns(res: PlanResult) -> dict[str, float | None]:
    """exec_time_s and tool_path_m of a plan the worker executed successfully (else empty)."""
    st = res.stats
    if not (res.status.has_plan and st.get("execution_ok")):
        return {}
    return {"exec_time_s": round(float(st["exec_time_s"]), 3), "tool_path_m": round(float(st["tool_path_m"]), 3)}


class LocalExecutor:
    """``jobs`` runs at a time on this machine, each a worker process watched by one thread."""

    def __init__(self, jobs: int = 1) -> None:
        self.jobs = jobs
        self._live: set[Any] = set()
        self._lock = threading.Lock()
        self._stopping = False
        self._pool: ThreadPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        self._pool = ThreadPoolExecutor(max_workers=self.jobs, thread_name_prefix="mortplan-run")
        return self

    def _one(self, task: Task) -> RunOutcome | None:
        if self._stopping:
            return None
        procs: list[Any] = []

        def started(proc: Any) -> None:
            with self._lock:
                self._live.add(proc)
                procs.append(proc)
                if self._stopping:
                    kill_group(proc)

        try:
            return run_task(task, on_start=started)
        finally:
            with self._lock:
                self._live.difference_update(procs)

    def run(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, RunOutcome]]:
        assert self._pool is not None, "use LocalExecutor as a context manager"
        futures = {self._pool.submit(self._one, t): t for t in tasks}
        for fut in as_completed(futures):
            out = fut.result()
            if out is not None:
                yield futures[fut], out

    def __exit__(self, *exc: object) -> None:
        self._stopping = True
        with self._lock:
            for proc in list(self._live):
                kill_group(proc)
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Runs on an existing Dask cluster: each Dask task starts one worker process on its Dask worker.

    Dask decides the parallelism (its workers' threads); ``--jobs`` does not apply.
    """

    def __init__(self, address: str) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--executor dask needs the optional extra: pip install 'mortplan[dask]'") from None
        try:
            self.client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as e:
            raise InputError(f"--scheduler {address}: cannot reach the Dask scheduler: {e}") from None
        self._futures: list[Any] = []

    def __enter__(self) -> DaskExecutor:
        return self

    def run(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, RunOutcome]]:
        import uuid

        from distributed import as_completed as dask_completed

        by_future = {}
        for t in tasks:
            key = f"mortplan-{safe_name(t.instance)}-{safe_name(t.backend)}-{uuid.uuid4().hex[:8]}"
            by_future[self.client.submit(run_task, t, pure=False, key=key)] = t
        self._futures = list(by_future)
        for fut in dask_completed(self._futures):
            t = by_future[fut]
            try:
                yield t, fut.result()
            except Exception as e:  # the Dask worker died or the task could not run there
                yield t, RunOutcome(failure_plan(t, "error", f"dask: {type(e).__name__}: {e}", 0.0), 0.0)

    def __exit__(self, *exc: object) -> None:
        if self._futures:
            self.client.cancel(self._futures)
        self.client.close()


def run_sweep(
    entries: list[Entry],
    out_dir: str | Path,
    *,
    jobs: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    grace: float = 5.0,
    threads: int = 1,
    meta: dict[str, Any] | None = None,
    notify: Notify = warn,
    progress: bool | None = None,
    execute: bool = False,
    robot: Robot | None = None,
) -> SweepSummary:
    """Run (or resume) a sweep over ``entries`` into ``out_dir``; see the module docstring for the files.

    With ``robot``, every run's rule book includes that arm's access (``--robot``)."""
    t0 = time.monotonic()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"-o {out}: exists and is not a folder")
    if executor not in ("local", "dask"):
        raise InputError(f"--executor: expected local or dask, got {executor!r}")
    if executor == "dask" and not scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS")
    if jobs < 1:
        raise InputError(f"--jobs: expected a positive integer, got {jobs}")
    all_jobs, skipped = build_jobs(entries, grace, threads, notify, execute)
    if robot is not None:
        all_jobs = [Job(replace(j.task, robot=robot.name, robot_scale=robot.scale), j.entry) for j in all_jobs]
    runner: LocalExecutor | DaskExecutor = DaskExecutor(scheduler) if executor == "dask" else LocalExecutor(jobs)
    summary = SweepSummary(out, total=len(all_jobs), skipped=skipped)
    with runner:
        _write_instances(entries, out)
        (out / "plans").mkdir(parents=True, exist_ok=True)
        run_info = dict(meta or {}, backends=sorted({j.task.backend for j in all_jobs}), instances=len(entries))
        (out / "run.json").write_text(json.dumps(run_info, indent=1) + "\n", encoding="utf-8")
        instances = {e.instance.name: e.instance for e in entries}
        done, summary.rejected = load_trusted(out, instances, notify)
        done_keys = {r.key for r in done}
        optimum: dict[tuple[str, str], int] = {}
        for r in done:
            if r.status == "optimal" and r.moves is not None:
                optimum.setdefault((r.instance, r.stability), r.moves)
        pending = [j for j in all_jobs if j.key not in done_keys]
        summary.resumed = len(all_jobs) - len(pending)
        by_key = {j.key: j for j in pending}
        bar = Progress(len(all_jobs), summary.resumed, progress)
        try:
            for task, outcome in runner.run(j.task for j in pending):
                row, illegal = _record(by_key[(task.instance, task.backend)], outcome, out, optimum)
                summary.statuses[row.status] += 1
                summary.illegal += illegal
                if illegal:
                    notify(f"{row.instance} / {row.backend}: {row.error}")
                bar.advance(row)
        except KeyboardInterrupt:
            summary.interrupted = True
        finally:
            bar.close()
    summary.wall_s = time.monotonic() - t0
    return summary


def compare(
    suite: str | None,
    out_dir: str | Path,
    *,
    instances: str | Path | None = None,
    backends: Iterable[str] | None = None,
    time_limit: float | None = None,
    stability: str | None = None,
    jobs: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    notify: Notify = warn,
    progress: bool | None = None,
    execute: bool = False,
    robot: Robot | None = None,
) -> SweepSummary:
    """What ``mortplan compare`` does: load the suite, apply the overrides, run (or resume) the sweep.

    With ``instances``, the folder's instance files replace the suite's generated ones and the
    suite (``quick`` when none is named) supplies backends, time limit and stability.
    """
    s: Suite = with_overrides(
        load_suite(suite or "quick"),
        tuple(backends) if backends is not None else None,
        time_limit,
        stability,
    )
    cache = Path(out_dir) / "instances"
    entries = folder_entries(instances, s) if instances is not None else suite_entries(s, cache)
    if not entries:
        raise SuiteError(f"{s.source}: no instances (the suite has no [[group]])")
    meta = {
        "suite": s.name,
        "suite_source": s.source,
        "description": s.description,
        "time_limit": s.time_limit,
        "stability": s.stability,
        "threads": s.threads,
        "instances_folder": str(instances) if instances is not None else None,
        "execute": s.execute or execute,
        "robot": None if robot is None else {"name": robot.name, "scale_m": robot.scale},
    }
    return run_sweep(
        entries,
        out_dir,
        jobs=jobs,
        executor=executor,
        scheduler=scheduler,
        grace=s.grace,
        threads=s.threads,
        meta=meta,
        notify=notify,
        progress=progress,
        execute=s.execute or execute,
        robot=robot,
    )
