"""Local pybullet: simulate only what a change to a standing arrangement can disturb.

Planners ask about arrangements one move apart: the schedule search expands only stable
arrangements, a replay stops at the first unstable one. When the checker knows that an
arrangement ``P`` stands and is asked about ``A``, one move away from it (an object added,
taken away, or moved from its start to its goal), it simulates a **frame** instead of the
whole pile (:func:`frame`):

* the *seeds*: an added object, and every object that touched a removed one;
* **dynamic**: the seeds, everything they rest on or lean against, transitively down to the
  table (the load paths a change of load travels), then everything resting on or leaning
  against those, transitively up (the loads those bodies carry: counterweights, the far end
  of a lever, what stands on a bridge);
* **fixed** (mass 0, not watched): every other object that touches a dynamic one or comes
  within :func:`gap` of it, so that a body that tips is caught where the whole pile would
  catch it;
* everything else is left out: it cannot touch a dynamic body before that body has moved
  past its drift threshold.

The frame is simulated in :func:`parts`, groups of dynamic bodies that do not come within the
gap of each other (by the same argument they cannot interact before a verdict), and a part's
verdict is kept: the same bodies at the same poses, met in another arrangement, are the same
simulation.

When ``A`` has no known-stable neighbour (the first arrangement of a search), the whole pile
is simulated. docs/physics.md, "Local simulation", says when the frame's verdict equals the
whole pile's and why, and where it is a cross-validated approximation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from ..model.geometry import Placed
from ..model.instance import Instance, Loc, Node
from .base import StabilityChecker, StabilityReport, TableKey
from .bullet import BulletChecker
from .contacts import InstanceContacts, smallest_dimension

#: Bullet's default contact breaking threshold (m): bodies this close already exchange contacts
CONTACT_THRESHOLD = 0.02


@dataclass(frozen=True, slots=True)
class Frame:
    """What a local check simulates: ``dynamic`` bodies watched, ``fixed`` bodies immovable."""

    dynamic: frozenset[Node]
    fixed: frozenset[Node]


class ContactGraph:
    """Who rests on whom and who leans on whom, among every pose of one instance (computed once)."""

    def __init__(self, instance: Instance) -> None:
        table = InstanceContacts(instance)
        self.placed: dict[Node, Placed] = {u: instance.objects[u[0]].placed(u[1]) for u in table.pairs}
        self.below: dict[Node, set[Node]] = {u: set() for u in table.pairs}
        self.above: dict[Node, set[Node]] = {u: set() for u in table.pairs}
        self.side: dict[Node, set[Node]] = {u: set() for u in table.pairs}
        for u, lst in table.pairs.items():
            for v, c in lst:
                if c.side:
                    self.side[u].add(v)
                    self.side[v].add(u)
                else:
                    upper, lower = (u, v) if c.a == 0 else (v, u)
                    self.below[upper].add(lower)
                    self.above[lower].add(upper)

    def touching(self, u: Node) -> set[Node]:
        return self.below[u] | self.above[u] | self.side[u]


def gap(placed: Iterable[Placed]) -> float:
    """How close a body must come to a dynamic one to be kept (as fixed): twice the largest drift
    threshold among them (a tipping box's farthest corner moves about twice as far as its
    center of mass), plus Bullet's contact threshold."""
    from .bullet import DRIFT_FRACTION

    return 2 * DRIFT_FRACTION * max((smallest_dimension(p.shape) for p in placed), default=0.0) + CONTACT_THRESHOLD


def _close(a: Placed, b: Placed, d: float) -> bool:
    ax0, ay0, ax1, ay1 = a.bounds
    bx0, by0, bx1, by1 = b.bounds
    apart = (bx0 - ax1, ax0 - bx1, by0 - ay1, ay0 - by1, b.bottom - a.top, a.bottom - b.top)
    return all(x < d for x in apart)


def _closure(start: Iterable[Node], step: Callable[[Node], set[Node]]) -> set[Node]:
    """``start`` and everything reachable from it through ``step``."""
    out = set(start)
    todo = list(out)
    while todo:
        for v in step(todo.pop()):
            if v not in out:
                out.add(v)
                todo.append(v)
    return out


def frame(graph: ContactGraph, table: frozenset[Node], added: Iterable[Node], removed: Iterable[Node]) -> Frame:
    """The frame of arrangement ``table`` reached from a standing one by adding ``added`` and
    taking ``removed`` away (the module docstring says what goes where)."""
    seeds = {u for u in added if u in table}
    for r in removed:
        seeds |= graph.touching(r) & table
    down = _closure(seeds, lambda u: (graph.below[u] | graph.side[u]) & table)
    dynamic = _closure(down, lambda u: (graph.above[u] | graph.side[u]) & table)
    if not dynamic:
        return Frame(frozenset(), frozenset())
    d = gap(graph.placed[u] for u in dynamic)
    fixed = {
        v
        for v in table - dynamic
        if any(u in graph.touching(v) or _close(graph.placed[u], graph.placed[v], d) for u in dynamic)
    }
    return Frame(frozenset(dynamic), frozenset(fixed))


def parts(graph: ContactGraph, fr: Frame) -> list[Frame]:
    """``fr`` split into groups of dynamic bodies that neither touch nor come within the gap of
    one another, each with the fixed bodies that touch or come close to it; in object order of
    their smallest member. By the frame's own argument (module docstring) such groups cannot
    interact before a body has passed its drift threshold, so each is simulated alone."""
    if not fr.dynamic:
        return []
    d = gap(graph.placed[u] for u in fr.dynamic)

    def near(u: Node, v: Node) -> bool:
        return v in graph.touching(u) or _close(graph.placed[u], graph.placed[v], d)

    todo = sorted(fr.dynamic)
    out = []
    while todo:
        group = _closure([todo[0]], lambda u: {v for v in fr.dynamic if v != u and near(u, v)})
        todo = [u for u in todo if u not in group]
        out.append(Frame(frozenset(group), frozenset(v for v in fr.fixed if any(near(u, v) for u in group))))
    return out


