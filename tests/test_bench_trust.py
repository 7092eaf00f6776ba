"""Resuming a sweep and building a report trust the same rows, by one rule (mortplan.bench.trust)."""

from __future__ import annotations

from pathlib import Path

from mortplan import pyramid2d, save_instance, save_plan, solve, validate
from mortplan.bench.results import RESULTS_CSV, Row, append_row, read_results
from mortplan.bench.trust import load_trusted, report_rows
from mortplan.model.plan import Move, PlanResult


def _sweep(tmp: Path) -> tuple[Path, dict]:
    """A two-run sweep folder written by hand: one honest row, one whose plan file was swapped."""
    out = tmp / "out"
    inst = pyramid2d(3, "in-place", seed=1)
    save_instance(inst, out / "instances" / "p.json")
    res = solve(inst, "greedy", stability="none")
    save_plan(res, out / "plans" / "good.json")
    # same length, same buffer count, but two neighbouring moves swapped so that the plan breaks a rule
    bad_moves = next(m for m in _swaps(res.moves) if not validate(inst, m).ok)
    bad = PlanResult(inst.name, "naive", res.status, bad_moves, {})
    save_plan(bad, out / "plans" / "bad.json")
    for backend, plan in (("greedy", "good"), ("naive", "bad")):
        row = Row(
            inst.name,
            "pyramid2d",
            "in-place",
            len(inst),
            1,
            backend,
            res.status.value,
            res.num_moves,
            res.buffer_moves,
            0.1,
            None,
            "none",
            10.0,
            0.2,
            None,
            f"plans/{plan}.json",
            "",
        )
        append_row(out / RESULTS_CSV, row)
    return out, {inst.name: inst}


def _swaps(moves: tuple[Move, ...]):
    for k in range(len(moves) - 1):
        m = list(moves)
        m[k], m[k + 1] = m[k + 1], m[k]
        yield tuple(m)


def test_report_and_resume_refuse_the_same_tampered_row(tmp_path: Path):
    out, instances = _sweep(tmp_path)
    report_notes: list[str] = []
    rows, untrusted = report_rows(out, report_notes.append)
    assert [r.backend for r in rows] == ["greedy"] and untrusted == 1
    assert "plans/bad.json is not a legal plan" in report_notes[0]
    # the report leaves the file alone; resuming sets the row aside and rewrites results.csv
    assert len(read_results(out / RESULTS_CSV)[0]) == 2
    resume_notes: list[str] = []
    rows2, rejected = load_trusted(out, instances, resume_notes.append)
    assert [r.backend for r in rows2] == ["greedy"] and rejected == 1
    assert "plans/bad.json is not a legal plan" in resume_notes[0]
    assert [r.backend for r in read_results(out / RESULTS_CSV)[0]] == ["greedy"]
