"""The sweep's units of work: one job per (instance, backend), and the summary of what ran."""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import Notify, warn
from ..model.io import instance_to_json
from .results import RESULTS_CSV
from .suites import Entry
from .worker import Task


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


def build_jobs(entries: list[Entry], grace: float, threads: int, notify: Notify = warn) -> tuple[list[Job], int]:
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
            task = Task(e.instance.name, b, data, e.time_limit, e.stability, threads, 0, grace)
            jobs.append(Job(task, e))
    return jobs, skipped
