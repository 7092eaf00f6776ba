"""The Python API: what the CLI calls, and what users script against.

>>> import mortplan
>>> inst = mortplan.pyramid2d(3, "in-place", seed=1)
>>> res = mortplan.solve(inst, backend="naive")
>>> res.status.value, mortplan.validate(inst, res.moves).ok
('feasible', True)
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from .errors import InputError
from .model.instance import Instance
from .model.plan import Move, PlanResult
from .model.settings import Stability, StabilitySetting
from .model.tool import Robot
from .planners.base import Options
from .planners.registry import get_planner

if TYPE_CHECKING:
    from .execution.report import ExecutionReport


def robot_setting(robot: str | Robot | None, scale: float | None = None) -> Robot | None:
    """The robot setting of a run, made once at the edge: None (the paper's rule book) without a
    robot; ``scale`` (metres per instance unit) defaults to the executor's. A scale without a
    robot is refused: nothing would read it."""
    if isinstance(robot, Robot):
        if scale is not None and scale != robot.scale:
            raise InputError(f"--scale {scale:g} disagrees with the robot setting's {robot.scale:g}")
        return robot
    if robot is None:
        if scale is not None:
            raise InputError(f"--scale {scale:g} needs --robot (the arm whose access it scales)")
        return None
    return Robot(robot) if scale is None else Robot(robot, scale)


def solve(
    instance: Instance,
    backend: str = "sipp",
    *,
    time_limit: float | None = None,
    threads: int | None = None,
    seed: int = 0,
    stability: str | Stability | StabilitySetting | None = None,
    tilt: float | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    robot: str | Robot | None = None,
    scale: float | None = None,
    **extra: Any,
) -> PlanResult:
    """Plan a rearrangement of ``instance`` with the planner registered as ``backend``.

    ``stability`` is a mode name or a whole
    :class:`~mortplan.model.settings.StabilitySetting`; it defaults to the planner's first
    supported mode. Every returned plan
    has passed the shared validator. Planner-specific options go in ``extra``
    (e.g. ``solver="mip"`` for sipp); each planner declares its own
    (:attr:`~mortplan.planners.base.Planner.extra_options`), and an unknown one is an
    :class:`~mortplan.errors.InputError` naming the valid ones. ``progress``, if given, is
    called with ``{incumbent, bound, gap, elapsed_s}`` whenever a planner that reports
    progress improves (sipp's combinatorial solve does).

    ``tilt`` (degrees) is the tilt margin every arrangement must meet when physics is on:
    it must stand with gravity turned that far towards any direction. Without it, physics
    runs the default test (:mod:`mortplan.physics.margin`: a static margin of
    :data:`~mortplan.physics.tilt.DEFAULT_TILT` degrees, else standing in pybullet in both
    referee settings); ``tilt=0`` is plain gravity (docs/physics.md, "Tilt margin").

    ``robot`` (``"panda"``), with ``scale`` (metres per instance unit, default 0.04), adds the
    arm's access to the rule book: every plan then leaves the tool and the wrist room on the
    way down to each grasp (docs/format.md, "Access"). Without it, the rule book is the paper's.
    """
    arm = robot_setting(robot, scale)
    planner = get_planner(backend)
    setting = planner.stability_setting(stability, tilt)
    checked = planner.check_options(extra)
    model = None
    if dict(checked).get("objective") == "time":  # scored with the executor's robot-time model
        from .execution import ExecuteSettings
        from .execution.timing import RobotTimeModel

        model = RobotTimeModel() if arm is None else RobotTimeModel(ExecuteSettings(robot=arm.name, scale=arm.scale))
    opts = Options(time_limit, threads, seed, setting, checked, progress, arm, model)
    return planner.solve(instance, opts)


def execute(
    instance: Instance,
    moves: Sequence[Move],
    *,
    robot: str = "panda",
    scale: float | None = None,
    speed: float = 1.0,
    gif: str | os.PathLike[str] | None = None,
    buffer_slots: int | None = None,
) -> ExecutionReport:
    """Execute ``moves`` on ``instance`` with a simulated arm in pybullet (headless); see docs/execute.md.

    ``scale`` is metres per instance unit (default 0.04), ``speed`` a fraction of the
    robot's published joint limits. The report says whether every move passed its
    checks (reach, collision, stability, goal) and how long the robot took. Bad input
    (an unknown robot, a pose out of reach) raises :class:`~mortplan.errors.InputError`,
    an illegal plan :class:`~mortplan.errors.IllegalPlanError`, before any simulation.
    With ``gif``, a storyboard (one frame per move) is written there. ``buffer_slots`` is the
    cell's number of buffer slots (default: as many as the plan holds at once).
    """
    from .execution import ExecuteSettings
    from .execution import execute as run
    from .model.tool import DEFAULT_SCALE

    settings = ExecuteSettings(
        robot=robot, scale=DEFAULT_SCALE if scale is None else scale, speed=speed, buffer_slots=buffer_slots
    )
    if gif is None:
        return run(instance, moves, settings)
    from .execution.storyboard import Storyboard

    board = Storyboard()
    report = run(instance, moves, settings, board)
    board.write(gif)
    return report


def read_plan(instance: Instance, path: str) -> tuple[tuple[Move, ...], tuple[int, ...] | None]:
    """The moves of the plan file at ``path`` for ``instance``, and (for plan text) each one's line.

    A mort-plan/1 JSON file gives its moves (and None); a file that starts with ``(`` or a ``;``
    comment (or is empty) is read as a planner's plan text through the PDDL export's reverse name
    map (:func:`mortplan.pddl.plan_import.read_plan_text`).
    Unknown names raise :class:`~mortplan.errors.InputError` naming the line.
    """
    from pathlib import Path

    from .model.io import load_plan
    from .pddl.plan_import import read_plan_text

    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        text = None  # let the JSON reader say what is wrong with it
    if text is not None and text.lstrip()[:1] in ("(", ";", ""):  # plan text: a step, a comment, or nothing
        plan = read_plan_text(instance, text, path)
        return plan.moves, plan.lines
    return load_plan(path).moves, None


def solve_pddl(
    domain: str | os.PathLike[str],
    problem: str | os.PathLike[str],
    backend: str = "sipp",
    *,
    time_limit: float | None = None,
    threads: int | None = None,
    seed: int = 0,
    stability: str | Stability | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    **extra: Any,
) -> Any:
    """Solve a blocksworld PDDL problem with ``backend`` (docs/pddl.md, "Blocksworld import").

    MORT's planners solve the imported instance, the symbolic ones the PDDL files themselves;
    the returned :class:`~mortplan.planners.blocks.PddlRun` holds the result and the plan as
    the domain's actions. Stability defaults to ``none``: the PDDL has no physics.
    """
    from .planners.blocks import solve_pddl as run

    planner = get_planner(backend)
    setting = planner.stability_setting(Stability.NONE if stability is None else stability, None)
    opts = Options(time_limit, threads, seed, setting, planner.check_options(extra), progress)
    return run(domain, problem, backend, opts)
