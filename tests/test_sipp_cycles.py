"""The ``cycles`` formulation's seed rows and lazy loop, against brute force on random digraphs.

The seed (mortplan/planners/sipp/short_cycles.py) must enumerate exactly the chordless
cycles of length 2 to 4 and the maximal cliques of 2-cycles, here checked against
networkx's simple cycles and a brute-force clique search. The lazy loop, seeded or not,
on CP-SAT and SCIP, must return a minimum feedback vertex set (tests/test_sipp_kernel.py's
brute force) also on graphs whose cycles are longer than the seed's, where it needs more
than one round.
"""

from __future__ import annotations

import itertools
import random

import networkx as nx
import pytest
from test_sipp_kernel import acyclic, min_fvs, random_digraph

from mortplan.planners.sipp.components import Component
from mortplan.planners.sipp import lazy
from mortplan.planners.sipp.lazy import solve_lazy
from mortplan.planners.sipp.short_cycles import chordless_quads, chordless_triangles, two_cycle_cliques, two_cycles


def _canonical(cyc: list[int]) -> tuple[int, ...]:
    k = cyc.index(min(cyc))
    return tuple(cyc[k:] + cyc[:k])


def _chordless_cycles(succ: dict[int, set[int]], length: int) -> set[tuple[int, ...]]:
    """Brute force: simple cycles of ``length`` whose vertices carry no other edge."""
    g = nx.DiGraph([(u, v) for u, ws in succ.items() for v in ws if u != v])
    out = set()
    for cyc in nx.simple_cycles(g, length_bound=length):
        if len(cyc) == length and g.subgraph(cyc).number_of_edges() == length:
            out.add(_canonical(cyc))
    return out


def test_seed_enumerates_exactly_the_chordless_short_cycles():
    found = {3: 0, 4: 0}
    for seed, succ in enumerate([random_digraph(s) for s in range(300)] + [long_cycles(s) for s in range(100)]):
        assert set(two_cycles(succ)) == {(u, v) for u, v in itertools.combinations(sorted(succ), 2)
                                         if v in succ[u] and u in succ[v]}
        tri, quad = set(chordless_triangles(succ)), set(chordless_quads(succ))
        assert len(tri) == len(chordless_triangles(succ)) and len(quad) == len(chordless_quads(succ))
        assert tri == _chordless_cycles(succ, 3), seed
        assert quad == _chordless_cycles(succ, 4), seed
        found[3] += len(tri)
        found[4] += len(quad)
    assert found[3] > 50 and found[4] > 50, found  # the graphs have such cycles: the test can fail


def test_cliques_of_two_cycles():
    seen = 0
    for seed in range(200):
        succ = random_digraph(seed)
        pairs = set(two_cycles(succ))
        both = lambda a, b: (min(a, b), max(a, b)) in pairs  # noqa: E731
        cliques = [set(k) for r in range(3, len(succ) + 1) for k in itertools.combinations(sorted(succ), r)
                   if all(both(a, b) for a, b in itertools.combinations(k, 2))]
        maximal = {tuple(sorted(k)) for k in cliques if not any(k < other for other in cliques)}
        assert set(two_cycle_cliques(sorted(pairs))) == maximal, seed
        seen += len(maximal)
    assert seen > 20


def long_cycles(seed: int) -> dict[int, set[int]]:
    """A few rings of length 4 to 8 sharing vertices, plus random chords: cycles the seed misses."""
    rng = random.Random(seed)
    n = rng.randint(8, 12)
    succ: dict[int, set[int]] = {v: set() for v in range(n)}
    for _ in range(rng.randint(2, 4)):
        ring = rng.sample(range(n), rng.randint(4, min(8, n)))
        for u, v in zip(ring, ring[1:] + ring[:1]):
            succ[u].add(v)
    for _ in range(rng.randint(0, n // 2)):
        u, v = rng.sample(range(n), 2)
        succ[u].add(v)
    return succ


def _component(succ) -> Component:
    return Component(tuple(sorted(succ)), (), tuple(sorted((u, v) for u, ws in succ.items() for v in ws)))


@pytest.mark.parametrize(
    "solver,seeded,search,separation",
    [
        ("cp-sat", True, "portfolio", 0),
        ("cp-sat", False, "portfolio", 0),
        ("mip", True, "portfolio", 0),
        ("mip", False, "portfolio", 0),
        ("cp-sat", True, "core", 0),
        ("cp-sat", False, "core", 0),
        ("cp-sat", False, "core", 3),
    ],
)
def test_lazy_loop_finds_a_minimum_fvs(monkeypatch, solver, seeded, search, separation):
    monkeypatch.setattr(lazy, "SEPARATION_ROUNDS", separation)
    rounds = 0
    graphs = [random_digraph(s) for s in range(100)] + [long_cycles(s) for s in range(100)]
    for k, succ in enumerate(graphs):
        best, _ = min_fvs(succ)
        comp = _component(succ)
        everything = set(comp.nodes)  # a feasible hint: buffer every vertex
        sol = solve_lazy(comp, solver, 1, 0, 30.0, everything, None, seeded, search)
        assert sol.optimal, (k, solver, seeded)
        assert len(sol.buffered) == best, (k, solver, seeded, len(sol.buffered), best)
        assert acyclic(succ, sol.buffered), (k, solver, seeded)
        rounds += sol.iterations > 1
    assert rounds >= 5, "no graph needed a second round: the lazy part is untested"


def test_core_search_reports_valid_bounds_while_it_searches():
    """The bounds the core search reports mid-round (CP-SAT's bound callback) never pass the
    true minimum, and the last one meets it."""
    for seed in range(40):
        succ = long_cycles(seed)
        best, _ = min_fvs(succ)
        heard: list[tuple[int, float]] = []
        sol = solve_lazy(_component(succ), "cp-sat", 2, 0, 30.0, set(succ), lambda i, b: heard.append((i, b)))
        assert sol.optimal and len(sol.buffered) == best
        assert all(b <= best + 1e-6 and i >= best for i, b in heard), (seed, heard, best)
        assert heard[-1] == (best, best) or heard[-1][1] >= best - 1e-6
