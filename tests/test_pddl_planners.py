"""Symbolic planners: optimal engines find the exhaustive optimum (and SIPP's), plans come back
through the name map and the validator, and a hanging or crashing engine never hangs or raises."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import pytest
from bfs import optimum
from instances import small_random
from pddl_support import WEIRD_IDS, relabel, solve_in_process
from proc_support import dead as _dead

from mortplan import solve, validate
from mortplan.errors import InputError, UnknownPlannerError
from mortplan.model.plan import Status
from mortplan.planners.base import Options
from mortplan.planners.registry import get_planner
from mortplan.planners.symbolic import SymbolicPlanner
from mortplan.planners.up_engine import main as child_main

BACKENDS = ("fast-downward", "fast-downward-opt", "pyperplan", "pyperplan-opt")
OPTIMAL = {"fast-downward-opt", "pyperplan-opt"}
DEFAULT_SEEDS = range(15)  # every kind small_random makes, more than twice over
SLOW_SEEDS = range(15, 80)


def _exact(seeds, engine, with_sipp=True):
    """On each instance: the engine proves optimality, its plan is legal, and its length is the
    exhaustive BFS optimum and SIPP's (without physics, as in the rule book's combinatorial layer)."""
    for seed in seeds:
        inst = small_random(seed)
        best = optimum(inst)
        assert best is not None
        status, moves = solve_in_process(inst, engine, "grounded")
        assert status == "SOLVED_OPTIMALLY", (inst.name, status)
        verdict = validate(inst, moves)
        assert verdict.ok, (inst.name, str(verdict))
        assert len(moves) == best[0], (inst.name, len(moves), best[0])
        if with_sipp:
            sipp = solve(inst, "sipp", stability="none")
            assert sipp.status is Status.OPTIMAL, (inst.name, sipp.stats)
            assert sipp.num_moves == len(moves), (inst.name, sipp.num_moves, len(moves))


def test_fast_downward_opt_equals_bfs_and_sipp():
    _exact(DEFAULT_SEEDS, "fast-downward-opt")


@pytest.mark.slow
def test_fast_downward_opt_equals_bfs_and_sipp_many():
    """65 more instances: 80 in all with the default test."""
    _exact(SLOW_SEEDS, "fast-downward-opt")


@pytest.mark.slow
def test_pyperplan_opt_equals_bfs_many():
    _exact(range(80), "pyperplan-opt", with_sipp=False)


@pytest.mark.parametrize("backend", BACKENDS)
def test_backend_end_to_end(backend):
    """Through the registry and the child process: status by optimality, a validated plan."""
    inst = small_random(3)  # 7 objects, two of which start at their goal
    res = solve(inst, backend, time_limit=60)
    assert res.status is (Status.OPTIMAL if backend in OPTIMAL else Status.FEASIBLE), res.stats
    assert validate(inst, res.moves).ok
    assert res.stats["engine"] == backend and res.stats["encoding"] == (
        "lifted" if backend == "fast-downward" else "grounded"
    )
    if backend in OPTIMAL:
        assert res.num_moves == optimum(inst)[0]
    assert res.stats["stability"] == "none" and "physics_checks" not in res.stats  # no physics by default


def test_physics_replays_symbolic_plans():
    """With --stability on, the base class replays the engine's plan like any planner's: this
    instance's start arrangement is not even stable, so no plan can stand: infeasible, as SIPP says
    (issue 10: start or goal below the margin is ``infeasible`` with a one-line reason)."""
    inst = small_random(3)
    res = solve(inst, "pyperplan-opt", time_limit=60, stability="static")
    assert res.status is Status.INFEASIBLE and res.moves == ()
    assert res.stats["reason"].startswith("the start arrangement is unstable") and res.stats["physics_checks"] >= 1


def test_weird_ids_survive_the_round_trip():
    """Export, plan, import, validate, with ids no PDDL parser would take as they are: through the
    child process on the lifted encoding, in this process on the grounded one (optimally)."""
    inst = relabel(small_random(5), WEIRD_IDS)  # 8 objects
    res = solve(inst, "fast-downward", time_limit=60)
    assert res.status is Status.FEASIBLE, res.stats
    assert {m.object for m in res.moves} <= set(WEIRD_IDS) and validate(inst, res.moves).ok
    _, moves = solve_in_process(inst, "fast-downward-opt", "grounded")
    assert {m.object for m in moves} <= set(WEIRD_IDS) and validate(inst, moves).ok
    assert len(moves) == optimum(inst)[0]


def test_any_installed_engine_by_name():
    inst = small_random(2)
    res = solve(inst, "up:pyperplan-opt", time_limit=60)
    assert res.planner == "up:pyperplan-opt" and res.status is Status.OPTIMAL
    assert res.num_moves == optimum(inst)[0]
    with pytest.raises(UnknownPlannerError, match="no-such-engine.*installed: .*fast-downward"):
        get_planner("up:no-such-engine")


def test_encoding_can_be_overridden():
    inst = small_random(2)
    res = solve(inst, "fast-downward", time_limit=60, encoding="grounded")
    assert res.stats["encoding"] == "grounded" and validate(inst, res.moves).ok
    with pytest.raises(InputError, match="option encoding: got 'sideways'; choose one of: lifted, grounded"):
        solve(inst, "fast-downward", time_limit=60, encoding="sideways")


# --- engines that misbehave: a fake child instead of unified-planning ---------------------------


class _Fake(SymbolicPlanner):
    name = "fake"
    engine = "fake"
    script = ""

    def child_command(self, domain, problem, out, timeout):
        return [sys.executable, "-c", self.script, str(out)]


def test_hanging_engine_is_killed_at_its_limit(tmp_path):
    """The fake engine sleeps and leaves a sleeping grandchild (as Fast Downward's search would)."""
    pidfile = tmp_path / "grandchild.pid"

    class Sleeper(_Fake):
        script = (
            "import subprocess, sys, time;"
            "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(120)']);"
            f"open({str(pidfile)!r}, 'w').write(str(p.pid));"
            "time.sleep(120)"
        )

    t0 = time.perf_counter()
    res = Sleeper().solve(small_random(2), Options(time_limit=1.5))
    elapsed = time.perf_counter() - t0
    assert res.status is Status.TIMEOUT and res.moves == ()
    assert 1.5 <= elapsed < 1.5 + 3.0, elapsed
    assert "time limit" in res.stats["error"]
    pid = int(pidfile.read_text())
    for _ in range(50):
        if _dead(pid):
            break
        time.sleep(0.1)
    assert _dead(pid), "the engine's grandchild outlived the time limit"


def test_crashing_engine_gives_error_with_one_line():
    class Crasher(_Fake):
        script = (
            "import sys;"
            "sys.stderr.write('Traceback (most recent call last):\\n  ...\\nMemoryError: boom\\n');"
            "sys.exit(3)"
        )

    res = Crasher().solve(small_random(2), Options(time_limit=30))
    assert res.status is Status.ERROR and res.moves == ()
    assert res.stats["error"] == "engine process ended (exit code 3) with no result: MemoryError: boom"


def test_engine_naming_an_unknown_action_gives_error():
    class Liar(_Fake):
        script = (
            "import json, sys;"
            "res = {'status': 'SOLVED_OPTIMALLY', 'engine': 'liar', 'steps': [['fly-away', []]]};"
            "json.dump(res, open(sys.argv[1], 'w'))"
        )

    res = Liar().solve(small_random(2), Options(time_limit=30))
    assert res.status is Status.ERROR
    assert "fly-away" in res.stats["error"] and "\n" not in res.stats["error"]


@pytest.mark.parametrize(
    "up_status, expected",
    [("UNSOLVABLE_PROVEN", Status.INFEASIBLE), ("TIMEOUT", Status.TIMEOUT), ("MEMOUT", Status.ERROR)],
)
def test_engine_statuses_without_a_plan(up_status, expected):
    class Reporter(_Fake):
        script = f"import json, sys; json.dump({{'status': {up_status!r}, 'steps': []}}, open(sys.argv[1], 'w'))"

    res = Reporter().solve(small_random(2), Options(time_limit=30))
    assert res.status is expected and res.moves == ()
    assert res.stats["engine_status"] == up_status


def test_child_reports_a_broken_task_as_one_line(tmp_path):
    (tmp_path / "d.pddl").write_text("(define (domain broken) (:predicates (p)")
    (tmp_path / "p.pddl").write_text("(define (problem q) (:domain broken))")
    out = tmp_path / "out.json"
    assert child_main(["fast-downward-opt", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), str(out)]) == 0
    res = json.loads(out.read_text())
    assert set(res) == {"error"} and res["error"] and "\n" not in res["error"]


