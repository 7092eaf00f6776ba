"""The same buffer set on every run: a canonical choice among the optimal ones.

Most instances have many optimal buffer sets, and which one a parallel CP-SAT search (or the
race between RC2 and the CP-SAT rounds beside it) returns depends on thread timing, so the
same instance and options gave different plans of the same length from run to run. Once the
optimum ``c`` of a model is known, :func:`canonical_choice` solves the model once more with
its cost fixed at ``c`` and a new objective, the sum of the buffered objects' indices, on one
CP-SAT worker with a fixed seed, no hint and a *deterministic* time limit (CP-SAT's work
counter, not the clock). Such a search depends only on the model, so every run returns the
same set: the lowest-index optimal set when it proves it, else the best one its fixed budget
reached. Components of more than :data:`CANONICAL_MAX` objects skip it (it is too slow there),
and so does one whose budget finds no set: the planner keeps the first search's set, and its
stats count them (``canonical_skipped``). Without a time limit such a component is
deterministic anyway: the default search (RC2 MaxSAT, :mod:`.maxsat`) then runs alone, with
no parallel rounds beside it. With a limit, or the CP-SAT core search (components over 400
objects), its set may differ between runs.

The decode that follows (:mod:`.decode`) is canonical already: the lexicographically smallest
removal order and placements lowest goal first.
"""

from __future__ import annotations

from collections.abc import Mapping

#: the canonical search's budget in CP-SAT's deterministic time units (about seconds of one
#: core's work): components of the benchmark pyramids take a small fraction of it
DETERMINISTIC_LIMIT = 5.0
#: kernel components above this many objects skip the CP-SAT canonical search: one worker
#: without a hint took minutes on a 162-object kernel (3D pyramid n = 285), where the solve
#: took a second (the physics loop's joint model is not limited: on the 2D pyramid of 66 its
#: canonical search takes a few hundredths of a second)
CANONICAL_MAX = 60


def canonical_choice(
    model,
    b: Mapping[int, object],
    weights: Mapping[int, int],
    cost: int,
    det_limit: float = DETERMINISTIC_LIMIT,
    time_left: float = float("inf"),
) -> frozenset[int] | None:
    """The canonical optimal set of ``model`` (a CP-SAT model whose objective was the weighted
    count of ``b``), or None when the fixed budget found none. ``model`` itself is not changed."""
    from ortools.sat.python import cp_model

    m = model.Clone()
    m.ClearObjective()
    m.ClearHints()
    bb = {v: m.GetBoolVarFromProtoIndex(var.Index()) for v, var in b.items()}
    m.Add(sum(weights[v] * bb[v] for v in bb) == cost)
    m.Minimize(sum((v + 1) * bb[v] for v in bb))
    s = cp_model.CpSolver()
    s.parameters.num_workers = 1
    s.parameters.random_seed = 0
    s.parameters.max_deterministic_time = det_limit
    if time_left != float("inf"):
        s.parameters.max_time_in_seconds = max(time_left, 0.01)
    st = s.Solve(m)
    if st not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    return frozenset(v for v in bb if s.Value(bb[v]))


def canonical_component(comp, cost: int, time_left: float = float("inf")) -> frozenset[int] | None:
    """The canonical set of ``cost`` buffered objects of one component (the ``order`` model)."""
    from ortools.sat.python import cp_model

    from .solve import add_order_constraints

    if len(comp.nodes) > CANONICAL_MAX:
        return None
    m = cp_model.CpModel()
    b = {v: m.NewBoolVar(f"b[{v}]") for v in comp.nodes}
    add_order_constraints(m, comp, b)
    return canonical_choice(m, b, {v: 1 for v in comp.nodes}, cost, time_left=time_left)


