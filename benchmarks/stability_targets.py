"""The stability targets on the paper code's 40-object piles: solve with the default test, referee in pybullet.

    python benchmarks/stability_targets.py INSTANCES \\
        --piles 1-20 --layouts inplace,disjoint --plans DIR -o docs/results/stability-targets.json

Per pile (``upstream-rp40-K-LAYOUT.json``): whether its start and goal stand in pure whole-pile
pybullet in both referee settings (:data:`mortplan.physics.bullet.REFEREE_SETTINGS`; piles whose
ends do not are skipped: no plan can make them stand); then the whole ``mortplan solve``
command (a subprocess, ``--time-limit``, wall time measured around it; ``--tilt`` as given, else
solve's default test). Every pile is solved first (the timed phase; stop starting new ones
after ``--budget`` seconds), then every returned plan is replayed arrangement by arrangement
in pure whole-pile pybullet in both settings at plain gravity, and, with ``--referee-tilt``,
with gravity tilted that much in each of 8 directions (our setting); ``--no-referee`` leaves
that to a later ``--referee-only`` run on the same output file. One JSON row per pile, the
file rewritten after each step, so a cut-off run keeps what it measured; ``--resume`` (solve)
and ``--referee-only`` (referee: only what a row lacks) go on from there, and ``--budget`` /
``--referee-budget`` bound each phase. Time the solve phase on a quiet machine and note the
load beside the numbers.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import parse_piles  # also puts this checkout's mortplan first on the path

#: the plan stats each row keeps
STAT_KEYS = (
    "iterations", "cuts", "generalised_cuts", "generalised_cut_sizes", "unresolved", "revisited", "dead_states",
    "reserve_resumed", "learned_rounds", "learned_patterns", "physics_checks", "physics_confirmed", "time_physics_s",
    "physics_pybullet_s", "time_solver_s", "sides_s", "sides_sets",
)


def _ends_stand(inst, chk) -> bool:
    from mortplan.model.instance import Loc

    return all(chk.check(inst, [loc] * len(inst)).stable for loc in (Loc.START, Loc.GOAL))


def _referee(inst, moves, chk, deadline: float | None = None) -> dict | None:
    """One plan replayed in ``chk``; None when ``deadline`` (a ``time.time()``) cut it short."""
    from mortplan.physics import replay

    t = time.perf_counter()
    rep = replay(inst, moves, chk, deadline=None if deadline is None else t + deadline - time.time())
    if not rep.complete:
        return None
    n = max(rep.checks, 1)
    return {
        "stable": rep.stable,
        "first_unstable": rep.first_unstable,
        "checks": rep.checks,
        "s_per_arrangement": round((time.perf_counter() - t) / n, 3),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="folder of upstream-rp40-*.json instances")
    ap.add_argument("--piles", default="1-20", help="pile numbers K: 1,2,3 or 1-20")
    ap.add_argument("--layouts", default="inplace,disjoint")
    ap.add_argument("--tilt", default=None, help="--tilt for solve (default: solve's own default test)")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--budget", type=float, default=None, help="seconds: start no new solve after this")
    ap.add_argument("--plans", type=Path, default=None, help="folder to keep the plans in (default: a temporary one)")
    ap.add_argument("--referee-tilt", type=float, default=0.0, help="also referee with this tilt (8 directions)")
    ap.add_argument("--no-referee", action="store_true", help="solve only; referee later with --referee-only")
    ap.add_argument("--referee-only", action="store_true", help="referee the plans of an earlier run's output")
    ap.add_argument("--jobs", type=int, default=1, help="referee this many plans/settings at once")
    ap.add_argument(
        "--referee-budget", type=float, default=None, help="seconds: start no new referee task after this (resumable)"
    )
    ap.add_argument("--resume", action="store_true", help="keep the piles an earlier run of this output already solved")
    ap.add_argument(
        "--targets", type=Path, default=None, help="tilt_margin's output: take which piles are targets from it"
    )
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        plans = a.plans or Path(tmp)
        plans.mkdir(parents=True, exist_ok=True)
        if a.referee_only:
            earlier = json.loads(a.output.read_text())
            rows = earlier["rows"]
            # the run's own settings, unless given again
            a.tilt = earlier.get("tilt") if a.tilt is None else a.tilt
            a.referee_tilt = a.referee_tilt or earlier.get("referee_tilt") or 0.0
            a.time_limit = earlier.get("time_limit", a.time_limit)
        else:
            rows = _solve_all(a, plans)
        if not a.no_referee:
            _referee_all(a, rows, plans)
    return 0


def _solve_all(a: argparse.Namespace, plans: Path) -> list[dict]:
    """The timed phase: the ends check and the whole ``mortplan solve`` command per pile."""
    from mortplan.model.io import load_instance, load_plan
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    mortplan = [sys.executable, "-m", "mortplan"]
    rows: list[dict] = []
    done: dict[str, dict] = {}
    if a.resume and a.output.exists():
        done = {r["instance"]: r for r in json.loads(a.output.read_text())["rows"] if "wall_s" in r or not r["ends_stand"]}
    t_start = time.perf_counter()
    checkers = {name: BulletChecker(**kw) for name, kw in REFEREE_SETTINGS.items()}  # type: ignore[arg-type]
    known = {}
    if a.targets is not None:
        known = {r["instance"]: r["target"] for r in json.loads(a.targets.read_text())["rows"]}
    try:
        # piles outer, layouts inner: a run cut short still has both layouts
        for k in parse_piles(a.piles):
            for layout in a.layouts.split(","):
                if a.budget is not None and time.perf_counter() - t_start > a.budget:
                    return rows
                path = a.folder / f"upstream-rp40-{k}-{layout}.json"
                if f"upstream-rp40-{k}-{layout}" in done:
                    rows.append(done[f"upstream-rp40-{k}-{layout}"])
                    continue
                inst = load_instance(path)
                row: dict = {"instance": inst.name, "layout": layout, "path": path.name}  # in the folder argument
                if inst.name in known:
                    row["ends_stand"] = known[inst.name]
                else:
                    row["ends_stand"] = all(_ends_stand(inst, c) for c in checkers.values())
                if row["ends_stand"]:
                    plan_path = plans / f"{inst.name}.plan.json"
                    plan_path.unlink(missing_ok=True)
                    cmd = [*mortplan, "solve", str(path), "--backend", "sipp", "--time-limit", str(a.time_limit)]
                    if a.tilt is not None:
                        cmd += ["--tilt", str(a.tilt)]
                    t = time.perf_counter()
                    proc = subprocess.run([*cmd, "-o", str(plan_path)], capture_output=True, text=True, check=False)
                    row["wall_s"] = round(time.perf_counter() - t, 2)
                    row["summary"] = proc.stdout.strip().splitlines()[0] if proc.stdout.strip() else proc.stderr[-300:]
                    res = load_plan(plan_path) if plan_path.exists() else None
                    if res is not None:
                        row.update(status=res.status.value, moves=len(res.moves), reason=res.stats.get("reason"))
                        for key in STAT_KEYS:
                            row[key] = res.stats.get(key)
                        if res.moves:
                            row["plan"] = plan_path.name  # in --plans
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
                _write(a.output, rows, a)
    finally:
        for c in checkers.values():
            c.close()
    return rows


def _referee_task(path: str, plan: str, setting: str, deadline: float | None = None) -> dict | None:
    """One plan in one referee setting (a worker process: its own pybullet client); None when
    ``deadline`` (a ``time.time()``) came first."""
    from mortplan.model.io import load_instance, load_plan
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    kw = REFEREE_SETTINGS.get(setting) or {"tilt": float(setting.removeprefix("tilt_"))}
    with BulletChecker(**kw) as chk:  # type: ignore[arg-type]
        return _referee(load_instance(Path(path)), load_plan(Path(plan)).moves, chk, deadline)


def _referee_all(a: argparse.Namespace, rows: list[dict], plans: Path) -> None:
    """Every returned plan, arrangement by arrangement, in pure whole-pile pybullet
    (``--jobs`` plans and settings at a time)."""
    from concurrent.futures import ProcessPoolExecutor

    from mortplan.physics.bullet import REFEREE_SETTINGS

    # pybullet's own setting first (cheaper, and the softer one): a run cut short has it for most plans
    settings = sorted(REFEREE_SETTINGS, key=lambda n: n != "pybullet-default")
    settings += [f"tilt_{a.referee_tilt:g}"] if a.referee_tilt else []
    tasks = [
        (row, name)
        for name in settings
        for row in rows
        if row.get("plan") and (plans / row["plan"]).exists() and f"referee_{name}" not in row
    ]
    # with a budget, a replay still running at its end is dropped (a later --referee-only redoes it)
    deadline = None if a.referee_budget is None else time.time() + a.referee_budget
    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        futures = {
            pool.submit(_referee_task, str(a.folder / row["path"]), str(plans / row["plan"]), name, deadline): (row, name)
            for row, name in tasks
        }
        for fut in futures:
            if deadline is not None and time.time() > deadline:
                for f in futures:
                    f.cancel()  # the ones not started
            if fut.cancelled() or fut.result() is None:
                continue
            row, name = futures[fut]
            row[f"referee_{name}"] = fut.result()
            _write(a.output, rows, a)
            print(json.dumps({"instance": row["instance"], name: row[f"referee_{name}"]}), file=sys.stderr, flush=True)


def _write(path: Path, rows: list[dict], a: argparse.Namespace) -> None:
    from mortplan.model.io import write_json_atomic

    summary = {}
    for layout in sorted({r["layout"] for r in rows}):
        rs = [r for r in rows if r["layout"] == layout and r["ends_stand"]]
        walls = [r["wall_s"] for r in rs if "wall_s" in r]
        planned = [r for r in rs if r.get("moves")]
        refereed = [r for r in planned if all(f"referee_{n}" in r for n in ("mortplan", "pybullet-default"))]
        per_sim = [r["physics_pybullet_s"] / r["physics_confirmed"] for r in rs if r.get("physics_confirmed")]
        summary[layout] = {
            "piles": len(rs),
            "statuses": {s: sum(r.get("status") == s for r in rs) for s in sorted({str(r.get("status")) for r in rs})},
            "median_wall_s": statistics.median(walls) if walls else None,
            "max_wall_s": max(walls) if walls else None,
            "plans": len(planned),
            "plans_refereed": len(refereed),
            "plans_standing_both_settings": sum(
                all(r[f"referee_{n}"]["stable"] for n in ("mortplan", "pybullet-default")) for r in refereed
            ),
            "median_planner_pybullet_s_per_simulated_arrangement": statistics.median(per_sim) if per_sim else None,
        }
        if a.referee_tilt:
            tag = f"tilt_{a.referee_tilt:g}"
            judged = [r[f"referee_{tag}"] for r in planned if f"referee_{tag}" in r]
            summary[layout][f"plans_standing_{tag}"] = sum(j["stable"] for j in judged)
            summary[layout][f"plans_refereed_{tag}"] = len(judged)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = {"tilt": a.tilt, "time_limit": a.time_limit, "referee_tilt": a.referee_tilt}
    write_json_atomic(path, {**head, "summary": summary, "rows": rows})


if __name__ == "__main__":
    sys.exit(main())
