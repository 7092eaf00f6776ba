"""Local vs whole-pile pybullet on the arrangements plans pass through: agreement and seconds.

    python benchmarks/local_crossval.py INSTANCES \\
        --piles 1,2,3,4 --settings mortplan,pybullet-default --tilts 0,2 -o docs/results/local-crossval.json

Each *sample* is a pair (parent, child) of arrangements one move apart, where the parent
stands in whole-pile pybullet: exactly what the planners ask the local checker
(:mod:`mortplan.physics.local`), which is told that the parent stands and judges the child
on the move's frame. The referee judges the child on the whole pile. Samples come from

* ``plan``: the paper code's 40-object piles (``upstream-rp40-K-LAYOUT.json``), the
  arrangements of SIPP's plan without physics (optimal, fast, and a real plan: each move
  legal), every ``--stride``-th one;
* ``search``: the same piles, as a planner's schedule search meets them: from stable states of a
  random walk, legal successors the static LP does not call clearly stable (the ones the
  combined checker sends to pybullet; ``--search-steps``, ``--per-state``);
* ``knock``: random arrangements in which things fall: every ``--knock-stride``-th arrangement
  of the plan with one random object taken away, supports included;
* ``walk``: random piles of 40 cubes (``random_pile``, in place, seeds 900...), random legal
  moves from the start (goal moves preferred), each sampled child judged by both and entered
  only when the referee says it stands (as a planner's search).

For each simulator setting (:data:`~mortplan.physics.bullet.REFEREE_SETTINGS`) and tilt it
reports the agreement, every disagreement, and seconds per arrangement (median, p90) of both
modes. Time it on a quiet machine and note the load beside the numbers. The file is
rewritten after each pile, so a run cut short keeps what it measured.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from collections.abc import Iterator, Sequence
from functools import partial
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)

from mortplan.model.instance import Instance, Loc

State = tuple[Loc, ...]


def sipp_plan(inst: Instance) -> tuple:
    """SIPP's plan without physics (a real plan: every move legal, the fewest moves)."""
    from mortplan.api import solve

    return solve(inst, "sipp", stability="none", time_limit=60.0).moves


def plan_pairs(inst: Instance, moves, stride: int, _stands=None) -> Iterator[tuple[State, State, str]]:
    """(parent, child, label) along a plan, every ``stride``-th move (``_stands``: unused, as
    :func:`walk_pairs`'s)."""
    from mortplan.graphs import dependencies

    state = list(dependencies(inst).initial_locs())
    for k, m in enumerate(moves):
        parent = tuple(state)
        state[inst.index[m.object]] = m.dst
        if k % stride == 0:
            yield parent, tuple(state), f"move {k + 1}: {m}"


def knock_pairs(
    inst: Instance, moves, stride: int, rng: random.Random, _stands=None
) -> Iterator[tuple[State, State, str]]:
    """(parent, child, label): along a plan, every ``stride``-th arrangement with one random object
    taken away, supports included (no legal move; random arrangements in which things fall)."""
    for parent, _, label in plan_pairs(inst, moves, stride):
        on = [i for i, loc in enumerate(parent) if loc is not Loc.BUFFER]
        if on:
            i = rng.choice(on)
            child = tuple(Loc.BUFFER if j == i else loc for j, loc in enumerate(parent))
            yield parent, child, f"before {label}: {inst.objects[i].id} taken away"


def walk_pairs(inst: Instance, count: int, rng: random.Random, stands) -> Iterator[tuple[State, State, str]]:
    """(parent, child, label) of a random legal walk that enters only children that stand."""
    from mortplan.graphs import dependencies
    from mortplan.rules import apply_move
    from mortplan.scenarios.arrangements import random_move

    deps = dependencies(inst)
    state = deps.initial_locs()
    for k in range(count):
        move = random_move(deps, state, rng)
        if move is None:
            return
        i, dst = move
        child = apply_move(state, i, dst)
        yield state, child, f"step {k + 1}: {inst.objects[i].id} -> {dst.value}"
        if stands(child):
            state = child


def search_pairs(
    inst: Instance, steps: int, rng: random.Random, per_state: int, stands
) -> Iterator[tuple[State, State, str]]:
    """(parent, child, label) as a planner's search meets them: from each stable state of a random
    walk, up to ``per_state`` of its legal successors that the static LP does not call clearly
    stable (unstable, support margin < 0.05, or side contacts: what the combined checker sends to
    pybullet); the walk goes on to a random successor that stands."""
    from mortplan.graphs import dependencies
    from mortplan.physics.static import StaticChecker
    from mortplan.rules import apply_move, move_error

    deps = dependencies(inst)
    lp = StaticChecker(with_margin=True)
    state = deps.initial_locs()
    for k in range(steps):
        children = [
            apply_move(state, i, dst)
            for i in range(len(inst))
            for dst in (Loc.GOAL, Loc.BUFFER)
            if dst is not state[i] and move_error(deps, state, i, state[i], dst) is None
        ]
        if not children:
            return
        doubtful = []
        for c in children:
            items = tuple((i, loc) for i, loc in enumerate(c) if loc is not Loc.BUFFER)
            eq, side = lp.equilibrium_of([inst.objects[i].placed(loc) for i, loc in items], inst, items)
            if side or not eq.stable or eq.margin < 0.05:
                doubtful.append(c)
        for c in rng.sample(doubtful, min(per_state, len(doubtful))):
            yield state, c, f"state {k}: a doubtful successor"
        rng.shuffle(children)
        state = next((c for c in children if c not in doubtful or stands(c)), None)
        if state is None:
            return


