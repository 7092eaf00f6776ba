"""Execution benchmarks: wall time of executing a 66-object plan, and the paper's pyramid protocol executed.

    python benchmarks/execute_bench.py p66 -o docs/results/execute-p66.json
    python benchmarks/execute_bench.py protocol --seeds 3 -o docs/results/execute-protocol.json

``p66``: the 2D pyramid of 11 layers (66 cubes) in place, seed 0, planned by sipp without
stability (the paper's setting for pyramids), executed with the default settings; the
wall time of the execution alone (planning excluded) and of the whole command.

``protocol``: 2D pyramids of 2-11 layers (n <= 66) and 3D pyramids of 2-5 layers
(n <= 55), in place, seeds 0..S-1, planned by sipp and greedy (stability none) and both
plans executed; per row the moves, buffer moves, robot execution time and tool path;
per size the mean saving of sipp over greedy in execution time and in moves. Rows are
written as they come, so an interrupted run keeps what it measured.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import common  # noqa: F401  (this checkout's mortplan first on the path)

PROTOCOL = (("pyramid2d", tuple(range(2, 12))), ("pyramid3d", (2, 3, 4, 5)))


def _write(path: Path, data: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + "\n")


def p66(out: Path) -> dict[str, Any]:
    import mortplan

    t0 = time.perf_counter()
    inst = mortplan.pyramid2d(11, "in-place", seed=0)
    plan = mortplan.solve(inst, backend="sipp", stability="none")
    t1 = time.perf_counter()
    rep = mortplan.execute(inst, plan.moves)
    t2 = time.perf_counter()
    row = {
        "instance": inst.name, "moves": plan.num_moves, "buffer_moves": plan.buffer_moves, "ok": rep.ok,
        "execution_wall_s": round(t2 - t1, 2), "plan_wall_s": round(t1 - t0, 2),
        "robot_time_s": round(rep.execution_time_s, 2), "tool_path_m": round(rep.tool_path_m, 2),
        "target_wall_s": 60,
    }
    _write(out, row)
    return row


def protocol(out: Path, seeds: int) -> dict[str, Any]:
    import mortplan

    rows: list[dict[str, Any]] = []
    for kind, layers in PROTOCOL:
        make = getattr(mortplan, kind)
        for m in layers:
            for seed in range(seeds):
                inst = make(m, "in-place", seed=seed)
                for backend in ("sipp", "greedy"):
                    plan = mortplan.solve(inst, backend=backend, stability="none")
                    t = time.perf_counter()
                    rep = mortplan.execute(inst, plan.moves)
                    rows.append({
                        "scenario": kind, "layers": m, "n": len(inst), "seed": seed, "backend": backend,
                        "moves": plan.num_moves, "buffer_moves": plan.buffer_moves, "ok": rep.ok,
                        "exec_time_s": round(rep.execution_time_s, 3), "tool_path_m": round(rep.tool_path_m, 3),
                        "wall_s": round(time.perf_counter() - t, 2),
                        "failure": None if rep.failure is None else rep.failure.to_json(),
                    })
                    _write(out, {"rows": rows, "summary": summarize(rows)})
                    print(json.dumps(rows[-1]), flush=True)
    result = {"rows": rows, "summary": summarize(rows)}
    _write(out, result)
    return result


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per scenario and size: mean of the per-instance savings of sipp over greedy (both executed ok)."""
    pairs: dict[tuple[str, int], list[tuple[dict[str, Any], dict[str, Any]]]] = {}
    by_key = {(r["scenario"], r["layers"], r["seed"], r["backend"]): r for r in rows}
    for (kind, m, seed, backend), r in by_key.items():
        g = by_key.get((kind, m, seed, "greedy"))
        if backend == "sipp" and g is not None and r["ok"] and g["ok"]:
            pairs.setdefault((kind, m), []).append((r, g))
    out = []
    for (kind, m), ps in sorted(pairs.items()):
        out.append({
            "scenario": kind, "layers": m, "n": ps[0][0]["n"], "instances": len(ps),
            "sipp_exec_s": round(statistics.mean(s["exec_time_s"] for s, _ in ps), 2),
            "greedy_exec_s": round(statistics.mean(g["exec_time_s"] for _, g in ps), 2),
            "time_saving_pct": round(100 * statistics.mean(1 - s["exec_time_s"] / g["exec_time_s"] for s, g in ps), 2),
            "move_saving_pct": round(100 * statistics.mean(1 - s["moves"] / g["moves"] for s, g in ps), 2),
            "extra_buffer_moves": round(statistics.mean(g["buffer_moves"] - s["buffer_moves"] for s, g in ps), 2),
        })
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("which", choices=["p66", "protocol"])
    ap.add_argument("--seeds", type=int, default=3, help="protocol: instances per size")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    t = time.perf_counter()
    res = p66(a.output) if a.which == "p66" else protocol(a.output, a.seeds)
    print(json.dumps(res if a.which == "p66" else res["summary"], indent=1))
    print(f"whole command: {time.perf_counter() - t:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
