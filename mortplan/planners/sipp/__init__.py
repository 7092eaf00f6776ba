"""SIPP: the exact integer-programming planner (build, solve, decode), with its stability loop.

See docs/algorithms.md for the model, its correctness argument, and exactly which
plans the optimality proof covers when physics is on.
"""

from __future__ import annotations

import math
import time
from typing import Any

from ...errors import InputError
from ...graphs import Dependencies
from ...model.instance import Instance, Loc
from ...model.plan import Status
from ..base import Options, Outcome, Planner
from ..greedy import greedy_executor
from .components import reduce, whole
from .decode import decode, removal_order
from .schedule import find_schedule
from .solve import JointModel, SolverParams, solve_component

SOLVERS = ("cp-sat", "mip")
FORMULATIONS = ("order", "perm", "cycles")


class SippPlanner(Planner):
    name = "sipp"
    description = "exact ILP planner (CP-SAT by default; --solver mip for SCIP), with a physics loop"
    stability_modes = ("pybullet", "static", "none")
    handles_physics = True

    def prepare(self, options: Options) -> None:
        import ortools.sat.python.cp_model  # noqa: F401

        if options.get("solver") == "mip":
            import ortools.linear_solver.pywraplp  # noqa: F401
        if options.stability != "none":
            import pybullet  # noqa: F401
            import scipy.optimize  # noqa: F401

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        solver = options.get("solver") or "cp-sat"
        formulation = options.get("formulation") or "order"
        if solver not in SOLVERS:
            raise InputError(f"sipp: unknown solver {solver!r}; choose one of: {', '.join(SOLVERS)}")
        if formulation not in FORMULATIONS:
            raise InputError(f"sipp: unknown formulation {formulation!r}; choose one of: {', '.join(FORMULATIONS)}")
        params = SolverParams(solver, formulation, options.threads, options.seed)
        deadline = time.perf_counter() + options.time_limit if options.time_limit else math.inf
        if options.stability == "none":
            return _combinatorial(deps, options, params, deadline)
        if solver != "cp-sat" or formulation != "order":
            raise InputError("sipp: the stability loop runs on --solver cp-sat with the default formulation")
        return _with_physics(deps, options, params, deadline)


def _combinatorial(deps: Dependencies, options: Options, params: SolverParams, deadline: float) -> Outcome:
    t0 = time.perf_counter()
    warm = options.get("warm_start", True)
    hint: set[int] = set(greedy_executor(deps).buffer_visits) if warm else set()
    red = reduce(deps) if options.get("decompose", True) else whole(deps)
    t_build = time.perf_counter() - t0

    buffered = set(red.forced)
    bound = float(len(red.forced))
    optimal = True
    statuses: dict[str, int] = {}
    variables = constraints = 0
    t1 = time.perf_counter()
    for comp in red.components:
        sol = solve_component(comp, params, deadline - time.perf_counter(), hint & set(comp.nodes))
        buffered |= sol.buffered
        optimal &= sol.optimal
        bound += len(sol.buffered) if sol.optimal else math.ceil(sol.bound - 1e-6)
        statuses[sol.status] = statuses.get(sol.status, 0) + 1
        variables += sol.variables
        constraints += sol.constraints
    t_solve = time.perf_counter() - t1
    if not optimal and not warm and any(s not in ("OPTIMAL", "FEASIBLE") for s in statuses):
        return Outcome(Status.TIMEOUT, (), {"solver": params.solver, "solver_status": statuses})
    moves = decode(deps, red.graph, frozenset(buffered))
    stats = _bound_stats(len(moves), len(deps.movable) + bound, optimal)
    stats.update(
        solver=params.solver,
        formulation=params.formulation,
        objective=len(buffered),
        solver_status=statuses,
        components=len(red.components),
        largest_component=max((len(c.nodes) for c in red.components), default=0),
        forced_buffer=len(red.forced),
        settled=len(deps.settled),
        variables=variables,
        constraints=constraints,
        time_build_s=round(t_build, 6),
        time_solver_s=round(t_solve, 6),
    )
    return Outcome(Status.OPTIMAL if optimal else Status.FEASIBLE, moves, stats)