def _quantiles(ts: Sequence[float]) -> dict[str, float]:
    if not ts:
        return {}
    s = sorted(ts)
    return {"median_s": round(statistics.median(s), 4), "p90_s": round(s[int(0.9 * (len(s) - 1))], 4)}


def summary(rows: list[dict]) -> dict:
    """Per (setting, tilt): samples, agreement, times of both modes, the disagreements."""
    out = {}
    for key in sorted({(r["setting"], r["tilt"]) for r in rows}):
        rs = [r for r in rows if (r["setting"], r["tilt"]) == key]
        out[f"{key[0]} tilt {key[1]:g}"] = {
            "samples": len(rs),
            "referee_unstable": sum(not r["whole"] for r in rs),
            "agree": sum(r["whole"] == r["local"] for r in rs),
            "whole": _quantiles([r["whole_s"] for r in rs]),
            "local": _quantiles([r["local_s"] for r in rs]),
            "dynamic_mean": round(statistics.fmean(r["dynamic"] for r in rs), 2),
            "fixed_mean": round(statistics.fmean(r["fixed"] for r in rs), 2),
            "plans_only": {
                "samples": sum(r["source"] == "plan" for r in rs),
                "whole": _quantiles([r["whole_s"] for r in rs if r["source"] == "plan"]),
                "local": _quantiles([r["local_s"] for r in rs if r["source"] == "plan"]),
            },
            "disagreements": [r for r in rs if r["whole"] != r["local"]],
        }
    return out


def judge(inst: Instance, pairs, setting: str, tilt: float, source: str) -> list[dict]:
    """Both modes on every (parent, child) whose parent stands on the whole pile."""
    from mortplan.physics import table_key
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker
    from mortplan.physics.local import LocalBulletChecker

    def key(state: State):
        return table_key(inst, ((i, loc) for i, loc in enumerate(state) if loc is not Loc.BUFFER))

    kw = {**REFEREE_SETTINGS[setting], "tilt": tilt}
    rows = []
    stable: set = set()
    seen: set = set()
    with BulletChecker(**kw) as whole, LocalBulletChecker(**kw) as local:  # type: ignore[arg-type]
        local.known = lambda _inst, k: k in stable  # told: the parent stands (on the whole pile)
        for parent, child, label in pairs(lambda s: whole.check(inst, s).stable):
            if key(child) in seen or not whole.check(inst, parent).stable:
                continue  # timed once each; a parent that falls is not a planner's question
            seen.add(key(child))
            stable.add(key(parent))
            n0, f0, t = local.dynamic, local.fixed, time.perf_counter()
            lv = local.check(inst, child)
            t_local = time.perf_counter() - t
            t = time.perf_counter()
            wv = whole.check(inst, child)
            t_whole = time.perf_counter() - t
            rows.append(
                {
                    "source": source,
                    "instance": inst.name,
                    "what": label,
                    "setting": setting,
                    "tilt": tilt,
                    "objects": sum(loc is not Loc.BUFFER for loc in child),
                    "whole": wv.stable,
                    "local": lv.stable,
                    "whole_moved": list(wv.moved),
                    "local_moved": list(lv.moved),
                    "dynamic": local.dynamic - n0,
                    "fixed": local.fixed - f0,
                    "whole_s": round(t_whole, 4),
                    "local_s": round(t_local, 4),
                }
            )
    return rows


