"""The physics loop's CP-SAT model: one model over every object, re-solved with cuts.

Unlike the combinatorial solve (one model per component), physics may need to buffer
any object, settled ones included, so all buffer flags live in one model that is kept
across the loop's re-solves while cuts exclude what the stability checks ruled out.
"""

from __future__ import annotations

from .components import Component
from .canonical import canonical_choice
from .solve import SolverParams, add_order_constraints, cpsat_params


class JointModel:
    """One CP-SAT model over every movable object, kept across the physics loop's re-solves.

    Unlike the combinatorial path, every movable object's buffer flag is free here
    (physics may need to buffer an object that the combinatorics would not), and
    cuts exclude buffer sets proven to have no stable schedule: one set at a time (no-goods)
    or every set that buffers none of a few objects (generalised cuts).
    """

    def __init__(
        self,
        movable: tuple[int, ...],
        settled: frozenset[int],
        comps: tuple[Component, ...],
        forced: frozenset[int],
        params: SolverParams,
    ) -> None:
        from ortools.sat.python import cp_model

        self._cp = cp_model
        self.params = params
        self.m = cp_model.CpModel()
        # settled objects may be lifted and put back (2 moves) when physics needs it
        self.movable = tuple(sorted(set(movable) | settled))
        self.b = {v: self.m.NewBoolVar(f"b[{v}]") for v in self.movable}
        for v in forced:
            self.m.Add(self.b[v] == 1)
        for comp in comps:
            add_order_constraints(self.m, comp, self.b)
        self.weights = {v: 2 if v in settled else 1 for v in self.movable}
        self.m.Minimize(sum(self.weights[v] * self.b[v] for v in self.movable))
        self.cuts = 0
        #: optimal solves whose canonical choice was skipped or found no set in its budget
        self.not_canonical = 0

    def exclude(self, buffered: frozenset[int]) -> None:
        """Forbid exactly this buffer set."""
        self.m.AddBoolOr([self.b[v].Not() if v in buffered else self.b[v] for v in self.movable])
        self.cuts += 1

    def require_one_of(self, objects: frozenset[int]) -> None:
        """Forbid every buffer set that buffers none of ``objects`` (a generalised cut)."""
        self.m.AddBoolOr([self.b[v] for v in sorted(objects)])

    def solve(self, time_left: float, hint: frozenset[int]) -> tuple[str, frozenset[int] | None, float]:
        """(status name, buffer set or None, best bound on the extra moves buffering costs)."""
        cp = self._cp
        self.m.ClearHints()
        for v in self.movable:
            self.m.AddHint(self.b[v], v in hint)
        s = cp.CpSolver()
        cpsat_params(s, self.params, time_left)
        st = s.Solve(self.m)
        if st == cp.INFEASIBLE:
            return "INFEASIBLE", None, float("inf")
        if st in (cp.OPTIMAL, cp.FEASIBLE):
            chosen = frozenset(v for v in self.movable if s.Value(self.b[v]))
            if st == cp.OPTIMAL:  # the same set on every run (:mod:`.canonical`)
                cost = round(s.ObjectiveValue())
                canon = canonical_choice(self.m, self.b, self.weights, cost, time_left=time_left - s.WallTime())
                if canon is None:
                    self.not_canonical += 1
                else:
                    chosen = canon
            return s.StatusName(st), chosen, s.BestObjectiveBound()
        return s.StatusName(st), None, s.BestObjectiveBound()
