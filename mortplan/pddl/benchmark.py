"""MORT as an IPC-style PDDL benchmark: a folder a planner author can run their own planner on.

``mortplan export-pddl --suite NAME --benchmark DIR`` (through :func:`mortplan.bench.pddl_suite.export_benchmark`)
writes::

    DIR/domain.pddl               the lifted domain (one for every problem)
    DIR/pNN.pddl                  problem NN for it
    DIR/pNN-grounded-domain.pddl  problem NN's grounded STRIPS variant: its own domain ...
    DIR/pNN-grounded.pddl         ... and problem
    DIR/pNN.json                  the mort-instance/1 file problem NN was made from
    DIR/optima.csv                problem,objects,optimal_length,status: sipp's certificate
    DIR/README.md                 the domain, the encodings, and where each problem came from

The problems come from :func:`mortplan.bench.pddl_suite.benchmark_problems` (suites live above
this package) and the certificate from a function the caller passes
(:func:`mortplan.bench.pddl_suite.export_benchmark` passes sipp): this module sits below the
planners and the suites and imports neither. Everything is computed before the first file is
written, each file is written atomically, and nothing in the folder depends on the clock, the
machine or the hash seed, so a re-export is byte-identical (as long as the certifier proves the
same optima, which sipp does whenever it finishes within its limit).
"""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..model.instance import Instance
from ..model.io import instance_to_json
from .export import export

OPTIMA_COLUMNS = ("problem", "objects", "optimal_length", "status")


@dataclass(frozen=True)
class BenchmarkProblem:
    """One problem of the benchmark: its key (``p01``), the instance, and where it came from."""

    key: str
    instance: Instance
    provenance: str


@dataclass(frozen=True)
class Certificate:
    """What the certifier proved: the optimal plan length (None unless ``status`` is optimal) and its status."""

    optimal_length: int | None
    status: str


def _optima_csv(problems: list[BenchmarkProblem], certs: list[Certificate]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(OPTIMA_COLUMNS)
    for p, c in zip(problems, certs, strict=True):
        w.writerow([p.key, len(p.instance), "" if c.optimal_length is None else c.optimal_length, c.status])
    return buf.getvalue()


def _readme(title: str, problems: list[BenchmarkProblem], certs: list[Certificate], certifier: str) -> str:
    rows = "\n".join(
        f"| {p.key} | `{p.instance.name}` | {len(p.instance)} | "
        f"{'-' if c.optimal_length is None else c.optimal_length} | {c.status} | {p.provenance} |"
        for p, c in zip(problems, certs, strict=True)
    )
    return f"""# MORT: multi-layer object rearrangement on a tabletop, as a PDDL benchmark ({title})

Made by mortplan (`mortplan export-pddl --suite {title} --benchmark DIR`). A robot arm must turn
one pile of blocks into another, one pick-and-place at a time: a block can be lifted only when
nothing lies over it, placed at its goal only when nothing is in the way and everything it rests
on in the goal is already there, or put in an unlimited off-table buffer. Every block is at its
start (S), at its goal (G) or in the buffer (B); the four actions are the moves S->B, S->G, B->G and
G->B (nothing ever returns to its start). A block whose start is its goal begins at G. Plan cost
is plan length (unit costs, no `:action-costs`); the goal is every block at G.

## Files

- `domain.pddl`: the lifted domain, one for all problems (`:strips :typing :negative-preconditions
  :existential-preconditions`); the geometry is static facts in each problem
  (`start-over-start`, `goal-over-start`, `start-over-goal`, `goal-over-goal`,
  `start-collides-goal`, `goal-rests-on`).
- `pNN.pddl`: problem NN for `domain.pddl`.
- `pNN-grounded-domain.pddl`, `pNN-grounded.pddl`: the same problem as a per-problem STRIPS task
  (positive preconditions only, no quantifiers, no parameters: one action per block and move),
  for planners without negative or quantified preconditions. Both encodings have the same
  transition system, so the same optimal plan length.
- `pNN.json`: the mort-instance/1 file the problem was exported from (poses and sizes).
- `optima.csv`: `problem,objects,optimal_length,status`. With status `optimal`, `optimal_length`
  is the proven fewest moves ({certifier}); a planner that reports a shorter plan is wrong, one
  that claims optimality with a longer one is wrong too. Any other status means no proof was
  found within the limit, and the length is left empty.
- Each PDDL file starts with a comment mapping PDDL names to the instance's object ids.

## Checking a plan

`mortplan validate pNN.json PLAN` reads a plan in the usual `(action arg ...)` per line format
(`;` comments, Fast Downward's `sas_plan`), for either encoding, and checks it against the rules
(exit 0 legal and solving, 1 illegal, 2 a name it does not know).

## Problems

| problem | instance | objects | optimal length | status | provenance |
|---|---|---|---|---|---|
{rows}
"""


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_benchmark(
    problems: list[BenchmarkProblem],
    out: str | os.PathLike[str],
    certify: Callable[[Instance], Certificate],
    title: str,
    certifier: str = "sipp",
) -> list[Path]:
    """Write the benchmark folder (see the module docstring); returns the files written, in order."""
    files: dict[str, str] = {}
    certs = []
    domain = None
    for p in problems:
        lifted, grounded = export(p.instance, "lifted"), export(p.instance, "grounded")
        domain = lifted.domain
        files[f"{p.key}.pddl"] = lifted.problem
        files[f"{p.key}-grounded-domain.pddl"] = grounded.domain
        files[f"{p.key}-grounded.pddl"] = grounded.problem
        files[f"{p.key}.json"] = json.dumps(instance_to_json(p.instance), indent=1, ensure_ascii=False) + "\n"
        certs.append(certify(p.instance))
    assert domain is not None
    files = {"domain.pddl": domain, **files}
    files["optima.csv"] = _optima_csv(problems, certs)
    files["README.md"] = _readme(title, problems, certs, certifier)
    root = Path(out)
    if root.exists() and not root.is_dir():
        raise InputError(f"{root}: exists and is not a directory")
    try:
        root.mkdir(parents=True, exist_ok=True)
        written = []
        for name, text in files.items():
            _write_atomic(root / name, text)
            written.append(root / name)
    except OSError as e:
        raise InputError(f"{root}: cannot write: {e.strerror or e}") from None
    return written
