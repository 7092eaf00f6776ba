"""Seeded, deterministic scenario generators (the paper's evaluation setups)."""

from .pyramid import pyramid2d, pyramid3d
from .random_pile import random_pile

LAYOUTS = ("in-place", "disjoint")
SCENARIOS = ("pyramid2d", "pyramid3d", "random-pile")

__all__ = ["pyramid2d", "pyramid3d", "random_pile", "LAYOUTS", "SCENARIOS"]
