"""The engines beyond Fast Downward and pyperplan (SymK, LPG, ENHSP, Tamer) as first-class backends:
optimal ones equal the exhaustive optimum, satisficing ones are legal, each is killed at its
limit with its children, and a missing engine (or Java) is a one-line message."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from bfs import optimum
from instances import small_random
from pddl_support import solve_in_process

from mortplan import solve, validate
from mortplan.cli import main
from mortplan.model.plan import Status
from mortplan.planners.base import Options
from mortplan.planners.registry import get_planner
from mortplan.planners.symbolic import SymbolicPlanner
from mortplan.scenarios import pyramid2d

#: backend -> does it prove optimality (so its length must be the exhaustive optimum)
NEW = {"symk-opt": True, "symk": True, "enhsp-opt": True, "lpg": False, "enhsp": False, "tamer": False}
SLOW_SEEDS = range(40)


def _runnable(backend: str):
    why = get_planner(backend).missing()
    return pytest.param(backend, marks=pytest.mark.skipif(why is not None, reason=str(why)))


def _engine_encoding(backend: str) -> tuple[str, str]:
    p = get_planner(backend)
    return p.engine, p.encoding


def _check(backend: str, seeds) -> None:
    engine, encoding = _engine_encoding(backend)
    for seed in seeds:
        inst = small_random(seed)
        status, moves = solve_in_process(inst, engine, encoding)
        assert validate(inst, moves).ok, (inst.name, backend)
        best = optimum(inst)
        assert best is not None
        if NEW[backend]:
            assert status == "SOLVED_OPTIMALLY", (inst.name, status)
        if status == "SOLVED_OPTIMALLY":  # whoever claims optimality is held to it
            assert len(moves) == best[0], (inst.name, backend, len(moves), best[0])
        else:
            assert status == "SOLVED_SATISFICING" and len(moves) >= best[0], (inst.name, status)


@pytest.mark.slow
@pytest.mark.parametrize("backend", [_runnable(b) for b in NEW])
def test_engine_plans_are_optimal_or_legal_many(backend):
    """40 instances per engine; by default tests/test_registry_smoke.py holds every backend to
    the exhaustive optimum on 3 instances, and the end-to-end test below on one more."""
    _check(backend, SLOW_SEEDS)


@pytest.mark.parametrize("backend", [_runnable(b) for b in NEW])
def test_backend_end_to_end_with_planner_time(backend):
    """Through the registry and the child process; the engine's planner time is its own, below the
    planner's clock (which also starts the child and unified-planning)."""
    inst = small_random(3)  # 7 objects, two of which start at their goal
    res = solve(inst, backend, time_limit=60)
    assert res.status is (Status.OPTIMAL if NEW[backend] else Status.FEASIBLE), res.stats
    assert validate(inst, res.moves).ok
    if NEW[backend]:
        assert res.num_moves == optimum(inst)[0]
    assert res.stats["engine"] == backend and res.stats["encoding"] == get_planner(backend).encoding
    # LPG logs its time to 0.01 s, so a fast search may log 0.00: zero is its honest reading
    assert 0 <= res.stats["planner_s"] < res.stats["engine_time_s"] < res.stats["time_s"], res.stats
    assert res.stats["planner_s_from"] == ("solve call" if backend == "tamer" else "log")
    if backend != "lpg":
        assert res.stats["planner_s"] > 0, res.stats


def _engine_processes(tag: str) -> list[int]:
    """Live processes whose command line mentions ``tag`` (the run's temporary folder)."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (d / "status").read_text()
        except OSError:
            continue
        if tag in cmd and "State:\tZ" not in state:
            out.append(int(d.name))
    return out


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
@pytest.mark.parametrize("backend", [_runnable("symk-opt"), _runnable("enhsp-opt")])
def test_real_engine_is_killed_at_its_limit_with_its_children(backend, tmp_path, monkeypatch):
    """A 66-object pyramid no engine solves in 2 s: the run ends at the limit as a timeout, and no
    process of it (the child, the engine's driver, its search binary or JVM) is left."""
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # every file of the run, so its processes name this folder
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    inst = pyramid2d(11, "in-place", seed=1)
    t0 = time.monotonic()
    res = solve(inst, backend, time_limit=2.0)
    took = time.monotonic() - t0
    assert res.status is Status.TIMEOUT and "time limit" in res.stats["error"], res.stats
    assert took < 2.0 + 4.0, took
    deadline = time.monotonic() + 5
    while _engine_processes(str(tmp_path)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _engine_processes(str(tmp_path)) == [], "an engine process outlived the time limit"


class Ghost(SymbolicPlanner):
    """An engine whose package is not installed."""

    name = "ghost"
    engine = "ghost"
    module = "no_such_engine_module_xyz"
    install = "pip install up-ghost"


def test_a_missing_engine_is_one_line_saying_how_to_install_it():
    res = Ghost().solve(small_random(2), Options(time_limit=30))
    assert res.status is Status.ERROR and res.moves == ()
    assert res.stats["error"] == "ghost is not installed (no_such_engine_module_xyz not found): pip install up-ghost"


def test_a_missing_java_is_named_for_enhsp(monkeypatch):
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    planner = get_planner("enhsp-opt")
    if planner.module and __import__("importlib").util.find_spec(planner.module) is None:
        pytest.skip("up-enhsp is not installed")
    why = planner.missing()
    assert why is not None and why.startswith("enhsp-opt needs java") and "\n" not in why
    res = planner.solve(small_random(2), Options(time_limit=30))
    assert res.status is Status.ERROR and res.stats["error"] == why


def test_list_planners_says_what_is_installed_and_how_to_get_the_rest(monkeypatch, capsys):
    from mortplan.planners import registry

    monkeypatch.setitem(registry.PLANNERS, "ghost", "test_pddl_engines:Ghost")
    assert main(["list-planners"]) == 0
    lines = capsys.readouterr().out.splitlines()
    ghost = next(k for k, ln in enumerate(lines) if ln.startswith("ghost "))
    assert "MISSING" in lines[ghost] and lines[ghost + 1].strip().endswith("pip install up-ghost")
    sipp = next(ln for ln in lines if ln.startswith("sipp "))
    assert "installed" in sipp.split()
    for name in NEW:
        line = next(ln for ln in lines if ln.startswith(f"{name} "))
        assert ("installed" in line.split()) == (get_planner(name).missing() is None)


@pytest.mark.parametrize("backend", [_runnable("enhsp-opt")])
def test_a_memory_cap_on_a_java_engine_is_its_heap_limit(backend):
    """An address-space cap makes the JVM fail at start-up whatever the task (it reserves far more
    than it uses); the cap is the JVM's -Xmx instead: 4 GiB solves, 2 MiB is too small to start."""
    inst = small_random(3)
    res = solve(inst, backend, time_limit=60, memory_mb=4096)
    assert res.status is Status.OPTIMAL and res.num_moves == optimum(inst)[0], res.stats
    tiny = solve(inst, backend, time_limit=60, memory_mb=2)
    assert tiny.status is Status.ERROR and "\n" not in tiny.stats["error"]
