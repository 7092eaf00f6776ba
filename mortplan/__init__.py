"""mortplan: optimal and stable multi-layer object rearrangement on a tabletop (MORT).

The names below are imported lazily, so ``import mortplan`` (and ``mortplan --help``)
stay instant; heavy backends load only when chosen.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "solve": "mortplan.api",
    "load_instance": "mortplan.model.io",
    "save_instance": "mortplan.model.io",
    "load_plan": "mortplan.model.io",
    "save_plan": "mortplan.model.io",
    "instance_from_json": "mortplan.model.io",
    "validate": "mortplan.rules",
    "dependencies": "mortplan.graphs",
    "Instance": "mortplan.model.instance",
    "MortObject": "mortplan.model.instance",
    "Loc": "mortplan.model.instance",
    "Pose": "mortplan.model.geometry",
    "Shape": "mortplan.model.geometry",
    "Move": "mortplan.model.plan",
    "PlanResult": "mortplan.model.plan",
    "Status": "mortplan.model.plan",
    "pyramid2d": "mortplan.scenarios",
    "pyramid3d": "mortplan.scenarios",
    "random_pile": "mortplan.scenarios",
    "Stability": "mortplan.model.settings",
    "MortError": "mortplan.errors",
    "InputError": "mortplan.errors",
    "InstanceError": "mortplan.errors",
    "PlanFormatError": "mortplan.errors",
    "UnknownPlannerError": "mortplan.errors",
    "PlannerBug": "mortplan.errors",
    "planner_names": "mortplan.planners.registry",
    "get_planner": "mortplan.planners.registry",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'mortplan' has no attribute {name!r}")
