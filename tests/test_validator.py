"""The plan validator against an independent referee, and hand-worked cases.

The referee is ``tests/bfs.py``: its successor function applies the rule book's move
rules itself, asking only the geometry primitives about pairs of poses, and never
touches mortplan's rules engine or dependency graphs. Expected verdicts on mutated
plans come from replaying them with that successor function.
"""

from __future__ import annotations

import random

import bfs
import make_problems
import pytest
from bfs import B, G, S, optimum, successors
from instances import small_random

from mortplan.graphs import dependencies
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.io import check_arrangements
from mortplan.model.plan import Move
from mortplan.rules import move_error, validate

CODE = {Loc.START: S, Loc.GOAL: G, Loc.BUFFER: B}
LOC = {v: k for k, v in CODE.items()}
SEEDS = range(120)
SOLVED = "solved"
UNSOLVED = "unsolved"


def referee(inst: Instance, moves: list[Move]) -> int | str:
    """Replay ``moves`` with the BFS's own rules: the 0-based index of the first illegal move,
    else ``SOLVED`` or ``UNSOLVED``.

    A move must name where the object is; like mortplan, an object that starts at its goal
    may still be said to move "from start" while it has not moved yet.
    """
    tables = bfs._tables(inst)
    state = bfs.initial(inst)
    for k, m in enumerate(moves):
        i = inst.index.get(m.object)
        if i is None:
            return k
        src, here = CODE[m.src], state[i]
        untouched_start = inst.objects[i].start.same_as(inst.objects[i].goal) and here == G and src == S
        if src != here and not untouched_start:
            return k
        nxt = {(j, b): t for j, a, b, t in successors(inst, state, tables)}
        if (i, CODE[m.dst]) not in nxt:
            return k
        state = nxt[(i, CODE[m.dst])]
    return SOLVED if all(x == G for x in state) else UNSOLVED


def verdict(inst: Instance, moves: list[Move]) -> int | str:
    v = validate(inst, moves)
    if v.ok:
        return SOLVED
    return UNSOLVED if v.failed_move is None else v.failed_move


def _states_along(inst: Instance, moves: list[Move]) -> list[tuple[int, ...]]:
    """The BFS state before each move of a legal plan (and after the last one)."""
    tables = bfs._tables(inst)
    out = [bfs.initial(inst)]
    for m in moves:
        i = inst.index[m.object]
        nxt = {(j, b): t for j, a, b, t in successors(inst, out[-1], tables)}
        out.append(nxt[(i, CODE[m.dst])])
    return out


def mutations(inst: Instance, moves: list[Move], rng: random.Random) -> list[tuple[str, list[Move]]]:
    """Broken variants of a legal plan, each labelled with how it was broken."""
    n = len(moves)
    ids = inst.ids
    out: list[tuple[str, list[Move]]] = []
    if n == 0:
        return out
    k = rng.randrange(n)
    out.append(("drop", moves[:k] + moves[k + 1 :]))
    out.append(("drop-last", moves[:-1]))
    if n >= 2:
        k = rng.randrange(n - 1)
        out.append(("swap-adjacent", moves[:k] + [moves[k + 1], moves[k]] + moves[k + 2 :]))
        a, b = sorted(rng.sample(range(n), 2))
        sw = list(moves)
        sw[a], sw[b] = sw[b], sw[a]
        out.append(("swap", sw))
    k = rng.randrange(n)
    m = moves[k]
    for dst in Loc:
        if dst is not m.dst:
            out.append((f"dst-{dst.value}", moves[:k] + [Move(m.object, m.src, dst)] + moves[k + 1 :]))
    other = rng.choice([x for x in ids if x != m.object] or [m.object])
    out.append(("object", moves[:k] + [Move(other, m.src, m.dst)] + moves[k + 1 :]))
    out.append(
        ("src", moves[:k] + [Move(m.object, rng.choice([x for x in Loc if x is not m.src]), m.dst)] + moves[k + 1 :])
    )
    out.append(("duplicate", moves[: k + 1] + [m] + moves[k + 1 :]))
    out.append(("unknown-object", moves[:k] + [Move("no-such-object", m.src, m.dst)] + moves[k + 1 :]))
    # insert a pick of an object that is covered at that moment (if one is)
    states = _states_along(inst, moves)
    over = bfs._tables(inst)[0]
    for k in rng.sample(range(n), n):
        st = states[k]
        covered = [i for i, li in enumerate(st) if li != B and any(st[j] == lj for j, lj in over[i][li])]
        if covered:
            i = rng.choice(covered)
            here = LOC[st[i]]
            bad = Move(ids[i], here, rng.choice([d for d in (Loc.BUFFER, Loc.GOAL) if d is not here]))
            out.append(("pick-covered", moves[:k] + [bad] + moves[k:]))
            break
    return out


