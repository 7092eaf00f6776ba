"""Planners by name: the CLI's choices, ``mortplan list-planners`` and the tests come from here.

Entries are import paths, so a heavy backend (ortools, unified-planning) is imported
only when it is chosen.
"""

from __future__ import annotations

import importlib

from collections.abc import Iterable

from ..errors import MortError, UnknownPlannerError
from .base import Optimality, Planner

#: name -> "module:Class"
PLANNERS: dict[str, str] = {
    "sipp": "mortplan.planners.sipp:SippPlanner",
    "greedy": "mortplan.planners.greedy:GreedyPlanner",
    "naive": "mortplan.planners.naive:NaivePlanner",
    "fast-downward": "mortplan.planners.symbolic:FastDownward",
    "fast-downward-opt": "mortplan.planners.symbolic:FastDownwardOpt",
    "pyperplan": "mortplan.planners.symbolic:Pyperplan",
    "pyperplan-opt": "mortplan.planners.symbolic:PyperplanOpt",
    "symk-opt": "mortplan.planners.symbolic:SymkOpt",
    "symk": "mortplan.planners.symbolic:Symk",
    "lpg": "mortplan.planners.symbolic:Lpg",
    "enhsp": "mortplan.planners.symbolic:Enhsp",
    "enhsp-opt": "mortplan.planners.symbolic:EnhspOpt",
    "tamer": "mortplan.planners.symbolic:Tamer",
}

#: ``up:<engine>`` runs any installed unified-planning one-shot engine (see mortplan.planners.symbolic)
UP_PREFIX = "up:"


def planner_names() -> list[str]:
    return list(PLANNERS)


def get_planner(name: str) -> Planner:
    """Instantiate the planner registered as ``name``, or one given by import path ``module:Class``.

    Import paths let a user (or a test) compare a planner of their own without registering it.
    ``up:<engine>`` (reserved before import paths) is any installed unified-planning one-shot engine.
    """
    if name.startswith(UP_PREFIX) and name not in PLANNERS:
        from .symbolic import SymbolicPlanner

        return SymbolicPlanner(name[len(UP_PREFIX) :])
    if name in PLANNERS:
        path = PLANNERS[name]
    elif name.count(":") == 1 and all(name.split(":")):
        path = name
    else:
        raise UnknownPlannerError(f"unknown backend {name!r}; choose one of: {', '.join(PLANNERS)} (or module:Class)")
    module, cls = path.split(":")
    try:
        obj = getattr(importlib.import_module(module), cls)
    except (ImportError, AttributeError) as e:
        if name in PLANNERS:
            raise
        raise UnknownPlannerError(f"backend {name!r}: cannot import {cls} from {module}: {e}") from None
    if not (isinstance(obj, type) and issubclass(obj, Planner)):
        raise UnknownPlannerError(f"backend {name!r}: {path} is not a mortplan Planner class")
    return obj()


def optimal_planners(names: Iterable[str]) -> list[str]:
    """Those of ``names`` whose planner guarantees optimal plans (:attr:`Planner.optimality`),
    registered ones first in registry order (sipp first), then the others by name. A name that
    does not load (a planner not installed here, a typo in old results) guarantees nothing."""
    order = {n: k for k, n in enumerate(PLANNERS)}
    out = []
    for name in sorted(set(names), key=lambda n: (order.get(n, len(order)), n)):
        try:
            if get_planner(name).optimality is Optimality.OPTIMAL:
                out.append(name)
        except (MortError, ImportError):
            continue
    return out
