"""The default stability test (mortplan/physics/margin.py): a static 0.5 degree margin with the
LP's friction lowered to STATIC_MU, or standing in pybullet in both referee settings. Knife-edges
that only our simulator setting holds are refused by default, also when the LP would hold them up
by a friction lever; SIPP's default is exact against an exhaustive search with the same test.

pybullet is driven by hand here (tests/test_physics_tilt.py's ``bullet_stands``), not through
mortplan's checker.
"""

from __future__ import annotations

import pytest
from bfs import stable_optimum
from instances import stable_small, stable_wall
from test_physics_tilt import CUBE, LEDGE_OFFSETS, SLAB, _ledges, arrangements, bullet_stands, obj

from mortplan import solve
from mortplan.model.geometry import Placed, Pose
from mortplan.model.instance import Instance
from mortplan.model.io import check_arrangements
from mortplan.model.plan import Status
from mortplan.model.settings import StabilitySetting
from mortplan.physics import checker_for, make_checker, observing, replay
from mortplan.physics.margin import STATIC_MU
from mortplan.physics.tilt import DEFAULT_TILT

#: pybullet's own step and solver iterations, friction 0.8: the softer referee setting
SOFT = {"step": 1 / 240, "iterations": 50, "mu": 0.8}


def knife(d_x: float) -> Instance:
    """K goes onto A overhanging it; D (a half cube) onto K over the overhang, C onto K over A.
    D starts on C, so D leaves first. With D at ``d_x`` and C not yet home, K + D has its centre
    of mass ``0.3 - (0.25 * 2 + d_x) / 3`` inside A's edge: 4.0 mm at 0.388 (the issue's
    knife-edge, 0.7 % of the size), 6.7 mm at 0.380."""
    return Instance(f"knife-{d_x}", (
        obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
        obj("K", CUBE, (3, 0, 0.3), (0.25, 0, 0.9)),
        obj("C", SLAB, (-3, 0, 0.3), (0, 0, 1.5)),
        obj("D", SLAB, (-3, 0, 0.9), (d_x, 0, 1.5)),
    ))


def both_settings(placed: list[Placed]) -> bool:
    return bullet_stands(placed) and bullet_stands(placed, **SOFT)


def test_default_refuses_the_knife_edge_only_our_setting_holds():
    inst = knife(0.388)
    check_arrangements(inst)
    flat = solve(inst, "sipp", stability="pybullet", tilt=0)
    default = solve(inst, "sipp")  # no tilt: the default test
    assert default.stats["tilt"] is None
    assert (flat.status, default.status) == (Status.OPTIMAL, Status.OPTIMAL)
    assert (flat.num_moves, default.num_moves) == (3, 4)
    # by hand: the tilt-0 plan stands in our setting, but K + D falls at pybullet's own step
    flat_piles = arrangements(inst, flat.moves)
    assert all(bullet_stands(p) for p in flat_piles)
    assert not all(bullet_stands(p, **SOFT) for p in flat_piles)
    # every arrangement of the default plan stands in both settings
    assert all(both_settings(p) for p in arrangements(inst, default.moves))


@pytest.mark.parametrize("backend", ["sipp", "greedy"])
def test_planner_and_api_mean_the_same_by_the_same_words(backend):
    """The same stability words give the same test through ``Planner.solve`` and
    ``mortplan.solve``: on the 4 mm knife-edge, plain gravity takes a 3-move plan through it,
    and the default test (what "pybullet" alone names, and no words at all) refuses it."""
    from mortplan.planners.base import Options
    from mortplan.planners.registry import get_planner

    inst = knife(0.388)
    planner = get_planner(backend)
    words = [
        ({"stability": "pybullet"}, Options(stability="pybullet")),
        ({}, Options()),
        ({"stability": "pybullet", "tilt": 0}, Options(stability=StabilitySetting("pybullet", 0))),
        ({"stability": "static"}, Options(stability="static")),
    ]
    seen = set()
    for kwargs, opts in words:
        api, direct = solve(inst, backend, **kwargs), planner.solve(inst, opts)
        assert (api.status, api.moves, api.stats["tilt"]) == (direct.status, direct.moves, direct.stats["tilt"]), kwargs
        seen.add((kwargs.get("tilt"), api.status, api.num_moves))
    if backend == "sipp":  # the words do reach the checker: plain gravity and the default differ
        assert (0, Status.OPTIMAL, 3) in seen and (None, Status.OPTIMAL, 4) in seen


