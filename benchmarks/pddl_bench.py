"""The symbolic frontier: for each optimal PDDL engine, the largest in-place 2D pyramid, 3D pyramid
and random pile it solves within the time limit, next to sipp on the same instances
(docs/benchmarks.md, section "PDDL").

    python benchmarks/pddl_bench.py -o results/pddl.json                    # run, write the numbers
    python benchmarks/pddl_bench.py -o r.json --engines symk-opt --time-limit 300
    python benchmarks/pddl_bench.py --table results/pddl.json                # print the markdown tables
    python benchmarks/pddl_bench.py --merge a.json b.json -o all.json        # one file from runs at several limits

Every run is combinatorial (stability ``none``: the PDDL encodings have no physics),
single-threaded, with the same time limit. For each scenario, each engine grows through
:data:`SIZES` until the first size at which it fails on some seed; sipp solves every instance
any engine was given. Three clocks per run: ``planner_s`` (planning without process start-up
and imports: the engine's translate + search from its log, sipp's model build + solve),
``time_s`` (the planner's own clock: for an engine, export, child process, unified-planning,
engine) and ``wall_s`` (around the whole call here). The JSON is rewritten after every run, so
an interrupted measurement keeps what it measured.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from collections.abc import Callable, Sequence
from statistics import mean
from typing import Any

import common  # noqa: F401  (this checkout's mortplan first on the path)

SCENARIOS = ("pyramid2d", "pyramid3d", "random-pile")
#: sizes tried, in order: layers for pyramids, objects for random piles
SIZES: dict[str, tuple[int, ...]] = {
    "pyramid2d": (3, 5, 7, 8, 9, 10, 11, 12, 13, 14, 16, 18, 20, 25, 30, 40),
    "pyramid3d": (2, 3, 4, 5, 6, 7, 8, 10, 12, 16),
    "random-pile": (10, 15, 20, 25, 30, 40, 50, 60, 80, 100),
}
ENGINES = ("fast-downward-opt", "symk-opt", "enhsp-opt")
REFERENCE = "sipp"


def instance(scenario: str, size: int, seed: int):  # noqa: ANN201 - an Instance
    """The in-place instance of ``scenario`` at ``size`` (layers, or objects for random piles)."""
    from mortplan import scenarios

    if scenario == "random-pile":
        return scenarios.random_pile(size, "in-place", seed)
    return getattr(scenarios, scenario)(size, "in-place", seed)


def measure(inst: Any, backend: str, time_limit: float, memory_mb: int) -> dict[str, Any]:
    """One run of ``backend`` on ``inst``: status, moves and the three clocks."""
    from mortplan import solve
    from mortplan.bench.results import planner_seconds

    extra = {"memory_mb": memory_mb} if backend != REFERENCE else {}
    t0 = time.perf_counter()
    res = solve(inst, backend, time_limit=time_limit, threads=1, stability="none", **extra)
    wall = time.perf_counter() - t0
    return {
        "backend": backend,
        "status": res.status.value,
        "moves": res.num_moves if res.status.has_plan else None,
        "time_s": res.stats.get("time_s"),
        "planner_s": planner_seconds(res.stats) if res.status.has_plan else None,
        "wall_s": round(wall, 6),
        "error": res.stats.get("error"),
    }


def run(
    engines: Sequence[str],
    scenarios: Sequence[str],
    seeds: Sequence[int],
    time_limit: float,
    memory_mb: int,
    save: Callable[[list[dict[str, Any]]], None],
    log: Callable[[str], None] = print,
) -> list[dict[str, Any]]:
    """Measure every engine's frontier (see the module docstring); ``save(rows)`` after each run."""
    rows: list[dict[str, Any]] = []
    done_ref: set[str] = set()
    for scenario in scenarios:
        for engine in engines:
            for size in SIZES[scenario]:
                failed = False
                for seed in seeds:
                    inst = instance(scenario, size, seed)
                    backends = [engine] + ([REFERENCE] if inst.name not in done_ref else [])
                    done_ref.add(inst.name)
                    for backend in backends:
                        row = {"scenario": scenario, "size": size, "objects": len(inst), "seed": seed}
                        row.update(measure(inst, backend, time_limit, memory_mb))
                        rows.append(row)
                        save(rows)
                        log(
                            f"{inst.name} ({len(inst)} objects) {backend}: {row['status']}, {row['moves']} moves, "
                            f"planner {row['planner_s']} s, time {row['time_s']:.2f} s"
                        )
                        if backend == engine and row["status"] != "optimal":
                            failed = True
                if failed:
                    break
    return rows