def neighbour_changes(
    instance: Instance, key: TableKey
) -> Iterable[tuple[TableKey, tuple[Node, ...], tuple[Node, ...]]]:
    """Every arrangement one move from ``key``, as ``(arrangement, added, removed)`` seen from it
    towards ``key``, in a fixed order: ``key`` minus one object (that object was placed),
    ``key`` plus one object (it was taken away), an object at its goal back at its start (it
    moved start -> goal)."""
    on = dict(key)
    for i in sorted(on):
        u = (i, on[i])
        yield key - {u}, (u,), ()
    for i, o in enumerate(instance.objects):
        loc = on.get(i)
        if loc is None:
            for where in (Loc.GOAL,) if o.same_pose else (Loc.START, Loc.GOAL):
                yield key | {(i, where)}, (), ((i, where),)
        elif loc is Loc.GOAL and not o.same_pose:
            yield (key - {(i, Loc.GOAL)}) | {(i, Loc.START)}, ((i, Loc.GOAL),), ((i, Loc.START),)


class LocalBulletChecker(BulletChecker):
    """pybullet on the frame of a move (module docstring); the whole pile when no neighbour is known.

    ``known(instance, key)`` says whether an arrangement is known to stand; by default this
    checker's own cache. The combined checker points it at its cache, whose verdicts include
    the static LP's trusted ones. A frame is split into :func:`parts` that cannot interact, and
    each part's verdict is kept under its dynamic and fixed bodies (the same bodies at the same
    poses are the same simulation, bit for bit, whatever arrangement they came from), so a part
    met again in another arrangement costs nothing. Counters ``local`` / ``whole`` (checks of
    each kind), ``dynamic`` and ``fixed`` (bodies summed over local checks), ``parts``
    (simulated) and ``part_hits`` (reused) join :attr:`stats`. It simulates ``fast``
    (:mod:`mortplan.physics.bullet`) unless told ``fast=False``.
    """

    name = "pybullet-local"

    def __init__(self, **options: Any) -> None:
        super().__init__(**{"fast": True, **options})
        self.known: Callable[[Instance, TableKey], bool] | None = None
        self._graphs: dict[int, tuple[Instance, ContactGraph]] = {}
        #: per instance: (part, first direction) -> the verdict of its simulation
        self._parts: dict[int, tuple[Instance, dict[tuple[Frame, int], StabilityReport]]] = {}
        self.local = self.whole = self.dynamic = self.fixed = self.simulated_parts = self.part_hits = 0

    @classmethod
    def following(cls, owner: StabilityChecker, **options: Any) -> LocalBulletChecker:
        """A local checker inside ``owner`` (a checker that caches its own verdicts and asks this
        one through :meth:`check_arrangement`): what ``owner`` found stable counts as known."""
        chk = cls(**options)
        chk.known = lambda inst, key: getattr(owner._cache_for(inst).get(key), "stable", False)
        return chk

    @property
    def stats(self) -> dict[str, Any]:
        frames = {"dynamic_bodies": self.dynamic, "fixed_bodies": self.fixed}
        parts = {"parts": self.simulated_parts, "part_hits": self.part_hits}
        return {**super().stats, "local": self.local, "whole": self.whole, **frames, **parts}

    def check_arrangement(
        self,
        instance: Instance,
        items: tuple[tuple[int, Loc], ...],
        placed: list[Placed],
        ids: list[str],
        first: int = 0,
    ) -> StabilityReport:
        """Judge ``placed`` (the objects ``items`` of ``instance``, in that order) without this
        checker's cache, for a caller that keeps its own (``first`` as in ``check_placed``)."""
        self._first = first % len(self.gravities)
        try:
            return self._timed(placed, ids, instance, items)
        finally:
            self._first = 0

    def graph(self, instance: Instance) -> ContactGraph:
        entry = self._graphs.get(id(instance))
        if entry is None or entry[0] is not instance:
            entry = (instance, ContactGraph(instance))
            self._graphs[id(instance)] = entry
        return entry[1]

    def _is_known(self, instance: Instance, key: TableKey) -> bool:
        if self.known is not None:
            return self.known(instance, key)
        rep = self._cache_for(instance).get(key)
        return rep is not None and rep.stable

    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        if instance is None or items is None:
            self.whole += 1
            return self._run(placed, ids)
        key = frozenset(items)
        for parent, added, removed in neighbour_changes(instance, key):
            if self._is_known(instance, parent):
                break
        else:
            self.whole += 1
            return self._run(placed, ids)
        fr = frame(self.graph(instance), key, added, removed)
        self.local += 1
        self.dynamic += len(fr.dynamic)
        self.fixed += len(fr.fixed)
        entry = self._parts.get(id(instance))
        if entry is None or entry[0] is not instance:
            entry = (instance, {})
            self._parts[id(instance)] = entry
        worst = 0.0
        for part in parts(self.graph(instance), fr):
            rep = entry[1].get((part, self._first))
            if rep is None:
                self.simulated_parts += 1
                pick = [k for k, u in enumerate(items) if u in part.dynamic or u in part.fixed]
                fixed = frozenset(n for n, k in enumerate(pick) if items[k] in part.fixed)
                rep = entry[1][part, self._first] = self._run([placed[k] for k in pick], [ids[k] for k in pick], fixed)
            else:
                self.part_hits += 1
            if not rep.stable:
                return rep
            worst = max(worst, rep.max_drift)
        return StabilityReport(True, (), worst)
