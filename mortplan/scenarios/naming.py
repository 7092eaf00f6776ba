"""Scenario names: what each generator calls its instances, and reading them back.

A generated instance's name carries its scenario, size, layout and seed
(``pyramid2d-m3-in-place-s0``, ``random-pile-n40-disjoint-s7``), so a folder of instance
files keeps its metadata. The paper code's converted piles (``upstream-rp40-5-inplace``) are
read as random piles.

>>> scenario_name("pyramid3d", 4, "disjoint", 2)
'pyramid3d-m4-disjoint-s2'
"""

from __future__ import annotations

import re

from ..model.instance import Instance, infer_layout

SCENARIOS = ("pyramid2d", "pyramid3d", "random-pile")
LAYOUTS = ("in-place", "disjoint")
#: what a scenario's size is called on the command line and in suites
SIZE_KEY = {"pyramid2d": "layers", "pyramid3d": "layers", "random-pile": "objects"}


def scenario_name(scenario: str, size: int, layout: str, seed: int) -> str:
    """The name :func:`mortplan.scenarios.generate` gives, known without generating (``m`` layers, ``n`` objects)."""
    tag = "n" if SIZE_KEY[scenario] == "objects" else "m"
    return f"{scenario}-{tag}{size}-{layout}-s{seed}"


_PATTERNS = (
    (re.compile(r"^(pyramid2d|pyramid3d)-m\d+-(in-place|disjoint)-s(\d+)$"), None),
    (re.compile(r"^(random-pile)-n\d+-(in-place|disjoint)-s(\d+)$"), None),
    (re.compile(r"^upstream-rp\d+-(\d+)-(inplace|disjoint)$"), "random-pile"),
)


def describe(instance: Instance) -> tuple[str, str, int | None]:
    """(scenario, layout, seed) of an instance, from its name when it is a known pattern.

    Otherwise the scenario is ``custom``, the seed unknown and the layout read off the geometry.
    """
    for pattern, scenario in _PATTERNS:
        m = pattern.match(instance.name)
        if m is None:
            continue
        if scenario is None:
            return m.group(1), m.group(2), int(m.group(3))
        return scenario, "in-place" if m.group(2) == "inplace" else "disjoint", int(m.group(1))
    return "custom", infer_layout(instance), None
