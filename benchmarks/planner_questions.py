"""The arrangements the default test sends to pybullet in real ``solve`` runs: local vs whole pile.

    python benchmarks/planner_questions.py record INSTANCES \\
        --piles 2-disjoint,9-inplace,18-disjoint -o questions.json
    python benchmarks/planner_questions.py judge questions.json --sample 60 \\
        -o docs/results/planner-questions.json

``record`` runs ``solve(instance, "sipp")`` (the default test, :mod:`mortplan.physics.margin`,
as the planners run it: local frames) on each pile and writes every arrangement the margin
checker could not certify statically, in the order asked, with the known-stable neighbour its
referees started the frame from (none: the whole pile was simulated), and the run's own
counters. ``judge`` replays ``--sample`` of them per pile in each
referee setting (:data:`~mortplan.physics.bullet.REFEREE_SETTINGS`; first those for which the run
simulated something, the rest were answered from verdicts of parts met before) through
``local_crossval.judge``: the local checker, told that the neighbour
stands, on the frame; pure whole-pile pybullet on the whole table; agreement, seconds per
arrangement (median, p90) of both, and per question as the margin checker pays it (the
cheaper setting, then ours only if that stands). Time it on a quiet machine and note the
load; the file is rewritten after each pile and setting.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import common  # noqa: F401  (this checkout's mortplan first on the path)

from mortplan.model.instance import Instance, Loc


@contextmanager
def recording(into: list[dict]) -> Iterator[None]:
    """While open, every margin checker appends ``{"instance", "table", "parent"}`` to ``into``
    for each arrangement it sends to pybullet (``table``, ``parent``: sorted ``[index, loc]``
    lists; ``parent`` None when no known-stable neighbour was found), its verdict, the seconds
    it took (``s``) and how many parts its referees simulated and reused (through the checkers'
    public observer hook, :func:`mortplan.physics.observing`)."""
    from mortplan.physics import observing
    from mortplan.physics.local import neighbour_changes

    counted: dict[int, tuple[int, int]] = {}  # per checker: parts simulated and reused at its last question

    def counts(chk) -> tuple[int, int]:
        names = ("simulated_parts", "part_hits")
        return tuple(sum(getattr(b, k, 0) for b in chk.referees) for k in names)  # type: ignore[return-value]

    def seen(event) -> None:
        if event.kind != "confirmed" or event.instance is None or event.items is None:
            return
        chk, instance, items = event.checker, event.instance, event.items
        before, after = counted.get(id(chk), (0, 0)), counts(chk)
        counted[id(chk)] = after
        near = neighbour_changes(instance, frozenset(items))
        parent = next((p for p, _, _ in near if getattr(chk.cached(instance, p), "stable", False)), None)
        into.append(
            {
                "instance": instance.name,
                "table": [[i, loc.value] for i, loc in items],
                "parent": None if parent is None else [[i, loc.value] for i, loc in sorted(parent)],
                "stable": event.report.stable,
                "s": round(event.seconds, 5),
                "parts": after[0] - before[0],
                "part_hits": after[1] - before[1],
            }
        )

    with observing(seen):
        yield


def _state(inst: Instance, table) -> tuple[Loc, ...]:
    on = {i: Loc(loc) for i, loc in table}
    return tuple(on.get(i, Loc.BUFFER) for i in range(len(inst)))


def record(folder: Path, piles: Sequence[str], time_limit: float, output: Path) -> dict:
    """Solve each pile with the default test under :func:`recording`; the questions and, per
    run, seconds per question as the run paid them (all; those that simulated something)."""
    from mortplan.api import solve
    from mortplan.model.io import load_instance, write_json_atomic
    from local_crossval import _quantiles

    res: dict = {"time_limit": time_limit, "runs": [], "questions": []}
    for pile in piles:
        inst = load_instance(folder / f"upstream-rp40-{pile}.json")
        asked: list[dict] = []
        t = time.perf_counter()
        with recording(asked):
            out = solve(inst, "sipp", time_limit=time_limit)
        keep = ("confirmed", "pybullet_s", "pybullet_local", "pybullet_whole", "checks")
        stats = {k: out.stats.get(k, out.stats.get(f"physics_{k}")) for k in keep}
        simulated = [q["s"] for q in asked if q["parts"] or q["parent"] is None]
        res["runs"].append(
            {
                "instance": inst.name,
                "status": out.status.value,
                "wall_s": round(time.perf_counter() - t, 2),
                **stats,
                "questions": len(asked),
                "all": _quantiles([q["s"] for q in asked]),
                "simulated": {"questions": len(simulated), **_quantiles(simulated)},
                "part_hits": sum(q["part_hits"] for q in asked),
                "parts": sum(q["parts"] for q in asked),
            }
        )
        res["questions"] += asked
        write_json_atomic(output, res)
        print(f"{inst.name}: {out.status.value}, {len(asked)} questions", file=sys.stderr, flush=True)
    return res


def judge_questions(folder: Path, recorded: dict, sample: int, output: Path) -> dict:
    from mortplan.model.io import load_instance, write_json_atomic
    from mortplan.physics.bullet import REFEREE_SETTINGS
    from local_crossval import judge, summary

    started = time.perf_counter()
    rows: list[dict] = []
    skipped: list[dict] = []
    names = list(dict.fromkeys(q["instance"] for q in recorded["questions"]))
    for name in names:
        inst = load_instance(folder / f"{name}.json")
        qs = [(k, q) for k, q in enumerate(recorded["questions"]) if q["instance"] == name and q["parent"] is not None]
        chosen = pick(qs, sample)
        pairs = [(_state(inst, q["parent"]), _state(inst, q["table"]), f"question {k}") for k, q in chosen]
        for setting in REFEREE_SETTINGS:
            got = judge(inst, lambda _stands, pairs=pairs: iter(pairs), setting, 0.0, "planner")
            # judge skips a child met twice and a parent that does not stand on the whole pile
            # (the run knew it from the static half); how many it skipped is reported
            skipped.append({"instance": name, "setting": setting, "asked": len(pairs), "judged": len(got)})
            rows += got
            res = {
                "elapsed_s": round(time.perf_counter() - started, 1),
                "recorded": {"runs": recorded["runs"], "questions": len(recorded["questions"])},
                "summary": summary(rows),
                "per_question": per_question(rows),
                "skipped": skipped,
                "rows": rows,
            }
            write_json_atomic(output, res)
            v = res["summary"][f"{setting} tilt 0"]
            so_far = f"{v['agree']}/{v['samples']} agree, local {v['local']}, whole {v['whole']}"
            print(f"{name} {setting}: {so_far}", file=sys.stderr, flush=True)
    return res


def _spread(xs: list, n: int) -> list:
    """``n`` of ``xs`` evenly spread (all of them when ``n`` >= their number)."""
    return xs if n >= len(xs) else [xs[k * len(xs) // n] for k in range(n)]


def pick(qs: list[tuple[int, dict]], sample: int) -> list[tuple[int, dict]]:
    """Up to ``sample`` questions (0: all): first those the run simulated something for (the
    ones a part cache did not answer), evenly spread, then evenly spread others; in run order."""
    if not sample:
        return qs
    simulated = [x for x in qs if x[1].get("parts", 1)]
    rest = [x for x in qs if not x[1].get("parts", 1)]
    first = _spread(simulated, sample)
    return sorted(first + _spread(rest, sample - len(first)), key=lambda x: x[0])


def per_question(rows: list[dict]) -> dict:
    """Seconds per question as the margin checker pays them: pybullet's own setting, then ours
    only when that one stands (both modes; questions judged in both settings only)."""
    from local_crossval import _quantiles

    by = {}
    for r in rows:
        by.setdefault((r["instance"], r["what"]), {})[r["setting"]] = r
    out = {}
    for mode in ("local", "whole"):
        ts = []
        for v in by.values():
            if len(v) == 2:
                soft, ours = v["pybullet-default"], v["mortplan"]
                ts.append(soft[f"{mode}_s"] + (ours[f"{mode}_s"] if soft[mode] else 0.0))
        out[mode] = {"questions": len(ts), **_quantiles(ts)}
    return out


def main(argv: Sequence[str] | None = None) -> int:
    import json

    prog = "python benchmarks/planner_questions.py"
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    rec = sub.add_parser("record", help="solve and record what the margin checker simulates")
    rec.add_argument("folder", type=Path)
    rec.add_argument("--piles", default="2-disjoint,9-inplace,18-disjoint", help="K-LAYOUT, comma separated")
    rec.add_argument("--time-limit", type=float, default=60.0)
    rec.add_argument("-o", "--output", type=Path, required=True)
    jud = sub.add_parser("judge", help="judge recorded questions locally and on the whole pile")
    jud.add_argument("questions", type=Path)
    jud.add_argument("--folder", type=Path, required=True, help="the folder the questions' piles come from")
    jud.add_argument("--sample", type=int, default=60, help="questions per pile (0: all)")
    jud.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    if a.what == "record":
        record(a.folder, a.piles.split(","), a.time_limit, a.output)
    else:
        judge_questions(a.folder, json.loads(a.questions.read_text()), a.sample, a.output)
    print(f"wrote {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
