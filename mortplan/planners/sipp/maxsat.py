"""The ``cycles`` formulation's ``search="maxsat"``: the lazy cycle hitting set as incremental MaxSAT.

DAGer's loop (Kiesel and Schidler, PACE 2022): one soft clause ``¬b_v`` per vertex, one hard
clause per known cycle (the heads of its direct edges), solved by RC2 (PySAT's core-guided
OLL MaxSAT solver). When the optimum of the known rows leaves cycles, they are added as hard
clauses to the *same* solver and it goes on: RC2 keeps its cores, totalizers and cost, so the
bound carries over instead of being re-proved from zero as a restarted CP-SAT search must.

Why it is exact: every row is a cycle of the component, so the MaxSAT optimum of the rows
known at any time is a lower bound on the minimum feedback set, and so is RC2's cost while it
works (each core it processes raises the cost by one and every solution must pay for it). A
solution that leaves no cycle is feasible, so it is optimal. The clique rows of
:mod:`.short_cycles` are left out: in CNF they are implied by their 2-cycles' clauses, and
RC2's ``adapt`` finds those at-most-one groups itself.

RC2 finds no solution until it has proved one optimal, so while it starts (in a worker
thread: its SAT calls and CP-SAT both release the GIL) the calling thread runs short CP-SAT
portfolio rounds over the same rows (:class:`.lazy.HittingSet`, as ``search="core"``'s
separation rounds, for a twentieth of the time limit or :data:`SEPARATION_S`): their solutions, repaired into feasible
sets (:func:`.lazy.repair`), are the incumbent, and the cycles they leave become rows (RC2
takes them at its next round). Then RC2 has the machine to itself. The component is proven
when the incumbent meets RC2's cost (or CP-SAT's bound). At the deadline RC2 is interrupted,
also inside its heuristics (``_StoppableRC2``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from .components import Component, ComponentSolution
from .lazy import POOL, Graph, HittingSet, cycles_of, first_rows, repair

#: the SAT solvers RC2 may run on (PySAT names), glucose 4 first: they must take an interrupt
#: (PySAT's CaDiCaL does not, so no time limit would hold)
SAT_SOLVERS = ("g4", "g3")
#: RC2's options: at-most-one detection, core minimisation, trimming; no core exhaustion (3D
#: n = 506 seed 1 in-process: 27-57 s without, by the load, 55 s with, alone on the lock);
#: without ``adapt`` the bound climbs far slower (docs/results/sipp-scale/maxsat-loaded.txt)
RC2_OPTIONS = dict(adapt=True, minz=True, trim=5)
#: the incumbent search: CP-SAT rounds of at most this many seconds, for this share of the time
ROUND_S, SEPARATION_SHARE = 5.0, 1 / 20
#: ... but for at least this long (or a quarter of a shorter limit); :func:`solve_maxsat` runs
#: no rounds at all without a limit (RC2 alone; ``separation_time`` is this then): beside RC2 for the whole run, CP-SAT starves it (3D n = 506 seed 2, no
#: limit: 93 s against 17 s with a 100 s limit, both loaded), while with a 15 s limit a
#: twentieth of it left a 9 % gap (966 moves against the core search's 884)
SEPARATION_S = 3.0
#: how often (s) the calling thread looks at RC2's cost when no CP-SAT round runs
POLL = 0.25


def _stoppable_rc2(formula, solver: str):
    """RC2 whose every SAT call can be interrupted, its heuristics' too (plain RC2 ran 15 s past
    a 60 s limit on 3D n = 506 seed 3, inside core exhaustion)."""
    from pysat.examples.rc2 import RC2

    class _StoppableRC2(RC2):
        def _call_oracle(self, assumptions=[], expect_interrupt=False):  # noqa: B006 (RC2's signature)
            res = self.oracle.solve_limited(assumptions=assumptions, expect_interrupt=True)
            if res is None and not expect_interrupt:
                # a heuristic's call cut short (conflict budget or the deadline): "satisfiable"
                # only ends the heuristic early (a smaller exhaustion, a larger core), it never
                # raises the cost
                return True
            return res

        def trim_core(self):
            for _ in range(self.trim):
                if self._call_oracle(assumptions=self.core) is not False:
                    return  # cut short: keep the core as it is
                new_core = self.oracle.get_core()
                if len(new_core) == len(self.core):
                    return
                self.core = new_core

    return _StoppableRC2(formula, solver=solver, **RC2_OPTIONS)


class MaxSatHittingSet:
    """min Σ b over a growing set of cycle rows, by one RC2 instance kept across rounds."""

    def __init__(self, nodes: tuple[int, ...], sat_solver: str = "g4") -> None:
        self.nodes = nodes
        self.sat_solver = sat_solver
        self.idx = {v: i + 1 for i, v in enumerate(nodes)}
        self.cuts = 0
        self._rows: set[tuple[int, ...]] = set()
        self._pending: list[list[int]] = []
        self.rc2 = None
        self._worker: threading.Thread | None = None
        self._model: list[int] | None = None

    def add(self, heads: list[int]) -> bool:
        """A hard clause ``∨_heads b`` (held back while RC2 runs); False if it is known already."""
        key = tuple(sorted(heads))
        if key in self._rows:
            return False
        self._rows.add(key)
        self._pending.append([self.idx[v] for v in key])
        self.cuts += 1
        return True

    def at_least(self, vs: list[int], k: int) -> None:
        """Ignored: the rows it could stand for are clique rows, implied in CNF (module doc)."""

    @property
    def cost(self) -> int:
        """RC2's cost so far: a lower bound on the hitting-set optimum of the rows it holds."""
        return self.rc2.cost if self.rc2 is not None else 0

    def start(self) -> None:
        """Start RC2 on the rows known (in a worker thread); :meth:`running`, :meth:`result`."""
        from pysat.formula import WCNF

        if self.rc2 is None:
            w = WCNF()
            for clause in self._pending:
                w.append(clause)
            for v in self.nodes:
                w.append([-self.idx[v]], weight=1)
            self.rc2 = _stoppable_rc2(w, self.sat_solver)
        else:
            for clause in self._pending:
                self.rc2.add_clause(clause)
        self._pending = []
        self._model = None
        rc2 = self.rc2

        def run() -> None:
            self._model = rc2.compute(expect_interrupt=True)

        self._worker = threading.Thread(target=run, daemon=True)
        self._worker.start()

    def running(self, wait: float = 0.0) -> bool:
        worker = self._worker
        if worker is None:
            return False
        worker.join(wait)
        return worker.is_alive()

    def interrupt(self) -> None:
        """Stop RC2 and wait for it (its cost stays a valid bound)."""
        if self.running():
            self.rc2.interrupt()
            self._worker.join()

    def result(self) -> set[int] | None:
        """The optimum of the rows RC2 held when it started (None if it was interrupted)."""
        if self._model is None:
            return None
        pos = {lit for lit in self._model if lit > 0}
        return {v for v in self.nodes if self.idx[v] in pos}

    def close(self) -> None:
        self.interrupt()
        if self.rc2 is not None:
            self.rc2.delete()
            self.rc2 = None


