"""The rules engine: which moves are legal in which state, and the plan validator.

A state is a tuple of :class:`Loc`, one per object (index order). The rules are
those of the rule book (docs/format.md, "Rules"):

* pick(i): i is on the table and no other table object lies over i's current pose;
* place(i, goal): no table object collides with i's goal volume or lies over it,
  and every object i's goal rests on is at its goal;
* place(i, buffer): always legal. Moving back to the start pose is not a move.

With a robot, "lies over" includes "blocks the arm's access" (docs/format.md, "Access"):
the relation is :class:`~mortplan.graphs.Dependencies`'s, so only the reasons differ.

Every relation comes from :class:`mortplan.graphs.Dependencies`.

The swap of :mod:`mortplan.graphs` (``a`` on ``b`` at the start, ``b`` on ``a`` at the goal):

>>> from mortplan.model.geometry import Pose, Shape
>>> from mortplan.model.instance import MortObject
>>> cube, low, high = Shape.make_box(1, 1, 1), Pose(0, 0, 0.5), Pose(0, 0, 1.5)
>>> inst = Instance("swap", (MortObject("a", cube, high, low), MortObject("b", cube, low, high)))
>>> deps = dependencies(inst)
>>> start = deps.initial_locs()
>>> move_error(deps, start, 1, Loc.START, Loc.BUFFER)
"it cannot be picked: 'a' lies over it"
>>> move_error(deps, start, 0, Loc.START, Loc.GOAL)
"it cannot be placed at its goal: its goal collides with 'b' at its start"
>>> plan = [Move("a", "start", "buffer"), Move("b", "start", "buffer"), Move("a", "buffer", "goal"),
...         Move("b", "buffer", "goal")]
>>> validate(inst, plan).ok
True
>>> print(validate(inst, plan[1:]))
move 1 (1-based) is illegal: b: start -> buffer: it cannot be picked: 'a' lies over it
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from .errors import IllegalPlanError
from .graphs import Dependencies, dependencies
from .model.geometry import is_above
from .model.instance import Instance, Loc, State
from .model.plan import Move
from .model.tool import Robot

__all__ = ["State", "apply_move", "legal_states", "move_error", "pick_blocker", "place_blocker", "validate"]
_TABLE = (Loc.START, Loc.GOAL)


def _name(deps: Dependencies, k: int) -> str:
    return repr(deps.instance.objects[k].id)


def _in_way(deps: Dependencies, j: int, loc_j: Loc, i: int, loc_i: Loc) -> str:
    """How j at ``loc_j`` is in the way of i at ``loc_i``: it lies over it, or blocks the arm's access."""
    if (loc_j, j, loc_i, i) in deps.access and not _geometric_over(deps, j, loc_j, i, loc_i):
        return "blocks the arm's access to"
    return "lies over"


def _geometric_over(deps: Dependencies, j: int, loc_j: Loc, i: int, loc_i: Loc) -> bool:
    objs = deps.instance.objects
    pj = objs[j].at_start if loc_j is Loc.START else objs[j].at_goal
    pi = objs[i].at_start if loc_i is Loc.START else objs[i].at_goal
    return is_above(pj, pi)


def pick_blocker(deps: Dependencies, state: State, i: int) -> int | None:
    """An object that lies over i where i stands now, or None if i can be picked."""
    here = state[i]
    for loc in _TABLE:
        for j in deps.over(i, here, loc):
            if state[j] is loc:
                return j
    return None


def place_blocker(deps: Dependencies, state: State, i: int) -> str | None:
    """Why i cannot be put at its goal now (i is assumed off the table), or None if it can."""
    for j in deps.goal_collides_start[i]:
        if state[j] is Loc.START and j != i:
            return f"its goal collides with {_name(deps, j)} at its start"
    for loc in _TABLE:
        for j in deps.over(i, Loc.GOAL, loc):
            if state[j] is loc and j != i:
                return f"{_name(deps, j)} at its {loc.value} {_in_way(deps, j, loc, i, Loc.GOAL)} its goal"
    for k in deps.goal_supports[i]:
        if state[k] is not Loc.GOAL:
            return f"{_name(deps, k)}, which it rests on at its goal, is not at its goal"
    return None


def move_error(deps: Dependencies, state: State, i: int, src: Loc, dst: Loc) -> str | None:
    """Why moving object i from ``src`` to ``dst`` is illegal in ``state``, or None if legal."""
    here = state[i]
    same_pose = deps.instance.objects[i].same_pose
    if src is not here and not (same_pose and here is Loc.GOAL and src is Loc.START):
        return f"it is at its {here.value}, not at its {src.value}"
    if dst is Loc.START:
        return "moving back to the start pose is not a MORT move"
    if dst is here:
        return f"it is already at its {dst.value}"
    if here in _TABLE:
        j = pick_blocker(deps, state, i)
        if j is not None:
            return f"it cannot be picked: {_name(deps, j)} {_in_way(deps, j, state[j], i, here)} it"
    if dst is Loc.GOAL:
        lifted = state[:i] + (Loc.BUFFER,) + state[i + 1 :]
        why = place_blocker(deps, lifted, i)
        if why is not None:
            return f"it cannot be placed at its goal: {why}"
    return None


def apply_move(state: State, i: int, dst: Loc) -> State:
    return state[:i] + (dst,) + state[i + 1 :]


@dataclass(frozen=True, slots=True)
class Validation:
    """The validator's verdict: ``ok`` when every move is legal and all objects end at their goals."""

    ok: bool
    failed_move: int | None = None
    reason: str | None = None
    final_state: State = ()

    def __str__(self) -> str:
        if self.ok:
            return "plan is legal and solves the instance"
        if self.failed_move is None:
            return f"plan is legal but does not solve the instance: {self.reason}"
        return f"move {self.failed_move + 1} (1-based) is illegal: {self.reason}"


def validate(instance: Instance, moves: Iterable[Move], deps: Dependencies | None = None,
             robot: Robot | None = None) -> Validation:
    """Replay ``moves`` and say whether the plan solves ``instance``.

    ``failed_move`` is the 0-based index of the first illegal move; the text says it 1-based.
    With ``robot`` (and no ``deps``), the rule book includes the arm's access.
    """
    deps = deps or dependencies(instance, robot)
    state = deps.initial_locs()
    for k, m in enumerate(moves):
        i = instance.index.get(m.object)
        if i is None:
            return Validation(False, k, f"unknown object {m.object!r}", state)
        why = move_error(deps, state, i, m.src, m.dst)
        if why is not None:
            return Validation(False, k, f"{m}: {why}", state)
        state = apply_move(state, i, m.dst)
    missing = [instance.objects[i].id for i, loc in enumerate(state) if loc is not Loc.GOAL]
    if missing:
        shown = ", ".join(repr(x) for x in missing[:5]) + (" ..." if len(missing) > 5 else "")
        return Validation(False, None, f"{len(missing)} object(s) not at their goals: {shown}", state)
    return Validation(True, None, None, state)


def legal_states(instance: Instance, moves: Sequence[Move], deps: Dependencies | None = None) -> list[State]:
    """States before the first move and after each move, from the rules engine.

    Raises :class:`~mortplan.errors.IllegalPlanError` with the validator's words (which move,
    why) if any move is illegal; a legal plan that stops short of the goal is fine.
    """
    deps = deps or dependencies(instance)
    verdict = validate(instance, moves, deps)
    if verdict.failed_move is not None:
        raise IllegalPlanError(str(verdict))
    states = [deps.initial_locs()]
    for m in moves:
        states.append(apply_move(states[-1], instance.index[m.object], m.dst))
    return states
