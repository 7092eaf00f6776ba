"""Cross-validation of the static checker against pybullet, side by side in one run.

The arrangements are :func:`mortplan.scenarios.arrangements.arrangements` (seeded, six
families of what planners ask about).

Run ``python benchmarks/physics_crossval.py -n 1000 -o docs/results/crossval.json``; it prints
a summary and writes every number (and every disagreement) to the JSON file.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Sequence

import common  # noqa: F401  (this checkout's mortplan first on the path)

from mortplan.scenarios.arrangements import FAMILIES, arrangements

def _summary_times(ts: Sequence[float]) -> dict[str, float]:
    return {"mean_ms": 1000 * statistics.fmean(ts), "median_ms": 1000 * statistics.median(ts), "total_s": sum(ts)}


def run(
    count: int, seed: int = 0, progress: bool = False, sizes: tuple[int, int] = (5, 40), tilt: float = 0.0
) -> dict:
    """Judge ``count`` arrangements with both checkers; every number the report needs.

    At a positive ``tilt`` both ask the tilted question: the LP over its circumscribing
    gravities, pybullet in each of the eight directions (docs/physics.md, "Tilt margin").
    """
    from mortplan.physics.bullet import BulletChecker
    from mortplan.physics.contacts import contacts
    from mortplan.physics.static import StaticChecker

    samples = arrangements(count, seed, sizes)
    static, with_margin = StaticChecker(tilt=tilt), StaticChecker(with_margin=True, tilt=tilt)
    rows = []
    with BulletChecker(tilt=tilt) as bullet:
        for k, s in enumerate(samples):
            t0 = time.perf_counter()
            sv = static.check_placed(s.placed)
            t1 = time.perf_counter()
            mv = with_margin.check_placed(s.placed)
            t2 = time.perf_counter()
            bv = bullet.check_placed(s.placed)
            t3 = time.perf_counter()
            rows.append(
                {
                    "index": k,
                    "family": s.family,
                    "source": s.source,
                    "objects": len(s.placed),
                    "static": sv.stable,
                    "pybullet": bv.stable,
                    "drift": bv.max_drift,
                    "margin": round(mv.margin or 0.0, 6),
                    "side_contacts": any(c.side for c in contacts(s.placed)),
                    "static_s": t1 - t0,
                    "margin_s": t2 - t1,
                    "pybullet_s": t3 - t2,
                }
            )
            if progress and (k + 1) % 50 == 0:
                print(f"{k + 1}/{count}", file=sys.stderr, flush=True)
    return {**report(rows, seed), "tilt": tilt}


def report(rows: list[dict], seed: int) -> dict:
    """Aggregate per-arrangement rows into the benchmark's numbers."""
    from mortplan.physics.bullet import DRIFT_FRACTION, DURATION, SOLVER_ITERATIONS, TIME_STEP
    from mortplan.physics.static import MU, SHRINK

    def agree(rs: list[dict]) -> float:
        return sum(r["static"] == r["pybullet"] for r in rs) / len(rs) if rs else math.nan

    confusion = {
        f"static_{a}_pybullet_{b}": sum(
            (r["static"] is (a == "stable")) and (r["pybullet"] is (b == "stable")) for r in rows
        )
        for a in ("stable", "unstable")
        for b in ("stable", "unstable")
    }
    families = {}
    for fam, _ in FAMILIES:
        rs = [r for r in rows if r["family"] == fam]
        families[fam] = {
            "count": len(rs),
            "pybullet_unstable": sum(not r["pybullet"] for r in rs),
            "agreement": agree(rs),
        }
    st = [r["static_s"] for r in rows]
    pt = [r["pybullet_s"] for r in rows]
    buckets = {}
    for lo, hi in ((0.0, 0.02), (0.02, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 1.01)):
        rs = [r for r in rows if r["static"] and lo <= r["margin"] < hi and not r["side_contacts"]]
        buckets[f"[{lo}, {min(hi, 1.0)})"] = {"count": len(rs), "pybullet_unstable": sum(not r["pybullet"] for r in rs)}
    policies = {}
    for tau in (0.0, 0.02, 0.05, 0.1, 0.2, 0.5):
        # the combined checker's rule (combined.py): side contacts -> pybullet; else static "unstable"
        # trusted, static "stable" trusted at margin >= tau
        asked = [r["side_contacts"] or (r["static"] and r["margin"] < tau) for r in rows]
        verdict = [r["pybullet"] if a else r["static"] for r, a in zip(rows, asked)]
        times = [r["margin_s"] + (r["pybullet_s"] if a else 0.0) for r, a in zip(rows, asked)]
        policies[str(tau)] = {
            "agreement": sum(v == r["pybullet"] for v, r in zip(verdict, rows)) / len(rows),
            "pybullet_share": sum(asked) / len(rows),
            "mean_ms": 1000 * statistics.fmean(times),
        }
    stable_drifts = [r["drift"] for r in rows if r["pybullet"]]
    return {
        "seed": seed,
        "arrangements": len(rows),
        "parameters": {
            "mu": MU,
            "static_shrink": SHRINK,
            "time_step": TIME_STEP,
            "solver_iterations": SOLVER_ITERATIONS,
            "duration_s": DURATION,
            "drift_fraction": DRIFT_FRACTION,
        },
        "pybullet_unstable": sum(not r["pybullet"] for r in rows),
        "agreement": agree(rows),
        "confusion": confusion,
        "families": families,
        "time": {
            "static": _summary_times(st),
            "static_with_margin": _summary_times([r["margin_s"] for r in rows]),
            "pybullet": _summary_times(pt),
            "speedup_mean": statistics.fmean(pt) / statistics.fmean(st),
        },
        "static_stable_by_margin": buckets,
        "combined_by_trust_margin": policies,
        "with_side_contacts": {
            "count": sum(r["side_contacts"] for r in rows),
            "agreement": agree([r for r in rows if r["side_contacts"]]),
        },
        "max_drift_when_stable": max(stable_drifts, default=0.0),
        "disagreements": [
            {k: v for k, v in r.items() if not k.endswith("_s")} for r in rows if r["static"] != r["pybullet"]
        ],
        "rows": rows,
    }


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python benchmarks/physics_crossval.py", description=__doc__.splitlines()[0]
    )
    ap.add_argument("-n", "--arrangements", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tilt", type=float, default=0.0, help="degrees; both checkers ask the tilted question")
    ap.add_argument("--max-objects", type=int, default=40, help="largest random pile the arrangements come from")
    ap.add_argument("-o", "--output", help="JSON file to write")
    args = ap.parse_args(argv)
    res = run(args.arrangements, args.seed, progress=True, sizes=(5, args.max_objects), tilt=args.tilt)
    t = res["time"]
    print(
        f"{res['arrangements']} arrangements ({res['pybullet_unstable']} unstable in pybullet): "
        f"agreement {100 * res['agreement']:.2f} %, static {t['static']['mean_ms']:.2f} ms, "
        f"pybullet {t['pybullet']['mean_ms']:.2f} ms per arrangement ({t['speedup_mean']:.1f}x)"
    )
    if args.output:
        from pathlib import Path

        from mortplan.model.io import write_json_atomic

        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(args.output, res)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
