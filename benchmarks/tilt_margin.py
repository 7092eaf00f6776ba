"""Choosing the default stability test: how much tilt the ends of the upstream piles take.

    python benchmarks/tilt_margin.py INSTANCES \\
        --candidates 0.25,0.5,0.75,1 -o docs/results/tilt-margin.json

First a sweep of ledges (a 0.6 cube overhanging a base cube, 3-20 mm of clearance, 0-4
cubes stacked on it): per candidate static margin, how many it accepts and how many of those
fall in a referee setting. Then per upstream 40-object pile (``upstream-rp40-*``): whether its
start and goal stand in pure whole-pile pybullet in both referee settings (the target set); the largest tilt at
which each end passes the static tilt check (bisection to ``--resolution`` degrees); and, for
each candidate default, whether both ends pass (a) a fixed tilt of that many degrees in the
combined checker (static, tilted pybullet deciding the rest) and (b) the margin checker with
that static margin (static, else pybullet in both settings). The same for the
knife-edge (object 7 on object 5 of ``upstream-rp40-5``, alone at their starts, which every
plan passes through). Verdicts, not timings: the load does not matter. The file is rewritten after each
pile.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)


def largest_static_tilt(inst, table, hi: float, resolution: float) -> float:
    """The largest tilt (to ``resolution``) at which the static check holds ``table``; -1 when not even at 0."""
    from mortplan.physics.static import StaticChecker

    def ok(t: float) -> bool:
        return StaticChecker(tilt=t).check_table(inst, table).stable

    if not ok(0.0):
        return -1.0
    if ok(hi):
        return hi
    lo = 0.0
    while hi - lo > resolution:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return round(lo, 4)


#: ledge sweep: how far (m) the overhanging 0.6 cube's centre lies inside its base's edge,
#: and how many cubes are stacked straight on top of it
LEDGE_CLEARANCES = (0.003, 0.004, 0.005, 0.006, 0.008, 0.01, 0.012, 0.015, 0.02)
LEDGE_STACKS = (0, 1, 2, 4)


def ledge_sweep(candidates: list[float], referees: dict) -> dict:
    """Per candidate static margin: how many ledges it accepts, and how many of those fall in
    a referee setting (the static half of the default test must never accept a fall)."""
    from mortplan.model.geometry import Placed, Pose, Shape
    from mortplan.physics.static import StaticChecker

    cube = Shape.make_box(0.6, 0.6, 0.6)
    rows = []
    for d in LEDGE_CLEARANCES:
        for n in LEDGE_STACKS:
            placed = [Placed(cube, Pose(0, 0, 0.3))]
            placed += [Placed(cube, Pose(0.3 - d, 0.0, 0.9 + 0.6 * k)) for k in range(n + 1)]
            row = {"clearance": d, "stacked": n}
            row.update({name: r.check_placed(placed).stable for name, r in referees.items()})
            row.update({f"static_{c:g}": StaticChecker(tilt=c).check_placed(placed).stable for c in candidates})
            rows.append(row)
    both = [all(r[n] for n in referees) for r in rows]
    out: dict = {"rows": rows}
    for c in candidates:
        acc = [r[f"static_{c:g}"] for r in rows]
        out[f"static_{c:g}"] = {"accepted": sum(acc), "accepted_but_falls": sum(a and not b for a, b in zip(acc, both))}
    out["stand_in_both"] = sum(both)
    return out


def judge(inst, table, candidates: list[float], referees: dict, hi: float, resolution: float) -> dict:
    """Every measurement of one arrangement (``table``: (index, loc) pairs)."""
    from mortplan.physics import make_checker

    row: dict = {name: chk.check_table(inst, table).stable for name, chk in referees.items()}
    row["static_max_tilt"] = largest_static_tilt(inst, table, hi, resolution)
    for c in candidates:
        if row["static_max_tilt"] >= c:
            fixed = margin = True  # both trust a static "stable" without side contacts
        else:
            with make_checker("combined", confirm_unstable=True, tilt=c) as chk:
                fixed = chk.check_table(inst, table).stable
            margin = all(row[n] for n in referees)
        row[f"fixed_{c:g}"] = fixed
        row[f"margin_{c:g}"] = margin
    return row


def main(argv: list[str] | None = None) -> int:
    from mortplan.model.instance import Loc
    from mortplan.model.io import load_instance, write_json_atomic
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--candidates", default="0.25,0.5,0.75,1")
    ap.add_argument("--max-tilt", type=float, default=3.0)
    ap.add_argument("--resolution", type=float, default=0.02)
    ap.add_argument("--ledges-only", action="store_true", help="only the ledge sweep, not the upstream piles")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    cands = [float(x) for x in a.candidates.split(",")]
    referees = {n: BulletChecker(**kw) for n, kw in REFEREE_SETTINGS.items()}  # type: ignore[arg-type]
    out: dict = {"candidates": cands, "rows": [], "knife_edge": None, "summary": {}}
    seen: dict = {}
    try:
        out["ledges"] = ledge_sweep(cands, referees)
        print("ledges", {k: v for k, v in out["ledges"].items() if k != "rows"}, file=sys.stderr, flush=True)
        if a.ledges_only:
            write_json_atomic(a.output, out)
            return 0
        k5 = load_instance(a.folder / "upstream-rp40-5-inplace.json")
        knife = ((k5.index["5"], Loc.START), (k5.index["7"], Loc.START))
        out["knife_edge"] = judge(k5, knife, cands, referees, a.max_tilt, a.resolution)
        print("knife-edge", out["knife_edge"], file=sys.stderr, flush=True)
        paths = sorted(a.folder.glob("upstream-rp40-*.json"), key=lambda p: (int(p.stem.split("-")[2]), p.stem))
        for p in paths:
            inst = load_instance(p)
            row: dict = {"instance": inst.name}
            for what, loc in (("start", Loc.START), ("goal", Loc.GOAL)):
                table = tuple((i, loc) for i in range(len(inst)))
                key = frozenset(o.placed(loc) for o in inst.objects)  # the same pile in two files
                if key not in seen:
                    seen[key] = judge(inst, table, cands, referees, a.max_tilt, a.resolution)
                row[what] = seen[key]
            row["target"] = all(row[e][n] for e in ("start", "goal") for n in referees)
            out["rows"].append(row)
            print(row, file=sys.stderr, flush=True)
            out["summary"] = _summary(out, cands)
            write_json_atomic(a.output, out)
    finally:
        for r in referees.values():
            r.close()
    return 0


def _summary(out: dict, cands: list[float]) -> dict:
    targets = [r for r in out["rows"] if r["target"]]
    s: dict = {"files": len(out["rows"]), "targets": len(targets)}
    s["target_min_end_static_tilt"] = min(
        (min(r["start"]["static_max_tilt"], r["goal"]["static_max_tilt"]) for r in targets), default=None
    )
    for c in cands:
        for kind in ("fixed", "margin"):
            fail = [r["instance"] for r in targets if not (r["start"][f"{kind}_{c:g}"] and r["goal"][f"{kind}_{c:g}"])]
            s[f"{kind}_{c:g}"] = {
                "target_ends_refused": len(fail),
                "which": fail,
                "knife_edge_refused": not out["knife_edge"][f"{kind}_{c:g}"],
            }
    return s


if __name__ == "__main__":
    sys.exit(main())
