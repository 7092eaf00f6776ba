"""The pybullet checker's world reuse: removing the last check's bodies is as good as a reset."""

from __future__ import annotations

import random

from mortplan.scenarios.arrangements import arrangements
from mortplan.model.geometry import Placed, Pose, Shape
from mortplan.physics.bullet import BulletChecker


def test_reused_world_gives_bit_identical_drifts_in_any_order():
    cube = Shape.make_box(1, 1, 1)
    ledge = [Placed(cube, Pose(0, 0, 0.5)), Placed(cube, Pose(0.7, 0, 1.5))]  # the top cube falls
    samples = [list(s.placed) for s in arrangements(10, seed=3, sizes=(4, 9))] + [ledge]
    order = list(range(len(samples)))
    random.Random(1).shuffle(order)
    with BulletChecker(reuse_world=False) as fresh, BulletChecker() as reused:
        want = {k: fresh.simulate(samples[k]) for k in range(len(samples))}
        got = {k: reused.simulate(samples[k]) for k in order}
        got_again = reused.simulate(samples[order[0]])
    assert got == want and got_again == want[order[0]]
    assert any(max(d) > 0.05 for d in want.values())  # the ledge falls: bodies do move
