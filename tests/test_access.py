"""The arm's access in the rule book (``--robot panda``): the relation, exactness, the PDDL export.

The expected blockers of the hand-built cases come from the documented geometry
(mortplan/model/tool.py, docs/format.md "Access"), worked out by hand; the optima come
from the exhaustive search of tests/bfs.py, which asks the tool model's prisms and the
geometry primitives itself, never the dependency graphs.
"""

from __future__ import annotations

import pytest

import bfs
from instances import towers
from mortplan.api import robot_setting, solve
from mortplan.errors import InputError
from mortplan.graphs import dependencies
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.plan import Move
from mortplan.model.tool import DEFAULT_SCALE, PANDA_TOOL, Robot
from mortplan.rules import move_error, validate

CUBE = Shape.make_box(1.0, 1.0, 1.0)


def low_beside_tall(stack: int = 5, gap: float = 0.0, goal_x: float = 9.0) -> Instance:
    """A single cube ``x`` on the table, a stack of ``stack`` cubes beside it (``gap`` between
    their sides) that stays where it is; ``x`` goes ``goal_x`` units away."""
    objs = [MortObject("x", CUBE, Pose(0, 0, 0.5), Pose(goal_x, 0, 0.5))]
    for k in range(stack):
        p = Pose(1.0 + gap, 0, k + 0.5)
        objs.append(MortObject(f"s{k}", CUBE, p, p))
    return Instance("low-beside-tall", tuple(objs))


def test_tool_numbers_are_the_executors() -> None:
    from mortplan.execution.layout import DEFAULT_SCALE as EXEC_SCALE
    from mortplan.execution.robot import Tool

    assert EXEC_SCALE == DEFAULT_SCALE
    assert (Tool().length, Tool().radius) == (PANDA_TOOL.tool_length_m, PANDA_TOOL.cup_radius_m)


def test_low_block_beside_tall_stack_waits_until_the_stack_is_lowered() -> None:
    # at 0.04 m/unit the flange is 0.10 / 0.04 = 2.5 units over x's top (z = 1), so the wrist's
    # disc (0.095 m = 2.375 units around x's axis, 0.5 to 1.5 units from s_k's footprint) meets
    # every stack cube reaching over z = 3.5: s3 and s4; the forearm starts higher still (4.375)
    inst = low_beside_tall()
    deps = dependencies(inst, Robot("panda"))
    x = 0
    state = deps.initial_locs()
    assert move_error(dependencies(inst), state, x, Loc.START, Loc.GOAL) is None  # the paper's rule book
    assert {j for lj, j, li, i in deps.access if (i, li) == (x, Loc.START)} == {4, 5}  # s3, s4
    why = move_error(deps, state, x, Loc.START, Loc.GOAL)
    assert why is not None and "blocks the arm's access to it" in why
    # lowering the stack: s4, then s3 to the buffer; then x can go
    state = state[:5] + (Loc.BUFFER,)
    why = move_error(deps, state, x, Loc.START, Loc.GOAL)
    assert why is not None and "'s3' blocks the arm's access" in why
    state = state[:4] + (Loc.BUFFER, Loc.BUFFER)
    assert move_error(deps, state, x, Loc.START, Loc.GOAL) is None
    # s0..s2 (tops at most 3) never block: not one of them is settled out of the way by access
    assert {k for k in range(1, 6) if k not in deps.settled} == {4, 5}
    # the exact optimum: x, plus s3 and s4 out and back (2 + 2)
    assert len(solve(inst, "sipp", stability="none").moves) == 1
    res = solve(inst, "sipp", stability="none", robot="panda")
    assert len(res.moves) == 5 == bfs.optimum(inst, Robot("panda"))[0]
    assert res.stats["robot"] == {"name": "panda", "scale_m": DEFAULT_SCALE}


def test_a_stack_that_is_not_taller_enough_or_far_enough_does_not_block() -> None:
    # 3 cubes: top 3 < 3.5; a stack of 5 whose side is 3 units away: 3.5 > 2.375 + 0.5 from x's axis,
    # and x's goal is on the far side from the robot's base, so the forearm points away from it
    def blocking_x(inst: Instance, robot: Robot) -> set[int]:
        return {j for lj, j, li, i in dependencies(inst, robot).access if i == 0}

    assert not blocking_x(low_beside_tall(stack=3), Robot())
    assert not blocking_x(low_beside_tall(gap=3.0, goal_x=-9.0), Robot())
    assert blocking_x(low_beside_tall(gap=1.0, goal_x=-9.0), Robot()) == {4, 5}


def test_the_scale_decides_which_neighbours_block() -> None:
    def blocking_x(inst: Instance, robot: Robot) -> set[int]:
        return {j for lj, j, li, i in dependencies(inst, robot).access if i == 0}

    # at 0.03 m/unit the flange is 3.33 units over x's top (z = 4.33): only s4 reaches over it
    assert blocking_x(low_beside_tall(), Robot("panda", 0.03)) == {5}
    # at 0.02 m/unit the cup (1.2 cm = 0.6 units in radius) is wider than the 2 cm cube, so
    # every stack cube over x's top (s1..s4) is in its way, the one beside x (s0) is not
    assert blocking_x(low_beside_tall(), Robot("panda", 0.02)) == {2, 3, 4, 5}


