"""Whether each side of a separable pile can be built, or taken down, at all.

In the two-move class (docs/algorithms.md) an object whose start is not its goal leaves its
start once and never comes back, and reaches its goal once and never leaves it. Take a *side
part*: goal poses that touch no start pose (in the disjoint layout, the goal pile), closed
under touching and under "lies under" among goal poses, with no object whose start is its
goal and no goal that a start blocks. Whatever the buffer set and the interleaving, the goal poses of the part that are
occupied grow one object at a time, each placed on what lies under it: a *build order* of the
part. Nothing outside the part ever touches it, so with the physical assumption of the cuts
(:mod:`.cuts`: objects that do not touch cannot hold each other up) an arrangement of a plan
is unstable whenever the part's own arrangement, judged alone, is. So if no build order keeps
every partial pile of the part stable, no plan exists, and the answer is ``infeasible`` for
every buffer set at once. The same holds for a start part taken down top first.

:func:`unbuildable` decides this by a depth-first search over the sets of the part's objects
at their poses (a set's future depends on the set alone), remembering refuted sets. It pays
where the loop cannot: on ``upstream-rp40-10-disjoint`` no goal-side order stands
(docs/results/profile-rp40-10-disjoint.md), and the loop's schedule
searches meet that one failure under every buffer set and every interleaving of the start
side; here it is met once per partial goal pile. An object that touches nothing of its side
at that moment (nor, at the goal, anything that could be placed before it) is moved at once,
the only move tried: on that pile 12052 sets instead of 332763.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import networkx as nx

from ...graphs import Dependencies
from ...model.instance import Loc, Node


@dataclass(frozen=True, slots=True)
class Part:
    """Objects whose poses at ``loc`` touch only each other (and nothing at the other side)."""

    loc: Loc
    objects: frozenset[int]


@dataclass
class SideResult:
    """What :func:`unbuildable` found: ``reason`` when a part has no stable order, else None.

    ``decided`` is False while parts are left to search (then ``reason`` is None too);
    the counts add up over the runs of a :class:`SideSearch`.
    """

    reason: str | None
    decided: bool
    parts: int = 0
    sets: int = 0
    checks: int = 0
    seconds: float = 0.0


def parts(deps: Dependencies, table=None) -> list[Part]:
    """Every side part of the instance (module docstring), largest first. ``table``: the
    instance's :class:`~mortplan.physics.contacts.InstanceContacts`, if already made."""
    from ...physics.contacts import InstanceContacts

    inst = deps.instance
    table = InstanceContacts(inst) if table is None else table
    moving = [i for i, o in enumerate(inst.objects) if not o.same_pose]
    out = []
    for loc, above in ((Loc.GOAL, deps.goal_above), (Loc.START, deps.start_above)):
        g = nx.Graph()
        g.add_nodes_from(moving)
        mixed: set[int] = set()  # touches a pose of the other side, or a settled object
        for i in moving:
            for (j, l), _ in table.neighbours((i, loc)):
                if l is loc and j in g and j != i:
                    g.add_edge(i, j)
                else:
                    mixed.add(i)
        for u, v in above.edges:
            if u in g and v in g:
                g.add_edge(u, v)
            else:
                mixed.update(x for x in (u, v) if x in g)
        # a start that blocks a goal: the goal waits for that pick, the pick may wait for the goal
        blocked = {i for i in moving if deps.blockers[i] - {i}}
        mixed.update(blocked if loc is Loc.GOAL else {l for i in blocked for l in deps.blockers[i] - {i}})
        for comp in nx.connected_components(g):
            if not comp & mixed:
                out.append(Part(loc, frozenset(comp)))
    return sorted(out, key=lambda p: (-len(p.objects), p.loc.value, min(p.objects)))


def unbuildable(deps: Dependencies, checker, deadline: float, longest_check: float = 0.0) -> SideResult:
    """A part that no order of its moves keeps stable (``reason`` names it), or None: one run
    of a new :class:`SideSearch`."""
    return SideSearch(deps, checker).run(deadline, longest_check)


class SideSearch:
    """The parts searched largest first, until one has no stable order; resumable: a run that
    meets its deadline leaves the search where it was, and the next run goes on from there."""

    def __init__(self, deps: Dependencies, checker) -> None:
        from ...physics.contacts import InstanceContacts

        self.deps = deps
        self.checker = checker
        self.table = InstanceContacts(deps.instance)  # made once: every part's search reads it
        self.todo = parts(deps, self.table)
        self.result = SideResult(None, False)
        self.current: _PartSearch | None = None

    def run(self, deadline: float, longest_check: float = 0.0) -> SideResult:
        """Go on until a part without an order, the last part, or a check started now could end
        past ``deadline`` (then ``decided`` is False)."""
        t0 = time.perf_counter()
        res = self.result
        while res.reason is None and (self.current is not None or self.todo):
            if self.current is None:
                self.current = _PartSearch(self.deps, self.checker, self.todo.pop(0), longest_check, self.table)
                res.parts += 1
            search = self.current
            search.longest_check = max(search.longest_check, longest_check)
            sets, checks = len(search.dead), search.checks
            found = search.run(deadline)
            longest_check = search.longest_check
            res.sets += len(search.dead) - sets
            res.checks += search.checks - checks
            if found is None:
                break
            self.current = None
            if not found:
                res.reason = _reason(self.deps, self.checker, search.part, search)
        res.decided = res.reason is not None or (self.current is None and not self.todo)
        res.seconds += time.perf_counter() - t0
        return res


