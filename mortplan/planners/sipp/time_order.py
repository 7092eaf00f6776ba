"""The ``time`` objective: the same moves as the fewest-moves plan, in the order the robot runs fastest.

The fewest moves are proven first (sipp's ``moves`` objective); its plan fixes the buffer
set, so every object keeps its one or two moves. What is left to choose is their order
(any interleaving the rule book allows, :func:`mortplan.rules.move_error`, which for a
fixed buffer set is also the schedule of the buffer visits), and through the order the
buffer slot each visit takes (the executor gives a visit the free slot with the smallest
number, :func:`mortplan.execution.layout.assign_slots`).

The search is a heuristic, not a proof: greedy nearest-next in robot seconds. From the
current state it takes, among the legal next moves, the one the robot-time model's
estimate (:meth:`~mortplan.execution.timing.RobotTimeModel.estimate`) says is quickest
from where the arm is, never holding more objects in the buffer than the moves plan does
(so the cell needs no extra slot). The greedy order and the moves plan are then both
timed by the model's prediction (the executor's own waypoints and IK), and the faster is
returned. Everything is deterministic: ties go to the move that comes first in the
moves plan.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, Protocol

from ...graphs import Dependencies
from ...model.instance import Instance, Loc
from ...model.plan import Move, running_buffers
from ...rules import apply_move, move_error

Stop = tuple[int, Loc, "int | None"]


class Estimate(Protocol):
    def move(self, state: tuple[Loc, ...], prev: Stop | None, i: int, src: Stop, dst: Stop) -> float: ...

    def height_of(self, stop: Stop) -> float: ...


class TimeModel(Protocol):
    """What the search needs of a robot-time model (:class:`mortplan.execution.timing.RobotTimeModel`)."""

    def predict(self, instance: Instance, moves: Sequence[Move], slots: int | None = None) -> float: ...

    def estimate(self, instance: Instance, slots: int) -> Estimate: ...


#: the greedy walks tried: seconds credited per metre of height a move's pick stands at (0: plain
#: nearest-next; more: tear the pile down from the top sooner, which lowers every later travel height)
LIFT_WEIGHTS = (0.0, 1.0, 3.0, 10.0)


def _blocks(deps: Dependencies, state: tuple[Loc, ...], i: int, pending: dict) -> bool:
    """Would putting i at its goal in ``state`` block a move still to come, for good (goals never move again)?"""
    for j in pending:
        if j == i:
            continue
        if state[j] is Loc.START and i in deps.over(j, Loc.START, Loc.GOAL):
            return True
        if i in deps.over(j, Loc.GOAL, Loc.GOAL):
            return True
    return False


def _completes(deps: Dependencies, state: tuple[Loc, ...], pending: dict[int, list[tuple[int, Move]]],
               free: int) -> bool:
    """Can the pending moves still all be made from ``state`` with ``free`` empty slots? Tried by
    always making the legal pending move that comes first in the moves plan (a witness, not a proof
    that none exists when it fails)."""
    todo = {i: list(ms) for i, ms in pending.items()}
    while todo:
        for k, i, m in sorted((ms[0][0], i, ms[0][1]) for i, ms in todo.items()):
            if m.dst is Loc.BUFFER and free == 0:
                continue
            if move_error(deps, state, i, m.src, m.dst) is None and not (
                    m.dst is Loc.GOAL and _blocks(deps, state, i, todo)):
                break
        else:
            return False
        free += (m.src is Loc.BUFFER) - (m.dst is Loc.BUFFER)
        state = apply_move(state, i, m.dst)
        todo[i].pop(0)
        if not todo[i]:
            del todo[i]
    return True


def greedy_order(
    deps: Dependencies, moves: Sequence[Move], est: Estimate, slots: int, lift: float = 0.0
) -> tuple[tuple[Move, ...], float] | None:
    """The moves of ``moves`` reordered nearest-next by ``est`` (minus ``lift`` seconds per metre of
    the pick's height), and their estimated seconds; None if the greedy walk gets stuck."""
    inst = deps.instance
    pending: dict[int, list[tuple[int, Move]]] = {}
    for k, m in enumerate(moves):
        pending.setdefault(inst.index[m.object], []).append((k, m))
    state = deps.initial_locs()
    prev: Stop | None = None
    held: dict[int, int] = {}
    free: list[int] = list(range(slots))
    out: list[Move] = []
    total = 0.0
    while pending:
        ranked: list[tuple[float, int, float, int, Stop, Stop]] = []
        for i, todo in sorted(pending.items()):
            k, m = todo[0]
            if m.dst is Loc.BUFFER and not free:
                continue
            if move_error(deps, state, i, m.src, m.dst) is not None:
                continue
            if m.dst is Loc.GOAL and _blocks(deps, state, i, pending):
                continue
            src: Stop = (i, m.src, held.get(i) if m.src is Loc.BUFFER else None)
            dst: Stop = (i, m.dst, min(free) if m.dst is Loc.BUFFER else None)
            cost = est.move(state, prev, i, src, dst)
            ranked.append((cost - lift * est.height_of(src), k, cost, i, src, dst))
        ranked.sort()
        for best in ranked:
            _, _, cost, i, src, dst = best
            # keep a way to finish (a full buffer, or a goal placed too soon, can end the walk)
            after = {j: ms if j != i else ms[1:] for j, ms in pending.items()}
            room = len(free) - (dst[1] is Loc.BUFFER) + (src[1] is Loc.BUFFER)
            if _completes(deps, apply_move(state, i, dst[1]), {j: ms for j, ms in after.items() if ms}, room):
                break
        else:
            return None
        total += cost
        k, m = pending[i].pop(0)
        if not pending[i]:
            del pending[i]
        if m.dst is Loc.BUFFER:
            assert dst[2] is not None
            free.remove(dst[2])
            held[i] = dst[2]
        elif m.src is Loc.BUFFER:
            free.append(held.pop(i))
        state = apply_move(state, i, m.dst)
        prev = dst
        out.append(m)
    return tuple(out), total


def fastest_order(
    deps: Dependencies, moves: Sequence[Move], model: TimeModel, cap: int | None = None
) -> tuple[tuple[Move, ...], dict[str, Any]]:
    """``moves`` in the order of least predicted robot time found, and the stats that say so.

    The cell has ``cap`` buffer slots (``--max-buffers``), else as many as ``moves`` holds at once;
    every order tried keeps within them.
    """
    t0 = time.perf_counter()
    inst = deps.instance
    moves = tuple(moves)
    slots = running_buffers(moves) if cap is None else cap
    base_s = model.predict(inst, moves, slots)
    stats: dict[str, Any] = {"robot_time_moves_plan_s": round(base_s, 6)}
    chosen, chosen_s, how = moves, base_s, "moves plan"
    if moves:
        est = model.estimate(inst, slots)
        walks = [(w, greedy_order(deps, moves, est, slots, w)) for w in LIFT_WEIGHTS]
        found = sorted((r[1], w, r[0]) for w, r in walks if r is not None)
        stats["time_order_stuck"] = [w for w, r in walks if r is None]
        if found:
            _, w, order = found[0]
            order_s = model.predict(inst, order, slots)
            stats.update(robot_time_greedy_s=round(order_s, 6), time_order_lift=w)
            if order_s < base_s:
                chosen, chosen_s, how = order, order_s, "greedy nearest-next"
    stats.update(robot_time_s=round(chosen_s, 6), time_order=how, time_order_s=round(time.perf_counter() - t0, 6))
    return chosen, stats
