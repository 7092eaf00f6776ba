"""The checker interface: determinism, the cache, polygon prisms, replay, the CLI, the generator."""

from __future__ import annotations

import json
import math

import pybullet as pb
import pytest

from mortplan.cli import main
from mortplan.model.geometry import Placed, Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import save_instance
from mortplan.model.plan import Move
from mortplan.physics import CHECKERS, make_checker, replay, table_key
from mortplan.physics.contacts import InstanceContacts, contacts
from mortplan.physics.static import StaticChecker, equilibrium
from mortplan.scenarios import random_pile

CUBE = Shape.make_box(1, 1, 1)


def cube(x: float, y: float, z: float) -> Placed:
    return Placed(CUBE, Pose(x, y, z))


# a cube overhanging by 0.3 (center 0.2 inside the edge) and one overhanging by 0.7
LEDGE_OK = [cube(0, 0, 0.5), cube(0.3, 0, 1.5)]
LEDGE_BAD = [cube(0, 0, 0.5), cube(0.7, 0, 1.5)]


@pytest.mark.parametrize("mode", CHECKERS)
def test_verdicts_on_a_ledge(mode):
    with make_checker(mode) as chk:
        assert chk.check_placed(LEDGE_OK).stable
        bad = chk.check_placed(LEDGE_BAD, ids=["base", "top"])
        assert not bad.stable and "top" in bad.moved


def test_pybullet_is_deterministic_whatever_came_before():
    with make_checker("pybullet") as chk:
        first = chk.check_placed(LEDGE_BAD)
        chk.check_placed(LEDGE_OK + [cube(3, 3, 0.5)])
        again = chk.check_placed(LEDGE_BAD)
    with make_checker("pybullet") as fresh:
        other = fresh.check_placed(LEDGE_BAD)
    assert first == again == other
    assert first.max_drift > 0.05


def test_checker_owns_its_client_and_releases_it():
    chk = make_checker("pybullet")
    with chk:
        chk.check_placed(LEDGE_OK)
        cid = chk._client
        assert pb.isConnected(physicsClientId=cid)
    assert chk._client is None and not pb.isConnected(physicsClientId=cid)


def ledge_instance() -> Instance:
    """base stays; top goes from a safe start to an overhanging goal; extra starts at its goal."""
    return Instance(
        "ledge",
        (
            MortObject("base", CUBE, Pose(0, 0, 0.5), Pose(0, 0, 0.5)),
            MortObject("top", CUBE, Pose(0.3, 0, 1.5), Pose(0.7, 0, 1.5)),
            MortObject("extra", CUBE, Pose(5, 5, 0.5), Pose(5, 5, 0.5)),
        ),
    )


def test_cache_hits_and_keys():
    inst = ledge_instance()
    g, s, b = Loc.GOAL, Loc.START, Loc.BUFFER
    with make_checker("static") as chk:
        r1 = chk.check(inst, (g, s, g))
        assert (chk.checks, chk.cache_hits) == (1, 0)
        # the same table (base and extra start at their goals): a hit
        assert chk.check(inst, (s, s, s)) is r1
        assert (chk.checks, chk.cache_hits) == (1, 1)
        assert not chk.check(inst, (g, g, g)).stable
        assert chk.check(inst, (g, b, b)).stable
        assert (chk.checks, chk.cache_hits) == (3, 1)
        # an equal but distinct instance gets its own cache
        chk.check(ledge_instance(), (g, s, g))
        assert (chk.checks, chk.cache_hits) == (4, 1)
        assert chk.stats["checks"] == 4 and chk.stats["time_s"] > 0
    assert table_key(inst, [(0, s), (1, s)]) == table_key(inst, [(1, s), (0, g)])
    with pytest.raises(ValueError, match="twice"):
        table_key(inst, [(1, s), (1, g)])
    with pytest.raises(ValueError, match="3 objects"):
        make_checker("static").check(inst, (g, g))


