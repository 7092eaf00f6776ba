"""Write a MORT instance as PDDL, in one of two encodings (docs/pddl.md says why both follow the rule book).

* ``lifted``: the one domain ``mortplan/data/mort.pddl`` (checked in as ``domains/mort.pddl``)
  with quantified negative preconditions; the problem file holds the blocks, where each is at
  first, and the static geometry as facts.
* ``grounded``: a per-instance STRIPS domain, positive preconditions only (``off-start`` and
  ``off-goal`` complement ``at-start`` and ``at-goal``), unit costs, one action per object and
  move kind, so optimal planners (Fast Downward A* with LM-cut, pyperplan) can run it.

Every static relation comes from :class:`mortplan.graphs.Dependencies`, the one rule book in
code; nothing here asks the geometry about pairs of objects. In both encodings an object whose
start pose equals its goal pose starts at its goal, as in :meth:`Dependencies.initial_locs`.
Output is ASCII and deterministic: the same instance always gives the same bytes.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType

from ..errors import InputError
from ..graphs import Dependencies, dependencies
from ..model.instance import Instance, Loc
from .names import NameMap, name_map, slug

ENCODINGS = ("lifted", "grounded")
LIFTED_DOMAIN = "mort"

#: action (schema) name -> (source, destination); the four MORT moves
MOVE_KINDS: dict[str, tuple[Loc, Loc]] = {
    "start-to-buffer": (Loc.START, Loc.BUFFER),
    "start-to-goal": (Loc.START, Loc.GOAL),
    "buffer-to-goal": (Loc.BUFFER, Loc.GOAL),
    "goal-to-buffer": (Loc.GOAL, Loc.BUFFER),
}

#: lifted static predicates in domain order: name -> how to list its (a, b) pairs from Dependencies
_STATIC = (
    "start-over-start",
    "goal-over-start",
    "start-over-goal",
    "goal-over-goal",
    "start-collides-goal",
    "goal-rests-on",
)


@dataclass(frozen=True)
class ActionMeaning:
    """What one PDDL action stands for: a move of ``object`` (None: the action's one argument)."""

    object: str | None
    src: Loc
    dst: Loc


@dataclass(frozen=True)
class PddlTask:
    """One exported instance: domain and problem text, the name map, and what each action means."""

    instance: str
    encoding: str
    domain: str
    problem: str
    names: NameMap
    actions: Mapping[str, ActionMeaning]


def lifted_domain() -> str:
    """The text of the lifted domain, shipped as package data (``mortplan/data/mort.pddl``)."""
    return resources.files("mortplan").joinpath("data/mort.pddl").read_text(encoding="utf-8")


def static_facts(deps: Dependencies) -> dict[str, list[tuple[int, int]]]:
    """Every static relation of the lifted encoding as (a, b) index pairs, sorted, never a == b.

    ``start-over-start a b``: a's start lies over b's start; ``goal-over-start a b``: a's goal
    over b's start; ``start-over-goal a b``: a's start over b's goal; ``goal-over-goal a b``:
    a's goal over b's goal; ``start-collides-goal a b``: a's start volume collides with b's goal
    volume; ``goal-rests-on a b``: a's goal rests on b's goal.
    """
    n = deps.n
    out: dict[str, set[tuple[int, int]]] = {p: set() for p in _STATIC}
    for b in range(n):
        out["start-over-start"].update((a, b) for a in deps.over(b, Loc.START, Loc.START))
        out["goal-over-start"].update((a, b) for a in deps.over(b, Loc.START, Loc.GOAL))
        out["start-over-goal"].update((a, b) for a in deps.over(b, Loc.GOAL, Loc.START))
        out["goal-over-goal"].update((a, b) for a in deps.over(b, Loc.GOAL, Loc.GOAL))
        out["start-collides-goal"].update((a, b) for a in deps.goal_collides_start[b])
        out["goal-rests-on"].update((b, k) for k in deps.goal_supports[b] if k != b)
    return {p: sorted(pairs) for p, pairs in out.items()}


def _header(inst: Instance, encoding: str, names: NameMap, what: str, deps: Dependencies | None = None) -> list[str]:
    lines = [
        f"; MORT instance {json.dumps(inst.name)}, {len(inst)} objects: {what} ({encoding} encoding, made by mortplan)",
    ]
    if deps is not None and deps.robot is not None:
        # access pairs are written as the "over" relations they act like (docs/format.md, "Access")
        lines.append(f"; with the arm's access: {deps.robot} ({len(deps.access)} access pairs among the over facts)")
    lines.append("; PDDL name = object id:")
    lines += [f";   {names.name(o.id)} = {json.dumps(o.id)}" for o in inst.objects]
    return lines


def _lifted(inst: Instance, deps: Dependencies, names: NameMap) -> tuple[str, str]:
    pn = [names.name(o.id) for o in inst.objects]
    lines = _header(inst, "lifted", names, "problem", deps)
    lines += [f"(define (problem {_problem_name(inst)})", f"  (:domain {LIFTED_DOMAIN})", "  (:objects"]
    lines += [f"    {p} - block" for p in pn]
    lines += ["  )", "  (:init"]
    for k, loc in enumerate(deps.initial_locs()):
        lines.append(f"    ({_LOC_ATOM[loc]} {pn[k]})")
    for pred, pairs in static_facts(deps).items():
        lines += [f"    ({pred} {pn[a]} {pn[b]})" for a, b in pairs]
    lines += ["  )", "  (:goal (and"]
    lines += [f"    (at-goal {p})" for p in pn]
    lines += ["  ))", ")", ""]
    return lifted_domain(), "\n".join(lines)


_LOC_ATOM = {Loc.START: "at-start", Loc.GOAL: "at-goal", Loc.BUFFER: "in-buffer"}
_OFF_ATOM = {Loc.START: "off-start", Loc.GOAL: "off-goal"}


def _problem_name(inst: Instance) -> str:
    return "mort-" + slug(inst.name, 60)


def grounded_preconditions(deps: Dependencies, i: int, src: Loc, dst: Loc) -> list[tuple[str, int]]:
    """The positive preconditions (atom, object index) of moving object i from ``src`` to ``dst``.

    Conditions on an object that is never at its start (it starts at its goal) are dropped:
    ``off-start`` always holds for it.
    """
    at_start = [loc is Loc.START for loc in deps.initial_locs()]
    conds: set[tuple[str, int]] = {(_LOC_ATOM[src], i)}

    def off_start(js):
        conds.update(("off-start", j) for j in js if at_start[j])

    if src is not Loc.BUFFER:  # pick: nothing on the table over i's current pose
        off_start(deps.over(i, src, Loc.START))
        conds.update(("off-goal", j) for j in deps.over(i, src, Loc.GOAL))
    if dst is Loc.GOAL:  # place: nothing in the way of i's goal, everything under it at its goal
        off_start(deps.goal_collides_start[i])
        off_start(deps.over(i, Loc.GOAL, Loc.START))
        conds.update(("off-goal", j) for j in deps.over(i, Loc.GOAL, Loc.GOAL))
        conds.update(("at-goal", k) for k in deps.goal_supports[i] if k != i)
    order = {"at-start": 0, "in-buffer": 1, "at-goal": 2, "off-start": 3, "off-goal": 4}
    return sorted(conds, key=lambda c: (c[1] != i, order[c[0]], c[1]))


def _effects(src: Loc, dst: Loc) -> list[tuple[bool, str]]:
    eff = [(False, _LOC_ATOM[src])]
    if src in _OFF_ATOM:
        eff.append((True, _OFF_ATOM[src]))
    eff.append((True, _LOC_ATOM[dst]))
    if dst in _OFF_ATOM:
        eff.append((False, _OFF_ATOM[dst]))
    return eff


def _grounded(inst: Instance, deps: Dependencies, names: NameMap) -> tuple[str, str, dict[str, ActionMeaning]]:
    objs = inst.objects
    pn = [names.name(o.id) for o in objs]
    init = deps.initial_locs()
    d = _header(inst, "grounded", names, "domain", deps)
    d += [
        f"(define (domain mort-grounded-{slug(inst.name, 60)})",
        "  (:requirements :strips :typing)",
        "  (:types block)",
        "  (:constants",
    ]
    d += [f"    {p} - block" for p in pn]
    d += [
        "  )",
        "  (:predicates",
        "    (at-start ?b - block)",
        "    (off-start ?b - block)",
        "    (at-goal ?b - block)",
        "    (off-goal ?b - block)",
        "    (in-buffer ?b - block)",
        "  )",
    ]
    actions: dict[str, ActionMeaning] = {}
    for i, o in enumerate(objs):
        for kind, (src, dst) in MOVE_KINDS.items():
            if src is Loc.START and init[i] is not Loc.START:
                continue  # it starts at its goal: there is no start pose to leave
            name = f"{kind}-{pn[i]}"
            actions[name] = ActionMeaning(o.id, src, dst)
            pre = " ".join(f"({atom} {pn[j]})" for atom, j in grounded_preconditions(deps, i, src, dst))
            eff = " ".join(f"({a} {pn[i]})" if add else f"(not ({a} {pn[i]}))" for add, a in _effects(src, dst))
            d += [
                f"  (:action {name}",
                "    :parameters ()",
                f"    :precondition (and {pre})",
                f"    :effect (and {eff}))",
            ]
    d += [")", ""]
    p = _header(inst, "grounded", names, "problem", deps)
    p += [f"(define (problem {_problem_name(inst)})", f"  (:domain mort-grounded-{slug(inst.name, 60)})", "  (:init"]
    for k, loc in enumerate(init):
        p.append(f"    ({_LOC_ATOM[loc]} {pn[k]})")
        if loc is Loc.START:
            p.append(f"    (off-goal {pn[k]})")
    p += ["  )", "  (:goal (and"]
    p += [f"    (at-goal {x})" for x in pn]
    p += ["  ))", ")", ""]
    return "\n".join(d), "\n".join(p), actions


def export(instance: Instance, encoding: str = "lifted", deps: Dependencies | None = None) -> PddlTask:
    """Encode ``instance`` as PDDL (``encoding`` is ``"lifted"`` or ``"grounded"``)."""
    if encoding not in ENCODINGS:
        raise InputError(f"PDDL encoding: expected one of {', '.join(ENCODINGS)}, got {encoding!r}")
    deps = deps or dependencies(instance)
    names = name_map(instance.ids)
    if encoding == "lifted":
        domain, problem = _lifted(instance, deps, names)
        actions = {k: ActionMeaning(None, s, t) for k, (s, t) in MOVE_KINDS.items()}
    else:
        domain, problem, actions = _grounded(instance, deps, names)
    return PddlTask(instance.name, encoding, domain, problem, names, MappingProxyType(actions))


def write_task(task: PddlTask, directory: str | os.PathLike[str]) -> tuple[Path, Path]:
    """Write ``directory/domain.pddl`` and ``directory/problem.pddl``; a reader never sees half a file."""
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    staged = []
    try:
        for fname, text in (("domain.pddl", task.domain), ("problem.pddl", task.problem)):
            fd, tmp = tempfile.mkstemp(dir=out, prefix=f".{fname}.", suffix=".tmp")
            staged.append(tmp)
            with os.fdopen(fd, "w", encoding="ascii", newline="\n") as f:
                f.write(text)
        for tmp, fname in zip(staged, ("domain.pddl", "problem.pddl")):
            os.replace(tmp, out / fname)
    finally:
        for tmp in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return out / "domain.pddl", out / "problem.pddl"
