"""Stable schedules for a fixed buffer choice: the physics half of the SIPP loop.

Given the buffered set B, a plan in the *two-move class* (every object goes start ->
goal, or start -> buffer -> goal; an object that starts at its goal stays, or goes
goal -> buffer -> goal — physics may require that even of a settled object, as in the
paper's Fig. 1) is fixed by the order of its events: removals from the start
and placements from the buffer. :func:`find_schedule` searches those orders depth-first,
judging every arrangement with a stability checker and remembering dead states, so it
either returns a stable plan for B or proves that none exists (or runs out of time).

Placements are only tried when *safe* (everything below the goal is in place and no
start object that blocks the goal is still there): within the two-move class an unsafe
placement can never be part of a complete plan, because the placed object never moves
again and whatever it blocks could then never be picked or placed. So restricting to safe
placements loses no plan.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from ...graphs import Dependencies
from ...model.instance import Loc
from ...model.plan import Move
from ...rules import pick_blocker

AT_START, IN_BUFFER, AT_GOAL = 0, 1, 2


@dataclass
class ScheduleResult:
    moves: tuple[Move, ...] | None
    proven: bool  # True when ``moves`` is None because no stable schedule exists
    nodes: int
    unstable_states: int


class _Search:
    def __init__(self, deps: Dependencies, buffered: frozenset[int], checker, rank: dict[int, int], deadline: float):
        self.deps = deps
        self.inst = deps.instance
        self.buffered = buffered
        self.checker = checker
        self.rank = rank
        self.deadline = deadline
        # objects that move: the movable ones, and settled ones that physics sends to the buffer
        self.movable = set(deps.movable) | (set(buffered) & deps.settled)
        self.initial = deps.initial_locs()
        self.dead: set[tuple[int, ...]] = set()
        self.nodes = 0
        self.unstable = 0
        self.timed_out = False
        self.goal_rank = {v: r for r, v in enumerate(deps.goal_bottom_up)}

    def locs(self, phase: tuple[int, ...]) -> tuple[Loc, ...]:
        out = []
        for i, p in enumerate(phase):
            out.append(self.initial[i] if p == AT_START else Loc.BUFFER if p == IN_BUFFER else Loc.GOAL)
        return tuple(out)

    def pickable(self, phase: tuple[int, ...], i: int) -> bool:
        return pick_blocker(self.deps, self.locs(phase), i) is None

    def safe(self, phase: tuple[int, ...], k: int) -> bool:
        d = self.deps
        if any(phase[j] != AT_GOAL for j in d.goal_below[k]):
            return False
        return all(l == k or l not in self.movable or phase[l] != AT_START for l in d.blockers[k])

    def successors(self, phase: tuple[int, ...]):
        """(object, new phase) pairs, most promising first: placements, then removals in ILP order."""
        buf = [k for k, p in enumerate(phase) if p == IN_BUFFER]
        for k in sorted(buf, key=self.goal_rank.__getitem__):
            if self.safe(phase, k):
                yield k, phase[:k] + (AT_GOAL,) + phase[k + 1 :]
        cands = [i for i in self.movable if phase[i] == AT_START]
        for i in sorted(cands, key=self.rank.__getitem__):
            if not self.pickable(phase, i):
                continue
            lifted = phase[:i] + (IN_BUFFER,) + phase[i + 1 :]
            if i in self.buffered:
                yield i, lifted
            elif self.safe(lifted, i):
                yield i, phase[:i] + (AT_GOAL,) + phase[i + 1 :]

    def stable(self, phase: tuple[int, ...]) -> bool:
        ok = self.checker.check(self.inst, self.locs(phase)).stable
        if not ok:
            self.unstable += 1
        return ok

    def run(self, start: tuple[int, ...]) -> list[tuple[int, int, int]] | None:
        """Iterative DFS; returns (object, old phase, new phase) steps or None."""
        goal = tuple(AT_GOAL for _ in start)
        path: list[tuple[int, int, int]] = []
        stack = [(start, iter(self.successors(start)))]
        while stack:
            state, it = stack[-1]
            if state == goal:
                return path
            self.nodes += 1
            advanced = False
            for k, nxt in it:
                if nxt in self.dead:
                    continue
                # a physics check can take a second: look at the clock before each one
                if time.perf_counter() > self.deadline:
                    self.timed_out = True
                    return None
                if not self.stable(nxt):
                    continue
                path.append((k, state[k], nxt[k]))
                stack.append((nxt, iter(self.successors(nxt))))
                advanced = True
                break
            if not advanced:
                self.dead.add(state)
                stack.pop()
                if path:
                    path.pop()
        return None


def find_schedule(
    deps: Dependencies, buffered: frozenset[int], checker, order_hint: list[int], deadline: float
) -> ScheduleResult:
    """A stable two-move plan that buffers exactly ``buffered``, or a proof that there is none."""
    rank = {v: r for r, v in enumerate(order_hint)}
    for v in range(deps.n):
        rank.setdefault(v, len(rank))
    s = _Search(deps, buffered, checker, rank, deadline)
    start = tuple(AT_START if i in s.movable else AT_GOAL for i in range(deps.n))
    steps = s.run(start)
    if steps is None:
        return ScheduleResult(None, not s.timed_out, s.nodes, s.unstable)
    ids = deps.instance.ids
    moves = []
    for k, old, new in steps:
        src = s.initial[k] if old == AT_START else Loc.BUFFER
        dst = Loc.BUFFER if new == IN_BUFFER else Loc.GOAL
        moves.append(Move(ids[k], src, dst))
    return ScheduleResult(tuple(moves), False, s.nodes, s.unstable)
