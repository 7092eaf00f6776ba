"""Benchmark: SIPP at up to a thousand blocks, against a target time per size.

    python benchmarks/sipp_scale.py -o docs/results/sipp-scale.json

Each run is the whole command ``mortplan solve <instance> --backend sipp --stability none
--time-limit L`` in a fresh process (imports, load, kernel, solve, validate, write), timed
from outside, with the child's peak resident memory (``wait4``). The plan it writes is
loaded and replayed through the validator again. Rows go to the JSON file as they come;
the markdown table of medians over the seeds (``.md`` beside it) is what docs/benchmarks.md
quotes. Run it on a quiet machine and note the load beside the numbers.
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

from common import parse_points

#: (scenario, size, time limit s, target): the target is the whole command's wall time
POINTS = [
    ("pyramid2d", 11, 10, "< 1 s"),
    ("pyramid3d", 5, 10, "< 1 s"),
    ("random_pile", 200, 30, "no regression (0.6 s)"),
    ("pyramid3d", 9, 30, "optimal <= 10 s"),
    ("pyramid2d", 44, 30, "optimal <= 10 s"),
    ("pyramid3d", 11, 60, "optimal <= 60 s"),
    ("pyramid3d", 14, 300, "optimal <= 600 s or gap <= 1 % at 300 s"),
]


def _instance(scenario: str, size: int, seed: int, cache: Path | None = None):
    """The in-place instance, read from ``cache`` if an earlier run wrote it there (a random
    pile of 200 takes minutes to generate on a loaded machine; its solve takes a second)."""
    from mortplan import scenarios
    from mortplan.model.io import load_instance, save_instance

    path = cache / f"{scenario}-{size}-s{seed}.json" if cache else None
    if path and path.exists():
        return load_instance(path)
    inst = getattr(scenarios, scenario)(size, "in-place", seed)
    if path:
        cache.mkdir(parents=True, exist_ok=True)
        save_instance(inst, path)
    return inst


def _whole_command(path: Path, plan: Path, time_limit: float, extra: list[str]) -> tuple[float, int, int]:
    """(wall seconds, exit code, peak RSS in MiB) of one ``mortplan solve`` process."""
    cmd = [sys.executable, "-m", "mortplan", "solve", str(path), "--backend", "sipp", "--stability", "none"]
    cmd += ["--time-limit", str(time_limit), "-o", str(plan), *extra]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    dt = time.perf_counter() - t
    return dt, os.waitstatus_to_exitcode(status), usage.ru_maxrss // 1024


def run(points, seeds, out: Path, extra: list[str], cache: Path | None = None) -> list[dict]:
    from mortplan import validate
    from mortplan.model.io import load_plan, save_instance

    rows: list[dict] = []
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as d:
        for scenario, size, limit, target in points:
            for seed in seeds:
                inst = _instance(scenario, size, seed, cache)
                path, plan = Path(d) / f"{inst.name}.json", Path(d) / f"{inst.name}.plan.json"
                save_instance(inst, path)
                dt, code, rss = _whole_command(path, plan, limit, extra)
                row = dict(instance=inst.name, scenario=scenario, n=len(inst), seed=seed, time_limit_s=limit,
                           target=target, exit=code, time_s=round(dt, 3), peak_rss_mib=rss)
                if plan.exists():
                    res = load_plan(plan)
                    s = res.stats
                    row.update(status=res.status.value, moves=len(res.moves), bound=s.get("best_bound"),
                               gap=s.get("gap"), kernel=s.get("largest_component"),
                               solver_s=s.get("time_solver_s"), improvements=len(s.get("incumbents", ())),
                               valid=validate(inst, res.moves).ok if res.moves else None)
                    plan.unlink()
                else:
                    row.update(status="error")
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
                out.write_text(json.dumps({"command": "mortplan solve --backend sipp --stability none", "rows": rows},
                                          indent=1))
    return rows


def table(rows: list[dict]) -> str:
    lines = [
        "| instance | n | limit (s) | median time (s) | max time (s) | proven optimal | median gap | "
        "peak RSS (MiB) | kernel | target |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    keys = list(dict.fromkeys((r["scenario"], r["n"]) for r in rows))
    for k in keys:
        rs = [r for r in rows if (r["scenario"], r["n"]) == k]
        times = [r["time_s"] for r in rs]
        gaps = [r["gap"] for r in rs if r.get("gap") is not None]
        opt = sum(r.get("status") == "optimal" for r in rs)
        gap = f"{100 * statistics.median(gaps):.2f} %" if gaps else ""
        kern = statistics.median(r["kernel"] for r in rs if r.get("kernel") is not None)
        lines.append(
            f"| {k[0]} | {k[1]} | {rs[0]['time_limit_s']} | {statistics.median(times):.2f} | {max(times):.2f} | "
            f"{opt}/{len(rs)} | {gap} | {max(r['peak_rss_mib'] for r in rs)} | {kern:g} | {rs[0]['target']} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=Path("results/sipp-scale.json"))
    ap.add_argument("--seeds", default="1,2,3", help="comma-separated (default 1,2,3)")
    ap.add_argument("--points", default=None, help="e.g. pyramid3d:9,pyramid2d:44 (default: every point of POINTS)")
    ap.add_argument("--instances", type=Path, default=None, help="folder to keep generated instances in")
    ap.add_argument("--extra", default="", help="more solve arguments, e.g. '--threads 2'")
    a = ap.parse_args(argv)
    points = POINTS
    if a.points:
        want = set(parse_points(a.points))
        points = [p for p in POINTS if (p[0], p[1]) in want]
    seeds = [int(s) for s in a.seeds.split(",")]
    rows = run(points, seeds, a.output, a.extra.split(), a.instances)
    md = table(rows)
    a.output.with_suffix(".md").write_text(md + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
