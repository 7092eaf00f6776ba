"""Kernelize SIPP's buffer choice: turn it into a plain feedback-vertex-set problem and reduce it.

MORT's variant (docs/algorithms.md, "Reductions"): buffering v switches off only v's
*direct* in-edges, start edges stay hard. Contracting the hard start paths gives a
plain directed feedback vertex set (DFVS) instance on the objects that could go
straight home: ``a -> b`` when some direct prerequisite of b lies on or under a at
start. A buffer set is feasible exactly when it is a DFVS of this graph. The classic
DFVS reductions then apply unchanged (Levy and Low; Lin and Jou's PIE, CORE, DOME):

* LOOP: a self-loop forces its vertex into the buffer;
* IN0/OUT0: a vertex with no in- or no out-edges is on no cycle and goes straight home;
* IN1/OUT1: a vertex with one in- (out-) neighbour u is bypassed; u can stand for it;
* PIE: an edge that is not one of a 2-cycle and joins two strongly connected
  components of the graph without 2-cycles is on no cycle that a 2-cycle does not hit;
* CORE: a vertex whose neighbours are all 2-cycle neighbours forming a 2-cycle clique:
  its neighbours are buffered, it is not;
* DOME: an edge (u, v) with every non-2-cycle predecessor of u also one of v (or every
  non-2-cycle successor of v also one of u) is dropped, one at a time.

Each rule keeps the optimum and maps an optimal solution of the kernel to one of the
original (proofs in docs/algorithms.md; tests/test_sipp_kernel.py checks every rule
against brute force and the whole chain against the exhaustive search). The kernel's
strongly connected components are independent :class:`Component` s in which every edge
is "direct", so every formulation of :mod:`.solve` runs on them unchanged.

The swap of :mod:`mortplan.graphs` needs no solver: both cubes must visit the buffer
(``b`` is forced; ``a`` then sits on a self-loop of the contracted graph, LOOP):

>>> from mortplan.graphs import dependencies
>>> from mortplan.model.geometry import Pose, Shape
>>> from mortplan.model.instance import Instance, MortObject
>>> cube, low, high = Shape.make_box(1, 1, 1), Pose(0, 0, 0.5), Pose(0, 0, 1.5)
>>> red = kernel(dependencies(Instance("swap", (MortObject("a", cube, high, low), MortObject("b", cube, low, high)))))
>>> sorted(red.forced), red.components, dict(red.fired)["loop"]
([0, 1], (), 1)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from ...graphs import Dependencies
from .components import Component, Reduction

Adj = dict[int, set[int]]


@dataclass
class Dfvs:
    """A mutable DFVS instance: successor and predecessor sets, and what the rules decided."""

    succ: Adj
    pred: Adj
    forced: set[int] = field(default_factory=set)
    #: how often each rule fired (for the stats)
    fired: dict[str, int] = field(default_factory=dict)

    @classmethod
    def from_edges(cls, nodes, edges) -> Dfvs:
        succ: Adj = {v: set() for v in nodes}
        pred: Adj = {v: set() for v in nodes}
        for u, v in edges:
            succ[u].add(v)
            pred[v].add(u)
        return cls(succ, pred)

    def _count(self, rule: str, k: int = 1) -> None:
        self.fired[rule] = self.fired.get(rule, 0) + k

    def remove(self, v: int) -> None:
        for w in self.succ.pop(v):
            if w != v:
                self.pred[w].discard(v)
        for u in self.pred.pop(v):
            if u != v:
                self.succ[u].discard(v)

    def remove_edge(self, u: int, v: int) -> None:
        self.succ[u].discard(v)
        self.pred[v].discard(u)

    def bidirected(self, u: int, v: int) -> bool:
        return v in self.succ[u] and u in self.succ[v]

    def edges(self) -> list[tuple[int, int]]:
        return [(u, v) for u, ws in self.succ.items() for v in ws]

    # --- the local rules: LOOP, IN0/OUT0, IN1/OUT1, CORE -------------------------------

    def _local(self, v: int) -> set[int] | None:
        """Apply the first local rule that fits v; return the vertices to look at again, or None."""
        succ, pred = self.succ, self.pred
        if v in succ[v]:
            near = (succ[v] | pred[v]) - {v}
            self.forced.add(v)
            self.remove(v)
            self._count("loop")
            return near
        if not succ[v] or not pred[v]:
            near = succ[v] | pred[v]
            self.remove(v)
            self._count("in0/out0")
            return near
        if len(pred[v]) == 1 or len(succ[v]) == 1:
            ins, outs = set(pred[v]), set(succ[v])
            self.remove(v)
            for u in ins:
                for w in outs:
                    succ[u].add(w)
                    pred[w].add(u)
            self._count("in1/out1")
            return ins | outs
        if succ[v] == pred[v] and self._is_clique(succ[v]):
            near = set(succ[v])
            around = set()
            for u in near:
                around |= succ[u] | pred[u]
                self.forced.add(u)
            for u in near:
                self.remove(u)
            self.remove(v)
            self._count("core", len(near))
            return around - near - {v}
        return None

    def _is_clique(self, vs: set[int]) -> bool:
        return all(vs - {u} <= self.succ[u] for u in vs)

    def local_rules(self, todo: set[int] | None = None) -> bool:
        """Apply LOOP, IN0/OUT0, IN1/OUT1 and CORE until none fits; True if anything changed."""
        todo = set(self.succ) if todo is None else todo
        changed = False
        while todo:
            v = todo.pop()
            if v not in self.succ:
                continue
            near = self._local(v)
            if near is not None:
                changed = True
                todo |= {u for u in near if u in self.succ}
        return changed

    # --- the global rules: PIE and DOME ------------------------------------------------

    def pie(self) -> set[int]:
        """Drop every acyclic edge (PIE); return the endpoints of the dropped edges."""
        g = nx.DiGraph()
        g.add_nodes_from(self.succ)
        g.add_edges_from((u, v) for u, v in self.edges() if not self.bidirected(u, v))
        scc_of = {}
        for k, scc in enumerate(nx.strongly_connected_components(g)):
            for v in scc:
                scc_of[v] = k
        drop = [(u, v) for u, v in g.edges if scc_of[u] != scc_of[v]]
        for u, v in drop:
            self.remove_edge(u, v)
        self._count("pie", len(drop))
        return {x for e in drop for x in e}

    def dome(self) -> set[int]:
        """Drop dominated edges one at a time (DOME); return the endpoints of the dropped edges."""
        # predecessors and successors over edges that are not one of a 2-cycle; dropping such an
        # edge changes no other edge's 2-cycle status, so these sets stay exact as edges go
        npred = {v: self.pred[v] - self.succ[v] for v in self.succ}
        nsucc = {v: self.succ[v] - self.pred[v] for v in self.succ}
        touched: set[int] = set()
        for u, v in self.edges():
            if v not in nsucc[u]:
                continue
            if npred[u] <= npred[v] or nsucc[v] <= nsucc[u]:
                self.remove_edge(u, v)
                nsucc[u].discard(v)
                npred[v].discard(u)
                touched |= {u, v}
                self._count("dome")
        return touched

    def reduce(self, dome: bool = True) -> None:
        """Apply every rule until none fits."""
        todo: set[int] | None = None
        while True:
            self.local_rules(todo)
            touched = self.pie()
            if dome:
                touched |= self.dome()
            if not touched:
                return
            todo = {v for v in touched if v in self.succ}

    def components(self) -> list[tuple[int, ...]]:
        """The strongly connected components with a cycle (sorted node tuples, sorted)."""
        g = nx.DiGraph()
        g.add_nodes_from(self.succ)
        g.add_edges_from(self.edges())
        return sorted(tuple(sorted(c)) for c in nx.strongly_connected_components(g) if len(c) > 1)


def contracted(deps: Dependencies, g: nx.DiGraph) -> Dfvs:
    """The DFVS instance of MORT's buffer choice, with ``buffer_forced`` already decided.

    Nodes are the movable objects that are not forced and have direct prerequisites;
    ``a -> b`` when a direct prerequisite of b is a itself or lies under a at start
    (reachable from a along start edges). ``g`` is ``deps.precedence_graph()``.
    """
    forced = deps.buffer_forced
    # anc[u]: bitmask of u and every movable object that lies over u at start, transitively
    anc: dict[int, int] = {}
    for u in deps.start_top_down:
        if u in g:
            mask = 1 << u
            for a, _, k in g.in_edges(u, data="kind"):
                if k == "start":
                    mask |= anc[a]
            anc[u] = mask
    into: dict[int, int] = {}
    for u, v, k in g.edges(data="kind"):
        if k == "direct" and v not in forced:
            into[v] = into.get(v, 0) | anc[u]
    nodes = sorted(into)
    edges = []
    for b in nodes:
        mask = into[b]
        edges.extend((a, b) for a in nodes if mask >> a & 1)
    d = Dfvs.from_edges(nodes, edges)
    d.forced |= set(forced)
    return d


@dataclass(frozen=True)
class KernelReduction(Reduction):
    """A :class:`Reduction` whose components are DFVS kernels (every edge direct)."""

    fired: tuple[tuple[str, int], ...] = ()
    contracted_nodes: int = 0
    contracted_edges: int = 0


def kernel(deps: Dependencies, dome: bool = True) -> KernelReduction:
    """Contract, reduce, split: what the solver still has to decide, per independent component."""
    g = deps.precedence_graph()
    d = contracted(deps, g)
    size = (len(d.succ), sum(len(s) for s in d.succ.values()))
    d.reduce(dome=dome)
    comps = []
    for nodes in d.components():
        keep = set(nodes)
        edges = tuple(sorted((u, v) for u in nodes for v in d.succ[u] if v in keep))
        comps.append(Component(nodes, (), edges))
    return KernelReduction(
        g, frozenset(d.forced), tuple(comps), tuple(sorted(d.fired.items())), *size
    )
