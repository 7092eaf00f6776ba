"""The same plan on every run: solve each instance several times and count the distinct plans.

    python benchmarks/determinism.py INSTANCE.json ... --runs 5 [--stability none] -o docs/results/determinism.json

Each run is a fresh ``mortplan solve`` process (the nondeterminism it checks for lives in
solver threads, so one process per run is the honest test). Writes, per instance: the number
of distinct move lists, the move count, and the median and spread of the whole-process wall
time, with the machine's load average at the start and the end.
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instances", nargs="+", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--stability", default="none")
    ap.add_argument("-o", "--output", type=Path, required=True)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for inst in args.instances:
            plans, walls, moves = set(), [], None
            load0 = os.getloadavg()[0]
            for k in range(args.runs):
                out = Path(tmp) / f"plan{k}.json"
                t = time.perf_counter()
                subprocess.run(
                    [sys.executable, "-m", "mortplan", "solve", str(inst), "--backend", "sipp",
                     "--stability", args.stability, "-o", str(out)],
                    check=True, capture_output=True,
                )
                walls.append(time.perf_counter() - t)
                plan = json.loads(out.read_text())
                plans.add(json.dumps(plan["moves"]))
                moves = plan["stats"]["moves"]
            rows.append({
                "instance": inst.stem, "stability": args.stability, "runs": args.runs,
                "distinct_plans": len(plans), "moves": moves,
                "wall_s_median": round(statistics.median(walls), 3),
                "wall_s_min": round(min(walls), 3), "wall_s_max": round(max(walls), 3),
                "load_start": round(load0, 2), "load_end": round(os.getloadavg()[0], 2),
            })
            print(json.dumps(rows[-1]))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(args.output.read_text()) if args.output.exists() else []
    keep = [r for r in old if (r["instance"], r["stability"]) not in {(x["instance"], x["stability"]) for x in rows}]
    args.output.write_text(json.dumps(keep + rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
