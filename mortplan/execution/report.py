"""The execution report: frozen values and the ``mort-execution/1`` JSON other tools read.

Every number in it is simulated (robot seconds, metres), none is wall-clock time, so the
same instance, plan and settings give the same report, byte for byte.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum
from typing import Any

from ..model.io import write_json_atomic

EXECUTION_FORMAT = "mort-execution/1"


class Check(str, Enum):
    """The per-move check that failed (the report's ``failure.check``)."""

    REACH = "reach"
    """Inverse kinematics could not bring the cup within 1 mm of a waypoint."""
    COLLISION = "collision"
    """The arm or the tool touched something other than the picked object, or the carried object touched something."""
    STABILITY = "stability"
    """After the release the pile did not settle: some object drifted more than 5 % of its size."""
    GOAL = "goal"
    """At the end some object is more than 1 cm or 5 degrees from its goal."""


@dataclass(frozen=True, slots=True)
class Failure:
    """The first failing move (``move`` is its 0-based index) and why."""

    move: int
    check: Check
    reason: str

    def to_json(self) -> dict[str, Any]:
        return {"move": self.move, "check": self.check.value, "reason": self.reason}


@dataclass(frozen=True, slots=True)
class MoveRecord:
    """One executed move: when it ran (robot time), how far the cup travelled, its buffer slot."""

    index: int
    object: str
    src: str
    dst: str
    t_start_s: float
    t_end_s: float
    tool_path_m: float
    slot: int | None
    ok: bool
    reason: str | None = None
    travel_height_m: float = 0.0
    max_drift_m: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "object": self.object,
            "from": self.src,
            "to": self.dst,
            "t_start_s": round(self.t_start_s, 6),
            "t_end_s": round(self.t_end_s, 6),
            "tool_path_m": round(self.tool_path_m, 6),
            "slot": self.slot,
            "ok": self.ok,
            "reason": self.reason,
            "travel_height_m": round(self.travel_height_m, 6),
            "max_drift_m": round(self.max_drift_m, 6),
        }


@dataclass(frozen=True, slots=True)
class ExecutionReport:
    """What :func:`mortplan.execute` returns: ``ok`` when every move and the final goal check passed."""

    instance: str
    robot: str
    ok: bool
    execution_time_s: float
    tool_path_m: float
    moves: tuple[MoveRecord, ...]
    failure: Failure | None
    scale: float
    speed: float
    slots: tuple[tuple[float, float], ...]
    moves_planned: int
    #: the most objects the plan holds in the buffer at once (at most ``len(slots)``)
    running_buffers: int = 0

    @property
    def moves_executed(self) -> int:
        """Moves that ran to the end and passed their checks."""
        return sum(1 for m in self.moves if m.ok)

    def to_json(self) -> dict[str, Any]:
        return {
            "format": EXECUTION_FORMAT,
            "instance": self.instance,
            "robot": self.robot,
            "ok": self.ok,
            "execution_time_s": round(self.execution_time_s, 6),
            "tool_path_m": round(self.tool_path_m, 6),
            "moves_executed": self.moves_executed,
            "moves_planned": self.moves_planned,
            "scale_m": self.scale,
            "speed": self.speed,
            "buffer_slots": [[round(x, 6), round(y, 6)] for x, y in self.slots],
            "running_buffers": self.running_buffers,
            "moves": [m.to_json() for m in self.moves],
            "failure": None if self.failure is None else self.failure.to_json(),
        }

    def describe(self) -> str:
        """One line: executed in S s, or which move failed which check."""
        if self.failure is None:
            return (f"{self.instance}: executed {self.moves_executed} moves with the {self.robot} in "
                    f"{self.execution_time_s:.2f} s (robot time), tool path {self.tool_path_m:.2f} m, "
                    f"running buffers {self.running_buffers} of {len(self.slots)} slot(s)")
        f = self.failure
        return f"{self.instance}: move {f.move + 1} (1-based) fails the {f.check.value} check: {f.reason}"


def write_report(report: ExecutionReport, path: str | os.PathLike[str]) -> None:
    """Write the report as ``mort-execution/1`` JSON (atomically: all or nothing)."""
    write_json_atomic(path, report.to_json())
