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
from ..greedy import greedy_builder
from .components import reduce
from .cuts import MAX_SIMULATIONS, Cut, CutFinder, failing_groups
from .decode import removal_order
from .joint import JointModel
from .learned import LearnedResult, PatternStore, applies, find_learned
from .schedule import DeadStates, find_schedule
from .sides import SideSearch
from .solve import SolverParams

#: from its first dead end or fall on, a schedule search gets this share of the time left, at
#: least MIN_SLICE_S, before its buffer set is skipped (not refuted): one deep failure cannot
#: spend the whole limit (one that never failed is not cut). A skipped set is searched again
#: with twice its slice before any dearer set is tried
MIN_SLICE_S = 2.0
SLICE_FRACTION = 0.1
#: the share of the time left that a turn of the side search (:mod:`.sides`) may spend: one turn
#: after each schedule search that finds no plan, until it is decided
SIDES_FRACTION = 0.6
#: this share of the limit is kept for replaying greedy's plan as the incumbent when the loop
#: runs out of time (the loop stops that much earlier; a replay cut off by the limit: no incumbent)
INCUMBENT_FRACTION = 0.25
#: the loop stops this long before the limit (this share of it, at least GUARD_S seconds): a
#: physics check in progress is not interrupted, and the whole ``mortplan solve`` command must
#: answer by the limit, while the planner's clock starts only after the command's start-up
#: (imports, ~1.3 s) and stops before the plan is validated and written; a share of 3 % was
#: measured too little for a 60 s limit on a 40-object pile (docs/algorithms.md)
GUARD_S = 1.0
GUARD_FRACTION = 0.06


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
    from ...physics import checker_for, ends_unstable
    from ...physics.replay import replay

    inst = deps.instance
    with checker_for(options.setting) as chk:
        t = time.perf_counter()
        why = ends_unstable(inst, deps, chk)
        t_ends = time.perf_counter() - t
        if why:
            stats = {"solver": "cp-sat", "tilt": options.tilt, "reason": why}
            return Outcome(Status.INFEASIBLE, (), {**stats, **chk.stats})
        # greedy's plan: its buffer set hints the first solve; it is replayed as the incumbent
        # only if the loop runs out of time, in a reserve kept for that (replaying it up front
        # cost more than the whole loop on most piles: each arrangement that needs pybullet ~1 s)
        g = greedy_builder(deps)
        loop = _Loop(deps, chk, params, frozenset(g.buffer_visits), options.tilt)
        loop.t_physics = t_ends
        left = deadline - time.perf_counter()
        end = deadline if math.isinf(deadline) else deadline - max(GUARD_S, GUARD_FRACTION * left)
        out = loop.run(end if math.isinf(deadline) else end - INCUMBENT_FRACTION * left)
        if out is not None:
            return out
        # time is up: greedy's plan, if it stands (in the reserve and what the loop left)
        t = time.perf_counter()
        stands = replay(inst, g.moves, chk, deps, deadline=end - loop.longest_check).stable
        loop.t_physics += time.perf_counter() - t
        if stands:
            s = {**loop.stats, **bound_stats(len(g.moves), len(deps.movable) + loop.bound, False)}
            return loop.done(Outcome(Status.FEASIBLE, tuple(g.moves), s))
        # greedy's plan falls: what is left of the reserve goes back to the loop
        loop.stats["reserve_resumed"] = True
        out = loop.run(end)
        return out if out is not None else loop.done(Outcome(Status.TIMEOUT, (), loop.stats))


