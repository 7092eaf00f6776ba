"""The ``cycles`` formulation: a hitting set over lazily found cycles (Baharev et al.; DAGer).

min Σ b such that every known cycle of the component has a buffered head of one of its
direct edges. Solve, look for cycles among the edges the solution leaves active, add
them, repeat: the hitting-set optimum is a lower bound at every round, and a round
whose solution leaves no cycle is optimal. Every round also repairs its solution into
a feasible buffer set (buffer a vertex of each remaining cycle, then drop what is not
needed), an upper bound; when it meets the lower bound the component is proven
before the hitting set catches up. The hitting set is solved by SCIP (``solver="mip"``)
or CP-SAT; the cycles found while repairing are the next round's cuts.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx

from ...model.settings import CORE_SEARCH_THREADS, DEFAULT_THREADS
from .components import Component, ComponentSolution
from .short_cycles import chordless_quads, chordless_triangles, two_cycle_cliques, two_cycles

Adj = dict[int, set[int]]


@dataclass(frozen=True)
class Graph:
    """A component's precedence edges, indexed both ways. An edge (u, v) is switched off by
    buffering v if it is direct; start edges stay."""

    succ: Adj
    direct: frozenset[tuple[int, int]]

    @classmethod
    def of(cls, comp: Component) -> Graph:
        succ: Adj = {v: set() for v in comp.nodes}
        for u, v in comp.start_edges + comp.direct_edges:
            succ[u].add(v)
        start = set(comp.start_edges)
        return cls(succ, frozenset(e for e in comp.direct_edges if e not in start))

    def heads(self, cycle: list[tuple[int, int]]) -> list[int]:
        """A cycle's row: the heads of its direct edges (buffering one of them breaks it)."""
        heads = sorted({v for u, v in cycle if (u, v) in self.direct})
        if not heads:
            raise AssertionError("a cycle of start edges only: the start arrangement has a cycle")
        return heads

    def active(self, buffered: set[int] | frozenset[int]) -> Adj:
        return {u: {v for v in ws if v not in buffered or (u, v) not in self.direct} for u, ws in self.succ.items()}


def shortest_cycle_through(succ: Adj, v: int, alive: set[int] | None = None) -> list[int] | None:
    """The vertices of a shortest cycle through v (breadth first), or None."""
    parent = {v: v}
    frontier = [v]
    while frontier:
        nxt = []
        for x in frontier:
            for y in succ[x]:
                if alive is not None and y not in alive:
                    continue
                if y == v:
                    path = [x]
                    while path[-1] != v:
                        path.append(parent[path[-1]])
                    return path[::-1]
                if y not in parent:
                    parent[y] = x
                    nxt.append(y)
        frontier = nxt
    return None


def _sccs(succ: Adj, alive: set[int]) -> list[set[int]]:
    """Strongly connected components with a cycle of the subgraph on ``alive`` (networkx)."""
    h = nx.DiGraph()
    h.add_nodes_from(alive)
    h.add_edges_from((u, w) for u in alive for w in succ[u] if w in alive)
    return [c for c in nx.strongly_connected_components(h) if len(c) > 1 or h.has_edge(*(2 * tuple(c)))]


def cycles_of(g: Graph, buffered: set[int] | frozenset[int], per_vertex: int = 1) -> list[list[tuple[int, int]]]:
    """Short cycles among the edges ``buffered`` leaves active: a shortest cycle through each
    vertex of every strongly connected piece, skipping vertices already on ``per_vertex``
    of the cycles found (as edge lists, without repeats)."""
    act = g.active(buffered)
    out: list[list[tuple[int, int]]] = []
    seen: set[frozenset[tuple[int, int]]] = set()
    for piece in _sccs(act, set(act)):
        on = dict.fromkeys(piece, 0)
        for v in sorted(piece):
            if on[v] >= per_vertex:
                continue
            cyc = shortest_cycle_through(act, v, piece)
            edges = list(zip(cyc, cyc[1:] + cyc[:1]))
            key = frozenset(edges)
            if key in seen:
                on[v] += 1
                continue
            seen.add(key)
            out.append(edges)
            for w in cyc:
                on[w] += 1
    return out


