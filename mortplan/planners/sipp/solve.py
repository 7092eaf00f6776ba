"""Solve step of SIPP: the fewest buffered objects of one component, by CP-SAT or a MIP solver.

Three formulations of the same model (docs/algorithms.md), selectable for comparison:

* ``order`` (default): integer removal times with strict precedences, and a buffer
  boolean per object that switches off its direct in-edges. A feasible assignment
  exists exactly when the active edges form no cycle; times need not be distinct.
* ``perm``: the paper's permutation model: the same, plus all-different times
  (a permutation of 1..m), as the paper writes it.
* ``cycles``: a hitting-set model over the cycles of the precedence graph,
  generated lazily: solve, find cycles among the active edges, add them, repeat
  (:mod:`.lazy`; by CP-SAT or, with ``solver="mip"``, SCIP; or with ``search="maxsat"`` by
  RC2, one MaxSAT solver kept across the rounds, :mod:`.maxsat`).

Every formulation returns the set of buffered objects, whether it is proven
optimal, and the best bound.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ...model.settings import DEFAULT_THREADS
from .components import Component, ComponentSolution

#: ``report(incumbent, bound)``: a component's best buffer count so far and its lower bound
Report = Callable[[int, float], None]


@dataclass(frozen=True)
class SolverParams:
    """The sipp options a solve runs with, every one given: their defaults are declared once,
    in :attr:`SippPlanner.extra_options <mortplan.planners.sipp.SippPlanner.extra_options>`."""

    solver: str
    formulation: str
    #: None: each solver's declared default (:data:`~mortplan.model.settings.DEFAULT_THREADS`, ...)
    threads: int | None
    seed: int
    #: ``cycles`` only: seed the first round with every short chordless cycle (:mod:`.short_cycles`)
    seed_cycles: bool
    #: ``cycles`` only: ``auto`` (by component size), ``core`` (CP-SAT separation rounds, then a
    #: core-guided proof), ``portfolio`` (CP-SAT's default workers every round) or ``maxsat``
    #: (RC2), :data:`.lazy.SEARCHES`
    search: str
    #: ``search="maxsat"`` only: the SAT solver under RC2, :data:`.maxsat.SAT_SOLVERS`
    sat_solver: str


def cpsat_params(solver, params: SolverParams, time_left: float) -> None:
    if time_left != float("inf"):
        solver.parameters.max_time_in_seconds = max(time_left, 0.01)
    solver.parameters.num_workers = params.threads or DEFAULT_THREADS
    solver.parameters.random_seed = params.seed


def add_order_constraints(m, comp: Component, b: dict, all_different: bool = False) -> dict:
    """Add one component's removal-time model to CP-SAT model ``m``; return its time variables.

    ``b[v]`` is v's buffer flag: a buffered object's direct in-edges are switched off.
    The combinatorial solve and the physics loop's joint model both build on this.
    """
    t = {v: m.NewIntVar(0, len(comp.nodes) - 1, f"t[{v}]") for v in comp.nodes}
    for u, v in comp.start_edges:
        m.Add(t[u] < t[v])
    for u, v in comp.direct_edges:
        m.Add(t[u] < t[v]).OnlyEnforceIf(b[v].Not())
    if all_different:
        m.AddAllDifferent(list(t.values()))
    for v in comp.forced:
        m.Add(b[v] == 1)
    return t


def solve_order(
    comp: Component, params: SolverParams, time_left: float, hint: set[int], report: Report | None = None
) -> ComponentSolution:
    """The ``order`` (or ``perm``) model in CP-SAT. ``hint`` must be a feasible buffer set: it is
    the answer when the time runs out before CP-SAT finds one."""
    from ortools.sat.python import cp_model

    m = cp_model.CpModel()
    nodes = comp.nodes
    b = {v: m.NewBoolVar(f"b[{v}]") for v in nodes}
    add_order_constraints(m, comp, b, all_different=params.formulation == "perm")
    m.Minimize(sum(b.values()))
    for v in nodes:
        m.AddHint(b[v], v in hint)
    s = cp_model.CpSolver()
    cpsat_params(s, params, time_left)
    st = s.Solve(m, _reporter(report) if report else None)
    proto = m.Proto()
    size = dict(variables=len(proto.variables), constraints=len(proto.constraints))
    if st in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        chosen = frozenset(v for v in nodes if s.Value(b[v]))
        return ComponentSolution(chosen, st == cp_model.OPTIMAL, s.BestObjectiveBound(), s.StatusName(st), **size)
    return ComponentSolution(frozenset(hint), False, s.BestObjectiveBound(), s.StatusName(st), **size)


def _reporter(report: Report):
    """A CP-SAT solution callback that reports every improving solution with the bound."""
    from ortools.sat.python import cp_model

    class Reporter(cp_model.CpSolverSolutionCallback):
        def on_solution_callback(self) -> None:
            report(round(self.ObjectiveValue()), self.BestObjectiveBound())

    return Reporter()


def solve_mip(comp: Component, params: SolverParams, time_left: float, hint: set[int]) -> ComponentSolution:
    """The ``order`` model as a MIP with big-M indicator rows, solved by SCIP.

    (OR-Tools 9.15's HiGHS wrapper crashes the process on these models, so SCIP it is.)
    """
    from ortools.linear_solver import pywraplp

    s = pywraplp.Solver.CreateSolver("SCIP")
    nodes = comp.nodes
    big = len(nodes)
    t = {v: s.IntVar(0, big - 1, f"t[{v}]") for v in nodes}
    b = {v: s.BoolVar(f"b[{v}]") for v in nodes}
    for u, v in comp.start_edges:
        s.Add(t[u] + 1 <= t[v])
    for u, v in comp.direct_edges:
        s.Add(t[u] + 1 <= t[v] + big * b[v])
    for v in comp.forced:
        s.Add(b[v] == 1)
    s.Minimize(sum(b.values()))
    if time_left != float("inf"):
        s.SetTimeLimit(int(max(time_left, 0.01) * 1000))
    if params.threads:
        s.SetNumThreads(params.threads)
    s.SetHint(list(b.values()), [1.0 if v in hint else 0.0 for v in nodes])
    st = s.Solve()
    size = dict(variables=s.NumVariables(), constraints=s.NumConstraints())
    names = {pywraplp.Solver.OPTIMAL: "OPTIMAL", pywraplp.Solver.FEASIBLE: "FEASIBLE"}
    if st in names:
        chosen = frozenset(v for v in nodes if b[v].solution_value() > 0.5)
        bound = s.Objective().BestBound()
        return ComponentSolution(chosen, st == pywraplp.Solver.OPTIMAL, bound, names[st], **size)
    return ComponentSolution(frozenset(hint), False, 0.0, f"status {st}", **size)


def _order_formulation(
    comp: Component, params: SolverParams, time_left: float, hint: set[int], report: Report | None
) -> ComponentSolution:
    """``order`` and ``perm``: CP-SAT, or with ``solver="mip"`` the big-M twin (without all-different)."""
    if params.solver == "mip":
        return solve_mip(comp, params, time_left, hint)
    return solve_order(comp, params, time_left, hint, report)


def _cycles_formulation(
    comp: Component, params: SolverParams, time_left: float, hint: set[int], report: Report | None
) -> ComponentSolution:
    """``cycles``: the lazy hitting set, by the search ``params.search`` names (``auto``: by size)."""
    search = params.search
    if search == "auto":
        from .lazy import AUTO_MAXSAT

        search = "maxsat" if len(comp.nodes) <= AUTO_MAXSAT else "core"
    if search == "maxsat" and params.solver == "cp-sat":
        from .maxsat import solve_maxsat

        return solve_maxsat(
            comp, time_left, hint, report, params.seed_cycles, params.sat_solver, params.threads, params.seed
        )
    from .lazy import solve_lazy

    return solve_lazy(
        comp, params.solver, params.threads, params.seed, time_left, hint, report, params.seed_cycles, search
    )


#: how one formulation solves a component: ``(component, params, seconds left, hint, report)``
Formulation = Callable[[Component, SolverParams, float, set[int], Report | None], ComponentSolution]

#: every formulation by its ``-O formulation=`` name, one signature (pyperplan's ``SEARCHES``)
FORMULATIONS: dict[str, Formulation] = {
    "order": _order_formulation,
    "perm": _order_formulation,
    "cycles": _cycles_formulation,
}


def solve_component(
    comp: Component, params: SolverParams, time_left: float, hint: set[int], report: Report | None = None
) -> ComponentSolution:
    """The fewest buffered objects of ``comp``; ``hint`` is a feasible buffer set (the fallback)."""
    return FORMULATIONS[params.formulation](comp, params, time_left, hint, report)