class _PartSearch:
    """Depth-first search over the sets of a part's objects at their poses, in time order: the
    goal poses filled so far, or the start poses already left."""

    def __init__(self, deps: Dependencies, checker, part: Part, longest_check: float, table=None) -> None:
        from ...physics.contacts import InstanceContacts

        self.deps = deps
        self.checker = checker
        self.part = part
        self.longest_check = longest_check
        self.n = deps.n
        objs = part.objects
        if part.loc is Loc.GOAL:  # placed after everything under its goal
            self.order = [k for k in deps.goal_bottom_up if k in objs]
            self.needs = {k: deps.goal_below[k] & objs for k in objs}
        else:  # picked after everything over its start
            self.order = [k for k in deps.start_top_down if k in objs]
            self.needs = {k: frozenset(j for j in objs if k in deps.start_below[j]) for k in objs}
        table = InstanceContacts(deps.instance) if table is None else table
        #: the part's objects whose pose touches each one's
        self.touch = {k: frozenset(j for (j, l), _ in table.neighbours((k, part.loc)) if l is part.loc) for k in objs}
        #: the touching objects that cannot be there before k (they need k first)
        self.after = {k: frozenset(j for j in self.touch[k] if k in self.needs[j]) for k in objs}
        self.dead: set[frozenset[int]] = set()
        #: every object of the part that some stable set reached by the search holds
        self.reached: set[int] = set()
        self.checks = 0
        #: the search's path (set, its successors not yet tried) and the successor to try next
        self.stack: list[tuple[frozenset[int], Iterator[frozenset[int]]]] | None = None
        self.next: frozenset[int] | None = None

    def arrangement(self, done: frozenset[int]) -> tuple[Loc, ...]:
        """The part alone on the table after the moves ``done`` (everything else off it)."""
        goal = self.part.loc is Loc.GOAL
        objs = self.part.objects
        return tuple(
            (Loc.GOAL if i in done else Loc.BUFFER) if goal else (Loc.START if i in objs and i not in done else Loc.BUFFER)
            for i in range(self.n)
        )

    def successors(self, done: frozenset[int]) -> Iterator[frozenset[int]]:
        """The sets one move later, those the checker accepts cheaply first (order only)."""
        later = []
        inst = self.deps.instance
        ready = [k for k in self.order if k not in done and self.needs[k] <= done]
        alone = [k for k in ready if self.alone(done, k)]
        for k in alone[:1] or ready:
            nxt = done | {k}
            if nxt in self.dead:
                continue
            if self.checker.cheap_verdict(inst, self.arrangement(nxt)) is None:
                later.append(nxt)
            else:
                yield nxt
        yield from later

    def alone(self, done: frozenset[int], k: int) -> bool:
        """Whether moving k now is as good as any later time: it touches nothing there now, nor
        (goal side) before it moves. Moving it at once adds or removes a group of its own in the
        arrangements in between, which changes no other group's verdict (the cuts' assumption),
        so the search tries only that move (its own verdict is still checked)."""
        if self.part.loc is Loc.GOAL:  # nothing touching it placed, and nothing that could be first
            return not (self.touch[k] & done) and self.touch[k] == self.after[k]
        return self.touch[k] <= done  # every object touching its start has left

    def stable(self, done: frozenset[int]) -> bool:
        t = time.perf_counter()
        self.checks += 1
        ok = self.checker.check(self.deps.instance, self.arrangement(done)).stable
        self.longest_check = max(self.longest_check, time.perf_counter() - t)
        return ok

    def run(self, deadline: float) -> bool | None:
        """True: an order exists; False: none (``dead`` holds the refuted sets); None: a check
        started now could end past ``deadline`` (a later run goes on where this one stopped)."""
        everything = self.part.objects
        if self.stack is None:
            start: frozenset[int] = frozenset()
            self.stack = [(start, self.successors(start))]
        stack = self.stack
        while stack:
            done, it = stack[-1]
            if done == everything:
                return True
            if self.next is None:
                self.next = next(it, None)
                if self.next is None:  # every successor failed
                    self.dead.add(done)
                    stack.pop()
                    continue
            nxt = self.next
            if nxt not in self.dead:
                if time.perf_counter() + self.longest_check > deadline:
                    return None
                if self.stable(nxt):
                    self.reached |= nxt - done
                    stack.append((nxt, self.successors(nxt)))
                else:
                    self.dead.add(nxt)
            self.next = None
        return False


def _reason(deps: Dependencies, checker, part: Part, search: _PartSearch) -> str:
    ids = deps.instance.ids
    at = f" at tilt {checker.tilt:g} degrees" if checker.tilt else ""
    never = sorted(part.objects - search.reached, key=lambda k: ids[k])
    what = "placing the" if part.loc is Loc.GOAL else "taking down the"
    pile = "goal" if part.loc is Loc.GOAL else "start"
    tail = ""
    if never:
        shown = ", ".join(repr(ids[k]) for k in never[:4]) + (", ..." if len(never) > 4 else "")
        verb = "is" if len(never) == 1 else "are"
        tail = f"; {shown} {verb} never {'placed' if part.loc is Loc.GOAL else 'picked'}"
    return (
        f"the {pile} pile cannot be {'built' if part.loc is Loc.GOAL else 'taken down'} in any order: every order of "
        f"{what} {len(part.objects)} objects touching around {ids[min(part.objects, key=lambda k: ids[k])]!r} passes "
        f"through an unstable arrangement{at} ({checker.name}; {len(search.dead)} partial piles refuted){tail}"
    )