def merge(files: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows of several result files as one set: for each (scenario, size, seed, backend) the row
    measured under the longest time limit (each row keeps its ``time_limit``), so a size that
    timed out at 60 s and was re-run at 300 s counts with its 300 s result."""
    best: dict[tuple[Any, ...], dict[str, Any]] = {}
    for f in files:
        for row in f["rows"]:
            row = {**row, "time_limit": row.get("time_limit", f["time_limit"])}
            key = (row["scenario"], row["size"], row["seed"], row["backend"])
            if key not in best or row["time_limit"] > best[key]["time_limit"]:
                best[key] = row
    return sorted(best.values(), key=lambda r: (SCENARIOS.index(r["scenario"]), r["backend"], r["size"], r["seed"]))


def _mean(vals: list[float], fmt: str = "{:.2f}") -> str:
    return fmt.format(mean(vals)) if vals else "-"


def frontier(rows: list[dict[str, Any]]) -> str:
    """The markdown frontier table: per scenario and engine, the largest size solved on every seed."""
    out = [
        "| scenario | engine | largest solved (objects) | engine planner / time (s) | sipp planner / time (s) "
        "| same length | next size: engine |",
        "|---|---|---:|---:|---:|---|---|",
    ]
    ref = {(r["scenario"], r["size"], r["seed"]): r for r in rows if r["backend"] == REFERENCE}
    for scenario in SCENARIOS:
        for engine in sorted({r["backend"] for r in rows if r["backend"] != REFERENCE and r["scenario"] == scenario}):
            mine = [r for r in rows if (r["scenario"], r["backend"]) == (scenario, engine)]
            sizes = sorted({r["size"] for r in mine})
            solved = [s for s in sizes if all(r["status"] == "optimal" for r in mine if r["size"] == s)]
            best = max(solved) if solved else None
            at = [r for r in mine if r["size"] == best]
            keys = [(r["scenario"], r["size"], r["seed"]) for r in at]
            sp = [ref[k] for k in keys if k in ref]
            same = all(r["moves"] == s["moves"] for r, s in zip(at, sp, strict=True)) if sp else None
            fails = [r for r in mine if r["size"] not in solved]
            nxt = (
                "-"
                if not fails
                else f"{fails[0]['objects']} objects: " + ", ".join(sorted({r["status"] for r in fails}))
            )
            cells = [
                scenario,
                engine,
                "-" if best is None else f"{at[0]['objects']}",
                f"{_mean([r['planner_s'] for r in at])} / {_mean([r['time_s'] for r in at])}",
                f"{_mean([r['planner_s'] for r in sp if r['planner_s'] is not None])} / "
                f"{_mean([r['time_s'] for r in sp])}",
                "-" if same is None else ("yes" if same else "NO"),
                nxt,
            ]
            out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def sizes_table(rows: list[dict[str, Any]]) -> str:
    """Every size measured: per backend, solved seeds and mean planner time / time."""
    out = [
        "| scenario | objects | backend | solved | planner time (s) | time (s) | moves |",
        "|---|---:|---|---|---:|---:|---:|",
    ]
    keys = sorted(
        {(r["scenario"], r["objects"], r["backend"]) for r in rows}, key=lambda k: (SCENARIOS.index(k[0]), k[1], k[2])
    )
    for scenario, objects, backend in keys:
        sel = [r for r in rows if (r["scenario"], r["objects"], r["backend"]) == (scenario, objects, backend)]
        ok = [r for r in sel if r["status"] == "optimal"]
        fails = sorted({r["status"] for r in sel if r["status"] != "optimal"})
        solved = f"{len(ok)}/{len(sel)}" + (f" ({', '.join(fails)})" if fails else "")
        cells = [
            scenario,
            str(objects),
            backend,
            solved,
            _mean([r["planner_s"] for r in ok]),
            _mean([r["time_s"] for r in ok]),
            _mean([r["moves"] for r in ok], "{:.1f}"),
        ]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python benchmarks/pddl_bench.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", help="JSON file to write the measurements to")
    ap.add_argument("--table", metavar="JSON", help="print the markdown tables of a results file and exit")
    ap.add_argument("--merge", metavar="JSON", nargs="+", help="merge result files (see merge()) into -o and exit")
    ap.add_argument("--engines", default=",".join(ENGINES), help="comma-separated optimal backends")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS), help="comma-separated, of: " + ", ".join(SCENARIOS))
    ap.add_argument("--seeds", type=int, default=1, help="instances per size (seeds 0..N-1)")
    ap.add_argument("--sizes", default=None, help="comma-separated sizes to try instead of SIZES (layers or objects)")
    ap.add_argument("--time-limit", type=float, default=300.0)
    ap.add_argument("--memory-mb", type=int, default=4096, help="memory cap of each engine's process group")
    args = ap.parse_args(argv)
    if args.table:
        with open(args.table, encoding="utf-8") as f:
            rows = json.load(f)["rows"]
        print(frontier(rows) + "\n\n" + sizes_table(rows))
        return 0
    if not args.output:
        ap.error("give -o FILE.json (or --table FILE.json)")
    from mortplan.model.io import write_json_atomic

    if args.merge:
        files = []
        for name in args.merge:
            with open(name, encoding="utf-8") as f:
                files.append(json.load(f))
        limits = sorted({f["time_limit"] for f in files})
        write_json_atomic(
            args.output,
            {
                "benchmark": "symbolic frontier vs sipp",
                "merged_from": [Path(name).name for name in args.merge],  # names only: where they lay is not a result
                "time_limits": limits,
                "rows": merge(files),
            },
        )
        return 0
    from mortplan.planners.registry import optimal_planners

    engines = [e for e in args.engines.split(",") if e]
    inexact = sorted(set(engines) - set(optimal_planners(engines)))
    if inexact:  # a frontier of proven optima: only planners that guarantee them
        ap.error(f"--engines: {', '.join(inexact)} do not guarantee optimal plans")
    scenarios = [s for s in args.scenarios.split(",") if s]
    bad = [s for s in scenarios if s not in SCENARIOS]
    if bad:
        ap.error(f"--scenarios: unknown {', '.join(bad)}")
    if args.sizes:
        SIZES.update({s: tuple(int(x) for x in args.sizes.split(",")) for s in scenarios})

    meta = {
        "engines": engines,
        "scenarios": scenarios,
        "seeds": args.seeds,
        "time_limit": args.time_limit,
        "memory_mb": args.memory_mb,
        "layout": "in-place",
        "sizes": {s: SIZES[s] for s in scenarios},
    }

    def save(rows: list[dict[str, Any]]) -> None:
        write_json_atomic(args.output, {"benchmark": "symbolic frontier vs sipp", **meta, "rows": rows})

    log = lambda s: print(s, flush=True)  # noqa: E731
    rows = run(engines, scenarios, range(args.seeds), args.time_limit, args.memory_mb, save, log)
    print(frontier(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
