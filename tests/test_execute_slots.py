"""``execute`` uses the plan's own buffer slots: a plan made with ``--max-buffers K`` gets K."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import mortplan
from mortplan.cli import main
from mortplan.errors import InputError
from mortplan.model.instance import Loc
from mortplan.model.io import save_instance


def _held(moves) -> int:
    """The peak, counted here by replaying who is in the buffer."""
    inside: set[str] = set()
    peak = 0
    for m in moves:
        if m.dst is Loc.BUFFER:
            inside.add(m.object)
        if m.src is Loc.BUFFER:
            inside.discard(m.object)
        peak = max(peak, len(inside))
    return peak


def test_a_capped_plan_is_executed_with_its_cap_of_slots(tmp_path: Path) -> None:
    inst = mortplan.pyramid2d(3, "in-place", seed=0)
    save_instance(inst, tmp_path / "p.json")
    k = 5
    assert main(["solve", str(tmp_path / "p.json"), "--stability", "none", "--max-buffers", str(k),
                 "-o", str(tmp_path / "plan.json")]) == 0
    plan = json.loads((tmp_path / "plan.json").read_text())
    assert plan["stats"]["max_buffers"] == k
    assert main(["execute", str(tmp_path / "p.json"), str(tmp_path / "plan.json"), "-o", str(tmp_path / "run.json")]) == 0
    rep = json.loads((tmp_path / "run.json").read_text())
    moves = mortplan.load_plan(tmp_path / "plan.json").moves
    assert _held(moves) < k  # the cell has more slots than this plan fills
    assert len(rep["buffer_slots"]) == k and rep["running_buffers"] == _held(moves)
    assert len({tuple(s) for s in rep["buffer_slots"]}) == k
    assert all(m["slot"] is None or m["slot"] < _held(moves) for m in rep["moves"])


def test_without_a_cap_one_slot_per_object_held_and_too_few_slots_is_bad_input() -> None:
    inst = mortplan.pyramid2d(3, "in-place", seed=0)
    res = mortplan.solve(inst, backend="greedy", stability="none")
    rep = mortplan.execute(inst, res.moves)
    assert len(rep.slots) == rep.running_buffers == _held(res.moves)
    if _held(res.moves):
        with pytest.raises(InputError, match="slot"):
            mortplan.execute(inst, res.moves, buffer_slots=_held(res.moves) - 1)
