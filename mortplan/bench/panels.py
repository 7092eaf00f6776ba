"""One figure layout the report's per-size plots share: a panel per (scenario, layout), a line per backend."""

from __future__ import annotations

import statistics
from collections.abc import Callable
from pathlib import Path

from .results import Row


def plot_mean_by_n(
    rows: list[Row], value: Callable[[Row], float], ylabel: str, path: Path, *, integer_n: bool = False
) -> None:
    """The mean of ``value`` over ``rows`` against n, one panel per (scenario, layout), one line per backend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    panels = sorted({(r.scenario, r.layout) for r in rows})
    fig = Figure(figsize=(4.4 * max(1, len(panels)), 3.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, max(1, len(panels)), squeeze=False)[0]
    for ax, (scenario, layout) in zip(axes, panels):
        for backend in sorted({r.backend for r in rows}):
            pts: dict[int, list[float]] = {}
            for r in rows:
                if (r.scenario, r.layout, r.backend) == (scenario, layout, backend):
                    pts.setdefault(r.n, []).append(value(r))
            if pts:
                ns = sorted(pts)
                ax.plot(ns, [statistics.mean(pts[n]) for n in ns], marker="o", markerfacecolor="none", label=backend)
        ax.set_title(f"{scenario}, {layout}")
        ax.set_xlabel("n (objects)")
        ax.set_ylabel(ylabel)
        if integer_n:
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