def _bound_stats(n_moves: int, lower: float, optimal: bool) -> dict[str, Any]:
    gap = 0.0 if optimal or not n_moves else max(0.0, (n_moves - lower) / n_moves)
    return {"best_bound": lower, "gap": gap}


def _with_physics(deps: Dependencies, options: Options, params: SolverParams, deadline: float) -> Outcome:
    """Solve, look for a stable schedule of the buffer set, cut it away if there is none, repeat."""
    from ...physics import checker_for_mode
    from ...physics.replay import replay

    inst = deps.instance
    red = reduce(deps)
    stats: dict[str, Any] = {"solver": "cp-sat", "cuts": 0, "schedule_nodes": 0, "iterations": 0}
    t_solver = t_physics = 0.0
    with checker_for_mode(options.stability) as chk:
        t = time.perf_counter()
        start_ok = chk.check(inst, deps.initial_locs())
        goal_ok = chk.check(inst, tuple(Loc.GOAL for _ in inst.objects))
        t_physics += time.perf_counter() - t
        for what, rep in (("start", start_ok), ("goal", goal_ok)):
            if not rep.stable:
                stats["reason"] = f"the {what} arrangement is unstable: {', '.join(rep.moved) or 'objects drift'} move"
                return Outcome(Status.INFEASIBLE, (), {**stats, **chk.stats})
        # incumbent: greedy's plan, if it stands
        t = time.perf_counter()
        g = greedy_executor(deps)
        incumbent = tuple(g.moves) if replay(inst, g.moves, chk, deps).stable else None
        t_physics += time.perf_counter() - t
        hint = frozenset(g.buffer_visits)
        model = JointModel(deps.movable, deps.settled, red.components, red.forced, params)
        bound = 0.0
        while True:
            stats["iterations"] += 1
            t = time.perf_counter()
            status, buffered, b_bound = model.solve(deadline - time.perf_counter(), hint)
            t_solver += time.perf_counter() - t
            if status == "INFEASIBLE":
                stats["reason"] = "no stable plan in which each object moves at most twice"
                return _done(Outcome(Status.INFEASIBLE, (), stats), chk, t_solver, t_physics, model)
            if buffered is None or status != "OPTIMAL":
                bound = max(bound, b_bound)
                break
            bound = float(b_bound)
            t = time.perf_counter()
            sched = find_schedule(deps, buffered, chk, removal_order(red.graph, buffered), deadline)
            t_physics += time.perf_counter() - t
            stats["schedule_nodes"] += sched.nodes
            if sched.moves is not None:
                s = {**stats, **_bound_stats(len(sched.moves), len(deps.movable) + bound, True), "objective": b_bound,
                     "lifted_settled": len(buffered & deps.settled)}
                return _done(Outcome(Status.OPTIMAL, sched.moves, s), chk, t_solver, t_physics, model)
            if not sched.proven:
                break  # out of time inside the schedule search
            model.exclude(buffered)
            hint = buffered
        # time is up: the incumbent, if any
        if incumbent is not None:
            s = {**stats, **_bound_stats(len(incumbent), len(deps.movable) + bound, False)}
            return _done(Outcome(Status.FEASIBLE, incumbent, s), chk, t_solver, t_physics, model)
        return _done(Outcome(Status.TIMEOUT, (), stats), chk, t_solver, t_physics, model)


def _done(out: Outcome, chk, t_solver: float, t_physics: float, model: JointModel) -> Outcome:
    stats = dict(out.stats or {})
    stats.update(
        cuts=model.cuts,
        physics_checks=chk.checks,
        physics_cache_hits=chk.cache_hits,
        time_physics_s=round(t_physics, 6),
        time_solver_s=round(t_solver, 6),
    )
    return Outcome(out.status, out.moves, stats)
