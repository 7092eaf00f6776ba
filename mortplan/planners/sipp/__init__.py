"""SIPP: the exact integer-programming planner (build, solve, decode), with its stability loop.

See docs/algorithms.md for the model, its correctness argument, and exactly which
plans the optimality proof covers when physics is on.
"""

from __future__ import annotations

import math
import time

from ...errors import InputError
from ...graphs import Dependencies
from ...model.instance import Instance
from ...model.plan import Status, running_buffers
from ...model.settings import Stability
from ..base import Optimality, Options, Outcome, Planner, PlannerOption
from ..greedy import greedy_builder
from .buffers_cap import OBJECTIVES, solve_capped, solve_capped_physics
from .canonical import canonical_component
from .components import reduce, whole
from .decode import decode
from .kernel import KernelReduction, kernel
from .lazy import SEARCHES, Graph, repair
from .maxsat import SAT_SOLVERS
from .physics_loop import bound_stats, solve_with_physics
from .progress import Progress
from .solve import FORMULATIONS, SolverParams, solve_component

SOLVERS = ("cp-sat", "mip")


class SippPlanner(Planner):
    name = "sipp"
    description = "exact ILP planner (CP-SAT by default; --solver mip for SCIP), with a physics loop"
    stability_modes = (Stability.PYBULLET, Stability.STATIC, Stability.NONE)
    handles_physics = True
    optimality = Optimality.OPTIMAL
    extra_options = (
        PlannerOption("solver", "cp-sat", "cp-sat, or mip (SCIP through OR-Tools)", SOLVERS),
        # without physics the lazy hitting set is the fastest measured (docs/benchmarks.md, "SIPP
        # at a thousand blocks"); the stability loop's joint model is the order model
        PlannerOption(
            "formulation",
            "cycles",
            "cycles (lazy hitting set), order (removal times; the stability loop's), or perm (the paper's)",
            tuple(FORMULATIONS),
            physics_default="order",
        ),
        PlannerOption("decompose", True, "solve strongly connected components separately"),
        PlannerOption(
            "reductions", True, "kernelize first: contract start paths to a feedback vertex set, reduce (with decompose)"
        ),
        PlannerOption("warm_start", True, "hint the solver with greedy's buffer set"),
        PlannerOption("seed_cycles", True, "cycles: start from every 2-cycle and chordless 3- and 4-cycle"),
        PlannerOption(
            "search",
            "auto",
            "cycles with solver cp-sat: auto (maxsat on components of at most 400 objects, else core), core "
            "(separation rounds, then a CP-SAT core-guided proof), portfolio (CP-SAT's workers every round), or "
            "maxsat (one RC2 MaxSAT solver kept across the rounds)",
            SEARCHES,
        ),
        PlannerOption("sat_solver", "g4", "search maxsat: the SAT solver under RC2 (glucose 4 or 3)", SAT_SOLVERS),
        PlannerOption(
            "max_buffers", None, "at most this many objects in the buffer at once (--max-buffers)", kind=int
        ),
        PlannerOption(
            "objective",
            "moves",
            "moves (the fewest) or buffers (the fewest running buffers, then moves; --stability none) "
            "(--objective)",
            OBJECTIVES,
        ),
    )

    def prepare(self, options: Options) -> None:
        import ortools.sat.python.cp_model

        if options.get("solver") == "mip":
            import ortools.linear_solver.pywraplp  # noqa: F401
        if not options.setting.physical and options.get("search") in ("auto", "maxsat"):
            import pysat.examples.rc2  # noqa: F401
        if options.setting.physical:
            import pybullet  # noqa: F401
            import scipy.optimize  # noqa: F401

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        solver, formulation = options.get("solver"), options.get("formulation")
        params = SolverParams(
            solver, formulation, options.threads, options.seed, options.get("seed_cycles"),
            options.get("search"), options.get("sat_solver"),
        )
        deadline = time.perf_counter() + options.time_limit if options.time_limit else math.inf
        cap, objective = options.get("max_buffers"), options.get("objective", "moves")
        if cap is not None and cap < 0:
            raise InputError(f"sipp: --max-buffers must be >= 0, got {cap}")
        if objective != "moves" and options.setting.physical:
            raise InputError(f"sipp: --objective {objective} runs with --stability none")
        if cap is not None or objective == "buffers":
            if options.setting.physical:
                return solve_capped_physics(deps, options, params, deadline)
            # the optimum without the cap is a lower bound; when its plan fits the cap it is the answer
            free = _combinatorial(deps, options, params, deadline)
            if free.status is Status.OPTIMAL and objective == "moves" and running_buffers(free.moves) <= cap:
                return Outcome(free.status, free.moves, {**(free.stats or {}), "max_buffers": cap})
            return solve_capped(deps, options, params, deadline, free)
        if not options.setting.physical:
            return _combinatorial(deps, options, params, deadline)
        if solver != "cp-sat" or formulation != "order":
            raise InputError("sipp: the stability loop runs on --solver cp-sat with the default formulation")
        return solve_with_physics(deps, options, params, deadline)


