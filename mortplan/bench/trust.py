"""Which rows of a results.csv can be trusted: one rule for resuming a sweep and for reports.

A row is trusted only when it parses, it is the first for its (instance, backend), its plan
file exists and agrees with it (instance, status, move and buffer counts), and its plan (if
any) passes the validator again on the sweep's own copy of the instance. A folder with no
``plans/`` at all (a results.csv shared on its own) can only be screened for duplicates.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, Notify, PlanFormatError
from ..model.instance import Instance
from ..model.io import load_instance, load_plan
from ..rules import validate
from .results import RESULTS_CSV, Rejected, Row, read_numbered, rewrite_results, save_rejected


def row_problem(row: Row, out_dir: Path, instances: dict[str, Instance]) -> str | None:
    """Why a row cannot be trusted, or None."""
    path = out_dir / row.plan
    if not path.is_file():
        return f"plan file {row.plan} is missing"
    try:
        plan = load_plan(path)
    except PlanFormatError as e:
        return f"plan file {row.plan} is unreadable: {e}"
    if plan.instance != row.instance or plan.status.value != row.status:
        said = f"{plan.instance!r} / {plan.status.value}"
        return f"plan file {row.plan} says {said}, the row {row.instance!r} / {row.status}"
    if row.has_plan:
        if (plan.num_moves, plan.buffer_moves) != (row.moves, row.buffer_moves):
            return (
                f"plan file {row.plan} has {plan.num_moves} moves ({plan.buffer_moves} to the buffer), "
                f"the row {row.moves} ({row.buffer_moves})"
            )
        inst = instances.get(row.instance)
        if inst is not None:
            verdict = validate(inst, plan.moves)
            if not verdict.ok:
                return f"plan file {row.plan} is not a legal plan: {verdict}"
    return None


def sweep_instances(out_dir: Path) -> dict[str, Instance]:
    """The instances a sweep wrote to DIR/instances/, by name (unreadable files are left out)."""
    found: dict[str, Instance] = {}
    for path in sorted((out_dir / "instances").glob("*.json")):
        try:
            inst = load_instance(path)
        except InputError:
            continue
        found[inst.name] = inst
    return found


def screen_rows(out_dir: Path, instances: dict[str, Instance]) -> tuple[list[Row], list[Rejected]]:
    """(trusted rows, rejected lines sorted by line number) of DIR/results.csv."""
    csv_path = out_dir / RESULTS_CSV
    try:
        numbered, rejected = read_numbered(csv_path)
    except ValueError as e:
        raise InputError(f"{e}; not a mortplan results file, use a fresh -o DIR") from None
    good: list[Row] = []
    seen: set[tuple[str, str]] = set()
    with_plans = (out_dir / "plans").is_dir()
    for line, text, row in numbered:
        why = "duplicate of an earlier row for the same (instance, backend)" if row.key in seen else None
        why = why or (row_problem(row, out_dir, instances) if with_plans else None)
        if why is None:
            good.append(row)
            seen.add(row.key)
        else:
            rejected.append(Rejected(line, text, why))
    rejected.sort(key=lambda r: r.line)
    return good, rejected


def load_trusted(out_dir: Path, instances: dict[str, Instance], notify: Notify) -> tuple[list[Row], int]:
    """Resuming a sweep: the trusted rows; the others are reported, set aside and dropped (to be redone)."""
    good, rejected = screen_rows(out_dir, instances)
    csv_path = out_dir / RESULTS_CSV
    for r in rejected:
        notify(f"{csv_path}: line {r.line}: {r.reason}; not trusted, that run will be redone")
    if rejected:
        kept = save_rejected(out_dir, rejected)
        rewrite_results(csv_path, good)
        notify(f"{len(rejected)} untrusted line(s) moved to {kept}")
    return good, len(rejected)


def report_rows(out_dir: Path, notify: Notify) -> tuple[list[Row], int]:
    """Building a report: the trusted rows; the others are named and left out (nothing is rewritten)."""
    csv_path = out_dir / RESULTS_CSV
    if not csv_path.is_file():
        raise InputError(f"{csv_path}: no such file (run mortplan compare -o {out_dir} first)")
    good, rejected = screen_rows(out_dir, sweep_instances(out_dir))
    for r in rejected:
        notify(f"{csv_path}: line {r.line}: {r.reason}; left out of the report")
    return good, len(rejected)
