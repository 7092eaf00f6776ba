"""``mortplan execute``: the report contract, exit codes, and each check catching what it should.

Expected verdicts do not come from the executor: the toppling plan is the hand-worked
removal-order pile of test_physics_piles (its direct pybullet simulation, ``falls``,
confirms it here), the tall tower's height is arithmetic on the instance, and slot
overlaps are recomputed from the report's own move list.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from test_physics_piles import REMOVAL, boxes_of, falls

import mortplan
from mortplan.cli import main
from mortplan.execution import ExecuteSettings, execute
from mortplan.execution.layout import DEFAULT_SCALE, peak_buffer, plan_layout
from mortplan.execution.motion import joint_time, path_time, segment_time
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import instance_to_json
from mortplan.model.plan import Move
from mortplan.rules import apply_move

S, G, B = Loc.START, Loc.GOAL, Loc.BUFFER
REPORT_KEYS = {"format", "instance", "robot", "ok", "execution_time_s", "tool_path_m", "moves_executed", "moves",
               "failure"}
MOVE_KEYS = {"index", "object", "from", "to", "t_start_s", "t_end_s", "tool_path_m", "slot", "ok", "reason"}


def cubes(name: str, spec: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]]) -> Instance:
    """Unit cubes id -> (start centre, goal centre)."""
    return Instance(name, tuple(MortObject(k, Shape.make_box(1, 1, 1), Pose(*s), Pose(*g)) for k, (s, g) in spec.items()))


def write(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data))
    return path


def plan_json(instance: str, moves: list[Move]) -> dict:
    return {"format": "mort-plan/1", "instance": instance, "planner": "hand", "status": "feasible",
            "moves": [m.to_json() for m in moves]}


TOWER = cubes("tower", {"a": ((0, 0, 0.5), (0, 0, 2.5)), "b": ((0, 0, 1.5), (0, 0, 1.5)),
                        "c": ((0, 0, 2.5), (0, 0, 0.5))})


@pytest.fixture(scope="module")
def tower_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, dict, list[Move], Path]:
    d = tmp_path_factory.mktemp("tower")
    write(d / "tower.json", instance_to_json(TOWER))
    plan = mortplan.solve(TOWER, backend="sipp", stability="none")
    write(d / "plan.json", plan.to_json())
    rc = main(["execute", str(d / "tower.json"), str(d / "plan.json"), "-o", str(d / "run.json"),
               "--gif", str(d / "run.gif")])
    return rc, json.loads((d / "run.json").read_text()), list(plan.moves), d


def test_reversed_tower_executes_with_a_complete_report(tower_run) -> None:
    rc, rep, moves, _ = tower_run
    assert rc == 0
    assert REPORT_KEYS <= set(rep) and rep["format"] == "mort-execution/1" and rep["robot"] == "panda"
    assert rep["ok"] is True and rep["failure"] is None
    assert len(moves) == 6  # the rule book's answer for this tower (docs: paper-notes, point 2)
    assert rep["moves_executed"] == len(rep["moves"]) == len(moves)
    assert rep["execution_time_s"] > 0 and rep["tool_path_m"] > 0
    t = 0.0
    for k, (m, r) in enumerate(zip(moves, rep["moves"])):
        assert MOVE_KEYS <= set(r)
        assert (r["index"], r["object"], r["from"], r["to"]) == (k, m.object, m.src.value, m.dst.value)
        assert r["ok"] and r["reason"] is None
        assert r["t_start_s"] == pytest.approx(t, abs=1e-5) and r["t_end_s"] > r["t_start_s"]
        assert (r["slot"] is None) == (B not in (m.src, m.dst))
        t = r["t_end_s"]
    assert rep["execution_time_s"] == pytest.approx(t, abs=1e-5)
    assert rep["tool_path_m"] == pytest.approx(sum(r["tool_path_m"] for r in rep["moves"]), abs=1e-4)


def test_storyboard_has_a_frame_per_move(tower_run) -> None:
    from PIL import Image

    _, rep, moves, d = tower_run
    with Image.open(d / "run.gif") as im:
        assert im.n_frames == len(moves) + 1


def test_same_report_twice(tower_run, tmp_path: Path) -> None:
    _, first, _, d = tower_run
    assert main(["execute", str(d / "tower.json"), str(d / "plan.json"), "-o", str(tmp_path / "again.json")]) == 0
    assert json.loads((tmp_path / "again.json").read_text()) == first


# --- stability: the removal-order pile of test_physics_piles, with a harmless first move -----------

TOPPLE = Instance("topple", REMOVAL.objects + (MortObject("E", Shape.make_box(1, 1, 1), Pose(4, 0, 0.5),
                                                          Pose(4, 2, 0.5)),))
BAD = [Move("E", S, G), Move("C", S, G), Move("D", S, G), Move("B", S, G), Move("A", S, G)]


def test_a_toppling_plan_is_stopped_at_the_move_that_topples(tmp_path: Path, capsys) -> None:
    state = (S, S, S, S, S)
    state = apply_move(apply_move(state, 4, G), 2, G)  # after E, then C
    assert falls([b for b in boxes_of(TOPPLE, state)])  # pybullet alone agrees that B tips under D
    inst = write(tmp_path / "t.json", instance_to_json(TOPPLE))
    plan = write(tmp_path / "p.json", plan_json("topple", BAD))
    rc = main(["execute", str(inst), str(plan), "-o", str(tmp_path / "r.json")])
    assert rc == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "move 2 (1-based)" in err[0] and "stability" in err[0]
    rep = json.loads((tmp_path / "r.json").read_text())
    assert rep["ok"] is False and rep["failure"]["move"] == 1 and rep["failure"]["check"] == "stability"
    assert rep["moves_executed"] == 1 and [m["ok"] for m in rep["moves"]] == [True, False]
    assert "'D'" in rep["moves"][1]["reason"] or "'B'" in rep["moves"][1]["reason"]


def test_the_good_order_of_the_same_pile_executes() -> None:
    good = [Move("E", S, G), Move("D", S, G), Move("C", S, G), Move("B", S, G), Move("A", S, G)]
    rep = execute(TOPPLE, good)
    assert rep.ok, rep.describe()


# --- reach -----------------------------------------------------------------------------------------


def test_a_pose_out_of_reach_is_refused_before_simulation(tmp_path: Path, capsys) -> None:
    # the workspace is centred on the robot's front: a in the middle, b and c 1.2 m to either side
    far = cubes("far", {"a": ((0, 0, 0.5), (0, 1, 0.5)), "b": ((30, 0, 0.5), (30, 1, 0.5)),
                        "c": ((-30, 0, 0.5), (-30, 1, 0.5))})
    inst = write(tmp_path / "far.json", instance_to_json(far))
    plan = write(tmp_path / "p.json", plan_json("far", [Move("a", S, G), Move("b", S, G), Move("c", S, G)]))
    rc = main(["execute", str(inst), str(plan), "-o", str(tmp_path / "r.json")])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'b'" in err[0] and "out of the panda's reach" in err[0]
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("args", [["--speed", "0"], ["--speed", "1.5"], ["--scale", "-1"], ["--robot", "r2d2"]])
def test_bad_settings_are_input_errors(tower_run, args, capsys) -> None:
    _, _, _, d = tower_run
    assert main(["execute", str(d / "tower.json"), str(d / "plan.json"), *args]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_model_values_check_themselves() -> None:
    from mortplan.execution.robot import PANDA, RobotSpec, Tool

    with pytest.raises(ValueError, match="tool length must be positive"):
        Tool(length=0)
    with pytest.raises(ValueError, match="one entry per arm joint"):
        RobotSpec(**{**{f: getattr(PANDA, f) for f in PANDA.__slots__}, "v_max": (1.0,)})


def test_an_illegal_plan_is_refused(tower_run, tmp_path: Path, capsys) -> None:
    _, _, _, d = tower_run
    plan = write(tmp_path / "p.json", plan_json("tower", [Move("a", S, G)]))  # a is under b and c
    assert main(["execute", str(d / "tower.json"), str(plan)]) == 1
    assert "illegal" in capsys.readouterr().err


def test_a_plan_that_stops_short_fails_the_goal_check() -> None:
    rep = execute(TOWER, [Move("c", S, B)])
    assert not rep.ok and rep.failure.check.value == "goal" and "'a'" in rep.failure.reason


# --- tall neighbours: the carried block's sweep is avoided, the wrist beside a tall stack is caught -------

#: an 8-cube tower at x = 0 between a block's start (x = -5) and its goal (x = 5), far enough for the wrist
TALL = cubes("tall", {**{f"t{k}": ((0, 0, k + 0.5), (0, 0, k + 0.5)) for k in range(8)},
                      "a": ((-5, 0, 0.5), (5, 0, 0.5))})


def test_the_carried_block_is_lifted_over_a_taller_stack() -> None:
    rep = execute(TALL, [Move("a", S, G)])
    assert rep.ok, rep.describe()
    tower_top = 8 * DEFAULT_SCALE
    # the carried block's bottom (cup height minus the block) clears the tower's top
    assert rep.moves[0].travel_height_m - DEFAULT_SCALE > tower_top


def test_the_collision_check_catches_a_sweep_through_the_stack() -> None:
    short = cubes("short", {**{f"t{k}": ((0, 0, k + 0.5), (0, 0, k + 0.5)) for k in range(3)},
                            "a": ((-5, 0, 0.5), (5, 0, 0.5))})
    assert execute(short, [Move("a", S, G)]).ok
    # forced low: the cup at 2.5 cubes, so the carried cube sweeps through heights 1.5 to 2.5
    # while the arm above stays clear of the 3-cube tower
    low = ExecuteSettings(travel_height_m=2.5 * DEFAULT_SCALE)
    rep = execute(short, [Move("a", S, G)], low)
    assert not rep.ok and rep.failure.check.value == "collision" and rep.failure.move == 0
    assert "the carried object hits" in rep.failure.reason
    assert "'t1'" in rep.failure.reason or "'t2'" in rep.failure.reason  # the cubes spanning 1 to 3


def test_the_wrist_beside_a_taller_stack_is_caught() -> None:
    beside = cubes("beside", {**{f"t{k}": ((0, 0, k + 0.5), (0, 0, k + 0.5)) for k in range(8)},
                              "a": ((1.5, 0, 0.5), (-4, 0, 0.5))})
    rep = execute(beside, [Move("a", S, G)])
    assert not rep.ok and rep.failure.check.value == "collision"
    assert "the arm hits" in rep.failure.reason or "the tool hits" in rep.failure.reason


# --- buffer slots ----------------------------------------------------------------------------------


def test_slots_never_overlap() -> None:
    inst = mortplan.pyramid2d(5, "in-place", seed=3)
    plan = mortplan.solve(inst, backend="greedy", stability="none")
    rep = execute(inst, plan.moves)
    assert rep.ok, rep.describe()
    slots = rep.slots
    peak = cur = 0
    for m in plan.moves:
        cur += (m.dst is B) - (m.src is B)
        peak = max(peak, cur)
    assert len(slots) == peak == peak_buffer(inst, plan.moves) > 3
    side = DEFAULT_SCALE
    for i, p in enumerate(slots):  # slot squares are apart
        for q in slots[i + 1:]:
            assert max(abs(p[0] - q[0]), abs(p[1] - q[1])) >= side
    layout = plan_layout(inst, plan.moves)
    assert layout.slots == slots
    for o in inst.objects:  # no slot lies on the workspace (start or goal footprints, world metres)
        for pose in (o.start, o.goal):
            x0, y0, x1, y1 = layout.placed(o.shape, pose).bounds
            for sx, sy in slots:
                assert sx + side / 2 <= x0 or sx - side / 2 >= x1 or sy + side / 2 <= y0 or sy - side / 2 >= y1
    holder: dict[int, str] = {}
    for r in rep.moves:  # one object per slot at a time, and it leaves from the slot it went to
        if r.dst == "buffer":
            assert r.slot not in holder
            holder[r.slot] = r.object
        elif r.src == "buffer":
            assert holder.pop(r.slot) == r.object


# --- timing ----------------------------------------------------------------------------------------


def test_trapezoid_and_triangle_times() -> None:
    assert joint_time(1.0, 2.0, 4.0) == pytest.approx(1.0)  # triangle: 2 sqrt(d / a)
    assert joint_time(3.0, 2.0, 4.0) == pytest.approx(2.0)  # d / v + v / a
    q0, q1 = (0.0, 0.0), (1.0, 3.0)
    assert segment_time(q0, q1, (2.0, 2.0), (4.0, 4.0), 1.0) == pytest.approx(2.0)  # the slower joint
    assert segment_time(q0, q1, (2.0, 2.0), (4.0, 4.0), 0.5) == pytest.approx(4.0)  # half speed: twice as long
    assert path_time([q0, (0.5, 1.5), q1], (2.0, 2.0), (4.0, 4.0), 1.0) == pytest.approx(2.0)


def test_slower_speed_takes_longer_robot_time() -> None:
    fast = execute(TOWER, mortplan.solve(TOWER, backend="sipp", stability="none").moves)
    slow = execute(TOWER, mortplan.solve(TOWER, backend="sipp", stability="none").moves, ExecuteSettings(speed=0.5))
    assert slow.ok and slow.execution_time_s > 1.5 * fast.execution_time_s
    assert math.isclose(slow.tool_path_m, fast.tool_path_m, rel_tol=1e-6)
