"""The CLI in-process: exit codes 0 / 1 / 2, what solve -o writes, validate's verdicts, help examples."""

from __future__ import annotations

import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mortplan.cli import EXAMPLES, main
from mortplan.model.io import load_plan
from mortplan.planners.registry import PLANNERS

DATA = Path(__file__).parent / "data" / "valid"
PLAN_KEYS = {"format", "instance", "planner", "status", "moves", "stats"}


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    shutil.copy(DATA / "two-blocks.json", tmp_path / "two.json")
    # a 3-block tower reversed onto itself, the middle block keeping its pose
    (tmp_path / "tower.json").write_text(
        json.dumps(
            {
                "format": "mort-instance/1",
                "name": "tower",
                "objects": [
                    {"id": "a", "size": [1, 1, 1], "start": [0, 0, 0.5, 0], "goal": [0, 0, 2.5, 0]},
                    {"id": "b", "size": [1, 1, 1], "start": [0, 0, 1.5, 0], "goal": [0, 0, 1.5, 0]},
                    {"id": "c", "size": [1, 1, 1], "start": [0, 0, 2.5, 0], "goal": [0, 0, 0.5, 0]},
                ],
            }
        )
    )
    return tmp_path


def _plan_file(path: Path, moves: list[tuple[str, str, str]], instance: str = "tower") -> None:
    path.write_text(
        json.dumps(
            {
                "format": "mort-plan/1",
                "instance": instance,
                "planner": "hand",
                "status": "feasible",
                "moves": [{"object": o, "from": a, "to": b} for o, a, b in moves],
            }
        )
    )


# --- solve ------------------------------------------------------------------------------------


