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

from ..errors import MortError
from ..model.plan import Move
from .export import PddlTask


class PlanImportError(MortError):
    """An engine's plan names an action or object that the export does not know (an engine fault)."""


def parse_plan(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """Steps of a plan file in the usual ``(action arg ...)`` per line format; ``;`` starts a comment."""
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
        steps.append((parts[0], tuple(parts[1:])))
    return steps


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
