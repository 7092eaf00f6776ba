"""The short cycles that seed the ``cycles`` formulation: 2-cycles, chordless 3- and 4-cycles,
and the cliques of 2-cycles.

A kernel is dense (3D pyramid, n = 285: 162 vertices, 5877 edges) and its optimum is held in
place almost entirely by short cycles: the hitting set over the 2-cycles alone is 69 on a
kernel whose optimum is 82, with the chordless triangles it is 80, with the chordless
4-cycles too it is 82 and the first round is already optimal. A cycle with a chord holds a
cycle on a subset of its vertices (follow the chord), which every hitting set hits first, so
only chordless cycles are worth a row; a cycle that contains a 2-cycle pair is hit by that
pair's row. A clique K of 2-cycles leaves at most one of its vertices unbuffered
(``Σ_K b >= |K| - 1``): a cardinality row that is much stronger in the LP than its 2-cycles.

Every row is a valid constraint whatever it was enumerated from (each is a cycle of the
graph, or a set that holds a 2-cycle in every pair); exactness comes from the lazy loop in
:mod:`.lazy`, which adds every cycle a solution leaves and stops only when none is left.
Enumeration is bounded by ``limit`` rows of each length, smallest vertices first.

A 2-cycle 0 <-> 1 and a chordless triangle 1 -> 2 -> 3 -> 1; the 4-cycle 0 -> 2 -> 3 -> 1 -> 0
has the chord 0 -> 1, so it is not listed:

>>> succ = {0: {1, 2}, 1: {0, 2}, 2: {3}, 3: {1}}
>>> two_cycles(succ), chordless_triangles(succ), chordless_quads(succ)
([(0, 1)], [(1, 2, 3)], [])
>>> two_cycle_cliques([(0, 1), (1, 2), (0, 2), (2, 3)])  # any two of 0, 1, 2 form a 2-cycle
[(0, 1, 2)]
"""

from __future__ import annotations

import networkx as nx

Adj = dict[int, set[int]]

#: rows of each length enumerated at most (3D n = 1015: 161 164 chordless 4-cycles, 8 s)
LIMIT = 200_000


def two_cycles(succ: Adj) -> list[tuple[int, int]]:
    """Every pair ``u < v`` with edges both ways."""
    return [(u, v) for u in sorted(succ) for v in sorted(succ[u]) if u < v and u in succ[v]]


def chordless_triangles(succ: Adj, limit: int = LIMIT) -> list[tuple[int, int, int]]:
    """Directed triangles ``a -> b -> c -> a`` (``a`` smallest) with no reverse edge among them."""
    out = []
    for a in sorted(succ):
        for b in sorted(succ[a]):
            if b <= a or a in succ[b]:
                continue
            for c in sorted(succ[b]):
                if c > a and b not in succ[c] and a in succ[c] and c not in succ[a]:
                    out.append((a, b, c))
                    if len(out) >= limit:
                        return out
    return out


def chordless_quads(succ: Adj, limit: int = LIMIT) -> list[tuple[int, int, int, int]]:
    """Directed 4-cycles ``a -> b -> c -> d -> a`` (``a`` smallest) with no other edge among them."""
    pred: Adj = {v: set() for v in succ}
    for u, ws in succ.items():
        for w in ws:
            pred[w].add(u)
    out = []
    for a in sorted(succ):
        near_a = succ[a] | pred[a]
        for b in sorted(succ[a]):
            if b <= a or a in succ[b]:
                continue
            near_b = succ[b] | pred[b]
            for c in sorted(succ[b]):
                if c <= a or c in near_a or b in succ[c]:
                    continue
                for d in sorted(succ[c]):
                    if d > a and d not in near_b and c not in succ[d] and a in succ[d] and d not in succ[a]:
                        out.append((a, b, c, d))
                        if len(out) >= limit:
                            return out
    return out


def two_cycle_cliques(pairs: list[tuple[int, int]]) -> list[tuple[int, ...]]:
    """The maximal cliques of three or more vertices of the graph of 2-cycles (sorted tuples)."""
    g = nx.Graph(pairs)
    return sorted(tuple(sorted(k)) for k in nx.find_cliques(g) if len(k) > 2)
