"""The PDDL export: both encodings parse in two independent parsers, follow the rules engine move
for move over every reachable state, are deterministic, and the domain copies stay identical."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pddl
import pytest
from instances import small_random
from pddl.logic.base import And, Not
from pddl.logic.predicates import Predicate
from pddl_support import WEIRD_IDS, legal_moves, relabel

from mortplan.graphs import dependencies
from mortplan.model.instance import Loc
from mortplan.pddl.export import export, lifted_domain, write_task
from mortplan.pddl.plan_import import import_plan
from mortplan.rules import apply_move
from mortplan.scenarios import pyramid2d

ROOT = Path(__file__).resolve().parent.parent
ENCODINGS = ("lifted", "grounded")
SEEDS = (3, 5, 6, 9, 10)
SLOW_SEEDS = [s for s in range(60) if s not in SEEDS]


def _up_problem(task, tmp_path):
    from unified_planning.io import PDDLReader

    domain, problem = write_task(task, tmp_path / task.encoding)
    return PDDLReader().parse_problem(str(domain), str(problem))


def test_domain_copies_are_identical():
    checked_in = (ROOT / "domains" / "mort.pddl").read_bytes()
    shipped = (ROOT / "mortplan" / "data" / "mort.pddl").read_bytes()
    assert checked_in == shipped
    assert export(pyramid2d(2), "lifted").domain.encode("ascii") == checked_in
    assert lifted_domain().encode("ascii") == checked_in


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_both_parsers_load_it(encoding, tmp_path):
    inst = relabel(small_random(5), WEIRD_IDS)
    task = export(inst, encoding)
    domain, problem = write_task(task, tmp_path)
    d = pddl.parse_domain(domain)
    p = pddl.parse_problem(problem)
    objects = {str(o) for o in (p.objects if encoding == "lifted" else d.constants)}
    assert objects == {task.names.name(i).lower() for i in inst.ids}
    up = _up_problem(task, tmp_path)
    assert {a.name for a in up.actions} == {a.lower() for a in task.actions}
    assert len(up.goals) == 1 and len(up.goals[0].args) == len(inst)


def test_grounded_is_positive_strips_with_unit_costs(tmp_path):
    inst = small_random(9)
    task = export(inst, "grounded")
    domain, _ = write_task(task, tmp_path)
    d = pddl.parse_domain(domain)
    assert {str(r) for r in d.requirements} == {":strips", ":typing"}
    assert not d.functions  # no action costs: every action costs 1
    for a in d.actions:
        assert not a.parameters
        pre = a.precondition.operands if isinstance(a.precondition, And) else (a.precondition,)
        assert pre and all(isinstance(c, Predicate) for c in pre), a.name  # no negation, no quantifier
    assert not any(isinstance(c, Not) for a in d.actions for c in getattr(a.precondition, "operands", ()))


def test_objects_that_start_at_their_goal_start_there():
    inst = small_random(3)
    stays = [o.id for o in inst.objects if o.same_pose]
    moves = [o.id for o in inst.objects if not o.same_pose]
    assert stays and moves, "the fixture should have both kinds"
    for enc in ENCODINGS:
        task = export(inst, enc)
        for oid in stays:
            n = task.names.name(oid)
            assert f"(at-goal {n})" in task.problem and f"(at-start {n})" not in task.problem
        for oid in moves:
            assert f"(at-start {task.names.name(oid)})" in task.problem


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("seed", SEEDS)
def test_encoding_allows_exactly_the_legal_moves(encoding, seed, tmp_path):
    """Walk every reachable state of the rules engine together with unified-planning's simulator
    of the exported task: in each, the applicable actions are exactly the legal moves."""
    _walk_together(encoding, seed, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("seed", SLOW_SEEDS)
def test_encoding_allows_exactly_the_legal_moves_many(encoding, seed, tmp_path):
    _walk_together(encoding, seed, tmp_path)


def _walk_together(encoding, seed, tmp_path):
    from unified_planning.shortcuts import SequentialSimulator

    inst = small_random(seed)
    if seed == 9:
        inst = relabel(inst, WEIRD_IDS)
    deps = dependencies(inst)
    task = export(inst, encoding, deps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = SequentialSimulator(_up_problem(task, tmp_path))
    start = deps.initial_locs()
    seen = {start}
    todo = [(start, sim.get_initial_state())]
    while todo:
        state, up_state = todo.pop()
        acts = list(sim.get_applicable_actions(up_state))
        moves = import_plan(task, [(a.name, tuple(str(p) for p in ps)) for a, ps in acts])
        assert {(m.object, m.src, m.dst) for m in moves} == legal_moves(deps, state), state
        assert sim.is_goal(up_state) == all(loc is Loc.GOAL for loc in state)
        for (a, ps), m in zip(acts, moves):
            nxt = apply_move(state, inst.index[m.object], m.dst)
            if nxt not in seen:
                seen.add(nxt)
                todo.append((nxt, sim.apply(up_state, a, ps)))
    assert len(seen) > len(inst)  # the walk went somewhere


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_export_is_deterministic_across_processes(encoding, tmp_path):
    """Same instance, same bytes, whatever the hash seed of the interpreter."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[3]);"
        "from instances import small_random; from pddl_support import WEIRD_IDS, relabel;"
        "from mortplan.pddl.export import export, write_task;"
        "write_task(export(relabel(small_random(5), WEIRD_IDS), sys.argv[1]), sys.argv[2])"
    )
    outs = []
    for seed in ("1", "2"):
        out = tmp_path / seed
        env = {**os.environ, "PYTHONHASHSEED": seed}
        subprocess.run([sys.executable, "-c", code, encoding, str(out), str(ROOT / "tests")], check=True, env=env)
        outs.append({f: (out / f).read_bytes() for f in ("domain.pddl", "problem.pddl")})
    assert outs[0] == outs[1]
    task = export(relabel(small_random(5), WEIRD_IDS), encoding)
    assert outs[0] == {"domain.pddl": task.domain.encode("ascii"), "problem.pddl": task.problem.encode("ascii")}