class _Loop:
    """The loop's state across its runs: the model, the pending sets, the remembered dead states."""

    def __init__(self, deps: Dependencies, chk, params: SolverParams, hint: frozenset[int], tilt) -> None:
        self.deps = deps
        self.chk = chk
        self.red = reduce(deps)
        self.model = JointModel(deps.movable, deps.settled, self.red.components, self.red.forced, params)
        self.hint = hint
        self.stats: dict[str, Any] = {
            "solver": "cp-sat", "tilt": tilt, "cuts": 0, "generalised_cuts": 0, "generalised_cut_sizes": [],
            "schedule_nodes": 0, "iterations": 0, "revisited": 0,
        }
        self.t_solver = self.t_physics = 0.0
        self.bound = 0.0
        #: buffer sets whose schedule search ran out of its slice: skipped, not refuted; each is
        #: searched again, with twice the slice, before any dearer set is tried
        self.pending: list[_Pending] = []
        self.dead = DeadStates()
        self.longest_check = 0.0
        self.refute = _Refuter(deps, chk)
        #: the learned search's patterns, shared by every buffer set's model
        self.patterns = PatternStore()
        #: a set the model proposed whose search has not started (the loop ran out of time first)
        self.proposed: tuple[float, frozenset[int]] | None = None
        #: the side search (:mod:`.sides`), made at the first search that finds no plan
        self.side: SideSearch | None = None

    def search(self, buffered: frozenset[int], slice_s: float, until: float, again: bool = False):
        """One buffer set's schedule search: depth-first (fast when few arrangements fail), or,
        when a depth-first search of it ran out of its slice (``again``), the learned search
        (:mod:`.learned`), whose patterns outlive the search where DFS could only re-meet them."""
        t = time.perf_counter()
        if again and self._learns(buffered):
            self.refute.new_search()
            res = self._learned(buffered, min(until, t + slice_s))
            self.t_physics += time.perf_counter() - t
            return res
        order = removal_order(self.red.graph, buffered)
        self.refute.new_search()
        sched = find_schedule(
            self.deps,
            buffered,
            self.chk,
            order,
            until,
            lambda s: self.refute(s, buffered),
            slice_s,
            self.dead,
            self.longest_check,
        )
        self.longest_check = max(self.longest_check, sched.longest_check)
        self.stats["schedule_nodes"] += sched.nodes
        self.t_physics += time.perf_counter() - t
        return sched

    def _learns(self, buffered: frozenset[int]) -> bool:
        return self.refute.static is not None and applies(self.deps, buffered)

    def _learned(self, buffered: frozenset[int], until: float) -> LearnedResult:
        res = find_learned(
            self.deps, buffered, self.chk, self.refute.static, self.patterns, until, self.refute.finder.prec,
            lambda s: self.refute(s, buffered), self.longest_check,
        )
        self.longest_check = max(self.longest_check, res.longest_check)
        self.stats["learned_rounds"] = self.stats.get("learned_rounds", 0) + res.rounds
        self.stats["learned_patterns"] = len(self.patterns)
        return res

    def sides(self, until: float) -> Outcome | None:
        """After a search that found no plan, while undecided: ``infeasible`` when a side of the
        pile has no stable order at all (:mod:`.sides`), whatever the buffer set; else None.
        Each turn may spend ``SIDES_FRACTION`` of the time left and goes on where the last one
        stopped."""
        if self.side is None:
            self.side = SideSearch(self.deps, self.chk)
        elif self.side.result.decided:
            return None
        t = time.perf_counter()
        res = self.side.run(t + SIDES_FRACTION * max(0.0, until - t), self.longest_check)
        self.t_physics += time.perf_counter() - t
        self.stats.update(sides_s=round(res.seconds, 3), sides_sets=res.sets, sides_decided=res.decided)
        return None if res.reason is None else self.refuted(res.reason)

    def has_time(self, until: float) -> bool:
        """Whether a physics check as long as the longest one so far would still end by ``until``."""
        return time.perf_counter() + self.longest_check < until

    def done(self, out: Outcome) -> Outcome:
        self.stats["unresolved"] = len(self.pending)
        self.stats["dead_states"] = len(self.dead)
        self.stats["cut_tries_skipped"] = self.refute.skipped
        return _done(out, self.chk, self.t_solver, self.t_physics, self.model)

    def found(self, moves, cost: float, buffered: frozenset[int]) -> Outcome:
        # every set cheaper than ``cost`` is refuted: pending ones are never cheaper here
        lower = min([cost, *(q.cost for q in self.pending)])
        optimal = lower >= cost
        s = {
            **self.stats,
            **bound_stats(len(moves), len(self.deps.movable) + lower, optimal),
            "objective": cost,
            "lifted_settled": len(buffered & self.deps.settled),
        }
        self.stats = s
        return self.done(Outcome(Status.OPTIMAL if optimal else Status.FEASIBLE, moves, s))

    def refuted(self, reason: str) -> Outcome:
        self.stats["reason"] = reason
        return self.done(Outcome(Status.INFEASIBLE, (), self.stats))

    def apply_cut(self, cut: Cut) -> Outcome | None:
        """Add a generalised cut to the model; ``infeasible`` when it holds for every buffer set."""
        if not cut.direct:  # the groups every plan must show alone, as "id@loc" (for the record)
            ids = self.deps.instance.ids
            self.stats["refuting_cases"] = [[f"{ids[i]}@{loc.value}" for i, loc in sorted(c)] for c in cut.cases]
            return self.refuted(cut.reason(self.deps, self.chk))
        self.model.require_one_of(cut.direct)
        self.stats["generalised_cuts"] += 1
        self.stats["generalised_cut_sizes"].append(len(cut.direct))
        return None

    def settle(self, sched, buffered: frozenset[int], cost: float) -> Outcome | None:
        """What a search's result means for the loop: a plan, the end, or None (go on)."""
        if sched.moves is not None:
            return self.found(sched.moves, cost, buffered)
        if sched.cut is not None:
            return self.apply_cut(sched.cut)
        return None

    def run(self, until: float) -> Outcome | None:
        """Go on until ``until``: the answer, or None when the time ran out (``bound`` set)."""
        model, pending = self.model, self.pending
        while True:
            if self.proposed is None:
                self.stats["iterations"] += 1
                t = time.perf_counter()
                status, buffered, b_bound = model.solve(until - time.perf_counter(), self.hint)
                self.t_solver += time.perf_counter() - t
                if status != "INFEASIBLE" and (buffered is None or status != "OPTIMAL"):
                    self.bound = min([max(self.bound, b_bound), *(q.cost for q in pending)])
                    return None  # out of time in the solver
                cost = math.inf if status == "INFEASIBLE" else float(b_bound)
            else:
                status = "OPTIMAL"
                cost, buffered = self.proposed
                self.proposed = None
            # the pending sets cheaper than the next candidate come first, with doubled slices
            while pending and min(q.cost for q in pending) < cost and self.has_time(until):
                q = min(pending, key=lambda q: q.cost)
                q.slice_s *= 2
                self.stats["revisited"] += 1
                sched = self.search(q.buffered, q.slice_s, until, again=True)
                if sched.moves is not None or sched.cut is not None or sched.proven:
                    pending.remove(q)
                out = self.settle(sched, q.buffered, q.cost)
                if out is None and sched.moves is None:
                    out = self.sides(until)
                if out is not None:
                    return out
            if pending and min(q.cost for q in pending) < cost:
                self.bound = min(q.cost for q in pending)
                self.proposed = None if buffered is None else (cost, buffered)
                return None  # out of time while the cheapest sets are still pending
            if status == "INFEASIBLE" or buffered is None:
                return self.refuted("no stable plan in which each object moves at most twice")
            self.bound = cost
            if not self.has_time(until):
                self.proposed = (cost, buffered)
                return None
            slice_s = max(MIN_SLICE_S, SLICE_FRACTION * (until - time.perf_counter()))
            sched = self.search(buffered, slice_s, until)
            out = self.settle(sched, buffered, cost)
            if out is None and sched.moves is None:
                out = self.sides(until)
            if out is not None:
                return out
            if sched.cut is None:
                if not sched.proven:
                    if not self.has_time(until):
                        self.bound = min([self.bound, *(q.cost for q in pending)])
                        self.proposed = (cost, buffered)
                        return None  # out of time inside the schedule search
                    pending.append(_Pending(cost, buffered, slice_s))
                model.exclude(buffered)
            self.hint = buffered


