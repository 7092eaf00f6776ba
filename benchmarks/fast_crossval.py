"""Fast pybullet vs the exact path, simulation by simulation, on what solves really ask.

    python benchmarks/fast_crossval.py INSTANCES \\
        --runs 10-inplace:2,11-disjoint:2,4-disjoint:default --time-limit 25 -o docs/results/fast-crossval.json

Each run solves ``upstream-rp40-K-LAYOUT.json`` with SIPP (``:2`` = ``--tilt 2``, ``:default`` =
the default test) for ``--time-limit`` seconds and records every simulation its pybullet
checkers start, as the solve runs them (the frame, the fixed bodies, the gravity, the setting). Each is then simulated
twice: the **exact** path (``BulletChecker(fast=False)``, the referee's: one-link multibodies,
the half-way settled stop only) and the **fast** one (:mod:`mortplan.physics.bullet`: rigid bodies where
they clearly stand, the early settled stop). It reports agreement (fall or stand), every
disagreement, seconds and simulation steps of both. Time it on a quiet machine and note the
load beside the numbers. The file is rewritten after each run.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)


@contextlib.contextmanager
def recording(out: list[dict]) -> Iterator[None]:
    """Every simulation a pybullet checker starts meanwhile, appended to ``out`` (through the
    checkers' public observer hook, :func:`mortplan.physics.observing`)."""
    from mortplan.physics import observing

    def seen(event) -> None:
        if event.kind == "simulated":
            chk = event.checker
            setting = (chk.time_step, chk.solver_iterations, chk.mu)
            out.append({"placed": list(event.placed), "gravity": event.gravity, "fixed": event.fixed, "setting": setting})

    with observing(seen):
        yield


def compare(sims: list[dict]) -> dict:
    """Both paths on every recorded simulation: agreement, disagreements, seconds, steps."""
    from mortplan.physics.bullet import BulletChecker

    checkers: dict = {}
    rows = {"exact": {"s": [], "steps": 0}, "fast": {"s": [], "steps": 0}}
    agree, disagreements, falls = 0, [], 0
    try:
        for sim in sims:
            ts, it, mu = sim["setting"]
            verdict = {}
            for mode in ("exact", "fast"):
                ck = checkers.get((sim["setting"], mode))
                if ck is None:
                    ck = checkers[sim["setting"], mode] = BulletChecker(time_step=ts, solver_iterations=it, mu=mu, fast=mode == "fast")
                limits = ck.drift_limits(sim["placed"])
                s0, t0 = ck.steps, time.perf_counter()
                d = ck.simulate(sim["placed"], sim["gravity"], sim["fixed"])
                rows[mode]["s"].append(time.perf_counter() - t0)
                rows[mode]["steps"] += ck.steps - s0
                verdict[mode] = all(x <= lim for x, lim in zip(d, limits))
            falls += not verdict["exact"]
            if verdict["exact"] == verdict["fast"]:
                agree += 1
            else:
                disagreements.append({"bodies": len(sim["placed"]), "fixed": len(sim["fixed"]), "gravity": sim["gravity"], **verdict})
    finally:
        for ck in checkers.values():
            ck.close()
    fallbacks = sum(ck.fallbacks for (_, mode), ck in checkers.items() if mode == "fast")
    out = {"simulations": len(sims), "agree": agree, "exact_falls": falls, "fast_fallbacks": fallbacks}
    for mode, r in rows.items():
        out[mode] = {
            "total_s": round(sum(r["s"]), 3),
            "median_s": round(statistics.median(r["s"]), 4) if r["s"] else None,
            "steps": r["steps"],
        }
    out["disagreements"] = disagreements
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="folder of upstream-rp40-*.json instances")
    ap.add_argument("--runs", default="10-inplace:2,4-disjoint:default", help="K-LAYOUT:TILT,... (TILT a number or 'default')")
    ap.add_argument("--time-limit", type=float, default=25.0)
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    from mortplan.api import solve
    from mortplan.model.io import load_instance

    results = []
    for spec in a.runs.split(","):
        name, tilt = spec.split(":")
        sims: list[dict] = []
        t0 = time.perf_counter()
        with recording(sims):
            res = solve(load_instance(a.folder / f"upstream-rp40-{name}.json"), "sipp", time_limit=a.time_limit,
                        tilt=None if tilt == "default" else float(tilt))
        row = {"run": spec, "status": res.status.value, "solve_s": round(time.perf_counter() - t0, 2), **compare(sims)}
        results.append(row)
        total = {k: sum(r[k] for r in results) for k in ("simulations", "agree", "exact_falls")}
        a.output.write_text(json.dumps({"time_limit": a.time_limit, "total": total, "runs": results}, indent=1) + "\n")
        print(f"{spec}: {row['agree']}/{row['simulations']} agree, exact {row['exact']['total_s']} s, fast {row['fast']['total_s']} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
