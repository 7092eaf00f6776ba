"""The rule book's access against the simulated arm: the tool model holds the Panda, and
``validate --robot`` refuses what ``execute`` finds colliding, no later than ``execute`` does.

The referee here is pybullet itself: the URDF's collision meshes and the executor's own
collision check, not the tool model's prisms.
"""

from __future__ import annotations

import math

import pytest

from instances import towers
from mortplan.api import execute, solve
from mortplan.model.tool import PANDA_TOOL, Robot
from mortplan.rules import validate
from test_access import low_beside_tall


@pytest.mark.slow
def test_the_tool_model_holds_the_panda_over_the_workspace() -> None:
    """Every vertex of the arm's collision meshes over the workspace lies in the access region
    of the cup's pose, for cup positions across the workspace, heights and wrist yaws."""
    import numpy as np
    import pybullet as pb
    import pybullet_data

    from mortplan.execution.robot import PANDA, Arm, Tool

    t = PANDA_TOOL
    cid = pb.connect(pb.DIRECT)
    try:
        arm = Arm(pb, cid, PANDA, Tool())
        root = pybullet_data.getDataPath() + "/franka_panda/meshes/collision/"

        def mesh(name: str) -> np.ndarray:
            with open(root + name) as f:
                return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith("v ")])

        meshes = {j: mesh(f"link{j + 1}.obj") for j in range(7)}  # pybullet link j is panda_link{j+1}
        poses = 0
        for x in (0.45, 0.55, 0.65, 0.75):
            for y in (-0.2, -0.1, 0.0, 0.1, 0.2):
                for z in (0.02, 0.12, 0.25, 0.40):
                    for turn in (-1.5, 0.0, 1.5):  # the executor's wrist yaw moves within half a turn
                        tip = (x, y, z)
                        q, err = arm.ik(tip, arm.natural_yaw(tip) + turn)
                        if not err < 1e-3:
                            continue
                        arm.set_q(q)
                        poses += 1
                        toward = np.array([-x, -y]) / math.hypot(x, y)
                        side = np.array([-toward[1], toward[0]])
                        for j, verts in meshes.items():
                            st = pb.getLinkState(arm.body, j, computeForwardKinematics=True, physicsClientId=cid)
                            rot = np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
                            w = verts @ rot.T + np.array(st[4])
                            # the base column (within 0.4 m of the base) never stands over a pile
                            w = w[np.hypot(w[:, 0], w[:, 1]) > 0.40]
                            h = w[:, 2] - z
                            rel = w[:, :2] - np.array([x, y])
                            r = np.hypot(rel[:, 0], rel[:, 1])
                            u, v = rel @ toward, rel @ side
                            inside = (
                                ((h >= 0) & (r <= t.cup_radius_m))
                                | ((h >= t.tool_length_m) & (r <= t.wrist_radius_m))
                                | ((h >= t.tool_length_m + t.forearm_rise_m) & (u >= 0) & (u <= t.forearm_reach_m)
                                   & (np.abs(v) <= t.forearm_half_width_m))
                            )
                            out = w[~inside]
                            assert not len(out), (tip, turn, j, out[:3] - np.array([x, y, z]))
        assert poses > 150, poses
    finally:
        pb.disconnect(physicsClientId=cid)


@pytest.mark.slow
def test_validate_with_robot_refuses_at_or_before_executes_collision() -> None:
    cases = [low_beside_tall(gap=0.1)] + [towers(s, 11 + s % 3, pitch=1.1) for s in (1, 2, 3, 5, 7)]
    collided = 0
    for inst in cases:
        paper = solve(inst, "sipp", stability="none").moves
        run = execute(inst, paper)
        verdict = validate(inst, paper, robot=Robot())
        if run.failure is not None and run.failure.check.value == "collision":
            collided += 1
            assert not verdict.ok and verdict.failed_move <= run.failure.move, (inst.name, verdict, run.failure)
        # the plan made with the robot at that scale executes without a collision
        mine = solve(inst, "sipp", stability="none", robot="panda").moves
        done = execute(inst, mine)
        assert done.ok, (inst.name, done.failure)
    assert collided >= 4, collided