def test_default_accepts_what_both_settings_hold_below_the_static_margin():
    # 6.7 mm: too little for the static margin, but both pybullet settings hold it, so the
    # default keeps the 3-move plan that a fixed 1 degree tilt refuses
    inst = knife(0.380)
    kd = [Placed(CUBE, Pose(0, 0, 0.3)), Placed(CUBE, Pose(0.25, 0, 0.9)), Placed(SLAB, Pose(0.380, 0, 1.5))]
    with make_checker("static", tilt=DEFAULT_TILT) as static:
        assert not static.check_placed(kd).stable
    assert both_settings(kd)
    assert solve(inst, "sipp").num_moves == 3
    assert solve(inst, "sipp", tilt=1.0).num_moves == 4


def test_start_below_the_default_is_infeasible_with_the_reason():
    inst = Instance("start-knife", (
        obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
        obj("K", CUBE, (0.25, 0, 0.9), (3, 0, 0.3)),
        obj("D", SLAB, (0.388, 0, 1.5), (-3, 0, 0.3)),
    ))
    start = [o.at_start for o in inst.objects]
    assert bullet_stands(start) and not bullet_stands(start, **SOFT)
    res = solve(inst, "sipp")
    assert res.status is Status.INFEASIBLE and not res.moves
    assert res.stats["reason"].startswith("the start arrangement is unstable (margin)"), res.stats
    assert solve(inst, "sipp", tilt=0).status.has_plan


def test_margin_checker_is_the_static_margin_or_both_settings():
    """On ledges (offsets LEDGE_OFFSETS, straight, diagonal, with a half cube on top): the
    verdict is exactly "static at the margin, or pybullet by hand in both settings"; and the
    static half alone is never wrong about the soft setting."""
    kinds = {"static": 0, "pybullet": 0, "refused": 0}
    with make_checker("margin") as chk, make_checker("static", tilt=DEFAULT_TILT, mu=STATIC_MU) as static:
        for placed in _ledges():
            s = static.check_placed(placed).stable
            b = both_settings(placed)
            assert chk.check_placed(placed).stable == (s or b), [p.pose for p in placed]
            assert b or not s, [p.pose for p in placed]
            kinds["static" if s else "pybullet" if b else "refused"] += 1
    assert len(LEDGE_OFFSETS) > 4 and min(kinds.values()) >= 1, kinds


def test_sipp_default_is_exact_against_exhaustive_search():
    """SIPP's default equals a breadth-first search over every two-move plan asking the same
    test; on walls where pybullet decides some arrangements, so the pybullet half takes part."""
    counts = {"solved": 0, "infeasible": 0, "confirmed": 0}
    with make_checker("static") as flat, make_checker("margin") as chk:
        cases = [stable_small(seed, flat) for seed in range(4)] + [stable_wall(seed, flat) for seed in range(12)]
        for inst in cases:
            truth = stable_optimum(inst, lambda locs, inst=inst: chk.check(inst, locs).stable)
            res = solve(inst, "sipp")
            if truth is None:
                counts["infeasible"] += 1
                assert res.status is Status.INFEASIBLE, (inst.name, res.stats)
                continue
            counts["solved"] += 1
            assert res.status is Status.OPTIMAL, (inst.name, res.stats)
            assert res.num_moves == truth[0], (inst.name, res.num_moves, truth[0])
            assert replay(inst, res.moves, chk).stable
        counts["confirmed"] = chk.confirmed
    assert counts["solved"] >= 8 and counts["infeasible"] >= 1 and counts["confirmed"] >= 5, counts