def _combinatorial(deps: Dependencies, options: Options, params: SolverParams, deadline: float) -> Outcome:
    t0 = time.perf_counter()
    warm = options.get("warm_start")
    greedy: set[int] = set(greedy_builder(deps).buffer_visits) if warm else set()
    if not options.get("decompose"):
        red = whole(deps)
    elif options.get("reductions"):
        red = kernel(deps)
    else:
        red = reduce(deps)
    # a feasible buffer set per component: the fallback when the time runs out, and the hint
    hints = [repair(Graph.of(c), greedy & set(c.nodes) | c.forced) if warm else set() for c in red.components]
    t_build = time.perf_counter() - t0

    base = len(deps.movable) + len(red.forced)
    upper = {k: len(h) if warm else len(c.nodes) for k, (c, h) in enumerate(zip(red.components, hints))}
    track = Progress(base, upper, options.progress, t0)
    buffered = set(red.forced)
    optimal = True
    statuses: dict[str, int] = {}
    searches: dict[str, int] = {}  # cycles: how many components each search solved
    variables = constraints = rounds = not_canonical = 0
    t1 = time.perf_counter()
    for k, comp in enumerate(red.components):
        report = track.reporter(k)
        sol = solve_component(comp, params, deadline - time.perf_counter(), hints[k], report)
        chosen = sol.buffered if sol.optimal or not warm or len(sol.buffered) <= len(hints[k]) else hints[k]
        if sol.optimal and 0 < len(chosen) < len(comp.nodes):
            # the same optimal set on every run (:mod:`.canonical`)
            canon = canonical_component(comp, len(chosen), deadline - time.perf_counter())
            if canon is None:
                not_canonical += 1
            else:
                chosen = canon
        report(len(chosen), len(chosen) if sol.optimal else sol.bound)
        buffered |= chosen
        optimal &= sol.optimal
        statuses[sol.status] = statuses.get(sol.status, 0) + 1
        if "search" in sol.stats:
            searches[sol.stats["search"]] = searches.get(sol.stats["search"], 0) + 1
        variables += sol.variables
        constraints += sol.constraints
        rounds += sol.iterations
    t_solve = time.perf_counter() - t1
    if not optimal and not warm and any(s not in ("OPTIMAL", "FEASIBLE") for s in statuses):
        return Outcome(Status.TIMEOUT, (), {"solver": params.solver, "solver_status": statuses})
    moves = decode(deps, red.graph, frozenset(buffered))
    bound = base + sum(track.lower.values())
    stats = bound_stats(len(moves), bound, optimal)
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
        incumbents=track.history,
        canonical_skipped=not_canonical,
    )
    if isinstance(red, KernelReduction):
        stats.update(reductions=dict(red.fired), contracted=[red.contracted_nodes, red.contracted_edges])
    if params.formulation == "cycles":
        stats.update(rounds=rounds, search=searches)
    return Outcome(Status.OPTIMAL if optimal else Status.FEASIBLE, moves, stats)