def test_solve_naive_writes_the_plan(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", "tower.json", "--backend", "naive", "-o", "plan.json"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("tower: naive, status feasible, moves 6, buffer moves 3, time ")
    assert out.endswith("wrote plan.json\n")
    data = json.loads((work / "plan.json").read_text())
    assert set(data) == PLAN_KEYS
    assert (data["format"], data["instance"], data["planner"], data["status"]) == (
        "mort-plan/1",
        "tower",
        "naive",
        "feasible",
    )
    # top-down to the buffer (c, then b, then a), then bottom-up to the goals (c, b, a)
    assert data["moves"] == [
        {"object": "c", "from": "start", "to": "buffer"},
        {"object": "b", "from": "goal", "to": "buffer"},
        {"object": "a", "from": "start", "to": "buffer"},
        {"object": "c", "from": "buffer", "to": "goal"},
        {"object": "b", "from": "buffer", "to": "goal"},
        {"object": "a", "from": "buffer", "to": "goal"},
    ]
    assert data["stats"]["moves"] == 6 and data["stats"]["buffer_moves"] == 3
    assert data["stats"]["time_s"] >= 0
    assert main(["validate", "tower.json", "plan.json"]) == 0
    assert capsys.readouterr().out == "plan.json: plan is legal and solves the instance\n"


def test_solve_without_output_writes_nothing(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = sorted(p.name for p in work.iterdir())
    assert main(["solve", "two.json", "--backend", "naive"]) == 0
    assert "two-blocks: naive, status feasible, moves 4, buffer moves 2" in capsys.readouterr().out
    assert sorted(p.name for p in work.iterdir()) == before


@pytest.mark.parametrize(
    "stub,status", [("Infeasible", "infeasible"), ("Timeout", "timeout"), ("Unsolved", "unsolved")]
)
def test_solve_without_a_plan_exits_1_and_writes_the_status(
    stub: str, status: str, work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["solve", "two.json", "--backend", f"cli_stubs:{stub}", "-o", "plan.json"]) == 1
    assert f"status {status}, moves 0" in capsys.readouterr().out
    res = load_plan(work / "plan.json")
    assert res.status.value == status and res.moves == () and res.stats["moves"] == 0


def test_a_planner_crash_is_an_error_result(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", "two.json", "--backend", "cli_stubs:Crash", "-o", "plan.json"]) == 1
    out = capsys.readouterr().out
    assert "status error" in out and "error: ZeroDivisionError: division by zero in the planner" in out
    res = load_plan(work / "plan.json")
    assert res.status.value == "error" and res.stats["error"] == "ZeroDivisionError: division by zero in the planner"


def test_an_illegal_plan_from_a_planner_is_a_bug(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", "two.json", "--backend", "cli_stubs:Illegal", "-o", "plan.json"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mortplan: error: planner 'stub-illegal' returned an illegal plan for 'two-blocks': ")
    assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--backend", "no-such-planner"], "unknown backend 'no-such-planner'; choose one of: "),
        (["--backend", "naive", "--time-limit", "0"], "time limit must be positive, got 0.0"),
        (["--backend", "naive", "--time-limit", "soon"], "Invalid value for '--time-limit'"),
        (["--backend", "naive", "--threads", "0"], "threads must be >= 1, got 0"),
        (["--backend", "naive", "--stability", "wobbly"], "--stability: unknown mode 'wobbly'; choose one of: none, static, pybullet"),
        (["--backend", "naive", "--bogus"], "--bogus"),
    ],
)
def test_solve_usage_errors(argv: list[str], message: str, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = sorted(p.name for p in work.iterdir())
    assert main(["solve", "two.json", *argv, "-o", "plan.json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mortplan: error: ") and message in err and err.count("\n") == 1
    assert sorted(p.name for p in work.iterdir()) == before


# --- validate ---------------------------------------------------------------------------------


def test_validate_names_the_illegal_move(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # b keeps its pose, so it stands on a at its goal: a cannot be picked second
    _plan_file(work / "bad.json", [("c", "start", "buffer"), ("a", "start", "buffer")])
    assert main(["validate", "tower.json", "bad.json"]) == 1
    assert capsys.readouterr().out == (
        "bad.json: move 2 (1-based) is illegal: a: start -> buffer: it cannot be picked: 'b' lies over it\n"
    )


def test_validate_refuses_an_unfinished_plan(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _plan_file(work / "short.json", [("c", "start", "buffer")])
    assert main(["validate", "tower.json", "short.json"]) == 1
    assert capsys.readouterr().out == (
        "short.json: plan is legal but does not solve the instance: 2 object(s) not at their goals: 'a', 'c'\n"
    )


def test_validate_refuses_an_unknown_object(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _plan_file(work / "who.json", [("z", "start", "goal")], instance="two-blocks")
    assert main(["validate", "two.json", "who.json"]) == 1
    assert capsys.readouterr().out == "who.json: move 1 (1-based) is illegal: unknown object 'z'\n"


def test_validate_accepts_a_hand_plan(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _plan_file(work / "ok.json", [("b", "start", "goal"), ("a", "start", "goal")], instance="two-blocks")
    assert main(["validate", "two.json", "ok.json"]) == 0


def test_validate_usage(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "two.json"]) == 2
    assert "Missing argument 'PLAN'" in capsys.readouterr().err


# --- list-planners, help, version -------------------------------------------------------------


def test_list_planners(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list-planners"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == list(PLANNERS)
    naive = next(ln for ln in lines if ln.split()[0] == "naive")
    assert "baseline" in naive


def test_help_and_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("generate", "solve", "validate", "list-planners"):
        assert command in out
    assert main(["--version"]) == 0
    assert "0.1.0" in capsys.readouterr().out


def test_help_examples_run_in_order(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert {"generate", "solve", "validate"} <= set(EXAMPLES)
    for name, line in EXAMPLES.items():
        argv = shlex.split(line)
        assert argv[0] == "mortplan"
        code = main(argv[1:])
        captured = capsys.readouterr()
        assert code == 0, f"example {name!r}: {line}\n{captured.out}{captured.err}"
        assert "Traceback" not in captured.err


def test_importing_the_cli_is_light() -> None:
    """``mortplan --help`` stays instant: no heavy backend is imported by the CLI module or its help."""
    heavy = ("ortools", "pybullet", "unified_planning", "matplotlib")
    code = (
        "import sys, contextlib, io\n"
        "import mortplan.cli\n"
        f"heavy = {heavy!r}\n"
        "after_import = [m for m in heavy if m in sys.modules]\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    rc = mortplan.cli.main(['--help'])\n"
        "after_help = [m for m in heavy if m in sys.modules]\n"
        "print(rc, after_import, after_help)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out == "0 [] []\n"


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "two.json", "--backend", "naive", "-o", "two.json/plan.json"],
        ["generate", "pyramid2d", "--layers", "2", "-o", "two.json/p.json"],
    ],
)
def test_an_unwritable_output_is_a_usage_error(argv: list[str], work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = sorted(p.name for p in work.iterdir())
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"mortplan: error: {argv[-1]}: cannot write: ") and err.count("\n") == 1
    assert "Traceback" not in err
    assert sorted(p.name for p in work.iterdir()) == before
