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

from ..errors import InstanceError, PlanFormatError
from .geometry import EPS, Placed, Pose, Shape, candidate_pairs, collides, on_table, polygon_area, rests_on
from .instance import Instance, Loc, MortObject
from .plan import PLAN_FORMAT, Move, PlanResult, Status

INSTANCE_FORMAT = "mort-instance/1"
_OBJECT_KEYS = {"id", "size", "footprint", "height", "start", "goal"}


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _show(x: Any) -> str:
    s = json.dumps(x) if not isinstance(x, float) or math.isfinite(x) else repr(x)
    return s if len(s) <= 60 else s[:57] + "..."


def _read_json(path: str | os.PathLike[str], err: type[Exception]) -> Any:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise err(f"{p}: no such file") from None
    except IsADirectoryError:
        raise err(f"{p}: is a directory, expected a JSON file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise err(f"{p}: cannot read: {e}") from None
    try:
        return json.loads(text, parse_constant=lambda c: float(c))
    except json.JSONDecodeError as e:
        raise err(f"{p}: not JSON: {e.msg} at line {e.lineno}, column {e.colno}") from None


def _pose(val: Any, where: str) -> Pose:
    if not isinstance(val, list) or len(val) not in (3, 4) or not all(_number(v) for v in val):
        raise InstanceError(f"{where}: expected [x, y, z, yaw] (3 or 4 finite numbers), got {_show(val)}")
    return Pose(*(float(v) for v in val))


def _shape(o: dict[str, Any], where: str) -> Shape:
    has_size, has_fp = "size" in o, "footprint" in o
    if has_size == has_fp:
        raise InstanceError(f"{where}: expected exactly one of 'size' or 'footprint' + 'height'")
    if has_size:
        if "height" in o:
            raise InstanceError(f"{where}.height: only polygon objects ('footprint') have a height")
        size = o["size"]
        if not isinstance(size, list) or len(size) != 3 or not all(_number(v) and v > 0 for v in size):
            raise InstanceError(f"{where}.size: expected 3 positive numbers, got {_show(size)}")
        return Shape.make_box(*(float(v) for v in size))
    fp, h = o["footprint"], o.get("height")
    if (
        not isinstance(fp, list)
        or len(fp) < 3
        or not all(isinstance(p, list) and len(p) == 2 and all(_number(v) for v in p) for p in fp)
    ):
        raise InstanceError(f"{where}.footprint: expected a list of 3 or more [x, y] points, got {_show(fp)}")
    if not _number(h) or h <= 0:
        raise InstanceError(f"{where}.height: expected a positive number, got {_show(h)}")
    pts = tuple((float(x), float(y)) for x, y in fp)
    from shapely.geometry import Polygon

    if not Polygon(pts).is_valid or abs(polygon_area(pts)) <= EPS:
        raise InstanceError(f"{where}.footprint: expected a simple polygon with positive area, got {_show(fp)}")
    return Shape.make_prism(pts, float(h))


def instance_from_json(data: Any, source: str = "<instance>") -> Instance:
    """Build an :class:`Instance` from parsed JSON, refusing anything malformed."""
    if not isinstance(data, dict):
        raise InstanceError(f"{source}: expected a JSON object at the top level, got {type(data).__name__}")
    fmt = data.get("format")
    if fmt != INSTANCE_FORMAT:
        raise InstanceError(f"{source}: format: expected {INSTANCE_FORMAT!r}, got {_show(fmt)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise InstanceError(f"{source}: name: expected a non-empty string, got {_show(name)}")
    objs = data.get("objects")
    if not isinstance(objs, list) or not objs:
        raise InstanceError(f"{source}: objects: expected a non-empty list, got {_show(objs)}")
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
            raise InstanceError(f"{where}.id: expected a non-empty string, got {_show(oid)}")
        where = f"{where} ({oid!r})"
        if oid in seen:
            raise InstanceError(f"{where}.id: duplicate id, also objects[{seen[oid]}]")
        seen[oid] = k
        unknown = set(o) - _OBJECT_KEYS
        if unknown:
            raise InstanceError(f"{where}: unexpected field(s) {sorted(unknown)}")
        for key in ("start", "goal"):
            if key not in o:
                raise InstanceError(f"{where}.{key}: missing")
        shape = _shape(o, where)
        built.append(MortObject(oid, shape, _pose(o["start"], f"{where}.start"), _pose(o["goal"], f"{where}.goal")))
    inst = Instance(name, tuple(built))
    check_arrangements(inst, source)
    return inst


def check_arrangements(inst: Instance, source: str = "<instance>") -> None:
    """Refuse start or goal arrangements with collisions, sinking or floating objects."""
    for loc in (Loc.START, Loc.GOAL):
        placed = [o.placed(loc) for o in inst.objects]
        check_arrangement(inst, placed, f"{source}: {loc.value} arrangement")


def check_arrangement(inst: Instance, placed: list[Placed], where: str) -> None:
    """Refuse one arrangement (poses in object order) that is not well-formed."""
    objs = inst.objects
    supported = [on_table(p) for p in placed]
    for k, p in enumerate(placed):
        if p.bottom < -EPS:
            raise InstanceError(
                f"{where}: objects[{k}] ({objs[k].id!r}) sinks into the table (bottom at z = {p.bottom:g})"
            )
    for i, j in candidate_pairs(placed, placed):
        if i < j and collides(placed[i], placed[j]):
            raise InstanceError(
                f"{where}: objects[{i}] ({objs[i].id!r}) collides with objects[{j}] ({objs[j].id!r})"
            )
        if i != j and rests_on(placed[i], placed[j]):
            supported[i] = True
    for k, ok in enumerate(supported):
        if not ok:
            raise InstanceError(
                f"{where}: objects[{k}] ({objs[k].id!r}) floats: its bottom (z = {placed[k].bottom:g}) "
                "is neither on the table nor on another object"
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


def write_json_atomic(path: str | os.PathLike[str], data: Any) -> None:
    """Write JSON so that a reader never sees a half-written file."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=None, separators=(", ", ": "))
            f.write("\n")
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_instance(inst: Instance, path: str | os.PathLike[str]) -> None:
    write_json_atomic(path, instance_to_json(inst))


def save_plan(result: PlanResult, path: str | os.PathLike[str]) -> None:
    write_json_atomic(path, result.to_json())


def plan_from_json(data: Any, source: str = "<plan>") -> PlanResult:
    """Build a :class:`PlanResult` from parsed mort-plan/1 JSON, refusing anything malformed."""
    if not isinstance(data, dict):
        raise PlanFormatError(f"{source}: expected a JSON object at the top level, got {type(data).__name__}")
    if data.get("format") != PLAN_FORMAT:
        raise PlanFormatError(f"{source}: format: expected {PLAN_FORMAT!r}, got {_show(data.get('format'))}")
    for key in ("instance", "planner"):
        if not isinstance(data.get(key), str):
            raise PlanFormatError(f"{source}: {key}: expected a string, got {_show(data.get(key))}")
    try:
        status = Status(data.get("status"))
    except ValueError:
        raise PlanFormatError(
            f"{source}: status: expected one of {[s.value for s in Status]}, got {_show(data.get('status'))}"
        ) from None
    moves_in = data.get("moves")
    if not isinstance(moves_in, list):
        raise PlanFormatError(f"{source}: moves: expected a list, got {_show(moves_in)}")
    moves = []
    locs = {loc.value: loc for loc in Loc}
    for k, m in enumerate(moves_in):
        where = f"{source}: moves[{k}]"
        if not isinstance(m, dict) or set(m) != {"object", "from", "to"}:
            raise PlanFormatError(f"{where}: expected {{\"object\", \"from\", \"to\"}}, got {_show(m)}")
        if not isinstance(m["object"], str):
            raise PlanFormatError(f"{where}.object: expected a string, got {_show(m['object'])}")
        for key in ("from", "to"):
            if m[key] not in locs:
                raise PlanFormatError(f"{where}.{key}: expected one of start, goal, buffer, got {_show(m[key])}")
        moves.append(Move(m["object"], locs[m["from"]], locs[m["to"]]))
    stats = data.get("stats", {})
    if not isinstance(stats, dict):
        raise PlanFormatError(f"{source}: stats: expected a JSON object, got {_show(stats)}")
    return PlanResult(data["instance"], data["planner"], status, tuple(moves), dict(stats))


def load_plan(path: str | os.PathLike[str]) -> PlanResult:
    """Read a mort-plan/1 JSON file (well-formedness only; legality is the validator's job)."""
    return plan_from_json(_read_json(path, PlanFormatError), str(path))
