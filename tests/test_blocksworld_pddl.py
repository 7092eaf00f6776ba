"""Blocksworld PDDL in and out: the reader against unified-planning's, refusals, round trips, compare --pddl."""

from __future__ import annotations

import csv
import functools
from dataclasses import replace
from pathlib import Path

import pytest
from blocks_cases import DOMAIN_3OP, DOMAIN_4OP, case, cases

from mortplan.cli import main
from mortplan.pddl.blocksworld import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parent.parent


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mortplan: error: "), err
    assert "Traceback" not in err
    return lines[0]


# -- the reader, against unified-planning's reader -------------------------------------------

#: the same 4-operator domain in other spellings: arm-empty and on-table, upper case, typed,
#: other action names and a parameter order turned round
VARIANT_4OP = (
    DOMAIN_4OP.replace("handempty", "arm-empty").replace("ontable", "on-table").replace("pick-up", "pickup")
    .replace("put-down", "putdown")
)
VARIANT_UPPER = DOMAIN_4OP.upper()
VARIANT_TYPED = """(define (domain bw-typed)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (on-table ?x - block) (clear ?x - block) (arm-empty) (holding ?x - block))
  (:action take :parameters (?x - block)
    :precondition (and (clear ?x) (on-table ?x) (arm-empty))
    :effect (and (not (on-table ?x)) (not (clear ?x)) (not (arm-empty)) (holding ?x)))
  (:action drop :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (arm-empty) (on-table ?x)))
  (:action put-on :parameters (?under - block ?x - block)
    :precondition (and (holding ?x) (clear ?under))
    :effect (and (not (holding ?x)) (not (clear ?under)) (clear ?x) (arm-empty) (on ?x ?under)))
  (:action take-off :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (arm-empty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (arm-empty)) (not (on ?x ?y)))))
"""


def _respell(problem: str, domain: str) -> str:
    if domain is VARIANT_UPPER:
        return problem.upper()
    text = problem.replace("handempty", "arm-empty").replace("ontable", "on-table")
    if domain is VARIANT_TYPED:
        text = text.replace("(:domain blocks)", "(:domain bw-typed)")
        head, rest = text.split("(:objects ", 1)
        objs, tail = rest.split(")", 1)
        text = f"{head}(:objects {objs} - block){tail}"
    return text


@functools.lru_cache(maxsize=1)
def _up_reader():
    """One reader for all: building unified-planning's grammar is most of a parse's time."""
    from unified_planning.io import PDDLReader

    return PDDLReader()


