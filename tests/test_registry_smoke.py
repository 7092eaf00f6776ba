"""Every registered backend, by name: it solves small instances, its plans pass an independent
checker (the exhaustive search's own move rules), and an ``optimal`` is the exhaustive optimum.

Parametrised over the registry itself, so a backend cannot be registered untested.
"""

from __future__ import annotations

import pytest
from bfs import optimum, replay_ok
from instances import small_random

from mortplan import solve, validate
from mortplan.model.plan import Status
from mortplan.planners.base import Optimality
from mortplan.planners.registry import get_planner, planner_names

#: small instances of several kinds (pyramids, random piles, mixed boxes that stay), n <= 6
SEEDS = (0, 2, 3)
INSTANCES = [small_random(s) for s in SEEDS]


def test_the_instances_are_small_and_varied():
    assert all(len(i) <= 8 for i in INSTANCES) and len({i.name.split("-")[0] for i in INSTANCES}) == 3
    for inst in INSTANCES:  # the independent checker accepts an optimal plan and refuses a cut one
        _, plan = optimum(inst)
        assert replay_ok(inst, plan) and not replay_ok(inst, plan[:-1])


@pytest.mark.parametrize("backend", planner_names())
def test_every_registered_backend_solves_small_instances(backend: str):
    planner = get_planner(backend)
    assert planner.name == backend and planner.description
    for inst in INSTANCES:
        best = optimum(inst)
        assert best is not None, inst.name
        res = solve(inst, backend, stability="none", time_limit=120)
        assert res.status in (Status.OPTIMAL, Status.FEASIBLE), (backend, inst.name, res.stats)
        assert validate(inst, res.moves).ok and replay_ok(inst, res.moves), (backend, inst.name)
        assert res.num_moves >= best[0]
        if res.status is Status.OPTIMAL:
            assert res.num_moves == best[0], (backend, inst.name)
        if planner.optimality is Optimality.OPTIMAL:  # what compare trusts it for: a proof on small ones
            assert res.status is Status.OPTIMAL, (backend, inst.name, res.stats)
