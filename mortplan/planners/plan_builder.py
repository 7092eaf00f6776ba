"""Turning planning decisions into moves, shared by SIPP's decoder and greedy: a plan built move by move.

The builder keeps the state, records moves, and places buffered objects at their
goals as soon as they are *safely* placeable (:meth:`Dependencies.safe_to_place
<mortplan.graphs.Dependencies.safe_to_place>`, the one rule the schedule search uses
too). Placing only safely never makes a later pick impossible, which is what the
exactness argument in docs/algorithms.md relies on.
"""

from __future__ import annotations

from ..graphs import Dependencies
from ..model.instance import Loc
from ..model.plan import Move


class PlanBuilder:
    """A state under construction plus the moves that led to it."""

    def __init__(self, deps: Dependencies) -> None:
        self.deps = deps
        self.state: list[Loc] = list(deps.initial_locs())
        movable = set(deps.movable)
        #: the state, with START for every movable object that has not left its start yet
        #: (one whose start is its goal included): what the safe-placement rule reads
        self.phase: list[Loc] = [Loc.START if i in movable else loc for i, loc in enumerate(self.state)]
        self.moves: list[Move] = []
        self.left_start: set[int] = set(deps.settled)
        self.buffer: set[int] = set()
        #: every object that has been put in the buffer at least once
        self.buffer_visits: set[int] = set()
        self._goal_rank = {v: r for r, v in enumerate(deps.goal_bottom_up)}

    def _move(self, i: int, dst: Loc) -> None:
        ids = self.deps.instance.ids
        self.moves.append(Move(ids[i], self.state[i], dst))
        self.state[i] = dst
        self.phase[i] = dst

    def safe_to_place(self, k: int) -> bool:
        """k may go to its goal now without blocking anything later (k assumed off the table)."""
        return self.deps.safe_to_place(self.phase, k)

    def lift(self, i: int, to_goal: bool) -> None:
        """Take i from its start (or from its goal, for an object that starts there) to goal or buffer."""
        self.left_start.add(i)
        if to_goal:
            self._move(i, Loc.GOAL)
        else:
            self._move(i, Loc.BUFFER)
            self.buffer.add(i)
            self.buffer_visits.add(i)

    def flush(self) -> list[int]:
        """Place every safely placeable buffered object, lowest goal first; return them in order."""
        placed = []
        progress = True
        while progress and self.buffer:
            progress = False
            for k in sorted(self.buffer, key=self._goal_rank.__getitem__):
                if self.safe_to_place(k):
                    self._move(k, Loc.GOAL)
                    self.buffer.discard(k)
                    placed.append(k)
                    progress = True
        return placed

    def on_start(self, i: int) -> bool:
        return i not in self.left_start
