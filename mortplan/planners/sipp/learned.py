"""A schedule search that learns: CP-SAT over event positions, with the unstable patterns it met.

For a fixed buffer set B, a plan of the two-move class is an order of its events, ``pick(v)``
(v leaves its start) and ``place(v)`` (v reaches its goal), one move each, one move for both when
v is not buffered. When every object that moves has distinct start and goal poses and no
settled object moves, the precedences of :class:`mortplan.planners.sipp.cuts.Precedences` are
exactly the rule book's legality with safe placements (docs/algorithms.md): every order that
obeys them is a legal plan of the class and every plan of the class obeys them. So a CP-SAT
model "each event one position, the moves a permutation, these precedences" has the plans
of B as its solutions, and the stability of their arrangements is added lazily:

a solution's arrangements are checked in order; at the first unstable one, each failing group
``G`` of the static LP (:func:`~mortplan.planners.sipp.cuts.failing_groups`) with every pose
touching it empty is a :class:`Pattern` "these poses occupied, those empty", unstable whatever
else stands (the cut module's physical assumption: objects that do not touch cannot hold each
other up), once the checker confirms that ``G`` alone falls. A pose condition is a prefix or a
suffix of the plan (a start pose is occupied before its pick, a goal pose from its placement
on), so "the pattern never occurs" is the clause ``max(events that made it) >= min(events
that end it)``, added to the model. When no group is confirmed, the whole arrangement is the
pattern (sound: the checker's verdict is a function of the arrangement). Each round excludes
at least the arrangement that failed, of which there are finitely many: the search ends with a
plan, a proof that B has none (the model is infeasible), or the deadline. Patterns do not
depend on B: the loop keeps them for every later buffer set (:class:`PatternStore`).

Unlike depth-first search with dead states, one failure is learned once: in a disjoint
layout the start side and the goal side interleave independently, and DFS meets a deep
goal-side failure again under every interleaving of the start side.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from ...graphs import Dependencies
from ...model.instance import Loc
from ...model.plan import Move
from ...model.instance import Node
from .cuts import PICK, PLACE, Event, Precedences, failing_groups, touching_poses

Phase = tuple[Loc, ...]
#: CP-SAT workers per solve. On rp40-10-disjoint's third buffer set with ~20 patterns one
#: worker took 0.3-2.6 s a solve whatever its search branching, two workers 0.05 s; presolve
#: (on by default) added ~1 s a solve to either
WORKERS = 2
#: the most unstable arrangements of one solution learned from: a solution's later
#: arrangements are arrangements of a plan too, and each pattern is valid for every plan
MAX_FAILS = 8


@dataclass(frozen=True, slots=True)
class Pattern:
    """Poses that, all occupied while every pose of ``absent`` is empty, cannot stand."""

    present: frozenset[Node]
    absent: frozenset[Node]


class PatternStore:
    """Every pattern learned so far, for every buffer set's model (they do not depend on B)."""

    def __init__(self) -> None:
        self.patterns: list[Pattern] = []
        self._seen: set[Pattern] = set()

    def __len__(self) -> int:
        return len(self.patterns)

    def __contains__(self, p: Pattern) -> bool:
        return p in self._seen

    def add(self, p: Pattern) -> bool:
        if p in self._seen:
            return False
        self._seen.add(p)
        self.patterns.append(p)
        return True


@dataclass
class LearnedResult:
    moves: tuple[Move, ...] | None
    proven: bool  # True when ``moves`` is None because B has no stable schedule
    rounds: int
    learned: int
    #: a generalised cut found on an unstable arrangement (``refute``), refuting B and others
    cut: object | None = None
    longest_check: float = 0.0
    nodes: int = 0  # the DFS's count (the learned search counts rounds)


def applies(deps: Dependencies, buffered: frozenset[int]) -> bool:
    """Whether the event model is exact for ``buffered``: no settled object moves and every
    moving object has distinct start and goal poses (module docstring)."""
    objs = deps.instance.objects
    return not (buffered & deps.settled) and all(not objs[v].same_pose for v in deps.movable)


def pattern_of(static, deps: Dependencies, group: frozenset[Node]) -> Pattern:
    """The group at its poses, with every pose that touches it empty."""
    return Pattern(frozenset(group), frozenset(touching_poses(static, deps, group)))


def whole(phase: Phase, moving: frozenset[int]) -> Pattern:
    """The whole arrangement of ``phase`` as a pattern (its moving objects' poses)."""
    present, absent = set(), set()
    for v in moving:
        for loc in (Loc.START, Loc.GOAL):
            (present if phase[v] is loc else absent).add((v, loc))
    return Pattern(frozenset(present), frozenset(absent))


