"""SIPP is exact: its move count equals the exhaustive BFS optimum on many small random instances.

Also: every formulation and solver agrees, with and without the kernel's reductions, greedy is legal and never shorter, and
the stats are consistent with the plan.
"""

from __future__ import annotations

import pytest
from bfs import optimum
from instances import small_random

from mortplan import solve, validate
from mortplan.model.plan import Status

SEEDS = range(320)


@pytest.fixture(scope="module")
def cases():
    out = []
    for s in SEEDS:
        inst = small_random(s)
        best = optimum(inst)
        assert best is not None, f"{inst.name}: BFS found no plan (combinatorial MORT always has one)"
        out.append((inst, best[0]))
    return out


def test_enough_variety(cases):
    names = [inst.name for inst, _ in cases]
    assert len(cases) >= 300
    for kind in ("pyramid2d", "pyramid3d", "random-pile", "mixed"):
        assert sum(n.startswith(kind) for n in names) >= 30, kind
    assert sum("disjoint" in n for n in names) >= 30 and sum("in-place" in n for n in names) >= 30
    assert all(len(inst) <= 9 for inst, _ in cases)


def test_sipp_equals_bfs_optimum(cases):
    for inst, best in cases:
        res = solve(inst, "sipp", stability="none")
        assert res.status is Status.OPTIMAL, inst.name
        assert res.num_moves == best, f"{inst.name}: sipp {res.num_moves} != BFS {best}"
        assert validate(inst, res.moves).ok
        assert res.stats["best_bound"] == best and res.stats["gap"] == 0.0


def test_greedy_legal_and_never_shorter(cases):
    longer = 0
    for inst, best in cases:
        res = solve(inst, "greedy", stability="none")
        assert res.status is Status.FEASIBLE
        assert validate(inst, res.moves).ok
        assert res.num_moves >= best, inst.name
        longer += res.num_moves > best
    assert longer > 0  # greedy is a heuristic: on this many instances it must miss sometimes


@pytest.mark.parametrize(
    "opts",
    [
        {"formulation": "order"},
        {"formulation": "perm"},
        {"formulation": "cycles"},
        {"formulation": "cycles", "seed_cycles": False},
        {"formulation": "cycles", "search": "core"},
        {"formulation": "cycles", "search": "portfolio"},
        {"formulation": "cycles", "search": "maxsat"},
        {"formulation": "cycles", "search": "maxsat", "sat_solver": "g3", "seed_cycles": False},
        {"formulation": "cycles", "search": "maxsat", "reductions": False},
        {"formulation": "cycles", "search": "maxsat", "decompose": False, "warm_start": False},
        {"formulation": "cycles", "threads": 1},
        {"formulation": "cycles", "solver": "mip"},
        {"formulation": "cycles", "reductions": False},
        {"formulation": "cycles", "warm_start": False},
        {"solver": "mip"},
        {"reductions": False},
        {"decompose": False},
        {"warm_start": False},
    ],
    ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()),
)
def test_every_formulation_is_exact(cases, opts):
    for inst, best in cases[::2]:
        res = solve(inst, "sipp", stability="none", **opts)
        assert res.status is Status.OPTIMAL, (inst.name, opts)
        assert res.num_moves == best, (inst.name, opts, res.num_moves, best)
