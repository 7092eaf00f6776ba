"""Decode step of SIPP: from the buffered set to moves.

Removals follow a topological order of the active precedence graph; an object
outside the buffered set goes straight to its goal, the others to the buffer, and
buffered objects go to their goals as soon as they are safely placeable.
"""

from __future__ import annotations

import networkx as nx

from ...graphs import Dependencies
from ...model.plan import Move
from ..plan_builder import PlanBuilder
from .components import active_graph


def removal_order(graph: nx.DiGraph, buffered: frozenset[int]) -> list[int]:
    """Lexicographically smallest removal order consistent with the active edges."""
    return list(nx.lexicographical_topological_sort(active_graph(graph, buffered)))


def decode(deps: Dependencies, graph: nx.DiGraph, buffered: frozenset[int]) -> tuple[Move, ...]:
    ex = PlanBuilder(deps)
    for i in removal_order(graph, buffered):
        ex.lift(i, to_goal=i not in buffered)
        ex.flush()
    if ex.buffer:
        raise AssertionError(f"decoding left {len(ex.buffer)} object(s) in the buffer")
    return tuple(ex.moves)
