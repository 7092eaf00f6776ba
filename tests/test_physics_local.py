"""Local pybullet (physics/local.py): the frame of a move gives the whole pile's verdict.

Every verdict here is compared with pure whole-pile pybullet (``BulletChecker``), the referee;
the hand-built piles are ones where a move's disturbance reaches beyond the moved object.
"""

from __future__ import annotations

import json
import random

import pytest
from bench_scripts import run_benchmark

from mortplan.cli import main
from mortplan.graphs import dependencies
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import save_instance
from mortplan.model.plan import Move
from mortplan.model.settings import StabilitySetting
from mortplan.physics import checker_for, make_checker, observing
from mortplan.physics.bullet import BulletChecker
from mortplan.physics.local import ContactGraph, LocalBulletChecker, frame, parts
from mortplan.rules import apply_move, move_error
from mortplan.scenarios import random_pile

CUBE = Shape.make_box(1, 1, 1)
S, G, B = Loc.START, Loc.GOAL, Loc.BUFFER


def _instance(name: str, starts: list[tuple[str, Shape, Pose]]) -> Instance:
    """The objects at ``starts``; goals in a row on the table far away (never in a frame)."""
    far = [Pose(20.0 + 4 * k, 20.0, sh.height / 2) for k, (_, sh, _) in enumerate(starts)]
    return Instance(name, tuple(MortObject(i, sh, p, g) for (i, sh, p), g in zip(starts, far)))


def _tower(x: float) -> list[tuple[str, Shape, Pose]]:
    """Three cubes far from everything else: no frame of the lever or the bridge may need them."""
    return [(f"t{k}", CUBE, Pose(x, 0.0, 0.5 + k)) for k in range(3)]


# a lever two contacts from the move: plank v on cube w with its centre of mass 0.5 past w's
# edge, held down by thin plate c on its back end and cube u on c; without u it tips
LEVER = _instance(
    "lever",
    [
        ("w", CUBE, Pose(0.0, 0.0, 0.5)),
        ("v", Shape.make_box(3, 1, 0.25), Pose(1.0, 0.0, 1.125)),
        ("c", Shape.make_box(1, 1, 0.25), Pose(0.0, 0.0, 1.375)),
        ("u", CUBE, Pose(0.0, 0.0, 2.0)),
        *_tower(8.0),
    ],
)
# a bridge on two cubes with a load over its far support; without that support it tips about
# the near one's edge (its centre of mass at x = 1.2, the near support ends at 0.5)
BRIDGE = _instance(
    "bridge",
    [
        ("s1", CUBE, Pose(0.0, 0.0, 0.5)),
        ("s2", CUBE, Pose(2.0, 0.0, 0.5)),
        ("b", Shape.make_box(3.4, 1, 0.25), Pose(1.2, 0.0, 1.125)),
        ("load", CUBE, Pose(2.4, 0.0, 1.75)),
        *_tower(8.0),
    ],
)


def _state(inst: Instance, off: tuple[str, ...] = ()) -> tuple[Loc, ...]:
    return tuple(B if o.id in off else S for o in inst.objects)


@pytest.mark.parametrize(
    ("inst", "removed", "stands"),
    [(LEVER, "u", False), (LEVER, "t2", True), (BRIDGE, "s2", False), (BRIDGE, "t2", True)],
)
def test_far_reaching_disturbance_matches_the_whole_pile(inst, removed, stands):
    whole = BulletChecker()
    with LocalBulletChecker() as local:
        assert local.check(inst, _state(inst)).stable  # no known neighbour: the whole pile
        assert (local.whole, local.local) == (1, 0)
        after = _state(inst, (removed,))
        rep = local.check(inst, after)
        assert local.local == 1  # judged on the frame of the removal
        ref = whole.check(inst, after)
    whole.close()
    assert ref.stable is stands  # the referee sees what the construction says
    assert rep.stable is ref.stable
    if not stands:  # the tower far away is not simulated; the lever's plank, two contacts away, is
        assert local.dynamic == 3 and ({"v"} if inst is LEVER else {"b"}) & set(rep.moved)


