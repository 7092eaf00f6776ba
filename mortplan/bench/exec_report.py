"""The execution section of the comparison report (``compare --execute``): robot time per backend and size.

It answers the paper's question directly: how much execution time does the reference planner
(sipp, when it ran) save over each other backend, per scenario, layout and size. Savings are
means over the instances where both backends' plans were executed without a failed check:
``1 - reference time / backend time``. The numbers are the simulated arm's (docs/execute.md).
"""

from __future__ import annotations

import statistics
from pathlib import Path

from .document import Block
from .panels import plot_mean_by_n
from .results import Row

Group = tuple[str, str, int]  # scenario, layout, n


def executed(rows: list[Row]) -> list[Row]:
    """Rows whose plan was executed successfully."""
    return [r for r in rows if r.has_plan and r.exec_time_s is not None]


def reference_backend(rows: list[Row], preferred: str | None) -> str | None:
    from ..planners.registry import optimal_planners

    names = sorted({r.backend for r in rows})
    if preferred in names:
        return preferred
    exact = optimal_planners(names)
    return exact[0] if exact else (names[0] if names else None)


def _saving(rows: list[Row], ref: str, backend: str) -> tuple[float | None, int]:
    """Mean saving of ``ref`` over ``backend`` on the instances both executed, and how many."""
    mine = {r.instance: r.exec_time_s for r in rows if r.backend == backend}
    theirs = {r.instance: r.exec_time_s for r in rows if r.backend == ref}
    both = sorted(set(mine) & set(theirs))
    vals = [1 - theirs[i] / mine[i] for i in both if mine[i]]
    return (statistics.mean(vals) if vals else None), len(vals)


def execution_table(rows: list[Row], ref: str) -> Block:
    done = executed(rows)
    groups: dict[tuple[Group, str], list[Row]] = {}
    plans: dict[tuple[Group, str], int] = {}
    for r in rows:
        if r.has_plan:
            key = ((r.scenario, r.layout, r.n), r.backend)
            plans[key] = plans.get(key, 0) + 1
    for r in done:
        groups.setdefault(((r.scenario, r.layout, r.n), r.backend), []).append(r)
    out = []
    for (g, backend), rs in sorted(groups.items()):
        same = [r for r in done if (r.scenario, r.layout, r.n) == g]
        saving, k = _saving(same, ref, backend) if backend != ref else (None, 0)
        out.append(
            (
                g[0],
                g[1],
                str(g[2]),
                backend,
                f"{len(rs)}/{plans[(g, backend)]}",
                f"{statistics.mean(r.exec_time_s for r in rs):.1f}",
                f"{statistics.mean(r.tool_path_m for r in rs if r.tool_path_m is not None):.1f}",
                "-" if saving is None else f"{100 * saving:.1f} % ({k})",
            )
        )
    header = (
        "scenario",
        "layout",
        "n",
        "backend",
        "executed / plans",
        "mean execution time (s)",
        "mean tool path (m)",
        f"{ref} saves (instances)",
    )
    return Block("table", header=header, rows=tuple(out))


def plot_execution(rows: list[Row], path: Path) -> None:
    """Mean execution time against n, one panel per (scenario, layout), one line per backend."""
    plot_mean_by_n(executed(rows), lambda r: r.exec_time_s, "execution time (s, simulated arm)", path)


def execution_blocks(rows: list[Row], out: Path, preferred: str | None) -> list[Block]:
    """The report's execution section (empty when no plan was executed); draws plots/execution.png."""
    if not executed(rows):
        return []
    ref = reference_backend(executed(rows), preferred)
    assert ref is not None
    png = out / "plots" / "execution.png"
    plot_execution(rows, png)
    return [
        Block("h2", "Execution time (simulated arm)"),
        Block(
            "p",
            f"Every plan executed by a simulated Panda in pybullet (docs/execute.md). Savings: "
            f"mean over instances of 1 - {ref}'s execution time / the backend's, where both "
            "plans passed every check.",
        ),
        Block("img", "execution time", path=str(png.relative_to(out))),
        execution_table(rows, ref),
    ]