def _up_facts(domain: str, problem: str, tmp_path: Path):
    """Init and goal facts as unified-planning's reader sees them, lower case: {(predicate, args)}."""
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    up = _up_reader().parse_problem(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"))

    def atom(e):
        return (e.fluent().name.lower(), tuple(str(a).lower() for a in e.args))

    init = {atom(f) for f, v in up.initial_values.items() if v.bool_constant_value()}
    goal = set()
    todo = list(up.goals)
    while todo:
        g = todo.pop()
        if g.is_and():
            todo += list(g.args)
        else:
            goal.add(atom(g))
    return init, goal


def _our_facts(domain: str, problem: str):
    d = parse_domain(domain)
    p = parse_problem(d, problem)
    name = {r: n for r, n in d.predicates.items()}
    init = set()
    for t in p.start:
        init.add((name["table"], (t[0].lower(),)))
        init |= {(name["on"], (t[h].lower(), t[h - 1].lower())) for h in range(1, len(t))}
        init.add((name["clear"], (t[-1].lower(),)))
    if d.style == "4-op":
        init.add((name["empty"], ()))
    goal = {(name["on"], (x.lower(), y.lower())) for x, y in p.goal_on}
    goal |= {(name["table"], (x.lower(),)) for x in p.goal_table}
    return init, goal


@pytest.mark.parametrize("variant", [DOMAIN_4OP, VARIANT_4OP, VARIANT_UPPER, VARIANT_TYPED, DOMAIN_3OP],
                         ids=["ipc", "arm-empty", "upper", "typed", "3-op"])
def test_reader_agrees_with_unified_planning(variant, tmp_path):
    style = "3-op" if variant is DOMAIN_3OP else "4-op"
    for c in cases(range(3, 7), 2):
        c = replace(c, style=style)
        problem = c.problem if variant in (DOMAIN_4OP, DOMAIN_3OP) else _respell(c.problem, variant)
        if not (c.goal_on or c.goal_table):
            continue  # unified-planning has no goal to compare
        ours = _our_facts(variant, problem)
        assert ours == _up_facts(variant, problem, tmp_path), c.name


def test_stack_with_its_parameters_turned_round_is_recognised():
    d = parse_domain(VARIANT_TYPED)
    assert d.style == "4-op"
    assert d.actions["stack"] == ("put-on", (1, 0))  # domain parameter 0 (?under) is the template's y
    assert d.action("stack", "a", "b") == ("put-on", ("b", "a"))


def test_blocks_named_like_keywords_and_predicates(tmp_path):
    problem = ("(define (problem odd) (:domain blocks) (:objects ON OR AND)\n"
               " (:init (handempty) (ontable OR) (on ON OR) (on AND ON) (clear AND))\n"
               " (:goal (and (on OR ON) (on ON AND))))\n")
    p = parse_problem(parse_domain(DOMAIN_4OP), problem)
    assert p.start == (("OR", "ON", "AND"),)
    assert p.goal_on == (("ON", "AND"), ("OR", "ON"))


# -- import-pddl: refusals -------------------------------------------------------------------


def _write(tmp_path: Path, domain: str, problem: str) -> tuple[str, str]:
    (tmp_path / "domain.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    return str(tmp_path / "domain.pddl"), str(tmp_path / "p.pddl")


GOOD = case(5, 1, "complete", "4-op")


@pytest.mark.parametrize(
    "domain, why",
    [
        ((ROOT / "domains" / "mort.pddl").read_text(), "not a blocksworld domain"),
        (DOMAIN_4OP.replace("(clear ?x) (handempty) (on ?x ?y)", "(handempty) (on ?x ?y)"), "not a blocksworld domain"),
        (DOMAIN_4OP.replace("(:action unstack", "(:action unstack2").rsplit("(:action unstack2", 1)[0] + ")",
         "not a blocksworld domain"),
        (DOMAIN_4OP[:-3], "is never closed"),
    ],
    ids=["mort-domain", "stack-without-clear", "three-actions", "unbalanced"],
)
def test_import_refuses_a_domain_that_is_not_blocksworld(domain, why, tmp_path, capsys):
    d, p = _write(tmp_path, domain, GOOD.problem)
    out = tmp_path / "i.json"
    assert main(["import-pddl", d, p, "-o", str(out)]) == 2
    assert why in _one_error_line(capsys)
    assert not out.exists()


@pytest.mark.parametrize(
    "edit, why",
    [
        (lambda t: t.replace("(:goal", "(:goal (and").replace(")))\n", "))))\n", 0)[:-6], "never closed"),
        (lambda t: t.replace("(handempty)", "(handempty) (on b1 b9)"), "not a declared object"),
        (lambda t: t.replace("(handempty)", ""), "the hand must start empty"),
        (lambda t: t.replace("(:init", "(:init (on b1 b2) (on b1 b3)"), "placed twice"),
        (lambda t: t.replace("(:goal (and", "(:goal (and (on b1 b1)"), "two places"),
    ],
    ids=["unbalanced", "unknown-object", "no-handempty", "two-supports", "on-itself"],
)
def test_import_refuses_a_malformed_problem(edit, why, tmp_path, capsys):
    d, p = _write(tmp_path, DOMAIN_4OP, edit(GOOD.problem))
    out = tmp_path / "i.json"
    assert main(["import-pddl", d, p, "-o", str(out)]) == 2
    assert why in _one_error_line(capsys)
    assert not out.exists()


def test_import_writes_an_instance_with_its_source(tmp_path, capsys):
    import json

    d, p = _write(tmp_path, DOMAIN_4OP, GOOD.problem)
    out = tmp_path / "i.json"
    assert main(["import-pddl", d, p, "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["meta"]["source"] == "blocksworld-pddl"
    assert data["meta"]["problem_file"] == "p.pddl" and data["meta"]["style"] == "4-op"
    assert sorted(o["id"] for o in data["objects"]) == [f"b{k}" for k in range(1, 6)]
    # the imported instance solves like the PDDL, and its plan text is in the domain's actions
    plan = tmp_path / "i.plan"
    assert main(["solve", str(out), "--stability", "none", "--pddl-plan", str(plan)]) == 0
    assert main(["validate", p, str(plan), "--domain", d]) == 0


# -- solve, --pddl-plan, validate ------------------------------------------------------------


@pytest.mark.parametrize("c", [case(6, 2, "ipc-partial", "4-op"), case(6, 3, "random-partial", "3-op")],
                         ids=lambda c: c.style)
def test_round_trip_solve_plan_text_validate(c, tmp_path, capsys):
    d, p = _write(tmp_path, c.domain, c.problem)
    plan, js = tmp_path / "plan.txt", tmp_path / "plan.json"
    assert main(["solve", p, "--domain", d, "--backend", "sipp", "--pddl-plan", str(plan), "-o", str(js)]) == 0
    text = plan.read_text()
    lines = [ln for ln in text.splitlines() if ln.startswith("(")]
    assert text.splitlines()[-1] == f"; cost = {len(lines)} (unit cost)"
    import json

    stats = json.loads(js.read_text())["stats"]
    assert stats["plan_length"] == len(lines) and stats["moves"] * (2 if c.style == "4-op" else 1) == len(lines)
    capsys.readouterr()
    assert main(["validate", p, str(plan), "--domain", d]) == 0
    assert "valid" in capsys.readouterr().out


def test_a_plan_with_two_actions_swapped_is_refused_naming_the_action(tmp_path, capsys):
    c = case(6, 4, "complete", "4-op")
    d, p = _write(tmp_path, c.domain, c.problem)
    plan = tmp_path / "plan.txt"
    assert main(["solve", p, "--domain", d, "--pddl-plan", str(plan)]) == 0
    lines = plan.read_text().splitlines()
    lines[0], lines[1] = lines[1], lines[0]
    bad = tmp_path / "bad.txt"
    bad.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["validate", p, str(bad), "--domain", d]) == 1
    out = capsys.readouterr().out
    assert f"action 1 {lines[0]} is not applicable" in out and "(line 1 of the plan file)" in out


def test_a_plan_that_stops_short_is_refused_naming_the_goal(tmp_path, capsys):
    c = case(5, 4, "complete", "3-op")
    d, p = _write(tmp_path, c.domain, c.problem)
    plan = tmp_path / "plan.txt"
    assert main(["solve", p, "--domain", d, "--pddl-plan", str(plan)]) == 0
    short = tmp_path / "short.txt"
    short.write_text("\n".join(plan.read_text().splitlines()[:-2]) + "\n")
    capsys.readouterr()
    assert main(["validate", p, str(short), "--domain", d]) == 1
    assert "does not reach the goal: the goal (" in capsys.readouterr().out


def test_validate_refuses_an_unknown_action_as_bad_input(tmp_path, capsys):
    d, p = _write(tmp_path, DOMAIN_4OP, GOOD.problem)
    plan = tmp_path / "plan.txt"
    plan.write_text("(fly b1)\n")
    assert main(["validate", p, str(plan), "--domain", d]) == 2
    assert "no action 'fly'" in _one_error_line(capsys)


def test_solve_pddl_needs_its_domain(tmp_path, capsys):
    _, p = _write(tmp_path, DOMAIN_4OP, GOOD.problem)
    assert main(["solve", p]) == 2
    assert "--domain" in _one_error_line(capsys)


def test_a_native_instance_writes_plan_text_in_the_mort_domain(tmp_path):
    from mortplan.model.io import save_instance
    from mortplan.scenarios import pyramid2d

    inst = tmp_path / "p.json"
    save_instance(pyramid2d(2, "in-place", seed=0), inst)
    plan = tmp_path / "p.plan"
    assert main(["solve", str(inst), "--stability", "none", "--pddl-plan", str(plan)]) == 0
    assert plan.read_text().splitlines()[-1].startswith("; cost = ")
    assert main(["validate", str(inst), str(plan)]) == 0  # MORT's validator reads its own domain's plan text


@pytest.mark.slow
def test_symbolic_backend_runs_on_the_pddl_files(tmp_path, capsys):
    c = case(5, 5, "ipc-partial", "4-op")
    d, p = _write(tmp_path, c.domain, c.problem)
    plan = tmp_path / "fd.plan"
    assert main(["solve", p, "--domain", d, "--backend", "fast-downward-opt", "--pddl-plan", str(plan)]) == 0
    assert "status optimal" in capsys.readouterr().out
    assert main(["validate", p, str(plan), "--domain", d]) == 0


# -- compare --pddl --------------------------------------------------------------------------


def test_compare_pddl_on_two_bundled_problems(tmp_path, capsys):
    src = ROOT / "problems" / "blocksworld"
    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("domain.pddl", "bw-n6-s1.pddl", "bw-n6-s2-partial.pddl"):
        (folder / name).write_text((src / name).read_text())
    out = tmp_path / "out"
    assert main(["compare", "--pddl", str(folder), "--backends", "sipp,greedy", "-o", str(out)]) == 0
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["instance"] for r in rows} == {"bw-n6-s1", "bw-n6-s2-partial"}
    optima = {}
    with open(src / "optima.csv") as f:
        for r in csv.DictReader(f):
            optima[r["problem"]] = int(r["plan_length"])
    for r in rows:
        assert int(r["plan_length"]) >= optima[r["instance"]]
        if r["backend"] == "sipp":
            assert r["status"] == "optimal" and int(r["plan_length"]) == optima[r["instance"]]
    report = (out / "report.md").read_text()
    assert "| bw-n6-s1 | 6 | complete |" in report and "| sipp |" in report


def test_typed_objects_in_an_untyped_domain_still_validate(tmp_path, capsys):
    # public IPC problems declare "- block" objects for a domain without types
    c = case(5, 6, "ipc-partial", "4-op")
    typed = c.problem.replace(" b5)", " b5 - block)", 1)
    assert "b5 - block)" in typed
    d, p = _write(tmp_path, c.domain, typed)
    plan = tmp_path / "plan.txt"
    assert main(["solve", p, "--domain", d, "--pddl-plan", str(plan)]) == 0
    assert main(["validate", p, str(plan), "--domain", d]) == 0
