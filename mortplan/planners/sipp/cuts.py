"""The stability loop's generalised cuts: failing groups that whole families of plans must expose.

When a schedule search meets an unstable arrangement, one group of touching objects ``G``
(each at a pose) cannot stand. If every plan of the covered class (docs/algorithms.md: every
object moves at most twice, placements safe) whose buffer set avoids a set ``S`` of objects
has to pass through a moment at which ``G`` stands exactly like that, touching nothing else,
and ``G`` alone is unstable, then every buffer set disjoint from ``S`` is refuted at once:
the clause "buffer at least one object of ``S``" is added to the loop's model. ``S`` empty
proves that no plan exists at all (the loop answers ``infeasible`` with the reason).

Whether a moment is forced is decided on the *events* of a plan, ``pick(v)`` (v leaves its
start) and ``place(v)`` (v reaches its goal), with the precedences every plan of the class
obeys: ``pick(a) < pick(j)`` when a lies over j at start (the pick rule), ``place(j) <
place(a)`` when j lies under a's goal and ``pick(k) < place(j)`` when k's start blocks j's
goal (the safe-placement rule, :meth:`mortplan.graphs.Dependencies.safe_to_place`), and
``pick(v) <= place(v)``, the same move when v is not buffered (the literal "v not in B").
Events of two different objects are different moves, so a chain of these between them is a
strict order. The moment is just before the group's first pick (every member at its start),
just after its last placement (every member at its goal), or, for a group with members at
both, just after ``place(t)`` or just before ``pick(t)`` of a member t at which every other
member provably stands at its pose. It is forced when every pose touching ``G`` is provably
empty then (a start left before, a goal filled after).
``S`` is found by assuming "not buffered" for every object outside the failed buffer set, and
then dropping every assumption the proof does not need (greedily, one at a time).

Objects whose start is their goal are left out (they may or may not move): a group holding
one is never cut, a touching pose of one is never assumed empty. The physical assumption:
objects that do not touch cannot hold each other up (exact for the static checker, whose
verdict is the conjunction of per-group verdicts).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from ...graphs import Dependencies
from ...model.instance import Loc, Node
#: an event of a plan: (PICK or PLACE, object)
Event = tuple[int, int]
PICK, PLACE = 0, 1
#: the most cases :meth:`Precedences.around` splits the plans into before it gives up
MAX_CASES = 8
#: how many simulations (checker verdicts that are not cheap) a :class:`CutFinder` may spend
#: per schedule search on whether a group falls alone
MAX_SIMULATIONS = 4


@dataclass(frozen=True, slots=True)
class Cut:
    """Every buffer set that buffers no object of ``direct`` passes through one of ``cases``
    standing alone, and each of them is unstable. ``moment`` is the (object, loc) whose move
    fixes when (just after it reaches its goal, or just before it leaves its start), or None:
    just before the first of ``cases[0]`` leaves its start, or after the last reaches its goal."""

    direct: frozenset[int]
    cases: tuple[frozenset[Node], ...]
    moment: Node | None = None

    def reason(self, deps: Dependencies, checker) -> str:
        """The one-line reason of an unconditional cut (``direct`` empty)."""
        ids = deps.instance.ids
        groups = " or ".join(", ".join(repr(ids[i]) for i, _ in sorted(g)) for g in self.cases)
        at = f" at tilt {checker.tilt:g} degrees" if checker.tilt else ""
        if self.moment is None:
            side = next(iter(self.cases[0]))[1].value
            return f"every plan leaves {groups} standing alone at their {side}s, and that is unstable{at} ({checker.name})"
        t, loc = self.moment
        when = "reaches its goal" if loc is Loc.GOAL else "leaves its start"
        each = "and that is" if len(self.cases) == 1 else "and each is"
        return f"every plan, just after {ids[t]!r} {when}, leaves {groups} standing alone, {each} unstable{at} ({checker.name})"


class Precedences:
    """The events' precedence graph of one instance (module docstring), built once."""

    def __init__(self, deps: Dependencies) -> None:
        self.deps = deps
        objs = deps.instance.objects
        self.moving = frozenset(v for v in range(deps.n) if v not in deps.settled)
        self.plain = frozenset(v for v in self.moving if not objs[v].same_pose)
        succ: dict[tuple[int, int], set[tuple[int, int]]] = {}

        def edge(a: tuple[int, int], b: tuple[int, int]) -> None:
            succ.setdefault(a, set()).add(b)
            succ.setdefault(b, set())

        for v in self.moving:
            edge((PICK, v), (PLACE, v))
            for j in deps.start_below[v]:
                if j in self.moving:
                    edge((PICK, v), (PICK, j))
            for j in deps.goal_below[v]:
                if j in self.moving:
                    edge((PLACE, j), (PLACE, v))
            for k in deps.blockers[v]:
                if k != v and k in self.moving:
                    edge((PICK, k), (PLACE, v))
        self.succ = {a: frozenset(bs) for a, bs in succ.items()}
        self.pred: dict[tuple[int, int], set[tuple[int, int]]] = {a: set() for a in self.succ}
        for a, bs in self.succ.items():
            for b in bs:
                self.pred[b].add(a)

    def _reach(self, source: Event, direct: frozenset[int], forward: bool, extra: tuple = ()) -> set[Event]:
        """Events after (``forward``) or before ``source``, itself included; an object of
        ``direct`` is not buffered, so its pick and its place are one move; ``extra`` holds
        further precedences (pairs: earlier event, later event)."""
        nbrs = self.succ if forward else self.pred
        more: dict[Event, list[Event]] = {}
        for a, b in extra:
            more.setdefault(a if forward else b, []).append(b if forward else a)
        seen = {source}
        todo = [source]
        while todo:
            e = todo.pop()
            nxt = set(nbrs.get(e, ()))
            nxt.update(more.get(e, ()))
            if e[1] in direct:
                nxt.add((1 - e[0], e[1]))
            for f in nxt:
                if f not in seen:
                    seen.add(f)
                    todo.append(f)
        return seen

    def forced(self, group: frozenset[Node], touching: Iterable[Node], direct: frozenset[int]) -> bool:
        """Whether every plan of the class in which no object of ``direct`` is buffered passes
        through a moment at which ``group`` stands and every pose of ``touching`` is empty."""
        touching = tuple(touching)
        members = {i for i, _ in group}
        if not members <= self.plain or any(j not in self.moving for j, _ in touching):
            return False
        sides = {loc for _, loc in group}
        if len(sides) == 1:
            # the moment just before the first pick of the group (all at start), or just after
            # the last placement (all at goal): the group stands then, whichever member it is
            side = sides.pop()
            events = [(PICK if side is Loc.START else PLACE, g) for g in members]
            before = [self._reach(e, direct, forward=False) for e in events]
            after = [self._reach(e, direct, forward=True) for e in events]
            if side is Loc.START:  # past: before every pick; future: at or after some pick
                done, todo = set.intersection(*before), set.union(*after)
            else:  # past: at or before some placement; future: after every placement
                done, todo = set.union(*before), set.intersection(*after)
            return all(self._holds(j, jl, done, todo, present=False) for j, jl in touching)
        for t, loc in group:
            # a mixed group: the moment just after place(t) (t at its goal) or just before pick(t)
            e = (PLACE, t) if loc is Loc.GOAL else (PICK, t)
            before_e = self._reach(e, direct, forward=False)
            after_e = self._reach(e, direct, forward=True)
            done, todo = (before_e, after_e - {e}) if loc is Loc.GOAL else (before_e - {e}, after_e)
            if all(self._holds(g, gl, done, todo, present=True) for g, gl in group if g != t) and all(
                self._holds(j, jl, done, todo, present=False) for j, jl in touching
            ):
                return True
        return False

    def _holds(self, j: int, loc: Loc, done: set, todo: set, present: bool) -> bool:
        """Whether j's pose at ``loc`` is provably occupied (``present``) or empty at the moment
        whose past is ``done`` and future ``todo`` (events of other objects than the moment's)."""
        if j not in self.plain:  # one pose for start and goal: empty only between pick and place
            return not present and (PICK, j) in done and (PLACE, j) in todo
        if loc is Loc.START:
            return ((PICK, j) in todo) if present else ((PICK, j) in done)
        return ((PLACE, j) in done) if present else ((PLACE, j) in todo)

    def around(
        self, table, t: int, loc: Loc, direct: frozenset[int], limit: int = MAX_CASES
    ) -> list[frozenset[Node]] | None:
        """The groups that can stand around ``t`` at the moment just after ``place(t)`` (``loc``
        GOAL) or just before ``pick(t)`` (START), in every plan of the class with no object of
        ``direct`` buffered: the poses in contact with t's, transitively, that provably stand
        then, with every pose touching them provably empty. A pose whose state the precedences
        leave open splits the plans into two cases (it stands before the moment, or not), each
        with that precedence added; a contradictory case has no plan. None when more than
        ``limit`` cases arise, or a pose of an object whose start is its goal is open."""
        e = (PLACE, t) if loc is Loc.GOAL else (PICK, t)
        out: list[frozenset[Node]] = []

        def expand(extra: tuple[tuple[tuple[int, int], tuple[int, int]], ...]) -> bool:
            after = self._reach(e, direct, True, extra)
            before = self._reach(e, direct, False, extra)
            if any(x[1] != t for x in after & before):
                return True  # a contradiction: no plan of the class takes this case
            done, todo = (before, after - {e}) if loc is Loc.GOAL else (before - {e}, after)
            comp = {(t, loc)}
            queue = [(t, loc)]
            while queue:
                for v, _ in table.neighbours(queue.pop()):
                    j = v[0]
                    if v in comp or j == t:
                        continue
                    if j not in self.moving:
                        return False
                    if j not in self.plain:
                        if (PLACE, j) in done or (PICK, j) in todo:
                            comp.add(v)
                            queue.append(v)
                            continue
                        if (PICK, j) in done and (PLACE, j) in todo:
                            continue
                        return False
                    ev = (PICK, j) if v[1] is Loc.START else (PLACE, j)
                    present = ev in todo if v[1] is Loc.START else ev in done
                    absent = ev in done if v[1] is Loc.START else ev in todo
                    if present:
                        comp.add(v)
                        queue.append(v)
                    elif not absent:  # open: stands at the moment (goal before, start after), or not
                        yes = (ev, e) if v[1] is Loc.GOAL else (e, ev)
                        return expand((*extra, yes)) and expand((*extra, yes[::-1]))
            out.append(frozenset(comp))
            return len(out) <= limit

        return out if expand(()) else None

    def smallest(self, direct: frozenset[int], proves: Callable[[frozenset[int]], bool]) -> frozenset[int]:
        """A subset of ``direct`` for which ``proves`` still holds, each remaining object needed
        (tried in index order)."""
        keep = set(direct)
        for v in sorted(direct):
            keep.discard(v)
            if not proves(frozenset(keep)):
                keep.add(v)
        return frozenset(keep)


