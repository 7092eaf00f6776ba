"""Bring an engine's plan back as MORT moves, through the export's action table and reverse name map.

A plan step is an action name and its arguments, as an engine reports it: ``("start-to-goal",
("o-b3",))`` for the lifted encoding, ``("start-to-goal-o-b3", ())`` for the grounded one.
Names are compared case-insensitively, as PDDL does. The moves still have to pass the shared
validator; this module only translates.

>>> from mortplan.scenarios import pyramid2d
>>> from mortplan.pddl.export import export
>>> inst = pyramid2d(2, "in-place", seed=0)
>>> task = export(inst, "lifted")
>>> steps = parse_plan("(start-to-buffer o-o2) ; a comment\\n; cost = 1 (unit cost)\\n")
>>> [str(m) for m in import_plan(task, steps)]
['o2: start -> buffer']
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..errors import InputError, MortError, PlanImportError, PlanTextError
from ..model.instance import Instance
from ..model.plan import Move
from .export import PddlTask, export


def parse_plan_lines(text: str) -> list[tuple[int, str, tuple[str, ...]]]:
    """(line number, action, args) for each step of a plan in ``(action arg ...)`` per line format.

    ``;`` starts a comment (Fast Downward's ``sas_plan`` ends with ``; cost = N (unit cost)``).
    Raises :class:`PlanImportError` naming the line of anything else.
    """
    steps = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        if not (line.startswith("(") and line.endswith(")")):
            raise PlanImportError(f"plan line {lineno}: expected '(action arg ...)', got {raw.strip()!r}")
        parts = line[1:-1].split()
        if not parts:
            raise PlanImportError(f"plan line {lineno}: empty action")
        steps.append((lineno, parts[0], tuple(parts[1:])))
    return steps


def parse_plan(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """Steps of a plan file in the usual ``(action arg ...)`` per line format; ``;`` starts a comment."""
    return [(a, args) for _, a, args in parse_plan_lines(text)]


@dataclass(frozen=True)
class TextPlan:
    """The moves of a plan file, and the 1-based line each came from."""

    moves: tuple[Move, ...]
    lines: tuple[int, ...]


def read_plan_text(instance: Instance, text: str, source: str = "<plan>") -> TextPlan:
    """The MORT moves of a planner's plan file for ``instance``, in either encoding's action names.

    Names go through the export's action table and reverse name map, compared case-insensitively;
    lifted (``(start-to-goal o-b3)``) and grounded (``(start-to-goal-o-b3)``) steps may even mix.
    An unknown action or object, or a line that is not a step, raises :class:`PlanTextError`
    naming ``source``, the line and the name.
    """
    try:
        steps = parse_plan_lines(text)
    except PlanImportError as e:
        raise PlanTextError(f"{source}: {str(e).removeprefix('plan ')}") from None
    if not steps:
        return TextPlan((), ())
    tasks = (export(instance, "lifted"), export(instance, "grounded"))
    known = [{k.lower() for k in t.actions} for t in tasks]
    moves, lines = [], []
    for lineno, name, args in steps:
        for task, names in zip(tasks, known, strict=True):
            if name.lower() in names:
                try:
                    (move,) = import_plan(task, [(name, args)])
                except PlanImportError as e:
                    detail = str(e).split(": ", 1)[1]
                    raise PlanTextError(f"{source}: line {lineno}: {detail}") from None
                break
        else:
            raise PlanTextError(
                f"{source}: line {lineno}: unknown action {name!r} (neither a MORT move nor a grounded "
                f"action of {instance.name!r})"
            )
        moves.append(move)
        lines.append(lineno)
    return TextPlan(tuple(moves), tuple(lines))


def import_plan(task: PddlTask, steps: Iterable[tuple[str, Sequence[str]]]) -> tuple[Move, ...]:
    """The MORT moves the plan ``steps`` of ``task`` stand for."""
    actions = {k.lower(): v for k, v in task.actions.items()}
    moves = []
    for k, (name, args) in enumerate(steps):
        where = f"plan step {k + 1} ({name}{''.join(' ' + a for a in args)})"
        meaning = actions.get(name.lower())
        if meaning is None:
            raise PlanImportError(f"{where}: no such action in the {task.encoding} encoding of {task.instance!r}")
        if meaning.object is None:
            if len(args) != 1:
                raise PlanImportError(f"{where}: expected one object argument, got {len(args)}")
            try:
                oid = task.names.object_id(args[0])
            except KeyError:
                raise PlanImportError(f"{where}: no object is called {args[0]!r}") from None
        else:
            if args:
                raise PlanImportError(f"{where}: expected no arguments, got {len(args)}")
            oid = meaning.object
        moves.append(Move(oid, meaning.src, meaning.dst))
    return tuple(moves)