def test_frame_goes_down_the_load_path_then_up_to_the_loads():
    g = ContactGraph(LEVER)
    idx = {o.id: k for k, o in enumerate(LEVER.objects)}
    table = frozenset((idx[i], S) for i in ("w", "v", "c", "t0", "t1", "t2"))
    fr = frame(g, table, (), ((idx["u"], S),))
    assert fr.dynamic == {(idx[i], S) for i in ("w", "v", "c")}
    assert fr.fixed == frozenset()  # the tower is far away: left out
    # placing u back: it, its load path down, and what rests on those (nothing else)
    fr = frame(g, table | {(idx["u"], S)}, ((idx["u"], S),), ())
    assert fr.dynamic == {(idx[i], S) for i in ("w", "v", "c", "u")}
    # a cube added on the tower: the tower is dynamic, the lever is not there at all
    fr = frame(g, table, ((idx["t2"], S),), ())
    assert fr.dynamic == {(idx[i], S) for i in ("t0", "t1", "t2")}


def _stable_walk(inst: Instance, steps: int, rng: random.Random, local: LocalBulletChecker, whole: BulletChecker):
    """Random legal moves from the start, each judged by both checkers; a move into an arrangement
    the referee calls unstable is not taken (as a planner's search). Returns (agree, total)."""
    deps = dependencies(inst)
    state = deps.initial_locs()
    agree = total = 0
    assert local.check(inst, state).stable is whole.check(inst, state).stable
    for _ in range(steps):
        legal = [
            (i, dst)
            for i in range(len(inst))
            for dst in (G, B)
            if dst is not state[i] and move_error(deps, state, i, state[i], dst) is None
        ]
        if not legal:
            break
        i, dst = rng.choice(legal)
        nxt = apply_move(state, i, dst)
        ref = whole.check(inst, nxt).stable
        total += 1
        agree += local.check(inst, nxt).stable is ref
        if ref:
            state = nxt
    return agree, total


def _agreement(seeds: range, n: int, steps: int) -> None:
    agree = total = 0
    with LocalBulletChecker() as local, BulletChecker() as whole:
        for seed in seeds:
            a, t = _stable_walk(random_pile(n, "in-place", seed), steps, random.Random(seed), local, whole)
            agree, total = agree + a, total + t
        assert local.local > 0.8 * total  # nearly every check was a frame, not the whole pile
    assert agree == total, f"{total - agree} of {total} local verdicts differ from the whole pile"


def test_local_agrees_with_whole_pile_on_small_random_walks():
    _agreement(range(700, 702), 8, 10)


@pytest.mark.slow
def test_local_agrees_with_whole_pile_on_many_random_walks():
    _agreement(range(710, 740), 12, 25)


def test_local_is_deterministic():
    def run():
        with LocalBulletChecker() as chk:
            return [chk.check(LEVER, _state(LEVER, off)) for off in ((), ("t2",), ("t2", "u"), ("t2", "u", "c"))]

    first, again = run(), run()
    assert first == again and not first[2].stable


def test_planners_get_the_local_checker_and_validate_the_whole_pile(tmp_path, capsys):
    with checker_for(StabilitySetting("pybullet", 0.0)) as chk:
        assert isinstance(chk.bullet, LocalBulletChecker)
    with make_checker("combined") as chk:
        assert type(chk.bullet) is BulletChecker
    seen: list[tuple[type, int, int]] = []

    def spy(event):
        if event.kind == "simulated":
            seen.append((type(event.checker), len(event.placed), len(event.fixed)))

    # a stack of two, and two cubes side by side (a side contact: the combined checker asks pybullet)
    starts = [("a", CUBE, Pose(0.0, 0.0, 0.5)), ("b", CUBE, Pose(0.2, 0.0, 1.5))]
    inst = _instance("pair", starts + [("p", CUBE, Pose(4.0, 0.0, 0.5)), ("q", CUBE, Pose(5.0, 0.0, 0.5))])
    save_instance(inst, tmp_path / "i.json")
    moves = [Move(i, S, G) for i in ("b", "a", "p", "q")]
    plan = {"format": "mort-plan/1", "instance": "pair", "planner": "hand", "status": "feasible"}
    (tmp_path / "p.json").write_text(json.dumps({**plan, "moves": [m.to_json() for m in moves]}))
    for checker in ("pybullet", "combined"):
        seen.clear()
        args = ["validate", str(tmp_path / "i.json"), str(tmp_path / "p.json"), "--physics", "--checker", checker]
        with observing(spy):
            assert main(args) == 0, capsys.readouterr()
        # every arrangement pybullet judges is the whole table (4 objects, none fixed): all 5 of
        # them for pybullet, those with the side contact (the first 3) for combined
        assert len(seen) == (5 if checker == "pybullet" else 3), seen
        assert all(t is BulletChecker and n == 4 and f == 0 for t, n, f in seen), seen


