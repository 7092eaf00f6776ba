"""Cross-validation of the static checker against pybullet, side by side in one run.

The arrangements are the ones planners ask about, drawn from seeded random piles:

* ``removal``: a random pile (start or goal side of an in-place instance) after a
  random number of legal removals from the top (the prefixes of a plan's first half);
* ``walk``: an in-place random-pile instance after a random walk of legal moves of the
  rules engine (start and goal objects mixed, as in the middle of a plan);
* ``supported``: a random pile with a random subset of cubes taken away, and then
  every cube that no longer rests on anything (the hard cases: an overhang loses its
  counterweight or one of its supports);
* ``subset``: a random pile with a random subset of cubes taken away, floating cubes
  included (the easy unstable cases);
* ``mixed``: boxes of several sizes and yaws and convex polygon prisms, each dropped
  where its own center lies over what it lands on (loads from above ignored, so some
  piles are unstable), then thinned like ``removal`` or ``supported``;
* ``leaning``: the paper's Fig. 3 situation with random sizes and offsets: two blocks on
  two bases lean towards each other and touch face to face (side contacts), sometimes
  with a block added on top or one of the four taken away.

Run ``python -m mortplan.benchmarks.physics_crossval -n 1000 -o results/crossval.json``; it prints
a summary and writes every number (and every disagreement) to the JSON file.
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from ..model.geometry import Placed, Pose, Shape, footprints_overlap, is_above, on_table, rests_on
from ..model.instance import Instance, Loc

FAMILIES = (
    ("removal", 0.23),
    ("walk", 0.18),
    ("supported", 0.23),
    ("subset", 0.08),
    ("mixed", 0.18),
    ("leaning", 0.1),
)


@dataclass(frozen=True)
class Sample:
    """One arrangement to judge, with where it came from."""

    family: str
    source: str
    placed: tuple[Placed, ...]


def _top_removals(placed: list[Placed], k: int, rng: random.Random) -> list[Placed]:
    """Remove ``k`` objects one by one, each with nothing above it (a legal removal order)."""
    left = list(placed)
    for _ in range(min(k, len(left) - 1)):
        free = [i for i, p in enumerate(left) if not any(j != i and is_above(q, p) for j, q in enumerate(left))]
        left.pop(rng.choice(free))
    return left


def _supported(placed: list[Placed]) -> list[Placed]:
    """Drop, repeatedly, every object that is neither on the table nor resting on another."""
    left = list(placed)
    while True:
        keep = [p for p in left if on_table(p) or any(q is not p and rests_on(p, q) for q in left)]
        if len(keep) == len(left):
            return left
        left = keep


def _walk(instance: Instance, steps: int, rng: random.Random) -> list[Placed]:
    """The table after a random walk of ``steps`` legal moves (goal moves preferred)."""
    from ..graphs import dependencies
    from ..rules import apply_move

    deps = dependencies(instance)
    state = deps.initial_locs()
    for _ in range(steps):
        move = random_move(deps, state, rng)
        if move is None:
            break
        state = apply_move(state, *move)
    return [o.placed(loc) for o, loc in zip(instance.objects, state) if loc is not Loc.BUFFER]


def random_move(deps, state: tuple[Loc, ...], rng: random.Random) -> tuple[int, Loc] | None:
    """A random legal move ``(object, destination)`` from ``state`` (goal moves preferred), or None."""
    from ..rules import move_error

    legal = [
        (i, dst)
        for i in range(len(state))
        for dst in (Loc.GOAL, Loc.BUFFER)
        if dst is not state[i] and move_error(deps, state, i, state[i], dst) is None
    ]
    if not legal:
        return None
    to_goal = [m for m in legal if m[1] is Loc.GOAL]
    return rng.choice(to_goal if to_goal and rng.random() < 0.6 else legal)


_BOXES = ((1.0, 1.0, 1.0), (2.0, 1.0, 0.5), (1.5, 1.0, 1.0), (0.8, 0.8, 0.5), (3.0, 0.6, 0.4))
_PRISMS = (
    ((0.0, 0.0), (1.2, 0.0), (0.0, 1.2)),
    ((0.5, 0.0), (0.25, 0.433), (-0.25, 0.433), (-0.5, 0.0), (-0.25, -0.433), (0.25, -0.433)),
    ((-0.9, -0.3), (0.9, -0.3), (0.4, 0.4), (-0.4, 0.4)),
)


def _center_supported(p: Placed, below: list[Placed]) -> bool:
    """p's own centroid lies inside the convex hull of where it touches what it rests on."""
    from ..physics.contacts import _hull, footprint_overlap
    from ..physics.static import centroid

    if on_table(p):
        return True
    hull = _hull([xy for q in below if rests_on(p, q) for xy in footprint_overlap(p, q)])
    cx, cy, _ = centroid(p)
    return len(hull) >= 3 and all(
        (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]) > 1e-9 for a, b in zip(hull, hull[1:] + hull[:1])
    )


