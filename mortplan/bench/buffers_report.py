"""The running-buffers section of the comparison report: how many buffer slots each backend's plans need.

A plan's running buffers is its peak number of objects in the buffer at once
(:func:`mortplan.model.plan.running_buffers`): what a robot cell has to provide as buffer
space. The section shows its mean per backend against n, one panel per (scenario, layout),
over the rows with a plan that say it (rows written before the column existed do not).
"""

from __future__ import annotations

import statistics
from pathlib import Path

from .document import Block
from .panels import plot_mean_by_n
from .results import Row

Group = tuple[str, str, int]  # scenario, layout, n


def with_buffers(rows: list[Row]) -> list[Row]:
    """Rows with a plan whose running buffers are known."""
    return [r for r in rows if r.has_plan and r.running_buffers is not None]


def buffers_table(rows: list[Row]) -> Block:
    groups: dict[tuple[Group, str], list[int]] = {}
    for r in with_buffers(rows):
        groups.setdefault(((r.scenario, r.layout, r.n), r.backend), []).append(r.running_buffers or 0)
    out = tuple(
        (g[0], g[1], str(g[2]), backend, str(len(vals)), f"{statistics.mean(vals):.2f}", str(max(vals)))
        for (g, backend), vals in sorted(groups.items())
    )
    header = ("scenario", "layout", "n", "backend", "plans", "mean running buffers", "max")
    return Block("table", header=header, rows=out)


def plot_buffers(rows: list[Row], path: Path) -> None:
    """Mean running buffers against n, one panel per (scenario, layout), one line per backend."""
    plot_mean_by_n(with_buffers(rows), lambda r: r.running_buffers or 0, "running buffers (peak objects in the buffer)", path, integer_n=True)


def buffers_blocks(rows: list[Row], out: Path) -> list[Block]:
    """The report's running-buffers section (empty when no row says it); draws plots/running_buffers.png."""
    if not with_buffers(rows):
        return []
    png = out / "plots" / "running_buffers.png"
    plot_buffers(rows, png)
    return [
        Block("h2", "Running buffers"),
        Block(
            "p",
            "The most objects a plan holds in the buffer at once: the buffer slots a robot cell "
            "needs for it. Means over the plans of each point.",
        ),
        Block("img", "running buffers", path=str(png.relative_to(out))),
        buffers_table(rows),
    ]
