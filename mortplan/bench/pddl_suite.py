"""Export a whole suite to PDDL: a folder of instance files, or a benchmark suite by name
(and the problems of a PDDL benchmark, :func:`benchmark_problems`).

``mortplan export-pddl --suite problems -o problems/pddl`` is how the bundled suite's checked-in
export is made (a test keeps it up to date).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

from ..errors import InputError
from ..model.instance import Instance
from ..pddl.benchmark import BenchmarkProblem, Certificate, write_benchmark
from ..pddl.export import export, write_task
from ..pddl.names import slug


def _dir_name(name: str) -> str:
    return name if re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", name) else slug(name, 80)


def _declares_instance(path: Path) -> bool:
    """True unless the file is JSON whose top level says it is something else (a plan, expected results)."""
    from ..model.io import INSTANCE_FORMAT

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return True  # let the instance loader say what is wrong with it
    return not isinstance(data, dict) or data.get("format") == INSTANCE_FORMAT or "objects" in data


def instance_files(folder: str | os.PathLike[str]) -> tuple[list[Path], list[Path]]:
    """The ``*.json`` files of ``folder`` that are instances, and the others (plans, expected results)."""
    files = sorted(Path(folder).glob("*.json"))
    keep = [p for p in files if _declares_instance(p)]
    return keep, [p for p in files if p not in keep]


def suite_instances(source: str | os.PathLike[str]) -> tuple[list[tuple[str, Instance]], list[Path]]:
    """((folder name, instance) for every instance of ``source``, skipped files).

    ``source`` is a folder of instance files (each named by its file stem; JSON files that are not
    instances, such as expected results, are skipped and returned), or a benchmark suite by name
    or TOML path (each instance named by its name). Everything is loaded and checked before
    anything is returned, so a bad file means nothing gets written.
    """
    from ..model.io import load_instance

    src = Path(source)
    skipped: list[Path] = []
    if src.is_dir():
        files, skipped = instance_files(src)
        if not files:
            raise InputError(f"{src}: no instance files (*.json with format mort-instance/1) in this folder")
        items = [(p.stem, load_instance(p)) for p in files]
    else:
        from .suites import load_suite, suite_entries

        try:
            suite = load_suite(str(source))
        except InputError as e:
            raise InputError(f"{source}: not a folder of instance files, and {e}") from None
        items = [(_dir_name(e.instance.name), e.instance) for e in suite_entries(suite)]
    seen: dict[str, str] = {}
    for d, inst in items:
        if d.lower() in seen:
            raise InputError(f"{source}: instances {seen[d.lower()]!r} and {inst.name!r} would both be written to {d}/")
        seen[d.lower()] = inst.name
    return items, skipped


def export_suite(
    source: str | os.PathLike[str], out: str | os.PathLike[str], encoding: str = "lifted"
) -> tuple[list[Path], list[Path]]:
    """Export every instance of ``source`` (see :func:`suite_instances`) to ``out/<name>/``.

    Returns (folders written, files skipped). All instances are encoded before the first file is written.
    """
    items, skipped = suite_instances(source)
    tasks = [(d, export(inst, encoding)) for d, inst in items]
    root = Path(out)
    if root.exists() and not root.is_dir():
        raise InputError(f"{root}: exists and is not a directory")
    written = []
    for d, task in tasks:
        write_task(task, root / d)
        written.append(root / d)
    return written, skipped


def benchmark_problems(source: str | os.PathLike[str]) -> list[BenchmarkProblem]:
    """The problems of a benchmark suite by name or TOML path, or of a folder of instance files, in order."""
    src = Path(source)
    if src.is_dir():
        items, _ = suite_instances(src)
        described = [(inst, f"file `{stem}.json` of `{src.name}/`") for stem, inst in items]
    else:
        from .suites import load_suite, suite_entries

        try:
            suite = load_suite(str(source))
        except InputError as e:
            raise InputError(f"{source}: not a folder of instance files, and {e}") from None
        described = [
            (e.instance, f"suite `{suite.name}`: {e.scenario}, {e.layout}, seed {e.seed}") for e in suite_entries(suite)
        ]
    if not described:
        raise InputError(f"{source}: no instances")
    width = max(2, len(str(len(described))))
    return [BenchmarkProblem(f"p{k:0{width}d}", inst, why) for k, (inst, why) in enumerate(described, 1)]


def export_benchmark(source: str, out: str, *, time_limit: float = 60.0) -> list[Path]:
    """Write ``source`` (a benchmark suite by name or TOML path, or a folder of instance files) as
    an IPC-style PDDL benchmark in ``out`` (see :mod:`mortplan.pddl.benchmark`), with sipp's
    optimal plan lengths as the certificate in ``out/optima.csv``.

    sipp runs without physics (the PDDL has none), single-threaded with seed 0, up to
    ``time_limit`` seconds per instance. Returns the paths written.
    """
    from ..api import solve

    if not time_limit > 0:
        raise InputError(f"time limit must be positive, got {time_limit}")

    def certify(inst: Instance) -> Certificate:
        res = solve(inst, "sipp", time_limit=time_limit, threads=1, seed=0, stability="none")
        return Certificate(res.num_moves if res.status.value == "optimal" else None, res.status.value)

    title = Path(source).name if Path(source).is_dir() else Path(source).stem
    return write_benchmark(benchmark_problems(source), out, certify, title, f"sipp, {time_limit:g} s limit")
