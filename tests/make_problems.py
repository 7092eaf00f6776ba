"""(Re)generate the bundled suite: ``problems/*.json``, ``problems/optimal.json`` and the package copy.

    python tests/make_problems.py

Hand-built instances are defined here; the others come from the seeded generators.
``problems/optimal.json`` maps each instance name to its fewest moves, found by the
exhaustive BFS of ``tests/bfs.py`` (n <= 9 keeps it to well under a second each).
``tests/test_problems.py`` keeps the files, the table and the package copy in agreement.
"""

from __future__ import annotations

import json
import math
import shutil
import sys
from pathlib import Path

from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, MortObject
from mortplan.model.io import check_arrangements, save_instance

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBLEMS = ROOT / "problems"
PACKAGE_PROBLEMS = ROOT / "mortplan" / "data" / "problems"
#: the instance the package ships (the CLI's built-in data for the README quick start)
PACKAGED = ("pyramid2d-m3-in-place-s1",)
#: (scenario, size, layout, seed) of the generated members
GENERATED = (
    ("pyramid2d", 2, "in-place", 0),
    ("pyramid2d", 3, "in-place", 1),
    ("pyramid2d", 3, "disjoint", 1),
    ("pyramid3d", 2, "in-place", 0),
    ("pyramid3d", 2, "disjoint", 1),
    ("random-pile", 6, "in-place", 0),
    ("random-pile", 8, "disjoint", 3),
    ("random-pile", 9, "in-place", 2),
)


def _box(sx: float, sy: float, sz: float) -> Shape:
    return Shape.make_box(float(sx), float(sy), float(sz))


CUBE = _box(1, 1, 1)


def _obj(oid: str, start: tuple[float, ...], goal: tuple[float, ...], shape: Shape = CUBE) -> MortObject:
    """Floats throughout, so that each file is exactly what loading and saving it again writes."""
    return MortObject(oid, shape, Pose(*map(float, start)), Pose(*map(float, goal)))


def hand_built() -> list[Instance]:
    """The hand-built members, each a situation the paper's ILP, read literally, gets wrong or
    that exercises a part of the format."""
    pillar, plank = _box(1, 1, 2), _box(3, 1, 0.5)
    ell = Shape.make_prism(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)), 1)
    tri = Shape.make_prism(((0, 0), (1.5, 0), (0, 1.5)), 0.5)
    out = [
        # a tower a, b, c reversed onto itself; b keeps its pose but must still move (a is under it): 6
        Instance(
            "tower3-reversed",
            (
                _obj("a", (0, 0, 0.5), (0, 0, 2.5)),
                _obj("b", (0, 0, 1.5), (0, 0, 1.5)),
                _obj("c", (0, 0, 2.5), (0, 0, 0.5)),
            ),
        ),
        # two cubes trade places side by side: one waits in the buffer: 3
        Instance("swap2", (_obj("a", (0, 0, 0.5), (2, 0, 0.5)), _obj("b", (2, 0, 0.5), (0, 0, 0.5)))),
        # a plank on a pillar overhangs cube a two layers up (a gap of 1 between them); both stay,
        # but a cannot be picked from under the plank: plank off, a, plank back: 3
        Instance(
            "overhang-two-up",
            (
                _obj("q", (2, 0, 1), (2, 0, 1), pillar),
                _obj("p", (2, 0, 2.25), (2, 0, 2.25), plank),
                _obj("a", (0.5, 0, 0.5), (5, 0, 0.5)),
            ),
        ),
        # the plank's goal overhangs the start of j, which must leave first: 2
        Instance(
            "overhang-covers-start",
            (
                _obj("q", (2, 0, 1), (2, 0, 1), pillar),
                _obj("p", (2, 4, 0.25), (2, 0, 2.25), plank),
                _obj("j", (0.5, 0, 0.5), (5, 0, 0.5)),
            ),
        ),
        # a base that stays (settled, no move) under two cubes that trade places: 3
        Instance(
            "stays-base-swap",
            (
                _obj("base", (0, 0, 0.5), (0, 0, 0.5), _box(2, 1, 1)),
                _obj("x", (-0.5, 0, 1.5), (0.5, 0, 1.5)),
                _obj("y", (0.5, 0, 1.5), (-0.5, 0, 1.5)),
            ),
        ),
        # polygon prisms and turned boxes: an L carries a turned cube; the L turns a quarter and moves
        # away, the cube lands where the L stood, a triangle that stays is in nobody's way, and a
        # flat box ends on the L's new corner cell
        Instance(
            "prisms-turned",
            (
                _obj("ell", (0, 0, 0.5), (5, 0, 0.5, math.pi / 2), ell),
                _obj("c", (0.5, 0.5, 1.5, math.pi / 6), (0.5, 0.5, 0.5, math.pi / 6)),
                _obj("tri", (0, 3, 0.25), (0, 3, 0.25), tri),
                _obj("flat", (2.5, 3, 0.25, 0.3), (4.5, 0.5, 1.25), _box(0.8, 0.8, 0.5)),
            ),
        ),
    ]
    for inst in out:
        check_arrangements(inst, inst.name)
    return out


def generated() -> list[Instance]:
    from mortplan.scenarios import pyramid2d, pyramid3d, random_pile

    make = {"pyramid2d": pyramid2d, "pyramid3d": pyramid3d, "random-pile": random_pile}
    return [make[kind](size, layout, seed) for kind, size, layout, seed in GENERATED]


def suite() -> list[Instance]:
    return hand_built() + generated()


def optima(instances: list[Instance]) -> dict[str, int]:
    if str(HERE) not in sys.path:  # run as a script: the BFS lives beside this file
        sys.path.insert(0, str(HERE))
    from bfs import optimum

    out = {}
    for inst in instances:
        res = optimum(inst)
        if res is None:
            raise SystemExit(f"{inst.name}: no plan exists; the bundled suite holds solvable instances only")
        out[inst.name] = res[0]
    return out


def main() -> None:
    instances = suite()
    PROBLEMS.mkdir(exist_ok=True)
    for old in PROBLEMS.glob("*.json"):
        old.unlink()
    for inst in instances:
        save_instance(inst, PROBLEMS / f"{inst.name}.json")
    table = optima(instances)
    (PROBLEMS / "optimal.json").write_text(json.dumps(table, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    PACKAGE_PROBLEMS.mkdir(parents=True, exist_ok=True)
    for name in PACKAGED:
        shutil.copyfile(PROBLEMS / f"{name}.json", PACKAGE_PROBLEMS / f"{name}.json")
    for inst in instances:
        print(f"{inst.name:32s} {len(inst):2d} objects, optimum {table[inst.name]}")


if __name__ == "__main__":
    main()
