"""Run one unified-planning one-shot engine on a PDDL domain/problem pair; the child side of ``symbolic``.

``python -m mortplan.planners.up_engine ENGINE DOMAIN PROBLEM OUT.json [TIMEOUT]`` parses the pair
with unified-planning's ``PDDLReader``, adds the plan-length quality metric (so an optimal engine
can report ``SOLVED_OPTIMALLY``: the encodings have unit costs, so the shortest plan is the
fewest moves), solves, and writes one JSON object to OUT.json:

* ``{"status": "<PlanGenerationResultStatus name>", "engine": "<engine's own name>",
  "steps": [["action", ["arg", ...]], ...], "solve_s": <seconds in the engine's solve call>}``
  (``steps`` empty without a plan), or
* ``{"error": "<one line>"}`` when anything goes wrong.

The parent (:mod:`mortplan.planners.symbolic`) runs this in its own process group and kills the
group at the time limit, because some engines ignore their ``timeout``. With ``MORTPLAN_ENGINE_MEMORY_MB``
set, the process caps its address space first; the engine's processes inherit the cap. On Linux
it also takes its process group down when the parent dies, so nothing outlives a killed parent.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Sequence
from typing import Any

#: environment variable: cap this process (and the engine processes it starts) at so many MiB
MEMORY_ENV = "MORTPLAN_ENGINE_MEMORY_MB"


def cap_memory_from_env() -> None:
    """Apply :data:`MEMORY_ENV` as the address-space limit, inherited by every process started later."""
    mb = os.environ.get(MEMORY_ENV)
    if mb:
        import resource

        nbytes = int(mb) * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (nbytes, nbytes))


#: environment variable: the pid of the mortplan process that started this one
PARENT_ENV = "MORTPLAN_ENGINE_PARENT"


def die_with_parent() -> None:
    """On Linux, take this process group (the engine and its helpers) down when the parent dies.

    The parent kills the group at the time limit; this covers the parent itself being killed
    (SIGTERM, SIGKILL, a crash), so an engine that ignores its timeout cannot be orphaned.
    """
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    def kill_group(*_: object) -> None:
        os.killpg(os.getpgrp(), signal.SIGKILL)

    signal.signal(signal.SIGTERM, kill_group)
    ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG: SIGTERM to us when the parent dies
    parent = os.environ.get(PARENT_ENV)
    if parent and os.getppid() != int(parent):  # it died before prctl took effect
        kill_group()


def one_line(text: str, limit: int = 300) -> str:
    """``text`` squeezed onto one line of at most ``limit`` characters."""
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[: limit - 3] + "..."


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
    return {"status": result.status.name, "engine": planner.name, "steps": steps, "solve_s": round(seconds, 6)}


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) not in (4, 5):
        print("usage: python -m mortplan.planners.up_engine ENGINE DOMAIN PROBLEM OUT.json [TIMEOUT]", file=sys.stderr)
        return 2
    engine, domain, problem, out = args[:4]
    timeout = float(args[4]) if len(args) == 5 else None
    die_with_parent()
    try:
        cap_memory_from_env()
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
