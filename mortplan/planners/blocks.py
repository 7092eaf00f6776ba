"""Solve a blocksworld PDDL problem with any backend.

MORT's own planners (sipp, greedy, naive) solve the imported instance
(:mod:`mortplan.pddl.blocks_mort`), and their moves are written back as the domain's actions.
The symbolic backends run on the domain file as given and the problem file with safe object
names (:mod:`mortplan.pddl.blocksworld`), their home encoding, not on MORT's export; their
plans are checked by blocksworld's own semantics (:func:`~mortplan.pddl.blocksworld.replay`).
``plan_length`` is the number of the domain's actions in every case.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import PlannerBug
from ..model.plan import PlanResult, Status
from ..pddl.blocks_mort import BlocksInstance, plan_actions, to_instance
from ..pddl.blocksworld import BlocksProblem, read_domain, read_problem, replay
from .base import Options
from .registry import get_planner
from .symbolic import SymbolicPlanner


@dataclass(frozen=True)
class PddlRun:
    """One backend's run on a PDDL problem: the result, and its plan as the domain's actions."""

    result: PlanResult
    actions: tuple[tuple[str, tuple[str, ...]], ...]
    imported: BlocksInstance

    @property
    def plan_length(self) -> int:
        return len(self.actions)


def load(domain: str | Path, problem: str | Path) -> BlocksInstance:
    """Read and import a blocksworld pair (InputError on anything that is not one)."""
    d = read_domain(domain)
    return to_instance(read_problem(d, problem), Path(problem).stem)


def solve_pddl(domain: str | Path, problem: str | Path, backend: str, options: Options) -> PddlRun:
    """Solve ``problem`` of ``domain`` with ``backend``; the clock (``time_s``) includes reading and import.

    Options without a stability setting run with ``none``.
    """
    t0 = time.perf_counter()
    if options.stability is None:  # the PDDL has no physics: the default is none, not the planner's own
        options = replace(options, stability="none")
    bi = load(domain, problem)
    planner = get_planner(backend)
    planner.check_options(dict(options.extra))
    if isinstance(planner, SymbolicPlanner):
        return _symbolic(planner, domain, bi, options, t0)
    res = planner.solve(bi.instance, options)
    actions = tuple(plan_actions(bi, res.moves)) if res.status.has_plan else ()
    stats = {**res.stats, "plan_length": len(actions), "time_s": round(time.perf_counter() - t0, 6)}
    stats["planner_time_s"] = res.stats.get("time_s")
    return PddlRun(replace(res, stats=stats), actions, bi)


def _symbolic(planner: SymbolicPlanner, domain: str | Path, bi: BlocksInstance, options: Options, t0: float) -> PddlRun:
    why = planner.missing()
    p = bi.problem
    stats: dict = {"engine": planner.engine, "encoding": "original"}
    if why is not None:
        return PddlRun(PlanResult(bi.instance.name, planner.name, Status.ERROR, (), {**stats, "error": why}), (), bi)
    with tempfile.TemporaryDirectory(prefix="mortplan-up-") as tmp:
        dom = Path(tmp) / "domain.pddl"
        dom.write_text(Path(domain).read_text(encoding="utf-8"), encoding="utf-8")
        prob = Path(tmp) / "problem.pddl"
        prob.write_text(p.safe_text, encoding="utf-8")
        status, res, stats = planner.run_files(dom, prob, Path(tmp), options, t0, stats)
    actions: tuple = ()
    if status.has_plan:
        back = {v.lower(): k for k, v in p.safe.items()}
        actions = tuple((a, tuple(back.get(x.lower(), x) for x in args)) for a, args in res["steps"])
        wrong = replay(p, list(actions))
        if wrong is not None:
            raise PlannerBug(f"{planner.name} returned an invalid plan for {bi.instance.name!r}: {wrong}")
    stats = {**stats, "plan_length": len(actions), "block_moves": block_moves(p, actions)}
    stats["time_s"] = round(time.perf_counter() - t0, 6)
    stats["stability"] = "none"
    return PddlRun(PlanResult(bi.instance.name, planner.name, status, (), stats), actions, bi)


def block_moves(p: BlocksProblem, actions: tuple) -> int:
    """How many times a block is picked up: every action with 3 operators, the picks with 4."""
    if p.domain.style == "3-op":
        return len(actions)
    picks = {p.domain.actions[r][0].lower() for r in ("pickup", "unstack")}
    return sum(1 for a, _ in actions if a.lower() in picks)
