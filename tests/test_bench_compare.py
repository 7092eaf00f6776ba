"""``mortplan compare`` / ``mortplan report`` end to end on a tiny suite (naive against an exhaustive BFS)."""

from __future__ import annotations

import csv
import re
import shutil
from dataclasses import replace

import pytest
from bfs import optimum

from mortplan.bench.jobs import build_jobs
from mortplan.bench.results import COLUMNS, read_results
from mortplan.bench.runner import compare
from mortplan.bench.suites import load_suite, suite_entries
from mortplan.cli import main
from mortplan.model.io import load_instance, load_plan
from mortplan.rules import validate

PLAN_COL = COLUMNS.index("plan")

BFS = "bench_planners:BfsPlanner"
TINY = f"""
name = "tiny"
backends = ["naive", "{BFS}"]
time_limit = 20

[[group]]
scenario = "pyramid2d"
layers = [2]
instances = 2

[[group]]
scenario = "random-pile"
layouts = ["in-place"]
objects = [4]
instances = 1
"""
N_INSTANCES, N_BACKENDS = 5, 2


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """One sweep of the tiny suite, shared read-only; tests that change it work on a copy."""
    base = tmp_path_factory.mktemp("tiny")
    (base / "tiny.toml").write_text(TINY)
    code = main(["compare", "--suite", str(base / "tiny.toml"), "--jobs", "2", "-o", str(base / "out")])
    assert code == 0
    return base


def _copy(tiny_run, tmp_path):
    shutil.copy(tiny_run / "tiny.toml", tmp_path / "tiny.toml")
    shutil.copytree(tiny_run / "out", tmp_path / "out")
    return tmp_path / "out"


def _rerun(tmp_path):
    """Resume through the API (the CLI path is the fixture's); returns the summary and the warnings."""
    notes: list[str] = []
    summary = compare(str(tmp_path / "tiny.toml"), tmp_path / "out", jobs=2, notify=notes.append, progress=False)
    return summary, "\n".join(notes)


def test_every_pair_has_one_row_and_a_legal_plan(tiny_run):
    out = tiny_run / "out"
    rows, rejected = read_results(out / "results.csv")
    assert rejected == []
    assert len(rows) == N_INSTANCES * N_BACKENDS
    assert len({r.key for r in rows}) == len(rows)
    for r in rows:
        inst = load_instance(out / "instances" / f"{r.instance}.json")
        assert r.n == len(inst)
        plan = load_plan(out / r.plan)
        assert plan.status.value == r.status == ("optimal" if r.backend == BFS else "feasible")
        assert (plan.num_moves, plan.buffer_moves) == (r.moves, r.buffer_moves)
        assert validate(inst, plan.moves).ok
        best = optimum(inst)[0]  # independent ground truth
        assert r.moves >= best
        if r.backend == BFS:
            assert r.moves == r.optimum == best
        elif r.optimum is not None:  # filled when the proof was already in when the row was written
            assert r.optimum == best


def test_the_report_is_written_and_self_contained(tiny_run):
    out = tiny_run / "out"
    md = (out / "report.md").read_text()
    page = (out / "report.html").read_text()
    groups = {"pyramid2d_in-place", "pyramid2d_disjoint", "random-pile_in-place"}
    assert {p.stem for p in (out / "plots").glob("*.png")} >= groups
    for g in groups:
        assert f"(plots/{g}.png)" in md
    assert f"relative to **{BFS}**" in md
    # self-contained: every image inline, nothing fetched from elsewhere
    srcs = re.findall(r'src="([^"]*)"', page)
    assert len(srcs) >= len(groups) and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert not re.search(r"<link|<script|href=|url\(", page)
    # the naive plan is never better than the optimum: ratio >= 1 in the summary table
    naive = next(line for line in md.splitlines() if line.startswith("| naive |"))
    assert float(naive.split("|")[-2]) >= 1


def test_rerunning_resumes_and_adds_nothing(tiny_run, tmp_path, monkeypatch):
    out = _copy(tiny_run, tmp_path)
    before = (out / "results.csv").read_text()

    def no_generation(*args):
        raise AssertionError("resuming regenerated an instance it had written already")

    monkeypatch.setattr("mortplan.bench.suites.generate", no_generation)
    summary, notes = _rerun(tmp_path)
    assert (out / "results.csv").read_text() == before
    assert (summary.ran, summary.resumed, notes) == (0, N_INSTANCES * N_BACKENDS, "")


def test_the_report_rebuilds_from_the_csv_alone(tiny_run, tmp_path):
    out = _copy(tiny_run, tmp_path)
    for name in ("plots", "plans", "instances"):
        shutil.rmtree(out / name)
    for name in ("report.md", "report.html", "run.json"):
        (out / name).unlink()
    assert main(["report", str(out)]) == 0
    assert (out / "report.html").is_file() and (out / "plots" / "pyramid2d_in-place.png").is_file()
    assert "10 runs from `results.csv`" in (out / "report.md").read_text()


