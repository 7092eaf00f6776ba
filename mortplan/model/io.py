"""Load and save the two file formats (mort-instance/1, mort-plan/1), with full input checks.

Every refusal is an :class:`~mortplan.errors.InputError` whose one-line message says
where (file, object, field), what was expected and what was found.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from ..errors import InputError, InstanceError, PlanFormatError
from .geometry import EPS, Placed, Pose, Shape, candidate_pairs, collides, on_table, polygon_area, rests_on
from .instance import Instance, Loc, MortObject
from .plan import PLAN_FORMAT, Move, PlanResult, Status

INSTANCE_FORMAT = "mort-instance/1"
_OBJECT_KEYS = {"id", "size", "footprint", "height", "start", "goal"}


def _number(x: Any) -> bool:
    if not isinstance(x, (int, float)) or isinstance(x, bool):
        return False
    try:
        return math.isfinite(x)
    except OverflowError:  # an integer literal too large for a float
        return False


def _show(x: Any) -> str:
    """A value as the user wrote it (JSON spelling, NaN and Infinity included), cut at 60 characters."""
    s = json.dumps(x)
    return s if len(s) <= 60 else s[:57] + "..."


def _kind(x: Any) -> str:
    """The JSON name of a value's type, for "expected an object, got an array"."""
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "a boolean"
    return {dict: "an object", list: "an array", str: "a string"}.get(type(x), "a number")


def _want(d: dict[str, Any], key: str, where: str, expected: str) -> str:
    """The refusal text for field ``key`` of ``d``: says whether it was missing or what it held."""
    if key not in d:
        return f"{where}: missing, expected {expected}"
    return f"{where}: expected {expected}, got {_show(d[key])}"