def test_cheap_verdicts_never_contradict_the_check():
    """What the schedule search tries first (StabilityChecker.cheap_verdict) is the checker's
    own verdict whenever it gives one; and it gives one without simulating."""
    import itertools

    from mortplan.model.instance import Loc

    inst = knife(0.388)
    given = 0
    for name, options in (("margin", {}), ("combined", {"tilt": 1.0}), ("combined", {}), ("static", {"tilt": 1.0})):
        with make_checker(name, **options) as chk:
            for state in itertools.product((Loc.START, Loc.GOAL, Loc.BUFFER), repeat=len(inst)):
                if state[0] is not Loc.GOAL:
                    continue  # A never moves
                before = getattr(chk, "confirmed", 0)
                cheap = chk.cheap_verdict(inst, state)
                assert getattr(chk, "confirmed", 0) == before  # no simulation
                if cheap is not None:
                    given += 1
                    assert chk.check(inst, state).stable == cheap, (name, options, state)
    assert given >= 20, given


def _ledge_with_tower(d_x: float) -> Instance:
    """K on A overhanging it, D (a half cube) on K at ``d_x`` over the overhang (as :func:`knife`),
    and a tower of three cubes far away that no frame of D's placement needs."""
    far = [obj(f"t{k}", CUBE, (6, 0, 0.3 + 0.6 * k), (6, 0, 0.3 + 0.6 * k)) for k in range(3)]
    return Instance(f"ledge-{d_x}", (
        obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
        obj("K", CUBE, (0.25, 0, 0.9), (9, 0, 0.3)),
        obj("D", SLAB, (9, 3, 0.3), (d_x, 0, 1.5)),
        *far,
    ))


@pytest.mark.parametrize("d_x", [0.380, 0.388])
def test_planners_margin_checker_judges_a_frame_as_pybullet_by_hand(d_x):
    """The planners' margin checker (local) simulates only the frame of D's placement once the
    arrangement without D has passed; its verdict is pybullet's by hand on the whole table in
    both settings (6.7 mm stands in both, 4 mm falls at pybullet's own step), and the referee's
    margin checker (whole pile) says the same from the whole table."""
    from mortplan.model.instance import Loc
    from mortplan.physics import checker_for

    inst = _ledge_with_tower(d_x)
    before = (Loc.GOAL, Loc.START, Loc.BUFFER, Loc.GOAL, Loc.GOAL, Loc.GOAL)
    after = (Loc.GOAL, Loc.START, Loc.GOAL, Loc.GOAL, Loc.GOAL, Loc.GOAL)
    table = [o.placed(loc) for o, loc in zip(inst.objects, after)]
    with make_checker("static", tilt=DEFAULT_TILT, mu=STATIC_MU) as static:
        assert not static.check(inst, after).stable  # the pybullet half decides
    seen: list[tuple[int, int]] = []

    def spy(event):
        if event.kind == "simulated":
            seen.append((len(event.placed), len(event.fixed)))

    with observing(spy), checker_for(StabilitySetting("pybullet")) as local, make_checker("margin") as whole:
        assert local.check(inst, before).stable
        seen.clear()
        verdict = local.check(inst, after).stable
        framed, seen[:] = list(seen), []
        assert whole.check(inst, after).stable == verdict
        assert seen and all(n == len(table) for n, _ in seen)
    assert verdict == both_settings(table) == (d_x < 0.385)
    # the frame: D, K and A, nothing fixed (the tower is left out); one simulation per setting asked
    assert framed and all(f == (3, 0) for f in framed), framed
    assert len(framed) == (2 if verdict else 1)


def lever(with_q: bool = True) -> Instance:
    """The failure of ``upstream-rp40-10-disjoint`` after move 52, by hand. P stands on A
    overhanging its edge by 0.27; Q goes onto P at 0.32, so P + Q has its centre of mass 5 mm
    inside A's edge (0.8 % of the size: 2 mm after the LP's 3 mm contact shrink, less than the
    0.6 tan 0.54 degrees = 5.7 mm the margin asks). R bridges P's far corner (beyond A's edge)
    and a column S1, S2 0.03 away from P. With friction 0.5 the LP holds P back by the friction
    on its top face from R, which the column braces: a lever, because 0.5 times R's push
    (lever arm 0.6 above the edge) outweighs the push itself (arm 0.15-0.27 beyond it). A
    simulation never builds it: P tips away from R, and the contact opens."""
    q_goal = (0.32, -0.15, 1.5) if with_q else (-3, 0, 0.3)
    return Instance("lever", (
        obj("A", CUBE, (0, 0, 0.3), (0, 0, 0.3)),
        obj("P", CUBE, (0.27, 0, 0.9), (0.27, 0, 0.9)),
        obj("S1", CUBE, (0.9, 0.47, 0.3), (0.9, 0.47, 0.3)),
        obj("S2", CUBE, (0.9, 0.47, 0.9), (0.9, 0.47, 0.9)),
        obj("R", CUBE, (0.75, 0.47, 1.5), (0.75, 0.47, 1.5)),
        obj("Q", CUBE, (-3, 0, 0.3), q_goal),
    ))