def test_instance_contact_table_matches_fresh_contacts():
    inst = random_pile(12, "in-place", 3)
    table = InstanceContacts(inst)
    items = tuple((i, Loc.START) for i in range(0, 12, 2)) + tuple((i, Loc.GOAL) for i in range(1, 12, 2))
    placed = [inst.objects[i].placed(loc) for i, loc in items]
    key = lambda c: (c.a, c.b, c.side, tuple(sorted(c.points)))
    assert sorted(map(key, table.select(items))) == sorted(map(key, contacts(placed)))


def test_unknown_checker():
    with pytest.raises(ValueError, match="unknown stability checker 'ode'"):
        make_checker("ode")


# --- polygon prisms: the weight acts at the footprint's centroid, not at the pose --------

TRIANGLE = Shape.make_prism(((0.0, 0.0), (1.2, 0.0), (0.0, 1.2)), 0.5)  # centroid at (0.4, 0.4)


def prism_falls(x: float) -> bool:
    """The triangle (pose = its right-angle corner) on a cube whose edge is at x = 0.5, simulated directly."""
    cid = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=cid)
        pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        base = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.5, 0.5, 0.5], physicsClientId=cid)
        pb.createMultiBody(1.0, base, basePosition=[0, 0, 0.5], physicsClientId=cid)
        verts = [[px, py, pz] for pz in (-0.25, 0.25) for px, py in TRIANGLE.footprint]
        tri = pb.createCollisionShape(pb.GEOM_MESH, vertices=verts, physicsClientId=cid)
        body = pb.createMultiBody(
            TRIANGLE.volume,
            tri,
            basePosition=[x, -0.2, 1.25],
            baseInertialFramePosition=[0.4, 0.4, 0],
            physicsClientId=cid,
        )
        start = pb.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
        for _ in range(480):
            pb.stepSimulation(physicsClientId=cid)
        end = pb.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
        return math.dist(start, end) > 0.05 * 0.5
    finally:
        pb.disconnect(physicsClientId=cid)


@pytest.mark.parametrize(
    "x, stable",
    [
        (-0.2, True),  # centroid at 0.2, inside
        (0.25, False),  # pose (corner) over the cube, centroid at 0.65 beyond the edge: falls
    ],
)
def test_prism_weight_at_centroid(x, stable):
    arr = [cube(0, 0, 0.5), Placed(TRIANGLE, Pose(x, -0.2, 1.25))]
    assert prism_falls(x) is (not stable)
    for mode in ("static", "pybullet"):
        with make_checker(mode) as chk:
            assert chk.check_placed(arr).stable is stable, mode


def test_rotated_prism_on_rotated_box():
    hexagon = Shape.make_prism(tuple((math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)) for k in range(6)), 0.4)
    plank = Shape.make_box(2.0, 0.6, 0.3)
    on = [Placed(plank, Pose(0, 0, 0.15, math.pi / 6)), Placed(hexagon, Pose(0.2, 0.1, 0.5, 0.3))]
    # along the plank's axis, 1.5 from its center: it overlaps the plank's end (at 1.0) but its center does not
    off = [on[0], Placed(hexagon, Pose(1.5 * math.cos(math.pi / 6), 1.5 * math.sin(math.pi / 6), 0.5, 0.3))]
    assert any(c.b == 0 for c in contacts(off))
    for mode in ("static", "pybullet"):
        with make_checker(mode) as chk:
            assert chk.check_placed(on).stable
            assert not chk.check_placed(off).stable


# --- replay and the CLI -------------------------------------------------------------------


def test_replay_of_an_unstable_start():
    inst = Instance(
        "falling",
        (
            MortObject("base", CUBE, Pose(0, 0, 0.5), Pose(3, 0, 0.5)),
            MortObject("top", CUBE, Pose(0.7, 0, 1.5), Pose(6, 0, 0.5)),
        ),
    )
    with make_checker("static") as chk:
        rep = replay(inst, [Move("top", Loc.START, Loc.GOAL), Move("base", Loc.START, Loc.GOAL)], chk)
    assert rep.first_unstable == -1 and len(rep.reports) == 1 and not rep.stable


