"""Frozen values for objects and instances (start and goal arrangements)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from ..errors import InstanceError
from .geometry import Placed, Pose, Shape


class Loc(str, Enum):
    """Where an object is: its start pose, its goal pose, or the off-table buffer."""

    START = "start"
    GOAL = "goal"
    BUFFER = "buffer"


#: the rules engine's state: one :class:`Loc` per object, in index order
State = tuple[Loc, ...]
#: one object at one of its table poses: ``(object index, START or GOAL)``
Node = tuple[int, Loc]


@dataclass(frozen=True, slots=True)
class MortObject:
    """One rigid object with its start and goal poses."""

    id: str
    shape: Shape
    start: Pose
    goal: Pose
    at_start: Placed = field(init=False, repr=False, compare=False)
    at_goal: Placed = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise InstanceError(f"object id: expected a non-empty string, got {self.id!r}")
        if not isinstance(self.shape, Shape):
            raise InstanceError(f"object {self.id!r}: shape: expected a Shape, got {self.shape!r}")
        for key in ("start", "goal"):
            if not isinstance(getattr(self, key), Pose):
                raise InstanceError(f"object {self.id!r}: {key}: expected a Pose, got {getattr(self, key)!r}")
        object.__setattr__(self, "at_start", Placed(self.shape, self.start))
        object.__setattr__(self, "at_goal", Placed(self.shape, self.goal))

    @property
    def same_pose(self) -> bool:
        """Start and goal coincide: the object starts at its goal (it may still have to move)."""
        return self.start.same_as(self.goal)

    def placed(self, loc: Loc) -> Placed:
        """The object at its start or goal pose."""
        if loc is Loc.START:
            return self.at_start
        if loc is Loc.GOAL:
            return self.at_goal
        raise ValueError("an object in the buffer has no table pose")


@dataclass(frozen=True, slots=True)
class Instance:
    """A MORT instance: objects with start and goal arrangements.

    The constructor checks the values (a name, objects with unique ids); whether the two
    arrangements are well-formed (no collisions, nothing floating or sinking) is checked by
    :func:`mortplan.model.io.check_arrangements`, which :func:`mortplan.model.io.load_instance`
    and :func:`mortplan.model.io.instance_from_json` run.
    """

    name: str
    objects: tuple[MortObject, ...]
    index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InstanceError(f"instance name: expected a non-empty string, got {self.name!r}")
        object.__setattr__(self, "objects", tuple(self.objects))
        if not self.objects or not all(isinstance(o, MortObject) for o in self.objects):
            raise InstanceError(f"instance {self.name!r}: expected one or more MortObjects")
        idx = {o.id: k for k, o in enumerate(self.objects)}
        if len(idx) != len(self.objects):
            dup = next(o.id for k, o in enumerate(self.objects) if idx[o.id] != k)
            raise InstanceError(f"instance {self.name!r}: duplicate object id {dup!r}")
        object.__setattr__(self, "index", idx)

    def __len__(self) -> int:
        return len(self.objects)

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(o.id for o in self.objects)

    def obj(self, object_id: str) -> MortObject:
        return self.objects[self.index[object_id]]


def infer_layout(instance: Instance) -> str:
    """``disjoint`` when the boxes bounding the start and the goal arrangements do not overlap.

    That is the paper's definition (the volume the start arrangement occupies does not
    intersect the one the goal arrangement occupies), with each volume taken as its
    axis-aligned bounding box; otherwise ``in-place``.
    """

    def box(loc: Loc) -> tuple[float, ...]:
        ps = [o.placed(loc) for o in instance.objects]
        return (
            min(p.bounds[0] for p in ps),
            min(p.bounds[1] for p in ps),
            min(p.bottom for p in ps),
            max(p.bounds[2] for p in ps),
            max(p.bounds[3] for p in ps),
            max(p.top for p in ps),
        )

    s, g = box(Loc.START), box(Loc.GOAL)
    overlaps = all(min(s[k + 3], g[k + 3]) - max(s[k], g[k]) > 1e-9 for k in range(3))
    return "in-place" if overlaps else "disjoint"
