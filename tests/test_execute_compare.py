"""``compare --execute``: the execution columns of results.csv, the suite key, the report's section."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

import mortplan
from mortplan.bench.results import parse_row, read_results
from mortplan.bench.suites import SuiteError, parse_suite
from mortplan.cli import main
from mortplan.model.io import load_plan, save_instance

# the headers as files of those versions wrote them, spelled out (not derived from today's COLUMNS)
FIRST_HEADER = ("instance,scenario,layout,n,seed,backend,status,moves,buffer_moves,time_s,optimum,stability,"
                "time_limit,wall_s,plan,error").split(",")
BEFORE_EXECUTION = FIRST_HEADER[:14] + ["planner_s"] + FIRST_HEADER[14:]


def test_files_from_before_the_execution_columns_still_read(tmp_path: Path) -> None:
    row = ["p", "pyramid2d", "in-place", "3", "0", "sipp", "optimal", "4", "1", "0.1", "4", "none", "20", "0.2",
           "plans/p.json", ""]
    with_planner = row[:14] + ["0.05"] + row[14:]  # planner_s sits after wall_s
    for k, (header, values) in enumerate([(FIRST_HEADER, row), (BEFORE_EXECUTION, with_planner)]):
        path = tmp_path / f"results{k}.csv"
        with open(path, "w", newline="") as f:
            csv.writer(f).writerows([header, values])
        rows, rejected = read_results(path)
        assert not rejected and rows[0].exec_time_s is None and rows[0].tool_path_m is None
        assert rows[0].plan == "plans/p.json" and rows[0].moves == 4
    assert parse_row(with_planner + ["12.5", "3.25"]).exec_time_s == 12.5
    with pytest.raises(ValueError, match="exec_time_s"):
        parse_row(with_planner + ["-1", "3"])


def test_the_suite_key_must_be_a_boolean() -> None:
    base = {"name": "x", "backends": ["greedy"], "time_limit": 5}
    assert parse_suite({**base, "execute": True}, "x.toml").execute is True
    assert parse_suite(base, "x.toml").execute is False
    with pytest.raises(SuiteError, match="execute: expected true or false"):
        parse_suite({**base, "execute": "yes"}, "x.toml")


def test_compare_execute_records_the_robot_time_of_each_plan(tmp_path: Path) -> None:
    folder = tmp_path / "in"
    folder.mkdir()
    inst = mortplan.pyramid2d(2, "in-place", seed=1)
    save_instance(inst, folder / "p.json")
    out = tmp_path / "out"
    rc = main(["compare", "--instances", str(folder), "--backends", "sipp,greedy", "--execute", "--jobs", "1",
               "-o", str(out)])
    assert rc == 0
    rows, rejected = read_results(out / "results.csv")
    assert not rejected and len(rows) == 2
    for r in rows:
        assert r.exec_time_s is not None and r.exec_time_s > 0 and r.tool_path_m > 0
        # the same plan executed here, in this process, takes the same robot time
        again = mortplan.execute(inst, load_plan(out / r.plan).moves)
        assert r.exec_time_s == pytest.approx(again.execution_time_s, abs=1e-3)
    md = (out / "report.md").read_text()
    assert "## Execution time (simulated arm)" in md and (out / "plots" / "execution.png").is_file()


def test_compare_without_execute_leaves_the_columns_empty(tmp_path: Path) -> None:
    folder = tmp_path / "in"
    folder.mkdir()
    save_instance(mortplan.pyramid2d(2, "in-place", seed=1), folder / "p.json")
    out = tmp_path / "out"
    assert main(["compare", "--instances", str(folder), "--backends", "greedy", "--jobs", "1", "-o", str(out)]) == 0
    rows, _ = read_results(out / "results.csv")
    assert rows[0].exec_time_s is None and "Execution time" not in (out / "report.md").read_text()
