"""Benchmark: SIPP's formulations and solvers and greedy side by side, on in-place pyramids.

    python benchmarks/sipp_bench.py -o results/sipp-bench.json

Pyramids need no stability checks (every intermediate arrangement of a pyramid is
stable; the paper runs them without), so every run is ``--stability none``.
For each point (scenario, layers) and seed it times the whole ``mortplan solve``
command (a fresh process: imports, load, model, solve, validate, write), then each
configuration in-process on the same instance, one after another on this machine.
It writes every row to the JSON file as it goes and prints a markdown table of
medians at the end (the table in docs/benchmarks.md comes from here).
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

from common import parse_points

POINTS = [("pyramid2d", 11), ("pyramid3d", 5), ("pyramid2d", 15), ("pyramid3d", 6), ("pyramid3d", 7)]
#: key -> (label, backend, options)
CONFIGS = {
    "sipp": ("sipp: CP-SAT, kernel + potentials (default)", "sipp", {}),
    "sipp-scc": ("sipp: CP-SAT, components + potentials (no DFVS reductions)", "sipp", {"reductions": False}),
    "sipp-perm": (
        "sipp: CP-SAT, the paper's permutation model, whole graph, no hint",
        "sipp",
        {"formulation": "perm", "decompose": False, "warm_start": False},
    ),
    "sipp-cycles": (
        "sipp: lazy cycle hitting set, search auto (RC2 up to 400 objects)", "sipp", {"formulation": "cycles"}
    ),
    "sipp-cycles-core": (
        "sipp: CP-SAT, lazy cycle hitting set, core-guided proof", "sipp", {"formulation": "cycles", "search": "core"}
    ),
    "sipp-cycles-mip": ("sipp: SCIP, lazy cycle hitting set", "sipp", {"formulation": "cycles", "solver": "mip"}),
    "sipp-mip": ("sipp: MIP twin (SCIP)", "sipp", {"solver": "mip"}),
    "greedy": ("greedy", "greedy", {}),
}


def _whole_command(instance_path: Path, time_limit: float) -> tuple[float, str]:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "plan.json"
        t = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "mortplan",
                "solve",
                str(instance_path),
                "--backend",
                "sipp",
                "--stability",
                "none",
                "--time-limit",
                str(time_limit),
                "-o",
                str(out),
            ],
            check=False,
            capture_output=True,
        )
        dt = time.perf_counter() - t
        status = json.loads(out.read_text())["status"] if out.exists() else "error"
    return dt, status


def run(points, seeds, configs, time_limit: float, out: Path) -> list[dict]:
    from mortplan import scenarios, solve
    from mortplan.model.io import save_instance

    rows: list[dict] = []
    out.parent.mkdir(parents=True, exist_ok=True)
    warm = scenarios.pyramid2d(3, "in-place", 0)  # load ortools and SCIP before anything is timed
    for key in configs:
        solve(warm, CONFIGS[key][1], stability="none", **CONFIGS[key][2])
    with tempfile.TemporaryDirectory() as d:
        for scenario, layers in points:
            for seed in seeds:
                inst = getattr(scenarios, scenario)(layers, "in-place", seed)
                path = Path(d) / f"{inst.name}.json"
                save_instance(inst, path)
                dt, status = _whole_command(path, time_limit)
                rows.append(
                    dict(
                        scenario=scenario,
                        n=len(inst),
                        seed=seed,
                        config="whole command: mortplan solve --backend sipp --stability none",
                        status=status,
                        time_s=dt,
                    )
                )
                for key in configs:
                    name, backend, extra = CONFIGS[key]
                    t = time.perf_counter()
                    res = solve(inst, backend, time_limit=time_limit, stability="none", **extra)
                    rows.append(
                        dict(
                            scenario=scenario,
                            n=len(inst),
                            seed=seed,
                            config=name,
                            status=res.status.value,
                            time_s=time.perf_counter() - t,
                            moves=res.num_moves,
                            buffer_moves=res.buffer_moves,
                            gap=res.stats.get("gap"),
                        )
                    )
                    print(
                        f"{inst.name} {name}: {res.status.value} {res.num_moves} moves {rows[-1]['time_s']:.2f} s",
                        file=sys.stderr,
                        flush=True,
                    )
                out.write_text(json.dumps({"time_limit_s": time_limit, "rows": rows}, indent=1))
    return rows


def table(rows: list[dict]) -> str:
    keys = []
    for r in rows:
        k = (r["scenario"], r["n"], r["config"])
        if k not in keys:
            keys.append(k)
    lines = [
        "| scenario | n | configuration | median time (s) | max time (s) | proven optimal | median buffer moves |",
        "|---|---:|---|---:|---:|---:|---:|",
    ]
    for k in keys:
        rs = [r for r in rows if (r["scenario"], r["n"], r["config"]) == k]
        times = [r["time_s"] for r in rs]
        opt = sum(r["status"] == "optimal" for r in rs)
        buf = [r["buffer_moves"] for r in rs if "buffer_moves" in r]
        med_buf = f"{statistics.median(buf):g}" if buf else ""
        lines.append(
            f"| {k[0]} in place | {k[1]} | {k[2]} | {statistics.median(times):.2f} | {max(times):.2f} | "
            f"{opt}/{len(rs)} | {med_buf} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=Path("results/sipp-bench.json"))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated; default all")
    ap.add_argument("--points", default=None, help="e.g. pyramid2d:11,pyramid3d:5 (default: all five)")
    a = ap.parse_args(argv)
    points = POINTS if not a.points else parse_points(a.points)
    configs = [c for c in a.configs.split(",") if c]
    rows = run(points, range(a.seeds), configs, a.time_limit, a.output)
    md = table(rows)
    a.output.with_suffix(".md").write_text(md + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
