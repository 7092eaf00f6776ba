"""The checked-in PDDL export of the bundled suite (``problems/pddl``) is what the code makes now.

Regenerate with ``mortplan export-pddl --suite problems -o problems/pddl``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pddl_support import solve_in_process

from mortplan.bench.pddl_suite import export_suite, instance_files
from mortplan.model.io import load_instance

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"
CHECKED_IN = PROBLEMS / "pddl"


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_checked_in_export_is_up_to_date(tmp_path):
    instances, _ = instance_files(PROBLEMS)
    assert instances, "problems/ holds no instance files"
    written, _ = export_suite(PROBLEMS, tmp_path / "pddl")
    assert [p.name for p in written] == [p.stem for p in instances]
    fresh, old = _tree(tmp_path / "pddl"), _tree(CHECKED_IN)
    stale = sorted(set(old) ^ set(fresh)) + sorted(f for f in set(old) & set(fresh) if old[f] != fresh[f])
    assert not stale, (
        f"problems/pddl is out of date ({stale[:3]}...): run mortplan export-pddl --suite problems -o problems/pddl"
    )


@pytest.mark.slow
def test_bundled_suite_optimum_by_fast_downward_opt():
    """fast-downward-opt finds the optimum the suite's own expected results give (problems/optimal.json)."""
    expected = json.loads((PROBLEMS / "optimal.json").read_text())
    instances, _ = instance_files(PROBLEMS)
    assert set(expected) == {p.stem for p in instances}
    for p in instances:
        _, moves = solve_in_process(load_instance(p), "fast-downward-opt", "grounded")
        assert len(moves) == expected[p.stem], p.stem
