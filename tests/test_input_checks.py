"""Every class of bad input is refused with exit code 2, one pinned line on stderr, and no output.

The fixtures are data: one file per case under ``tests/data/invalid/{instances,plans}/``,
the exact expected message (after ``<file>: ``) beside them in ``tests/data/invalid/expected.json``.
Each case runs through the CLI in-process from a scratch directory, so the file is
named by the relative path given on the command line.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from mortplan.cli import main
from mortplan.errors import InstanceError, PlanFormatError
from mortplan.model.io import load_instance, load_plan

DATA = Path(__file__).parent / "data"
INVALID = DATA / "invalid"
EXPECTED = json.loads((INVALID / "expected.json").read_text(encoding="utf-8"))
GOOD_INSTANCE = DATA / "valid" / "two-blocks.json"
GOOD_PLAN = DATA / "valid" / "two-blocks.plan.json"


def _cases(kind: str) -> list[tuple[str, str]]:
    return sorted(EXPECTED[kind].items())


def _listing(d: Path) -> list[str]:
    """Every file in ``d``, hidden temporaries included."""
    return sorted(p.name for p in d.iterdir())


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    shutil.copy(GOOD_INSTANCE, tmp_path / "good.json")
    shutil.copy(GOOD_PLAN, tmp_path / "good.plan.json")
    return tmp_path


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str], work: Path, line: str) -> None:
    """Run the CLI; it must exit 2 with exactly ``line`` on stderr and leave ``work`` as it was."""
    before = _listing(work)
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert err == f"mortplan: error: {line}\n"
    assert code == 2
    assert _listing(work) == before


def test_every_fixture_has_an_expected_message() -> None:
    for kind in ("instances", "plans"):
        on_disk = sorted(p.name for p in (INVALID / kind).glob("*.json"))
        assert on_disk == sorted(EXPECTED[kind]), kind
    assert len(EXPECTED["instances"]) >= 60 and len(EXPECTED["plans"]) >= 15


def test_good_fixtures_are_good(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # the refusals below are caused by the bad file, not by its partner
    assert main(["validate", "good.json", "good.plan.json"]) == 0
    assert "plan is legal and solves the instance" in capsys.readouterr().out


@pytest.mark.parametrize("name,message", _cases("instances"))
def test_bad_instance_solve(name: str, message: str, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(INVALID / "instances" / name, work / name)
    _refused(["solve", name, "--backend", "naive", "-o", "out.json"], capsys, work, f"{name}: {message}")
    assert not (work / "out.json").exists()


@pytest.mark.parametrize("name,message", _cases("instances"))
def test_bad_instance_validate(name: str, message: str, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(INVALID / "instances" / name, work / name)
    _refused(["validate", name, "good.plan.json"], capsys, work, f"{name}: {message}")


@pytest.mark.parametrize("name,message", _cases("instances"))
def test_bad_instance_api(name: str, message: str) -> None:
    path = INVALID / "instances" / name
    with pytest.raises(InstanceError) as e:
        load_instance(path)
    assert str(e.value) == f"{path}: {message}"


@pytest.mark.parametrize("name,message", _cases("plans"))
def test_bad_plan_validate(name: str, message: str, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(INVALID / "plans" / name, work / name)
    _refused(["validate", "good.json", name], capsys, work, f"{name}: {message}")


@pytest.mark.parametrize("name,message", _cases("plans"))
def test_bad_plan_api(name: str, message: str) -> None:
    path = INVALID / "plans" / name
    with pytest.raises(PlanFormatError) as e:
        load_plan(path)
    assert str(e.value) == f"{path}: {message}"


def test_bad_input_keeps_an_existing_output(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(INVALID / "instances" / "collide-start.json", work / "bad.json")
    (work / "out.json").write_text("previous plan\n")
    code = main(["solve", "bad.json", "--backend", "naive", "-o", "out.json"])
    assert code == 2
    assert (work / "out.json").read_text() == "previous plan\n"
    assert capsys.readouterr().err.startswith("mortplan: error: bad.json: objects[1] ('b').start: collides")


@pytest.mark.parametrize(
    "argv,line",
    [
        (["solve", "nowhere.json", "--backend", "naive", "-o", "out.json"], "nowhere.json: no such file"),
        (["solve", "sub", "--backend", "naive", "-o", "out.json"], "sub: is a directory, expected a JSON file"),
        (["validate", "nowhere.json", "good.plan.json"], "nowhere.json: no such file"),
        (["validate", "good.json", "nowhere.plan.json"], "nowhere.plan.json: no such file"),
        (["validate", "good.json", "sub"], "sub: is a directory, expected a JSON file"),
    ],
)
def test_unreadable_paths(argv: list[str], line: str, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (work / "sub").mkdir()
    _refused(argv, capsys, work, line)


def test_an_instance_is_not_a_plan(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _refused(
        ["validate", "good.json", "good.json"],
        capsys,
        work,
        "good.json: format: expected 'mort-plan/1', got \"mort-instance/1\"",
    )


def test_a_hand_written_plan_needs_only_its_moves(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """instance, planner and status are optional on read; the rule book still judges the moves."""
    hand = DATA / "valid" / "two-blocks.hand.plan.json"
    assert set(json.loads(hand.read_text())) == {"format", "moves"}
    plan = load_plan(hand)
    assert plan.instance is None and plan.planner is None and len(plan.moves) == 2
    assert main(["validate", str(GOOD_INSTANCE), str(hand)]) == 0
    # one move short: the same hand-written form, refused by the validator (exit 1), not the reader
    short = tmp_path / "short.json"
    short.write_text(json.dumps({"format": "mort-plan/1", "moves": json.loads(hand.read_text())["moves"][:1]}))
    capsys.readouterr()
    assert main(["validate", str(GOOD_INSTANCE), str(short)]) == 1
    assert "b" in capsys.readouterr().out
    # written back, it stays as minimal as it came (no invented instance or planner)
    out = tmp_path / "again.json"
    from mortplan.model.io import save_plan

    save_plan(plan, out)
    assert "instance" not in json.loads(out.read_text()) and "planner" not in json.loads(out.read_text())
