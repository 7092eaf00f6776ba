"""The stability interface every checker implements, with the shared cache and counters.

A checker answers one question: do the objects on the table, at their poses, stand
still? A *state* is the rules engine's tuple of :class:`~mortplan.model.instance.Loc`,
one per object: objects at START or GOAL are on the table at that pose, objects in
the BUFFER are absent. Verdicts are cached per instance under the set of
``(object index, loc)`` on the table (an object whose start pose is its goal pose
counts as one pose), since the plans a planner tries share most of their prefixes.

Use a checker as a context manager so that its resources (a pybullet client) are
released::

    with make_checker("static") as chk:
        report = chk.check(instance, state)

A measurement that needs to see what checkers do inside a solve (which arrangements are
judged, which go to pybullet, every simulation) registers an observer with
:func:`observing`; the checkers tell it a :class:`CheckEvent` at each of those points and
behave exactly as without it.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from ..model.geometry import Placed
from ..model.instance import Instance, Loc, Node, State

if TYPE_CHECKING:
    from typing_extensions import Self

__all__ = ["CheckEvent", "StabilityChecker", "StabilityReport", "State", "TableKey", "notify", "observing", "table_key"]

#: the cache key: which objects stand on the table, and where
TableKey = frozenset[Node]


@dataclass(frozen=True, slots=True)
class StabilityReport:
    """A checker's verdict on one arrangement.

    ``moved`` holds the ids of the objects that moved (pybullet: drifted more than the
    threshold; static: every object of a group of touching objects with no equilibrium);
    ``max_drift`` is the largest simulated displacement (0.0 from the static checker);
    ``margin`` is the static LP's support margin in [0, 1] when it was computed.
    """

    stable: bool
    moved: tuple[str, ...] = ()
    max_drift: float = 0.0
    margin: float | None = None


@dataclass(frozen=True, slots=True)
class CheckEvent:
    """One thing a checker did, as an observer (:func:`observing`) is told it.

    ``kind`` is one of

    * ``"judged"``: an arrangement judged (cache hits excluded): ``placed``, ``report``,
      ``seconds``, and ``instance`` and ``items`` for cached queries;
    * ``"certify"``: the margin checker's static half asked about an arrangement:
      ``report.stable`` is whether it certified it;
    * ``"confirmed"``: the margin checker sent an arrangement to its pybullet referees:
      ``report`` is their verdict, ``seconds`` their time;
    * ``"simulated"``: one pybullet simulation: ``placed``, ``gravity``, ``fixed`` (the indices
      of immovable bodies).
    """

    kind: str
    checker: StabilityChecker
    instance: Instance | None = None
    items: tuple[tuple[int, Loc], ...] | None = None
    placed: tuple[Placed, ...] = ()
    report: StabilityReport | None = None
    seconds: float = 0.0
    gravity: tuple[float, float, float] | None = None
    fixed: frozenset[int] = frozenset()


#: what :func:`observing` registered; empty unless a measurement is watching
_OBSERVERS: list[Callable[[CheckEvent], None]] = []


@contextmanager
def observing(observer: Callable[[CheckEvent], None]) -> Iterator[None]:
    """While open, every checker of this process tells ``observer`` each :class:`CheckEvent`.

    For measurements (the scripts under ``benchmarks/``, tests): the verdicts do not change.
    """
    _OBSERVERS.append(observer)
    try:
        yield
    finally:
        _OBSERVERS.remove(observer)


def notify(event_kind: str, checker: StabilityChecker, **fields: Any) -> None:
    """Tell every observer (cheap when there is none: checkers call it on hot paths)."""
    if _OBSERVERS:
        event = CheckEvent(event_kind, checker, **fields)
        for observer in tuple(_OBSERVERS):
            observer(event)


class StabilityChecker(ABC):
    """Base class of the checkers: caching, counters and the context manager.

    Subclasses implement :meth:`_judge` on a list of placed objects. Counters:
    ``checks`` (arrangements judged, cache hits excluded), ``cache_hits`` and
    ``time_s`` (seconds spent judging, cache look-ups excluded).
    """

    name: ClassVar[str]
    #: degrees of tilt the checker asks about (mortplan.physics.tilt); subclasses set it
    tilt: float = 0.0

    def __init__(self) -> None:
        self.checks = 0
        self.cache_hits = 0
        self.time_s = 0.0
        self._caches: dict[int, tuple[Instance, dict[TableKey, StabilityReport]]] = {}

    # --- the public queries -------------------------------------------------------------

    def check(self, instance: Instance, state: Sequence[Loc]) -> StabilityReport:
        """Judge the arrangement of ``state`` (one Loc per object of ``instance``)."""
        if len(state) != len(instance):
            raise ValueError(f"state has {len(state)} entries, instance {instance.name!r} has {len(instance)} objects")
        return self.check_table(instance, ((i, loc) for i, loc in enumerate(state) if loc is not Loc.BUFFER))

    def is_stable(self, instance: Instance, state: Sequence[Loc]) -> bool:
        """``check(instance, state).stable``."""
        return self.check(instance, state).stable

    def check_table(self, instance: Instance, table: Iterable[tuple[int, Loc]]) -> StabilityReport:
        """Judge the objects ``(index, START|GOAL)`` of ``table``; everything else is off the table."""
        key = table_key(instance, table)
        cache = self._cache_for(instance)
        hit = cache.get(key)
        if hit is not None:
            self.cache_hits += 1
            return hit
        items = sorted(key, key=lambda t: t[0])
        objs = instance.objects
        report = self._timed(
            [objs[i].placed(loc) for i, loc in items], [objs[i].id for i, _ in items], instance, tuple(items)
        )
        cache[key] = report
        return report

    def check_placed(self, placed: Sequence[Placed], ids: Sequence[str] | None = None) -> StabilityReport:
        """Judge a bare list of placed objects (not cached; ids default to their positions)."""
        names = list(ids) if ids is not None else [str(k) for k in range(len(placed))]
        if len(names) != len(placed):
            raise ValueError(f"{len(names)} ids for {len(placed)} objects")
        return self._timed(list(placed), names, None, None)

    def cheap_verdict(self, instance: Instance, state: Sequence[Loc]) -> bool | None:
        """The verdict on ``state`` when it is cached or costs no simulation, else None.

        A search asks this to try first the arrangements it can accept cheaply
        (:mod:`mortplan.planners.sipp.schedule`); it never changes what :meth:`check` says.
        """
        key = table_key(instance, ((i, loc) for i, loc in enumerate(state) if loc is not Loc.BUFFER))
        hit = self._cache_for(instance).get(key)
        if hit is not None:
            return hit.stable
        items = tuple(sorted(key, key=lambda t: t[0]))
        return self._cheap(instance, items)

    def cached(self, instance: Instance, key: TableKey) -> StabilityReport | None:
        """The verdict this checker holds for the arrangement ``key`` (:func:`table_key`), or None."""
        return self._cache_for(instance).get(key)

    def _cheap(self, instance: Instance, items: tuple[tuple[int, Loc], ...]) -> bool | None:
        """Subclasses whose verdict is sometimes cheap: that verdict, or None (the default)."""
        return None

    @property
    def stats(self) -> dict[str, Any]:
        """The counters as a dict (for plan stats and benchmarks)."""
        return {"checker": self.name, "checks": self.checks, "cache_hits": self.cache_hits, "time_s": self.time_s}

    # --- resources --------------------------------------------------------------------

    def close(self) -> None:
        """Release resources; the default checker holds none."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- for subclasses ---------------------------------------------------------------

    @abstractmethod
    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        """The verdict on ``placed``. ``instance`` and ``items`` (the (index, loc) of each
        placed object) are given for cached queries so that a subclass may keep its own
        per-instance precomputation; they are None for :meth:`check_placed`."""

    def _timed(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        t0 = time.perf_counter()
        try:
            report = self._judge(placed, ids, instance, items)
        finally:
            self.checks += 1
            took = time.perf_counter() - t0
            self.time_s += took
        if _OBSERVERS:
            notify("judged", self, instance=instance, items=items, placed=tuple(placed), report=report, seconds=took)
        return report

    def _cache_for(self, instance: Instance) -> dict[TableKey, StabilityReport]:
        entry = self._caches.get(id(instance))
        if entry is None or entry[0] is not instance:
            entry = (instance, {})
            self._caches[id(instance)] = entry  # the stored instance keeps its id from being reused
        return entry[1]


def table_key(instance: Instance, table: Iterable[tuple[int, Loc]]) -> TableKey:
    """The cache key of an arrangement: (index, loc) on the table, start == goal counted as goal."""
    objs = instance.objects
    out: dict[int, Loc] = {}
    for i, loc in table:
        if loc is Loc.BUFFER:
            raise ValueError(f"object {objs[i].id!r}: the buffer is not a table pose")
        if i in out:
            raise ValueError(f"object {objs[i].id!r} is on the table twice")
        out[i] = Loc.GOAL if loc is Loc.START and objs[i].same_pose else loc
    return frozenset(out.items())
