"""Replay a comparison run's plans in pure pybullet (no static shortcut) and write the verdicts.

    python benchmarks/replay_plans.py results/rp-upstream --backend sipp --layout in-place \\
        --per-n 5:20,10:20,20:20,30:6,40:4 -o results/rp-replay.json

A check that the plans a planner called stable really stand in the simulator itself, one
row per plan (stable?, first unstable move, checks, seconds), written as it goes.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)


def main(argv: list[str] | None = None) -> int:
    from mortplan.bench.results import read_results
    from mortplan.model.io import load_instance, load_plan
    from mortplan.physics import make_checker, replay

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a `mortplan compare` output folder")
    ap.add_argument("--backend", default="sipp")
    ap.add_argument("--layout", default=None, help="only this layout")
    ap.add_argument("--per-n", default=None, help="n:count,... (default: every plan)")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    rows = [
        r
        for r in read_results(a.run / "results.csv")[0]
        if r.backend == a.backend and r.status in ("optimal", "feasible") and (a.layout is None or r.layout == a.layout)
    ]
    if a.per_n:
        want = {int(k): int(v) for k, v in (x.split(":") for x in a.per_n.split(","))}
        rows = [r for n, cnt in want.items() for r in [r for r in rows if r.n == n][:cnt]]
    out = []
    with make_checker("pybullet") as chk:
        for r in rows:
            inst = load_instance(a.run / "instances" / f"{r.instance}.json")
            plan = load_plan(a.run / r.plan)
            t = time.perf_counter()
            rep = replay(inst, plan.moves, chk)
            out.append(
                dict(
                    instance=r.instance,
                    n=r.n,
                    layout=r.layout,
                    moves=len(plan.moves),
                    stable=rep.stable,
                    first_unstable=rep.first_unstable,
                    checks=rep.checks,
                    time_s=round(time.perf_counter() - t, 2),
                )
            )
            print(json.dumps(out[-1]), file=sys.stderr, flush=True)
            a.output.parent.mkdir(parents=True, exist_ok=True)
            a.output.write_text(json.dumps(out, indent=1))
    stable = sum(x["stable"] for x in out)
    print(f"{stable} of {len(out)} plans stand in pybullet")
    return 0 if stable == len(out) else 1


if __name__ == "__main__":
    sys.exit(main())