def test_memory_cap_reaches_the_engine():
    """The real child under a cap too small to even import unified-planning: an error, not a crash."""
    res = solve(small_random(2), "pyperplan-opt", time_limit=60, memory_mb=40)
    assert res.status is Status.ERROR, res.stats
    assert "MemoryError" in res.stats["error"] or "Cannot allocate memory" in res.stats["error"], res.stats
    assert "\n" not in res.stats["error"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal is Linux-only")
def test_engine_dies_with_a_killed_parent(tmp_path):
    """Kill the mortplan process itself mid-run: the engine child and its grandchild go too."""
    import signal
    import subprocess

    pids = tmp_path / "pids"
    child = (
        "import os, subprocess, sys, time;"
        "from mortplan.procs import die_with_parent; die_with_parent();"
        "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(120)']);"
        f"open({str(pids)!r}, 'w').write(f'{{os.getpid()}} {{p.pid}}');"
        "time.sleep(120)"
    )
    parent = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from instances import small_random\n"
        "from mortplan.planners.base import Options\n"
        "from mortplan.planners.symbolic import SymbolicPlanner\n"
        "class Fake(SymbolicPlanner):\n"
        "    name = engine = 'fake'\n"
        f"    def child_command(self, *a): return [sys.executable, '-c', {child!r}]\n"
        "Fake().solve(small_random(2), Options(time_limit=120))"
    )
    proc = subprocess.Popen([sys.executable, "-c", parent, str(Path(__file__).parent)])
    for _ in range(200):
        if pids.exists() and len(pids.read_text().split()) == 2:
            break
        time.sleep(0.05)
    engine, grandchild = map(int, pids.read_text().split())
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    for _ in range(50):
        if _dead(engine) and _dead(grandchild):
            break
        time.sleep(0.1)
    assert _dead(engine) and _dead(grandchild), "the engine outlived the killed parent"


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_real_engine_killed_mid_search_leaves_nothing_running():
    """SymK on the 78-object 2D pyramid is deep in a silent search when the limit comes (its
    process is in a session of its own, as unified-planning starts every engine): nothing that
    carries this test's pid as its run's parent may be left alive."""
    import os

    from mortplan import scenarios
    from mortplan.procs import PARENT_ENV

    res = solve(scenarios.pyramid2d(12, "in-place", 0), "symk-opt", time_limit=30, stability="none")
    assert res.status is Status.TIMEOUT, res.stats
    time.sleep(0.5)
    mark = f"{PARENT_ENV}={os.getpid()}".encode()
    left = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/environ", "rb") as f:
                    if mark in f.read().split(b"\0"):
                        left.append(int(entry))
            except OSError:
                pass
    assert not [p for p in left if not _dead(p)], f"engine processes outlived the limit: {left}"
