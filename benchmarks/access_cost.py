"""What the arm's access costs: sipp with and without ``--robot panda``, executed by the simulated Panda.

    python benchmarks/access_cost.py --instances DIR --sizes 40 --ends-from docs/results/stability-targets.json \\
        -o docs/results/access-cost-rp40.json
    python benchmarks/access_cost.py --instances DIR --sizes 20,30 --no-referee -o docs/results/access-cost-rp20-30.json
    python benchmarks/access_cost.py --instances DIR --pyramids --sizes none --no-referee \\
        -o docs/results/access-cost-pyramids.json

DIR holds the paper code's instances in mortplan's format (``upstream-rpN-K-LAYOUT.json``,
``upstream-pyramid*.json``). Per instance, the whole ``mortplan solve --backend sipp`` command
runs twice (a subprocess, ``--time-limit``, wall time measured around it; the default
stability test): with the paper's rule book and with ``--robot panda`` (default scale). Both
plans are then executed (``mortplan.execute``, default scale), and, unless ``--no-referee``,
the ``--robot`` plan is replayed arrangement by arrangement in pure whole-pile pybullet in both
referee settings. ``--ends-from`` takes whether a pile's start and goal stand in both referee
settings from an earlier stability-targets output (piles whose ends do not are skipped, as the
targets say); without it every instance counts. One JSON row per instance; the file is
rewritten after each one, so a cut-off run keeps what it measured; ``--resume`` goes on.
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

from common import CHECKOUT as ROOT
from common import parse_piles


def _instances(a: argparse.Namespace) -> list[Path]:
    paths = []
    if a.sizes != "none":
        for k in parse_piles(a.piles):
            for n in a.sizes.split(","):
                for layout in a.layouts.split(","):
                    p = a.instances / f"upstream-rp{n}-{k}-{layout}.json"
                    if p.exists():
                        paths.append(p)
    if a.pyramids:
        paths += sorted(a.instances.glob("upstream-pyramid*.json"))
    if a.glob:
        paths += sorted(a.instances.glob(a.glob))
    return paths


def _solve(path: Path, plan: Path, robot: bool, time_limit: float, stability: str | None = None) -> dict:
    from mortplan.model.io import load_plan

    cmd = [sys.executable, "-m", "mortplan", "solve", str(path), "--backend", "sipp", "--time-limit", str(time_limit)]
    if robot:
        cmd += ["--robot", "panda"]
    if stability is not None:
        cmd += ["--stability", stability]
    plan.unlink(missing_ok=True)
    t = time.perf_counter()
    proc = subprocess.run([*cmd, "-o", str(plan)], capture_output=True, text=True, check=False, cwd=ROOT)
    out: dict = {"wall_s": round(time.perf_counter() - t, 2)}
    out["summary"] = proc.stdout.strip().splitlines()[0] if proc.stdout.strip() else proc.stderr[-300:]
    if plan.exists():
        res = load_plan(plan)
        out.update(status=res.status.value, moves=len(res.moves) or None, buffer_moves=res.stats.get("buffer_moves"),
                   reason=res.stats.get("reason"), time_s=res.stats.get("time_s"))
    return out


def _execute(inst, plan: Path) -> dict:
    from mortplan.api import execute
    from mortplan.errors import InputError
    from mortplan.model.io import load_plan

    moves = load_plan(plan).moves
    t = time.perf_counter()
    try:
        rep = execute(inst, moves)
    except InputError as e:
        return {"ok": False, "check": "input", "reason": str(e), "wall_s": round(time.perf_counter() - t, 1)}
    f = rep.failure
    return {"ok": rep.ok, "check": None if f is None else f.check.value, "move": None if f is None else f.move,
            "reason": None if f is None else f.reason, "robot_time_s": round(rep.execution_time_s, 2),
            "wall_s": round(time.perf_counter() - t, 1)}


def _referee(inst, plan: Path) -> dict:
    from mortplan.model.io import load_plan
    from mortplan.physics import replay
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    out = {}
    for name, kw in REFEREE_SETTINGS.items():
        with BulletChecker(**kw) as chk:  # type: ignore[arg-type]
            rep = replay(inst, load_plan(plan).moves, chk)
        out[name] = {"stable": rep.stable, "first_unstable": rep.first_unstable}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=Path, required=True, help="folder of upstream-*.json instances")
    ap.add_argument("--sizes", default="40", help="pile sizes N (upstream-rpN-*), comma separated, or none")
    ap.add_argument("--piles", default="1-20", help="pile numbers K: 1,2,3 or 1-20")
    ap.add_argument("--layouts", default="inplace,disjoint")
    ap.add_argument("--pyramids", action="store_true", help="also the upstream-pyramid*.json instances")
    ap.add_argument("--glob", default=None, help="also the instances of DIR matching this pattern (e.g. 'pyramid*.json')")
    ap.add_argument("--stability", default=None, help="--stability for both solves (default: sipp's own, pybullet)")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--ends-from", type=Path, default=None, help="stability-targets output: which piles' ends stand")
    ap.add_argument("--no-execute", action="store_true")
    ap.add_argument("--no-referee", action="store_true")
    ap.add_argument("--budget", type=float, default=None, help="seconds: start no new instance after this")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--plans", type=Path, default=None, help="folder to keep the plans in (default: a temporary one)")
    ap.add_argument("--referee-only", action="store_true",
                    help="referee the --robot plans (in --plans) of an earlier run's rows that lack it")
    ap.add_argument("--rows-from", type=Path, default=None, help="with --referee-only: the run's output to read")
    ap.add_argument("--validate-paper", action="store_true",
                    help="add where validate --robot panda refuses each paper plan (in --plans) to the rows of -o")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    from mortplan.model.instance import infer_layout
    from mortplan.model.io import load_instance

    ends = {}
    if a.ends_from is not None:
        ends = {r["instance"]: r["ends_stand"] for r in json.loads(a.ends_from.read_text())["rows"]}
    done = {}
    if a.resume and a.output.exists():
        done = {r["instance"]: r for r in json.loads(a.output.read_text())["rows"]}
    rows: list[dict] = []
    t0 = time.perf_counter()
    if a.validate_paper:
        from mortplan.model.io import load_plan
        from mortplan.model.tool import Robot
        from mortplan.rules import validate

        rows = json.loads(a.output.read_text())["rows"]
        for row in rows:
            plan = a.plans / f"{row['instance']}.paper.json"
            if row.get("paper", {}).get("moves") and plan.exists():
                inst = load_instance(a.instances / f"{row['instance']}.json")
                v = validate(inst, load_plan(plan).moves, robot=Robot())
                row["paper"]["validate_robot_failed_move"] = v.failed_move if not v.ok else None
        _write(a, rows)
        return 0
    if a.referee_only:
        # the rows of --rows-from (default: -o itself); a separate -o lets a referee pass run beside the solves
        src = a.rows_from or a.output
        rows = json.loads(src.read_text())["rows"]
        if a.output.exists() and a.output != src:
            kept = {r["instance"]: r for r in json.loads(a.output.read_text())["rows"]}
            rows = [kept.get(r["instance"], r) if "referee" in kept.get(r["instance"], {}).get("robot", {}) else r
                    for r in rows]
        for row in rows:
            plan = a.plans / f"{row['instance']}.robot.json"
            if "robot" in row and row["robot"].get("moves") and "referee" not in row["robot"] and plan.exists():
                if a.budget is not None and time.perf_counter() - t0 > a.budget:
                    break
                row["robot"]["referee"] = _referee(load_instance(a.instances / f"{row['instance']}.json"), plan)
                print(json.dumps({row["instance"]: row["robot"]["referee"]}), file=sys.stderr, flush=True)
                _write(a, rows)
        return 0
    with tempfile.TemporaryDirectory() as scratch:
        tmp = a.plans or Path(scratch)
        tmp.mkdir(parents=True, exist_ok=True)
        for path in _instances(a):
            inst = load_instance(path)
            if inst.name in done:
                rows.append(done[inst.name])
                continue
            if a.budget is not None and time.perf_counter() - t0 > a.budget:
                break
            row: dict = {"instance": inst.name, "objects": len(inst), "layout": str(infer_layout(inst)),
                         "ends_stand": ends.get(inst.name)}
            if row["ends_stand"] is not False:
                for tag, robot in (("paper", False), ("robot", True)):
                    plan = Path(tmp) / f"{inst.name}.{tag}.json"
                    row[tag] = _solve(path, plan, robot, a.time_limit, a.stability)
                    if not a.no_execute and row[tag].get("moves"):
                        row[tag]["execute"] = _execute(inst, plan)
                    if tag == "robot" and not a.no_referee and row[tag].get("moves"):
                        row[tag]["referee"] = _referee(inst, plan)
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
            _write(a, rows)
    _write(a, rows)
    return 0


def _summary(rows: list[dict]) -> dict:
    out = {}
    for key in sorted({(r["objects"], r["layout"]) for r in rows}):
        rs = [r for r in rows if (r["objects"], r["layout"]) == key and r.get("ends_stand") is not False and "robot" in r]
        s: dict = {"instances": len(rs)}
        for tag in ("paper", "robot"):
            walls = [r[tag]["wall_s"] for r in rs]
            s[f"{tag}_statuses"] = {st: sum(r[tag].get("status") == st for r in rs)
                                    for st in sorted({str(r[tag].get("status")) for r in rs})}
            s[f"{tag}_median_wall_s"] = statistics.median(walls) if walls else None
            s[f"{tag}_max_wall_s"] = max(walls) if walls else None
            ex = [r[tag]["execute"] for r in rs if "execute" in r[tag]]
            s[f"{tag}_plans_executed"] = len(ex)
            s[f"{tag}_plans_executing_ok"] = sum(e["ok"] for e in ex)
        both = [r for r in rs if r["paper"].get("moves") and r["robot"].get("moves")]
        extra = [r["robot"]["moves"] - r["paper"]["moves"] for r in both]
        s["both_planned"] = len(both)
        s["extra_moves_total"] = sum(extra)
        s["extra_moves_max"] = max(extra) if extra else None
        s["instances_with_extra_moves"] = sum(e > 0 for e in extra)
        s["paper_moves_total"] = sum(r["paper"]["moves"] for r in both)
        hit = [r["paper"] for r in rs if r["paper"].get("execute", {}).get("check") == "collision"
               and "validate_robot_failed_move" in r["paper"]]
        s["paper_plans_colliding"] = sum(r["paper"].get("execute", {}).get("check") == "collision" for r in rs)
        s["colliding_refused_by_validate_robot_at_or_before"] = sum(
            p["validate_robot_failed_move"] is not None and p["validate_robot_failed_move"] <= p["execute"]["move"]
            for p in hit)
        ref = [r["robot"]["referee"] for r in rs if "referee" in r["robot"]]
        s["robot_plans_refereed"] = len(ref)
        s["robot_plans_standing_both_settings"] = sum(all(v["stable"] for v in x.values()) for x in ref)
        out[f"{key[0]}-{key[1]}"] = s
    return out


def _write(a: argparse.Namespace, rows: list[dict]) -> None:
    from mortplan.model.io import write_json_atomic

    a.output.parent.mkdir(parents=True, exist_ok=True)
    head = {"time_limit": a.time_limit, "stability": a.stability or "sipp's default (pybullet)"}
    write_json_atomic(a.output, {**head, "summary": _summary(rows), "rows": rows})


if __name__ == "__main__":
    sys.exit(main())
