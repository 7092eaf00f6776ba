"""Execute a plan with a simulated arm: waypoints, IK, timed joint motions, and the checks per move.

A move is six motions of the cup, each from rest to rest (:mod:`.motion`): to above the
object at the travel height, down onto its top face (the vacuum attaches), up again,
across to above the target, down to the target (the vacuum releases), and up. The
vertical ones follow the straight line (IK every :data:`VIA_M`); the two across are
point-to-point joint motions between IK solutions.
The *travel height* is chosen per move: the carried object's bottom clears the highest
point of everything on the table by ``clearance_m``, so the carried block never sweeps
through a stack, however tall. Then the pile settles under full dynamics.

Checks, in the order they are made (the first that fails ends the execution):

* ``reach``: IK brings the cup within 1 mm of every waypoint, pointing down;
* ``collision``: at every sampled configuration (no joint turns more than
  :data:`SAMPLE_RAD` between two), neither the arm nor the tool touches anything but the
  object being picked, and the carried object touches nothing;
* ``stability``: after the release no object drifts more than 5 % of its smallest size
  while the pile settles (:meth:`.scene.Scene.settle`);
* ``goal`` (after the last move): every object is within 1 cm and 5 degrees of its goal.

Before any of this, the rules engine must accept the plan, and every pose the plan
needs (pick, place and buffer slot, at the grasp and at the highest travel height)
must be reachable, else the input is refused (:class:`~mortplan.errors.InputError`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from ..errors import InputError
from ..model.geometry import Pose
from ..model.instance import Instance, Loc
from ..model.plan import Move, running_buffers
from ..rules import legal_states
from .layout import DEFAULT_SCALE, WorldLayout, assign_slots, plan_layout
from .motion import interpolate, path_time, segment_time
from .report import Check, ExecutionReport, Failure, MoveRecord
from .robot import REACH_TOLERANCE_M, ROBOTS, Tool, tool_yaw
from .scene import Scene

#: collision samples along a motion: no joint turns more than this between two (about 8 mm at the cup)
SAMPLE_RAD = 0.01
#: the vacuum's dwell to attach and to release (seconds of robot time)
ATTACH_S = 0.1
RELEASE_S = 0.1
#: straight-line motions (down to an object and back up) get an IK via point every VIA_M metres
VIA_M = 0.01
GOAL_TOLERANCE_M = 0.01
GOAL_TOLERANCE_RAD = math.radians(5.0)


@dataclass(frozen=True, slots=True)
class ExecuteSettings:
    """How a plan is executed (the defaults are the documented ones, docs/execute.md)."""

    robot: str = "panda"
    scale: float = DEFAULT_SCALE
    speed: float = 1.0
    clearance_m: float = 0.02
    tool: Tool = field(default_factory=Tool)
    #: a fixed travel height for the cup (metres) instead of the rule above: for tests of the checks
    travel_height_m: float | None = None
    #: buffer slots on the table: the cell's (a plan made with ``--max-buffers K`` brings K);
    #: None gives one per object the plan holds in the buffer at once
    buffer_slots: int | None = None

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise InputError(f"unknown robot {self.robot!r}; known: {', '.join(sorted(ROBOTS))}")
        if not self.scale > 0:
            raise InputError(f"--scale must be positive (metres per instance unit), got {self.scale}")
        if not 0 < self.speed <= 1:
            raise InputError(f"--speed must be in (0, 1] (a fraction of the published joint limits), got {self.speed}")
        if self.buffer_slots is not None and self.buffer_slots < 0:
            raise InputError(f"buffer slots must be >= 0, got {self.buffer_slots}")


class Frames(Protocol):
    """Where the storyboard's pictures go: called with the scene after the start and after each move."""

    def capture(self, scene: Scene, caption: str) -> None: ...


class _Stop(Exception):
    def __init__(self, check: Check, reason: str) -> None:
        super().__init__(reason)
        self.check, self.reason = check, reason


