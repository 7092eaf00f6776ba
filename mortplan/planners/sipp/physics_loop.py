"""SIPP's stability loop: solve, look for a stable schedule of the buffer set, cut, repeat.

docs/algorithms.md says exactly which plans its ``optimal`` and ``infeasible`` cover.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from ...graphs import Dependencies
from ...model.plan import Status
from ..base import Options, Outcome
from ..greedy import greedy_executor
from .components import reduce
from .decode import removal_order
from .joint import JointModel
from .schedule import find_schedule
from .solve import SolverParams

#: from its first dead end or fall on, a schedule search gets this share of the time left, at
#: least MIN_SLICE_S, before its buffer set is skipped (not refuted): one deep failure cannot
#: spend the whole limit (one that never failed is not cut). A skipped set is searched again
#: with twice its slice before any dearer set is tried
MIN_SLICE_S = 2.0
SLICE_FRACTION = 0.1
#: this share of the limit is kept for replaying greedy's plan as the incumbent when the loop
#: runs out of time (the loop stops that much earlier; a replay cut off by the limit: no incumbent)
INCUMBENT_FRACTION = 0.25


@dataclass
class _Pending:
    """A buffer set whose schedule search ran out of its slice: neither found nor refuted."""

    cost: float
    buffered: frozenset[int]
    slice_s: float


def bound_stats(n_moves: int, lower: float, optimal: bool) -> dict[str, Any]:
    gap = 0.0 if optimal or not n_moves else max(0.0, (n_moves - lower) / n_moves)
    return {"best_bound": lower, "gap": gap}


def solve_with_physics(deps: Dependencies, options: Options, params: SolverParams, deadline: float) -> Outcome:
    """Solve, look for a stable schedule of the buffer set, cut it away if there is none, repeat."""
    from ...physics import checker_for_mode, ends_unstable
    from ...physics.replay import replay

    inst = deps.instance
    red = reduce(deps)
    stats: dict[str, Any] = {"solver": "cp-sat", "cuts": 0, "schedule_nodes": 0, "iterations": 0, "revisited": 0}
    t_solver = t_physics = 0.0
    stats["tilt"] = options.tilt
    with checker_for_mode(options.stability, options.tilt) as chk:
        t = time.perf_counter()
        why = ends_unstable(inst, deps, chk)
        t_physics += time.perf_counter() - t
        if why:
            stats["reason"] = why
            return Outcome(Status.INFEASIBLE, (), {**stats, **chk.stats})
        # greedy's plan: its buffer set hints the first solve; it is replayed as the incumbent
        # only if the loop runs out of time, in a reserve kept for that (replaying it up front
        # cost more than the whole loop on most piles: each arrangement that needs pybullet ~1 s)
        g = greedy_executor(deps)
        now = time.perf_counter()
        loop_end = deadline if math.isinf(deadline) else deadline - INCUMBENT_FRACTION * (deadline - now)
        hint = frozenset(g.buffer_visits)
        model = JointModel(deps.movable, deps.settled, red.components, red.forced, params)
        bound = 0.0
        #: buffer sets whose schedule search ran out of its slice: skipped, not refuted; each is
        #: searched again, with twice the slice, before any dearer set is tried
        pending: list[_Pending] = []
        refute = _refuter(deps, chk)

        def search(buffered: frozenset[int], slice_s: float):
            nonlocal t_physics
            t = time.perf_counter()
            order = removal_order(red.graph, buffered)
            sched = find_schedule(deps, buffered, chk, order, loop_end, refute, slice_s)
            t_physics += time.perf_counter() - t
            stats["schedule_nodes"] += sched.nodes
            return sched

        def found(moves, cost: float, buffered: frozenset[int]) -> Outcome:
            # every set cheaper than ``cost`` is refuted: pending ones are never cheaper here
            lower = min([cost, *(q.cost for q in pending)])
            optimal = lower >= cost
            s = {
                **stats,
                **bound_stats(len(moves), len(deps.movable) + lower, optimal),
                "objective": cost,
                "lifted_settled": len(buffered & deps.settled),
                "unresolved": len(pending),
            }
            out = Outcome(Status.OPTIMAL if optimal else Status.FEASIBLE, moves, s)
            return _done(out, chk, t_solver, t_physics, model)

        def refuted(reason: str) -> Outcome:
            stats["reason"] = reason
            stats["unresolved"] = len(pending)
            return _done(Outcome(Status.INFEASIBLE, (), stats), chk, t_solver, t_physics, model)

        while True:
            stats["iterations"] += 1
            t = time.perf_counter()
            status, buffered, b_bound = model.solve(loop_end - time.perf_counter(), hint)
            t_solver += time.perf_counter() - t
            if status != "INFEASIBLE" and (buffered is None or status != "OPTIMAL"):
                bound = min([max(bound, b_bound), *(q.cost for q in pending)])
                break  # out of time in the solver
            cost = math.inf if status == "INFEASIBLE" else float(b_bound)
            # the pending sets cheaper than the next candidate come first, with doubled slices
            while pending and min(q.cost for q in pending) < cost and time.perf_counter() < loop_end:
                q = min(pending, key=lambda q: q.cost)
                q.slice_s *= 2
                stats["revisited"] += 1
                sched = search(q.buffered, q.slice_s)
                if sched.moves is not None:
                    pending.remove(q)
                    return found(sched.moves, q.cost, q.buffered)
                if sched.refuted:
                    return refuted(sched.refuted)
                if sched.proven:
                    pending.remove(q)
            if pending and min(q.cost for q in pending) < cost:
                bound = min(q.cost for q in pending)
                break  # out of time while the cheapest sets are still pending
            if status == "INFEASIBLE":
                return refuted("no stable plan in which each object moves at most twice")
            bound = cost
            now = time.perf_counter()
            slice_s = max(MIN_SLICE_S, SLICE_FRACTION * (loop_end - now))
            sched = search(buffered, slice_s)
            if sched.moves is not None:
                return found(sched.moves, cost, buffered)
            if sched.refuted:
                return refuted(sched.refuted)
            if not sched.proven:
                if time.perf_counter() >= loop_end:
                    bound = min([bound, *(q.cost for q in pending)])
                    break  # out of time inside the schedule search
                pending.append(_Pending(cost, buffered, slice_s))
            model.exclude(buffered)
            hint = buffered
        unresolved = pending
        stats["unresolved"] = len(unresolved)
        # time is up: greedy's plan, if it stands (in the reserve and what the loop left)
        t = time.perf_counter()
        incumbent = tuple(g.moves) if replay(inst, g.moves, chk, deps, deadline=deadline).stable else None
        t_physics += time.perf_counter() - t
        if incumbent is not None:
            s = {**stats, **bound_stats(len(incumbent), len(deps.movable) + bound, False)}
            return _done(Outcome(Status.FEASIBLE, incumbent, s), chk, t_solver, t_physics, model)
        return _done(Outcome(Status.TIMEOUT, (), stats), chk, t_solver, t_physics, model)


def _refuter(deps: Dependencies, chk):
    """The loop's generalised cut, for the schedule search to ask about unstable arrangements:
    a reason when one of them proves that no plan at all can be stable
    (:mod:`mortplan.physics.exposure`), else None. Each arrangement is examined once."""
    from ...physics.exposure import exposed_failure
    from ...physics.static import StaticChecker

    static = chk if isinstance(chk, StaticChecker) else getattr(chk, "static", None)
    examined: set = set()

    def refute(state) -> str | None:
        if static is None or state in examined:
            return None
        examined.add(state)
        return exposed_failure(deps, chk, static, state)

    return refute


def _done(out: Outcome, chk, t_solver: float, t_physics: float, model: JointModel) -> Outcome:
    stats = dict(out.stats or {})
    stats.update(
        cuts=model.cuts,
        physics_checks=chk.checks,
        physics_cache_hits=chk.cache_hits,
        physics_confirmed=chk.stats.get("confirmed"),
        physics_pybullet_s=chk.stats.get("pybullet_s"),
        time_physics_s=round(t_physics, 6),
        time_solver_s=round(t_solver, 6),
    )
    return Outcome(out.status, out.moves, stats)
