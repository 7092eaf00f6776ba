"""fast-downward-opt vs SIPP on in-place 2D and 3D pyramids of growing size, until fast-downward-opt
gives up at the time limit (docs/benchmarks.md, section "PDDL").

    python -m mortplan.benchmarks.pddl_bench -o results/pddl.json            # run, write the numbers
    python -m mortplan.benchmarks.pddl_bench --table results/pddl.json        # print the markdown table

Both planners solve the combinatorial problem (stability ``none``: the PDDL encodings have no
physics), single-threaded, with the same time limit. A scenario stops growing after the first
size at which fast-downward-opt fails on some seed. fast-downward-opt's time is the wall time of
the whole run (export, child process, unified-planning, Fast Downward); ``engine_solve_s`` is the
engine's own solve call. The JSON is rewritten after every size, so an interrupted run keeps what
it measured.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from statistics import mean
from typing import Any

SCENARIOS = ("pyramid2d", "pyramid3d")
BACKENDS = ("fast-downward-opt", "sipp")
MAX_LAYERS = {"pyramid2d": 40, "pyramid3d": 16}  # safety caps; fast-downward-opt gives up well before


def run(
    seeds: Sequence[int],
    time_limit: float,
    memory_mb: int,
    save: Callable[[list[dict[str, Any]]], None],
    log: Callable[[str], None] = print,
) -> list[dict[str, Any]]:
    """Measure every (scenario, size, seed, backend); ``save(rows)`` is called after each size."""
    from .. import scenarios, solve

    rows: list[dict[str, Any]] = []
    for scenario in SCENARIOS:
        for layers in range(2, MAX_LAYERS[scenario] + 1):
            gave_up = False
            for seed in seeds:
                inst = getattr(scenarios, scenario)(layers, "in-place", seed)
                for backend in BACKENDS:
                    extra = {"memory_mb": memory_mb} if backend == "fast-downward-opt" else {}
                    res = solve(inst, backend, time_limit=time_limit, threads=1, stability="none", **extra)
                    row = {
                        "scenario": scenario,
                        "layers": layers,
                        "objects": len(inst),
                        "seed": seed,
                        "backend": backend,
                        "status": res.status.value,
                        "moves": res.num_moves if res.status.has_plan else None,
                        "buffer_moves": res.buffer_moves if res.status.has_plan else None,
                        "time_s": res.stats.get("time_s"),
                        "engine_solve_s": res.stats.get("engine_solve_s"),
                        "error": res.stats.get("error"),
                    }
                    rows.append(row)
                    what = f"{row['status']}, {row['moves']} moves, {row['time_s']:.2f} s"
                    log(f"{inst.name} ({len(inst)} objects) {backend}: {what}")
                    if backend == "fast-downward-opt" and res.status.value != "optimal":
                        gave_up = True
            save(rows)
            if gave_up:
                break
    return rows


def _cell(vals: list[float], fmt: str = "{:.2f}") -> str:
    return fmt.format(mean(vals)) if vals else "-"


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table of docs/benchmarks.md: one line per scenario and size, means over seeds."""
    out = [
        "| scenario | layers | objects | fd-opt solved | fd-opt time (s) | fd-opt engine (s) | fd-opt moves "
        "| SIPP solved | SIPP time (s) | SIPP moves | same length |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    keys = sorted({(r["scenario"], r["layers"]) for r in rows}, key=lambda k: (SCENARIOS.index(k[0]), k[1]))
    for scenario, layers in keys:
        sel = [r for r in rows if (r["scenario"], r["layers"]) == (scenario, layers)]
        fd = {r["seed"]: r for r in sel if r["backend"] == "fast-downward-opt"}
        sp = {r["seed"]: r for r in sel if r["backend"] == "sipp"}
        fd_ok = [r for r in fd.values() if r["status"] == "optimal"]
        sp_ok = [r for r in sp.values() if r["status"] == "optimal"]
        both = [s for s in fd if fd[s]["status"] == "optimal" and sp.get(s, {}).get("status") == "optimal"]
        same = sum(fd[s]["moves"] == sp[s]["moves"] for s in both)
        fails = sorted({r["status"] for r in fd.values() if r["status"] != "optimal"})
        solved = f"{len(fd_ok)}/{len(fd)}" + (f" ({', '.join(fails)})" if fails else "")
        fd_engine = [r["engine_solve_s"] for r in fd_ok if r["engine_solve_s"] is not None]
        cells = [
            scenario,
            str(layers),
            str(sel[0]["objects"]),
            solved,
            _cell([r["time_s"] for r in fd_ok]),
            _cell(fd_engine),
            _cell([r["moves"] for r in fd_ok], "{:.1f}"),
            f"{len(sp_ok)}/{len(sp)}",
            _cell([r["time_s"] for r in sp_ok]),
            _cell([r["moves"] for r in sp_ok], "{:.1f}"),
            f"{same}/{len(both)}",
        ]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mortplan.benchmarks.pddl_bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", help="JSON file to write the measurements to")
    ap.add_argument("--table", metavar="JSON", help="print the markdown table of a results file and exit")
    ap.add_argument("--seeds", type=int, default=3, help="instances per size (seeds 0..N-1)")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--memory-mb", type=int, default=4096, help="memory cap of the Fast Downward process group")
    args = ap.parse_args(argv)
    if args.table:
        with open(args.table, encoding="utf-8") as f:
            print(table(json.load(f)["rows"]))
        return 0
    if not args.output:
        ap.error("give -o FILE.json (or --table FILE.json)")
    from ..model.io import write_json_atomic

    meta = {"seeds": args.seeds, "time_limit": args.time_limit, "memory_mb": args.memory_mb, "layout": "in-place"}

    def save(rows: list[dict[str, Any]]) -> None:
        write_json_atomic(args.output, {"benchmark": "fast-downward-opt vs sipp", **meta, "rows": rows})

    rows = run(range(args.seeds), args.time_limit, args.memory_mb, save, lambda s: print(s, flush=True))
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
