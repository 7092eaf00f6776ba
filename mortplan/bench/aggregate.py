"""From results rows to the report's numbers: points per (scenario, layout, n, backend), summaries, cross-checks.

Definitions (the paper's, Sec. V):
- *success rate*: runs with a plan (``optimal`` or ``feasible``) / runs.
- *computation time*: the planner's own clock over the runs that finished (a plan, or a
  proof of infeasibility); timeouts and errors are left out, as the paper leaves out
  "unfinished ones".
- *optimality ratio*: the backend's mean buffer moves over the reference's mean buffer
  moves, over the instances where both have a plan and the reference's is proven optimal
  (a ratio of means, not a mean of ratios: the optimum of many disjoint instances needs no
  buffer move at all, which would leave a per-instance ratio undefined). It is 1 when
  neither needs a buffer move, undefined when only the backend does. The reference is
  ``sipp`` when it ran, else the backend with the most proven optima.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from importlib import resources
from typing import Any

from .results import Row

FINISHED = ("optimal", "feasible", "infeasible")
WITH_PLAN = ("optimal", "feasible")


@dataclass(frozen=True)
class Point:
    """One backend at one (scenario, layout, n)."""

    scenario: str
    layout: str
    n: int
    backend: str
    runs: int
    solved: int
    time_median: float | None
    time_min: float | None
    time_max: float | None
    time_mean: float | None
    ratio: float | None
    ratio_count: int
    extra_buffer: float | None
    #: planning time (:func:`planning_time`) over the same finished runs: what the plots show
    planner_median: float | None = None
    planner_min: float | None = None
    planner_max: float | None = None

    @property
    def success(self) -> float:
        return self.solved / self.runs if self.runs else 0.0


@dataclass(frozen=True)
class BackendSummary:
    """One backend over the whole run."""

    backend: str
    runs: int
    statuses: dict[str, int]
    time_median: float | None
    ratio: float | None
    planner_median: float | None = None
    wall_median: float | None = None

    @property
    def solved(self) -> int:
        return sum(self.statuses.get(s, 0) for s in WITH_PLAN)

    @property
    def success(self) -> float:
        return self.solved / self.runs if self.runs else 0.0


@dataclass(frozen=True)
class Analysis:
    rows: tuple[Row, ...]
    reference: str | None
    optimum: dict[tuple[str, str], int]
    points: tuple[Point, ...]
    summaries: tuple[BackendSummary, ...]
    conflicts: tuple[str, ...]

    def groups(self) -> list[tuple[str, str]]:
        """(scenario, layout) pairs in a stable order."""
        return sorted({(p.scenario, p.layout) for p in self.points})

    def backends(self) -> list[str]:
        return sorted({r.backend for r in self.rows})


def pick_reference(rows: list[Row]) -> str | None:
    """The first backend that ran and guarantees optimal plans (registry order: sipp first), else
    the backend with the most proven optima (None if nothing was proven)."""
    from ..planners.registry import optimal_planners

    exact = optimal_planners({r.backend for r in rows})
    if exact:
        return exact[0]
    counts: dict[str, int] = {}
    for r in rows:
        if r.status == "optimal":
            counts[r.backend] = counts.get(r.backend, 0) + 1
    return min(counts, key=lambda b: (-counts[b], b)) if counts else None


def optima(rows: list[Row]) -> tuple[dict[tuple[str, str], int], list[str]]:
    """Proven optimum per (instance, stability), and every disagreement between rows about it."""
    proven: dict[tuple[str, str], dict[str, int]] = {}
    for r in rows:
        if r.status == "optimal" and r.moves is not None:
            proven.setdefault((r.instance, r.stability), {})[r.backend] = r.moves
    conflicts = []
    optimum: dict[tuple[str, str], int] = {}
    for key, by_backend in sorted(proven.items()):
        if len(set(by_backend.values())) > 1:
            shown = ", ".join(f"{b} {m}" for b, m in sorted(by_backend.items()))
            conflicts.append(f"{key[0]}: backends prove different optima ({shown})")
        optimum[key] = min(by_backend.values())
    for r in rows:
        key = (r.instance, r.stability)
        if key not in optimum:
            continue
        if r.has_plan and r.moves is not None and r.moves < optimum[key]:
            conflicts.append(
                f"{r.instance}: {r.backend} found {r.moves} moves, below the proven optimum {optimum[key]}"
            )
        if r.status == "infeasible":
            conflicts.append(f"{r.instance}: {r.backend} says infeasible, but a plan of {optimum[key]} moves exists")
    return optimum, conflicts


def _ratio(rows: list[Row], ref: dict[tuple[str, str], int]) -> tuple[float | None, int, list[int]]:
    """(optimality ratio, instances it covers, extra buffer moves per instance) of ``rows`` against ``ref``."""
    pairs = [
        (r.buffer_moves, ref[(r.instance, r.stability)])
        for r in rows
        if r.has_plan and r.buffer_moves is not None and (r.instance, r.stability) in ref
    ]
    ours, theirs = sum(b for b, _ in pairs), sum(rb for _, rb in pairs)
    if theirs > 0:
        ratio: float | None = ours / theirs
    else:
        ratio = 1.0 if pairs and ours == 0 else None
    return ratio, len(pairs), [b - rb for b, rb in pairs]


def _mean(xs: list[float] | list[int]) -> float | None:
    return statistics.fmean(xs) if xs else None


def analyse(rows: list[Row]) -> Analysis:
    """Everything the report shows, from the rows alone."""
    reference = pick_reference(rows)
    optimum, conflicts = optima(rows)
    ref = {
        (r.instance, r.stability): r.buffer_moves
        for r in rows
        if r.backend == reference and r.status == "optimal" and r.buffer_moves is not None
    }
    cells: dict[tuple[str, str, int, str], list[Row]] = {}
    for r in rows:
        cells.setdefault((r.scenario, r.layout, r.n, r.backend), []).append(r)
    points = []
    for (scenario, layout, n, backend), rs in sorted(cells.items()):
        times = [r.time_s for r in rs if r.status in FINISHED]
        ptimes = [planning_time(r) for r in rs if r.status in FINISHED]
        ratio, covered, extra = _ratio(rs, ref)
        points.append(
            Point(
                scenario,
                layout,
                n,
                backend,
                runs=len(rs),
                solved=sum(r.status in WITH_PLAN for r in rs),
                time_median=statistics.median(times) if times else None,
                time_min=min(times) if times else None,
                time_max=max(times) if times else None,
                time_mean=_mean(times),
                ratio=ratio,
                ratio_count=covered,
                extra_buffer=_mean(extra),
                planner_median=statistics.median(ptimes) if ptimes else None,
                planner_min=min(ptimes) if ptimes else None,
                planner_max=max(ptimes) if ptimes else None,
            )
        )
    summaries = []
    for backend in sorted({r.backend for r in rows}):
        rs = [r for r in rows if r.backend == backend]
        statuses: dict[str, int] = {}
        for r in rs:
            statuses[r.status] = statuses.get(r.status, 0) + 1
        times = [r.time_s for r in rs if r.status in FINISHED]
        ptimes = [planning_time(r) for r in rs if r.status in FINISHED]
        walls = [r.wall_s for r in rs if r.status in FINISHED]
        summaries.append(
            BackendSummary(
                backend,
                len(rs),
                statuses,
                statistics.median(times) if times else None,
                _ratio(rs, ref)[0],
                statistics.median(ptimes) if ptimes else None,
                statistics.median(walls) if walls else None,
            )
        )
    return Analysis(tuple(rows), reference, optimum, tuple(points), tuple(summaries), tuple(conflicts))


def planning_time(row: Row) -> float:
    """The row's planning time without process start-up and imports (``planner_s``); rows written
    before that column existed fall back to the planner's own clock ``time_s``."""
    return row.planner_s if row.planner_s is not None else row.time_s