def _mixed_pile(n: int, rng: random.Random) -> list[Placed]:
    """Boxes and convex prisms of several sizes and yaws, each dropped where its center is supported."""
    region = 1.0 + 0.6 * math.sqrt(n)
    placed: list[Placed] = []
    for _ in range(n):
        if rng.random() < 0.3:
            sh = Shape.make_prism(rng.choice(_PRISMS), rng.choice((0.4, 0.6)))
        else:
            sh = Shape.make_box(*rng.choice(_BOXES))
        for _ in range(50):
            yaw = rng.choice((0.0, 0.0, math.pi / 2, math.pi / 6, round(rng.uniform(0, math.pi), 4)))
            x, y = round(rng.uniform(0, region), 4), round(rng.uniform(0, region), 4)
            probe = Placed(sh, Pose(x, y, sh.height / 2, yaw))
            top = max((p.top for p in placed if footprints_overlap(probe, p)), default=0.0)
            new = Placed(sh, Pose(x, y, top + sh.height / 2, yaw))
            if _center_supported(new, placed):
                placed.append(new)
                break
    return placed


def _q(x: float) -> float:
    """Round to a multiple of 1/64, so that faces meant to touch touch exactly."""
    return round(x * 64) / 64


def _leaning(rng: random.Random) -> tuple[list[Placed], str]:
    """Two bases, two blocks leaning over their inner edges by eL, eR and touching face to face."""
    e_l, e_r = _q(rng.uniform(-0.3, 0.45)), _q(rng.uniform(-0.3, 0.45))
    h_l, h_r = rng.choice((0.5, 1.0, 1.5)), rng.choice((0.5, 1.0, 1.5))
    x_l, x_r = _q(rng.uniform(-0.3, 0.3)), _q(rng.uniform(-0.3, 0.3))
    base = Shape.make_box(1.0, 1.0, 1.0)
    y_l = 0.5 + e_l  # the left block's center lies e_l past its base's edge at y = 0.5
    y_r = y_l + 1.0  # faces touch at y_l + 0.5
    y_rb = y_r + e_r + 0.5
    placed = [
        Placed(base, Pose(0.0, 0.0, 0.5)),
        Placed(base, Pose(0.0, y_rb, 0.5)),
        Placed(Shape.make_box(1.0, 1.0, h_l), Pose(x_l, y_l, 1.0 + h_l / 2)),
        Placed(Shape.make_box(1.0, 1.0, h_r), Pose(x_r, y_r, 1.0 + h_r / 2)),
    ]
    what = f"leaning e=({e_l},{e_r}) h=({h_l},{h_r})"
    u = rng.random()
    if u < 0.3:
        k = rng.randrange(4)
        placed.pop(k)
        what += f" without {k}"
    elif u < 0.6:
        k = rng.choice((2, 3))
        top = placed[k]
        dy = _q(rng.uniform(-0.5, 0.5))
        probe = Placed(base, Pose(top.pose.x, top.pose.y + dy, 0.5))
        z = max(p.top for p in placed if footprints_overlap(probe, p))  # dropped: lands on the higher one
        placed.append(Placed(base, Pose(top.pose.x, top.pose.y + dy, z + 0.5)))
        what += f" +cube over {k} at {dy}"
    return placed, what


