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
    recomputes it from all rows). ``time_s`` is the planner's own clock (wall time if killed)."""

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
    plan: str
    error: str
    #: with ``compare --execute``: the simulated arm's execution time (robot seconds) and cup path
    #: (metres), empty when the plan was not executed or failed a check (docs/execute.md)
    exec_time_s: float | None = None
    tool_path_m: float | None = None

    @property
    def key(self) -> tuple[str, str]:
        return (self.instance, self.backend)

    @property
    def has_plan(self) -> bool:
        return Status(self.status).has_plan


COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(Row))
_INT = {"n", "seed", "moves", "buffer_moves", "optimum"}
_FLOAT = {"time_s", "time_limit", "wall_s", "exec_time_s", "tool_path_m"}
_OPTIONAL = {"seed", "moves", "buffer_moves", "optimum", "exec_time_s", "tool_path_m"}
#: columns added after the first release: files written before them are read with these empty
_LATER = ("exec_time_s", "tool_path_m")
_EARLIER_COLUMNS = COLUMNS[: len(COLUMNS) - len(_LATER)]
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
    if len(values) == len(_EARLIER_COLUMNS):
        values = values + [""] * len(_LATER)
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
    if tuple(header) not in (COLUMNS, _EARLIER_COLUMNS):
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
    _fsync_write(p, format_row(row), "a")


def save_rejected(out_dir: str | Path, rejected: list[Rejected]) -> Path:
    """Keep the rejected lines for inspection in ``results.rejected.csv`` (appended, with reasons)."""
    p = Path(out_dir) / REJECTED_CSV
    text = "".join(f"# line {r.line}: {r.reason}\n" + r.text.rstrip("\n") + "\n" for r in rejected)
    _fsync_write(p, text, "a")
    return p
