"""SIPP with bounded buffer space: the fewest moves with at most K objects in the buffer at once.

The plan class (docs/algorithms.md, "Bounded buffer space") is the *two-move class* of the
stability loop: every object goes start -> goal, or start -> buffer -> goal (an object that
starts at its goal but must move: goal -> buffer -> goal; with physics also a settled one).
Within it a plan is fixed by the times of its events, and :class:`EventModel` states exactly
the conditions under which a timing is a legal plan:

* ``r[v]``, the time v leaves its start (to its goal or the buffer), and ``g[v]``, the time it
  reaches its goal: ``g[v] == r[v]`` when it goes straight, ``g[v] > r[v]`` when buffered
  (``b[v]``);
* v is picked after everything over it at the start: ``r[u] < r[v]`` (the start edges);
* v reaches its goal after everything below its goal: ``g[w] < g[v]``, and after every start
  object that blocks its goal has left: ``r[l] < g[v]`` (the safe-placement rule of
  :meth:`mortplan.graphs.Dependencies.safe_to_place`);
* the buffer intervals ``[r[v], g[v])`` of the buffered objects overlap at most K deep at any
  time (a cumulative constraint). Events at one time share no precedence, so they can run in
  any order; the decode runs placements first, so the count never passes K in between.

Without physics this model is solved directly (settled objects never move: keeping one in
place never blocks a move nor costs a slot). With physics the loop enumerates buffer sets of
the joint model by cost and searches each one's stable schedules under the cap
(:func:`.schedule.find_schedule` with ``max_buffers``), first checking that the cap is
feasible at all without physics.
"""

from __future__ import annotations

import math
import time
from typing import Any

from ...graphs import Dependencies
from ...model.instance import Loc
from ...model.plan import Move, Status
from ..base import Options, Outcome
from .solve import SolverParams, cpsat_params

#: what sipp minimises: moves (the default), or the fewest running buffers, then moves
OBJECTIVES = ("moves", "buffers")


def cap_reason(k: int) -> str:
    return f"no plan in which each object moves at most twice holds at most {k} object(s) in the buffer at once"


class EventModel:
    """The two-move plans of the movable objects as event times (module docstring)."""

    def __init__(self, deps: Dependencies, max_buffers: int | None, objective: str = "moves") -> None:
        from ortools.sat.python import cp_model

        self.deps = deps
        self.cp = cp_model
        m = self.m = cp_model.CpModel()
        mov = self.movable = deps.movable
        horizon = max(1, 2 * len(mov))
        self.b = {v: m.NewBoolVar(f"b[{v}]") for v in mov}
        self.r = {v: m.NewIntVar(0, horizon - 1, f"r[{v}]") for v in mov}
        self.g = {v: m.NewIntVar(0, horizon - 1, f"g[{v}]") for v in mov}
        movable = set(mov)
        for v in mov:
            m.Add(self.g[v] == self.r[v]).OnlyEnforceIf(self.b[v].Not())
            m.Add(self.g[v] >= self.r[v] + 1).OnlyEnforceIf(self.b[v])
        for v in deps.buffer_forced:
            m.Add(self.b[v] == 1)
        for u, v in deps.start_above.edges:  # u lies over v at the start
            if u in movable and v in movable:
                m.Add(self.r[u] < self.r[v])
        for v in mov:
            for w in deps.goal_below[v]:
                if w in movable:
                    m.Add(self.g[w] < self.g[v])
            for l in deps.blockers[v]:
                if l != v and l in movable:
                    m.Add(self.r[l] < self.g[v])
        self.intervals = []
        for v in mov:
            size = m.NewIntVar(0, horizon, f"held[{v}]")
            self.intervals.append(
                m.NewOptionalIntervalVar(self.r[v], size, self.g[v], self.b[v], f"buffer[{v}]")
            )
        n_buf = sum(self.b.values())
        if objective == "buffers":
            # the fewest running buffers first, then the fewest moves
            self.peak = m.NewIntVar(0, len(mov) if max_buffers is None else max_buffers, "peak")
            m.AddCumulative(self.intervals, [1] * len(self.intervals), self.peak)
            m.Minimize((len(mov) + 1) * self.peak + n_buf)
        else:
            if max_buffers is not None:
                m.AddCumulative(self.intervals, [1] * len(self.intervals), max_buffers)
            m.Minimize(n_buf)

    def at_least(self, buffered: int) -> None:
        """A lower bound on the buffered objects (the optimum without the cap)."""
        self.m.Add(sum(self.b.values()) >= buffered)

    def hint_plan(self, moves: tuple[Move, ...]) -> None:
        """Hint the solver with a two-move plan's event times (one over the cap is repaired by it)."""
        index = self.deps.instance.index
        seen: dict[int, int] = {}
        for t, m in enumerate(moves):
            v = index[m.object]
            if v not in self.b:
                continue
            if m.dst is Loc.BUFFER:
                self.m.AddHint(self.b[v], True)
                self.m.AddHint(self.r[v], t)
                seen[v] = t
            elif m.src is Loc.BUFFER:
                self.m.AddHint(self.g[v], t)
            else:
                self.m.AddHint(self.b[v], False)
                self.m.AddHint(self.r[v], t)
                self.m.AddHint(self.g[v], t)

    def solve(self, params: SolverParams, time_left: float):
        """(status name, buffer set or None, lower bound on buffered objects, moves or None)."""
        cp = self.cp
        s = cp.CpSolver()
        cpsat_params(s, params, time_left)
        # one worker and a fixed seed: the same plan on every run (docs/algorithms.md)
        s.parameters.num_workers = 1
        st = s.Solve(self.m)
        if st not in (cp.OPTIMAL, cp.FEASIBLE):
            return s.StatusName(st), None, s.BestObjectiveBound(), None
        chosen = frozenset(v for v in self.movable if s.Value(self.b[v]))
        return s.StatusName(st), chosen, s.BestObjectiveBound(), self._moves(s)

    def _moves(self, s) -> tuple[Move, ...]:
        ids = self.deps.instance.ids
        init = self.deps.initial_locs()
        events = []
        for v in self.movable:
            r, g = s.Value(self.r[v]), s.Value(self.g[v])
            if s.Value(self.b[v]):
                events.append((g, 0, v, Move(ids[v], Loc.BUFFER, Loc.GOAL)))
                events.append((r, 2, v, Move(ids[v], init[v], Loc.BUFFER)))
            else:
                events.append((r, 1, v, Move(ids[v], init[v], Loc.GOAL)))
        return tuple(m for *_, m in sorted(events, key=lambda e: e[:3]))


