"""The robot-time model against ``execute`` itself, and sipp's ``--objective time``.

The model's seconds are checked against the seconds a full pybullet execution (the
simulated Panda, with settling and contact checks) reports, not against numbers copied
from the model. The objective's plans are checked by the rule book (mortplan.validate),
against the ``moves`` plan's count and buffer use, and run to run.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

import mortplan
from mortplan.cli import main
from mortplan.errors import InputError
from mortplan.execution.timing import RobotTimeModel
from mortplan.model.io import save_instance
from mortplan.model.plan import running_buffers

SMALL = [
    mortplan.pyramid2d(3, "in-place", seed=0),
    mortplan.pyramid2d(4, "in-place", seed=1),
    mortplan.pyramid3d(2, "in-place", seed=0),
    mortplan.random_pile(6, "in-place", seed=3),
]


@pytest.mark.slow
@pytest.mark.parametrize("inst", SMALL, ids=lambda i: i.name)
def test_predicted_seconds_agree_with_execute_within_2_percent(inst) -> None:
    for objective in ("moves", "time"):
        res = mortplan.solve(inst, "sipp", stability="none", objective=objective)
        report = mortplan.execute(inst, res.moves)
        assert report.ok, report.describe()
        predicted = RobotTimeModel().predict(inst, res.moves)
        assert predicted == pytest.approx(report.execution_time_s, rel=0.02)
        if objective == "time":
            assert res.stats["robot_time_s"] == pytest.approx(report.execution_time_s, rel=0.02)


@pytest.mark.parametrize("seed", range(6))
def test_objective_time_keeps_the_fewest_moves_and_never_more(seed: int) -> None:
    inst = mortplan.random_pile(7 + seed % 3, "in-place", seed=seed)
    fewest = mortplan.solve(inst, "sipp", stability="none")
    fast = mortplan.solve(inst, "sipp", stability="none", objective="time")
    assert fast.status is fewest.status
    assert len(fast.moves) <= len(fewest.moves)
    assert len(fast.moves) == len(fewest.moves)  # the moves-optimum is kept, only reordered
    assert mortplan.validate(inst, fast.moves).ok
    assert Counter(fast.moves) == Counter(fewest.moves)
    assert running_buffers(fast.moves) <= running_buffers(fewest.moves)  # no extra buffer slot needed
    assert fast.stats["robot_time_s"] <= fast.stats["robot_time_moves_plan_s"]


def test_objective_time_is_faster_on_a_pyramid_and_says_by_how_much() -> None:
    inst = mortplan.pyramid2d(5, "in-place", seed=2)
    fast = mortplan.solve(inst, "sipp", stability="none", objective="time")
    model = RobotTimeModel()
    base = mortplan.solve(inst, "sipp", stability="none")
    assert fast.stats["robot_time_moves_plan_s"] == pytest.approx(model.predict(inst, base.moves), rel=1e-6)
    assert model.predict(inst, fast.moves) < model.predict(inst, base.moves)
    assert fast.stats["time_order"] == "greedy nearest-next"


def test_objective_time_is_deterministic() -> None:
    inst = mortplan.pyramid3d(3, "in-place", seed=4)
    plans = {mortplan.solve(inst, "sipp", stability="none", objective="time").moves for _ in range(3)}
    assert len(plans) == 1


@pytest.mark.parametrize("slack", [-1, 2])
def test_objective_time_respects_a_buffer_cap(slack: int) -> None:
    # one cap that costs a move (below the free plan's peak), one with room to spare
    inst = mortplan.pyramid2d(5, "in-place", seed=2)
    k = running_buffers(mortplan.solve(inst, "sipp", stability="none").moves) + slack
    capped = mortplan.solve(inst, "sipp", stability="none", max_buffers=k)
    fast = mortplan.solve(inst, "sipp", stability="none", max_buffers=k, objective="time")
    assert capped.status.has_plan and fast.status is capped.status
    assert len(fast.moves) == len(capped.moves)
    assert running_buffers(fast.moves) <= k
    assert mortplan.validate(inst, fast.moves).ok


def test_objective_time_with_physics_is_bad_input() -> None:
    with pytest.raises(InputError, match="--objective time runs with --stability none"):
        mortplan.solve(mortplan.pyramid2d(2, "in-place"), "sipp", stability="static", objective="time")


def test_cli_objective_time_writes_the_predicted_seconds(tmp_path: Path) -> None:
    inst = mortplan.pyramid2d(3, "in-place", seed=0)
    save_instance(inst, tmp_path / "p.json")
    assert main(["solve", str(tmp_path / "p.json"), "--stability", "none", "--objective", "time",
                 "-o", str(tmp_path / "plan.json")]) == 0
    stats = json.loads((tmp_path / "plan.json").read_text())["stats"]
    assert stats["robot_time_s"] > 0 and stats["robot_time_moves_plan_s"] >= stats["robot_time_s"]
    assert main(["solve", str(tmp_path / "p.json"), "--stability", "none", "-O", "objective=time",
                 "-o", str(tmp_path / "plan2.json")]) == 0
    again = json.loads((tmp_path / "plan2.json").read_text())
    assert again["moves"] == json.loads((tmp_path / "plan.json").read_text())["moves"]


@pytest.mark.slow
def test_the_benchmark_script_writes_both_plans_seconds(tmp_path: Path) -> None:
    from bench_scripts import run_benchmark

    save_instance(mortplan.pyramid2d(4, "in-place", seed=1), tmp_path / "p.json")
    out = tmp_path / "robot-time.json"
    run_benchmark("robot_time", str(tmp_path / "p.json"), "-o", str(out))
    (row,) = json.loads(out.read_text())
    assert row["moves_plan_moves"] == row["time_plan_moves"]
    assert row["executed_ok_moves"] and row["executed_ok_time"]
    assert abs(row["prediction_error_pct_moves"]) < 2 and abs(row["prediction_error_pct_time"]) < 2
    assert row["executed_s_time"] <= row["executed_s_moves"] * 1.02
