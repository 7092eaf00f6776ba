"""The fast-downward-opt vs SIPP benchmark: its table from hand-made rows, and a tiny real run."""

from __future__ import annotations

import pytest

from mortplan.benchmarks import pddl_bench


def _row(backend, seed, status, moves, t, layers=3):
    row = {"scenario": "pyramid2d", "layers": layers, "objects": 6, "seed": seed, "backend": backend}
    return {**row, "status": status, "moves": moves, "buffer_moves": None, "time_s": t, "engine_solve_s": t / 2}


def test_table_means_over_solved_seeds():
    rows = [
        _row("fast-downward-opt", 0, "optimal", 9, 2.0),
        _row("fast-downward-opt", 1, "timeout", None, 60.0),
        _row("sipp", 0, "optimal", 9, 0.5),
        _row("sipp", 1, "optimal", 11, 0.25),
    ]
    lines = pddl_bench.table(rows).splitlines()
    assert len(lines) == 3
    assert lines[2] == "| pyramid2d | 3 | 6 | 1/2 (timeout) | 2.00 | 1.00 | 9.0 | 2/2 | 0.38 | 10.0 | 1/1 |"


@pytest.mark.slow
def test_tiny_run_stops_when_fast_downward_gives_up(monkeypatch, tmp_path):
    monkeypatch.setattr(pddl_bench, "MAX_LAYERS", {"pyramid2d": 3, "pyramid3d": 2})
    saved = []
    rows = pddl_bench.run([0], 0.05, 4096, saved.append, log=lambda s: None)  # too short for any engine
    # 2D stops after its first size (fd-opt timed out), 3D likewise: 2 sizes x 2 backends
    assert [(r["scenario"], r["layers"], r["backend"]) for r in rows] == [
        ("pyramid2d", 2, "fast-downward-opt"), ("pyramid2d", 2, "sipp"),
        ("pyramid3d", 2, "fast-downward-opt"), ("pyramid3d", 2, "sipp"),
    ]  # fmt: skip
    assert rows[0]["status"] == "timeout" and len(saved) == 2
