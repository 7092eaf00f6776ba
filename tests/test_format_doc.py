"""docs/format.md stays exact: its JSON examples load, and its error examples are the fixtures' messages."""

from __future__ import annotations

import json
from pathlib import Path

from mortplan.model.geometry import EPS
from mortplan.model.io import instance_from_json, plan_from_json
from mortplan.model.plan import Status
from mortplan.rules import validate

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "format.md").read_text(encoding="utf-8")
EXPECTED = json.loads((Path(__file__).parent / "data" / "invalid" / "expected.json").read_text(encoding="utf-8"))


def _blocks(lang: str) -> list[str]:
    """The fenced code blocks whose info string is ``lang`` ("" for plain fences)."""
    out: list[str] = []
    inside, keep, lines = False, False, []
    for line in DOC.splitlines():
        if not line.startswith("```"):
            lines.append(line)
        elif not inside:
            inside, keep, lines = True, line[3:].strip() == lang, []
        else:
            inside = False
            if keep:
                out.append("\n".join(lines) + "\n")
    return out


def test_json_examples_load() -> None:
    instance_text, plan_text = _blocks("json")
    inst = instance_from_json(json.loads(instance_text), "doc")
    assert inst.ids == ("a", "b", "c", "p")
    res = plan_from_json(json.loads(plan_text), "doc")
    assert res.instance == inst.name
    # the example plan is a legal beginning of a plan for the example instance
    verdict = validate(inst, res.moves)
    assert verdict.failed_move is None and not verdict.ok
    assert res.stats["moves"] == len(res.moves) and res.stats["buffer_moves"] == res.buffer_moves


def test_error_examples_are_real_messages() -> None:
    messages = set(EXPECTED["instances"].values()) | set(EXPECTED["plans"].values())
    lines = [
        ln
        for block in _blocks("")
        for ln in block.splitlines()
        if ln.startswith("mortplan: error: ") and "<file>" not in ln  # not the template line
    ]
    assert len(lines) >= 10
    for ln in lines:
        rest = ln.removeprefix("mortplan: error: ")
        _file, message = rest.split(": ", 1)
        assert message in messages, ln


def test_eps_and_statuses_as_documented() -> None:
    assert EPS == 1e-6 and "`EPS = 1e-6`" in DOC
    for status in Status:
        assert f"| `{status.value}` |" in DOC