def test_goal_access_orders_placements_like_above() -> None:
    # the goal arrangement stands a low cube beside a tall stack: the low cube must be placed
    # before the stack grows over its access (goal_above edge stack cube -> low cube)
    objs = [MortObject("x", CUBE, Pose(9, 0, 0.5), Pose(0, 0, 0.5))]
    objs += [MortObject(f"s{k}", CUBE, Pose(9, 2 + 1.0 * k, 0.5), Pose(1, 0, k + 0.5)) for k in range(5)]
    inst = Instance("goal-access", tuple(objs))
    deps = dependencies(inst, Robot())
    assert deps.goal_above.has_edge(5, 0) and deps.goal_above.has_edge(4, 0)
    assert not deps.goal_above.has_edge(3, 0)
    late = [Move(f"s{k}", Loc.START, Loc.GOAL) for k in range(5)] + [Move("x", Loc.START, Loc.GOAL)]
    v = validate(inst, late, robot=Robot())
    assert not v.ok and v.failed_move == 5 and "blocks the arm's access to its goal" in v.reason
    assert validate(inst, late).ok  # the paper's rule book lets it through
    early = [late[-1], *late[:-1]]
    assert validate(inst, early, robot=Robot()).ok


def test_robot_setting_is_made_once_and_checked() -> None:
    assert robot_setting(None) is None
    assert robot_setting("panda", 0.05) == Robot("panda", 0.05)
    with pytest.raises(InputError, match="needs --robot"):
        robot_setting(None, 0.05)
    with pytest.raises(InputError, match="unknown robot"):
        robot_setting("ur5")
    with pytest.raises(InputError, match="--scale must be positive"):
        Robot("panda", 0.0)


def _cases(count: int):
    for seed in range(count):
        n = 4 + seed % 5
        inst = towers(seed, n, "disjoint" if seed % 3 == 2 else "in-place")
        yield inst, Robot("panda", 0.1 if seed % 2 else 0.06)


@pytest.mark.slow
def test_sipp_is_exact_with_access_against_exhaustive_search() -> None:
    changed = 0
    cases = list(_cases(240))
    for inst, robot in cases:
        want = bfs.optimum(inst, robot)
        assert want is not None  # with unlimited buffers every pile can be taken down and built up
        res = solve(inst, "sipp", stability="none", robot=robot)
        assert res.status.value == "optimal", inst.name
        assert len(res.moves) == want[0], (inst.name, robot)
        assert bfs.replay_ok(inst, res.moves, robot), inst.name
        greedy = solve(inst, "greedy", stability="none", robot=robot)
        assert bfs.replay_ok(inst, greedy.moves, robot), inst.name  # every planner honours access
        changed += want[0] != bfs.optimum(inst)[0]
    # access must change the optimum often enough for the equivalence to mean something
    assert changed >= len(cases) // 6, changed


@pytest.mark.slow
def test_pddl_export_with_access_solved_by_fast_downward_opt_to_the_same_optimum() -> None:
    from mortplan.planners.registry import get_planner
    from mortplan.pddl.export import export

    if get_planner("fast-downward-opt").missing():
        pytest.skip("fast-downward-opt is not installed")
    checked = 0
    for inst, robot in _cases(60):
        want = bfs.optimum(inst, robot)[0]
        if want == bfs.optimum(inst)[0] or len(inst) > 6:
            continue  # only instances where access changes the optimum, and small enough for A*
        task = export(inst, "grounded", dependencies(inst, robot))
        assert "with the arm's access" in task.problem
        res = solve(inst, "fast-downward-opt", robot=robot, stability="none", time_limit=60)
        assert res.status.value == "optimal" and len(res.moves) == want, inst.name
        assert bfs.replay_ok(inst, res.moves, robot)
        checked += 1
        if checked == 6:
            break
    assert checked >= 4, checked


def test_cli_robot_flags(tmp_path, monkeypatch, capsys) -> None:
    from mortplan.cli import main
    from mortplan.model.io import save_instance

    monkeypatch.chdir(tmp_path)
    save_instance(low_beside_tall(), "pile.json")
    assert main(["solve", "pile.json", "--stability", "none", "-o", "paper.json"]) == 0
    assert main(["solve", "pile.json", "--stability", "none", "--robot", "panda", "-o", "arm.json"]) == 0
    assert "moves 5" in capsys.readouterr().out
    assert main(["validate", "pile.json", "paper.json"]) == 0
    assert main(["validate", "pile.json", "paper.json", "--robot", "panda"]) == 1
    assert "move 1 (1-based) is illegal: x: start -> goal: it cannot be picked:" in capsys.readouterr().out
    assert main(["validate", "pile.json", "arm.json", "--robot", "panda", "--scale", "0.04"]) == 0
    capsys.readouterr()
    # bad input: one line on stderr, exit 2, nothing written
    for argv in (["solve", "pile.json", "--scale", "0.05", "-o", "bad.json"],
                 ["solve", "pile.json", "--robot", "ur5", "-o", "bad.json"],
                 ["solve", "pile.json", "--robot", "panda", "--scale", "-1", "-o", "bad.json"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert not (tmp_path / "bad.json").exists()
    assert main(["export-pddl", "pile.json", "--robot", "panda", "--encoding", "grounded", "-o", "pddl"]) == 0
    assert "with the arm's access: panda at 0.04 m/unit" in (tmp_path / "pddl" / "problem.pddl").read_text()
