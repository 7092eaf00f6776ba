"""The comparison report: ``DIR/report.md``, a self-contained ``DIR/report.html`` and PNG plots in ``DIR/plots/``.

Built from ``DIR/results.csv`` alone (plus, when they are there, the instance files for the
start/goal pictures and the plan files to cross-check each row), so ``mortplan report DIR``
rebuilds it at any time, also halfway through a sweep. The document is assembled once as
a list of blocks and written both as Markdown (images linked) and as HTML (images
embedded as base64, no external file, script or style sheet).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import Notify, warn
from .aggregate import Analysis, PaperFigure, Point, analyse, ours_for, paper_figures
from .document import Block, to_html, to_markdown
from .results import RESULTS_CSV
from .trust import report_rows

METRICS = {
    "ratio": "optimality ratio",
    "time_s": "time (s)",
    "success": "success rate",
    "extra_buffer_moves": "extra buffer moves",
}


@dataclass(frozen=True)
class ReportFiles:
    markdown: Path
    html: Path
    plots: tuple[Path, ...]
    rows: int
    untrusted: int


def _num(x: float | None, digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def _pct(x: float) -> str:
    return f"{100 * x:.0f} %"


def _colors(backends: list[str]) -> dict[str, Any]:
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return {b: cmap(k % 10) for k, b in enumerate(backends)}


_MARKERS = "osD^vP<>Xh"


def plot_group(
    analysis: Analysis, scenario: str, layout: str, paper: tuple[str, list[PaperFigure]], path: Path
) -> None:
    """Three panels for one (scenario, layout): optimality ratio, time (log), success rate, all vs n."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    label, figures = paper
    colors = _colors(analysis.backends())
    markers = {b: _MARKERS[k % len(_MARKERS)] for k, b in enumerate(analysis.backends())}
    pts = [p for p in analysis.points if (p.scenario, p.layout) == (scenario, layout)]
    fig = Figure(figsize=(13, 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    ax_r, ax_t, ax_s = fig.subplots(1, 3)
    ref = analysis.reference or "-"
    for backend in sorted({p.backend for p in pts}):
        mine = sorted((p for p in pts if p.backend == backend), key=lambda p: p.n)
        c, style = colors[backend], dict(marker=markers[backend], markerfacecolor="none", alpha=0.85)
        rp = [p for p in mine if p.ratio is not None]
        if rp:
            ax_r.plot([p.n for p in rp], [p.ratio for p in rp], color=c, label=backend, **style)
        tp = [p for p in mine if p.planner_median is not None]
        if tp:
            xs = [p.n for p in tp]
            ax_t.plot(xs, [max(p.planner_median, 1e-4) for p in tp], color=c, label=backend, **style)
            ax_t.fill_between(
                xs,
                [max(p.planner_min, 1e-4) for p in tp],
                [max(p.planner_max, 1e-4) for p in tp],
                color=c,
                alpha=0.18,
                linewidth=0,
            )
        ax_s.plot([p.n for p in mine], [p.success for p in mine], color=c, label=backend, **style)
    shown_paper = False
    axes = {"ratio": ax_r, "time_s": ax_t, "success": ax_s}
    for f in figures:
        if (f.scenario, f.layout) != (scenario, layout) or f.n is None or f.metric not in axes:
            continue
        if not any(p.n >= f.n for p in pts):
            continue  # our sizes do not reach the paper's point: a lone marker far right says nothing
        ax = axes[f.metric]
        ax.plot(
            [f.n],
            [f.value],
            marker="*",
            markersize=15,
            linestyle="none",
            markeredgecolor="black",
            color=colors.get(f.backend, "white"),
            label=None if shown_paper else label,
        )
        ax.annotate(f"paper {f.backend}", (f.n, f.value), textcoords="offset points", xytext=(6, 6), fontsize=7)
        shown_paper = True
    ax_r.set_title(f"optimality ratio (buffer moves / {ref}'s)")
    ax_t.set_title("planner time (planner_s): median, min-max band")
    ax_t.set_yscale("log")
    ax_t.set_ylabel("s")
    ax_s.set_title("success rate")
    ax_s.set_ylim(-0.05, 1.05)
    for ax in (ax_r, ax_t, ax_s):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("n (objects)")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle(f"{scenario}, {layout}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)


def _render_pictures(out: Path, analysis: Analysis, notify: Notify) -> tuple[list[tuple[str, str, Path]], str | None]:
    """A start/goal picture of one instance per scenario, when the instance files and the renderer are there."""
    try:
        from ..render import render_instance
    except ImportError:
        return [], "start/goal pictures are missing: mortplan.render is not available"
    from ..model.io import load_instance
    from .jobs import safe_name

    pictures = []
    for scenario in sorted({r.scenario for r in analysis.rows}):
        names = sorted({r.instance for r in analysis.rows if r.scenario == scenario}, key=lambda s: (len(s), s))
        for name in names:
            src = out / "instances" / f"{safe_name(name)}.json"
            if not src.is_file():
                continue
            png = out / "plots" / f"instance_{safe_name(scenario)}.png"
            try:
                render_instance(load_instance(src), png)
            except Exception as e:  # a picture is a nicety; the report stands without it
                notify(f"could not render {src}: {type(e).__name__}: {e}")
                break
            pictures.append((scenario, name, png))
            break
    return pictures, None


def _summary_table(analysis: Analysis) -> Block:
    statuses = ["optimal", "feasible", "infeasible", "unsolved", "timeout", "error"]
    rows = []
    for s in analysis.summaries:
        rows.append(
            (
                s.backend,
                str(s.runs),
                *(str(s.statuses.get(k, 0)) for k in statuses),
                _pct(s.success),
                _num(s.planner_median),
                _num(s.time_median),
                _num(s.wall_median),
                _num(s.ratio),
            )
        )
    header = (
        "backend",
        "runs",
        *statuses,
        "success",
        "median planner time (s)",
        "median time (s)",
        "median wall time (s)",
        "mean ratio",
    )
    return Block("table", header=header, rows=tuple(rows))


def _group_table(points: list[Point]) -> Block:
    rows = []
    for p in sorted(points, key=lambda p: (p.n, p.backend)):
        band = "-" if p.time_median is None else f"{_num(p.time_median)} [{_num(p.time_min)}, {_num(p.time_max)}]"
        pband = "-"
        if p.planner_median is not None:
            pband = f"{_num(p.planner_median)} [{_num(p.planner_min)}, {_num(p.planner_max)}]"
        ratio = _num(p.ratio) + (f" ({p.ratio_count})" if p.ratio_count != p.solved else "")
        rows.append(
            (
                str(p.n),
                p.backend,
                str(p.runs),
                f"{p.solved} ({_pct(p.success)})",
                pband,
                band,
                _num(p.time_mean),
                ratio,
                _num(p.extra_buffer),
            )
        )
    header = (
        "n",
        "backend",
        "runs",
        "solved",
        "planner time median [min, max] (s)",
        "time median [min, max] (s)",
        "mean time (s)",
        "ratio (instances, if fewer)",
        "mean extra buffer moves",
    )
    return Block("table", header=header, rows=tuple(rows))


def _paper_table(analysis: Analysis, label: str, figures: list[PaperFigure]) -> Block:
    rows = []
    for f in figures:
        ours = ours_for(analysis, f)
        rows.append(
            (
                f.scenario,
                f.layout,
                "all (max)" if f.n is None else str(f.n),
                f.backend,
                METRICS[f.metric],
                _num(f.value),
                _num(ours),
                f.quote,
            )
        )
    header = ("scenario", "layout", "n", "backend", "metric", label, "ours (mean)", "paper's words")
    return Block("table", header=header, rows=tuple(rows))


def document(
    out: Path,
    analysis: Analysis,
    untrusted: int,
    plots: dict[tuple[str, str], Path],
    pictures: list[tuple[str, str, Path]],
    picture_note: str | None,
) -> list[Block]:
    """The report as blocks, in reading order."""
    label, figures = paper_figures()
    info: dict[str, Any] = {}
    if (out / "run.json").is_file():
        try:
            info = json.loads((out / "run.json").read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            info = {}
    blocks = [Block("h1", f"mortplan compare: {info.get('suite', out.name)}")]
    facts = [f"{len(analysis.rows)} runs from `{RESULTS_CSV}`"]
    if info:
        facts.append(
            f"suite {info.get('suite')} ({info.get('suite_source')}), time limit {info.get('time_limit')} s, "
            f"stability {info.get('stability')}, {info.get('threads')} thread(s) per run"
        )
    if analysis.reference:
        facts.append(f"optimality ratios are relative to **{analysis.reference}**")
    blocks.append(Block("p", "; ".join(facts) + "."))
    if untrusted:
        blocks.append(
            Block(
                "p",
                f"**{untrusted} row(s) of the results were not trusted** (corrupt, duplicate or "
                "without their plan file) and are left out; see the warnings of `mortplan report`.",
            )
        )
    blocks.append(Block("h2", "Summary per backend"))
    blocks.append(_summary_table(analysis))
    blocks.append(Block("h2", "Cross-checks"))
    if analysis.conflicts:
        blocks.append(Block("p", "**The backends disagree** — a bug in one of them:"))
        blocks.append(Block("table", header=("conflict",), rows=tuple((c,) for c in analysis.conflicts)))
    else:
        blocks.append(
            Block(
                "p",
                f"{len(analysis.optimum)} instance(s) have a proven optimum; no backend proves a "
                "different one, finds a shorter plan or calls one of them infeasible.",
            )
        )
    for scenario, layout in analysis.groups():
        blocks.append(Block("h2", f"{scenario}, {layout}"))
        if (scenario, layout) in plots:
            blocks.append(Block("img", f"{scenario}, {layout}", path=str(plots[(scenario, layout)].relative_to(out))))
        blocks.append(_group_table([p for p in analysis.points if (p.scenario, p.layout) == (scenario, layout)]))
    blocks.append(Block("h2", f"Beside the paper: {label}"))
    blocks.append(
        Block(
            "p",
            "The paper states these figures in its text (its plots carry no data); ours are "
            "means over the same points of this run. Different machine, solver and instances: "
            "compare trends, not digits.",
        )
    )
    blocks.append(_paper_table(analysis, label, figures))
    if pictures or picture_note:
        blocks.append(Block("h2", "Instances (start and goal)"))
        for scenario, name, png in pictures:
            blocks.append(Block("h3", f"{scenario}: {name}"))
            blocks.append(Block("img", name, path=str(png.relative_to(out))))
        if picture_note:
            blocks.append(Block("p", picture_note + "."))
    blocks.append(Block("h2", "Definitions"))
    blocks.append(
        Block(
            "p",
            "Success rate: runs with a plan / runs. Three clocks, over runs that finished (a plan or "
            "a proof of infeasibility), timeouts and errors left out: planner time (planner_s) is "
            "the planning alone, without process start-up and imports (a symbolic engine's own "
            "translate + search time, sipp's model build + solve); time (time_s) is the planner's "
            "own clock from call to return (for a symbolic engine it includes starting its child "
            "process and unified-planning); wall time (wall_s) is the whole run, worker start-up "
            "included. The time plots show planner time. "
            "Optimality ratio: mean buffer moves / the reference's mean buffer moves, over the "
            "instances where both have a plan and the reference's is proven optimal (1 when neither "
            "needs a buffer move). Every plan was validated before its row was written.",
        )
    )
    return blocks


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def build_report(out_dir: str | Path, notify: Notify = warn) -> ReportFiles:
    """(Re)build ``report.md``, ``report.html`` and ``plots/*.png`` in ``out_dir`` from its results.csv."""
    out = Path(out_dir)
    rows, untrusted = report_rows(out, notify)
    analysis = analyse(rows)
    for c in analysis.conflicts:
        notify(f"cross-check: {c}")
    paper = paper_figures()
    plots: dict[tuple[str, str], Path] = {}
    from .jobs import safe_name

    for scenario, layout in analysis.groups():
        png = out / "plots" / f"{safe_name(scenario)}_{safe_name(layout)}.png"
        plot_group(analysis, scenario, layout, paper, png)
        plots[(scenario, layout)] = png
    pictures, note = _render_pictures(out, analysis, notify)
    blocks = document(out, analysis, untrusted, plots, pictures, note)
    from .exec_report import execution_blocks

    extra = execution_blocks(rows, out, analysis.reference)
    if extra:  # compare --execute: before the definitions
        at = next(k for k, b in enumerate(blocks) if b.kind == "h2" and b.text == "Definitions")
        blocks[at:at] = extra
        plots[("execution", "")] = out / "plots" / "execution.png"
    from .buffers_report import buffers_blocks

    extra = buffers_blocks(rows, out)
    if extra:  # before the definitions
        at = next(k for k, b in enumerate(blocks) if b.kind == "h2" and b.text == "Definitions")
        blocks[at:at] = extra
        plots[("running_buffers", "")] = out / "plots" / "running_buffers.png"
    md, page = out / "report.md", out / "report.html"
    _write_text(md, to_markdown(blocks))
    _write_text(page, to_html(blocks, out))
    return ReportFiles(md, page, tuple(plots.values()) + tuple(p for _, _, p in pictures), len(rows), untrusted)
