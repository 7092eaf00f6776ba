"""The same instance and options give the same plan on every run, at the default thread count.

Several of these instances have many optimal buffer sets, among which CP-SAT's parallel
workers picked differently from run to run before the canonical choice
(mortplan/planners/sipp/canonical.py).
"""

from __future__ import annotations

import pytest

import mortplan

RUNS = 5


def _plans(inst, **kw) -> set[tuple]:
    out = set()
    for _ in range(RUNS):
        res = mortplan.solve(inst, backend="sipp", **kw)
        assert res.status is mortplan.Status.OPTIMAL
        out.add(tuple(res.moves))
    return out


@pytest.mark.parametrize(
    "make",
    [
        lambda: mortplan.pyramid2d(11, "in-place", seed=9),
        lambda: mortplan.pyramid3d(5, "in-place", seed=0),
        lambda: mortplan.random_pile(30, "in-place", seed=3),
    ],
    ids=["pyramid2d-66-s9", "pyramid3d-55-s0", "random-pile-30-s3"],
)
@pytest.mark.parametrize("formulation", ["cycles", "order"])
def test_five_runs_one_plan_without_physics(make, formulation: str) -> None:
    inst = make()
    assert len(_plans(inst, stability="none", formulation=formulation)) == 1


@pytest.mark.slow
def test_five_runs_one_plan_on_the_pile_that_showed_it_with_physics() -> None:
    # three runs of main gave three plans of 123 moves here (minutes: physics on 66 blocks)
    assert len(_plans(mortplan.pyramid2d(11, "in-place", seed=9), stability="pybullet")) == 1


@pytest.mark.slow
def test_five_runs_one_plan_on_a_kernel_too_big_for_the_canonical_search() -> None:
    # a 162-object kernel component: RC2 alone decides it (no time limit)
    inst = mortplan.pyramid3d(9, "in-place", seed=1)
    assert len(_plans(inst, stability="none")) == 1


@pytest.mark.slow
@pytest.mark.parametrize(
    "make",
    [
        lambda: mortplan.pyramid2d(6, "in-place", seed=9),
        lambda: mortplan.pyramid3d(3, "in-place", seed=1),
        lambda: mortplan.random_pile(10, "in-place", seed=2),
    ],
    ids=["pyramid2d-21-s9", "pyramid3d-14-s1", "random-pile-10-s2"],
)
def test_five_runs_one_plan_with_physics(make) -> None:
    inst = make()
    assert len(_plans(inst, stability="pybullet")) == 1
