"""The bundled suite: every instance loads, ``problems/optimal.json`` matches a fresh BFS, the
hand-built members match their definitions, and the package copy matches its ``problems/`` twin.

Regenerate everything with ``python tests/make_problems.py``.
"""

from __future__ import annotations

import json
import os
import tempfile
from importlib import resources
from pathlib import Path

import make_problems
import pytest
from bfs import optimum

from mortplan.cli import main
from mortplan.model.io import instance_to_json, load_instance, write_json_atomic

PROBLEMS = make_problems.PROBLEMS
FILES = sorted(p for p in PROBLEMS.glob("*.json") if p.name != "optimal.json")
OPTIMAL = json.loads((PROBLEMS / "optimal.json").read_text(encoding="utf-8"))
FIX = "run: python tests/make_problems.py"


def test_the_suite_is_complete() -> None:
    assert 10 <= len(FILES) <= 20
    assert sorted(p.stem for p in FILES) == sorted(OPTIMAL), FIX
    names = {i.name for i in make_problems.hand_built()}
    assert {"tower3-reversed", "swap2", "overhang-two-up", "stays-base-swap"} <= names
    assert names <= set(OPTIMAL), FIX
    assert len(OPTIMAL) == len(names) + len(make_problems.GENERATED), FIX


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_bundled_instance_loads_and_round_trips(path: Path) -> None:
    inst = load_instance(path)
    assert inst.name == path.stem
    assert 2 <= len(inst) <= 9  # small enough for the exhaustive BFS
    # saving what was loaded gives the same bytes: the file is in the canonical form
    fd, tmp = tempfile.mkstemp(suffix=".json")
    os.close(fd)
    try:
        write_json_atomic(tmp, instance_to_json(inst))
        assert Path(tmp).read_bytes() == path.read_bytes(), FIX
    finally:
        os.unlink(tmp)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_optimal_table_matches_a_fresh_bfs(path: Path) -> None:
    res = optimum(load_instance(path))
    assert res is not None
    assert OPTIMAL[path.stem] == res[0], FIX


def test_hand_built_members_match_their_definitions() -> None:
    for inst in make_problems.hand_built():
        data = json.loads((PROBLEMS / f"{inst.name}.json").read_text(encoding="utf-8"))
        assert data == instance_to_json(inst), f"{inst.name}: {FIX}"


def test_hand_worked_optima() -> None:
    """The optima worked out by hand in tests/make_problems.py's comments (the tower: paper notes, 6)."""
    assert {
        k: OPTIMAL[k]
        for k in (
            "tower3-reversed",
            "swap2",
            "overhang-two-up",
            "overhang-covers-start",
            "stays-base-swap",
            "prisms-turned",
        )
    } == {
        "tower3-reversed": 6,
        "swap2": 3,
        "overhang-two-up": 3,
        "overhang-covers-start": 2,
        "stays-base-swap": 3,
        "prisms-turned": 4,
    }


def test_package_copy_is_identical() -> None:
    shipped = sorted(p.name for p in make_problems.PACKAGE_PROBLEMS.glob("*.json"))
    assert shipped == sorted(f"{n}.json" for n in make_problems.PACKAGED), FIX
    for name in make_problems.PACKAGED:
        packaged = resources.files("mortplan") / "data" / "problems" / f"{name}.json"
        assert packaged.read_bytes() == (PROBLEMS / f"{name}.json").read_bytes(), FIX


def test_package_copy_solves_from_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (name,) = make_problems.PACKAGED
    path = make_problems.PACKAGE_PROBLEMS / f"{name}.json"
    plan = tmp_path / "plan.json"
    assert main(["solve", str(path), "--backend", "naive", "-o", str(plan)]) == 0
    assert main(["validate", str(path), str(plan)]) == 0
    assert capsys.readouterr().out.endswith(f"{plan}: plan is legal and solves the instance\n")
