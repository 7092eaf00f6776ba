"""``compare --pddl DIR``: every backend on every blocksworld problem of a folder, with sipp's proven optimum.

DIR holds ``domain.pddl`` and problem files (``*.pddl``). Each (problem, backend) pair runs in
this process, one after another (``solve_pddl``: MORT's planners on the imported instance, the
symbolic ones on the files). The output folder gets:

* ``results.csv`` (the comparison's columns, :class:`~mortplan.bench.results.Row`): ``instance``
  is the problem file's stem, ``n`` its blocks, ``moves`` the block moves, ``plan_length`` the
  domain's actions, ``optimum`` the fewest block moves when a backend proved it;
* ``plans/<problem>--<backend>.plan``: each plan as IPC plan text;
* ``report.md``: plan lengths against the proven optimum, and times against problem size.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from pathlib import Path

from ..errors import InputError, Notify, warn
from ..model.io import write_text_atomic
from ..model.plan import Status
from ..planners.base import Options
from ..planners.blocks import PddlRun, block_moves, solve_pddl
from ..planners.registry import get_planner
from .jobs import safe_name
from .results import RESULTS_CSV, Row, append_row, planner_seconds

DEFAULT_BACKENDS = ("sipp", "greedy", "fast-downward")
DEFAULT_TIME_LIMIT = 60.0


def problems(folder: str | Path) -> tuple[Path, list[Path]]:
    """The domain file and the problem files of ``folder`` (InputError if either is missing)."""
    d = Path(folder)
    domain = d / "domain.pddl"
    if not d.is_dir():
        raise InputError(f"--pddl {folder}: not a folder")
    if not domain.is_file():
        raise InputError(f"--pddl {folder}: no domain.pddl in it")
    probs = sorted(p for p in d.glob("*.pddl") if p.name != "domain.pddl")
    if not probs:
        raise InputError(f"--pddl {folder}: no problem files (*.pddl) beside domain.pddl")
    return domain, probs


def _row(problem: Path, run: PddlRun, backend: str, time_limit: float, plan: str, optimum: int | None) -> Row:
    res = run.result
    p = run.imported.problem
    has = res.status.has_plan
    moves = (res.num_moves if res.moves else block_moves(p, run.actions)) if has else None
    buffer = None
    if has:  # a block's moves before its last one are buffer moves
        buffer = res.buffer_moves if res.moves else max(0, (moves or 0) - _blocks_moved(run))
    return Row(
        instance=problem.stem,
        scenario="blocksworld",
        layout="complete" if p.complete else "partial",
        n=len(p.blocks),
        seed=None,
        backend=backend,
        status=res.status.value,
        moves=moves,
        buffer_moves=buffer,
        time_s=float(res.stats.get("time_s", 0.0)),
        optimum=optimum,
        stability="none",
        time_limit=time_limit,
        wall_s=float(res.stats.get("time_s", 0.0)),
        planner_s=planner_seconds(res.stats),
        plan=plan,
        error=" ".join(str(res.stats.get("error", "")).split())[:300],
        plan_length=run.plan_length if has else None,
    )


def _blocks_moved(run: PddlRun) -> int:
    """How many distinct blocks the plan moves (the first argument of every pick)."""
    p = run.imported.problem
    if p.domain.style == "3-op":
        return len({args[0].lower() for _, args in run.actions})
    picks = {p.domain.actions[r][0].lower() for r in ("pickup", "unstack")}
    return len({args[0].lower() for a, args in run.actions if a.lower() in picks})


def compare_pddl(
    folder: str | Path,
    out_dir: str | Path,
    backends: Sequence[str] | None = None,
    time_limit: float | None = None,
    notify: Notify = warn,
) -> list[Row]:
    """Run ``backends`` on every problem of ``folder``; write results, plans and report.md to ``out_dir``."""
    from ..pddl.blocks_mort import plan_text

    domain, probs = problems(folder)
    names = tuple(backends) if backends else DEFAULT_BACKENDS
    for b in names:
        get_planner(b)  # an unknown name is refused before anything runs
    limit = DEFAULT_TIME_LIMIT if time_limit is None else time_limit
    out = Path(out_dir)
    (out / "plans").mkdir(parents=True, exist_ok=True)
    csv = out / RESULTS_CSV
    if csv.exists():
        csv.unlink()  # a PDDL comparison is rerun whole
    rows: list[Row] = []
    for prob in probs:
        optimum: int | None = None
        for b in names:
            run = solve_pddl(domain, prob, b, Options(time_limit=limit))
            plan = ""
            if run.result.status.has_plan:
                plan = f"plans/{safe_name(prob.stem)}--{safe_name(b)}.plan"
                write_text_atomic(out / plan, plan_text(run.actions))
            if run.result.status is Status.OPTIMAL and optimum is None:
                optimum = run.plan_length
            row = _row(prob, run, b, limit, plan, None)
            rows.append(row)
            append_row(csv, row)
            notify(f"{prob.stem}: {b} {row.status}, plan length {row.plan_length}, {row.time_s:.2f} s")
    write_text_atomic(out / "report.md", report(rows))
    return rows


def optima(rows: Sequence[Row]) -> dict[str, int]:
    """The proven fewest actions of each problem (any backend's ``optimal`` row)."""
    out: dict[str, int] = {}
    for r in rows:
        if r.status == Status.OPTIMAL.value and r.plan_length is not None:
            out.setdefault(r.instance, r.plan_length)
    return out


def report(rows: Sequence[Row]) -> str:
    """Markdown: per problem, each backend's plan length (and status, time) beside the proven optimum;
    then per backend, how far its plans are from the optimum and how its time grows with size."""
    best = optima(rows)
    backends = list(dict.fromkeys(r.backend for r in rows))
    probs = list(dict.fromkeys(r.instance for r in rows))
    by = {(r.instance, r.backend): r for r in rows}
    size = {r.instance: (r.n, r.layout) for r in rows}
    lines = ["# Blocksworld comparison", "",
             "Plan length is the domain's actions; *optimum* is the fewest, proven by an optimal backend.", "",
             "| problem | blocks | goal | optimum | " + " | ".join(backends) + " |",
             "|---|---:|---|---:|" + "---:|" * len(backends)]
    for pr in probs:
        cells = []
        for b in backends:
            r = by.get((pr, b))
            if r is None:
                cells.append("")
            elif r.plan_length is None:
                cells.append(f"{r.status} ({r.time_s:.1f} s)")
            else:
                mark = "*" if r.status == Status.OPTIMAL.value else ""
                cells.append(f"{r.plan_length}{mark} ({r.time_s:.2f} s)")
        n, goal = size[pr]
        lines.append(f"| {pr} | {n} | {goal} | {best.get(pr, '?')} | " + " | ".join(cells) + " |")
    lines += ["", "`*`: proven optimal. Times are the whole run (reading, import, planning).", "",
              "## Per backend", "",
              "| backend | plans | proven optimal | mean plan length / optimum | median time (s) | largest problem solved |",
              "|---|---:|---:|---:|---:|---:|"]
    for b in backends:
        mine = [r for r in rows if r.backend == b]
        solved = [r for r in mine if r.plan_length is not None]
        ratios = [r.plan_length / best[r.instance] for r in solved if best.get(r.instance)]
        opt = sum(1 for r in mine if r.status == Status.OPTIMAL.value)
        med = statistics.median(r.time_s for r in mine) if mine else float("nan")
        largest = max((r.n for r in solved), default=0)
        ratio = f"{statistics.mean(ratios):.3f}" if ratios else "-"
        lines.append(f"| {b} | {len(solved)}/{len(mine)} | {opt} | {ratio} | {med:.2f} | {largest} |")
    return "\n".join(lines) + "\n"
