"""Unavoidable arrangements: groups of objects that every plan must leave standing alone.

A generalised cut of the stability loop. When an arrangement is unstable because one group
of touching objects G cannot stand, the question is whether *every* plan must pass through
an arrangement in which G stands exactly like that, touching nothing else. Two cases are
decided from the dependency relations alone:

* **start side** (every object of G at its start): each pose that touches a start pose of
  G is either the start of an object that lies over every object of G at start (it has to
  leave before any of G can be picked), or the goal of an object whose goal is blocked by
  some start of G (it cannot be placed while that object still stands there). Then, just
  before the first object of G is picked, G stands alone.
* **goal side** (every object of G at its goal): each pose that touches a goal pose of G is
  either the goal of an object that lies over every object of G at goal (it is placed only
  after all of G), or the start of an object that blocks the goal of some object of G (it
  has left before that one is placed). Then, just after the last object of G is placed, G
  stands alone.

Objects whose start is their goal are left out (their one pose is both, and they may or may
not move), so such groups are never called unavoidable. The goal-blocked conditions are the
safe-placement rule (:meth:`mortplan.graphs.Dependencies.safe_to_place`), which holds in every
plan of the class the SIPP proof covers (docs/algorithms.md); the start-side "lies over"
condition holds in every legal plan. If G alone is unstable, no such plan exists: the loop
answers ``infeasible`` at once instead of excluding one buffer set after another.

It rests on one physical assumption, exact for the static checker (its verdict is the
conjunction of per-group verdicts) and what pybullet does with bodies at rest: objects that do
not touch cannot hold each other up.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..graphs import Dependencies
from ..model.instance import Loc
from .base import StabilityChecker, table_key
from .static import StaticChecker

Node = tuple[int, Loc]


def _touching(static: StaticChecker, deps: Dependencies, group: Iterable[Node]) -> set[Node]:
    """Every pose of another object that makes contact with a pose of ``group``."""
    table = static.contact_table(deps.instance)
    members = {i for i, _ in group}
    out: set[Node] = set()
    for u in group:
        for v, _ in table.neighbours(u):
            if v[0] not in members:
                out.add(v)
    return out


def unavoidable(deps: Dependencies, static: StaticChecker, group: frozenset[Node]) -> bool:
    """Whether every plan of the covered class passes through an arrangement in which
    ``group`` (objects at a pose each) stands alone: touching nothing else (module docstring)."""
    objs = deps.instance.objects
    ids = {i for i, _ in group}
    if not group or any(objs[i].same_pose for i in ids):
        return False
    locs = {loc for _, loc in group}
    if len(locs) != 1:
        return False
    side = locs.pop()
    start_above = deps.start_below  # start_below[j]: everything j lies over at start, transitively
    for j, loc in _touching(static, deps, group):
        if objs[j].same_pose:
            return False
        if side is Loc.START:
            ok = ids <= start_above[j] if loc is Loc.START else any(g in deps.blockers[j] for g in ids)
        else:
            ok = ids <= deps.goal_below[j] if loc is Loc.GOAL else any(j in deps.blockers[g] for g in ids)
        if not ok:
            return False
    return True


def exposed_failure(
    deps: Dependencies, checker: StabilityChecker, static: StaticChecker, state: tuple[Loc, ...]
) -> str | None:
    """For an unstable ``state``: a one-line reason why no plan can be stable, when one of its
    failing groups is unavoidable and unstable on its own (asked of ``checker``); else None."""
    inst = deps.instance
    items = tuple(sorted(table_key(inst, ((i, loc) for i, loc in enumerate(state) if loc is not Loc.BUFFER))))
    placed = [inst.objects[i].placed(loc) for i, loc in items]
    eq, _ = static.equilibrium_of(placed, inst, items)
    for bodies, ok, _, _ in eq.groups:
        if ok:
            continue
        group = frozenset(items[k] for k in bodies)
        if not unavoidable(deps, static, group):
            continue
        if checker.check_table(inst, group).stable:
            continue  # the checker holds it up on its own: nothing proven
        side = next(iter(group))[1].value
        names = ", ".join(repr(inst.objects[i].id) for i, _ in sorted(group))
        at = f" at tilt {checker.tilt:g} degrees" if checker.tilt else ""
        return (
            f"every plan leaves {names} standing alone at their {side}s, and that is unstable{at} ({checker.name})"
        )
    return None
