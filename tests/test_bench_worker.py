"""One run per worker process: hung engines are killed at their limit, crashes are results, plans are re-checked."""

from __future__ import annotations

import os
import time

import pytest
from bench_planners import PIDFILE_ENV

from mortplan import pyramid2d
from mortplan.bench.jobs import Job
from mortplan.bench.results import read_results
from mortplan.bench.runner import _record
from mortplan.bench.suites import Entry
from mortplan.bench.worker import RunOutcome, Task, run_task
from mortplan.model.io import instance_to_json, load_plan


def _task(backend, time_limit=5.0, grace=1.0, inst=None):
    inst = inst or pyramid2d(2, "in-place", seed=0)
    return Task(inst.name, backend, instance_to_json(inst), time_limit, "none", 1, 0, grace)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0); it is dead for our purpose
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


def test_a_hanging_engine_is_killed_at_its_limit_with_its_children(tmp_path, monkeypatch):
    pidfile = tmp_path / "child.pid"
    monkeypatch.setenv(PIDFILE_ENV, str(pidfile))
    t0 = time.monotonic()
    out = run_task(_task("bench_planners:HangingPlanner", time_limit=0.5, grace=1.0))
    took = time.monotonic() - t0
    assert out.plan_json["status"] == "timeout"
    assert "killed after" in out.plan_json["stats"]["error"]
    # killed at time limit + grace (1.5 s), not before, and not much after
    assert 1.5 <= out.wall_s <= took < 6
    grandchild = int(pidfile.read_text())
    deadline = time.monotonic() + 3
    while _alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(grandchild), "the engine's own subprocess outlived the kill"


def test_a_crashing_worker_is_an_error_row_not_a_crash():
    out = run_task(_task("bench_planners:CrashingPlanner"))
    assert out.plan_json["status"] == "error"
    assert "worker died (exit code 7)" in out.plan_json["stats"]["error"]


def test_a_good_run_returns_the_planners_plan():
    out = run_task(_task("bench_planners:BfsPlanner"))
    assert out.plan_json["status"] == "optimal"
    assert out.plan_json["planner"] == "bfs-test"
    assert len(out.plan_json["moves"]) == out.plan_json["stats"]["moves"] > 0


def test_an_unknown_backend_path_is_an_error_row():
    out = run_task(_task("no_such_module_xyz:Planner"))
    assert out.plan_json["status"] == "error"
    assert "no_such_module_xyz" in out.plan_json["stats"]["error"]


def _entry(inst):
    return Entry(inst, "pyramid2d", "in-place", 0, ("x",), 5.0, "none")


@pytest.mark.parametrize("tamper", ["illegal", "incomplete"])
def test_the_runner_validates_the_workers_plan_itself(tmp_path, tamper):
    """A worker's answer is not trusted: an illegal or incomplete plan becomes an error row, its moves kept aside."""
    inst = pyramid2d(3, "in-place", seed=1)
    good = run_task(_task("naive", inst=inst)).plan_json
    assert good["status"] == "feasible"
    bad = dict(good)
    # dropping the first move makes the plan pick a blocked object or leave one short of its goal
    bad["moves"] = good["moves"][1:] if tamper == "illegal" else good["moves"][:-1]
    (tmp_path / "plans").mkdir()
    task = _task("naive", inst=inst)
    row, illegal = _record(Job(task, _entry(inst)), RunOutcome(bad, 0.5), tmp_path, {})
    assert illegal
    assert row.status == "error" and row.moves is None
    assert "illegal plan rejected by the validator" in row.error
    saved = load_plan(tmp_path / row.plan)
    assert saved.status.value == "error" and saved.moves == ()
    assert len(saved.stats["rejected_moves"]) == len(bad["moves"])
    rows, rejected = read_results(tmp_path / "results.csv")
    assert rows == [row] and rejected == []