def test_local_crossval_benchmark_writes_its_numbers(tmp_path):
    save_instance(random_pile(7, "in-place", 3), tmp_path / "upstream-rp40-1-inplace.json")
    out = tmp_path / "r.json"
    args = [str(tmp_path), "--piles", "1", "--layouts", "inplace", "--walks", "0", "--tilts", "0", "-o", str(out)]
    run_benchmark("local_crossval", *args, "--settings", "pybullet-default")
    res = json.loads(out.read_text())
    s = res["summary"]["pybullet-default tilt 0"]
    assert s["samples"] == len(res["rows"]) > 0 and s["agree"] == s["samples"]
    assert all(r["whole_s"] > 0 and r["local_s"] >= 0 for r in res["rows"])


def test_combined_checker_confirms_on_frames_of_what_it_found_stable():
    with make_checker("combined", confirm_unstable=True, local=True) as chk:
        assert chk.check(LEVER, _state(LEVER)).stable  # the LP's or pybullet's word: now known
        rep = chk.check(LEVER, _state(LEVER, ("u",)))  # the LP refuses; pybullet confirms on a frame
    assert not rep.stable and chk.bullet.local == 1 and chk.stats["pybullet_local"] == 1


# a cube K on cube A, its centre of mass 0.1 past A's edge: alone it tips; a column B 1 cm
# beyond K's far face catches it (B comes within the gap of K: fixed in K's frame); E far away
COLUMN = Shape.make_box(1, 1, 2)
CATCH = _instance(
    "catch",
    [
        ("A", CUBE, Pose(0.0, 0.0, 0.5)),
        ("K", CUBE, Pose(0.6, 0.0, 1.5)),
        ("B", COLUMN, Pose(1.61, 0.0, 1.0)),
        ("E", CUBE, Pose(-6.0, 0.0, 0.5)),
    ],
)


def test_part_verdicts_are_reused_only_for_the_same_bodies():
    """Placing K gives the frame {A, K} with B fixed whenever B stands: met a second time in
    another arrangement, that part's verdict is reused; without B the dynamic bodies are the
    same but nothing catches K, and a verdict kept under the dynamic bodies alone would say
    it stands. Every verdict is the whole table's in pybullet driven by hand."""
    from test_physics_tilt import bullet_stands

    def table(state):
        return [o.placed(loc) for o, loc in zip(CATCH.objects, state) if loc is not B]

    questions = [  # (state, what happens): the first three make the neighbours of the others known
        ((S, B, S, S), "whole"), ((S, B, S, B), "nothing dynamic"), ((S, B, B, S), "nothing dynamic"),
        ((S, S, S, S), "simulated"), ((S, S, S, B), "reused"), ((S, S, B, S), "simulated"),
    ]
    with LocalBulletChecker() as chk:
        for state, what in questions:
            before = (chk.whole, chk.simulated_parts, chk.part_hits)
            verdict = chk.check(CATCH, state).stable
            assert verdict == bullet_stands(table(state)), state
            counts = (chk.whole - before[0], chk.simulated_parts - before[1], chk.part_hits - before[2])
            expected = {"whole": (1, 0, 0), "nothing dynamic": (0, 0, 0), "simulated": (0, 1, 0), "reused": (0, 0, 1)}
            assert counts == expected[what], (state, what, counts)
    assert bullet_stands(table((S, S, S, B))) and not bullet_stands(table((S, S, B, S)))  # B catches K
    fr = frame(ContactGraph(CATCH), frozenset({(0, S), (1, S), (2, S)}), [(1, S)], [])
    assert (fr.dynamic, fr.fixed) == (frozenset({(0, S), (1, S)}), frozenset({(2, S)}))