@dataclass(frozen=True)
class PaperFigure:
    """One number the paper states (see ``mortplan/data/paper_figures.toml``)."""

    scenario: str
    layout: str
    n: int | None
    backend: str
    metric: str
    value: float
    quote: str


def paper_figures() -> tuple[str, list[PaperFigure]]:
    """The paper's label and its stated figures, shipped as package data."""
    from .suites import tomllib

    text = (resources.files("mortplan") / "data" / "paper_figures.toml").read_text(encoding="utf-8")
    data: dict[str, Any] = tomllib.loads(text)
    figs = [
        PaperFigure(f["scenario"], f["layout"], f.get("n"), f["backend"], f["metric"], float(f["value"]), f["quote"])
        for f in data["figure"]
    ]
    return data["label"], figs


def ours_for(analysis: Analysis, fig: PaperFigure) -> float | None:
    """Our value of the metric a paper figure states (the mean, as the paper reports; max over n if no n)."""
    pts = [
        p
        for p in analysis.points
        if (p.scenario, p.layout, p.backend) == (fig.scenario, fig.layout, fig.backend) and fig.n in (None, p.n)
    ]
    get = {
        "time_s": lambda p: p.time_mean,
        "ratio": lambda p: p.ratio,
        "success": lambda p: p.success if p.runs else None,
        "extra_buffer_moves": lambda p: p.extra_buffer,
    }[fig.metric]
    vals = [v for v in (get(p) for p in pts) if v is not None]
    if not vals:
        return None
    return max(vals) if fig.n is None else vals[0]
