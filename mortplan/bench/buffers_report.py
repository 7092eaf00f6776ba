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
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    done = with_buffers(rows)
    panels = sorted({(r.scenario, r.layout) for r in done})
    fig = Figure(figsize=(4.4 * max(1, len(panels)), 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, max(1, len(panels)), squeeze=False)[0]
    for ax, (scenario, layout) in zip(axes, panels):
        for backend in sorted({r.backend for r in done}):
            pts: dict[int, list[int]] = {}
            for r in done:
                if (r.scenario, r.layout, r.backend) == (scenario, layout, backend):
                    pts.setdefault(r.n, []).append(r.running_buffers or 0)
            if pts:
                ns = sorted(pts)
                ax.plot(ns, [statistics.mean(pts[n]) for n in ns], marker="o", markerfacecolor="none", label=backend)
        ax.set_title(f"{scenario}, {layout}")
        ax.set_xlabel("n (objects)")
        ax.set_ylabel("running buffers (peak objects in the buffer)")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)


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
