"""Helpers for the PDDL tests: instances with hostile ids, in-process engine runs, legal-move sets."""

from __future__ import annotations

import tempfile

from mortplan.graphs import Dependencies
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.plan import Move
from mortplan.pddl.export import export, write_task
from mortplan.pddl.plan_import import import_plan
from mortplan.planners.up_engine import run_engine
from mortplan.rules import move_error

#: ids that break naive PDDL naming: spaces, parentheses, semicolons, non-ASCII, keywords,
#: leading digits and dashes, ids equal but for case, an id that looks like one of our names
WEIRD_IDS = [
    "a b",
    "(x)",
    "semi;colon",
    "Ünïcødé 箱",
    "and",
    "9lives",
    "-dash",
    "Box",
    "box",
    "BOX",
    "o-box",
    "define",
    'quote"\nnewline',
    "?var",
]


def relabel(inst: Instance, ids: list[str]) -> Instance:
    """The same instance with its objects renamed to ``ids`` (in order)."""
    assert len(ids) >= len(inst)
    objs = tuple(MortObject(ids[k], o.shape, o.start, o.goal) for k, o in enumerate(inst.objects))
    return Instance(inst.name + "-weird", objs)


def solve_in_process(inst: Instance, engine: str, encoding: str) -> tuple[str, tuple[Move, ...]]:
    """Run ``engine`` on the export in this process (no child, no time limit): (UP status, moves)."""
    task = export(inst, encoding)
    with tempfile.TemporaryDirectory() as d:
        domain, problem = write_task(task, d)
        res = run_engine(engine, str(domain), str(problem))
    assert "error" not in res, res
    return res["status"], import_plan(task, [(a, tuple(args)) for a, args in res["steps"]])


def legal_moves(deps: Dependencies, state: tuple[Loc, ...]) -> set[tuple[str, Loc, Loc]]:
    """Every move the rules engine allows in ``state``, as (object id, from, to)."""
    out = set()
    for i in range(deps.n):
        for dst in (Loc.GOAL, Loc.BUFFER):
            if move_error(deps, state, i, state[i], dst) is None:
                out.add((deps.instance.objects[i].id, state[i], dst))
    return out
