"""``results.csv``: one row per finished (instance, backend) run, appended and synced as it finishes.

Reading is strict: a row that does not parse (a line cut short by a crash, a hand edit, a
status that is not one of mortplan's) is *rejected* with a one-line reason, never trusted.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import astuple, dataclass, fields
from pathlib import Path

from ..model.plan import Status

RESULTS_CSV = "results.csv"
REJECTED_CSV = "results.rejected.csv"


@dataclass(frozen=True)
class Row:
    """One run. ``moves``/``buffer_moves`` are None without a plan; ``optimum`` is the fewest moves
    when some backend proved it for this instance (known when the row was written; the report
    recomputes it from all rows). Three clocks, each containing the next: ``wall_s`` is the whole
    run (worker start-up, imports, everything); ``time_s`` the planner's own clock from the call
    to its return (wall time if killed), which for a symbolic engine still includes its child
    process's start-up; ``planner_s`` the planning alone (:func:`planner_seconds`), None when the
    run was killed or crashed before reporting it."""

    instance: str
    scenario: str
    layout: str
    n: int
    seed: int | None
    backend: str
    status: str
    moves: int | None
    buffer_moves: int | None
    time_s: float
    optimum: int | None
    stability: str
    time_limit: float
    wall_s: float
    planner_s: float | None
    plan: str
    error: str
    #: with ``compare --execute``: the simulated arm's execution time (robot seconds) and cup path
    #: (metres), empty when the plan was not executed or failed a check (docs/execute.md)
    exec_time_s: float | None = None
    tool_path_m: float | None = None
    #: the plan's peak number of objects in the buffer (:func:`mortplan.model.plan.running_buffers`),
    #: empty without a plan
    running_buffers: int | None = None
    #: the plan's actions: for a PDDL run those of the domain the planner was given, for a
    #: MORT-native run its moves; empty without a plan
    plan_length: int | None = None

    @property
    def key(self) -> tuple[str, str]:
        return (self.instance, self.backend)

    @property
    def has_plan(self) -> bool:
        return Status(self.status).has_plan


COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(Row))
#: columns added since the first results files; a file written before them still reads (empty values)
_ADDED: tuple[str, ...] = ("planner_s", "exec_time_s", "tool_path_m", "running_buffers", "plan_length")
_LEGACY_COLUMNS: tuple[str, ...] = tuple(c for c in COLUMNS if c not in _ADDED)
#: the header before the execution columns (planner_s already there)
_BEFORE_EXECUTION: tuple[str, ...] = tuple(
    c for c in COLUMNS if c not in ("exec_time_s", "tool_path_m", "running_buffers", "plan_length")
)
#: the header before the running-buffers column
_BEFORE_RUNNING: tuple[str, ...] = tuple(c for c in COLUMNS if c not in ("running_buffers", "plan_length"))
#: the header before plan_length
_BEFORE_PLAN_LENGTH: tuple[str, ...] = tuple(c for c in COLUMNS if c != "plan_length")
_OLDER_HEADERS = (_LEGACY_COLUMNS, _BEFORE_EXECUTION, _BEFORE_RUNNING, _BEFORE_PLAN_LENGTH)
_INT = {"n", "seed", "moves", "buffer_moves", "optimum", "running_buffers", "plan_length"}
_FLOAT = {"time_s", "time_limit", "wall_s", "planner_s", "exec_time_s", "tool_path_m"}
_OPTIONAL = {
    "seed", "moves", "buffer_moves", "optimum", "planner_s", "exec_time_s", "tool_path_m", "running_buffers",
    "plan_length",
}


def planner_seconds(stats: dict[str, object]) -> float | None:
    """The planning time in a plan's stats, without process start-up and imports.

    A planner that measures it itself says so (``planner_s``: a symbolic engine's own translate +
    search time). For sipp it is the model build + solve (+ the physics checks of its stability
    loop): ``time_build_s + time_solver_s + time_physics_s``. Other in-process planners (greedy,
    naive) start nothing, so their own clock ``time_s`` is it. None when the stats have no clock,
    or say ``planner_s: None`` (a run killed or crashed before its planner answered).

    >>> planner_seconds({"time_s": 2.5, "planner_s": 0.3})
    0.3
    >>> planner_seconds({"time_s": 2.5, "time_build_s": 0.1, "time_solver_s": 0.2})
    0.3
    >>> planner_seconds({"time_s": 0.01}), planner_seconds({"time_s": 9.0, "planner_s": None})
    (0.01, None)
    """
    if "planner_s" in stats:
        return None if stats["planner_s"] is None else float(stats["planner_s"])  # type: ignore[arg-type]
    parts = [stats.get(k) for k in ("time_build_s", "time_solver_s", "time_physics_s")]
    if parts[0] is not None or parts[1] is not None:
        return round(sum(float(p) for p in parts if p is not None), 6)  # type: ignore[arg-type]
    return float(stats["time_s"]) if stats.get("time_s") is not None else None  # type: ignore[arg-type]


_REQUIRED_TEXT = {"instance", "scenario", "layout", "backend", "status", "stability", "plan"}


@dataclass(frozen=True)
class Rejected:
    """A line of results.csv that is not trusted, and why."""

    line: int
    text: str
    reason: str


def _fmt(v: object) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def format_row(row: Row) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_fmt(v) for v in astuple(row)])
    return buf.getvalue()


def parse_row(values: list[str]) -> Row:
    """Build a :class:`Row` from CSV fields, raising ValueError with the reason when they are wrong."""
    for older in _OLDER_HEADERS:
        if len(values) == len(older) != len(COLUMNS):
            known = dict(zip(older, values, strict=True))
            values = [known.get(c, "") for c in COLUMNS]
            break
    if len(values) != len(COLUMNS):
        raise ValueError(f"expected {len(COLUMNS)} fields, got {len(values)}")
    out: dict[str, object] = {}
    for name, text in zip(COLUMNS, values, strict=True):
        if name in _INT:
            if text == "" and name in _OPTIONAL:
                out[name] = None
                continue
            try:
                val = int(text)
            except ValueError:
                raise ValueError(f"{name}: expected an integer, got {text!r}") from None
            if val < 0 and name != "seed":
                raise ValueError(f"{name}: expected a non-negative integer, got {text!r}")
            out[name] = val
        elif name in _FLOAT:
            if text == "" and name in _OPTIONAL:
                out[name] = None
                continue
            try:
                fval = float(text)
            except ValueError:
                raise ValueError(f"{name}: expected a number, got {text!r}") from None
            if not math.isfinite(fval) or fval < 0:
                raise ValueError(f"{name}: expected a non-negative number, got {text!r}")
            out[name] = fval
        else:
            if name in _REQUIRED_TEXT and not text:
                raise ValueError(f"{name}: empty")
            out[name] = text
    row = Row(**out)  # type: ignore[arg-type]
    try:
        status = Status(row.status)
    except ValueError:
        raise ValueError(f"status: expected one of {[s.value for s in Status]}, got {row.status!r}") from None
    if status.has_plan and (row.moves is None or row.buffer_moves is None):
        raise ValueError(f"status {row.status} without moves / buffer_moves")
    if row.moves is not None and row.buffer_moves is not None and row.buffer_moves > row.moves:
        raise ValueError(f"buffer_moves {row.buffer_moves} > moves {row.moves}")
    return row


def read_numbered(path: str | Path) -> tuple[list[tuple[int, str, Row]], list[Rejected]]:
    """Every well-formed row of a results file as (line number, text, row), and every line that is not.

    A missing file has no rows. A header that is not mortplan's raises ValueError: that
    file is not ours to reinterpret. A last line without its newline was cut short by a
    crash mid-write and is rejected even if its fields happen to parse.
    """
    p = Path(path)
    if not p.exists():
        return [], []
    text = p.read_text(encoding="utf-8", errors="replace")
    if not text:
        return [], []
    lines = text.splitlines(keepends=True)
    header = next(csv.reader([lines[0]]), [])
    if tuple(header) != COLUMNS and tuple(header) not in _OLDER_HEADERS:
        raise ValueError(f"{p}: line 1: expected the header {','.join(COLUMNS)}, got {lines[0].strip()[:80]!r}")
    rows: list[tuple[int, str, Row]] = []
    rejected: list[Rejected] = []
    for k, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        if not line.endswith("\n"):
            rejected.append(Rejected(k, line, "line cut short (no newline at the end of the file)"))
            continue
        try:
            rows.append((k, line, parse_row(next(csv.reader([line])))))
        except (ValueError, csv.Error) as e:
            rejected.append(Rejected(k, line, str(e)))
    return rows, rejected


def read_results(path: str | Path) -> tuple[list[Row], list[Rejected]]:
    """The well-formed rows of a results file and the rejected lines (see :func:`read_numbered`)."""
    numbered, rejected = read_numbered(path)
    return [row for _, _, row in numbered], rejected


def _fsync_write(path: Path, text: str, mode: str) -> None:
    with open(path, mode, encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def rewrite_results(path: str | Path, rows: list[Row]) -> None:
    """Replace the file atomically with a header and ``rows`` (used to drop rejected lines)."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp")
    _fsync_write(tmp, ",".join(COLUMNS) + "\n" + "".join(format_row(r) for r in rows), "w")
    os.replace(tmp, p)


def append_row(path: str | Path, row: Row) -> None:
    """Append one row (writing the header first into a new file), flushed and fsynced."""
    p = Path(path)
    if not p.exists() or p.stat().st_size == 0:
        _fsync_write(p, ",".join(COLUMNS) + "\n", "w")
    else:
        with open(p, encoding="utf-8") as f:
            first = f.readline().rstrip("\n")
        if first != ",".join(COLUMNS):  # a file from before the newer columns: rewrite it with them
            rewrite_results(p, read_results(p)[0])
    _fsync_write(p, format_row(row), "a")


def save_rejected(out_dir: str | Path, rejected: list[Rejected]) -> Path:
    """Keep the rejected lines for inspection in ``results.rejected.csv`` (appended, with reasons)."""
    p = Path(out_dir) / REJECTED_CSV
    text = "".join(f"# line {r.line}: {r.reason}\n" + r.text.rstrip("\n") + "\n" for r in rejected)
    _fsync_write(p, text, "a")
    return p
