"""``--max-buffers K``: sipp against an exhaustive search with the same cap; greedy respects it.

The ground truth is tests/bfs.py: a breadth-first search over the location vectors that asks
only the geometry primitives, here restricted to the arrangements with at most K objects in
the buffer. sipp's claim (docs/algorithms.md, "Bounded buffer space") is the two-move class:
its moves and its ``infeasible`` must equal the search over two-move plans. The search over
*all* plans is run beside it, to count how often the class misses a shorter plan (recorded,
and asserted never to beat the unrestricted search).
"""

from __future__ import annotations

import random

import pytest
from bfs import replay_ok, stable_optimum

import mortplan
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, MortObject
from mortplan.model.plan import running_buffers


def line_pile(n: int, seed: int, slots: int, step: float = 0.5) -> Instance:
    """Unit cubes dropped on a row of ``slots`` positions ``step`` apart, start and goal drawn
    independently (in place): half-offsets make bridges and overhangs, so piles interlock."""
    rng = random.Random(f"line-{n}-{seed}")
    xs = [step * i for i in range(slots)]

    def drop() -> list[tuple[float, float]]:
        placed: list[tuple[float, float]] = []
        for _ in range(n):
            x = rng.choice(xs)
            top = max((z + 0.5 for px, z in placed if abs(px - x) < 1 - 1e-9), default=0.0)
            placed.append((x, top + 0.5))
        return placed

    s, g = drop(), drop()
    rng.shuffle(g)
    box = Shape.make_box(1, 1, 1)
    objs = tuple(MortObject(f"c{i}", box, Pose(s[i][0], 0, s[i][1]), Pose(g[i][0], 0, g[i][1])) for i in range(n))
    return Instance(f"line-{n}-{slots}-s{seed}", objs)


#: line piles whose cap costs extra moves at some K (found by a scan over seeds; the test
#: itself re-establishes it with the exhaustive search, nothing here is an expected value)
COSTLY = [(5, 6, s) for s in (8, 107, 1743, 2067, 2187, 2249, 2509)] + [(7, 10, s) for s in (14, 21, 173)]
COSTLY += [(6, 7, s) for s in (148, 169, 794, 1188)]


def _instances() -> list[Instance]:
    out = [line_pile(n, seed, slots) for n, slots, seed in COSTLY]
    out += [line_pile(5, seed, 6) for seed in range(1000, 1100)]
    out += [line_pile(6, seed, 8) for seed in range(60)]
    out += [mortplan.random_pile(6, "in-place", seed=s) for s in range(60)]
    out += [mortplan.random_pile(7, "disjoint", seed=s) for s in range(40)]
    out += [mortplan.pyramid2d(3, "in-place", seed=s) for s in range(20)]
    out += [mortplan.pyramid3d(2, "in-place", seed=s) for s in range(20)]
    return out


def _free(locs) -> bool:
    return True


@pytest.mark.slow
def test_sipp_cap_equals_the_exhaustive_search_over_two_move_plans() -> None:
    insts = _instances()
    assert len({i.name for i in insts}) >= 300
    counts = {"runs": 0, "free": 0, "costs": 0, "infeasible": 0, "class_misses": 0}
    for inst in insts:
        uncapped = stable_optimum(inst, _free)
        assert uncapped is not None, inst.name
        for k in (0, 1, 2, 3):
            truth = stable_optimum(inst, _free, max_buffers=k)
            every = stable_optimum(inst, _free, two_move=False, max_buffers=k)
            res = mortplan.solve(inst, backend="sipp", stability="none", max_buffers=k)
            counts["runs"] += 1
            if truth is None:
                counts["infeasible"] += 1
                assert res.status is mortplan.Status.INFEASIBLE, (inst.name, k, res.status, res.num_moves)
                assert "at most" in res.stats["reason"] and "\n" not in res.stats["reason"]
            else:
                assert res.status is mortplan.Status.OPTIMAL, (inst.name, k, res.stats)
                assert res.num_moves == truth[0], (inst.name, k, res.num_moves, truth[0])
                assert running_buffers(res.moves) <= k and replay_ok(inst, res.moves)
                counts["costs" if truth[0] > uncapped[0] else "free"] += 1
            # the two-move class never beats every plan; where it misses one, it is counted
            if every is not None and (truth is None or every[0] < truth[0]):
                counts["class_misses"] += 1
            assert truth is None or (every is not None and every[0] <= truth[0])
    print(counts)
    assert counts["costs"] >= 10 and counts["infeasible"] >= 100 and counts["free"] >= 100, counts