def profile(inst: Instance, repeat: int = 200) -> list[dict]:
    """Where a whole-pile check's time goes: building the world, and one solver step with the
    first ``n`` objects of the start pile dynamic (the rest of the first 40 fixed), by ``n``."""
    import pybullet as pb

    from mortplan.physics.bullet import setup_world
    from mortplan.physics.bullet import add_prism as add

    placed = [o.at_start for o in inst.objects][:40]
    out = []
    cid = pb.connect(pb.DIRECT)
    try:
        for n_dynamic, n_fixed in ((len(placed), 0), (20, 0), (10, 0), (5, 0), (5, len(placed) - 5), (1, 0)):
            t = time.perf_counter()
            pb.resetSimulation(physicsClientId=cid)
            setup_world(pb, cid)
            for k, p in enumerate(placed[: n_dynamic + n_fixed]):
                add(pb, cid, p, fixed=k >= n_dynamic)
            build = time.perf_counter() - t
            t = time.perf_counter()
            for _ in range(repeat):
                pb.stepSimulation(physicsClientId=cid)
            step = (time.perf_counter() - t) / repeat
            t = time.perf_counter()
            for _ in range(repeat):
                pb.performCollisionDetection(physicsClientId=cid)
            collide = (time.perf_counter() - t) / repeat
            points = len(pb.getContactPoints(physicsClientId=cid))
            out.append(
                {
                    "dynamic": n_dynamic,
                    "fixed": n_fixed,
                    "build_ms": round(1000 * build, 2),
                    "step_ms": round(1000 * step, 4),
                    "collision_ms": round(1000 * collide, 4),
                    "contact_points": points,
                }
            )
    finally:
        pb.disconnect(physicsClientId=cid)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    from mortplan.model.io import load_instance, write_json_atomic
    from mortplan.scenarios import random_pile

    prog = "python benchmarks/local_crossval.py"
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="folder of upstream-rp40-*.json instances")
    ap.add_argument("--piles", default="1,2,3,4", help="pile numbers K, comma separated")
    ap.add_argument("--layouts", default="inplace,disjoint")
    ap.add_argument("--stride", type=int, default=1, help="sample every STRIDE-th move of a plan")
    ap.add_argument("--walks", type=int, default=2, help="random 40-cube piles to walk")
    ap.add_argument("--walk-steps", type=int, default=30)
    ap.add_argument("--search-steps", type=int, default=0, help="states per upstream pile for the search source")
    ap.add_argument("--per-state", type=int, default=3, help="doubtful successors sampled per state")
    ap.add_argument("--knock-stride", type=int, default=0, help="knock source: every N-th plan arrangement")
    ap.add_argument("--settings", default="mortplan,pybullet-default")
    ap.add_argument("--tilts", default="0,2", help="degrees, comma separated")
    ap.add_argument("--tilt-stride", type=int, default=8, help="at a positive tilt, sample every N-th move instead")
    ap.add_argument("--profile", action="store_true", help="instead: where a check's time goes (first pile)")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    if a.profile:
        first = a.folder / f"upstream-rp40-{a.piles.split(',')[0]}-{a.layouts.split(',')[0]}.json"
        write_json_atomic(a.output, {"instance": first.name, "profile": profile(load_instance(first))})
        print(f"wrote {a.output}")
        return 0
    rows: list[dict] = []
    combos = [(s, float(t)) for t in a.tilts.split(",") for s in a.settings.split(",")]
    piles = [(k, lay) for k in a.piles.split(",") for lay in a.layouts.split(",")]
    sources = []
    for k, lay in piles:  # pile by pile, so that a run cut short has every source of its piles
        inst = load_instance(a.folder / f"upstream-rp40-{k}-{lay}.json")
        sources += [("plan", inst)]
        sources += [("search", inst)] if a.search_steps else []
        sources += [("knock", inst)] if a.knock_stride else []
    sources += [("walk", random_pile(40, "in-place", 900 + k)) for k in range(a.walks)]
    started = time.perf_counter()
    plans: dict[str, tuple] = {}
    for source, inst in sources:
        if source in ("plan", "knock") and inst.name not in plans:
            plans[inst.name] = sipp_plan(inst)
        moves = plans.get(inst.name, ())
        for setting, tilt in combos:
            if source == "plan":
                stride = a.stride if tilt == 0 else a.tilt_stride
                pairs = partial(plan_pairs, inst, moves, stride)
            elif source == "knock":
                rng = random.Random(f"knock-{inst.name}-{setting}-{tilt}")
                pairs = partial(knock_pairs, inst, moves, a.knock_stride, rng)
            elif source == "search":
                rng = random.Random(f"search-{inst.name}-{setting}-{tilt}")
                steps = a.search_steps if tilt == 0 else max(1, a.search_steps * a.stride // a.tilt_stride)
                pairs = partial(search_pairs, inst, steps, rng, a.per_state)
            else:
                steps = a.walk_steps if tilt == 0 else max(1, a.walk_steps * a.stride // a.tilt_stride)
                rng = random.Random(f"{inst.name}-{setting}-{tilt}")
                pairs = partial(walk_pairs, inst, steps, rng)
            rows += judge(inst, pairs, setting, tilt, source)
            res = {"elapsed_s": round(time.perf_counter() - started, 1), "summary": summary(rows), "rows": rows}
            write_json_atomic(a.output, res)
            v = res["summary"][f"{setting} tilt {tilt:g}"]
            w, lo = v["whole"].get("median_s"), v["local"].get("median_s")
            so_far = f"so far {v['agree']}/{v['samples']} agree, median whole {w} s, local {lo} s"
            print(f"{inst.name} {setting} tilt {tilt:g}: {so_far}", file=sys.stderr, flush=True)
    print(f"wrote {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