def _lines(out):
    return (out / "results.csv").read_text().splitlines(keepends=True)


def test_corrupt_rows_and_missing_plans_are_reported_and_redone(tiny_run, tmp_path):
    out = _copy(tiny_run, tmp_path)
    lines = _lines(out)
    fields = next(csv.reader([lines[1]]))
    fields[6] = "great"  # status
    lines[1] = ",".join(fields) + "\n"
    missing = next(csv.reader([lines[2]]))
    (out / missing[PLAN_COL]).unlink()  # its plan file
    lines.append(lines[3][:20])  # a write cut short
    (out / "results.csv").write_text("".join(lines))
    summary, err = _rerun(tmp_path)
    assert (summary.ran, summary.rejected) == (2, 3)  # the cut line was a stray copy of a trusted row
    assert "line 2: status: expected one of" in err
    assert f"line 3: plan file {missing[PLAN_COL]} is missing; not trusted, that run will be redone" in err
    assert "line 12: line cut short (no newline at the end of the file)" in err
    assert "3 untrusted line(s) moved to" in err
    rows, rejected = read_results(out / "results.csv")
    assert rejected == [] and len(rows) == N_INSTANCES * N_BACKENDS == len({r.key for r in rows})
    assert (out / missing[PLAN_COL]).is_file()
    assert "great" in (out / "results.rejected.csv").read_text()


def test_a_plan_file_that_no_longer_validates_is_not_trusted(tiny_run, tmp_path):
    out = _copy(tiny_run, tmp_path)
    rows, _ = read_results(out / "results.csv")
    row = next(r for r in rows if r.backend == "naive" and r.moves >= 4)
    plan = (out / row.plan).read_text()
    # swap the first two moves: same counts, different (illegal) plan
    moves = re.findall(r'\{"object": [^}]*\}', plan)
    (out / row.plan).write_text(plan.replace(moves[0], "@@").replace(moves[1], moves[0]).replace("@@", moves[1]))
    summary, err = _rerun(tmp_path)
    assert summary.ran == 1
    assert f"plan file {row.plan} is not a legal plan: move 1 (1-based) is illegal" in err
    assert validate(load_instance(out / "instances" / f"{row.instance}.json"), load_plan(out / row.plan).moves).ok


def test_the_report_leaves_untrusted_rows_out_and_says_so(tiny_run, tmp_path, capsys):
    out = _copy(tiny_run, tmp_path)
    (out / "results.csv").write_text("".join(_lines(out)) + "x,y\n")
    assert main(["report", str(out)]) == 0
    assert f"line 12: expected {len(COLUMNS)} fields, got 2; left out of the report" in capsys.readouterr().err
    assert "**1 row(s) of the results were not trusted**" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--backends", "naive,nosuch"], "unknown backend 'nosuch'; choose one of: "),
        (["--backends", "naive", "--executor", "dask"], "--executor dask needs --scheduler ADDRESS"),
        (["--time-limit", "0"], "--time-limit: expected a positive number, got 0.0"),
        (["--suite", "nosuch"], "unknown suite 'nosuch': expected one of paper, quick or a suite TOML file"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, args, message):
    code = main(["compare", *args, "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"mortplan: error: {message}") and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_an_output_that_is_a_file_is_refused(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    assert main(["compare", "--backends", "naive", "-o", str(tmp_path / "f")]) == 2
    assert "mortplan: error: " in capsys.readouterr().err


def test_backends_that_cannot_honour_the_stability_mode_are_skipped_with_a_note():
    notes = []
    entries = suite_entries(load_suite("quick"))[:2]
    flat = "bench_planners:FlatOnlyPlanner"
    entries = [replace(e, backends=("naive", flat), stability="pybullet") for e in entries]
    jobs, skipped = build_jobs(entries, 1.0, 1, notes.append)
    assert [j.task.backend for j in jobs] == ["naive", "naive"] and skipped == 2
    assert notes == [
        f"backend '{flat}' does not support stability 'pybullet' (it supports: none); "
        "its runs with that mode are skipped"
    ]


def test_an_illegal_plan_is_an_error_row_and_exit_1(tmp_path, capsys):
    (tmp_path / "s.toml").write_text(
        'backends = ["bench_planners:IllegalPlanner"]\ntime_limit = 5\n'
        '[[group]]\nscenario = "pyramid2d"\nlayouts = ["in-place"]\nlayers = [3]\n'
    )
    assert main(["compare", "--suite", str(tmp_path / "s.toml"), "-o", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert "1 ILLEGAL plan(s) rejected" in captured.out
    assert "returned an illegal plan" in captured.err
    rows, _ = read_results(tmp_path / "out" / "results.csv")
    assert [(r.status, r.moves) for r in rows] == [("error", None)]