def arrangements(count: int, seed: int = 0, sizes: tuple[int, int] = (5, 40)) -> list[Sample]:
    """``count`` seeded arrangements, mixed over :data:`FAMILIES` (deterministic).

    They are drawn from ``max(4, count // 20)`` random piles of ``sizes`` cubes (and
    mixed piles of 3 to 16 objects).
    """
    from ..scenarios import random_pile

    rng = random.Random(f"crossval-{seed}")
    pool_size = max(4, count // 20)
    pool = [random_pile(rng.randint(*sizes), "in-place", 1000 * seed + k) for k in range(pool_size)]
    names, weights = zip(*FAMILIES)
    out = []
    for _ in range(count):
        family = rng.choices(names, weights)[0]
        inst = rng.choice(pool)
        side = rng.choice(("start", "goal"))
        pile = [o.at_start if side == "start" else o.at_goal for o in inst.objects]
        n = len(pile)
        if family == "removal":
            k = rng.randint(1, n - 1)
            placed, source = _top_removals(pile, k, rng), f"{inst.name}:{side}:remove{k}"
        elif family == "walk":
            k = rng.randint(1, 2 * n)
            placed, source = _walk(inst, k, rng), f"{inst.name}:walk{k}"
        elif family in ("subset", "supported"):
            p = rng.uniform(0.05, 0.5)
            placed = [q for q in pile if rng.random() >= p]
            if family == "supported":
                placed = _supported(placed)
            placed = placed or pile[:1]
            source = f"{inst.name}:{side}:{family}{p:.2f}"
        elif family == "leaning":
            placed, source = _leaning(rng)
        else:
            m = rng.randint(3, 16)
            pile = _mixed_pile(m, rng)
            if rng.random() < 0.5:
                k = rng.randint(0, len(pile) - 1)
                placed, source = _top_removals(pile, k, rng), f"mixed{m}:remove{k}"
            else:
                p = rng.uniform(0.0, 0.4)
                placed = _supported([q for q in pile if rng.random() >= p]) or pile[:1]
                source = f"mixed{m}:supported{p:.2f}"
        out.append(Sample(family, source, tuple(placed)))
    return out


def _summary_times(ts: Sequence[float]) -> dict[str, float]:
    return {"mean_ms": 1000 * statistics.fmean(ts), "median_ms": 1000 * statistics.median(ts), "total_s": sum(ts)}


def run(
    count: int, seed: int = 0, progress: bool = False, sizes: tuple[int, int] = (5, 40), tilt: float = 0.0
) -> dict:
    """Judge ``count`` arrangements with both checkers; every number the report needs.

    At a positive ``tilt`` both ask the tilted question: the LP over its circumscribing
    gravities, pybullet in each of the eight directions (docs/physics.md, "Tilt margin").
    """
    from ..physics.bullet import BulletChecker
    from ..physics.contacts import contacts
    from ..physics.static import StaticChecker

    samples = arrangements(count, seed, sizes)
    static, with_margin = StaticChecker(tilt=tilt), StaticChecker(margin=True, tilt=tilt)
    rows = []
    with BulletChecker(tilt=tilt) as bullet:
        for k, s in enumerate(samples):
            t0 = time.perf_counter()
            sv = static.check_placed(s.placed)
            t1 = time.perf_counter()
            mv = with_margin.check_placed(s.placed)
            t2 = time.perf_counter()
            bv = bullet.check_placed(s.placed)
            t3 = time.perf_counter()
            rows.append(
                {
                    "index": k,
                    "family": s.family,
                    "source": s.source,
                    "objects": len(s.placed),
                    "static": sv.stable,
                    "pybullet": bv.stable,
                    "drift": bv.max_drift,
                    "margin": round(mv.margin or 0.0, 6),
                    "side_contacts": any(c.side for c in contacts(s.placed)),
                    "static_s": t1 - t0,
                    "margin_s": t2 - t1,
                    "pybullet_s": t3 - t2,
                }
            )
            if progress and (k + 1) % 50 == 0:
                print(f"{k + 1}/{count}", file=sys.stderr, flush=True)
    return {**report(rows, seed), "tilt": tilt}


def report(rows: list[dict], seed: int) -> dict:
    """Aggregate per-arrangement rows into the benchmark's numbers."""
    from ..physics.bullet import DRIFT_FRACTION, DURATION, SOLVER_ITERATIONS, TIME_STEP
    from ..physics.static import MU, SHRINK

    def agree(rs: list[dict]) -> float:
        return sum(r["static"] == r["pybullet"] for r in rs) / len(rs) if rs else math.nan

    confusion = {
        f"static_{a}_pybullet_{b}": sum(
            (r["static"] is (a == "stable")) and (r["pybullet"] is (b == "stable")) for r in rows
        )
        for a in ("stable", "unstable")
        for b in ("stable", "unstable")
    }
    families = {}
    for fam, _ in FAMILIES:
        rs = [r for r in rows if r["family"] == fam]
        families[fam] = {
            "count": len(rs),
            "pybullet_unstable": sum(not r["pybullet"] for r in rs),
            "agreement": agree(rs),
        }
    st = [r["static_s"] for r in rows]
    pt = [r["pybullet_s"] for r in rows]
    buckets = {}
    for lo, hi in ((0.0, 0.02), (0.02, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 1.01)):
        rs = [r for r in rows if r["static"] and lo <= r["margin"] < hi and not r["side_contacts"]]
        buckets[f"[{lo}, {min(hi, 1.0)})"] = {"count": len(rs), "pybullet_unstable": sum(not r["pybullet"] for r in rs)}
    policies = {}
    for tau in (0.0, 0.02, 0.05, 0.1, 0.2, 0.5):
        # the combined checker's rule (combined.py): side contacts -> pybullet; else static "unstable"
        # trusted, static "stable" trusted at margin >= tau
        asked = [r["side_contacts"] or (r["static"] and r["margin"] < tau) for r in rows]
        verdict = [r["pybullet"] if a else r["static"] for r, a in zip(rows, asked)]
        times = [r["margin_s"] + (r["pybullet_s"] if a else 0.0) for r, a in zip(rows, asked)]
        policies[str(tau)] = {
            "agreement": sum(v == r["pybullet"] for v, r in zip(verdict, rows)) / len(rows),
            "pybullet_share": sum(asked) / len(rows),
            "mean_ms": 1000 * statistics.fmean(times),
        }
    stable_drifts = [r["drift"] for r in rows if r["pybullet"]]
    return {
        "seed": seed,
        "arrangements": len(rows),
        "parameters": {
            "mu": MU,
            "static_shrink": SHRINK,
            "time_step": TIME_STEP,
            "solver_iterations": SOLVER_ITERATIONS,
            "duration_s": DURATION,
            "drift_fraction": DRIFT_FRACTION,
        },
        "pybullet_unstable": sum(not r["pybullet"] for r in rows),
        "agreement": agree(rows),
        "confusion": confusion,
        "families": families,
        "time": {
            "static": _summary_times(st),
            "static_with_margin": _summary_times([r["margin_s"] for r in rows]),
            "pybullet": _summary_times(pt),
            "speedup_mean": statistics.fmean(pt) / statistics.fmean(st),
        },
        "static_stable_by_margin": buckets,
        "combined_by_trust_margin": policies,
        "with_side_contacts": {
            "count": sum(r["side_contacts"] for r in rows),
            "agreement": agree([r for r in rows if r["side_contacts"]]),
        },
        "max_drift_when_stable": max(stable_drifts, default=0.0),
        "disagreements": [
            {k: v for k, v in r.items() if not k.endswith("_s")} for r in rows if r["static"] != r["pybullet"]
        ],
        "rows": rows,
    }


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m mortplan.benchmarks.physics_crossval", description=__doc__.splitlines()[0]
    )
    ap.add_argument("-n", "--arrangements", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tilt", type=float, default=0.0, help="degrees; both checkers ask the tilted question")
    ap.add_argument("--max-objects", type=int, default=40, help="largest random pile the arrangements come from")
    ap.add_argument("-o", "--output", help="JSON file to write")
    args = ap.parse_args(argv)
    res = run(args.arrangements, args.seed, progress=True, sizes=(5, args.max_objects), tilt=args.tilt)
    t = res["time"]
    print(
        f"{res['arrangements']} arrangements ({res['pybullet_unstable']} unstable in pybullet): "
        f"agreement {100 * res['agreement']:.2f} %, static {t['static']['mean_ms']:.2f} ms, "
        f"pybullet {t['pybullet']['mean_ms']:.2f} ms per arrangement ({t['speedup_mean']:.1f}x)"
    )
    if args.output:
        from pathlib import Path

        from ..model.io import write_json_atomic

        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(args.output, res)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