@pytest.fixture(scope="module")
def solved() -> list[tuple[Instance, int, list[Move]]]:
    out = []
    for seed in SEEDS:
        inst = small_random(seed)
        res = optimum(inst)
        assert res is not None, inst.name  # without physics every well-formed instance has a plan
        out.append((inst, res[0], res[1]))
    return out


def test_bfs_plans_are_accepted(solved: list[tuple[Instance, int, list[Move]]]) -> None:
    assert len(solved) >= 100
    for inst, cost, moves in solved:
        v = validate(inst, moves)
        assert v.ok, f"{inst.name}: {v}"
        assert len(moves) == cost
        assert v.final_state == (Loc.GOAL,) * len(inst)


def test_mutated_plans_fail_at_the_right_move(solved: list[tuple[Instance, int, list[Move]]]) -> None:
    kinds: dict[str, int] = {}
    illegal = 0
    for seed, (inst, cost, moves) in zip(SEEDS, solved):
        rng = random.Random(seed)
        for kind, plan in mutations(inst, moves, rng):
            expected = referee(inst, plan)
            got = verdict(inst, plan)
            assert got == expected, (
                f"{inst.name} [{kind}] {[str(m) for m in plan]}: validator {got}, referee {expected}"
            )
            if expected == SOLVED:
                # a legal plan can never beat the proven optimum
                assert len(plan) >= cost, f"{inst.name} [{kind}]"
            if isinstance(expected, int):
                illegal += 1
                kinds[kind] = kinds.get(kind, 0) + 1
    # the mutations really exercise refusals of every kind
    for kind in (
        "drop",
        "swap",
        "swap-adjacent",
        "dst-start",
        "dst-goal",
        "dst-buffer",
        "object",
        "src",
        "duplicate",
        "unknown-object",
        "pick-covered",
    ):
        assert kinds.get(kind, 0) >= 10, (kind, kinds)
    assert illegal >= 1000


def test_pick_covered_fails_exactly_where_inserted(solved: list[tuple[Instance, int, list[Move]]]) -> None:
    count = 0
    for seed, (inst, _cost, moves) in zip(SEEDS, solved):
        for kind, plan in mutations(inst, moves, random.Random(seed)):
            if kind != "pick-covered":
                continue
            k = next(i for i, (a, b) in enumerate(zip(plan, moves + [None])) if a != b)
            v = validate(inst, plan)
            assert v.failed_move == k and "cannot be picked" in v.reason, (inst.name, v)
            count += 1
    assert count >= 50


def _reachable(inst: Instance, limit: int) -> list[tuple[int, ...]]:
    tables = bfs._tables(inst)
    seen = {bfs.initial(inst)}
    order = [bfs.initial(inst)]
    for s in order:
        if len(order) >= limit:
            break
        for _i, _a, _b, t in successors(inst, s, tables):
            if t not in seen:
                seen.add(t)
                order.append(t)
    return order[:limit]


def _agreement_cases() -> list[Instance]:
    # small random instances, and the bundled hand-built ones (polygon prisms, turned boxes, overhangs)
    return [small_random(seed) for seed in range(0, 120, 3)] + make_problems.hand_built()


@pytest.mark.parametrize("inst", _agreement_cases(), ids=lambda i: i.name)
def test_every_move_from_reachable_states_agrees(inst: Instance) -> None:
    """move_error is None exactly for the moves the BFS generates, from up to 400 reachable states."""
    deps = dependencies(inst)
    tables = bfs._tables(inst)
    for s in _reachable(inst, 400):
        legal = {(i, b) for i, _a, b, _t in successors(inst, s, tables)}
        state = tuple(LOC[x] for x in s)
        for i in range(len(inst)):
            for dst in Loc:
                ok = move_error(deps, state, i, state[i], dst) is None
                assert ok == ((i, CODE[dst]) in legal), (inst.name, s, inst.ids[i], dst)