def test_files_are_ascii_even_for_non_ascii_ids():
    task = export(relabel(small_random(5), WEIRD_IDS), "grounded")
    task.domain.encode("ascii")
    task.problem.encode("ascii")
    assert "\\u00dcn\\u00efc\\u00f8d\\u00e9" in task.problem  # the id is in the header, escaped


def test_static_facts_are_the_dependency_relations():
    """Spot-check the lifted facts against the graphs (a tower: b2 on b1 on b0 at start, reversed at goal)."""
    from mortplan.model.geometry import Pose, Shape
    from mortplan.model.instance import Instance, MortObject

    cube = Shape.make_box(1, 1, 1)
    objs = tuple(MortObject(f"b{k}", cube, Pose(0, 0, k + 0.5), Pose(0, 0, 2 - k + 0.5)) for k in range(3))
    task = export(Instance("tower", objs), "lifted")
    facts = {ln.strip() for ln in task.problem.splitlines() if ln.strip().startswith("(") and " o-" in ln}
    # b1 keeps its pose: it starts at its goal; b0 and b2 swap
    assert {"(at-start o-b0)", "(at-goal o-b1)", "(at-start o-b2)"} <= facts
    assert {"(start-over-start o-b1 o-b0)", "(start-over-start o-b2 o-b1)", "(start-over-start o-b2 o-b0)"} <= facts
    assert {"(goal-over-goal o-b0 o-b1)", "(goal-rests-on o-b0 o-b1)", "(goal-rests-on o-b1 o-b2)"} <= facts
    assert "(start-over-goal o-b2 o-b0)" not in facts  # b2's start is b0's goal: same pose, not over
    assert "(start-collides-goal o-b2 o-b0)" in facts and "(start-collides-goal o-b0 o-b2)" in facts
    assert not any(f.split()[1] == f.split()[2].rstrip(")") for f in facts if f.count(" ") == 2)
