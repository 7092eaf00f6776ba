"""The always-available baseline: everything to the buffer top-down, then to goals bottom-up.

Correct for every instance whose arrangements are well-formed; objects that are
settled (see :attr:`Dependencies.settled`) stay where they are. It proves nothing
about optimality, so its status is ``feasible``.
"""

from __future__ import annotations

from ..graphs import Dependencies
from ..model.instance import Instance, Loc
from ..model.plan import Move, Status
from .base import Options, Outcome, Planner


class NaivePlanner(Planner):
    name = "naive"
    description = "baseline: every movable object to the buffer, then to its goal"

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        ids = instance.ids
        movable = set(deps.movable)
        start_locs = deps.initial_locs()
        # topological order of "lies over" at start: top objects first
        down = [i for i in deps.start_top_down if i in movable]
        up = [i for i in deps.goal_bottom_up if i in movable]
        moves = [Move(ids[i], start_locs[i], Loc.BUFFER) for i in down]
        moves += [Move(ids[i], Loc.BUFFER, Loc.GOAL) for i in up]
        return Outcome(Status.FEASIBLE, tuple(moves))