def test_sipp_cap_on_hand_picked_piles() -> None:
    """The fast slice of the exhaustive comparison: the piles where the cap costs moves."""
    costly = 0
    for n, slots, seed in COSTLY:
        inst = line_pile(n, seed, slots)
        uncapped = stable_optimum(inst, _free)
        for k in range(0, 6):
            truth = stable_optimum(inst, _free, max_buffers=k)
            res = mortplan.solve(inst, backend="sipp", stability="none", max_buffers=k)
            assert (res.num_moves if res.status.has_plan else None) == (truth[0] if truth else None), (inst.name, k)
            costly += truth is not None and truth[0] > uncapped[0]
    assert costly >= len(COSTLY)


@pytest.mark.parametrize("seed", range(30))
def test_greedy_respects_the_cap(seed: int) -> None:
    inst = line_pile(6, seed, 8) if seed % 2 else mortplan.random_pile(7, "in-place", seed=seed)
    for k in range(0, 4):
        res = mortplan.solve(inst, backend="greedy", stability="none", max_buffers=k)
        if res.status.has_plan:
            assert running_buffers(res.moves) <= k
            truth = stable_optimum(inst, _free, two_move=False, max_buffers=k)
            assert truth is not None and res.num_moves >= truth[0]
        else:
            assert res.status is mortplan.Status.UNSOLVED and f"more than {k}" in res.stats["reason"]


@pytest.mark.slow
def test_sipp_cap_with_physics_equals_the_exhaustive_search() -> None:
    """With a stability test on, against the search over stable two-move plans with the cap."""
    from mortplan.model.settings import StabilitySetting
    from mortplan.physics import checker_for

    counts = {"solved": 0, "infeasible": 0, "costs": 0}
    with checker_for(StabilitySetting("static", 0.0)) as chk:
        cases = [mortplan.random_pile(6, "in-place", seed=s) for s in range(12)]
        cases += [line_pile(n, seed, slots) for n, slots, seed in COSTLY[:2]]
        for inst in cases:

            def stable(locs, inst=inst):
                return chk.check(inst, locs).stable

            uncapped = stable_optimum(inst, stable)
            for k in (0, 1, 2):
                truth = stable_optimum(inst, stable, max_buffers=k)
                res = mortplan.solve(inst, backend="sipp", stability="static", tilt=0.0, max_buffers=k)
                if truth is None:
                    counts["infeasible"] += 1
                    assert res.status is mortplan.Status.INFEASIBLE, (inst.name, k, res.stats)
                    continue
                counts["solved"] += 1
                counts["costs"] += uncapped is not None and truth[0] > uncapped[0]
                assert res.status is mortplan.Status.OPTIMAL, (inst.name, k, res.stats)
                assert res.num_moves == truth[0] and running_buffers(res.moves) <= k, (inst.name, k)
    print(counts)
    assert counts["solved"] >= 10 and counts["infeasible"] >= 5, counts


@pytest.mark.parametrize("seed", range(24))
def test_objective_buffers_is_the_fewest_running_buffers_then_moves(seed: int) -> None:
    """Against the exhaustive search: the smallest K with a two-move plan, and its fewest moves."""
    inst = line_pile(5, 1000 + seed, 6) if seed % 3 else mortplan.random_pile(6, "in-place", seed=seed)
    k = 0
    while (truth := stable_optimum(inst, _free, max_buffers=k)) is None:
        k += 1
    res = mortplan.solve(inst, backend="sipp", stability="none", objective="buffers")
    assert res.status is mortplan.Status.OPTIMAL
    assert (running_buffers(res.moves), res.num_moves) == (k, truth[0]), inst.name