def solve_capped(
    deps: Dependencies, options: Options, params: SolverParams, deadline: float, uncapped: Outcome | None = None
) -> Outcome:
    """Without physics: the event model, solved once. ``uncapped`` is the optimal plan without
    the cap (a lower bound on the moves, and the hint), when the caller has one."""
    k = options.get("max_buffers")
    objective = options.get("objective", "moves")
    t0 = time.perf_counter()
    model = EventModel(deps, k, objective)
    if uncapped is not None and uncapped.status is Status.OPTIMAL:
        model.hint_plan(uncapped.moves)
        if objective == "moves":
            model.at_least(len(uncapped.moves) - len(deps.movable))
    t_build = time.perf_counter() - t0
    t1 = time.perf_counter()
    status, chosen, bound, moves = model.solve(params, deadline - time.perf_counter())
    stats: dict[str, Any] = {
        "solver": "cp-sat", "formulation": "events", "max_buffers": k, "objective_kind": objective,
        "solver_status": status, "time_build_s": round(t_build, 6),
        "time_solver_s": round(time.perf_counter() - t1, 6),
    }
    if status == "INFEASIBLE":
        return Outcome(Status.INFEASIBLE, (), {**stats, "reason": cap_reason(k)})
    if moves is None:
        return Outcome(Status.TIMEOUT, (), stats)
    optimal = status == "OPTIMAL"
    if objective != "buffers":
        stats.update(best_bound=len(deps.movable) + math.ceil(bound - 1e-9))
    stats["objective"] = len(chosen or ())
    return Outcome(Status.OPTIMAL if optimal else Status.FEASIBLE, moves, stats)


def solve_capped_physics(deps: Dependencies, options: Options, params: SolverParams, deadline: float) -> Outcome:
    """With physics: buffer sets of the joint model by cost, each one's stable schedules under the cap."""
    from ...physics import checker_for, ends_unstable
    from .components import reduce
    from .decode import removal_order
    from .joint import JointModel
    from .schedule import DeadStates, find_schedule

    k = options.get("max_buffers")
    stats: dict[str, Any] = {"solver": "cp-sat", "formulation": "events", "max_buffers": k, "tilt": options.tilt}
    t0 = time.perf_counter()
    # the cap without physics first: physics only adds conditions (and a settled object's
    # lift never helps the cap), so if no plan fits the cap there, none fits it here
    comb = EventModel(deps, k)
    status, _, _, moves = comb.solve(params, deadline - time.perf_counter())
    t_solver = time.perf_counter() - t0
    if status == "INFEASIBLE":
        return Outcome(Status.INFEASIBLE, (), {**stats, "reason": cap_reason(k), "time_solver_s": round(t_solver, 6)})
    if moves is None:
        return Outcome(Status.TIMEOUT, (), {**stats, "time_solver_s": round(t_solver, 6)})
    floor = len(moves) - len(deps.movable)  # the fewest buffer moves under the cap, without physics
    t_physics = 0.0
    red = reduce(deps)
    with checker_for(options.setting) as chk:
        t = time.perf_counter()
        why = ends_unstable(deps.instance, deps, chk)
        t_physics += time.perf_counter() - t
        if why:
            return Outcome(Status.INFEASIBLE, (), {**stats, "reason": why, **chk.stats})
        joint = JointModel(deps.movable, deps.settled, red.components, red.forced, params)
        joint.m.Add(sum(joint.weights[v] * joint.b[v] for v in joint.movable) >= floor)
        dead = DeadStates()
        tried = 0
        result: Outcome | None = None
        while result is None:
            t = time.perf_counter()
            st, buffered, _ = joint.solve(deadline - t, frozenset())
            t_solver += time.perf_counter() - t
            if st == "INFEASIBLE":
                reason = f"no stable plan in which each object moves at most twice holds at most {k} object(s) in the buffer"
                result = Outcome(Status.INFEASIBLE, (), {**stats, "reason": reason})
                break
            if buffered is None or st != "OPTIMAL":
                result = Outcome(Status.TIMEOUT, (), dict(stats))
                break
            tried += 1
            t = time.perf_counter()
            sched = find_schedule(
                deps, buffered, chk, removal_order(red.graph, buffered), deadline, dead=dead, max_buffers=k
            )
            t_physics += time.perf_counter() - t
            if sched.moves is not None:
                cost = sum(joint.weights[v] for v in buffered)
                result = Outcome(Status.OPTIMAL, sched.moves, {**stats, "objective": cost})
            elif not sched.proven:
                result = Outcome(Status.TIMEOUT, (), dict(stats))
            else:
                joint.exclude(buffered)
        out_stats = dict(result.stats or {})
        out_stats.update(
            buffer_sets_tried=tried, physics_checks=chk.checks, canonical_skipped=joint.not_canonical,
            time_solver_s=round(t_solver, 6), time_physics_s=round(t_physics, 6),
        )
        return Outcome(result.status, result.moves, out_stats)
