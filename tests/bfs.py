"""Ground truth for the tests: exhaustive breadth-first search over the 3^n location vectors.

Deliberately independent of mortplan's rules engine and dependency graphs: it asks
only the geometry primitives (rests on, lies over, collides) about pairs of poses
and applies the rule book's move rules itself. With a robot, "lies over" widens to
"meets the access region" (the tool model's prisms, :mod:`mortplan.model.tool`), asked
of the geometry here too.
"""

from __future__ import annotations

from collections import deque

from mortplan.model.geometry import collides, is_above, rests_on
from mortplan.model.instance import Instance, Loc
from mortplan.model.plan import Move
from mortplan.model.tool import Robot, access_model

S, G, B = 0, 1, 2
_LOC = {S: Loc.START, G: Loc.GOAL, B: Loc.BUFFER}


def _tables(inst: Instance, robot: Robot | None = None):
    objs = inst.objects
    n = len(objs)
    pose = [(o.at_start, o.at_goal) for o in objs]
    if robot is None:
        def in_way(a, b):
            return is_above(a, b)
    else:
        model = access_model(inst, robot)
        regions = {id(p): model.region(p) for pp in pose for p in pp}

        def in_way(a, b):  # a lies over b, or meets the room the arm needs over b
            return is_above(a, b) or any(collides(r, a) for r in regions[id(b)])
    # over[i][li] = list of (j, lj) such that j at lj lies over i at li
    over = [[[(j, lj) for j in range(n) if j != i for lj in (S, G) if in_way(pose[j][lj], pose[i][li])]
             for li in (S, G)] for i in range(n)]
    blocks_goal = [[(j, lj) for j in range(n) if j != i for lj in (S, G)
                    if collides(pose[j][lj], pose[i][G]) or in_way(pose[j][lj], pose[i][G])] for i in range(n)]
    supports = [[k for k in range(n) if k != i and rests_on(pose[i][G], pose[k][G])] for i in range(n)]
    return over, blocks_goal, supports


def successors(inst: Instance, state: tuple[int, ...], tables=None):
    over, blocks_goal, supports = tables or _tables(inst)
    for i, li in enumerate(state):
        if li != B and any(state[j] == lj for j, lj in over[i][li]):
            continue  # cannot be picked
        lifted = state[:i] + (B,) + state[i + 1:]
        if li != B:
            yield i, li, B, lifted
        if li != G:
            if any(lifted[j] == lj for j, lj in blocks_goal[i]):
                continue
            if all(lifted[k] == G for k in supports[i]):
                yield i, li, G, state[:i] + (G,) + state[i + 1:]


def initial(inst: Instance) -> tuple[int, ...]:
    return tuple(G if o.start.same_as(o.goal) else S for o in inst.objects)


def optimum(inst: Instance, robot: Robot | None = None) -> tuple[int, list[Move]] | None:
    """Fewest moves and one optimal plan, or None when no plan exists (with ``robot``: access too)."""
    tables = _tables(inst, robot)
    start = initial(inst)
    goal = tuple(G for _ in inst.objects)
    parent: dict[tuple[int, ...], tuple] = {start: ()}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if s == goal:
            moves: list[Move] = []
            while parent[s]:
                prev, i, a, b = parent[s]
                moves.append(Move(inst.objects[i].id, _LOC[a], _LOC[b]))
                s = prev
            return len(moves), moves[::-1]
        for i, a, b, t in successors(inst, s, tables):
            if t not in parent:
                parent[t] = (s, i, a, b)
                queue.append(t)
    return None


def stable_optimum(
    inst: Instance, is_stable, two_move: bool = True, max_buffers: int | None = None
) -> tuple[int, list[Move]] | None:
    """Fewest moves over plans whose every arrangement passes ``is_stable(locs)``.

    With ``two_move`` the plans are those of SIPP's proof: each object moves
    start -> goal, start -> buffer -> goal, or (starting at its goal) not at all or
    goal -> buffer -> goal. Without it, every plan of the rule book counts.
    ``is_stable`` gets a tuple of mortplan Locs, one per object. With ``max_buffers`` no
    arrangement may hold more objects in the buffer.
    """
    tables = _tables(inst)
    init = initial(inst)
    # a state is the location vector plus, with two_move, which objects are done moving
    start = (init, frozenset())
    goal_locs = tuple(G for _ in inst.objects)

    def locs(s):
        return tuple(_LOC[x] for x in s)

    if not is_stable(locs(init)):
        return None
    parent: dict = {start: None}
    queue = deque([start])
    while queue:
        st = queue.popleft()
        s, done = st
        if s == goal_locs:
            moves: list[Move] = []
            while parent[st] is not None:
                prev, i, a, b = parent[st]
                moves.append(Move(inst.objects[i].id, _LOC[a], _LOC[b]))
                st = prev
            return len(moves), moves[::-1]
        for i, a, b, t in successors(inst, s, tables):
            if two_move and (i in done or (a == G and b == B and init[i] != G) or (a == G and b == B and i in done)):
                continue
            nd = done | {i} if two_move and b == G else done
            nxt = (t, nd)
            if max_buffers is not None and t.count(B) > max_buffers:
                continue
            if nxt in parent or not is_stable(locs(t)):
                continue
            parent[nxt] = (st, i, a, b)
            queue.append(nxt)
    return None


def replay_ok(inst: Instance, moves, robot: Robot | None = None) -> bool:
    """Whether ``moves`` is a plan that solves ``inst`` under this module's own move rules."""
    tables = _tables(inst, robot)
    state = initial(inst)
    code = {Loc.START: S, Loc.GOAL: G, Loc.BUFFER: B}
    for m in moves:
        i = inst.index[m.object]
        step = [t for j, a, b, t in successors(inst, state, tables) if j == i and a == code[m.src] and b == code[m.dst]]
        if not step:
            return False
        state = step[0]
    return all(v == G for v in state)
