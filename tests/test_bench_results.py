"""results.csv is read strictly: a row that does not parse is rejected with its reason, never trusted."""

from __future__ import annotations

import csv
from dataclasses import replace

import pytest

from mortplan.bench.results import COLUMNS, Row, append_row, format_row, parse_row, read_numbered, read_results

ROW = Row(
    "p-s0",
    "pyramid2d",
    "in-place",
    6,
    0,
    "sipp",
    "optimal",
    9,
    4,
    0.25,
    9,
    "none",
    20.0,
    0.8,
    0.02,
    "plans/p-s0__sipp.json",
    "",
)
TIMEOUT = Row(
    "p-s0",
    "pyramid2d",
    "in-place",
    6,
    None,
    "greedy",
    "timeout",
    None,
    None,
    21.5,
    None,
    "none",
    20.0,
    21.6,
    None,
    "plans/p-s0__greedy.json",
    "killed after 21.6 s, (with, commas)",
)


def test_rows_round_trip_through_the_file(tmp_path):
    p = tmp_path / "results.csv"
    append_row(p, ROW)
    append_row(p, TIMEOUT)
    assert p.read_text().splitlines()[0] == ",".join(COLUMNS)
    rows, rejected = read_results(p)
    assert rows == [ROW, TIMEOUT] and rejected == []


def _line(row: Row, **change: str) -> list[str]:
    values = dict(zip(COLUMNS, next(csv.reader([format_row(row)])), strict=True))
    values.update(change)
    return [values[c] for c in COLUMNS]


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        (
            {"status": "great"},
            "status: expected one of ['optimal', 'feasible', 'infeasible', 'unsolved', 'timeout', "
            "'error'], got 'great'",
        ),
        ({"moves": "nine"}, "moves: expected an integer, got 'nine'"),
        ({"moves": ""}, "status optimal without moves / buffer_moves"),
        ({"buffer_moves": "12"}, "buffer_moves 12 > moves 9"),
        ({"time_s": "nan"}, "time_s: expected a non-negative number, got 'nan'"),
        ({"n": "-1"}, "n: expected a non-negative integer, got '-1'"),
        ({"instance": ""}, "instance: empty"),
    ],
)
def test_a_bad_field_says_which_and_why(change, reason):
    with pytest.raises(ValueError) as e:
        parse_row(_line(ROW, **change))
    assert str(e.value) == reason


def test_bad_lines_are_rejected_with_line_numbers(tmp_path):
    p = tmp_path / "results.csv"
    append_row(p, ROW)
    good = format_row(TIMEOUT)
    with open(p, "a") as f:
        f.write("garbage,line\n")
        f.write(good)
        f.write(good[: len(good) // 2])  # a write cut short by a crash
    numbered, rejected = read_numbered(p)
    assert [(k, r) for k, _, r in numbered] == [(2, ROW), (4, TIMEOUT)]
    assert [(r.line, r.reason) for r in rejected] == [
        (3, f"expected {len(COLUMNS)} fields, got 2"),
        (5, "line cut short (no newline at the end of the file)"),
    ]


def test_a_cut_line_is_rejected_even_when_its_fields_parse(tmp_path):
    p = tmp_path / "results.csv"
    append_row(p, ROW)
    # cut right after the last field separator: every field is there, the error column just empty
    text = format_row(TIMEOUT)
    p.write_text(p.read_text() + text[: text.rindex(",") + 1])
    rows, rejected = read_results(p)
    assert rows == [ROW] and [r.line for r in rejected] == [3]


def test_a_foreign_file_is_not_reinterpreted(tmp_path):
    p = tmp_path / "results.csv"
    p.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(ValueError, match="line 1: expected the header instance,scenario,"):
        read_results(p)


def test_a_file_from_before_planner_s_still_reads_and_is_upgraded_on_append(tmp_path):
    """Results written before the planner_s column (docs/results/ keeps some) parse with planner_s
    empty; appending a new row rewrites the file with the current header first."""
    old_cols = [c for c in COLUMNS if c not in ("planner_s", "exec_time_s", "tool_path_m", "running_buffers",
                                                 "plan_length")]  # the first header
    p = tmp_path / "results.csv"
    values = dict(zip(COLUMNS, next(csv.reader([format_row(ROW)])), strict=True))
    p.write_text(",".join(old_cols) + "\n" + ",".join(values[c] for c in old_cols) + "\n")
    rows, rejected = read_results(p)
    assert rejected == [] and rows == [replace(ROW, planner_s=None)]
    append_row(p, TIMEOUT)
    assert p.read_text().splitlines()[0] == ",".join(COLUMNS)
    rows, rejected = read_results(p)
    assert rejected == [] and [r.backend for r in rows] == ["sipp", "greedy"] and rows[1] == TIMEOUT
