"""Issue 10's targets on the paper code's 40-object piles: solve with a tilt margin, referee in pybullet.

    python -m mortplan.benchmarks.stability_targets /work/shared/upstream-mort/instances \\
        --piles 1,2,3 --layouts inplace,disjoint --tilt 1 -o docs/results/stability-targets.json

Per pile (``upstream-rp40-K-LAYOUT.json``): whether its start and goal stand in pure whole-pile
pybullet in both referee settings (:data:`mortplan.physics.bullet.REFEREE_SETTINGS`; piles whose
ends do not are skipped, as the issue's protocol says); then the whole ``mortplan solve``
command (a subprocess, ``--time-limit``, wall time measured around it); then the returned
plan replayed arrangement by arrangement in pure whole-pile pybullet in both settings at
plain gravity, and, with ``--referee-tilt``, with gravity tilted that much in each of 8
directions (our setting). One JSON row per pile, the file rewritten after each, so a cut-off
run keeps what it measured. Run it under ``flock /work/cpu.lock``.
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


def _ends_stand(inst, chk) -> bool:
    from ..model.instance import Loc

    return all(chk.check(inst, [loc] * len(inst)).stable for loc in (Loc.START, Loc.GOAL))


def _referee(inst, moves, chk) -> dict:
    from ..physics import replay

    t = time.perf_counter()
    rep = replay(inst, moves, chk)
    n = max(rep.checks, 1)
    return {
        "stable": rep.stable,
        "first_unstable": rep.first_unstable,
        "checks": rep.checks,
        "s_per_arrangement": round((time.perf_counter() - t) / n, 3),
    }


def main(argv: list[str] | None = None) -> int:
    from ..model.io import load_instance, load_plan
    from ..physics.bullet import REFEREE_SETTINGS, BulletChecker

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="folder of upstream-rp40-*.json instances")
    ap.add_argument("--piles", default="1,2,3,4,5,6,7,8,9,10", help="pile numbers K, comma separated")
    ap.add_argument("--layouts", default="inplace,disjoint")
    ap.add_argument("--tilt", default=None, help="--tilt for solve (default: solve's own default)")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--referee-tilt", type=float, default=0.0, help="also referee with this tilt (8 directions)")
    ap.add_argument(
        "--ends-static",
        default=None,
        metavar="TILTS",
        help="instead: for each tilt (comma separated), which piles' start and goal pass the static check",
    )
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    if a.ends_static:
        return _ends_static(a)
    mortplan = [sys.executable, "-m", "mortplan"]
    rows: list[dict] = []
    checkers = {name: BulletChecker(**kw) for name, kw in REFEREE_SETTINGS.items()}  # type: ignore[arg-type]
    tilted = BulletChecker(tilt=a.referee_tilt) if a.referee_tilt else None
    try:
        # piles outer, layouts inner: a run cut short still has both layouts
        for k in a.piles.split(","):
            for layout in a.layouts.split(","):
                path = a.folder / f"upstream-rp40-{k}-{layout}.json"
                inst = load_instance(path)
                row: dict = {"instance": inst.name, "layout": layout}
                row["ends_stand"] = all(_ends_stand(inst, c) for c in checkers.values())
                if row["ends_stand"]:
                    with tempfile.TemporaryDirectory() as tmp:
                        plan_path = Path(tmp) / "plan.json"
                        cmd = [*mortplan, "solve", str(path), "--backend", "sipp", "--time-limit", str(a.time_limit)]
                        if a.tilt is not None:
                            cmd += ["--tilt", str(a.tilt)]
                        t = time.perf_counter()
                        proc = subprocess.run([*cmd, "-o", str(plan_path)], capture_output=True, text=True, check=False)
                        row["wall_s"] = round(time.perf_counter() - t, 2)
                        row["summary"] = proc.stdout.strip().splitlines()[0] if proc.stdout.strip() else proc.stderr[-300:]
                        res = load_plan(plan_path) if plan_path.exists() else None
                    if res is not None:
                        row.update(status=res.status.value, moves=len(res.moves), reason=res.stats.get("reason"))
                        row["physics_checks"] = res.stats.get("physics_checks")
                        row["time_physics_s"] = res.stats.get("time_physics_s")
                        if res.moves:
                            for name, chk in checkers.items():
                                row[f"referee_{name}"] = _referee(inst, res.moves, chk)
                            if tilted is not None:
                                row[f"referee_tilt_{a.referee_tilt:g}"] = _referee(inst, res.moves, tilted)
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
                _write(a.output, rows, a)
    finally:
        for c in checkers.values():
            c.close()
        if tilted is not None:
            tilted.close()
    return 0


def _ends_static(a: argparse.Namespace) -> int:
    """Per tilt, the piles (every rp40 file of the folder) whose ends pass the static check."""
    from ..model.instance import Loc
    from ..model.io import load_instance, write_json_atomic
    from ..physics.static import StaticChecker

    paths = sorted(a.folder.glob("upstream-rp40-*.json"))
    out: dict = {"piles": len(paths), "tilts": {}}
    for tilt in (float(x) for x in a.ends_static.split(",")):
        failing = []
        for p in paths:
            inst = load_instance(p)
            chk = StaticChecker(tilt=tilt)
            for what, loc in (("start", Loc.START), ("goal", Loc.GOAL)):
                if not chk.check(inst, [loc] * len(inst)).stable:
                    failing.append(f"{inst.name}:{what}")
        out["tilts"][f"{tilt:g}"] = {"ends_below": len(failing), "which": failing}
        print(f"tilt {tilt:g}: {len(failing)} of {2 * len(paths)} ends below the margin (static)", flush=True)
    write_json_atomic(a.output, out)
    return 0


def _write(path: Path, rows: list[dict], a: argparse.Namespace) -> None:
    from ..model.io import write_json_atomic

    summary = {}
    for layout in {r["layout"] for r in rows}:
        rs = [r for r in rows if r["layout"] == layout and r["ends_stand"]]
        walls = [r["wall_s"] for r in rs if "wall_s" in r]
        summary[layout] = {
            "piles": len(rs),
            "statuses": {s: sum(r.get("status") == s for r in rs) for s in {r.get("status") for r in rs}},
            "median_wall_s": statistics.median(walls) if walls else None,
            "plans_standing_both_settings": sum(
                all(r.get(f"referee_{n}", {}).get("stable") for n in ("mortplan", "pybullet-default"))
                for r in rs
                if r.get("moves")
            ),
            "plans": sum(bool(r.get("moves")) for r in rs),
        }
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(
        path, {"tilt": a.tilt, "time_limit": a.time_limit, "referee_tilt": a.referee_tilt, "summary": summary, "rows": rows}
    )


if __name__ == "__main__":
    sys.exit(main())
