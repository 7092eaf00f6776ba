"""Robot seconds of sipp's ``moves`` plan against its ``time`` plan, predicted and executed.

    python benchmarks/robot_time.py INSTANCE.json ... [--no-execute] -o docs/results/robot-time.json

For each instance (``--stability none``): solve with ``--objective moves`` and with
``--objective time`` (wall seconds of each solve), the move counts, the robot seconds the
time model predicts for both plans, and, unless ``--no-execute``, the robot seconds
``mortplan execute`` (pybullet, the simulated Panda, default settings) measures for both.
The file is rewritten after every instance, so a run cut short keeps what it finished;
rows of other instances already in the file are kept.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)


def row(path: Path, execute: bool) -> dict:
    import mortplan
    from mortplan.execution.timing import RobotTimeModel

    inst = mortplan.load_instance(path)
    load0 = os.getloadavg()[0]
    t = time.perf_counter()
    base = mortplan.solve(inst, "sipp", stability="none")
    base_wall = time.perf_counter() - t
    t = time.perf_counter()
    fast = mortplan.solve(inst, "sipp", stability="none", objective="time")
    fast_wall = time.perf_counter() - t
    out = {
        "instance": inst.name, "objects": len(inst),
        "moves_plan_moves": len(base.moves), "time_plan_moves": len(fast.moves),
        "status_moves": base.status.value, "status_time": fast.status.value,
        "planning_s_moves": round(base_wall, 3), "planning_s_time": round(fast_wall, 3),
        "time_order": fast.stats.get("time_order"),
        "predicted_s_moves": round(RobotTimeModel().predict(inst, base.moves), 4),
        "predicted_s_time": fast.stats.get("robot_time_s"),
        "running_buffers_moves": base.stats.get("running_buffers"),
        "running_buffers_time": fast.stats.get("running_buffers"),
    }
    out["predicted_saving_pct"] = round(100 * (1 - out["predicted_s_time"] / out["predicted_s_moves"]), 2)
    if execute:
        for key, plan in (("moves", base), ("time", fast)):
            rep = mortplan.execute(inst, plan.moves)
            out[f"executed_ok_{key}"] = rep.ok
            out[f"executed_s_{key}"] = round(rep.execution_time_s, 4)
            out[f"prediction_error_pct_{key}"] = round(
                100 * (out[f"predicted_s_{key}"] - rep.execution_time_s) / rep.execution_time_s, 3)
        out["executed_saving_pct"] = round(100 * (1 - out["executed_s_time"] / out["executed_s_moves"]), 2)
    out.update(load_start=round(load0, 2), load_end=round(os.getloadavg()[0], 2))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instances", nargs="+", type=Path)
    ap.add_argument("--no-execute", action="store_true", help="predict only (no pybullet execution)")
    ap.add_argument("-o", "--output", type=Path, required=True)
    args = ap.parse_args(argv)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    rows = json.loads(args.output.read_text()) if args.output.exists() else []
    for path in args.instances:
        r = row(path, not args.no_execute)
        print(json.dumps(r), flush=True)
        rows = [x for x in rows if x["instance"] != r["instance"]] + [r]
        args.output.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
