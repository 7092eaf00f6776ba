"""The symbolic frontier benchmark script: its tables from hand-made rows, merging, and a tiny real run."""

from __future__ import annotations

import json

import pytest
from bench_scripts import run_benchmark


def _row(backend, size, seed, status, moves, planner, t, objects=None):
    row = {"scenario": "pyramid2d", "size": size, "objects": objects or size * (size + 1) // 2, "seed": seed}
    return {**row, "backend": backend, "status": status, "moves": moves, "planner_s": planner, "time_s": t}


ROWS = [
    _row("symk-opt", 3, 0, "optimal", 9, 0.5, 2.0),
    _row("sipp", 3, 0, "optimal", 9, 0.01, 0.02),
    _row("symk-opt", 5, 0, "optimal", 20, 1.5, 4.0),
    _row("sipp", 5, 0, "optimal", 20, 0.03, 0.05),
    _row("symk-opt", 7, 0, "timeout", None, None, 60.0),
    _row("sipp", 7, 0, "optimal", 40, 0.1, 0.2),
]


def tables(tmp_path, rows) -> list[str]:
    """The markdown the script prints for ``rows``: the frontier table, a blank line, the sizes table."""
    path = tmp_path / "rows.json"
    path.write_text(json.dumps({"rows": rows}))
    return run_benchmark("pddl_bench", "--table", str(path)).stdout.splitlines()


def test_the_frontier_is_the_largest_size_solved_with_both_clocks(tmp_path):
    lines = tables(tmp_path, ROWS)
    frontier = lines[: lines.index("")]
    assert len(frontier) == 3
    assert frontier[2] == "| pyramid2d | symk-opt | 15 | 1.50 / 4.00 | 0.03 / 0.05 | yes | 28 objects: timeout |"


def test_the_sizes_table_has_one_line_per_size_and_backend(tmp_path):
    lines = tables(tmp_path, ROWS)
    sizes = lines[lines.index("") + 1 :]
    assert len(sizes) == 2 + 6
    assert "| pyramid2d | 28 | symk-opt | 0/1 (timeout) | - | - | - |" in sizes


@pytest.mark.slow
def test_tiny_run_stops_at_the_first_failure(tmp_path):
    out = tmp_path / "run.json"
    args = ["--engines", "fast-downward-opt", "--scenarios", "pyramid2d,pyramid3d", "--sizes", "2,3"]
    run_benchmark("pddl_bench", *args, "--time-limit", "0.05", "-o", str(out))
    rows = json.loads(out.read_text())["rows"]
    # too short for any engine: each scenario stops after its first size, sipp still runs there
    assert [(r["scenario"], r["size"], r["backend"]) for r in rows] == [
        ("pyramid2d", 2, "fast-downward-opt"), ("pyramid2d", 2, "sipp"),
        ("pyramid3d", 2, "fast-downward-opt"), ("pyramid3d", 2, "sipp"),
    ]  # fmt: skip
    assert rows[0]["status"] == "timeout" and rows[1]["status"] == "optimal"


def test_merging_runs_keeps_the_longest_limit_per_instance_and_backend(tmp_path):
    """A 60 s timeout re-run at 300 s counts with its 300 s result; sizes run once keep theirs."""
    short = {"time_limit": 60.0, "rows": ROWS}
    longer = {"time_limit": 300.0, "rows": [_row("symk-opt", 7, 0, "optimal", 40, 150.0, 170.0)]}
    a, b, out = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "all.json"
    a.write_text(json.dumps(short))
    b.write_text(json.dumps(longer))
    run_benchmark("pddl_bench", "--merge", str(a), str(b), "-o", str(out))
    merged = json.loads(out.read_text())["rows"]
    assert len(merged) == len(ROWS)
    at7 = [r for r in merged if (r["backend"], r["size"]) == ("symk-opt", 7)]
    assert [(r["status"], r["time_limit"]) for r in at7] == [("optimal", 300.0)]
    assert {r["time_limit"] for r in merged if r["size"] < 7} == {60.0}
    assert "| pyramid2d | symk-opt | 28 |" in "\n".join(tables(tmp_path, merged))
