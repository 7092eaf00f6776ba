"""The dependency layer: every relation a planner needs, as networkx graphs, computed once.

Nodes are object indices (positions in ``instance.objects``); each node carries its
``id`` as an attribute. Edges point from the object that depends to the object it
depends on:

* ``start_above``  u -> v: at start, u lies over v (u must be picked before v);
* ``start_support`` u -> v: at start, u rests on v (a subgraph of ``start_above``);
* ``goal_above``   u -> v: at goal, u lies over v (v must be placed before u);
* ``goal_support`` u -> v: at goal, u rests on v;
* ``goal_blocked_by`` i -> l: l's *start* pose is in the way of i's *goal* pose, with
  attribute ``kind``: ``"collision"`` (volumes overlap), ``"covered"`` (l's start lies
  over i's goal, so i cannot be put under it) or ``"covers"`` (i's goal lies over l's
  start, so placing i first would bury l). ``l == i`` is included when i's own start
  is in the way of its goal (it matters only for what lies under i's goal).

With a robot (:class:`~mortplan.model.tool.Robot`), the *access* dependency joins these:
Y blocks access to X at a pose when Y's volume meets X's access region there (the room the
arm sweeps coming straight down onto X's top, :mod:`mortplan.model.tool`). Access acts like
"above", for picking X and for placing X, so it enters the same graphs as "above" does:
Y's start in the way of X's start is a ``start_above`` edge Y -> X (Y is picked first), Y's
goal in the way of X's goal a ``goal_above`` edge Y -> X (X is placed first), Y's start in the
way of X's goal a ``goal_blocked_by`` edge X -> Y of kind ``"covered"``, and Y's goal in the
way of X's start an edge Y -> X of kind ``"covers"``. Those edges carry ``access=True``;
:attr:`Dependencies.access` lists them for the validator's reasons. Without a robot, the
graphs are the paper's rule book.

Planners, the PDDL exporter and the validator read these; none of them asks
:mod:`mortplan.model.geometry` about pairs of objects again.

Two cubes that swap places in one tower: ``a`` on ``b`` at the start, ``b`` on ``a`` at the goal.
``a`` must be picked first, and its goal is where ``b`` starts, so ``a`` waits in the buffer;
``b`` rests on ``a`` at the goal, so it cannot go home first either: both visit the buffer.

>>> from mortplan.model.geometry import Pose, Shape
>>> from mortplan.model.instance import MortObject
>>> cube = Shape.make_box(1, 1, 1)
>>> low, high = Pose(0, 0, 0.5), Pose(0, 0, 1.5)
>>> deps = dependencies(Instance("swap", (MortObject("a", cube, high, low), MortObject("b", cube, low, high))))
>>> list(deps.start_above.edges), list(deps.goal_above.edges)
([(0, 1)], [(1, 0)])

Each goal meets a start: ``a``'s goal is ``b``'s start and ``b``'s goal ``a``'s start
(collisions), ``a``'s own start lies over its goal and ``b``'s goal over its own start:

>>> sorted(deps.goal_blocked_by.edges(data="kind"))
[(0, 0, 'covered'), (0, 1, 'collision'), (1, 0, 'collision'), (1, 1, 'covers')]
>>> sorted(deps.buffer_forced)
[1]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import networkx as nx

from .model.geometry import Placed, candidate_pairs, collides, is_above, rests_on
from .model.instance import Instance, Loc
from .model.tool import Robot, access_model

#: (blocker's place, blocker, blocked object's place, blocked object)
AccessPair = tuple[Loc, int, Loc, int]


def _above_graph(n: int, ids: tuple[str, ...], placed: list[Placed]) -> tuple[nx.DiGraph, nx.DiGraph]:
    above = nx.DiGraph()
    support = nx.DiGraph()
    for g in (above, support):
        g.add_nodes_from((k, {"id": ids[k]}) for k in range(n))
    for i, j in candidate_pairs(placed, placed):
        if i != j and is_above(placed[i], placed[j]):
            above.add_edge(i, j)
            if rests_on(placed[i], placed[j]):
                support.add_edge(i, j)
    return above, support


@dataclass(frozen=True)
class Dependencies:
    """All dependency relations of one instance. Build with :func:`dependencies`."""

    instance: Instance
    start_above: nx.DiGraph
    start_support: nx.DiGraph
    goal_above: nx.DiGraph
    goal_support: nx.DiGraph
    goal_blocked_by: nx.DiGraph
    robot: Robot | None = None
    #: every access pair (blocker at its place meets the blocked object's access region at its place)
    access: frozenset[AccessPair] = frozenset()

    @property
    def n(self) -> int:
        return len(self.instance)

    @cached_property
    def goal_below(self) -> tuple[frozenset[int], ...]:
        """For each i, every object below i's goal, transitively (support and overhang)."""
        return tuple(frozenset(nx.descendants(self.goal_above, i)) for i in range(self.n))

    @cached_property
    def start_below(self) -> tuple[frozenset[int], ...]:
        """For each i, every object below i's start, transitively."""
        return tuple(frozenset(nx.descendants(self.start_above, i)) for i in range(self.n))

    @cached_property
    def blockers(self) -> tuple[frozenset[int], ...]:
        """For each i, the objects whose start pose blocks i's goal (any kind; may include i)."""
        return tuple(frozenset(self.goal_blocked_by.successors(i)) for i in range(self.n))

    @cached_property
    def settled(self) -> frozenset[int]:
        """Objects that never have to move: start == goal, and the same settled objects under them.

        Such an object never stands in anyone's way (see docs/algorithms.md), so every
        optimal plan may leave it alone; planners drop it from their models.
        """
        objs = self.instance.objects
        out = set()
        for i, o in enumerate(objs):
            if not o.same_pose:
                continue
            below = self.start_below[i]
            if below == self.goal_below[i] and all(objs[k].same_pose for k in below):
                out.add(i)
        return frozenset(out)

    @cached_property
    def movable(self) -> tuple[int, ...]:
        """Objects that must move at least once, in index order."""
        return tuple(i for i in range(self.n) if i not in self.settled)

    @cached_property
    def start_top_down(self) -> tuple[int, ...]:
        """Every object, each before everything it lies over at start (ties by index)."""
        return tuple(nx.lexicographical_topological_sort(self.start_above))

    @cached_property
    def goal_bottom_up(self) -> tuple[int, ...]:
        """Every object, each after everything below its goal (ties by index, reversed)."""
        return tuple(reversed(list(nx.lexicographical_topological_sort(self.goal_above))))

    @cached_property
    def direct_prereqs(self) -> tuple[frozenset[int], ...]:
        """For each movable i, the movable objects that must have left their start before i can go
        straight from its start to its goal.

        These are everything below i's goal (transitively) and every start object that blocks the
        goal of i or of anything below it. Empty for settled objects. This is the relation the exact
        model of docs/algorithms.md is built on; greedy and plan extraction use it too.
        """
        settled = self.settled
        out = []
        for i in range(self.n):
            if i in settled:
                out.append(frozenset())
                continue
            below = self.goal_below[i] - settled  # a settled object is at its goal already
            need = set(below)
            cone = below | {i}
            for k in cone:
                need |= self.blockers[k]
            need.discard(i)
            out.append(frozenset(need - settled))
        return tuple(out)

    @cached_property
    def buffer_forced(self) -> frozenset[int]:
        """Movable objects that can never go straight to their goal and must visit the buffer.

        i is forced when its own start blocks the goal of something below i's goal (that thing
        must be placed before i, yet cannot be while i stands at its start), or when i starts at
        its goal but must still move (a move onto the same pose changes nothing).
        """
        out = set()
        for i in self.movable:
            below = self.goal_below[i] - self.settled
            if self.instance.objects[i].same_pose or any(i in self.blockers[k] for k in below):
                out.add(i)
        return frozenset(out)

    def precedence_graph(self) -> nx.DiGraph:
        """Movable objects with edges u -> v meaning "u leaves its start before v".

        Edges with ``kind="start"`` hold always (u lies over v at start); edges with
        ``kind="direct"`` hold only when v goes straight to its goal (u is in
        ``direct_prereqs[v]``). A buffer choice B is feasible exactly when the start edges
        plus the direct edges into objects outside B form no cycle.
        """
        g = nx.DiGraph()
        movable = set(self.movable)
        g.add_nodes_from(self.movable)
        for v in self.movable:
            for u in self.direct_prereqs[v]:
                g.add_edge(u, v, kind="direct")
        for u, v in self.start_above.edges:
            if u in movable and v in movable:
                g.add_edge(u, v, kind="start")
        return g

    def safe_to_place(self, phase: Sequence[Loc], k: int) -> bool:
        """Whether k may go to its goal now without making any later move impossible.

        ``phase`` holds one Loc per object, with ``Loc.START`` for every object that has still
        to leave its start, one whose start is its goal included (where the table itself
        cannot tell). k itself is assumed off the table. Safe means: everything below k's
        goal is at its goal, and no start object that blocks k's goal (collides with it, lies
        over it, or would be buried by it) is still there. An unsafe placement can never be
        part of a complete plan in which k does not move again, and a safe one never blocks a
        later pick: the exactness argument of docs/algorithms.md and the schedule search both
        rest on this one rule.
        """
        if any(phase[j] is not Loc.GOAL for j in self.goal_below[k]):
            return False
        return all(l == k or phase[l] is not Loc.START for l in self.blockers[k])

    def initial_locs(self) -> tuple[Loc, ...]:
        """Where each object is before the first move (an object whose start is its goal is at its goal)."""
        return tuple(Loc.GOAL if o.same_pose else Loc.START for o in self.instance.objects)

    # --- relations between objects at given locations (used by the rules engine) ---

    @cached_property
    def _above_at(self) -> dict[tuple[Loc, Loc], tuple[frozenset[int], ...]]:
        """(loc_j, loc_i) -> for each i, the j whose pose at loc_j lies over i's pose at loc_i."""
        n = self.n
        res: dict[tuple[Loc, Loc], list[set[int]]] = {
            (a, b): [set() for _ in range(n)] for a in (Loc.START, Loc.GOAL) for b in (Loc.START, Loc.GOAL)
        }
        for u, v in self.start_above.edges:
            res[(Loc.START, Loc.START)][v].add(u)
        for u, v in self.goal_above.edges:
            res[(Loc.GOAL, Loc.GOAL)][v].add(u)
        for i, l, kind in self.goal_blocked_by.edges(data="kind"):
            if kind == "covered":  # l's start over i's goal
                res[(Loc.START, Loc.GOAL)][i].add(l)
            elif kind == "covers":  # i's goal over l's start
                res[(Loc.GOAL, Loc.START)][l].add(i)
        return {k: tuple(frozenset(s) for s in v) for k, v in res.items()}

    def over(self, i: int, loc_i: Loc, j_loc: Loc) -> frozenset[int]:
        """Objects whose pose at ``j_loc`` lies over i's pose at ``loc_i`` (i itself excluded)."""
        return self._above_at[(j_loc, loc_i)][i] - {i}

    @cached_property
    def goal_collides_start(self) -> tuple[frozenset[int], ...]:
        """For each i, the objects whose start volume collides with i's goal volume (i excluded)."""
        out = [set() for _ in range(self.n)]
        for i, l, kind in self.goal_blocked_by.edges(data="kind"):
            if kind == "collision" and l != i:
                out[i].add(l)
        return tuple(frozenset(s) for s in out)

    @cached_property
    def goal_supports(self) -> tuple[frozenset[int], ...]:
        """For each i, the objects its goal pose rests on."""
        return tuple(frozenset(self.goal_support.successors(i)) for i in range(self.n))


