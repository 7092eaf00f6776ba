"""The groups that make a pile infeasible, simulated alone in both referee settings.

    python benchmarks/forced_groups.py \\
        INSTANCES/upstream-rp40-{5,9,14}-inplace.json \\
        -o docs/results/forced-groups.json

For each instance: ``mortplan solve --backend sipp`` at the default test (60 s limit). When
the answer is ``infeasible`` by a generalised cut with no condition (every plan of the
two-move class shows one of its groups standing alone, docs/algorithms.md item 7), each group
is simulated alone in pure whole-pile pybullet in both referee settings (pybullet's own 1/240 s,
50 iterations, friction 0.8; ours, 1/480 s, 100 iterations, friction 0.5) and judged by the LP
at plain gravity, friction 0.5: which of them would let a plan through it stand. Verdicts, not
timings. The file is rewritten after each instance.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)


def groups_of(path: Path, time_limit: float) -> dict:
    """One instance's answer and, for an unconditional cut, its groups' verdicts."""
    from mortplan import api
    from mortplan.model.instance import Loc
    from mortplan.model.io import load_instance
    from mortplan.physics import make_checker
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    inst = load_instance(path)
    res = api.solve(inst, "sipp", time_limit=time_limit)
    row: dict = {"instance": inst.name, "status": res.status.value, "reason": res.stats.get("reason"), "groups": []}
    for case in res.stats.get("refuting_cases") or []:
        items = []
        for item in case:
            name, loc = item.rsplit("@", 1)
            items.append((inst.index[name], Loc(loc)))
        placed = [inst.objects[i].placed(loc) for i, loc in items]
        ids = [inst.objects[i].id for i, _ in items]
        verdicts: dict = {"objects": case}
        for setting in ("pybullet-default", "mortplan"):
            with BulletChecker(**REFEREE_SETTINGS[setting]) as sim:
                rep = sim.check_placed(placed, ids)
            verdicts[setting] = {"stands": rep.stable, "moved": list(rep.moved), "max_drift_m": round(rep.max_drift, 4)}
        with make_checker("static") as lp:
            verdicts["static_tilt0_mu0.5_stands"] = lp.check_placed(placed, ids).stable
        row["groups"].append(verdicts)
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python benchmarks/forced_groups.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("instances", nargs="+", type=Path)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("-o", "--output", type=Path, required=True)
    args = ap.parse_args(argv)
    rows = []
    for path in args.instances:
        rows.append(groups_of(path, args.time_limit))
        args.output.parent.mkdir(parents=True, exist_ok=True)
        tmp = args.output.with_suffix(".tmp")
        tmp.write_text(json.dumps({"rows": rows}, indent=1) + "\n")
        tmp.replace(args.output)
        r = rows[-1]
        falls = [g["objects"] for g in r["groups"] if not g["pybullet-default"]["stands"]]
        print(f"{r['instance']}: {r['status']}; groups falling at pybullet's own step: {falls}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
