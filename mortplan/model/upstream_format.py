"""Reader for the original paper code's instance text format, so its published piles run as they are.

One instance is a pair of files ``start_<n>_<k>.txt`` and ``goal_<n>_<k>.txt`` (``n`` objects,
instance number ``k``). Each non-empty line is one object, ``id: x, y, z``: the center of an
axis-aligned cube of side 0.6, e.g. ``0: 0.796532, 0.143342, 0.3``. Both files must list the
same ids. Values are kept exactly as written (no snapping), and the instance goes through the
same arrangement checks as a JSON instance.

The instance is named ``upstream-rp<n>-<k>-inplace`` or ``upstream-rp<n>-<k>-disjoint``, the
layout read off the geometry (see :func:`mortplan.model.instance.infer_layout`).
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import InstanceError
from .geometry import Pose, Shape
from .instance import Instance, MortObject, infer_layout
from .io import check_arrangements

#: side of the paper code's cubes
CUBE_SIDE = 0.6
_PAIR = re.compile(r"^start_(\d+)_(\d+)\.txt$")
_LINE = re.compile(r"^\s*([^:\s][^:]*?)\s*:\s*(.*?)\s*$")


def read_poses(path: str | Path) -> dict[str, Pose]:
    """Read one ``start_*.txt`` or ``goal_*.txt`` file: object id -> cube center."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InstanceError(f"{p}: cannot read: {e}") from None
    poses: dict[str, Pose] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        where = f"{p}: line {lineno}"
        m = _LINE.match(line)
        if m is None:
            raise InstanceError(f"{where}: expected 'id: x, y, z', got {line.strip()[:60]!r}")
        oid, rest = m.group(1), m.group(2)
        parts = [s.strip() for s in rest.split(",")]
        try:
            x, y, z = (float(s) for s in parts)
        except ValueError:
            raise InstanceError(f"{where} (object {oid!r}): expected 3 numbers 'x, y, z', got {rest[:60]!r}") from None
        if oid in poses:
            raise InstanceError(f"{where}: duplicate object id {oid!r}")
        poses[oid] = Pose(x, y, z)
    if not poses:
        raise InstanceError(f"{p}: no objects (expected one 'id: x, y, z' line per object)")
    return poses


def read_pair(start_path: str | Path, goal_path: str | Path, name: str | None = None) -> Instance:
    """Build a checked :class:`Instance` from a start file and a goal file."""

    start, goal = read_poses(start_path), read_poses(goal_path)
    if set(start) != set(goal):
        only_s, only_g = sorted(set(start) - set(goal)), sorted(set(goal) - set(start))
        raise InstanceError(
            f"{start_path} / {goal_path}: the files list different objects "
            f"(only in start: {only_s[:5]}, only in goal: {only_g[:5]})"
        )
    shape = Shape.make_box(CUBE_SIDE, CUBE_SIDE, CUBE_SIDE)
    objs = tuple(MortObject(oid, shape, start[oid], goal[oid]) for oid in start)
    m = _PAIR.match(Path(start_path).name)
    provisional = Instance(name or "upstream", objs)
    if name is None:
        tag = infer_layout(provisional).replace("-", "")
        n, k = (m.group(1), m.group(2)) if m else (str(len(objs)), "0")
        provisional = Instance(f"upstream-rp{n}-{k}-{tag}", objs)
    check_arrangements(provisional, f"{start_path} / {goal_path}")
    return provisional


def find_pairs(folder: str | Path) -> list[tuple[Path, Path]]:
    """Every ``start_<n>_<k>.txt`` in ``folder`` with its ``goal_<n>_<k>.txt``, sorted by (n, k)."""
    d = Path(folder)
    pairs = []
    for sp in d.iterdir():
        m = _PAIR.match(sp.name)
        if m is None:
            continue
        gp = d / f"goal_{m.group(1)}_{m.group(2)}.txt"
        if not gp.is_file():
            raise InstanceError(f"{sp}: no matching goal file {gp.name}")
        pairs.append(((int(m.group(1)), int(m.group(2))), sp, gp))
    for gp in d.glob("goal_*_*.txt"):
        if not (d / ("start_" + gp.name[len("goal_") :])).is_file():
            raise InstanceError(f"{gp}: no matching start file start_{gp.name[len('goal_') :]}")
    return [(sp, gp) for _, sp, gp in sorted(pairs)]