def repair(g: Graph, buffered: set[int] | frozenset[int]) -> set[int]:
    """A feasible buffer set containing ``buffered``: while a strongly connected piece is left,
    buffer the vertex of largest in x out degree among the heads of direct edges of a shortest
    cycle through the piece's busiest vertex; then drop every added vertex that is not needed."""
    act = g.active(buffered)
    chosen = set(buffered)
    alive = set(act)
    while True:
        pieces = _sccs(act, alive)
        if not pieces:
            break
        for piece in pieces:
            indeg = dict.fromkeys(piece, 0)
            for u in piece:
                for w in act[u]:
                    if w in piece:
                        indeg[w] += 1
            score = {v: indeg[v] * sum(1 for w in act[v] if w in piece) for v in piece}
            v = max(sorted(piece), key=score.__getitem__)
            cyc = shortest_cycle_through(act, v, piece)
            edges = list(zip(cyc, cyc[1:] + cyc[:1]))
            h = max(sorted(w for u, w in edges if (u, w) in g.direct), key=score.__getitem__)
            chosen.add(h)
            for u in act:
                if (u, h) in g.direct:
                    act[u].discard(h)
    # h is needed iff letting its direct in-edges back in closes a cycle
    for h in sorted(chosen - set(buffered), reverse=True):
        back = [u for u in g.succ if (u, h) in g.direct]
        for u in back:
            act[u].add(h)
        if shortest_cycle_through(act, h) is None:
            chosen.discard(h)
        else:
            for u in back:
                act[u].discard(h)
    return chosen


def seed_rows(hs: HittingSet, g: Graph) -> None:
    """The first round's rows (:mod:`.short_cycles`): a row per 2-cycle and chordless 3- and
    4-cycle (its heads of direct edges), and ``Σ_K b >= |K| - 1`` per clique K of 2-cycles
    of direct edges."""
    seen: set[tuple[int, ...]] = set()
    for cyc in [*two_cycles(g.succ), *chordless_triangles(g.succ), *chordless_quads(g.succ)]:
        heads = tuple(sorted({w for u, w in zip(cyc, cyc[1:] + cyc[:1]) if (u, w) in g.direct}))
        if not heads:
            raise AssertionError("a cycle of start edges only: the start arrangement has a cycle")
        if heads not in seen:
            seen.add(heads)
            hs.add(list(heads))
    pairs = [(u, v) for u, v in two_cycles(g.succ) if (u, v) in g.direct and (v, u) in g.direct]
    for clique in two_cycle_cliques(pairs):
        hs.at_least(list(clique), len(clique) - 1)


def first_rows(hs, g: Graph, comp: Component, seed_cycles: bool) -> set[int]:
    """Put the first round's rows into ``hs`` (a unit row per forced vertex, then
    :func:`seed_rows`, or with ``seed_cycles`` off every 2-cycle of direct edges only);
    return the forced vertices."""
    forced = set(comp.forced)
    for v in forced:
        hs.add([v])
    if seed_cycles:
        seed_rows(hs, g)
    else:  # the previous seed: every 2-cycle of direct edges
        for u, v in sorted(g.direct):
            if u < v and (v, u) in g.direct:
                hs.add([u, v])
    return forced


#: how the hitting set is searched: ``auto`` (``maxsat`` on components of at most
#: :data:`AUTO_MAXSAT` vertices, ``core`` on larger ones), ``core`` (CP-SAT core-guided, as the
#: MaxSAT solvers of PACE 2022 do; proves the bound), ``portfolio`` (CP-SAT's default workers;
#: finds solutions fast), or ``maxsat`` (RC2 kept across rounds, :mod:`.maxsat`)
SEARCHES = ("auto", "core", "portfolio", "maxsat")
#: ``search="auto"``: RC2 proves 3D n = 506's kernels (269-275 vertices) two to five times
#: faster than the core search, but finds no good incumbent in 300 s on n = 1015's (491-545),
#: where the core search's second worker keeps improving it (docs/benchmarks.md)
AUTO_MAXSAT = 400


