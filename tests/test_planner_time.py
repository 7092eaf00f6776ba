"""Fair timing: every results.csv row keeps the whole run's wall time and a planner time without
process start-up and imports, and the report shows both and says which the plots use."""

from __future__ import annotations

from mortplan.bench.report import build_report
from mortplan.bench.results import read_results
from mortplan.bench.runner import compare
from mortplan.model.io import load_plan



def _suite(tmp_path, backends: list[str], time_limit: float, instances: int):
    path = tmp_path / "s.toml"
    path.write_text(
        f"backends = {backends!r}\ntime_limit = {time_limit}\ngrace = 0.5\n\n"
        '[[group]]\nscenario = "pyramid2d"\nlayouts = ["in-place"]\nlayers = [3]\n'
        f"instances = {instances}\n".replace("'", '"')
    )
    return str(path)


def test_planner_time_is_below_wall_time_in_every_row(tmp_path):
    suite = _suite(tmp_path, ["sipp", "greedy", "fast-downward-opt"], 30, 2)
    out = tmp_path / "run"
    compare(suite, out, jobs=2, notify=lambda m: None, progress=False)
    rows, rejected = read_results(out / "results.csv")
    assert rejected == [] and len(rows) == 6 and {r.status for r in rows} <= {"optimal", "feasible"}
    for r in rows:
        assert r.planner_s is not None and 0 < r.planner_s < r.wall_s, r
        assert r.planner_s <= r.time_s, r
        stats = load_plan(out / r.plan).stats
        if r.backend == "sipp":  # model build + solve, from sipp's own stats
            assert r.planner_s == round(stats["time_build_s"] + stats["time_solver_s"], 6)
        elif r.backend == "fast-downward-opt":  # the engine's own translate + search, far below its clock
            assert r.planner_s == stats["planner_s"] and stats["planner_s_from"] == "log"
            assert r.planner_s < stats["engine_time_s"] < r.time_s
    files = build_report(out, notify=lambda m: None)
    md = files.markdown.read_text()
    assert "median planner time (s)" in md and "median wall time (s)" in md
    assert "The time plots show planner time." in md


def test_a_killed_run_has_no_planner_time(tmp_path):
    suite = _suite(tmp_path, ["bench_planners:HangingPlanner"], 0.8, 1)
    out = tmp_path / "run"
    compare(suite, out, jobs=1, notify=lambda m: None, progress=False)
    (row,), _ = read_results(out / "results.csv")
    assert row.status == "timeout" and row.planner_s is None and row.wall_s >= 1.3
