"""``search="maxsat"``: the lazy cycle hitting set on RC2, against brute force on random digraphs.

On every SAT solver it offers, seeded or not, it must return a minimum feedback vertex set
(tests/test_sipp_kernel.py's brute force), also on graphs whose cycles are longer than the
seed's, where the rows found later go into the same solver (more than one round). Every bound
it reports while it searches is at most the true minimum. Cut short by its time limit, it still
returns a feedback vertex set and a bound no higher than the minimum. The planner path, on the
exhaustive optimum of small MORT instances, is in tests/test_sipp_exact.py.
"""

from __future__ import annotations

import random

import pytest
from test_sipp_cycles import _component, long_cycles
from test_sipp_kernel import acyclic, min_fvs, random_digraph

from mortplan.planners.sipp.maxsat import SAT_SOLVERS, solve_maxsat

pytest.importorskip("pysat")


@pytest.mark.parametrize(
    "sat_solver,seeded,separate", [(s, True, False) for s in SAT_SOLVERS] + [("g4", False, False), ("g4", False, True)]
)
def test_maxsat_loop_finds_a_minimum_fvs(sat_solver, seeded, separate):
    rounds = 0
    graphs = [random_digraph(s) for s in range(100)] + [long_cycles(s) for s in range(100)]
    for k, succ in enumerate(graphs):
        best, _ = min_fvs(succ)
        sol = solve_maxsat(_component(succ), 30.0, set(succ), None, seeded, sat_solver, 1, 0, separate)
        assert sol.optimal and sol.status == "OPTIMAL", (k, sat_solver, seeded)
        assert len(sol.buffered) == best, (k, sat_solver, seeded, len(sol.buffered), best)
        assert acyclic(succ, sol.buffered), (k, sat_solver, seeded)
        assert sol.bound == best
        rounds += sol.iterations > 1
    if not separate:  # RC2 alone: the rows found later go into the same solver
        assert rounds >= 5, "no graph needed a second round: the incremental part is untested"


def test_maxsat_reports_valid_bounds_while_it_searches():
    """Every (incumbent, bound) it reports brackets the true minimum, and the last meets it."""
    for seed in range(60):
        succ = long_cycles(seed)
        best, _ = min_fvs(succ)
        heard: list[tuple[int, float]] = []
        sol = solve_maxsat(_component(succ), 30.0, set(succ), lambda i, b: heard.append((i, b)), False, separate=False)
        assert sol.optimal and len(sol.buffered) == best
        assert all(b <= best and i >= best for i, b in heard), (seed, heard, best)
        assert heard[-1] == (best, best)


def dense(seed: int, n: int = 60) -> dict[int, set[int]]:
    """A random digraph dense with 2-cycles: far too big for a proof in a few milliseconds."""
    rng = random.Random(seed)
    succ: dict[int, set[int]] = {v: set() for v in range(n)}
    for u in range(n):
        for v in range(n):
            if u != v and rng.random() < 0.12:
                succ[u].add(v)
    return succ


def test_time_limit_returns_a_feedback_set_and_a_valid_bound():
    """A limit far below the proof's time: the answer is still feasible and its bound valid
    (the true minimum from a run with time to prove it)."""
    cut = 0
    for seed in range(3):
        succ = dense(seed)
        comp = _component(succ)
        full = solve_maxsat(comp, 120.0, set(succ))
        assert full.optimal and acyclic(succ, full.buffered)
        short = solve_maxsat(comp, 0.02, set(succ), separate=False)
        assert acyclic(succ, short.buffered)
        assert short.bound <= len(full.buffered) <= len(short.buffered)
        cut += not short.optimal
    assert cut, "every short run proved its graph: the time limit is untested"


def test_auto_picks_maxsat_up_to_the_size_and_core_above(monkeypatch):
    """The default ``search="auto"`` sends a component of at most ``AUTO_MAXSAT`` vertices to
    RC2 and a larger one to the CP-SAT core search; both answers are the minimum."""
    from mortplan import pyramid3d, solve
    from mortplan.planners.sipp import lazy

    inst = pyramid3d(7, "in-place", 1)
    res = solve(inst, "sipp", stability="none")
    kernel = res.stats["largest_component"]
    assert kernel > 10 and res.stats["search"] == {"maxsat": 1}
    monkeypatch.setattr(lazy, "AUTO_MAXSAT", kernel - 1)
    other = solve(inst, "sipp", stability="none")
    assert other.stats["search"] == {"core": 1}
    assert other.num_moves == res.num_moves and res.stats["gap"] == other.stats["gap"] == 0
