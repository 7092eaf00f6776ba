"""The stability loop's generalised cuts never cut off a stable plan.

Every cut claims: every plan of the covered class (each object at most twice, tests/bfs.py)
that buffers none of ``cut.direct`` passes through an arrangement in which one of
``cut.cases`` stands alone, and each case is unstable. Both halves are checked here against
ground truth that does not use the cut's reasoning: the exhaustive search of tests/bfs.py,
asked to avoid every such arrangement and to keep the objects of ``direct`` out of the buffer,
must find no plan; and the checker must find every case unstable.
"""

from __future__ import annotations

import random
from collections import Counter

import pytest
from bfs import initial, stable_optimum, successors
from instances import stable_small, stable_wall

from mortplan.graphs import dependencies
from mortplan.model.instance import Loc
from mortplan.physics import make_checker, table_key
from mortplan.planners.sipp.cuts import CutFinder, failing_groups

_LOC = (Loc.START, Loc.GOAL, Loc.BUFFER)


def _reachable_unstable(inst, static, limit=400):
    """Arrangements one legal move apart from a stable one, reached through stable ones
    (breadth first, at most ``limit``), that the checker finds unstable."""
    seen = {initial(inst)}
    queue = [initial(inst)]
    out = []
    while queue and len(seen) < limit:
        s = queue.pop(0)
        for _, _, _, t in successors(inst, s):
            if t in seen:
                continue
            seen.add(t)
            locs = tuple(_LOC[x] for x in t)
            if static.check(inst, locs).stable:
                queue.append(t)
            else:
                out.append(locs)
    return out


def _alone(inst, table, case, locs) -> bool:
    """Whether ``case`` stands in ``locs`` and every pose touching it is empty."""
    on = table_key(inst, ((i, loc) for i, loc in enumerate(locs) if loc is not Loc.BUFFER))
    if not case <= on:
        return False
    members = {i for i, _ in case}
    return not any(v in on for u in case for v, _ in table.neighbours(u) if v[0] not in members)


@pytest.mark.parametrize("tilt", [0.0, 2.0])
def test_every_cut_is_confirmed_by_exhaustive_search(tilt):
    kinds: Counter = Counter()
    rng = random.Random(7)
    with make_checker("static") as flat, make_checker("static", tilt=tilt) as static:
        cases = [stable_small(seed, flat) for seed in range(20)] + [stable_wall(seed, flat) for seed in range(80)]
        for inst in cases:
            deps = dependencies(inst)
            finder = CutFinder(deps, static, static)
            table = static.contact_table(inst)
            moving = [v for v in range(len(inst)) if v not in deps.settled]
            tried = set()
            for locs in _reachable_unstable(inst, static):
                for group in failing_groups(static, deps, locs):
                    for _ in range(3):
                        buffered = frozenset(v for v in moving if rng.random() < 0.4)
                        if (group, buffered) in tried:
                            continue
                        tried.add((group, buffered))
                        cut = finder.cut(group, buffered)
                        if cut is None:
                            continue
                        assert not cut.direct & buffered
                        kinds["unconditional" if not cut.direct else "conditional"] += 1
                        kinds["split" if len(cut.cases) > 1 else "one case"] += 1
                        for case in cut.cases:
                            assert not static.check_table(inst, case).stable, (inst.name, case)

                        def avoids(locs, cut=cut, inst=inst, table=table):
                            if any(locs[v] is Loc.BUFFER for v in cut.direct):
                                return False
                            return not any(_alone(inst, table, c, locs) for c in cut.cases)

                        assert stable_optimum(inst, avoids) is None, (inst.name, cut)
    # every kind of cut must have fired, or this proves nothing about it
    assert all(kinds[k] >= 3 for k in ("unconditional", "conditional", "split", "one case")), kinds