class CutFinder:
    """Generalised cuts from the failing groups of unstable arrangements (module docstring).

    ``checker`` judges whether a group falls alone. Its cheap verdicts (cached, or static
    ones it trusts) are always asked; a verdict that needs a simulation only while ``budget``
    (simulations left, set by the caller per schedule search) lasts, and never while dropping
    assumptions from S: a cut costs at most that many simulations, and a cut not found is only
    a cut missed (the search goes on), never a wrong one."""

    def __init__(self, deps: Dependencies, static, checker) -> None:
        self.deps = deps
        self.static = static
        self.checker = checker
        self.prec = Precedences(deps)
        self.table = static.contact_table(deps.instance)
        self.budget = MAX_SIMULATIONS
        self._off = (Loc.BUFFER,) * deps.n

    def falls(self, group: frozenset[Node], simulate: bool) -> bool | None:
        """Whether ``group`` alone is unstable; None when that needs a simulation not allowed."""
        inst = self.deps.instance
        state = list(self._off)
        for i, loc in group:
            state[i] = loc
        cheap = self.checker.cheap_verdict(inst, state)
        if cheap is not None:
            return not cheap
        if not simulate or self.budget <= 0:
            return None
        self.budget -= 1
        return not self.checker.check(inst, state).stable

    def cut(self, group: frozenset[Node], buffered: frozenset[int]) -> Cut | None:
        """A cut that refutes ``buffered`` from the failing ``group`` of one of its arrangements, or None."""
        prec = self.prec
        direct = prec.moving - buffered
        touching = touching_poses(self.static, self.deps, group)
        if prec.forced(group, touching, direct) and self.falls(group, True):
            return Cut(prec.smallest(direct, lambda d: prec.forced(group, touching, d)), (group,))
        for t, loc in sorted(group):
            if t in prec.plain and self._all_fall(t, loc, direct, True) is not None:
                need = prec.smallest(direct, lambda d, t=t, loc=loc: self._all_fall(t, loc, d, False) is not None)
                return Cut(need, self._all_fall(t, loc, need, False) or (), (t, loc))
        return None

    def _all_fall(
        self, t: int, loc: Loc, direct: frozenset[int], simulate: bool
    ) -> tuple[frozenset[Node], ...] | None:
        """The cases around ``t`` (:meth:`Precedences.around`) when each of them falls, else None.
        Cheap verdicts first: one case that cheaply stands ends it without a simulation."""
        cases = self.prec.around(self.table, t, loc, direct)
        if cases is None:
            return None
        cheap = [self.falls(g, False) for g in cases]
        if any(c is False for c in cheap):
            return None
        if not all(c or self.falls(g, simulate) for g, c in zip(cases, cheap)):
            return None
        return tuple(sorted(cases, key=len))


def failing_groups(static, deps: Dependencies, state) -> list[frozenset[Node]]:
    """The groups of touching objects (each at its pose) that the static LP finds unstable in
    the arrangement of ``state`` (one Loc per object)."""
    from ...physics import table_key

    inst = deps.instance
    items = tuple(sorted(table_key(inst, ((i, loc) for i, loc in enumerate(state) if loc is not Loc.BUFFER))))
    placed = [inst.objects[i].placed(loc) for i, loc in items]
    eq, _ = static.equilibrium_of(placed, inst, items)
    return [frozenset(items[k] for k in bodies) for bodies, ok, _, _ in eq.groups if not ok]


def touching_poses(static, deps: Dependencies, group: Iterable[Node]) -> tuple[Node, ...]:
    """Every pose of another object that makes contact with a pose of ``group``."""
    table = static.contact_table(deps.instance)
    members = {i for i, _ in group}
    out: set[Node] = set()
    for u in group:
        for v, _ in table.neighbours(u):
            if v[0] not in members:
                out.add(v)
    return tuple(sorted(out))
