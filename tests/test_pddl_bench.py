"""The symbolic frontier benchmark: its tables from hand-made rows, and a tiny real run."""

from __future__ import annotations

import pytest

from mortplan.benchmarks import pddl_bench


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


def test_the_frontier_is_the_largest_size_solved_with_both_clocks():
    lines = pddl_bench.frontier(ROWS).splitlines()
    assert len(lines) == 3
    assert lines[2] == "| pyramid2d | symk-opt | 15 | 1.50 / 4.00 | 0.03 / 0.05 | yes | 28 objects: timeout |"


def test_the_sizes_table_has_one_line_per_size_and_backend():
    lines = pddl_bench.sizes_table(ROWS).splitlines()
    assert len(lines) == 2 + 6
    assert "| pyramid2d | 28 | symk-opt | 0/1 (timeout) | - | - | - |" in lines


@pytest.mark.slow
def test_tiny_run_stops_at_the_first_failure(monkeypatch):
    monkeypatch.setattr(pddl_bench, "SIZES", {"pyramid2d": (2, 3), "pyramid3d": (2,), "random-pile": (5,)})
    saved = []
    scenarios = ["pyramid2d", "pyramid3d"]
    rows = pddl_bench.run(["fast-downward-opt"], scenarios, [0], 0.05, 4096, saved.append, lambda s: None)
    # too short for any engine: each scenario stops after its first size, sipp still runs there
    assert [(r["scenario"], r["size"], r["backend"]) for r in rows] == [
        ("pyramid2d", 2, "fast-downward-opt"), ("pyramid2d", 2, "sipp"),
        ("pyramid3d", 2, "fast-downward-opt"), ("pyramid3d", 2, "sipp"),
    ]  # fmt: skip
    assert rows[0]["status"] == "timeout" and rows[1]["status"] == "optimal" and len(saved) == 4


def test_merging_runs_keeps_the_longest_limit_per_instance_and_backend(tmp_path):
    """A 60 s timeout re-run at 300 s counts with its 300 s result; sizes run once keep theirs."""
    import json

    short = {"time_limit": 60.0, "rows": ROWS}
    longer = {"time_limit": 300.0, "rows": [_row("symk-opt", 7, 0, "optimal", 40, 150.0, 170.0)]}
    merged = pddl_bench.merge([short, longer])
    assert len(merged) == len(ROWS)
    at7 = [r for r in merged if (r["backend"], r["size"]) == ("symk-opt", 7)]
    assert [(r["status"], r["time_limit"]) for r in at7] == [("optimal", 300.0)]
    assert {r["time_limit"] for r in merged if r["size"] < 7} == {60.0}
    assert "| pyramid2d | symk-opt | 28 |" in pddl_bench.frontier(merged)
    a, b, out = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "all.json"
    a.write_text(json.dumps(short))
    b.write_text(json.dumps(longer))
    assert pddl_bench.main(["--merge", str(a), str(b), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["rows"] == merged
