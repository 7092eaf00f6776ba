"""MORT moves as plan text in the exported lifted domain (``domains/mort.pddl``): what ``solve --pddl-plan``
writes for a MORT-native instance, and what ``validate`` reads back.

>>> from mortplan.scenarios import pyramid2d
>>> from mortplan.model.plan import Move
>>> inst = pyramid2d(2, "in-place", seed=0)
>>> mort_actions(inst, [Move("o2", "start", "buffer")])
[('start-to-buffer', ('o-o2',))]
"""

from __future__ import annotations

from collections.abc import Sequence

from ..model.instance import Instance
from ..model.plan import Move
from .export import MOVE_KINDS
from .names import name_map


def mort_actions(instance: Instance, moves: Sequence[Move]) -> list[tuple[str, tuple[str, ...]]]:
    """Each move as the lifted domain's action on the object's PDDL name."""
    names = name_map(instance.ids)
    kind = {v: k for k, v in MOVE_KINDS.items()}
    return [(kind[(m.src, m.dst)], (names.name(m.object),)) for m in moves]