def _read_json(path: str | os.PathLike[str], err: type[Exception]) -> Any:
    p, src = Path(path), str(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise err(f"{src}: no such file") from None
    except IsADirectoryError:
        raise err(f"{src}: is a directory, expected a JSON file") from None
    except UnicodeDecodeError as e:
        raise err(f"{src}: not JSON: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise err(f"{src}: cannot read: {e.strerror or e}") from None
    try:
        return json.loads(text, parse_constant=lambda c: float(c))
    except json.JSONDecodeError as e:
        raise err(f"{src}: not JSON: {e.msg} at line {e.lineno}, column {e.colno}") from None
    except ValueError as e:  # an integer literal with more digits than Python converts
        raise err(f"{src}: not JSON: {str(e).split(';')[0]}") from None
    except RecursionError:
        raise err(f"{src}: not JSON: nested too deeply") from None


def _pose(val: Any, where: str) -> Pose:
    if not isinstance(val, list) or len(val) not in (3, 4) or not all(_number(v) for v in val):
        raise InstanceError(f"{where}: expected [x, y, z, yaw] (3 or 4 finite numbers), got {_show(val)}")
    return Pose(*(float(v) for v in val))


def _shape(o: dict[str, Any], where: str) -> Shape:
    has_size, has_fp = "size" in o, "footprint" in o
    if has_size == has_fp:
        got = "both" if has_size else "neither"
        raise InstanceError(f"{where}: expected exactly one of 'size' (a box) or 'footprint' + 'height', got {got}")
    if has_size:
        if "height" in o:
            raise InstanceError(f"{where}.height: only polygon objects ('footprint') have a height")
        size = o["size"]
        if not isinstance(size, list) or len(size) != 3 or not all(_number(v) and v > 0 for v in size):
            raise InstanceError(f"{where}.size: expected 3 positive numbers, got {_show(size)}")
        if size[2] <= EPS or size[0] * size[1] <= EPS:
            # thinner than the tolerance, two objects could rest on each other (and "above" cycle)
            raise InstanceError(
                f"{where}.size: expected a height and a footprint area above EPS = {EPS:g}, got {_show(size)}"
            )
        return Shape.make_box(*(float(v) for v in size))
    fp, h = o["footprint"], o.get("height")
    if (
        not isinstance(fp, list)
        or len(fp) < 3
        or not all(isinstance(p, list) and len(p) == 2 and all(_number(v) for v in p) for p in fp)
    ):
        raise InstanceError(f"{where}.footprint: expected a list of 3 or more [x, y] points, got {_show(fp)}")
    if not _number(h) or h <= 0:
        raise InstanceError(_want(o, "height", f"{where}.height", "a positive number"))
    if h <= EPS:
        raise InstanceError(f"{where}.height: expected a height above EPS = {EPS:g}, got {_show(h)}")
    pts = tuple((float(x), float(y)) for x, y in fp)
    from shapely.geometry import Polygon

    if not Polygon(pts).is_valid or abs(polygon_area(pts)) <= EPS:
        raise InstanceError(f"{where}.footprint: expected a simple polygon with positive area, got {_show(fp)}")
    return Shape.make_prism(pts, float(h))


def instance_from_json(data: Any, source: str = "<instance>") -> Instance:
    """Build an :class:`Instance` from parsed JSON, refusing anything malformed."""
    if not isinstance(data, dict):
        raise InstanceError(f"{source}: expected a JSON object at the top level, got {_kind(data)}")
    if data.get("format") != INSTANCE_FORMAT:
        raise InstanceError(_want(data, "format", f"{source}: format", repr(INSTANCE_FORMAT)))
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise InstanceError(_want(data, "name", f"{source}: name", "a non-empty string"))
    objs = data.get("objects")
    if not isinstance(objs, list) or not objs:
        raise InstanceError(_want(data, "objects", f"{source}: objects", "a non-empty list"))
    extra = set(data) - {"format", "name", "objects", "meta"}
    if extra:
        raise InstanceError(f"{source}: unexpected top-level field(s) {sorted(extra)}")
    seen: dict[str, int] = {}
    built = []
    for k, o in enumerate(objs):
        where = f"{source}: objects[{k}]"
        if not isinstance(o, dict):
            raise InstanceError(f"{where}: expected a JSON object, got {_show(o)}")
        oid = o.get("id")
        if not isinstance(oid, str) or not oid:
            raise InstanceError(_want(o, "id", f"{where}.id", "a non-empty string"))
        where = f"{where} ({oid!r})"
        if oid in seen:
            raise InstanceError(f"{where}.id: duplicate id, already used by objects[{seen[oid]}]")
        seen[oid] = k
        unknown = set(o) - _OBJECT_KEYS
        if unknown:
            raise InstanceError(f"{where}: unexpected field(s) {sorted(unknown)}")
        for key in ("start", "goal"):
            if key not in o:
                raise InstanceError(f"{where}.{key}: missing, expected [x, y, z, yaw]")
        shape = _shape(o, where)
        built.append(MortObject(oid, shape, _pose(o["start"], f"{where}.start"), _pose(o["goal"], f"{where}.goal")))
    inst = Instance(name, tuple(built))
    check_arrangements(inst, source)
    return inst


def check_arrangements(inst: Instance, source: str = "<instance>") -> None:
    """Refuse start or goal arrangements with collisions, sinking or floating objects."""
    for loc in (Loc.START, Loc.GOAL):
        placed = [o.placed(loc) for o in inst.objects]
        check_arrangement(inst, placed, source, loc.value)


def check_arrangement(inst: Instance, placed: list[Placed], source: str, pose: str) -> None:
    """Refuse one arrangement (poses in object order; ``pose`` names them: start or goal) that is not well-formed.

    Messages read ``<source>: objects[k] ('id').<pose>: ...``; of a colliding pair the later object is named.
    """
    objs = inst.objects

    def where(k: int) -> str:
        return f"{source}: objects[{k}] ({objs[k].id!r}).{pose}"

    supported = [on_table(p) for p in placed]
    for k, p in enumerate(placed):
        if p.bottom <= -EPS:
            raise InstanceError(f"{where(k)}: sinks into the table: its bottom is at z = {p.bottom:g}, below 0")
    for i, j in sorted(candidate_pairs(placed, placed), key=lambda ij: (ij[1], ij[0])):
        if i < j and collides(placed[i], placed[j]):
            raise InstanceError(f"{where(j)}: collides with objects[{i}] ({objs[i].id!r}) at its {pose}")
        if i != j and rests_on(placed[i], placed[j]):
            supported[i] = True
    for k, ok in enumerate(supported):
        if not ok:
            raise InstanceError(
                f"{where(k)}: floats: its bottom (z = {placed[k].bottom:g}) is neither on the table nor on another object"
            )


def load_instance(path: str | os.PathLike[str]) -> Instance:
    """Read and check a mort-instance/1 JSON file."""
    return instance_from_json(_read_json(path, InstanceError), str(path))


def instance_to_json(inst: Instance) -> dict[str, Any]:
    objs = []
    for o in inst.objects:
        d: dict[str, Any] = {"id": o.id}
        if o.shape.box is not None:
            d["size"] = [o.shape.box[0], o.shape.box[1], o.shape.height]
        else:
            d["footprint"] = [list(p) for p in o.shape.footprint]
            d["height"] = o.shape.height
        d["start"] = o.start.as_list()
        d["goal"] = o.goal.as_list()
        objs.append(d)
    return {"format": INSTANCE_FORMAT, "name": inst.name, "objects": objs}


def _os_reason(e: OSError) -> str:
    """``Permission denied (out/plan.json)``: the system's reason and the path it concerns."""
    return f"{e.strerror} ({e.filename})" if e.strerror and e.filename else str(e)


def write_json_atomic(path: str | os.PathLike[str], data: Any) -> None:
    """Write JSON so that a reader never sees a half-written file."""
    write_text_atomic(path, json.dumps(data, indent=None, separators=(", ", ": ")) + "\n")


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write text so that a reader never sees a half-written file (PDDL problems, plan text)."""
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as e:  # an output path the user gave that cannot be written: bad usage
        raise InputError(f"{path}: cannot write: {_os_reason(e)}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, p)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise InputError(f"{path}: cannot write: {_os_reason(e)}") from None
        raise


def save_instance(inst: Instance, path: str | os.PathLike[str]) -> None:
    write_json_atomic(path, instance_to_json(inst))


def save_plan(result: PlanResult, path: str | os.PathLike[str]) -> None:
    write_json_atomic(path, result.to_json())


def plan_from_json(data: Any, source: str = "<plan>") -> PlanResult:
    """Build a :class:`PlanResult` from parsed mort-plan/1 JSON, refusing anything malformed."""
    if not isinstance(data, dict):
        raise PlanFormatError(f"{source}: expected a JSON object at the top level, got {_kind(data)}")
    if data.get("format") != PLAN_FORMAT:
        raise PlanFormatError(_want(data, "format", f"{source}: format", repr(PLAN_FORMAT)))
    # instance, planner and status are optional: a plan written by hand need not say them
    for key in ("instance", "planner"):
        if key in data and not isinstance(data[key], str):
            raise PlanFormatError(_want(data, key, f"{source}: {key}", "a string"))
    try:
        status = Status(data.get("status", Status.FEASIBLE.value))
    except ValueError:
        choices = ", ".join(s.value for s in Status)
        raise PlanFormatError(_want(data, "status", f"{source}: status", f"one of {choices}")) from None
    moves_in = data.get("moves")
    if not isinstance(moves_in, list):
        raise PlanFormatError(_want(data, "moves", f"{source}: moves", "a list"))
    moves = []
    locs = {loc.value: loc for loc in Loc}
    for k, m in enumerate(moves_in):
        where = f"{source}: moves[{k}]"
        if not isinstance(m, dict) or set(m) != {"object", "from", "to"}:
            raise PlanFormatError(f'{where}: expected {{"object", "from", "to"}}, got {_show(m)}')
        if not isinstance(m["object"], str):
            raise PlanFormatError(f"{where}.object: expected a string, got {_show(m['object'])}")
        for key in ("from", "to"):
            if not isinstance(m[key], str) or m[key] not in locs:
                raise PlanFormatError(f"{where}.{key}: expected one of start, goal, buffer, got {_show(m[key])}")
        moves.append(Move(m["object"], locs[m["from"]], locs[m["to"]]))
    stats = data.get("stats", {})
    if not isinstance(stats, dict):
        raise PlanFormatError(f"{source}: stats: expected a JSON object, got {_show(stats)}")
    return PlanResult(data.get("instance"), data.get("planner"), status, tuple(moves), dict(stats))


def load_plan(path: str | os.PathLike[str]) -> PlanResult:
    """Read a mort-plan/1 JSON file (well-formedness only; legality is the validator's job)."""
    return plan_from_json(_read_json(path, PlanFormatError), str(path))