# --- hand-built cases: the verdicts below are worked out by hand -----------------------------

CUBE = Shape.make_box(1, 1, 1)


def _inst(name: str, *objs: MortObject) -> Instance:
    inst = Instance(name, objs)
    check_arrangements(inst)
    return inst


def _obj(oid: str, start: tuple[float, ...], goal: tuple[float, ...], shape: Shape = CUBE) -> MortObject:
    return MortObject(oid, shape, Pose(*start), Pose(*goal))


def _plan(*text: str) -> list[Move]:
    """Moves written as 'a s>b' (object, from > to; s = start, g = goal, b = buffer)."""
    code = {"s": Loc.START, "g": Loc.GOAL, "b": Loc.BUFFER}
    out = []
    for t in text:
        oid, fr_to = t.split()
        fr, to = fr_to.split(">")
        out.append(Move(oid, code[fr], code[to]))
    return out


# a tower a (bottom), b, c (top) reversed onto itself; b keeps its pose (paper notes: 6 moves)
TOWER = _inst(
    "tower3-reversed",
    _obj("a", (0, 0, 0.5), (0, 0, 2.5)),
    _obj("b", (0, 0, 1.5), (0, 0, 1.5)),
    _obj("c", (0, 0, 2.5), (0, 0, 0.5)),
)
# a pillar q (stays) carries a plank p (stays) whose left end overhangs cube a with a gap of 1:
# p lies over a two layers up without resting on it. a must go to x = 5.
PILLAR = Shape.make_box(1, 1, 2)
PLANK = Shape.make_box(3, 1, 0.5)
OVERHANG = _inst(
    "overhang-two-up",
    _obj("q", (2, 0, 1), (2, 0, 1), PILLAR),
    _obj("p", (2, 0, 2.25), (2, 0, 2.25), PLANK),
    _obj("a", (0.5, 0, 0.5), (5, 0, 0.5)),
)
# the mirror image: a starts at x = 5 and its goal is under the overhang
UNDER = _inst(
    "under-overhang",
    _obj("q", (2, 0, 1), (2, 0, 1), PILLAR),
    _obj("p", (2, 0, 2.25), (2, 0, 2.25), PLANK),
    _obj("a", (5, 0, 0.5), (0.5, 0, 0.5)),
)
# the plank's goal lies over j's start (an overhang onto a spot that is empty in the goal)
COVERS = _inst(
    "covers-start",
    _obj("q", (2, 0, 1), (2, 0, 1), PILLAR),
    _obj("p", (10, 0, 0.25), (2, 0, 2.25), PLANK),
    _obj("j", (0.5, 0, 0.5), (5, 0, 0.5)),
)
# two cubes trade places side by side
SWAP = _inst("swap2", _obj("a", (0, 0, 0.5), (2, 0, 0.5)), _obj("b", (2, 0, 0.5), (0, 0, 0.5)))