def _meets(region: tuple[Placed, ...], p: Placed) -> bool:
    return any(collides(part, p) for part in region)


def _access_pairs(instance: Instance, robot: Robot, starts: list[Placed], goals: list[Placed]) -> set[AccessPair]:
    """Every (blocker place, blocker, blocked place, blocked) whose volume meets the access region."""
    model = access_model(instance, robot)
    poses = {Loc.START: starts, Loc.GOAL: goals}
    out: set[AccessPair] = set()
    for xl, xs in poses.items():
        regions = [model.region(p) for p in xs]
        for yl, ys in poses.items():
            for x, reg in enumerate(regions):
                for y, q in enumerate(ys):
                    if y != x and _meets(reg, q):
                        out.add((yl, y, xl, x))
    return out


def _add_access(pairs: set[AccessPair], start_above: nx.DiGraph, goal_above: nx.DiGraph,
                blocked: nx.DiGraph) -> None:
    """The access pairs as the "above" edges they act like (module docstring); an edge that
    geometry already put there keeps its kind."""
    for yl, y, xl, x in sorted(pairs, key=lambda t: (t[0].value, t[1], t[2].value, t[3])):
        if (yl, xl) == (Loc.START, Loc.START):
            g, u, v, kind = start_above, y, x, None
        elif (yl, xl) == (Loc.GOAL, Loc.GOAL):
            g, u, v, kind = goal_above, y, x, None
        elif (yl, xl) == (Loc.START, Loc.GOAL):
            g, u, v, kind = blocked, x, y, "covered"
        else:
            g, u, v, kind = blocked, y, x, "covers"
        if not g.has_edge(u, v):
            g.add_edge(u, v, access=True, **({} if kind is None else {"kind": kind}))


def dependencies(instance: Instance, robot: Robot | None = None) -> Dependencies:
    """Compute every relation of ``instance`` (O(n^2) geometry, once); with ``robot``, access too."""
    n = len(instance)
    ids = instance.ids
    starts = [o.at_start for o in instance.objects]
    goals = [o.at_goal for o in instance.objects]
    start_above, start_support = _above_graph(n, ids, starts)
    goal_above, goal_support = _above_graph(n, ids, goals)
    blocked = nx.DiGraph()
    blocked.add_nodes_from((k, {"id": ids[k]}) for k in range(n))
    for i, l in candidate_pairs(goals, starts):
        g, s = goals[i], starts[l]
        if collides(g, s):
            kind = "collision"
        elif is_above(s, g):
            kind = "covered"
        elif is_above(g, s):
            kind = "covers"
        else:
            continue
        blocked.add_edge(i, l, kind=kind)
    if robot is None:
        return Dependencies(instance, start_above, start_support, goal_above, goal_support, blocked)
    pairs = _access_pairs(instance, robot, starts, goals)
    _add_access(pairs, start_above, goal_above, blocked)
    return Dependencies(instance, start_above, start_support, goal_above, goal_support, blocked, robot,
                        frozenset(pairs))
