"""Reduce the buffer choice to independent components (build step of SIPP).

The exact model (docs/algorithms.md) asks for the fewest buffered objects B such that
the precedence graph's start edges plus its direct edges into objects outside B
form no cycle. Objects forced into the buffer lose their direct in-edges at once;
after that, only strongly connected components can hold cycles, and each is an
independent subproblem. Everything outside them goes straight to its goal.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from ...graphs import Dependencies


@dataclass(frozen=True)
class Component:
    """One strongly connected piece of the precedence graph (nodes are object indices)."""

    nodes: tuple[int, ...]
    start_edges: tuple[tuple[int, int], ...]
    direct_edges: tuple[tuple[int, int], ...]
    #: nodes that must be buffered (only when the graph is not reduced first)
    forced: frozenset[int] = frozenset()


@dataclass
class ComponentSolution:
    """What a formulation returns for one component: the buffered set, whether it is proven,
    the best bound, the solver's status name and the model's size."""

    buffered: frozenset[int]
    optimal: bool
    bound: float
    status: str
    variables: int = 0
    constraints: int = 0
    iterations: int = 1
    stats: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Reduction:
    graph: nx.DiGraph
    forced: frozenset[int]
    components: tuple[Component, ...]


def reduce(deps: Dependencies) -> Reduction:
    g = deps.precedence_graph()
    forced = deps.buffer_forced
    active = g.copy()
    for v in forced:
        for u in list(active.predecessors(v)):
            if active.edges[u, v]["kind"] == "direct":
                active.remove_edge(u, v)
    comps = []
    for scc in nx.strongly_connected_components(active):
        if len(scc) < 2:
            continue
        nodes = tuple(sorted(scc))
        sub = active.subgraph(nodes)
        start = tuple(sorted((u, v) for u, v, k in sub.edges(data="kind") if k == "start"))
        direct = tuple(sorted((u, v) for u, v, k in sub.edges(data="kind") if k == "direct"))
        comps.append(Component(nodes, start, direct))
    comps.sort(key=lambda c: c.nodes)
    return Reduction(g, forced, tuple(comps))


def whole(deps: Dependencies) -> Reduction:
    """No reduction: one component of every movable object (the paper's plain model, for comparison)."""
    g = deps.precedence_graph()
    start = tuple(sorted((u, v) for u, v, k in g.edges(data="kind") if k == "start"))
    direct = tuple(sorted((u, v) for u, v, k in g.edges(data="kind") if k == "direct"))
    comp = Component(tuple(sorted(g.nodes)), start, direct, deps.buffer_forced)
    return Reduction(g, frozenset(), (comp,) if comp.nodes else ())


def active_graph(g: nx.DiGraph, buffered: set[int] | frozenset[int]) -> nx.DiGraph:
    """Start edges plus direct edges into objects that go straight to their goal."""
    h = nx.DiGraph()
    h.add_nodes_from(g.nodes)
    h.add_edges_from((u, v) for u, v, k in g.edges(data="kind") if k == "start" or v not in buffered)
    return h
