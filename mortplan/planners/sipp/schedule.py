"""Stable schedules for a fixed buffer choice: the physics half of the SIPP loop.

Given the buffered set B, a plan in the *two-move class* (every object goes start ->
goal, or start -> buffer -> goal; an object that starts at its goal stays, or goes
goal -> buffer -> goal — physics may require that even of a settled object, as in the
paper's Fig. 1) is fixed by the order of its events: removals from the start
and placements from the buffer. :func:`find_schedule` searches those orders depth-first,
judging every arrangement with a stability checker and remembering dead states, so it
either returns a stable plan for B or proves that none exists (or runs out of time).

Placements are only tried when *safe* (:meth:`Dependencies.safe_to_place
<mortplan.graphs.Dependencies.safe_to_place>`: everything below the goal is in place and no
start object that blocks the goal is still there): within the two-move class an unsafe
placement can never be part of a complete plan, because the placed object never moves
again and whatever it blocks could then never be picked or placed. So restricting to safe
placements loses no plan.

A search state is a *phase* vector of :class:`Loc`: START for every object that has still
to leave its start (one whose start is its goal included), BUFFER, GOAL. It is also the
arrangement the checker judges (its cache key counts a start that equals the goal as the goal).

What can still happen from a state depends on the buffer set only through the objects still at
their start (every other object's remaining moves are fixed: one in the buffer goes to its goal,
one at its goal stays), so a dead state is remembered under (phase, buffered objects still at
their start) in a :class:`DeadStates` that the loop shares between the searches of different
buffer sets: a later search never explores again what an earlier one refuted.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from ...graphs import Dependencies
from ...model.instance import Loc
from ...model.plan import Move
from ...rules import pick_blocker
from .cuts import Cut

Phase = tuple[Loc, ...]
#: how many unstable arrangements a search hands to ``refute`` (the loop's generalised cut)
MAX_REFUTE = 64


class DeadStates:
    """States with no stable completion, each under the buffered objects still at its start
    (module docstring): valid for every buffer set that agrees on those."""

    def __init__(self) -> None:
        self._dead: set[tuple[Phase, frozenset[int]]] = set()

    def __len__(self) -> int:
        return len(self._dead)

    @staticmethod
    def key(phase: Phase, buffered: frozenset[int]) -> tuple[Phase, frozenset[int]]:
        return phase, frozenset(v for v in buffered if phase[v] is Loc.START)

    def add(self, phase: Phase, buffered: frozenset[int]) -> None:
        self._dead.add(self.key(phase, buffered))

    def holds(self, phase: Phase, buffered: frozenset[int]) -> bool:
        return self.key(phase, buffered) in self._dead


@dataclass
class ScheduleResult:
    moves: tuple[Move, ...] | None
    proven: bool  # True when ``moves`` is None because no stable schedule exists
    nodes: int
    unstable_states: int
    #: a generalised cut that refutes this buffer set (and others), found on an unstable arrangement
    cut: Cut | None = None
    #: the longest single physics check of the search (seconds)
    longest_check: float = 0.0


class _Search:
    def __init__(
        self,
        deps: Dependencies,
        buffered: frozenset[int],
        checker,
        rank: dict[int, int],
        deadline: float,
        refute: Callable[[Phase], Cut | None] | None = None,
        slice_s: float = math.inf,
        dead: DeadStates | None = None,
        longest_check: float = 0.0,
        max_buffers: int | None = None,
    ):
        self.deps = deps
        #: at most this many objects in the buffer at once (None: no cap)
        self.max_buffers = max_buffers
        self.inst = deps.instance
        self.buffered = buffered
        self.checker = checker
        self.rank = rank
        self.deadline = deadline
        self.slice_s = slice_s
        self.failed_at: float | None = None  # when the search first met a dead end or a fall
        #: the longest physics check so far: none is started that could not end by the deadline
        self.longest_check = longest_check
        # objects that move: the movable ones, and settled ones that physics sends to the buffer
        self.movable = set(deps.movable) | (set(buffered) & deps.settled)
        self.initial = deps.initial_locs()
        self.dead = DeadStates() if dead is None else dead
        self.failed = False  # met a dead end (own or remembered) or an unstable arrangement
        self.nodes = 0
        self.unstable = 0
        self.refute = refute
        self.cut: Cut | None = None
        self.asked = 0
        self.timed_out = False
        self.goal_rank = {v: r for r, v in enumerate(deps.goal_bottom_up)}

    def pickable(self, phase: Phase, i: int) -> bool:
        return pick_blocker(self.deps, phase, i) is None

    def safe(self, phase: Phase, k: int) -> bool:
        return self.deps.safe_to_place(phase, k)

    def successors(self, phase: Phase):
        """(object, new phase) pairs, most promising first: placements, then removals in ILP order."""
        buf = [k for k, p in enumerate(phase) if p is Loc.BUFFER]
        for k in sorted(buf, key=self.goal_rank.__getitem__):
            if self.safe(phase, k):
                yield k, phase[:k] + (Loc.GOAL,) + phase[k + 1 :]
        cands = [i for i in self.movable if phase[i] is Loc.START]
        full = self.max_buffers is not None and len(buf) >= self.max_buffers
        for i in sorted(cands, key=self.rank.__getitem__):
            if not self.pickable(phase, i):
                continue
            lifted = phase[:i] + (Loc.BUFFER,) + phase[i + 1 :]
            if i in self.buffered:
                if full:
                    continue
                yield i, lifted
            elif self.safe(lifted, i):
                yield i, phase[:i] + (Loc.GOAL,) + phase[i + 1 :]

    def ordered(self, phase: Phase):
        """:meth:`successors`, those the checker accepts cheaply (no simulation) first and the
        doubtful ones after them. Only the order changes (the search still tries every
        successor), so proofs are unaffected; it saves the simulations of arrangements a
        search would have tried before a cheap one."""
        later = []
        for k, nxt in self.successors(phase):
            if self.is_dead(nxt):
                continue
            if self.checker.cheap_verdict(self.inst, nxt) is None:
                later.append((k, nxt))
            else:
                yield k, nxt
        yield from later

    def is_dead(self, phase: Phase) -> bool:
        if self.dead.holds(phase, self.buffered):
            self.failed = True
            return True
        return False

    def stable(self, phase: Phase) -> bool:
        t = time.perf_counter()
        ok = self.checker.check(self.inst, phase).stable
        self.longest_check = max(self.longest_check, time.perf_counter() - t)
        if not ok:
            self.unstable += 1
            self.failed = True
            if self.refute is not None and self.asked < MAX_REFUTE:
                self.asked += 1
                self.cut = self.refute(phase)
        return ok

    def out_of_time(self) -> bool:
        """A check started now could end past the deadline (the longest one so far is the
        guess); or ``slice_s`` after the search first met a dead end or an unstable arrangement
        (a search that never failed is as long as its plan, at most two moves per object:
        cutting it would only throw away what it has done)."""
        now = time.perf_counter()
        if self.failed_at is None and self.failed:
            self.failed_at = now
        return now + self.longest_check > self.deadline or (self.failed_at is not None and now > self.failed_at + self.slice_s)

    def run(self, start: Phase) -> list[tuple[int, Loc, Loc]] | None:
        """Iterative DFS; returns (object, old phase, new phase) steps or None."""
        goal = tuple(Loc.GOAL for _ in start)
        path: list[tuple[int, Loc, Loc]] = []
        stack = [(start, self.ordered(start))]
        while stack:
            state, it = stack[-1]
            if state == goal:
                return path
            self.nodes += 1
            advanced = False
            for k, nxt in it:
                if self.is_dead(nxt):
                    continue
                # a physics check can take a second: look at the clock before each one
                if self.out_of_time():
                    self.timed_out = True
                    return None
                if not self.stable(nxt):
                    if self.cut is not None:
                        return None
                    continue
                path.append((k, state[k], nxt[k]))
                stack.append((nxt, self.ordered(nxt)))
                advanced = True
                break
            if not advanced:
                self.failed = True
                self.dead.add(state, self.buffered)
                stack.pop()
                if path:
                    path.pop()
        return None


def find_schedule(
    deps: Dependencies,
    buffered: frozenset[int],
    checker,
    order_hint: list[int],
    deadline: float,
    refute: Callable[[Phase], Cut | None] | None = None,
    slice_s: float = math.inf,
    dead: DeadStates | None = None,
    longest_check: float = 0.0,
    max_buffers: int | None = None,
) -> ScheduleResult:
    """A stable two-move plan that buffers exactly ``buffered``, or a proof that there is none.

    ``refute(phase)``, asked about the first unstable arrangements met, may return a
    generalised cut (:mod:`mortplan.planners.sipp.cuts`) that refutes ``buffered`` (and every
    other buffer set it covers): the search ends at once with it (``cut``). The search stops
    at ``deadline``, and ``slice_s`` seconds after it first failed (``_Search.out_of_time``).
    ``dead`` remembers refuted states across searches (:class:`DeadStates`); no check is
    started later than ``longest_check`` seconds (the longest one seen before) before the deadline.
    ``max_buffers``: only schedules that never hold more objects in the buffer at once
    (a ``dead`` store must then be used with the same cap only).
    """
    rank = {v: r for r, v in enumerate(order_hint)}
    for v in range(deps.n):
        rank.setdefault(v, len(rank))
    s = _Search(deps, buffered, checker, rank, deadline, refute, slice_s, dead, longest_check, max_buffers)
    start = tuple(Loc.START if i in s.movable else Loc.GOAL for i in range(deps.n))
    steps = s.run(start)
    if steps is None:
        return ScheduleResult(None, not s.timed_out and s.cut is None, s.nodes, s.unstable, s.cut, s.longest_check)
    ids = deps.instance.ids
    moves = []
    for k, old, new in steps:
        src = s.initial[k] if old is Loc.START else Loc.BUFFER
        moves.append(Move(ids[k], src, new))
    return ScheduleResult(tuple(moves), False, s.nodes, s.unstable, None, s.longest_check)