HAND = [
    # (instance, plan, expected failed move (0-based) or SOLVED / UNSOLVED, reason fragment)
    (TOWER, _plan("c s>b", "b g>b", "a s>b", "c b>g", "b b>g", "a b>g"), SOLVED, None),
    # b keeps its pose, so it stands at its goal on top of a: a cannot be picked
    (TOWER, _plan("c s>b", "a s>b"), 1, "a: start -> buffer: it cannot be picked: 'b' lies over it"),
    # c's goal is a's start spot, a is still there
    (
        TOWER,
        _plan("c s>g"),
        0,
        "c: start -> goal: it cannot be placed at its goal: its goal collides with 'a' at its start",
    ),
    # b's goal rests on c's goal; c is in the buffer
    (
        TOWER,
        _plan("c s>b", "b g>b", "a s>b", "b b>g"),
        3,
        "b: buffer -> goal: it cannot be placed at its goal: 'c', which it rests on at its goal, is not at its goal",
    ),
    # a's goal is on b's goal, b in the buffer (c at its goal does not help)
    (
        TOWER,
        _plan("c s>b", "b g>b", "a s>b", "c b>g", "a b>g"),
        4,
        "a: buffer -> goal: it cannot be placed at its goal: 'b', which it rests on at its goal, is not at its goal",
    ),
    # b has not moved yet, so "from start" is read as from its (identical) goal pose ...
    (TOWER, _plan("c s>b", "b s>b", "a s>b", "c b>g", "b b>g", "a b>g"), SOLVED, None),
    # ... but not once it is in the buffer
    (TOWER, _plan("c s>b", "b g>b", "b s>g"), 2, "b: start -> goal: it is at its buffer, not at its start"),
    (TOWER, _plan("c s>b", "c b>s"), 1, "c: buffer -> start: moving back to the start pose is not a MORT move"),
    (TOWER, _plan("c s>b", "c b>b"), 1, "c: buffer -> buffer: it is already at its buffer"),
    (TOWER, _plan("c s>b", "b g>g"), 1, "b: goal -> goal: it is already at its goal"),
    (TOWER, _plan("c s>b", "z s>b"), 1, "unknown object 'z'"),
    (TOWER, _plan("c s>b", "b g>b", "a s>b", "c b>g", "b b>g"), UNSOLVED, "1 object(s) not at their goals: 'a'"),
    (TOWER, [], UNSOLVED, "2 object(s) not at their goals: 'a', 'c'"),
    # the plank two layers up blocks the pick of a, though it does not rest on it
    (OVERHANG, _plan("a s>g"), 0, "a: start -> goal: it cannot be picked: 'p' lies over it"),
    (OVERHANG, _plan("p g>b", "a s>g", "p b>g"), SOLVED, None),
    # the pillar q has nothing to do with a: removing it instead does not help
    (OVERHANG, _plan("p g>b", "q g>b", "a s>g", "q b>g", "p b>g"), SOLVED, None),
    (
        OVERHANG,
        _plan("p g>b", "q g>b", "a s>g", "p b>g"),
        3,
        "p: buffer -> goal: it cannot be placed at its goal: 'q', which it rests on at its goal, is not at its goal",
    ),
    # a cannot be slid under the overhang while the plank is there
    (UNDER, _plan("a s>g"), 0, "a: start -> goal: it cannot be placed at its goal: 'p' at its goal lies over its goal"),
    (UNDER, _plan("p g>b", "a s>g", "p b>g"), SOLVED, None),
    (UNDER, _plan("a s>b", "p g>b", "a b>g", "p b>g"), SOLVED, None),
    # placing the plank first is legal, but then j is buried under it
    (COVERS, _plan("p s>g", "j s>g"), 1, "j: start -> goal: it cannot be picked: 'p' lies over it"),
    (COVERS, _plan("j s>g", "p s>g"), SOLVED, None),
    (
        SWAP,
        _plan("a s>g"),
        0,
        "a: start -> goal: it cannot be placed at its goal: its goal collides with 'b' at its start",
    ),
    (SWAP, _plan("a s>b", "b s>g", "a b>g"), SOLVED, None),
    (
        SWAP,
        _plan("a s>b", "a b>g"),
        1,
        "a: buffer -> goal: it cannot be placed at its goal: its goal collides with 'b' at its start",
    ),
]


@pytest.mark.parametrize("inst,plan,expected,reason", HAND, ids=[f"{c[0].name}-{k}" for k, c in enumerate(HAND)])
def test_hand_cases(inst: Instance, plan: list[Move], expected: int | str, reason: str | None) -> None:
    v = validate(inst, plan)
    assert verdict(inst, plan) == expected
    assert v.reason == reason
    # the referee reads the rule book the same way
    assert referee(inst, plan) == expected


@pytest.mark.parametrize(
    "inst,cost",
    [(TOWER, 6), (OVERHANG, 3), (UNDER, 3), (COVERS, 2), (SWAP, 3)],
    ids=lambda x: x.name if isinstance(x, Instance) else str(x),
)
def test_hand_optima(inst: Instance, cost: int) -> None:
    """Worked out by hand: e.g. the tower needs c, b, a to the buffer and back (b cannot stay:
    a under it must leave); under the overhang a must wait in the buffer while p is lifted."""
    res = optimum(inst)
    assert res is not None and res[0] == cost


def test_failed_move_text_is_one_based() -> None:
    v = validate(TOWER, _plan("c s>b", "a s>b"))
    assert str(v) == "move 2 (1-based) is illegal: a: start -> buffer: it cannot be picked: 'b' lies over it"
