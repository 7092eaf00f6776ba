"""Moves, plans, the status enum and the one result type every planner returns."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from ..errors import PlanFormatError
from .instance import Loc


class Status(str, Enum):
    """The outcome of a planner run. The benchmark groups by it; nobody re-interprets planner output."""

    OPTIMAL = "optimal"
    """A legal plan, proven to have the fewest moves (under the stated stability mode)."""
    FEASIBLE = "feasible"
    """A legal plan; optimality is not proven (a heuristic planner, or a time limit hit with an incumbent)."""
    INFEASIBLE = "infeasible"
    """Proven that no legal plan exists."""
    UNSOLVED = "unsolved"
    """An incomplete planner gave up; nothing is proven."""
    TIMEOUT = "timeout"
    """The time limit passed before any plan was found."""
    ERROR = "error"
    """The planner crashed or an external engine failed; see ``stats['error']``."""

    @property
    def has_plan(self) -> bool:
        return self in (Status.OPTIMAL, Status.FEASIBLE)


@dataclass(frozen=True, slots=True)
class Move:
    """One pick-n-place: ``object`` goes from ``src`` to ``dst``."""

    object: str
    src: Loc
    dst: Loc

    def __post_init__(self) -> None:
        if not isinstance(self.object, str) or not self.object:
            raise PlanFormatError(f"move: object: expected a non-empty id, got {self.object!r}")
        for key in ("src", "dst"):
            val = getattr(self, key)
            if not isinstance(val, Loc):
                try:
                    object.__setattr__(self, key, Loc(val))
                except ValueError:
                    raise PlanFormatError(
                        f"move of {self.object!r}: {key}: expected start, goal or buffer, got {val!r}"
                    ) from None

    def __str__(self) -> str:
        return f"{self.object}: {self.src.value} -> {self.dst.value}"

    def to_json(self) -> dict[str, str]:
        return {"object": self.object, "from": self.src.value, "to": self.dst.value}


def running_buffers(moves: Iterable[Move]) -> int:
    """The peak number of objects in the buffer over a plan: the buffer slots a cell needs.

    Every move into the buffer adds one object, every move out of it takes one away; the
    answer is the largest count after any move (0 for a plan that never buffers). This is
    the one place it is computed: plan stats, compare's results and the executor read it.

    >>> B, S, G = Loc.BUFFER, Loc.START, Loc.GOAL
    >>> running_buffers([Move("a", S, B), Move("b", S, B), Move("a", B, G), Move("c", S, B)])
    2
    >>> running_buffers([Move("a", S, G)])
    0
    """
    held = peak = 0
    for m in moves:
        held += (m.dst is Loc.BUFFER) - (m.src is Loc.BUFFER)
        peak = max(peak, held)
    return peak


@dataclass(frozen=True)
class PlanResult:
    """What a planner returns: a status, the moves (empty without a plan) and stats.

    ``instance`` and ``planner`` are None for a plan written by hand that does not say them.
    No plan means no moves: with a status that has no plan (:attr:`Status.has_plan`), moves
    given anyway (a planner's last attempt, a file's leftovers) are dropped here, the one
    place that rule is kept.

    >>> PlanResult("p", "x", "timeout", (Move("a", "start", "buffer"),)).moves
    ()
    """

    instance: str | None
    planner: str | None
    status: Status
    moves: tuple[Move, ...] = ()
    stats: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("instance", "planner"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), str):
                raise PlanFormatError(f"plan: {key}: expected a string, got {getattr(self, key)!r}")
        try:
            object.__setattr__(self, "status", Status(self.status))
        except ValueError:
            raise PlanFormatError(
                f"plan: status: expected one of {', '.join(s.value for s in Status)}, got {self.status!r}"
            ) from None
        object.__setattr__(self, "moves", tuple(self.moves) if self.status.has_plan else ())
        if not all(isinstance(m, Move) for m in self.moves):
            raise PlanFormatError("plan: moves: expected Move values")

    @property
    def num_moves(self) -> int:
        return len(self.moves)

    @property
    def buffer_moves(self) -> int:
        return sum(1 for m in self.moves if m.dst is Loc.BUFFER)

    @property
    def running_buffers(self) -> int:
        """The most objects in the buffer at once (:func:`running_buffers`)."""
        return running_buffers(self.moves)

    def to_json(self) -> dict[str, Any]:
        stats = {
            "moves": self.num_moves,
            "buffer_moves": self.buffer_moves,
            "running_buffers": self.running_buffers,
            **self.stats,
        }
        out: dict[str, Any] = {"format": PLAN_FORMAT}
        if self.instance is not None:
            out["instance"] = self.instance
        if self.planner is not None:
            out["planner"] = self.planner
        out.update(status=self.status.value, moves=[m.to_json() for m in self.moves], stats=stats)
        return out


PLAN_FORMAT = "mort-plan/1"