class _Model:
    """The CP-SAT event model of one buffer set, patterns added as they come."""

    def __init__(self, deps: Dependencies, buffered: frozenset[int], prec: Precedences) -> None:
        from ortools.sat.python import cp_model

        self.cp = cp_model
        self.m = cp_model.CpModel()
        self.moving = frozenset(deps.movable)
        n_moves = len(self.moving) + len(buffered & self.moving)
        self.n_moves = n_moves
        self.pos: dict[Event, object] = {}
        for v in sorted(self.moving):
            p = self.m.NewIntVar(1, n_moves, f"pick{v}")
            q = self.m.NewIntVar(1, n_moves, f"place{v}") if v in buffered else p
            self.pos[(PICK, v)], self.pos[(PLACE, v)] = p, q
        self.m.AddAllDifferent(list({id(x): x for x in self.pos.values()}.values()))
        for a, bs in prec.succ.items():
            for b in bs:
                if a in self.pos and b in self.pos and self.pos[a] is not self.pos[b]:
                    self.m.Add(self.pos[a] < self.pos[b])
        self.added = 0
        self._lits: dict[tuple[int, int], object] = {}
        self.first = self._topological(prec)

    def _topological(self, prec: Precedences) -> dict[Event, int]:
        """A position per event that obeys the precedences (the first solve's hint); none when
        they are cyclic (no plan buffers this set: the solver proves it)."""
        from graphlib import CycleError, TopologicalSorter

        move = {e: (e[1], e[0]) if self.pos[(PICK, e[1])] is not self.pos[(PLACE, e[1])] else (e[1], -1)
                for e in self.pos}
        ts = TopologicalSorter({m: set() for m in move.values()})
        for a, bs in prec.succ.items():
            for b in bs:
                if a in move and b in move and move[a] != move[b]:
                    ts.add(move[b], move[a])
        try:
            at = {m: k + 1 for k, m in enumerate(ts.static_order())}
        except CycleError:
            return {}
        return {e: at[m] for e, m in move.items()}

    def add(self, pat: Pattern) -> bool:
        """Forbid ``pat`` from occurring; False when it cannot occur in this model anyway."""
        made, ends = [], []
        for v, loc in pat.present:
            if v not in self.moving:
                continue  # a settled object that does not move: always at its goal
            (ends if loc is Loc.START else made).append(self.pos[(PICK if loc is Loc.START else PLACE, v)])
        for v, loc in pat.absent:
            if v not in self.moving:
                return False  # its pose is never empty
            (made if loc is Loc.START else ends).append(self.pos[(PICK if loc is Loc.START else PLACE, v)])
        if not made or not ends:
            return False  # an end arrangement: ruled out before the loop starts
        if {id(x) for x in made} & {id(x) for x in ends}:
            return False  # one object both gone from its start and not yet at its goal, unbuffered
        self.m.AddBoolOr([self._before(z, a) for a in {id(x): x for x in made}.values()
                          for z in {id(x): x for x in ends}.values()])
        self.added += 1
        return True

    def _before(self, x, y):
        """A literal that implies position ``x`` < position ``y`` (made once per pair)."""
        key = (id(x), id(y))
        lit = self._lits.get(key)
        if lit is None:
            lit = self._lits[key] = self.m.NewBoolVar("")
            self.m.Add(x < y).OnlyEnforceIf(lit)
        return lit

    def solve(self, time_left: float, hint: dict[Event, int] | None):
        """The events in plan order, or "INFEASIBLE", or None (out of time)."""
        cp = self.cp
        self.m.ClearHints()
        seen = set()
        for e, x in (hint if hint is not None else self.first).items():
            if id(self.pos[e]) not in seen:
                seen.add(id(self.pos[e]))
                self.m.AddHint(self.pos[e], x)
        s = cp.CpSolver()
        s.parameters.max_time_in_seconds = max(0.01, time_left)
        s.parameters.num_workers = WORKERS
        s.parameters.cp_model_presolve = False
        st = s.Solve(self.m)
        if st == cp.INFEASIBLE:
            return "INFEASIBLE"
        if st not in (cp.OPTIMAL, cp.FEASIBLE):
            return None
        at = {e: s.Value(x) for e, x in self.pos.items()}
        return at