class _Refuter:
    """The loop's generalised cut (:class:`mortplan.planners.sipp.cuts.CutFinder`), for the
    schedule search to ask about an unstable arrangement met while searching the schedules of
    ``buffered``: a cut that refutes ``buffered``, or None. The failing groups of an arrangement
    are computed once each; the finder's simulation budget is per search (:meth:`new_search`).
    A group that gave no cut for a buffer set is not asked again for it (the finder's answer
    depends on the group and the buffer set alone, but for which verdicts it can afford: a
    repeat could only find a cut the first try could not pay for, never refute another set)."""

    def __init__(self, deps: Dependencies, chk) -> None:
        from ...physics.static import StaticChecker

        self.deps = deps
        self.static = chk if isinstance(chk, StaticChecker) else getattr(chk, "static", None)
        self.finder = None if self.static is None else CutFinder(deps, self.static, chk)
        self._groups: dict = {}
        self._no_cut: set[tuple[frozenset, frozenset[int]]] = set()
        self.skipped = 0

    def new_search(self) -> None:
        if self.finder is not None:
            self.finder.budget = MAX_SIMULATIONS

    def __call__(self, state, buffered: frozenset[int]) -> Cut | None:
        if self.finder is None:
            return None
        groups = self._groups.get(state)
        if groups is None:
            groups = self._groups[state] = failing_groups(self.static, self.deps, state)
        for group in groups:
            if (group, buffered) in self._no_cut:
                self.skipped += 1
                continue
            cut = self.finder.cut(group, buffered)
            if cut is not None:
                return cut
            self._no_cut.add((group, buffered))
        return None


def _done(out: Outcome, chk, t_solver: float, t_physics: float, model: JointModel) -> Outcome:
    stats = dict(out.stats or {})
    stats.update(
        cuts=model.cuts,
        canonical_skipped=model.not_canonical,
        physics_checks=chk.checks,
        physics_cache_hits=chk.cache_hits,
        physics_confirmed=chk.stats.get("confirmed"),
        physics_pybullet_s=chk.stats.get("pybullet_s"),
        time_physics_s=round(t_physics, 6),
        time_solver_s=round(t_solver, 6),
    )
    return Outcome(out.status, out.moves, stats)