def execute(
    instance: Instance,
    moves: Sequence[Move],
    settings: ExecuteSettings | None = None,
    frames: Frames | None = None,
) -> ExecutionReport:
    """Execute ``moves`` on ``instance`` with a simulated arm; the report of every move and the first failure.

    Raises :class:`~mortplan.errors.IllegalPlanError` for a move the rule book forbids and
    :class:`~mortplan.errors.InputError` for a pose out of reach, both before any simulation.
    """
    st = settings or ExecuteSettings()
    moves = tuple(moves)
    legal_states(instance, moves)  # the rule book first: an illegal move raises IllegalPlanError
    peak = running_buffers(moves)
    if st.buffer_slots is not None and st.buffer_slots < peak:
        raise InputError(f"the plan holds {peak} objects in the buffer at once; the cell has {st.buffer_slots} slot(s)")
    layout = plan_layout(instance, moves, st.scale, st.buffer_slots)
    slots = assign_slots(instance, moves)
    placed = [layout.placed(o.shape, o.start) for o in instance.objects]
    with Scene(placed, instance.ids, ROBOTS[st.robot], st.tool) as scene:
        run = _Run(instance, moves, layout, slots, st, scene)
        run.check_reach()
        return run.go(frames)


class _Run:
    """The state of one execution (the scene, the clock, the records)."""

    def __init__(self, instance: Instance, moves: tuple[Move, ...],
                 layout: WorldLayout, slots: tuple[int | None, ...], st: ExecuteSettings, scene: Scene) -> None:
        self.inst, self.moves, self.layout, self.slots = instance, moves, layout, slots
        self.st, self.scene, self.arm = st, scene, scene.arm
        self.spec = scene.arm.spec
        self.t = 0.0
        self.q = self.spec.home
        self.path = 0.0

    # --- where things go -----------------------------------------------------------------

    def target(self, i: int, loc: Loc, slot: int | None) -> Pose:
        """Object i's pose in the world at ``loc`` (a buffer slot keeps the object's start yaw)."""
        o = self.inst.objects[i]
        if loc is Loc.BUFFER:
            assert slot is not None
            x, y = self.layout.slots[slot]
            yaw = self.layout.pose(o.start).yaw
            return Pose(x, y, o.shape.height * self.layout.scale / 2, yaw)
        return self.layout.pose(o.goal if loc is Loc.GOAL else o.start)

    def top_of(self, i: int, pose: Pose) -> tuple[float, float, float]:
        return (pose.x, pose.y, pose.z + self.scene.heights[i] / 2)

    def highest_travel(self) -> float:
        """The highest cup height any move can ask for: everything at its highest, the tallest carried."""
        tops = [self.top_of(i, self.layout.pose(p))[2] for i, o in enumerate(self.inst.objects) for p in (o.start, o.goal)]
        return max(tops) + self.st.clearance_m + max(self.scene.heights)

    def check_reach(self) -> None:
        """Refuse (InputError) the first pose the plan needs that the arm cannot reach."""
        z_hi = self.st.travel_height_m if self.st.travel_height_m is not None else self.highest_travel()
        seen: set[tuple[int, Loc, int | None]] = set()
        for m, slot in zip(self.moves, self.slots):
            i = self.inst.index[m.object]
            for loc in (m.src, m.dst):
                key = (i, loc, slot if loc is Loc.BUFFER else None)
                if key in seen:
                    continue
                seen.add(key)
                top = self.top_of(i, self.target(i, loc, key[2]))
                for z in (top[2], z_hi):
                    _, err = self.arm.ik((top[0], top[1], z), self.arm.natural_yaw(top))
                    if not err < REACH_TOLERANCE_M:
                        where = f"buffer slot {key[2]}" if loc is Loc.BUFFER else f"its {loc.value}"
                        raise InputError(
                            f"{self.inst.name}: object {m.object!r} at {where} is out of the {self.spec.name}'s reach "
                            f"at scale {self.st.scale:g} m/unit: no pose for the cup at "
                            f"({top[0]:.3f}, {top[1]:.3f}, {z:.3f}) m (try a smaller --scale)"
                        )

    # --- the loop ----------------------------------------------------------------------

    def go(self, frames: Frames | None) -> ExecutionReport:
        records: list[MoveRecord] = []
        failure: Failure | None = None
        if frames is not None:
            frames.capture(self.scene, f"{self.inst.name}: start")
        for k, m in enumerate(self.moves):
            t0, p0 = self.t, self.path
            try:
                travel, drift = self.one_move(k, m)
            except _Stop as stop:
                failure = Failure(k, stop.check, stop.reason)
                records.append(MoveRecord(k, m.object, m.src.value, m.dst.value, t0, self.t, self.path - p0,
                                          self.slots[k], False, f"{stop.check.value}: {stop.reason}"))
                if frames is not None:
                    frames.capture(self.scene, f"move {k + 1}: {m} FAILS ({stop.check.value})")
                break
            records.append(MoveRecord(k, m.object, m.src.value, m.dst.value, t0, self.t, self.path - p0,
                                      self.slots[k], True, None, travel, drift))
            if frames is not None:
                frames.capture(self.scene, f"move {k + 1}/{len(self.moves)}: {m}  t = {self.t:.1f} s")
        if failure is None:
            why = self.goal_error()
            if why is not None:
                failure = Failure(len(self.moves) - 1, Check.GOAL, why)
        return ExecutionReport(self.inst.name, self.spec.name, failure is None, self.t, self.path, tuple(records),
                               failure, self.st.scale, self.st.speed, self.layout.slots, len(self.moves),
                               running_buffers(self.moves))

    def one_move(self, k: int, m: Move) -> tuple[float, float]:
        """Run move k; (travel height, largest settling drift). Raises _Stop at a failed check."""
        sc, arm = self.scene, self.arm
        i = self.inst.index[m.object]
        others = [j for j in range(len(self.inst)) if j != i]
        # pick at the object's actual top face; the cup's yaw splits the turn the object needs
        pos, orn = sc.frame(i)
        pick_top = sc.top(i)
        pick = (pos[0], pos[1], pick_top)
        goal = self.target(i, m.dst, self.slots[k])
        place_top = self.top_of(i, goal)
        # the cup is round: any yaw holds the object; the wrist shares the object's turn between
        # the two ends, each away from the yaw that comes naturally there (Arm.natural_yaw)
        turn = goal.yaw - tool_yaw(sc.pb, orn)
        gap = math.remainder(arm.natural_yaw(place_top) - arm.natural_yaw(pick) - turn, 2 * math.pi)
        yaw_pick = arm.natural_yaw(pick) + gap / 2
        if self.st.travel_height_m is not None:
            z = self.st.travel_height_m
        else:
            z = max(sc.highest_top(others), pick_top, place_top[2]) + self.st.clearance_m + sc.heights[i]
        above_pick, above_place = (pick[0], pick[1], z), (place_top[0], place_top[1], z)
        q_ap = self.solve(above_pick, yaw_pick, "above the pick")
        down_pick = self.line(q_ap, above_pick, pick, yaw_pick, "down to the pick")
        self.travel(q_ap, None, i)
        self.vertical(down_pick, None, i)
        grasp = sc.attach(i)
        self.t += ATTACH_S
        # the place: where the cup must be so that the held object lands on its target pose
        com = sc.pb.getDynamicsInfo(sc.bodies[i], -1, physicsClientId=sc.cid)[3]
        g_orn = sc.pb.getQuaternionFromEuler([0.0, 0.0, goal.yaw])
        g_com = sc.pb.multiplyTransforms([goal.x, goal.y, goal.z], g_orn, com, [0, 0, 0, 1])
        tip = sc.pb.multiplyTransforms(*g_com, *sc.pb.invertTransform(*grasp))[0]
        yaw_place = yaw_pick + turn
        q_aq = self.solve(above_place, yaw_place, "above the place")
        down_place = self.line(q_aq, above_place, tip, yaw_place, "down to the place")
        self.vertical(down_pick[::-1], i, None, grasp)
        self.travel(q_aq, i, None, grasp)
        self.vertical(down_place, i, None, grasp)
        sc.release()
        self.t += RELEASE_S
        self.vertical(down_place[::-1], None, i)
        drift, bad = sc.settle(range(len(self.inst)))  # buffer slots are on the table too
        if bad:
            names = ", ".join(repr(self.inst.objects[j].id) for j in bad)
            raise _Stop(Check.STABILITY, f"the pile does not settle: {names} drifted more than 5 % of their size "
                                         f"(up to {drift * 1000:.1f} mm)")
        return z, drift

    def solve(self, tip: Sequence[float], yaw: float, what: str) -> tuple[float, ...]:
        q, err = self.arm.ik(tip, yaw)
        if not err < REACH_TOLERANCE_M:
            shown = "a joint limit or a tilted tool" if math.isinf(err) else f"{err * 1000:.2f} mm off"
            raise _Stop(Check.REACH, f"no pose for the cup {what} ({tip[0]:.3f}, {tip[1]:.3f}, {tip[2]:.3f}) m: {shown}")
        return q

    def line(self, q0: tuple[float, ...], a: Sequence[float], b: Sequence[float], yaw: float,
             what: str) -> list[tuple[float, ...]]:
        """Joint configurations along the straight line a -> b of the cup (IK every :data:`VIA_M`),
        starting from q0 (the configuration at a)."""
        n = max(1, math.ceil(math.dist(a, b) / VIA_M))
        qs = [q0]
        for k in range(1, n + 1):
            p = tuple(x + (y - x) * k / n for x, y in zip(a, b))
            q, err = self.arm.track(qs[-1], p, yaw)
            if not err < REACH_TOLERANCE_M:
                raise _Stop(Check.REACH, f"no pose for the cup on the way {what} at "
                                         f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m")
            qs.append(q)
        return qs

    def travel(self, q1: tuple[float, ...], held: int | None, picked: int | None,
               grasp: tuple | None = None) -> None:
        """A point-to-point joint motion to q1 (timed by :func:`.motion.segment_time`)."""
        self.follow(interpolate(self.q, q1, SAMPLE_RAD), held, picked, grasp)
        self.t += segment_time(self.q, q1, self.spec.v_max, self.spec.a_max, self.st.speed)
        self.q = q1

    def vertical(self, qs: list[tuple[float, ...]], held: int | None, picked: int | None,
                 grasp: tuple | None = None) -> None:
        """A straight-line motion through ``qs`` (timed by :func:`.motion.path_time`)."""
        dense = [qs[0]]
        for a, b in zip(qs, qs[1:]):
            dense.extend(interpolate(a, b, SAMPLE_RAD)[1:])
        self.follow(dense, held, picked, grasp)
        self.t += path_time(qs, self.spec.v_max, self.spec.a_max, self.st.speed)
        self.q = qs[-1]

    def follow(self, samples: list[tuple[float, ...]], held: int | None, picked: int | None,
               grasp: tuple | None) -> None:
        """Put the arm (and what it holds) at every sample, adding up the cup's path and checking contacts."""
        sc, arm = self.scene, self.arm
        arm.set_q(samples[0])
        prev = arm.tip()[0]
        for q in samples[1:]:
            arm.set_q(q)
            if held is not None:
                sc.carry(held, grasp)
            tip = arm.tip()[0]
            self.path += math.dist(prev, tip)
            prev = tip
            hit = sc.hits(held, picked if held is None else held)
            if hit is not None:
                self.q = q
                raise _Stop(Check.COLLISION, f"{hit} at ({tip[0]:.3f}, {tip[1]:.3f}, {tip[2]:.3f}) m")

    def goal_error(self) -> str | None:
        """Why the final arrangement misses a goal (1 cm, 5 degrees), or None."""
        pb = self.scene.pb
        for i, o in enumerate(self.inst.objects):
            g = self.layout.pose(o.goal)
            pos, orn = self.scene.frame(i)
            d = math.dist(pos, (g.x, g.y, g.z))
            want = pb.getQuaternionFromEuler([0.0, 0.0, g.yaw])
            dot = abs(sum(a * b for a, b in zip(orn, want)))
            angle = 2 * math.acos(min(1.0, dot))
            if d > GOAL_TOLERANCE_M or angle > GOAL_TOLERANCE_RAD:
                return (f"after the last move {o.id!r} is {d * 100:.1f} cm and {math.degrees(angle):.1f} degrees "
                        f"from its goal (allowed: 1 cm, 5 degrees)")
        return None

