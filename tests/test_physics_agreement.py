"""The static checker agrees with pybullet on the arrangements planners ask about."""

from __future__ import annotations

import pytest

from mortplan.scenarios.arrangements import FAMILIES, arrangements
from mortplan.physics.bullet import BulletChecker
from mortplan.physics.static import StaticChecker


def test_arrangements_are_seeded_and_mixed():
    a = arrangements(40, seed=5, sizes=(5, 12))
    b = arrangements(40, seed=5, sizes=(5, 12))
    assert [(s.family, s.source, s.placed) for s in a] == [(s.family, s.source, s.placed) for s in b]
    assert {s.family for s in a} == {name for name, _ in FAMILIES}


def verdicts(count: int, seed: int, sizes: tuple[int, int] = (5, 40)) -> list[tuple[bool, bool, str]]:
    """(static, pybullet, source) for each of ``count`` seeded arrangements."""
    static = StaticChecker()
    with BulletChecker() as bullet:
        return [
            (static.check_placed(s.placed).stable, bullet.check_placed(s.placed).stable, s.source)
            for s in arrangements(count, seed, sizes)
        ]


def test_static_agrees_with_pybullet_on_60_arrangements():
    got = verdicts(60, seed=1, sizes=(5, 15))
    unstable = sum(not b for _, b, _ in got)
    # both verdicts represented, so agreement is not just "everything stands"
    assert 5 <= unstable <= 55
    disagreements = [src for s, b, src in got if s != b]
    assert len(disagreements) <= 0.04 * len(got), disagreements


@pytest.mark.slow
def test_static_agrees_with_pybullet_on_1000_arrangements():
    got = verdicts(1000, seed=0)
    disagreements = [src for s, b, src in got if s != b]
    assert len(disagreements) <= 0.01 * len(got), disagreements
