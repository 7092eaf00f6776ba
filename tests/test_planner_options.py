"""Planner options are declared: typos and bad values are refused with one line naming the valid ones."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mortplan import pyramid2d, save_instance, solve, validate
from mortplan.cli import main
from mortplan.errors import InputError
from mortplan.model.plan import Status
from mortplan.model.settings import Stability, StabilitySetting
from mortplan.planners.base import Options, PlannerOption
from mortplan.planners.registry import get_planner, planner_names


def test_a_misspelt_option_is_refused_naming_the_valid_ones():
    inst = pyramid2d(2, "in-place", seed=0)
    with pytest.raises(InputError) as e:
        solve(inst, "sipp", stability="none", solvr="mip")
    assert str(e.value) == (
        "backend 'sipp' has no option 'solvr'; its options are: solver, formulation, decompose, reductions, warm_start, seed_cycles, search, sat_solver, max_buffers, objective"
    )
    with pytest.raises(InputError, match="backend 'greedy' has no option 'solver'; its options are: max_buffers"):
        solve(inst, "greedy", stability="none", solver="mip")


def test_values_are_checked_and_text_is_converted():
    inst = pyramid2d(3, "in-place", seed=2)
    with pytest.raises(InputError, match="option decompose: expected true or false, got 'maybe'"):
        solve(inst, "sipp", stability="none", decompose="maybe")
    with pytest.raises(InputError, match="option decompose: expected bool, got 3"):
        solve(inst, "sipp", stability="none", decompose=3)
    # text from the command line becomes the declared type: "false" switches the reduction off,
    # so nothing is forced into the buffer before the solver (the reduced model forces some here)
    off = solve(inst, "sipp", stability="none", decompose="false")
    on = solve(inst, "sipp", stability="none")
    assert on.stats["forced_buffer"] > 0 and off.stats["forced_buffer"] == 0
    assert off.num_moves == on.num_moves and validate(inst, off.moves).ok


def test_option_coercion_rules():
    opt = PlannerOption("memory_mb", None, "cap", kind=int)
    assert opt.coerce("512", "x") == 512 and opt.coerce(None, "x") is None
    with pytest.raises(InputError, match="x memory_mb: expected int, got 'lots'"):
        opt.coerce("lots", "x")
    with pytest.raises(InputError, match="expected int, got True"):
        opt.coerce(True, "x")


def test_options_check_their_own_values():
    assert Options(stability="static").stability == StabilitySetting(Stability.STATIC)
    with pytest.raises(InputError, match="unknown mode 'wobbly'"):
        Options(stability="wobbly")
    with pytest.raises(InputError, match="time limit must be positive"):
        Options(time_limit=0)
    with pytest.raises(InputError, match="threads must be >= 1"):
        Options(threads=0)


def test_stability_is_a_string_enum_that_serialises_as_its_value():
    assert Stability.NONE == "none" and f"{Stability.PYBULLET}" == "pybullet" and str(Stability.STATIC) == "static"
    assert json.dumps({"s": Stability.STATIC}) == '{"s": "static"}'


def test_every_registered_planner_declares_sound_options():
    for name in planner_names():
        p = get_planner(name)
        names = [o.name for o in p.extra_options]
        assert len(names) == len(set(names)), name
        for o in p.extra_options:
            assert o.help and (o.default is None or o.coerce(o.default, name) == o.default)
        assert all(isinstance(m, Stability) for m in p.stability_modes), name


def test_cli_option_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    path = tmp_path / "p.json"
    save_instance(pyramid2d(3, "in-place", seed=1), path)
    out = tmp_path / "plan.json"
    assert (
        main(["solve", str(path), "--backend", "sipp", "--stability", "none", "-O", "formulation=perm", "-o", str(out)])
        == 0
    )
    assert json.loads(out.read_text())["stats"]["formulation"] == "perm"
    out.unlink()
    capsys.readouterr()
    assert main(["solve", str(path), "--backend", "sipp", "-O", "solvr=mip", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert (
        err
        == "mortplan: error: backend 'sipp' has no option 'solvr'; its options are: solver, formulation, decompose, reductions, warm_start, seed_cycles, search, sat_solver, max_buffers, objective\n"
    )
    assert not out.exists()
    assert main(["solve", str(path), "-O", "solver"]) == 2
    assert "-O takes KEY=VALUE, got 'solver'" in capsys.readouterr().err
    assert main(["list-planners", "--options"]) == 0
    assert "-O formulation=... (order | perm | cycles)" in capsys.readouterr().out


def test_the_exception_tree_is_exported():
    import mortplan
    from mortplan import errors

    for name in ("MortError", "InputError", "InstanceError", "PlanFormatError", "UnknownPlannerError", "PlannerBug"):
        assert getattr(mortplan, name) is getattr(errors, name)
    with pytest.raises(mortplan.InputError):
        mortplan.solve(pyramid2d(2, "in-place", seed=0), "sipp", solvr="mip")


def test_list_planners_prints_the_defaults_a_solve_runs_with(capsys: pytest.CaptureFixture[str]):
    """What ``list-planners --options`` prints as a default is what ``_solve`` is handed when the
    option is not given, with physics and without (sipp's formulation differs between them)."""
    import re

    from mortplan.cli import main
    from mortplan.planners.base import Outcome
    from mortplan.planners.sipp import SippPlanner

    assert main(["list-planners", "--options"]) == 0
    printed = dict(re.findall(r"-O (\w+)=\.\.\..*\[default: ([^\]]*)\]", capsys.readouterr().out.split("\ngreedy")[0]))
    seen: dict[str, dict] = {}

    class Spy(SippPlanner):
        def _solve(self, instance, deps, options):
            seen[options.setting.mode.value] = dict(options.extra)
            return Outcome(Status.INFEASIBLE)

    inst = pyramid2d(2, "in-place", seed=0)
    for mode in ("none", "pybullet"):
        Spy().solve(inst, Options(stability=mode))
    assert set(printed) == set(seen["none"]) == {o.name for o in SippPlanner.extra_options}
    def shown(value) -> str:  # how the listing prints a default (None: "none")
        return "none" if value is None else str(value)

    for name, text in printed.items():
        plain, _, physics = text.partition("; with physics ")
        assert shown(seen["none"][name]) == plain, name
        assert shown(seen["pybullet"][name]) == (physics or plain), name
    assert (seen["none"]["formulation"], seen["pybullet"]["formulation"]) == ("cycles", "order")


def test_compare_takes_as_reference_the_first_planner_that_guarantees_optima():
    """The report's reference is chosen by the declared guarantee: sipp before a symbolic optimal
    engine, and an optimal engine before a satisficing one even where it proved nothing."""
    from mortplan.bench.aggregate import pick_reference
    from mortplan.bench.results import Row

    def row(backend: str, status: str) -> Row:
        moves = 5 if status in ("optimal", "feasible") else None
        return Row("p", "pyramid2d", "in-place", 3, 0, backend, status, moves, 1 if moves else None, 0.1, None,
                   "none", 10.0, 0.2, 0.1, "plans/p.json", "")

    assert pick_reference([row("greedy", "feasible"), row("fast-downward-opt", "timeout")]) == "fast-downward-opt"
    assert pick_reference([row("symk-opt", "optimal"), row("sipp", "optimal")]) == "sipp"
    assert pick_reference([row("greedy", "feasible"), row("fast-downward", "feasible")]) is None