def test_static_half_does_not_trust_a_friction_lever():
    inst = lever()
    check_arrangements(inst)
    goal = [o.at_goal for o in inst.objects]
    # by hand: it stands in our setting and falls at pybullet's own step
    assert bullet_stands(goal) and not bullet_stands(goal, **SOFT)
    # the LP with the simulator's friction proves it stable far beyond the margin, by the lever
    # alone: without R (and its column) P + Q is below the margin
    with make_checker("static", tilt=2.0) as full:
        assert full.check_placed(goal).stable
    with make_checker("static", tilt=DEFAULT_TILT) as full:
        assert not full.check_placed(goal[:2] + goal[-1:]).stable
    # with the static half's friction the lever is gone; plain gravity still stands (2 mm)
    with make_checker("static", tilt=DEFAULT_TILT, mu=STATIC_MU) as half:
        assert not half.check_placed(goal).stable
    with make_checker("static", tilt=0.0, mu=STATIC_MU) as half:
        assert half.check_placed(goal).stable
    # the old rule (friction 0.5) accepted it on the LP's word; the default test asks pybullet
    with make_checker("margin", mu=0.5) as old, make_checker("margin") as new:
        assert old.check_placed(goal).stable and old.confirmed == 0
        assert not new.check_placed(goal).stable and new.confirmed == 1


def test_planners_refuse_the_lever_goal_by_default():
    inst = lever()
    res = solve(inst, "sipp")
    assert res.status is Status.INFEASIBLE and not res.moves
    assert res.stats["reason"].startswith("the goal arrangement is unstable (margin)"), res.stats
    # plain gravity in our setting keeps the one-move plan, which the old default accepted
    flat = solve(inst, "sipp", stability="pybullet", tilt=0)
    assert flat.status is Status.OPTIMAL and flat.num_moves == 1
    with make_checker("margin", mu=0.5) as old:
        assert replay(inst, flat.moves, old).stable


def test_static_half_still_trusts_a_bridge_on_two_columns():
    """The lowered friction carries gravity tilted by the margin: a cube centred across two
    columns (not a tree: two supports) and a lone stack are accepted without a simulation."""
    bridge = [Placed(CUBE, Pose(0, 0, 0.3)), Placed(CUBE, Pose(0.62, 0, 0.3)), Placed(CUBE, Pose(0.31, 0.0, 0.9))]
    bridge += [Placed(CUBE, Pose(3, 0, 0.3)), Placed(CUBE, Pose(3.02, 0, 0.9)), Placed(CUBE, Pose(3.0, 0.01, 1.5))]
    with make_checker("margin") as chk:
        assert chk.check_placed(bridge).stable and chk.confirmed == 0
    assert both_settings(bridge)


def test_tilted_planners_checker_does_not_trust_the_lever():
    """``--tilt 2`` trusts a static "stable" whatever its margin; with the simulator's friction
    the LP holds the lever up at 2 degrees, which tilted pybullet drops: the planners' tilted
    checker asks the LP with the default test's friction, so pybullet decides."""
    import math

    goal = [o.at_goal for o in lever().objects]
    t = math.radians(2.0)
    ring = [(math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), -math.cos(t)) for a in (k * math.pi / 4 for k in range(8))]
    # by hand: plain gravity holds it in our setting, some direction tilted 2 degrees drops it
    assert bullet_stands(goal) and not all(bullet_stands(goal, gravity=g) for g in ring)
    with make_checker("combined", confirm_unstable=True, tilt=2.0, mu=0.5) as old:
        assert old.check_placed(goal).stable and old.confirmed == 0
    with checker_for(StabilitySetting("pybullet", 2.0)) as new:
        assert not new.check_placed(goal).stable and new.confirmed == 1
