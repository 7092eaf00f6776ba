"""The paper's greedy best-first baseline.

Objects are processed bottom-up in the start arrangement. For each object still at
its start, first the start objects that block its goal are cleared (recursively:
whatever lies over them goes first), then whatever lies over the object itself,
then the object. Every cleared object goes straight to its goal when that is
(safely) possible and to the buffer otherwise; buffered objects go to their goals
as soon as they can. Fast, legal, not optimal (status ``feasible``).
"""

from __future__ import annotations

from ..graphs import Dependencies
from ..model.instance import Instance
from ..model.plan import Status
from ..model.settings import Stability
from .base import Options, Outcome, Planner
from .plan_builder import PlanBuilder


def greedy_builder(deps: Dependencies) -> PlanBuilder:
    """Run greedy and return the finished builder (its moves and buffered set)."""
    ex = PlanBuilder(deps)
    movable = set(deps.movable)
    bottom_up = [i for i in reversed(deps.start_top_down) if i in movable]

    def clear(j: int) -> None:
        if not ex.on_start(j):
            return
        for u in sorted(deps.start_above.predecessors(j)):
            clear(u)
        ex.lift(j, to_goal=ex.safe_to_place(j))
        ex.flush()

    for i in bottom_up:
        if not ex.on_start(i):
            continue
        for l in sorted(deps.blockers[i]):
            if l != i and l in movable:
                clear(l)
        clear(i)
    ex.flush()
    if ex.buffer:
        raise AssertionError(f"greedy left {len(ex.buffer)} object(s) in the buffer")
    return ex


class GreedyPlanner(Planner):
    name = "greedy"
    description = "the paper's greedy best-first baseline (fast, not optimal)"
    stability_modes = (Stability.PYBULLET, Stability.STATIC, Stability.NONE)

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        ex = greedy_builder(deps)
        return Outcome(Status.FEASIBLE, tuple(ex.moves))