def write_plan(path, inst: Instance, moves) -> None:
    path.write_text(
        json.dumps(
            {
                "format": "mort-plan/1",
                "instance": inst.name,
                "planner": "hand",
                "status": "feasible",
                "moves": [m.to_json() for m in moves],
            }
        )
    )


@pytest.mark.parametrize("checker", ["static", "pybullet"])
def test_cli_validate_physics(tmp_path, capsys, checker):
    inst = ledge_instance()
    save_instance(inst, tmp_path / "i.json")
    # top to a buffer and back to its overhanging goal: legal, but the goal pile topples
    write_plan(tmp_path / "p.json", inst, [Move("top", Loc.START, Loc.BUFFER), Move("top", Loc.BUFFER, Loc.GOAL)])
    args = [str(tmp_path / "i.json"), str(tmp_path / "p.json")]
    assert main(["validate", *args]) == 0
    capsys.readouterr()
    assert main(["validate", *args, "--physics", "--checker", checker]) == 1
    out = capsys.readouterr().out
    assert "after move 2 (1-based; top: buffer -> goal) the pile is unstable" in out and "'top'" in out


def test_cli_validate_physics_stable(tmp_path, capsys):
    inst = Instance(
        "shift",
        (
            MortObject("a", CUBE, Pose(0, 0, 0.5), Pose(0.3, 0, 1.5)),
            MortObject("b", CUBE, Pose(0, 3, 0.5), Pose(0, 0, 0.5)),
        ),
    )
    save_instance(inst, tmp_path / "i.json")
    write_plan(
        tmp_path / "p.json",
        inst,
        [Move("a", Loc.START, Loc.BUFFER), Move("b", Loc.START, Loc.GOAL), Move("a", Loc.BUFFER, Loc.GOAL)],
    )
    assert (
        main(["validate", str(tmp_path / "i.json"), str(tmp_path / "p.json"), "--physics", "--checker", "static"]) == 0
    )
    assert "every arrangement is stable (static, 4 arrangements)" in capsys.readouterr().out


# --- the random-pile generator uses the static checker ---------------------------------


def test_random_pile_stable_and_deterministic():
    a = random_pile(25, "in-place", 7)
    assert a == random_pile(25, "in-place", 7)
    starts = [o.at_start for o in a.objects]  # objects are numbered in the start pile's drop order
    for k in range(1, len(starts) + 1):  # every prefix of the drop order stands, not only the whole pile
        assert equilibrium(starts[:k]).stable
    with StaticChecker() as chk:
        assert chk.check(a, tuple(Loc.GOAL for _ in a.objects)).stable


def test_random_pile_agrees_with_pybullet():
    inst = random_pile(15, "in-place", 2)
    with make_checker("pybullet") as chk:
        assert chk.check(inst, tuple(Loc.START for _ in inst.objects)).stable
        assert chk.check(inst, tuple(Loc.GOAL for _ in inst.objects)).stable


def test_static_friction_coefficient_is_the_lps():
    """``mu`` is the friction the LP may use: a cube bridging two cubes (not a tree, so the LP
    decides) under gravity tilted 10 degrees needs tan 10.8 = 0.19 of it along the tilt; 0.5
    carries that, 0.1 does not. Under plain gravity no friction is needed there."""
    cube = Shape.make_box(0.6, 0.6, 0.6)
    bridge = [Placed(cube, Pose(0, 0, 0.3)), Placed(cube, Pose(0.62, 0, 0.3)), Placed(cube, Pose(0.31, 0, 0.9))]
    assert StaticChecker(tilt=10.0).check_placed(bridge).stable
    assert not StaticChecker(tilt=10.0, mu=0.1).check_placed(bridge).stable
    assert StaticChecker(mu=0.01).check_placed(bridge).stable
    for bad in (0.0, -0.2, 1.5):
        with pytest.raises(ValueError, match="friction"):
            StaticChecker(mu=bad)
