"""The paper's greedy best-first baseline.

Objects are processed bottom-up in the start arrangement. For each object still at
its start, first the start objects that block its goal are cleared (recursively:
whatever lies over them goes first), then whatever lies over the object itself,
then the object. Every cleared object goes straight to its goal when that is
(safely) possible and to the buffer otherwise; buffered objects go to their goals
as soon as they can. Fast, legal, not optimal (status ``feasible``).
"""

from __future__ import annotations

from ..errors import InputError
from ..graphs import Dependencies
from ..model.instance import Instance
from ..model.plan import Status
from ..model.settings import Stability
from .base import Options, Outcome, Planner, PlannerOption
from .plan_builder import PlanBuilder


class BufferFull(Exception):
    """Greedy would have to put one more object in a buffer that already holds ``max_buffers``."""


def greedy_builder(deps: Dependencies, max_buffers: int | None = None) -> PlanBuilder:
    """Run greedy and return the finished builder (its moves and buffered set).

    With ``max_buffers`` it never holds more objects in the buffer at once: it raises
    :class:`BufferFull` where its order would need one more (greedy does not search).
    """
    ex = PlanBuilder(deps)
    movable = set(deps.movable)
    bottom_up = [i for i in reversed(deps.start_top_down) if i in movable]

    def clear(j: int) -> None:
        if not ex.on_start(j):
            return
        for u in sorted(deps.start_above.predecessors(j)):
            clear(u)
        direct = ex.safe_to_place(j)
        if not direct and max_buffers is not None and len(ex.buffer) >= max_buffers:
            raise BufferFull(
                f"greedy would hold more than {max_buffers} object(s) in the buffer at move {len(ex.moves) + 1}"
            )
        ex.lift(j, to_goal=direct)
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
    extra_options = (
        PlannerOption(
            "max_buffers", None, "at most this many objects in the buffer at once (--max-buffers)", kind=int
        ),
    )

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        cap = options.get("max_buffers")
        if cap is not None and cap < 0:
            raise InputError(f"greedy: --max-buffers must be >= 0, got {cap}")
        try:
            ex = greedy_builder(deps, cap)
        except BufferFull as e:
            return Outcome(Status.UNSOLVED, (), {"reason": str(e), "max_buffers": cap})
        stats = {} if cap is None else {"max_buffers": cap}
        return Outcome(Status.FEASIBLE, tuple(ex.moves), stats)
