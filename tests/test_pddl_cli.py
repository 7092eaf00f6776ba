"""``mortplan export-pddl`` and ``mortplan solve --backend fast-downward-opt``, in-process."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from bfs import optimum
from instances import small_random
from pddl_support import WEIRD_IDS, relabel

from mortplan.cli import main
from mortplan.model.io import load_instance, load_plan, save_instance
from mortplan.rules import validate

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def inst_file(tmp_path):
    p = tmp_path / "p.json"
    save_instance(relabel(small_random(5), WEIRD_IDS), p)
    return p


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mortplan: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_export_lifted_by_default(inst_file, tmp_path):
    out = tmp_path / "out"
    assert main(["export-pddl", str(inst_file), "-o", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "problem.pddl"]
    assert (out / "domain.pddl").read_bytes() == (ROOT / "domains" / "mort.pddl").read_bytes()
    assert "(:domain mort)" in (out / "problem.pddl").read_text()


def test_export_grounded(inst_file, tmp_path):
    out = tmp_path / "g"
    assert main(["export-pddl", str(inst_file), "--encoding", "grounded", "-o", str(out)]) == 0
    domain = (out / "domain.pddl").read_text()
    assert "(:requirements :strips :typing)" in domain and "(not (exists" not in domain


def test_export_suite_folder_skips_non_instances(tmp_path, capsys):
    src = tmp_path / "suite"
    src.mkdir()
    for seed in (1, 2):
        save_instance(small_random(seed), src / f"inst{seed}.json")
    (src / "expected.json").write_text(json.dumps({"inst1": 7}))
    out = tmp_path / "out"
    assert main(["export-pddl", "--suite", str(src), "-o", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["inst1", "inst2"]
    assert all((out / d / f).is_file() for d in ("inst1", "inst2") for f in ("domain.pddl", "problem.pddl"))
    assert "skipped" in capsys.readouterr().out and "expected.json" not in {p.name for p in out.iterdir()}


def test_export_suite_by_name(tmp_path):
    out = tmp_path / "quick"
    assert main(["export-pddl", "--suite", "quick", "--encoding", "grounded", "-o", str(out)]) == 0
    dirs = sorted(out.iterdir())
    assert dirs and all((d / "problem.pddl").is_file() for d in dirs)


@pytest.mark.parametrize(
    "args, message",
    [
        (["export-pddl", "-o", "{out}"], "exactly one"),
        (["export-pddl", "{inst}", "--suite", "{tmp}", "-o", "{out}"], "exactly one"),
        (["export-pddl", "{tmp}/missing.json", "-o", "{out}"], "missing.json: no such file"),
        (["export-pddl", "{inst}", "--encoding", "sideways", "-o", "{out}"], "sideways"),
        (["export-pddl", "--suite", "{tmp}/nowhere", "-o", "{out}"], "not a folder of instance files"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(args, message, inst_file, tmp_path, capsys):
    out = tmp_path / "out"
    argv = [a.format(inst=inst_file, tmp=tmp_path, out=out) for a in args]
    assert main(argv) == 2
    assert message in _one_error_line(capsys)
    assert not out.exists()


def test_output_that_is_a_file_is_refused(inst_file, tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("keep me")
    assert main(["export-pddl", str(inst_file), "-o", str(target)]) == 2
    assert "is not a directory" in _one_error_line(capsys)
    assert target.read_text() == "keep me"


def test_one_bad_file_in_a_suite_writes_nothing(tmp_path, capsys):
    src = tmp_path / "suite"
    src.mkdir()
    save_instance(small_random(1), src / "a-good.json")
    (src / "b-bad.json").write_text('{"format": "mort-instance/1", "name": "x", "objects": []}')
    out = tmp_path / "out"
    assert main(["export-pddl", "--suite", str(src), "-o", str(out)]) == 2
    assert "b-bad.json" in _one_error_line(capsys)
    assert not out.exists()


def test_solve_with_fast_downward_opt_writes_a_valid_plan(inst_file, tmp_path, capsys):
    plan = tmp_path / "plan.json"
    rc = main(["solve", str(inst_file), "--backend", "fast-downward-opt", "--time-limit", "60", "-o", str(plan)])
    assert rc == 0, capsys.readouterr()
    res = load_plan(plan)
    inst = load_instance(inst_file)
    assert res.status.value == "optimal" and res.planner == "fast-downward-opt"
    assert validate(inst, res.moves).ok and res.num_moves == optimum(inst)[0]