def separation_time(time_left: float) -> float:
    """How long CP-SAT rounds look for incumbents beside RC2, for a component given ``time_left``."""
    if time_left == float("inf"):
        return SEPARATION_S
    return max(1.0, time_left * SEPARATION_SHARE, min(SEPARATION_S, time_left / 4))


def solve_maxsat(
    comp: Component,
    time_left: float,
    hint: set[int],
    report: Callable[[int, float], None] | None = None,
    seed_cycles: bool = True,
    sat_solver: str = "g4",
    threads: int | None = None,
    seed: int = 0,
    separate: bool = True,
) -> ComponentSolution:
    """Lazy cycle hitting set on one component by incremental MaxSAT, with CP-SAT incumbents
    at first (``threads`` workers; module doc). ``separate=False``: RC2 alone (for the tests)."""
    # without a time limit no incumbent is needed before the proof, and RC2 alone is both
    # faster (3D pyramid n = 285: 0.4 s against 1.4 s beside the rounds) and deterministic
    # (the rounds' rows come from a parallel search): the same plan on every run
    separate = separate and time_left != float("inf")
    deadline = time.perf_counter() + time_left
    g = Graph.of(comp)
    hs = MaxSatHittingSet(comp.nodes, sat_solver)
    forced = first_rows(hs, g, comp, seed_cycles)
    helper = HittingSet(comp.nodes, "cp-sat", threads, seed)
    first_rows(helper, g, comp, seed_cycles)
    separate_until = time.perf_counter() + (separation_time(time_left) if separate else 0.0)
    best = repair(g, set(hint) & set(comp.nodes) | forced)
    lower = 0.0
    rounds = 0
    if report:
        report(len(best), 0)

    def note(cycles: list[list[tuple[int, int]]]) -> None:
        for cyc in cycles:
            heads = g.heads(cyc)
            hs.add(heads)
            helper.add(heads)

    def better(cand: set[int]) -> bool:
        """Take ``cand`` (or its repair) as the incumbent if smaller; note the cycles it leaves."""
        nonlocal best
        left_over = cycles_of(g, cand)
        note(left_over)
        found = cand if not left_over else repair(g, cand)
        if len(found) < len(best):
            best = set(found)
            return True
        return False

    note(cycles_of(g, forced))
    try:
        while len(best) > max(lower, hs.cost) and time.perf_counter() < deadline:
            rounds += 1
            hs.start()
            while hs.running():
                left = deadline - time.perf_counter()
                if left <= 0:
                    hs.interrupt()
                    break
                slot = min(left, separate_until - time.perf_counter(), ROUND_S)
                if slot <= 0.05 or len(best) <= max(lower, hs.cost):
                    hs.running(min(POLL, left))
                else:
                    watch = threading.Thread(target=lambda t=slot: hs.running(t) or helper.stop(), daemon=True)
                    watch.start()  # ends the CP-SAT round as soon as RC2 is done
                    sol, bound, _, pool = helper.solve(slot, best)
                    lower = max(lower, bound)
                    for cand in [*pool[-POOL:], *([sol] if sol else [])]:
                        better(cand)
                if len(best) <= max(lower, hs.cost):
                    hs.interrupt()
                if report:
                    report(len(best), max(lower, hs.cost))
            sol = hs.result()
            if sol is not None:
                better(sol)
            if report:
                report(len(best), max(lower, hs.cost))
        lower = max(lower, hs.cost)
    finally:
        helper.stop()
        hs.close()
    optimal = len(best) <= lower + 1e-6
    status = "OPTIMAL" if optimal else ("TIMEOUT" if time.perf_counter() >= deadline else "FEASIBLE")
    stats = {"rounds": rounds, "cuts": hs.cuts, "search": "maxsat"}
    return ComponentSolution(frozenset(best), optimal, float(lower), status, len(comp.nodes), hs.cuts, rounds, stats)
