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
import re
import sys
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError, PlanFormatError
from ..model.instance import Instance
from ..model.io import instance_to_json, load_instance, load_plan, plan_from_json, save_instance, save_plan
from ..model.plan import PlanResult, Status
from ..model.rules import validate
from .results import RESULTS_CSV, Rejected, Row, append_row, read_numbered, rewrite_results, save_rejected
from .suites import Entry, Suite, SuiteError, folder_entries, load_suite, suite_entries, with_overrides
from .worker import RunOutcome, Task, execute, failure_plan, kill_group

Notify = Callable[[str], None]


def _stderr(msg: str) -> None:
    print(f"mortplan: warning: {msg}", file=sys.stderr, flush=True)


def safe_name(text: str) -> str:
    """A file-name-safe spelling of an instance or backend name."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "_"


def plan_filename(instance: str, backend: str) -> str:
    return f"{safe_name(instance)}__{safe_name(backend)}.json"


@dataclass(frozen=True)
class Job:
    """One run of the sweep: the task a worker gets, and the entry it came from."""

    task: Task
    entry: Entry

    @property
    def key(self) -> tuple[str, str]:
        return (self.task.instance, self.task.backend)


@dataclass
class SweepSummary:
    """What a sweep did; :meth:`line` is the one line the CLI prints at the end."""

    out_dir: Path
    total: int = 0
    resumed: int = 0
    statuses: Counter[str] = field(default_factory=Counter)
    illegal: int = 0
    rejected: int = 0
    skipped: int = 0
    wall_s: float = 0.0
    interrupted: bool = False

    @property
    def ran(self) -> int:
        return sum(self.statuses.values())

    def line(self) -> str:
        done = ", ".join(f"{n} {s}" for s, n in sorted(self.statuses.items())) or "nothing new"
        parts = [f"{self.ran} runs in {self.wall_s:.0f} s ({done})"]
        if self.resumed:
            parts.append(f"{self.resumed} already done")
        if self.skipped:
            parts.append(f"{self.skipped} skipped (stability unsupported)")
        if self.illegal:
            parts.append(f"{self.illegal} ILLEGAL plan(s) rejected")
        if self.interrupted:
            parts.append(f"interrupted, {self.total - self.resumed - self.ran} left (re-run to resume)")
        return f"compare: {'; '.join(parts)}; results in {self.out_dir / RESULTS_CSV}"


def build_jobs(entries: list[Entry], grace: float, threads: int, notify: Notify = _stderr) -> tuple[list[Job], int]:
    """Every (instance, backend) job; a backend that cannot honour a stability mode is skipped, with a note.

    Unknown backends raise :class:`~mortplan.errors.UnknownPlannerError` before anything runs.
    """
    from ..planners.registry import get_planner

    modes: dict[str, tuple[str, ...]] = {}
    for e in entries:
        for b in e.backends:
            if b not in modes:
                modes[b] = tuple(get_planner(b).stability_modes)
    jobs, skipped, noted = [], 0, set()
    for e in entries:
        data = instance_to_json(e.instance)
        for b in e.backends:
            if e.stability not in modes[b]:
                skipped += 1
                if (b, e.stability) not in noted:
                    noted.add((b, e.stability))
                    notify(
                        f"backend {b!r} does not support stability {e.stability!r} (it supports: "
                        f"{', '.join(modes[b])}); its runs with that mode are skipped"
                    )
                continue
            task = Task(e.instance.name, b, data, e.time_limit, e.stability, threads, 0, grace, e.tilt)
            jobs.append(Job(task, e))
    return jobs, skipped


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


def _check_row(row: Row, out_dir: Path, instances: dict[str, Instance]) -> str | None:
    """Why a row cannot be trusted, or None."""
    path = out_dir / row.plan
    if not path.is_file():
        return f"plan file {row.plan} is missing"
    try:
        plan = load_plan(path)
    except PlanFormatError as e:
        return f"plan file {row.plan} is unreadable: {e}"
    if plan.instance != row.instance or plan.status.value != row.status:
        said = f"{plan.instance!r} / {plan.status.value}"
        return f"plan file {row.plan} says {said}, the row {row.instance!r} / {row.status}"
    if row.has_plan:
        if (plan.num_moves, plan.buffer_moves) != (row.moves, row.buffer_moves):
            return (
                f"plan file {row.plan} has {plan.num_moves} moves ({plan.buffer_moves} to the buffer), "
                f"the row {row.moves} ({row.buffer_moves})"
            )
        inst = instances.get(row.instance)
        if inst is not None:
            verdict = validate(inst, plan.moves)
            if not verdict.ok:
                return f"plan file {row.plan} is not a legal plan: {verdict}"
    return None


def load_trusted(out_dir: Path, instances: dict[str, Instance], notify: Notify = _stderr) -> tuple[list[Row], int]:
    """The rows of DIR/results.csv that can be trusted; the others are reported, set aside and dropped."""
    csv_path = out_dir / RESULTS_CSV
    try:
        numbered, rejected = read_numbered(csv_path)
    except ValueError as e:
        raise InputError(f"{e}; not a mortplan results file, use a fresh -o DIR") from None
    good: list[Row] = []
    seen: set[tuple[str, str]] = set()
    for line, text, row in numbered:
        why = "duplicate of an earlier row for the same (instance, backend)" if row.key in seen else None
        why = why or _check_row(row, out_dir, instances)
        if why is None:
            good.append(row)
            seen.add(row.key)
        else:
            rejected.append(Rejected(line, text, why))
    rejected.sort(key=lambda r: r.line)
    for r in rejected:
        notify(f"{csv_path}: line {r.line}: {r.reason}; not trusted, that run will be redone")
    if rejected:
        kept = save_rejected(out_dir, rejected)
        rewrite_results(csv_path, good)
        notify(f"{len(rejected)} untrusted line(s) moved to {kept}")
    return good, len(rejected)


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
        verdict = validate(job.entry.instance, res.moves)
        if not verdict.ok:
            illegal = True
            stats = dict(
                res.stats,
                error=f"illegal plan rejected by the validator: {verdict}",
                rejected_moves=[m.to_json() for m in res.moves],
            )
            res = PlanResult(t.instance, res.planner, Status.ERROR, (), stats)
    elif res.moves:
        res = PlanResult(res.instance, res.planner, res.status, (), res.stats)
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
        plan=f"plans/{fname}",
        error=err,
    )
    append_row(out_dir / RESULTS_CSV, row)
    return row, illegal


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
            return execute(task, on_start=started)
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
            by_future[self.client.submit(execute, t, pure=False, key=key)] = t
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


class _Progress:
    """A rich progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, done: int, enabled: bool | None) -> None:
        from rich.console import Console

        console = Console(stderr=True)
        self.enabled = console.is_terminal if enabled is None else enabled
        self.failed = 0
        self._bar = None
        if self.enabled:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("compare"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("[red]{task.fields[failed]} failed"),
                TextColumn("{task.fields[last]}"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=console,
            )
            self._bar.start()
            self._id = self._bar.add_task("compare", total=total, completed=done, failed=0, last="")

    def advance(self, row: Row) -> None:
        if row.status not in ("optimal", "feasible", "infeasible"):
            self.failed += 1
        if self._bar is not None:
            self._bar.update(self._id, advance=1, failed=self.failed, last=f"{row.backend}: {row.status}")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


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
    notify: Notify = _stderr,
    progress: bool | None = None,
) -> SweepSummary:
    """Run (or resume) a sweep over ``entries`` into ``out_dir``; see the module docstring for the files."""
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
    all_jobs, skipped = build_jobs(entries, grace, threads, notify)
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
        bar = _Progress(len(all_jobs), summary.resumed, progress)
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
    notify: Notify = _stderr,
    progress: bool | None = None,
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
    )
