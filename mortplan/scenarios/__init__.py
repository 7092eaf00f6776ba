"""Seeded, deterministic scenario generators (the paper's evaluation setups)."""

from ..model.instance import Instance
from .naming import LAYOUTS, SCENARIOS, SIZE_KEY, describe, scenario_name
from .pyramid import pyramid2d, pyramid3d
from .random_pile import random_pile

__all__ = [
    "pyramid2d",
    "pyramid3d",
    "random_pile",
    "generate",
    "scenario_name",
    "describe",
    "LAYOUTS",
    "SCENARIOS",
    "SIZE_KEY",
]


def generate(scenario: str, size: int, layout: str, seed: int) -> Instance:
    """The instance of ``scenario`` (one of :data:`SCENARIOS`) with ``size`` layers or objects."""
    make = {"pyramid2d": pyramid2d, "pyramid3d": pyramid3d, "random-pile": random_pile}[scenario]
    return make(size, layout, seed)
