"""Running buffers: the peak number of objects in the buffer, in every plan's stats and in compare's results."""

from __future__ import annotations

from pathlib import Path

import pytest

import mortplan
from mortplan.bench.results import read_results
from mortplan.cli import main
from mortplan.graphs import dependencies
from mortplan.model.instance import Loc
from mortplan.model.io import load_plan, save_instance
from mortplan.model.plan import running_buffers
from mortplan.rules import apply_move


def _peak_by_replay(inst, moves) -> int:
    """An independent count: replay the states and count the objects at BUFFER in each."""
    deps = dependencies(inst)
    state = deps.initial_locs()
    peak = 0
    for m in moves:
        state = apply_move(state, inst.index[m.object], m.dst)
        peak = max(peak, sum(loc is Loc.BUFFER for loc in state))
    return peak


@pytest.mark.parametrize("backend", ["sipp", "greedy", "naive"])
@pytest.mark.parametrize("seed", range(4))
def test_every_planner_reports_the_peak(backend: str, seed: int) -> None:
    inst = mortplan.random_pile(8, "in-place", seed=seed)
    res = mortplan.solve(inst, backend=backend, stability="none")
    assert res.status.has_plan
    assert res.stats["running_buffers"] == _peak_by_replay(inst, res.moves)
    assert res.to_json()["stats"]["running_buffers"] == res.stats["running_buffers"]


def test_peak_counts_objects_held_together_not_buffer_moves() -> None:
    inst = mortplan.pyramid2d(4, "in-place", seed=0)
    res = mortplan.solve(inst, backend="greedy", stability="none")
    assert running_buffers(res.moves) == _peak_by_replay(inst, res.moves)
    assert running_buffers(res.moves) <= res.buffer_moves
    assert running_buffers(()) == 0


def test_compare_writes_the_column_and_plots_it(tmp_path: Path) -> None:
    folder = tmp_path / "in"
    folder.mkdir()
    inst = mortplan.pyramid2d(3, "in-place", seed=1)
    save_instance(inst, folder / "p.json")
    out = tmp_path / "out"
    assert main(["compare", "--instances", str(folder), "--backends", "sipp,greedy", "--stability", "none",
                 "--jobs", "1", "-o", str(out)]) == 0
    rows, rejected = read_results(out / "results.csv")
    assert not rejected and len(rows) == 2
    for r in rows:
        assert r.running_buffers == _peak_by_replay(inst, load_plan(out / r.plan).moves)
    assert "running_buffers" in (out / "results.csv").read_text().splitlines()[0].split(",")
    assert "## Running buffers" in (out / "report.md").read_text()
    assert (out / "plots" / "running_buffers.png").is_file()
