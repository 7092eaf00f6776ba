"""Planners by name: the CLI's choices, ``mortplan list-planners`` and the tests come from here.

Entries are import paths, so a heavy backend (ortools, unified-planning) is imported
only when it is chosen.
"""

from __future__ import annotations

import importlib

from ..errors import UnknownPlannerError
from .base import Planner

#: name -> "module:Class"
PLANNERS: dict[str, str] = {
    "sipp": "mortplan.planners.sipp:SippPlanner",
    "greedy": "mortplan.planners.greedy:GreedyPlanner",
    "naive": "mortplan.planners.naive:NaivePlanner",
}


def planner_names() -> list[str]:
    return list(PLANNERS)


def get_planner(name: str) -> Planner:
    """Instantiate the planner registered as ``name``."""
    try:
        path = PLANNERS[name]
    except KeyError:
        raise UnknownPlannerError(f"unknown backend {name!r}; choose one of: {', '.join(PLANNERS)}") from None
    module, cls = path.split(":")
    return getattr(importlib.import_module(module), cls)()
