"""The static checker agrees with pybullet on the arrangements planners ask about."""

from __future__ import annotations

import pytest

from mortplan.benchmarks import physics_crossval as crossval


def test_arrangements_are_seeded_and_mixed():
    a = crossval.arrangements(40, seed=5, sizes=(5, 12))
    b = crossval.arrangements(40, seed=5, sizes=(5, 12))
    assert [(s.family, s.source, s.placed) for s in a] == [(s.family, s.source, s.placed) for s in b]
    assert {s.family for s in a} == {name for name, _ in crossval.FAMILIES}


def test_static_agrees_with_pybullet_on_60_arrangements():
    res = crossval.run(60, seed=1, sizes=(5, 15))
    assert res["arrangements"] == 60
    # both verdicts represented, so agreement is not just "everything stands"
    assert 5 <= res["pybullet_unstable"] <= 55
    assert res["agreement"] >= 0.96, res["disagreements"]


@pytest.mark.slow
def test_static_agrees_with_pybullet_on_1000_arrangements():
    res = crossval.run(1000, seed=0)
    assert res["agreement"] >= 0.99, res["disagreements"]
    assert res["time"]["speedup_mean"] >= 20