def find_learned(
    deps: Dependencies,
    buffered: frozenset[int],
    checker,
    static,
    store: PatternStore,
    deadline: float,
    prec: Precedences,
    refute: Callable[[Phase], object | None] | None = None,
    longest_check: float = 0.0,
) -> LearnedResult:
    """A stable plan that buffers exactly ``buffered``, a proof that none exists, or neither
    by ``deadline`` (module docstring). ``static`` gives the failing groups, ``checker`` the
    verdicts; ``store`` holds the patterns learned before and gets the new ones. ``refute``
    is asked about the first unstable arrangement of each round, as in the DFS; patterns are
    learned from the first :data:`MAX_FAILS` of each solution."""
    model = _Model(deps, buffered, prec)
    for p in store.patterns:
        model.add(p)
    inst = deps.instance
    start = tuple(Loc.START if v in model.moving else Loc.GOAL for v in range(deps.n))
    rounds = learned = 0
    hint = None
    while True:
        if time.perf_counter() + longest_check > deadline:
            return LearnedResult(None, False, rounds, learned, None, longest_check)
        rounds += 1
        at = model.solve(deadline - time.perf_counter(), hint)
        if at == "INFEASIBLE":
            return LearnedResult(None, True, rounds, learned, None, longest_check)
        if at is None:
            return LearnedResult(None, False, rounds, learned, None, longest_check)
        steps = sorted({(x, e[1], e[0]) for e, x in at.items()})
        order: list[tuple[int, Loc, Loc]] = []  # (object, from, to)
        phase = list(start)
        fails: list[Phase] = []
        for x, v, kind in _moves(steps):
            old = phase[v]
            phase[v] = Loc.GOAL if kind == "direct" or kind == PLACE else Loc.BUFFER
            order.append((v, old, phase[v]))
            if time.perf_counter() + longest_check > deadline:
                return LearnedResult(None, False, rounds, learned, None, longest_check)
            t = time.perf_counter()
            ok = checker.check(inst, phase).stable
            longest_check = max(longest_check, time.perf_counter() - t)
            if not ok:
                fails.append(tuple(phase))
                if len(fails) >= MAX_FAILS:
                    break
        if not fails:
            ids = inst.ids
            moves = tuple(Move(ids[v], old, new) for v, old, new in order)
            return LearnedResult(moves, False, rounds, learned, None, longest_check)
        if refute is not None:
            cut = refute(fails[0])
            if cut is not None:
                return LearnedResult(None, False, rounds, learned, cut, longest_check)
        for failed in fails:
            groups = failing_groups(static, deps, failed)
            new = [pattern_of(static, deps, g) for g in groups]
            # a known pattern is in the model already (or cannot be stated): no check for it
            new = [p for p in new if p not in store and _falls(checker, inst, failed, p, len(groups) == 1)]
            added = False
            for p in new:
                learned += store.add(p)
                added |= model.add(p)
            if not added:  # every group's pattern is unconfirmed or cannot be stated: the arrangement
                p = whole(failed, model.moving)
                learned += store.add(p)
                if not model.add(p):  # the goal arrangement itself: every plan ends there
                    return LearnedResult(None, True, rounds, learned, None, longest_check)
        hint = at


def _moves(steps):
    """(position, object, kind) per move from sorted (position, object, PICK/PLACE) events:
    one move per position; an unbuffered object's pick and place share one ("direct")."""
    by_pos: dict[int, list[tuple[int, int]]] = {}
    for x, v, kind in steps:
        by_pos.setdefault(x, []).append((v, kind))
    for x in sorted(by_pos):
        evs = by_pos[x]
        v = evs[0][0]
        yield x, v, "direct" if len(evs) == 2 else evs[0][1]


def _falls(checker, inst, failed: Phase, pat: Pattern, only: bool) -> bool:
    """Whether the checker finds ``pat``'s group unstable alone. When it is the only group the
    LP finds failing in the unstable arrangement ``failed`` and the rest of that arrangement
    stands by a cheap verdict (cached, or a static one the checker trusts), it does (the
    physical assumption: groups that do not touch stand or fall each on its own): no
    simulation. Else the group alone is checked."""
    if only:
        rest = [Loc.BUFFER if (v, loc) in pat.present else loc for v, loc in enumerate(failed)]
        if all(loc is Loc.BUFFER for loc in rest) or checker.cheap_verdict(inst, rest) is True:
            return True
    state = [Loc.BUFFER] * len(failed)
    for v, loc in pat.present:
        state[v] = loc
    return not checker.check(inst, state).stable
