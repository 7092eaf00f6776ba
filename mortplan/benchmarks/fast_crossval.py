"""Fast pybullet vs the exact path, simulation by simulation, on what solves really ask.

    python -m mortplan.benchmarks.fast_crossval /work/shared/upstream-mort/instances \\
        --runs 10-inplace:2,11-disjoint:2,4-disjoint:default --time-limit 25 -o docs/results/fast-crossval.json

Each run solves ``upstream-rp40-K-LAYOUT.json`` with SIPP (``:2`` = ``--tilt 2``, ``:default`` =
the default test) for ``--time-limit`` seconds and records every simulation its pybullet
checkers start (the frame, the fixed bodies, the gravity, the setting). Each is then simulated
twice: the **exact** path (``BulletChecker(fast=False)``, the referee's: one-link multibodies,
the half-way settled stop only, as before fast pybullet) and the **fast** one (:mod:`mortplan.physics.bullet`: rigid bodies where
they clearly stand, the early settled stop). It reports agreement (fall or stand), every
disagreement, seconds and simulation steps of both. Timing runs belong under ``flock
/work/cpu.lock`` (loaded) or both locks. The file is rewritten after each run.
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


@contextlib.contextmanager
def recording(out: list[dict]) -> Iterator[None]:
    """Every simulation a :class:`BulletChecker` runs meanwhile, appended to ``out``; each runs the
    exact model's world (multibodies; the settled stops of the checker's ``fast``), so what is
    recorded is close to what the exact path asks."""
    from ..physics import bullet as B

    original = B.BulletChecker._simulate

    def simulate(self, placed, g=(0.0, 0.0, -1.0), fixed=frozenset()):
        out.append({"placed": placed, "gravity": g, "fixed": fixed, "setting": (self.time_step, self.solver_iterations, self.mu)})
        return self._world_drifts(placed, g, fixed)

    B.BulletChecker._simulate = simulate  # type: ignore[method-assign]
    try:
        yield
    finally:
        B.BulletChecker._simulate = original  # type: ignore[method-assign]


def compare(sims: list[dict]) -> dict:
    """Both paths on every recorded simulation: agreement, disagreements, seconds, steps."""
    import pybullet as pb

    from ..physics.bullet import BulletChecker

    steps = [0]
    step = pb.stepSimulation

    def counted(*a, **k):
        steps[0] += 1
        return step(*a, **k)

    checkers: dict = {}
    rows = {"exact": {"s": [], "steps": 0}, "fast": {"s": [], "steps": 0}}
    agree, disagreements, falls = 0, [], 0
    pb.stepSimulation = counted
    try:
        for sim in sims:
            ts, it, mu = sim["setting"]
            verdict = {}
            for mode in ("exact", "fast"):
                ck = checkers.get((sim["setting"], mode))
                if ck is None:
                    ck = checkers[sim["setting"], mode] = BulletChecker(time_step=ts, solver_iterations=it, mu=mu, fast=mode == "fast")
                limits = ck._limits(sim["placed"])
                s0, t0 = steps[0], time.perf_counter()
                d = ck._simulate(sim["placed"], sim["gravity"], sim["fixed"])
                rows[mode]["s"].append(time.perf_counter() - t0)
                rows[mode]["steps"] += steps[0] - s0
                verdict[mode] = all(x <= lim for x, lim in zip(d, limits))
            falls += not verdict["exact"]
            if verdict["exact"] == verdict["fast"]:
                agree += 1
            else:
                disagreements.append({"bodies": len(sim["placed"]), "fixed": len(sim["fixed"]), "gravity": sim["gravity"], **verdict})
    finally:
        pb.stepSimulation = step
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
    from ..api import solve
    from ..model.io import load_instance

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