class HittingSet:
    """min Σ b over a growing set of cycle cuts, in SCIP or CP-SAT."""

    def __init__(self, nodes: tuple[int, ...], solver: str, threads: int | None, seed: int) -> None:
        self.solver, self.threads, self.seed = solver, threads, seed
        self.nodes = nodes
        if solver == "mip":
            from ortools.linear_solver import pywraplp

            self._lp = pywraplp
            self.s = pywraplp.Solver.CreateSolver("SCIP")
            self.b = {v: self.s.BoolVar(f"b[{v}]") for v in nodes}
            self.s.Minimize(sum(self.b.values()))
            if threads:
                self.s.SetNumThreads(threads)
        else:
            from ortools.sat.python import cp_model

            self._cp = cp_model
            self.m = cp_model.CpModel()
            self.b = {v: self.m.NewBoolVar(f"b[{v}]") for v in nodes}
            self.m.Minimize(sum(self.b.values()))
        self.cuts = 0
        self._rows: set[tuple[int, ...]] = set()
        self._running = None  # the CP-SAT solver of the round under way

    def stop(self) -> None:
        """End the CP-SAT round under way, if any (from another thread: :mod:`.maxsat`)."""
        running = self._running
        if running is not None:
            running.stop_search()

    def add(self, heads: list[int]) -> bool:
        """A row ``Σ_heads b >= 1``; False (and nothing added) if the model has it already."""
        key = tuple(sorted(heads))
        if key in self._rows:
            return False
        self._rows.add(key)
        if self.solver == "mip":
            self.s.Add(sum(self.b[v] for v in heads) >= 1)
        else:
            self.m.AddBoolOr([self.b[v] for v in heads])
        self.cuts += 1
        return True

    def at_least(self, vs: list[int], k: int) -> None:
        """At least ``k`` of ``vs`` buffered."""
        if self.solver == "mip":
            self.s.Add(sum(self.b[v] for v in vs) >= k)
        else:
            self.m.Add(sum(self.b[v] for v in vs) >= k)
        self.cuts += 1

    def solve(
        self, time_left: float, hint: set[int], search: str = "portfolio", on_bound: Callable[[float], None] | None = None
    ) -> tuple[set[int] | None, float, bool, list[set[int]]]:
        """(best solution or None, lower bound, proven optimal, every solution found on the way).

        ``on_bound`` hears every improvement of CP-SAT's bound while it searches."""
        if self.solver == "mip":
            s, lp = self.s, self._lp
            s.SetTimeLimit(int(max(time_left, 0.01) * 1000))
            s.SetHint(list(self.b.values()), [1.0 if v in hint else 0.0 for v in self.nodes])
            st = s.Solve()
            if st not in (lp.Solver.OPTIMAL, lp.Solver.FEASIBLE):
                return None, 0.0, False, []
            sol = {v for v in self.nodes if self.b[v].solution_value() > 0.5}
            return sol, s.Objective().BestBound(), st == lp.Solver.OPTIMAL, [sol]
        cp = self._cp
        self.m.ClearHints()
        for v in self.nodes:
            self.m.AddHint(self.b[v], v in hint)
        s = cp.CpSolver()
        s.parameters.max_time_in_seconds = max(time_left, 0.01)
        s.parameters.random_seed = self.seed
        if search == "core":
            workers = self.threads or CORE_SEARCH_THREADS
            s.parameters.num_workers = workers
            if workers == 1:
                s.parameters.optimize_with_core = True
            else:
                s.parameters.subsolvers.extend(["core", "default_lp", "quick_restart", "reduced_costs"][:workers])
        else:
            s.parameters.num_workers = self.threads or DEFAULT_THREADS
        if on_bound is not None:
            s.best_bound_callback = on_bound
        pool: list[set[int]] = []
        b, nodes = self.b, self.nodes

        class Pool(cp.CpSolverSolutionCallback):
            def on_solution_callback(self) -> None:
                pool.append({v for v in nodes if self.Value(b[v])})

        self._running = s
        try:
            st = s.Solve(self.m, Pool())
        finally:
            self._running = None
        if st not in (cp.OPTIMAL, cp.FEASIBLE):
            return None, s.BestObjectiveBound(), False, pool
        return {v for v in nodes if s.Value(b[v])}, s.BestObjectiveBound(), st == cp.OPTIMAL, pool


