"""Run one unified-planning one-shot engine on a PDDL domain/problem pair; the child side of ``symbolic``.

``python -m mortplan.planners.up_engine ENGINE DOMAIN PROBLEM OUT.json [TIMEOUT]`` parses the pair
with unified-planning's ``PDDLReader``, adds the plan-length quality metric (so an optimal engine
can report ``SOLVED_OPTIMALLY``: the encodings have unit costs, so the shortest plan is the
fewest moves), solves, and writes one JSON object to OUT.json:

* ``{"status": "<PlanGenerationResultStatus name>", "engine": "<engine's own name>",
  "steps": [["action", ["arg", ...]], ...], "solve_s": <seconds in the engine's solve call>,
  "planner_s": <seconds>, "planner_s_from": "log" | "solve call"}`` (``steps`` empty without a
  plan), or
* ``{"error": "<one line>"}`` when anything goes wrong.

``planner_s`` is the engine's own time, without interpreter start-up, imports and parsing: the
translate + search times the engine writes to its log where it does (:data:`LOG_TIMES`), else
the time of the solve call itself (``planner_s_from`` says which).

The parent (:mod:`mortplan.planners.symbolic`) runs this through :func:`mortplan.procs.run`: in
its own process group, killed at the time limit (some engines ignore their ``timeout``), under
the memory cap; and this side calls :func:`mortplan.procs.die_with_parent` first, so nothing
outlives a killed parent.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

from ..procs import die_with_parent, one_line

#: the engine's own clock in its log: (regex, scale to seconds); every match is summed.
#: Fast Downward and SymK (a Fast Downward fork): the translator's wall time ("Done! [0.02s CPU,
#: 0.014s wall-clock]") plus the search component's "Total time: 0.31s"; LPG: "Total time: 0.02";
#: ENHSP: "Planning Time (msec): 142". Engines that run in this process (pyperplan, Tamer) write
#: no such line: their planner time is the solve call.
LOG_TIMES: tuple[tuple[str, float], ...] = (
    (r"^Done! \[[0-9.]+s CPU, ([0-9.]+)s wall-clock\]", 1.0),
    (r"^(?:\[t=[^]]*\] )?Total time:\s+([0-9.]+)s?\s*$", 1.0),
    (r"^Planning Time \(msec\): ([0-9.]+)", 0.001),
)


def log_seconds(log: str) -> float | None:
    """The engine's own translate + search seconds from its log (:data:`LOG_TIMES`), None if it has none.

    >>> log_seconds("Done! [0.020s CPU, 0.014s wall-clock]\\n[t=0.0022s, 10412 KB] Total time: 0.002251s\\n")
    0.016251
    >>> log_seconds("Total time:      0.02")  # LPG
    0.02
    >>> log_seconds("no times here") is None
    True
    """
    import re

    total, found = 0.0, False
    for line in log.splitlines():
        line = line.strip()
        for pattern, scale in LOG_TIMES:
            m = re.match(pattern, line)
            if m:
                total += float(m.group(1)) * scale
                found = True
                break
    return round(total, 6) if found else None


def run_engine(engine: str, domain: str, problem: str, timeout: float | None = None) -> dict[str, Any]:
    """Solve the PDDL pair with the unified-planning engine called ``engine`` (in this process)."""
    import warnings

    from unified_planning.io import PDDLReader
    from unified_planning.model.metrics import MinimizeSequentialPlanLength
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    env = get_environment()
    env.credits_stream = None
    if engine not in env.factory.engines:
        return {"error": f"unified-planning engine {engine!r} is not installed"}
    parsed = PDDLReader().parse_problem(domain, problem)
    parsed.add_quality_metric(MinimizeSequentialPlanLength())
    with warnings.catch_warnings():  # "cannot establish whether X can solve this", "X ignores timeout"
        warnings.simplefilter("ignore")
        with OneshotPlanner(name=engine) as planner:
            t0 = time.perf_counter()
            result = planner.solve(parsed, timeout=timeout)
            seconds = time.perf_counter() - t0
    steps = []
    if result.plan is not None:
        for a in result.plan.actions:
            steps.append([a.action.name, [str(p) for p in a.actual_parameters]])
    logged = log_seconds("\n".join(m.message for m in result.log_messages or ()))
    return {
        "status": result.status.name,
        "engine": planner.name,
        "steps": steps,
        "solve_s": round(seconds, 6),
        "planner_s": min(logged, round(seconds, 6)) if logged is not None else round(seconds, 6),
        "planner_s_from": "log" if logged is not None else "solve call",
    }


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) not in (4, 5):
        print("usage: python -m mortplan.planners.up_engine ENGINE DOMAIN PROBLEM OUT.json [TIMEOUT]", file=sys.stderr)
        return 2
    engine, domain, problem, out = args[:4]
    timeout = float(args[4]) if len(args) == 5 else None
    die_with_parent()
    try:
        res = run_engine(engine, domain, problem, timeout)
    except Exception as e:  # reported to the parent as one line, never a traceback
        res = {"error": one_line(f"{type(e).__name__}: {e}")}
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(res, f)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
