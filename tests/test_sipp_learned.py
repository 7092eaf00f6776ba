"""The learned schedule search (planners/sipp/learned.py) is exact.

Per buffer set it must agree with the depth-first schedule search (exhaustive, tested against
tests/bfs.py elsewhere) on whether a stable plan exists, and every plan it returns must be legal
(the shared validator and tests/bfs.py's own move rules), buffer exactly that set and stand in
every arrangement. Checked with the static checker and with a stub whose verdicts are not the
static LP's (so the learned patterns are mostly whole arrangements: the fallback path). Through
the loop, with slices so short that every failing depth-first search is handed to the learned
search, the loop's answers must be the exhaustive search's (tests/bfs.py).
"""

from __future__ import annotations

import random
import zlib

import pytest
from bfs import replay_ok, stable_optimum
from instances import plank_on_cube, stable_small, stable_wall

from mortplan import solve, validate
from mortplan.graphs import dependencies
from mortplan.model.instance import Loc
from mortplan.model.plan import Status
from mortplan.physics import make_checker, replay
from mortplan.planners.sipp.cuts import Precedences
from mortplan.planners.sipp.learned import PatternStore, applies, find_learned
from mortplan.planners.sipp.schedule import find_schedule


@pytest.fixture(scope="module")
def static():
    with make_checker("static") as chk:
        yield chk


class _Stub:
    """The static verdict, but one arrangement in five (by a hash of the arrangement) falls."""

    def __init__(self, static) -> None:
        self.static = static

    def _extra_fall(self, inst, state) -> bool:
        key = ",".join(f"{i}{l.value[0]}" for i, l in enumerate(state) if l is not Loc.BUFFER)
        return zlib.crc32(f"{inst.name}:{key}".encode()) % 5 == 0

    def check(self, inst, state):
        res = self.static.check(inst, state)
        if res.stable and self._extra_fall(inst, state) and any(l is not Loc.BUFFER for l in state):
            return type(res)(**{**res.__dict__, "stable": False}) if hasattr(res, "__dict__") else _Verdict(False)
        return res

    def cheap_verdict(self, inst, state):
        return None


class _Verdict:
    def __init__(self, stable: bool) -> None:
        self.stable = stable


def _stands(inst, moves, chk) -> bool:
    state = [Loc.GOAL if o.same_pose else Loc.START for o in inst.objects]
    for m in moves:
        state[inst.index[m.object]] = m.dst
        if not chk.check(inst, state).stable:
            return False
    return True


def _cases(static, n: int):
    out = [stable_wall(seed, static) for seed in range(n)] + [stable_small(seed, static) for seed in range(n // 2)]
    return [inst for inst in out if applies(dependencies(inst), frozenset())]


def _buffer_sets(deps, rng: random.Random):
    """Greedy's buffer set (one with a legal plan), that with one or two more objects, and a
    random small set (often without any legal plan)."""
    from mortplan.planners.greedy import greedy_builder

    movable = list(deps.movable)
    g = frozenset(greedy_builder(deps).buffer_visits)
    sets = {g, frozenset(rng.sample(movable, min(len(movable), rng.randint(0, 2))))}
    for k in (1, 2):
        sets.add(g | frozenset(rng.sample(movable, min(len(movable), k))))
    return sorted(sets, key=sorted)


@pytest.mark.parametrize("kind", ["static", "stub"])
def test_learned_search_agrees_with_depth_first_search(static, kind):
    rng = random.Random(7)
    counts = {"sets": 0, "plans": 0, "refuted": 0, "learned": 0}
    for inst in _cases(static, 40):
        deps = dependencies(inst)
        chk = static if kind == "static" else _Stub(static)
        prec = Precedences(deps)
        for b in _buffer_sets(deps, rng):
            dfs = find_schedule(deps, b, chk, list(range(deps.n)), float("inf"))
            res = find_learned(deps, b, chk, static, PatternStore(), float("inf"), prec)
            counts["sets"] += 1
            counts["learned"] += res.learned
            assert (dfs.moves is None) == (res.moves is None), (inst.name, sorted(b))
            if res.moves is None:
                assert dfs.proven and res.proven, (inst.name, sorted(b))
                counts["refuted"] += 1
                continue
            counts["plans"] += 1
            assert validate(inst, res.moves).ok and replay_ok(inst, res.moves)
            assert {inst.index[m.object] for m in res.moves if m.dst is Loc.BUFFER} == b
            assert _stands(inst, res.moves, chk)
    # the comparison must cover both answers, and the search must have learned on the way
    assert counts["plans"] >= 20 and counts["refuted"] >= 20 and counts["learned"] >= (5 if kind == "static" else 20), counts


def test_loop_with_the_learned_search_equals_exhaustive_search(static, monkeypatch):
    """Slices so short that every failing depth-first search is cut: the revisits are learned searches."""
    from mortplan.planners.sipp import physics_loop

    monkeypatch.setattr(physics_loop, "MIN_SLICE_S", 1e-6)
    monkeypatch.setattr(physics_loop, "SLICE_FRACTION", 0.0)
    rounds = revisits = 0
    for inst in [stable_wall(seed, static) for seed in range(50)]:
        truth = stable_optimum(inst, lambda locs, inst=inst: static.check(inst, locs).stable)
        res = solve(inst, "sipp", stability="static", tilt=0, time_limit=60)
        rounds += res.stats.get("learned_rounds", 0)
        revisits += res.stats.get("revisited", 0)
        if truth is None:
            assert res.status is Status.INFEASIBLE, (inst.name, res.stats)
            continue
        assert res.status is Status.OPTIMAL, (inst.name, res.stats)
        assert res.num_moves == truth[0], (inst.name, res.num_moves, truth[0])
        assert replay(inst, res.moves, static).stable
    assert rounds >= 3, (rounds, revisits)


def test_one_learned_pattern_refutes_what_depth_first_search_meets_under_every_interleaving(static):
    """A counterweighted plank at the goal: O, which lies on W at start, tips the plank unless
    W is placed first; with nothing buffered O must go first, so no stable schedule exists.
    Eight loose cubes elsewhere interleave freely with it: the depth-first search meets the
    fall again after every subset of them (their phases differ), the learned search learns
    "C, P, O at their goals with W's goal empty" once, and the precedences then leave no order
    (measured: 1535 DFS nodes; 2 rounds and 1 pattern)."""
    inst = plank_on_cube("counterweight-interleaved", -0.6, 8)
    deps = dependencies(inst)
    none = frozenset()
    dfs = find_schedule(deps, none, static, list(range(deps.n)), float("inf"))
    res = find_learned(deps, none, static, static, PatternStore(), float("inf"), Precedences(deps))
    assert dfs.moves is None and dfs.proven and res.moves is None and res.proven
    assert dfs.nodes >= 2**8, dfs.nodes
    assert res.rounds <= 3 and res.learned <= 2, (res.rounds, res.learned)
    # buffering O is enough: both searches find that plan, and it stands
    o = frozenset({inst.index["O"]})
    found = find_learned(deps, o, static, static, PatternStore(), float("inf"), Precedences(deps))
    assert found.moves is not None and _stands(inst, found.moves, static) and validate(inst, found.moves).ok
    assert find_schedule(deps, o, static, list(range(deps.n)), float("inf")).moves is not None
