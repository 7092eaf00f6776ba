"""A blocksworld problem as a MORT instance of unit cubes, and MORT plans back as the domain's actions.

The reduction (docs/algorithms.md, "Blocksworld") is exact for complete and partial goals:

* The *staying set* W is built bottom-up along each start tower: a block is in W when what it
  stands on at the start is the table or a block of W, and its start place satisfies the goal
  (it is on its goal support, or on the table with a table goal, or its place is open and no
  other block is asked onto what it stands on). Some optimal plan never moves a block of W, and
  every block outside W must move.
* Each start tower stands on its own table spot. A block of W keeps its start pose as its goal.
  A goal tower (a chain of goal ``on`` facts) is built on its base: when the base is in W, on
  the base at its start pose; otherwise the base goes to a fresh table spot (a base asked on the
  table, or an open one that must move: some optimal plan puts an open block on the table).
* The table is MORT's buffer: a move to the table that is not a block's last is a buffer move.

A MORT move then is one pick and one place of the domain: 2 actions with 4 operators; with 3
operators 1 action, and a block moved from the table to the table (never in an optimal plan)
is no action at all.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from ..model.geometry import Pose, Shape
from ..model.instance import Instance, Loc, MortObject
from ..model.plan import Move
from .blocksworld import BlocksProblem

#: table spots lie this far apart (unit cubes), so towers never touch
SPACING = 2.0
TABLE = ""


@dataclass(frozen=True)
class BlocksInstance:
    """A blocksworld problem, its MORT instance, and where each block stands at the start and in the goal.

    ``start_below`` and ``goal_below`` map each block to the block under it (``""``: the table)
    in the start and in the MORT goal arrangement; ``staying`` is the set W.
    """

    problem: BlocksProblem
    instance: Instance
    start_below: Mapping[str, str]
    goal_below: Mapping[str, str]
    staying: frozenset[str]

    def meta(self, domain_file: str, problem_file: str) -> dict[str, Any]:
        """What the instance file records of its source, so plans can be written in the domain's terms."""
        d = self.problem.domain
        return {
            "source": "blocksworld-pddl",
            "domain_file": domain_file,
            "problem_file": problem_file,
            "domain": d.name,
            "problem": self.problem.name,
            "style": d.style,
            "predicates": dict(d.predicates),
            "actions": {r: [a, list(o)] for r, (a, o) in d.actions.items()},
            "goal_complete": self.problem.complete,
            "staying": sorted(self.staying),
        }


def staying_set(p: BlocksProblem) -> frozenset[str]:
    """W: the blocks some optimal plan never moves (docs/algorithms.md, "Blocksworld")."""
    goal_below = dict(p.goal_on)
    table_goal = set(p.goal_table)
    asked_on = {y for _, y in p.goal_on}
    w: set[str] = set()
    for tower in p.start:
        for h, b in enumerate(tower):
            s = tower[h - 1] if h else TABLE
            if h and s not in w:
                break
            if b in goal_below:
                ok = goal_below[b] == s
            elif b in table_goal:
                ok = s == TABLE
            else:  # open: it may stay unless another block is asked onto its support
                ok = s == TABLE or s not in asked_on
            if not ok:
                break
            w.add(b)
    return frozenset(w)


def to_instance(p: BlocksProblem, name: str | None = None) -> BlocksInstance:
    """The MORT instance of ``p`` (unit cubes; docs/pddl.md, "Blocksworld import")."""
    cube = Shape.make_box(1.0, 1.0, 1.0)
    w = staying_set(p)
    start_pose: dict[str, Pose] = {}
    start_below: dict[str, str] = {}
    for k, tower in enumerate(p.start):
        for h, b in enumerate(tower):
            start_pose[b] = Pose(SPACING * k, 0.0, h + 0.5)
            start_below[b] = tower[h - 1] if h else TABLE
    goal_above = {y: x for x, y in p.goal_on}
    has_support = {x for x, _ in p.goal_on}
    goal_pose: dict[str, Pose] = {}
    goal_below: dict[str, str] = {}
    fresh = len(p.start)
    for base in p.blocks:
        if base in has_support:
            continue
        if base in w:
            pose, below = start_pose[base], start_below[base]
        else:
            pose, below = Pose(SPACING * fresh, 0.0, 0.5), TABLE
            fresh += 1
        b = base
        while True:
            goal_pose[b], goal_below[b] = pose, below
            if b not in goal_above:
                break
            below, b = b, goal_above[b]
            pose = Pose(pose.x, pose.y, pose.z + 1.0)
    objs = tuple(MortObject(b, cube, start_pose[b], goal_pose[b]) for b in p.blocks)
    inst = Instance(name or p.name, objs)
    for b in w:  # the reduction's invariant: W keeps its start poses
        assert goal_pose[b] == start_pose[b], b
    return BlocksInstance(p, inst, MappingProxyType(start_below), MappingProxyType(goal_below), w)


def plan_actions(bi: BlocksInstance, moves: Sequence[Move]) -> list[tuple[str, tuple[str, ...]]]:
    """MORT ``moves`` (a legal plan of ``bi.instance``) as the domain's actions, in the domain's spelling."""
    d = bi.problem.domain
    on = dict(bi.start_below)  # where each block stands now; the buffer is the table
    out: list[tuple[str, tuple[str, ...]]] = []
    for m in moves:
        x, src = m.object, on[m.object]
        dst = bi.goal_below[x] if m.dst is Loc.GOAL else TABLE
        if d.style == "4-op":
            out.append(d.action("pickup", x) if src == TABLE else d.action("unstack", x, src))
            out.append(d.action("putdown", x) if dst == TABLE else d.action("stack", x, dst))
        elif src == TABLE and dst == TABLE:
            pass  # table to table: the same state in the 3-operator domain
        elif src == TABLE:
            out.append(d.action("table-to-block", x, dst))
        elif dst == TABLE:
            out.append(d.action("block-to-table", x, src))
        else:
            out.append(d.action("block-to-block", x, src, dst))
        on[x] = dst
    return out


def plan_text(actions: Sequence[tuple[str, tuple[str, ...]]]) -> str:
    """IPC plan text: one ``(action arg ...)`` per line and the unit-cost line."""
    lines = [f"({' '.join((a, *args))})" for a, args in actions]
    lines.append(f"; cost = {len(actions)} (unit cost)")
    return "\n".join(lines) + "\n"