#: ``search="core"``: at most this many short portfolio rounds collect cycles before the proof
SEPARATION_ROUNDS = 4
#: ... of each round's solutions, the last (best) ones whose leftover cycles become rows
POOL = 8


def solve_lazy(
    comp: Component,
    solver: str,
    threads: int | None,
    seed: int,
    time_left: float,
    hint: set[int],
    report: Callable[[int, float], None] | None = None,
    seed_cycles: bool = True,
    search: str = "core",
) -> ComponentSolution:
    """Lazy cycle hitting set on one component; returns a :class:`~.components.ComponentSolution`.

    ``search="portfolio"`` (and SCIP): each round's hitting set gets at most ``cap`` seconds (an
    eighth of the time, at least 5 s, doubled after a round that ran out), so a time-limited run
    keeps improving both bounds. ``search="core"`` (CP-SAT): first up to
    :data:`SEPARATION_ROUNDS` short portfolio rounds (a twentieth of the time, 1 to 5 s) whose
    solutions' leftover cycles become rows, until a round adds none, so that the rows the
    optimum needs are in before the proof; then core-guided rounds with all the time left (a
    core-guided search restarted loses its bound, so it is not capped).
    """
    deadline = time.perf_counter() + time_left
    g = Graph.of(comp)
    hs = HittingSet(comp.nodes, solver, threads, seed)
    forced = first_rows(hs, g, comp, seed_cycles)
    best = repair(g, set(hint) & set(comp.nodes) | forced)
    cycles = cycles_of(g, forced)
    lower, rounds, cap = 0.0, 0, max(5.0, time_left / 8)
    core = search == "core" and solver == "cp-sat"
    separate = SEPARATION_ROUNDS if core else 0
    if report:
        report(len(best), lower)

    def on_bound(bound: float) -> None:  # every row is a valid cut: the round's bound is one
        report(len(best), bound)

    while True:
        added = 0
        for cyc in cycles:
            added += hs.add(g.heads(cyc))
        if rounds and not added:
            separate = 0
        left = deadline - time.perf_counter()
        if len(best) <= lower + 1e-6 or left <= 0:
            break
        rounds += 1
        # a round may stop short of the hitting-set optimum: its bound still counts, and its
        # solution still shows which cycles are missing; the next round gets more time
        t_round = time.perf_counter()
        if separate:
            separate -= 1
            budget, mode = min(left, max(1.0, min(5.0, time_left / 20))), "portfolio"
        else:
            budget, mode = (left, "core") if core else (min(left, cap), "portfolio")
        sol, bound, proven, pool = hs.solve(budget, best, mode, on_bound if report else None)
        lower = max(lower, bound)
        cap = cap if proven else 2 * cap
        if sol is None:
            if time.perf_counter() - t_round < 0.9 * min(left, budget / 2):
                break  # the solver gave up before its time (SCIP out of memory): keep the incumbent
            cycles = []
            continue
        cycles = []
        for cand in [*pool[-POOL:], sol]:
            left_over = cycles_of(g, cand)
            cycles += left_over
            if not left_over and len(cand) < len(best):
                best = set(cand)
        repaired = repair(g, sol)
        if len(repaired) < len(best):
            best = repaired
        if report:
            report(len(best), lower)
    if report:
        report(len(best), lower)
    optimal = len(best) <= lower + 1e-6
    status = "OPTIMAL" if optimal else ("TIMEOUT" if time.perf_counter() >= deadline else "FEASIBLE")
    stats = {"rounds": rounds, "cuts": hs.cuts, "search": "core" if core else "portfolio"}
    return ComponentSolution(frozenset(best), optimal, lower, status, len(comp.nodes), hs.cuts, rounds, stats)
