"""SIPP's kernel: the contraction to a plain DFVS and every reduction rule keep the optimum.

* The contraction: on small random MORT instances, for *every* buffer set B, the precedence
  graph's active edges are acyclic exactly when the contracted DFVS graph minus B is.
* Each rule, alone and all together: on hundreds of random digraphs, the brute-force minimum
  feedback vertex set of the reduced graph plus the forced vertices is the original minimum,
  and an optimal kernel solution plus the forced vertices is a feedback vertex set of the original.
* The whole chain is checked against the exhaustive search in tests/test_sipp_exact.py.
"""

from __future__ import annotations

import itertools
import random

import pytest
from instances import small_random

from mortplan.graphs import dependencies
from mortplan.planners.sipp.components import active_graph
from mortplan.planners.sipp.kernel import Dfvs, contracted, kernel


def acyclic(succ: dict[int, set[int]], removed: set[int] | frozenset[int]) -> bool:
    """Kahn's algorithm on the graph without ``removed`` (independent of the code under test)."""
    alive = [v for v in succ if v not in removed]
    indeg = dict.fromkeys(alive, 0)
    for u in alive:
        for w in succ[u]:
            if w in indeg:
                indeg[w] += 1
    queue = [v for v in alive if indeg[v] == 0]
    seen = 0
    while queue:
        u = queue.pop()
        seen += 1
        for w in succ[u]:
            if w in indeg:
                indeg[w] -= 1
                if indeg[w] == 0:
                    queue.append(w)
    return seen == len(alive)


def min_fvs(succ: dict[int, set[int]]) -> tuple[int, frozenset[int]]:
    nodes = sorted(succ)
    for k in range(len(nodes) + 1):
        for s in itertools.combinations(nodes, k):
            if acyclic(succ, set(s)):
                return k, frozenset(s)
    raise AssertionError("unreachable: removing every vertex leaves no cycle")


def random_digraph(seed: int) -> dict[int, set[int]]:
    rng = random.Random(seed)
    n = rng.randint(2, 9)
    p = rng.choice([0.15, 0.25, 0.4, 0.6])
    pair = rng.choice([0.0, 0.3, 0.7])  # how often an edge comes with its reverse
    succ = {v: set() for v in range(n)}
    for u in range(n):
        for v in range(n):
            if u != v and rng.random() < p:
                succ[u].add(v)
                if rng.random() < pair:
                    succ[v].add(u)
        if rng.random() < 0.05:
            succ[u].add(u)
    return succ


def _copy(succ):
    return Dfvs.from_edges(list(succ), [(u, v) for u, ws in succ.items() for v in ws])


RULES = {
    "local": lambda d: d.local_rules(),
    "pie": lambda d: d.pie(),
    "dome": lambda d: d.dome(),
    "all": lambda d: d.reduce(),
    "all-no-dome": lambda d: d.reduce(dome=False),
}


@pytest.mark.parametrize("rule", list(RULES))
def test_each_rule_keeps_the_optimum(rule):
    fired = 0
    for seed in range(400):
        g = random_digraph(seed)
        best, _ = min_fvs(g)
        d = _copy(g)
        RULES[rule](d)
        fired += bool(d.fired and any(d.fired.values()))
        k, sol = min_fvs(d.succ)
        assert k + len(d.forced) == best, (seed, rule, d.fired)
        assert acyclic(g, sol | d.forced), (seed, rule)
    assert fired >= 50, f"rule {rule} fired on only {fired} graphs: the test proves little"


def test_the_contraction_is_exact_for_every_buffer_set():
    checked = 0
    for seed in range(120):
        deps = dependencies(small_random(seed))
        g = deps.precedence_graph()
        d = contracted(deps, g)
        forced = deps.buffer_forced
        movable = sorted(g.nodes)
        for k in range(len(movable) + 1):
            for b in itertools.combinations(movable, k):
                bs = frozenset(b)
                h = active_graph(g, bs)
                model_ok = forced <= bs and acyclic({v: set(h.successors(v)) for v in h}, set())
                kernel_ok = forced <= bs and acyclic(d.succ, bs)
                assert model_ok == kernel_ok, (seed, sorted(bs))
                checked += 1
    assert checked > 5000


def test_kernel_components_are_independent_and_cycle_free_after_solving():
    """The kernel's components plus its forced set, solved by brute force, give a feasible buffer set."""
    for seed in range(0, 320, 3):
        deps = dependencies(small_random(seed))
        red = kernel(deps)
        chosen = set(red.forced)
        for comp in red.components:
            succ = {v: set() for v in comp.nodes}
            for u, v in comp.direct_edges:
                succ[u].add(v)
            chosen |= min_fvs(succ)[1]
        h = active_graph(red.graph, frozenset(chosen))
        assert acyclic({v: set(h.successors(v)) for v in h}, set()), seed
