"""SIPP's options: time limits (incumbent -> feasible with bound and gap; none -> timeout),
threads and seed (same input, same plan), solver choice, and the CLI's exit codes."""

from __future__ import annotations

import json

import pytest

from mortplan import pyramid2d, pyramid3d, solve, validate
from mortplan.cli import main
from mortplan.model.io import save_instance
from mortplan.model.plan import Status

# the paper's permutation model on the whole graph needs seconds to prove this one
SLOW = {"formulation": "perm", "decompose": False, "stability": "none"}


def test_time_limit_with_incumbent_is_feasible_with_bound_and_gap():
    inst = pyramid2d(11, "in-place", 0)
    best = solve(inst, "sipp", stability="none").num_moves
    res = solve(inst, "sipp", time_limit=0.3, **SLOW)
    assert res.status is Status.FEASIBLE
    assert validate(inst, res.moves).ok
    assert res.num_moves >= best
    assert res.stats["best_bound"] <= best <= res.num_moves
    assert res.stats["gap"] == pytest.approx((res.num_moves - res.stats["best_bound"]) / res.num_moves)
    assert res.stats["gap"] > 0


def test_time_limit_without_incumbent_is_timeout(tmp_path, capsys):
    inst = pyramid3d(7, "in-place", 0)
    res = solve(inst, "sipp", time_limit=1e-3, warm_start=False, **SLOW)
    assert res.status is Status.TIMEOUT and res.moves == ()


def test_cli_exit_codes_and_summary(tmp_path, capsys):
    path = tmp_path / "p.json"
    save_instance(pyramid2d(4, "in-place", 2), path)
    out = tmp_path / "plan.json"
    assert main(["solve", str(path), "--backend", "sipp", "--stability", "none", "-o", str(out)]) == 0
    line = capsys.readouterr().out
    for word in ("status optimal", "moves", "buffer moves", "time", "gap 0"):
        assert word in line
    plan = json.loads(out.read_text())
    assert plan["status"] == "optimal" and plan["stats"]["gap"] == 0.0
    assert plan["stats"]["moves"] == len(plan["moves"])
    for key in ("time_s", "variables", "constraints", "objective", "best_bound", "solver_status"):
        assert key in plan["stats"]
    assert main(["validate", str(path), str(out)]) == 0
    # --solver mip gives the same optimum
    out2 = tmp_path / "plan2.json"
    assert main(["solve", str(path), "--backend", "sipp", "--stability", "none", "--solver", "mip", "-o", str(out2)]) == 0
    assert len(json.loads(out2.read_text())["moves"]) == len(plan["moves"])
    capsys.readouterr()
    assert main(["solve", str(path), "--backend", "sipp", "--solver", "gurobi"]) == 2
    assert "backend 'sipp' option solver: got 'gurobi'; choose one of: cp-sat, mip" in capsys.readouterr().err


def test_threads_and_seed_make_runs_repeatable():
    inst = pyramid3d(4, "in-place", 5)
    a = solve(inst, "sipp", stability="none", threads=1, seed=3)
    b = solve(inst, "sipp", stability="none", threads=1, seed=3)
    assert a.moves == b.moves


@pytest.mark.parametrize("formulation,search", [("order", "core"), ("cycles", "core"), ("cycles", "maxsat")])
def test_progress_reports_improvements_and_the_plan_keeps_them(formulation, search):
    inst = pyramid3d(7, "in-place", 1)
    events = []
    res = solve(
        inst, "sipp", stability="none", time_limit=60, formulation=formulation, search=search, progress=events.append
    )
    assert res.status is Status.OPTIMAL
    assert events and events == res.stats["incumbents"]
    incs, bounds = [e["incumbent"] for e in events], [e["bound"] for e in events]
    assert incs == sorted(incs, reverse=True) and bounds == sorted(bounds)
    assert all(b <= i for i, b in zip(incs, bounds))
    assert incs[-1] == bounds[-1] == res.num_moves and events[-1]["gap"] == 0
    assert len(events) >= 2  # it starts from greedy's repaired plan and a trivial bound


def test_cli_shows_progress_on_stderr_with_a_time_limit(tmp_path, capsys):
    path = tmp_path / "p.json"
    save_instance(pyramid3d(6, "in-place", 1), path)
    assert main(["solve", str(path), "--backend", "sipp", "--stability", "none", "--time-limit", "30"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err and all("incumbent" in line and "bound" in line and "gap" in line for line in err)
    assert err[-1].endswith("gap 0.00 %")


@pytest.mark.parametrize("opts", [{"solver": "mip"}, {"search": "maxsat"}], ids=["mip", "maxsat"])
def test_cycles_with_a_short_time_limit_returns_its_incumbent_with_a_bound(opts):
    inst = pyramid3d(9, "in-place", 1)
    res = solve(inst, "sipp", stability="none", time_limit=0.5, formulation="cycles", **opts)
    assert res.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert validate(inst, res.moves).ok
    assert res.stats["best_bound"] <= res.num_moves
    assert res.stats["gap"] == pytest.approx((res.num_moves - res.stats["best_bound"]) / res.num_moves)
    assert res.stats["incumbents"][-1]["incumbent"] == res.num_moves
