"""Which static rule may the default test trust without a simulation? Measured, group by group.

    python benchmarks/margin_rules.py INSTANCES \\
        --plans PLANS --record -o docs/results/margin-rules.json

The default test's static half (:mod:`mortplan.physics.margin`) accepts an arrangement without
asking pybullet. It must never accept one that falls in a referee setting. This benchmark
collects the arrangements the planners really meet:

* every arrangement of every plan in ``--plans`` (``upstream-rp40-*.plan.json``, as
  ``benchmarks/stability_targets.py --plans`` writes them);
* with ``--record``, every arrangement the default test's static half is asked while
  ``mortplan solve --backend sipp`` (default test, ``--time-limit``) runs on each target pile
  (the ``target`` rows of ``--targets``, tilt_margin's output), seen through the checkers'
  observer hook (``certify`` events), which changes nothing else;
* the ledge sweep of ``benchmarks/tilt_margin.py``;

splits each into its groups of touching objects (the static verdict is the conjunction of the
groups'), and for every distinct group without side contacts (an arrangement with one never
reaches the LP) computes, per candidate rule, whether the static half would accept it:
``margin_M`` (the LP or tree rule at tilt M, friction 0.5, today's form) and ``mu_F_M`` (the
same with the LP's friction coefficient lowered to F: horizontal contacts then carry the tilted
weight but cannot act as levers). Every group some rule accepts is simulated in both referee
settings (:data:`~mortplan.physics.bullet.REFEREE_SETTINGS`) with every other body of its
arrangement that touches it or comes within :func:`~mortplan.physics.local.gap` of it fixed
(mass 0): a group that falls there falls in the whole pile too, unless the fixed neighbours
themselves move, and those are groups of their own, judged the same way. An arrangement is
accepted by a rule when it has no side contacts and every group is accepted; it falls when a
group falls. Per rule: arrangements and distinct groups accepted, and accepted-but-falls in
either setting (the number that must be zero), and how many of the recorded questions the rule
leaves to pybullet (its cost). Verdicts, not timings: the load does not matter. The file is rewritten
after each phase.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)

#: candidate static margins (degrees; the LP's friction 0.5) and lowered friction coefficients;
#: 0.5 degree is the loosest (the ledge sweep of tilt_margin shows 0.25 accepting falls), so
#: only the groups it accepts are simulated
MARGINS = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
FRICTIONS = (0.4, 0.3, 0.2, 0.1)
FRICTION_TILTS = (0.5, 0.75)


def rules() -> list[tuple[str, float, float]]:
    """Every candidate rule: ``margin_M`` (friction 0.5) and ``mu_F_M``."""
    from mortplan.physics.tree import MU

    out = [(f"margin_{m:g}", MU, m) for m in MARGINS]
    out += [(f"mu_{f:g}_{m:g}", f, m) for f in FRICTIONS for m in FRICTION_TILTS]
    return out


def verdicts(placed: list) -> dict[str, bool]:
    """Every rule's verdict on one group, asking as few LPs as the rules' order allows: a group
    refused at a tilt is refused at every larger one, and with friction F at every lower one."""
    from mortplan.physics.tree import MU

    out: dict[str, bool] = {}
    ok = True
    for m in MARGINS:
        ok = ok and static_accepts(placed, MU, m)
        out[f"margin_{m:g}"] = ok
    for j, m in enumerate(FRICTION_TILTS):
        ok = out[f"margin_{m:g}"]
        for f in FRICTIONS:  # decreasing friction
            ok = ok and (j == 0 or out[f"mu_{f:g}_{FRICTION_TILTS[j - 1]:g}"]) and static_accepts(placed, f, m)
            out[f"mu_{f:g}_{m:g}"] = ok
    return out


def static_accepts(placed: list, mu: float, tilt: float) -> bool:
    """The static half's verdict on one group (its bodies only) with the LP's friction ``mu``."""
    from mortplan.physics.static import equilibrium

    return equilibrium(placed, tilt=tilt, mu=mu).stable


def arrangements_of_plans(folder: Path, plans: Path) -> dict[str, set[tuple]]:
    """instance name -> the (index, loc value) tables of every arrangement of its plan."""
    from mortplan.graphs import dependencies
    from mortplan.model.io import load_instance, load_plan

    out: dict[str, set[tuple]] = {}
    for p in sorted(plans.glob("upstream-rp40-*.plan.json")):
        name = p.name.removesuffix(".plan.json")
        inst = load_instance(folder / f"{name}.json")
        plan = load_plan(p)
        state = list(dependencies(inst).initial_locs())
        seen = out.setdefault(name, set())
        seen.add(_table(state))
        for m in plan.moves:
            state[inst.index[m.object]] = m.dst
            seen.add(_table(state))
    return out


def _table(state) -> tuple:
    from mortplan.model.instance import Loc

    return tuple((i, loc.value) for i, loc in enumerate(state) if loc is not Loc.BUFFER)


def record_asked(folder: Path, names: list[str], time_limit: float, log) -> dict[str, set[tuple]]:
    """Solve each pile with the default test and write down every arrangement its static half is asked."""
    from mortplan import api
    from mortplan.model.io import load_instance
    from mortplan.physics import observing

    asked: dict[str, set[tuple]] = {}

    def certify(event) -> None:
        if event.kind == "certify" and event.instance is not None and event.items is not None:
            asked.setdefault(event.instance.name, set()).add(tuple(sorted((i, loc.value) for i, loc in event.items)))

    with observing(certify):
        for n in names:
            t = time.perf_counter()
            res = api.solve(load_instance(folder / f"{n}.json"), "sipp", time_limit=time_limit)
            log(f"{n}: {res.status.value} {time.perf_counter() - t:.1f} s, {len(asked.get(n, ()))} asked")
    return asked


def ledges() -> dict[str, list]:
    """The ledge sweep of ``benchmarks/tilt_margin.py``, as named arrangements."""
    from mortplan.model.geometry import Placed, Pose, Shape
    from tilt_margin import LEDGE_CLEARANCES, LEDGE_STACKS

    cube = Shape.make_box(0.6, 0.6, 0.6)
    out = {}
    for d in LEDGE_CLEARANCES:
        for n in LEDGE_STACKS:
            placed = [Placed(cube, Pose(0, 0, 0.3))]
            placed += [Placed(cube, Pose(0.3 - d, 0.0, 0.9 + 0.6 * k)) for k in range(n + 1)]
            out[f"ledge-{d:g}-{n}"] = placed
    return out


def split(placed: list) -> tuple[bool, list[tuple[frozenset, frozenset]]]:
    """(any side contact?, [(a group's bodies, the other bodies near it)]) of one arrangement;
    bodies are ``Placed`` values (the physics depends on nothing else)."""
    from mortplan.physics.contacts import contacts
    from mortplan.physics.local import _close, gap
    from mortplan.physics.static import _groups

    cs = contacts(placed)
    out = []
    for g in _groups(len(placed), cs):
        body = frozenset(placed[k] for k in g)
        d = gap(body)
        touch = {c.a for c in cs if c.b in g} | {c.b for c in cs if c.a in g and c.b is not None}
        near = frozenset(
            placed[k] for k in range(len(placed)) if k not in g and (k in touch or any(_close(placed[j], placed[k], d) for j in g))
        )
        out.append((body, near))
    return any(c.side for c in cs), out


def group_side(body: frozenset) -> bool:
    from mortplan.physics.contacts import contacts

    return any(c.side for c in contacts(sorted(body, key=_order)))


def _order(p) -> tuple:
    return (p.pose.z, p.pose.x, p.pose.y)


def simulate(body: frozenset, near: frozenset, referees: dict) -> dict[str, bool]:
    """Whether the group stands in each referee setting, its near neighbours fixed."""
    placed = sorted(body, key=_order) + sorted(near, key=_order)
    fixed = frozenset(range(len(body), len(placed)))
    ids = [str(k) for k in range(len(placed))]
    return {name: r._run(placed, ids, fixed).stable for name, r in referees.items()}


_REFEREES: dict = {}


def _static_row(body: frozenset) -> dict[str, bool]:
    """Every rule's verdict on one group; a lone body on the table is accepted (it stands), a
    group with side contacts never (it goes to pybullet)."""
    placed = sorted(body, key=_order)
    side = group_side(body)
    if len(placed) == 1 or side:
        return {n: not side for n, _, _ in rules()}
    return verdicts(placed)


def _simulate_row(g: tuple[frozenset, frozenset]) -> dict[str, bool]:
    from mortplan.physics.bullet import REFEREE_SETTINGS, BulletChecker

    if not _REFEREES:
        _REFEREES.update({n: BulletChecker(**kw) for n, kw in REFEREE_SETTINGS.items()})  # type: ignore[arg-type]
    return simulate(*g, _REFEREES)


class _Serial:
    """The pool's interface in this process (``--jobs 1``)."""

    def map(self, f, xs, chunksize=1):
        return list(map(f, xs))

    def imap(self, f, xs, chunksize=1):
        return map(f, xs)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for r in _REFEREES.values():
            r.close()


def _pool(jobs: int):
    import multiprocessing

    return _Serial() if jobs <= 1 else multiprocessing.get_context("fork").Pool(jobs)


def main(argv: list[str] | None = None) -> int:
    from mortplan.model.instance import Loc
    from mortplan.model.io import load_instance, write_json_atomic
    from mortplan.physics.bullet import REFEREE_SETTINGS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="folder of upstream-rp40-*.json instances")
    ap.add_argument("--plans", type=Path, default=None, help="folder of upstream-rp40-*.plan.json")
    ap.add_argument("--asked", type=Path, default=None, help="recorded questions: read if present, else record and write")
    ap.add_argument("--targets", type=Path, default=Path("docs/results/tilt-margin.json"))
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for the LPs and simulations")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    sources: dict[str, dict[str, set[tuple]]] = {}
    if a.plans is not None:
        sources["plans"] = arrangements_of_plans(a.folder, a.plans)
    if a.asked is not None:
        if a.asked.exists():
            sources["asked"] = {k: {tuple(map(tuple, t)) for t in v} for k, v in json.loads(a.asked.read_text()).items()}
        else:
            names = [r["instance"] for r in json.loads(a.targets.read_text())["rows"] if r["target"]]
            sources["asked"] = record_asked(a.folder, names, a.time_limit, log)
            write_json_atomic(a.asked, {k: sorted(v) for k, v in sources["asked"].items()})
    # every arrangement as Placed lists, by source
    arrangements: dict[str, list[list]] = {"ledges": list(ledges().values())}
    for src, by_inst in sources.items():
        arrangements[src] = []
        for name, tables in sorted(by_inst.items()):
            inst = load_instance(a.folder / f"{name}.json")
            for t in sorted(tables):
                arrangements[src].append([inst.objects[i].placed(Loc(v)) for i, v in t])
    log({k: len(v) for k, v in arrangements.items()})
    # groups and their static verdicts
    split_of: dict[str, list[tuple[bool, list]]] = {k: [split(p) for p in v] for k, v in arrangements.items()}
    # every (group, near neighbours) pair once, in the order first met
    groups = list(dict.fromkeys(g for lst in split_of.values() for _, gs in lst for g in gs))
    cands = rules()
    t0 = time.perf_counter()
    bodies = sorted({body for body, _ in groups}, key=lambda b: sorted(map(_order, b)))
    with _pool(a.jobs) as pool:
        verdict = dict(zip(bodies, pool.map(_static_row, bodies, chunksize=8)))
        log(f"{len(verdict)} distinct groups judged statically in {time.perf_counter() - t0:.0f} s")
        todo = [g for g in groups if len(g[0]) > 1 and verdict[g[0]][f"margin_{MARGINS[0]:g}"]]
        log(f"{len(todo)} (group, neighbours) pairs to simulate in both settings")
        t0 = time.perf_counter()
        stands = {}
        for k, (g, ok) in enumerate(zip(todo, pool.imap(_simulate_row, todo, chunksize=4))):
            stands[g] = ok
            if k % 200 == 199:
                log(f"  {k + 1} simulated, {time.perf_counter() - t0:.0f} s")
    out: dict = {"rules": [n for n, _, _ in cands], "referee_settings": list(REFEREE_SETTINGS), "jobs": a.jobs}
    out["simulate_s"] = round(time.perf_counter() - t0, 1)
    out["summary"] = summarise(split_of, verdict, stands, [n for n, _, _ in cands])
    out["falls"] = falls(split_of, verdict, stands, [n for n, _, _ in cands])
    write_json_atomic(a.output, out)
    log(json.dumps(out["summary"], indent=1))
    return 0


def _group_falls(g, stands) -> list[str]:
    return [n for n, ok in stands.get(g, {}).items() if not ok]


def summarise(split_of: dict, verdict: dict, stands: dict, names: list[str]) -> dict:
    """Per source and rule: arrangements accepted, accepted-but-falls, left to pybullet; and the
    same over distinct groups."""
    out: dict = {}
    for src, lst in split_of.items():
        row: dict = {"arrangements": len(lst), "with_side_contacts": sum(side for side, _ in lst)}
        for n in names:
            acc = [gs for side, gs in lst if not side and all(verdict[g[0]][n] for g in gs)]
            bad = [gs for gs in acc if any(_group_falls(g, stands) for g in gs)]
            row[n] = {"accepted": len(acc), "accepted_but_falls": len(bad), "to_pybullet": len(lst) - len(acc)}
        out[src] = row
    every = {g for lst in split_of.values() for _, gs in lst for g in gs if len(g[0]) > 1}
    grow: dict = {"distinct_groups": len(every), "simulated": len(stands)}
    grow["fall_in"] = {s: sum(not v[s] for v in stands.values()) for s in next(iter(stands.values()), {})}
    for n in names:
        acc = [g for g in every if verdict[g[0]][n]]
        grow[n] = {"accepted": len(acc), "accepted_but_falls": sum(bool(_group_falls(g, stands)) for g in acc)}
    out["groups"] = grow
    return out


def falls(split_of: dict, verdict: dict, stands: dict, names: list[str]) -> list[dict]:
    """Every simulated group that falls: its size, the settings it falls in, the rules that accept it."""
    out = []
    for g, ok in stands.items():
        bad = [s for s, v in ok.items() if not v]
        if bad:
            body = sorted(g[0], key=_order)
            out.append({
                "bodies": len(body), "near": len(g[1]), "falls_in": bad,
                "accepted_by": [n for n in names if verdict[g[0]][n]],
                "poses": [[round(p.pose.x, 4), round(p.pose.y, 4), round(p.pose.z, 4)] for p in body],
            })
    return out


if __name__ == "__main__":
    sys.exit(main())
