"""Blocksworld: sipp's proven optima and whole-command times, and the planners on their own PDDL.

    python benchmarks/blocksworld.py --ipc DIR [--generated 100,250,500,1000 --seeds 3]
        [--engines fast-downward,fast-downward-opt,symk-opt] [--engine-limit 300]
        [--frontier-limit 60] -o docs/results/blocksworld.json
    python benchmarks/blocksworld.py --table docs/results/blocksworld-*.json

* sipp: every problem of the IPC folder (``domain.pddl`` + problems) and of the generated sets
  (both goal kinds) is solved by the whole command, ``python -m mortplan solve P --domain D
  --pddl-plan PLAN``, timed from outside (``command_s``: interpreter start-up, imports, reading,
  import, planning, writing). Every plan is then checked by unified-planning's sequential plan
  validator and by blocksworld's own replay (``mortplan.pddl.blocksworld.replay``), timed apart.
* LAMA (``fast-downward``): a sample of the IPC problems, one per size, sizes increasing, at
  ``--engine-limit`` seconds; it stops after two failures in a row.
* the optimal engines: one IPC problem per size, sizes increasing, at ``--frontier-limit``
  seconds, stopping after two failures in a row: the largest problem each proves.

Rows are written after every run (the file is rewritten whole), so a killed run keeps its rows.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mortplan.model.io import write_json_atomic  # noqa: E402
from mortplan.pddl.blocks_validate import read_plan_text, validate_plan  # noqa: E402
from mortplan.pddl.blocksworld import read_domain, read_problem, replay  # noqa: E402


def _shown(arg: str) -> str:
    """An argument as the record keeps it: an absolute path (a folder of this machine) by its last part."""
    return Path(arg).name if os.path.isabs(arg) else arg


def _blocks(path: Path, domain: Path) -> tuple[int, bool]:
    p = read_problem(read_domain(domain), path)
    return len(p.blocks), p.complete


def _check(domain: Path, problem: Path, plan: Path) -> dict:
    """unified-planning's verdict and the replay's, with the time each took."""
    p = read_problem(read_domain(domain), problem)
    steps = [(a, args) for _, a, args in read_plan_text(p, plan.read_text(), str(plan))]
    t0 = time.perf_counter()
    verdict = validate_plan(domain.read_text(), p, steps)
    t1 = time.perf_counter()
    wrong = replay(p, steps)
    t2 = time.perf_counter()
    return {"up_valid": verdict.ok, "up_s": round(t1 - t0, 3), "replay_valid": wrong is None,
            "replay_s": round(t2 - t1, 4), "why": None if verdict.ok and wrong is None else f"{verdict}; {wrong}"}


def run_sipp(domain: Path, problem: Path, limit: float, tmp: Path, set_name: str) -> dict:
    plan, out = tmp / "sipp.plan", tmp / "sipp.json"
    for f in (plan, out):
        f.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "mortplan", "solve", str(problem), "--domain", str(domain), "--backend", "sipp",
           "--time-limit", str(limit), "--pddl-plan", str(plan), "-o", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    command_s = time.perf_counter() - t0
    n, complete = _blocks(problem, domain)
    row = {"set": set_name, "problem": problem.stem, "blocks": n, "goal": "complete" if complete else "partial",
           "backend": "sipp", "exit": done.returncode, "command_s": round(command_s, 3)}
    if out.exists():
        res = json.loads(out.read_text())
        s = res["stats"]
        row.update(status=res["status"], moves=s.get("moves"), plan_length=s.get("plan_length"),
                   time_s=s.get("time_s"), planner_time_s=s.get("planner_time_s"),
                   build_s=s.get("time_build_s"), solver_s=s.get("time_solver_s"),
                   largest_component=s.get("largest_component"))
    else:
        row.update(status="error", error=(done.stderr or done.stdout).strip()[-300:])
    if plan.exists():
        row.update(_check(domain, problem, plan))
    return row


def run_engine(domain: Path, problem: Path, backend: str, limit: float, set_name: str) -> dict:
    from mortplan.planners.base import Options
    from mortplan.planners.blocks import solve_pddl

    n, complete = _blocks(problem, domain)
    t0 = time.perf_counter()
    run = solve_pddl(domain, problem, backend, Options(time_limit=limit))
    row = {"set": set_name, "problem": problem.stem, "blocks": n, "goal": "complete" if complete else "partial",
           "backend": backend, "status": run.result.status.value, "time_s": round(time.perf_counter() - t0, 3),
           "limit_s": limit, "planner_s": run.result.stats.get("planner_s"),
           "plan_length": run.plan_length if run.result.status.has_plan else None,
           "error": run.result.stats.get("error")}
    if run.result.status.has_plan:
        with tempfile.TemporaryDirectory() as tmp:
            plan = Path(tmp) / "p.plan"
            plan.write_text("".join(f"({' '.join((a, *args))})\n" for a, args in run.actions))
            row.update(_check(domain, problem, plan))
    return row


def _generated(sizes: list[int], seeds: int, folder: Path) -> list[Path]:
    from mortplan.scenarios.blocksworld import domain_text, problem_text, random_problem

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "domain.pddl").write_text(domain_text())
    out = []
    for n in sizes:
        for s in range(1, seeds + 1):
            for partial in (False, True):
                p = random_problem(n, s, partial)
                f = folder / f"{p.name}.pddl"
                f.write_text(problem_text(p))
                out.append(f)
    return out


def _by_size(domain: Path, probs: list[Path]) -> list[tuple[int, Path]]:
    return sorted(((_blocks(p, domain)[0], p) for p in probs), key=lambda t: (t[0], t[1].name))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ipc", type=Path, help="folder with domain.pddl and the IPC blocks problems")
    ap.add_argument("--generated", default="", help="comma-separated sizes of generated sets (both goal kinds)")
    ap.add_argument("--seeds", type=int, default=3, help="generated problems per size and goal kind")
    ap.add_argument("--sipp-limit", type=float, default=300.0)
    ap.add_argument("--engines", default="", help="comma-separated: fast-downward (sampled), and optimal engines")
    ap.add_argument("--engine-limit", type=float, default=300.0, help="seconds for LAMA")
    ap.add_argument("--frontier-limit", type=float, default=60.0, help="seconds per optimal-engine run")
    ap.add_argument("--lama-sizes", default="", help="IPC sizes LAMA gets (default: one problem per size)")
    ap.add_argument("--frontier-from", type=int, default=0, help="optimal engines: start at this many blocks")
    ap.add_argument("--no-sipp", action="store_true", help="only the engines (rows are added to -o)")
    ap.add_argument("--table", type=Path, nargs="+", help="print the markdown tables of results files (merged) and exit")
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args(argv)
    if args.table:
        merged = [r for f in args.table for r in json.loads(f.read_text())["rows"]]
        print(tables({"rows": merged}))
        return 0
    if args.output is None:
        ap.error("-o is required")
    rows: list[dict] = []
    if args.output.exists() and args.no_sipp:
        rows = json.loads(args.output.read_text())["rows"]
    meta = {"benchmark": "blocksworld: sipp vs the planners on their own PDDL", "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_at_start": os.getloadavg()[0], "command": " ".join(["python", "benchmarks/blocksworld.py", *map(_shown, argv or sys.argv[1:])])}

    def save() -> None:
        write_json_atomic(args.output, {**meta, "load_at_end": os.getloadavg()[0], "rows": rows})

    with tempfile.TemporaryDirectory(prefix="bw-bench-") as tmpd:
        tmp = Path(tmpd)
        sets: list[tuple[str, Path, list[Path]]] = []
        if args.ipc:
            d = args.ipc / "domain.pddl"
            sets.append(("ipc", d, [p for p in sorted(args.ipc.glob("*.pddl")) if p.name != "domain.pddl"]))
        if args.generated:
            sizes = [int(s) for s in args.generated.split(",") if s]
            probs = _generated(sizes, args.seeds, tmp / "gen")
            sets.append(("generated", tmp / "gen" / "domain.pddl", probs))
        if not args.no_sipp:
            for name, d, probs in sets:
                for n, p in _by_size(d, probs):
                    try:
                        rows.append(run_sipp(d, p, args.sipp_limit, tmp, name))
                    except Exception as e:  # a failure is a row, not the end of the run
                        rows.append({"set": name, "problem": p.stem, "blocks": n, "backend": "sipp", "status": "error",
                                     "command_s": None, "error": f"{type(e).__name__}: {e}"[:300]})
                    r = rows[-1]
                    print(f"{name} {p.stem}: {r.get('status')} {r.get('plan_length')} in {r.get('command_s')} s", flush=True)
                    save()
        engines = [e for e in args.engines.split(",") if e]
        ipc = [s for s in sets if s[0] == "ipc"]
        for e in engines:
            if not ipc:
                break
            _, d, probs = ipc[0]
            ordered = _by_size(d, probs)
            if e == "fast-downward":
                wanted = {int(s) for s in args.lama_sizes.split(",") if s}
                seen, pick = set(), []
                for n, p in ordered:
                    if (not wanted or n in wanted) and n not in seen:
                        seen.add(n)
                        pick.append((n, p))
                limit = args.engine_limit
            else:  # one problem per size, sizes increasing
                seen, pick = set(), []
                for n, p in ordered:
                    if n not in seen and n >= args.frontier_from:
                        seen.add(n)
                        pick.append((n, p))
                limit = args.frontier_limit
            fails = 0
            last_failed_size = None
            for n, p in pick:
                rows.append(run_engine(d, p, e, limit, "ipc"))
                r = rows[-1]
                print(f"{e} {p.stem}: {r['status']} {r.get('plan_length')} in {r['time_s']} s", flush=True)
                save()
                if r["plan_length"] is None or (e != "fast-downward" and r["status"] != "optimal"):
                    if last_failed_size != n:
                        fails += 1
                        last_failed_size = n
                    if fails >= 2:
                        break
                else:
                    fails = 0
    save()
    print(tables({**meta, "rows": rows}))
    return 0


def tables(data: dict) -> str:
    """Markdown: sipp per set and size band; LAMA against sipp's optimum; each optimal engine's frontier."""
    rows = data["rows"]
    sipp = [r for r in rows if r["backend"] == "sipp"]
    out = []
    opt = {(r["set"], r["problem"]): r.get("plan_length") for r in sipp if r.get("status") == "optimal"}
    out += ["| set | blocks | goal | problems | proven optimal | plans valid (UP + replay) | median command (s) | max command (s) |",
            "|---|---|---|---:|---:|---:|---:|---:|"]
    bands = [(1, 50), (51, 100), (101, 250), (251, 500), (501, 1000)]
    for set_name in dict.fromkeys(r["set"] for r in sipp):
        for lo, hi in bands:
            for goal in ("complete", "partial"):
                mine = [r for r in sipp if r["set"] == set_name and lo <= r["blocks"] <= hi and r["goal"] == goal]
                if not mine:
                    continue
                proven = sum(1 for r in mine if r.get("status") == "optimal")
                valid = sum(1 for r in mine if r.get("up_valid") and r.get("replay_valid"))
                times = [r["command_s"] for r in mine if r.get("command_s") is not None] or [float("nan")]
                out.append(f"| {set_name} | {lo}-{hi} | {goal} | {len(mine)} | {proven} | {valid} | "
                           f"{statistics.median(times):.2f} | {max(times):.2f} |")
    lama = [r for r in rows if r["backend"] == "fast-downward"]
    if lama:
        out += ["", "| problem | blocks | sipp optimum (actions) | LAMA plan length | LAMA / optimum | LAMA time (s) |",
                "|---|---:|---:|---:|---:|---:|"]
        for r in lama:
            o = opt.get((r["set"], r["problem"]))
            ratio = f"{r['plan_length'] / o:.3f}" if o and r.get("plan_length") else "-"
            shown = r.get("plan_length") if r.get("plan_length") is not None else r["status"]
            out.append(f"| {r['problem']} | {r['blocks']} | {o} | {shown} | {ratio} | {r['time_s']:.1f} |")
    for e in dict.fromkeys(r["backend"] for r in rows if r["backend"] not in ("sipp", "fast-downward")):
        mine = [r for r in rows if r["backend"] == e]
        proven = [r for r in mine if r["status"] == "optimal"]
        agree = sum(1 for r in proven if r.get("plan_length") == opt.get((r["set"], r["problem"])))
        largest = max((r["blocks"] for r in proven), default=0)
        first_fail = min((r["blocks"] for r in mine if r["status"] != "optimal"), default=None)
        out.append(f"\n{e}: {len(proven)} of {len(mine)} runs proven at {mine[0]['limit_s']:g} s; largest proven "
                   f"{largest} blocks; first failure at {first_fail} blocks; optimum equal to sipp's on {agree} of "
                   f"{len(proven)}")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