def test_a_frame_splits_into_parts_that_cannot_meet():
    """Taking away a plank that bridges two far apart columns leaves both columns dynamic: two
    parts, each simulated alone; the verdict is the whole pile's (pybullet by hand)."""
    from test_physics_tilt import bullet_stands

    plank = Shape.make_box(5, 1, 0.25)
    inst = _instance(
        "two-columns",
        [("p", CUBE, Pose(-2.0, 0.0, 0.5)), ("q", CUBE, Pose(2.0, 0.0, 0.5)), ("b", plank, Pose(0.0, 0.0, 1.125))],
    )
    fr = frame(ContactGraph(inst), frozenset({(0, S), (1, S)}), [], [(2, S)])
    assert [sorted(p.dynamic) for p in parts(ContactGraph(inst), fr)] == [[(0, S)], [(1, S)]]
    with LocalBulletChecker() as chk:
        assert chk.check(inst, (S, S, S)).stable
        assert chk.check(inst, (S, S, B)).stable == bullet_stands([o.at_start for o in inst.objects[:2]])
    assert (chk.local, chk.simulated_parts) == (1, 2)


def test_planner_questions_records_what_the_default_test_simulates(tmp_path):
    """A real solve, recorded by the benchmark script through the checkers' observer hook: every
    recorded arrangement is one the static margin does not certify, its parent one move away;
    ``judge`` compares both modes on them."""
    from test_physics_margin import knife

    from mortplan.physics.tilt import DEFAULT_TILT

    inst = knife(0.380)
    save_instance(inst, tmp_path / "upstream-rp40-1-inplace.json")
    save_instance(inst, tmp_path / f"{inst.name}.json")
    questions, judged = tmp_path / "q.json", tmp_path / "r.json"
    run_benchmark("planner_questions", "record", str(tmp_path), "--piles", "1-inplace", "-o", str(questions))
    asked = json.loads(questions.read_text())["questions"]
    assert asked and any(q["parent"] for q in asked)

    def state(table):
        on = {i: Loc(loc) for i, loc in table}
        return tuple(on.get(i, Loc.BUFFER) for i in range(len(inst)))

    with make_checker("static", tilt=DEFAULT_TILT) as static:
        for q in asked:
            assert not static.check(inst, state(q["table"])).stable
            if q["parent"]:
                assert len({tuple(x) for x in q["table"]} ^ {tuple(x) for x in q["parent"]}) in (1, 2)
    run_benchmark("planner_questions", "judge", str(questions), "--folder", str(tmp_path), "--sample", "0", "-o", str(judged))
    rows = json.loads(judged.read_text())["rows"]
    assert rows and all(r["whole"] == r["local"] for r in rows)


def test_bodies_within_the_gap_stay_in_one_part():
    """A plate R on K and on the column B; taking R away makes K and B dynamic. They do not
    touch, but B catches K when it tips: split by contacts alone, K's part would fall (as K on
    A alone does); within the gap they are one part and stand, as the whole pile (pybullet by
    hand)."""
    from test_physics_tilt import bullet_stands

    plate = Shape.make_box(2.2, 1, 0.25)
    starts = [(o.id, o.shape, o.start) for o in CATCH.objects[:3]] + [("R", plate, Pose(1.1, 0.0, 2.125))]
    inst = _instance("catch-plate", starts)
    graph = ContactGraph(inst)
    assert not graph.touching((1, S)) & {(2, S)}  # K and B do not touch
    fr = frame(graph, frozenset({(0, S), (1, S), (2, S)}), [], [(3, S)])
    assert [sorted(p.dynamic) for p in parts(graph, fr)] == [[(0, S), (1, S), (2, S)]]
    with LocalBulletChecker() as chk:
        assert chk.check(inst, (S, S, S, S)).stable
        verdict = chk.check(inst, (S, S, S, B)).stable
    assert chk.local == 1 and verdict == bullet_stands([o.at_start for o in inst.objects[:3]]) is True
    assert not bullet_stands([o.at_start for o in inst.objects[:2]])  # what K's part alone would say
