"""Benchmark suites as data: which instances, which backends, which limits.

A suite is a TOML file (the shipped ones live in ``mortplan/data/suites/``; see
``docs/compare.md`` for the format). :func:`load_suite` reads and checks one;
:func:`suite_entries` turns it into the concrete instances of a sweep, and
:func:`folder_entries` does the same for a folder of instance files.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import InputError, SuiteError
from ..model.instance import Instance
from ..model.settings import STABILITY_MODES, Stability, check_tilt
from ..scenarios import LAYOUTS, SCENARIOS, SIZE_KEY, describe, generate, scenario_name

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

_TOP_KEYS = {
    "name",
    "description",
    "backends",
    "time_limit",
    "stability",
    "tilt",
    "threads",
    "grace",
    "group",
    "execute",
}
_GROUP_KEYS = {"scenario", "layouts", "layers", "objects", "instances", "first_seed", "seeds"} | {
    "backends",
    "time_limit",
    "stability",
}


@dataclass(frozen=True)
class Group:
    """One block of a suite: a scenario at several sizes and layouts, each with the same seeds.

    ``backends``, ``time_limit`` and ``stability`` are None when the suite's value applies.
    """

    scenario: str
    layouts: tuple[str, ...]
    sizes: tuple[int, ...]
    seeds: tuple[int, ...]
    backends: tuple[str, ...] | None = None
    time_limit: float | None = None
    stability: Stability | None = None


@dataclass(frozen=True)
class Suite:
    """A checked suite file. ``grace`` is the extra wall time a run gets before it is killed."""

    name: str
    description: str
    backends: tuple[str, ...]
    time_limit: float
    stability: Stability = Stability.NONE
    threads: int = 1
    grace: float = 5.0
    groups: tuple[Group, ...] = ()
    source: str = "<suite>"
    #: also execute every plan with the simulated arm (mortplan.execution): exec_time_s, tool_path_m
    execute: bool = False
    #: degrees of tilt margin for every physics run (None: solve's default; 0: plain gravity)
    tilt: float | None = None


@dataclass(frozen=True)
class Entry:
    """One instance of a sweep, with what to run on it."""

    instance: Instance
    scenario: str
    layout: str
    seed: int | None
    backends: tuple[str, ...]
    time_limit: float
    stability: Stability
    tilt: float | None = None


def shipped_suites() -> list[str]:
    """Names of the suites shipped inside the package."""
    folder = resources.files("mortplan") / "data" / "suites"
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_suite(name_or_path: str) -> Suite:
    """A shipped suite by name (``quick``, ``paper``) or a user's suite file by path."""
    p = Path(name_or_path)
    if name_or_path in shipped_suites():
        res = resources.files("mortplan") / "data" / "suites" / f"{name_or_path}.toml"
        text, source = res.read_text(encoding="utf-8"), f"{name_or_path}.toml"
    elif p.is_file():
        try:
            text, source = p.read_text(encoding="utf-8"), str(p)
        except (OSError, UnicodeDecodeError) as e:
            raise SuiteError(f"{p}: cannot read: {e}") from None
    else:
        raise SuiteError(
            f"unknown suite {name_or_path!r}: expected one of {', '.join(shipped_suites())} or a suite TOML file"
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SuiteError(f"{source}: not TOML: {e}") from None
    return parse_suite(data, source)


def _str_list(val: Any, where: str, allowed: tuple[str, ...] | None = None) -> tuple[str, ...]:
    if isinstance(val, str):
        val = [val]
    if not isinstance(val, list) or not val or not all(isinstance(v, str) and v for v in val):
        raise SuiteError(f"{where}: expected a non-empty list of strings, got {val!r}")
    if allowed is not None:
        bad = [v for v in val if v not in allowed]
        if bad:
            raise SuiteError(f"{where}: expected values among {', '.join(allowed)}, got {bad[0]!r}")
    return tuple(val)


def _int_list(val: Any, where: str, minimum: int) -> tuple[int, ...]:
    if not isinstance(val, list) or not val or not all(isinstance(v, int) and not isinstance(v, bool) for v in val):
        raise SuiteError(f"{where}: expected a non-empty list of integers, got {val!r}")
    if any(v < minimum for v in val):
        raise SuiteError(f"{where}: expected integers >= {minimum}, got {val!r}")
    return tuple(val)


def _positive(val: Any, where: str) -> float:
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not val > 0:
        raise SuiteError(f"{where}: expected a positive number, got {val!r}")
    return float(val)


def _stability(val: Any, where: str) -> Stability:
    if val not in STABILITY_MODES:
        raise SuiteError(f"{where}: expected one of {', '.join(STABILITY_MODES)}, got {val!r}")
    return Stability.parse(val, where)


def _group(g: Any, where: str) -> Group:
    if not isinstance(g, dict):
        raise SuiteError(f"{where}: expected a table, got {g!r}")
    unknown = sorted(set(g) - _GROUP_KEYS)
    if unknown:
        raise SuiteError(f"{where}: unexpected key(s) {unknown}; expected among {sorted(_GROUP_KEYS)}")
    scenario = g.get("scenario")
    if scenario not in SCENARIOS:
        raise SuiteError(f"{where}.scenario: expected one of {', '.join(SCENARIOS)}, got {scenario!r}")
    key = SIZE_KEY[scenario]
    other = "objects" if key == "layers" else "layers"
    if other in g:
        raise SuiteError(f"{where}.{other}: {scenario} takes '{key}', not '{other}'")
    if key not in g:
        raise SuiteError(f"{where}.{key}: missing (the {scenario} sizes)")
    sizes = _int_list(g[key], f"{where}.{key}", 1)
    layouts = _str_list(g.get("layouts", list(LAYOUTS)), f"{where}.layouts", LAYOUTS)
    if "seeds" in g:
        if "instances" in g or "first_seed" in g:
            raise SuiteError(f"{where}: give either 'seeds' or 'instances' (+ 'first_seed'), not both")
        seeds = _int_list(g["seeds"], f"{where}.seeds", 0)
        if len(set(seeds)) != len(seeds):
            raise SuiteError(f"{where}.seeds: expected distinct seeds, got {list(seeds)}")
    else:
        count, first = g.get("instances", 1), g.get("first_seed", 0)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise SuiteError(f"{where}.instances: expected a positive integer, got {count!r}")
        if isinstance(first, bool) or not isinstance(first, int) or first < 0:
            raise SuiteError(f"{where}.first_seed: expected an integer >= 0, got {first!r}")
        seeds = tuple(range(first, first + count))
    return Group(
        scenario,
        layouts,
        sizes,
        seeds,
        _str_list(g["backends"], f"{where}.backends") if "backends" in g else None,
        _positive(g["time_limit"], f"{where}.time_limit") if "time_limit" in g else None,
        _stability(g["stability"], f"{where}.stability") if "stability" in g else None,
    )


def parse_suite(data: dict[str, Any], source: str = "<suite>") -> Suite:
    """Check a parsed suite table; every refusal names the file and the key."""
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise SuiteError(f"{source}: unexpected key(s) {unknown}; expected among {sorted(_TOP_KEYS)}")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise SuiteError(f"{source}: name: expected a non-empty string, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SuiteError(f"{source}: description: expected a string, got {description!r}")
    for key in ("backends", "time_limit"):
        if key not in data:
            raise SuiteError(f"{source}: {key}: missing")
    threads = data.get("threads", 1)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise SuiteError(f"{source}: threads: expected a positive integer, got {threads!r}")
    groups_in = data.get("group", [])
    if not isinstance(groups_in, list):
        raise SuiteError(f"{source}: group: expected an array of tables ([[group]]), got {groups_in!r}")
    groups = tuple(_group(g, f"{source}: group[{k}]") for k, g in enumerate(groups_in))
    execute = data.get("execute", False)
    if not isinstance(execute, bool):
        raise SuiteError(f"{source}: execute: expected true or false, got {execute!r}")
    tilt = data.get("tilt")
    if tilt is not None:
        try:
            tilt = check_tilt(tilt, f"{source}: tilt")
        except InputError as e:
            raise SuiteError(str(e)) from None
    return Suite(
        name,
        description,
        _str_list(data["backends"], f"{source}: backends"),
        _positive(data["time_limit"], f"{source}: time_limit"),
        _stability(data.get("stability", "none"), f"{source}: stability"),
        threads,
        _positive(data.get("grace", 5.0), f"{source}: grace"),
        groups,
        source,
        execute,
        tilt,
    )


def with_overrides(
    suite: Suite,
    backends: tuple[str, ...] | None = None,
    time_limit: float | None = None,
    stability: str | None = None,
) -> Suite:
    """The suite with command-line values replacing the suite's and every group's own."""
    mode = None if stability is None else _stability(stability, "--stability")
    if time_limit is not None:
        _positive(time_limit, "--time-limit")
    if backends is not None and not backends:
        raise SuiteError("--backends: expected a comma-separated list of backend names")
    groups = tuple(
        replace(
            g,
            backends=None if backends is not None else g.backends,
            time_limit=None if time_limit is not None else g.time_limit,
            stability=None if stability is not None else g.stability,
        )
        for g in suite.groups
    )
    return replace(
        suite,
        backends=backends if backends is not None else suite.backends,
        time_limit=time_limit if time_limit is not None else suite.time_limit,
        stability=mode if mode is not None else suite.stability,
        groups=groups,
    )


def suite_entries(suite: Suite, cache: Path | None = None) -> list[Entry]:
    """Every instance of the suite's groups (deterministic: same suite, same instances).

    With ``cache`` (a sweep's ``instances/`` folder), an instance already written there by an
    earlier run of the same sweep is read back instead of generated again (random piles of 40
    take about a second each to generate).
    """
    from ..model.io import load_instance

    entries = []
    for g in suite.groups:
        for layout in g.layouts:
            for size in g.sizes:
                for seed in g.seeds:
                    name = scenario_name(g.scenario, size, layout, seed)
                    cached = cache / f"{name}.json" if cache is not None else None
                    if cached is not None and cached.is_file():
                        inst = load_instance(cached)
                    else:
                        inst = generate(g.scenario, size, layout, seed)
                    entries.append(
                        Entry(
                            inst,
                            g.scenario,
                            layout,
                            seed,
                            g.backends or suite.backends,
                            g.time_limit or suite.time_limit,
                            g.stability or suite.stability,
                            suite.tilt,
                        )
                    )
    return _unique(entries, suite.source)


def _unique(entries: list[Entry], source: str) -> list[Entry]:
    seen: set[str] = set()
    for e in entries:
        if e.instance.name in seen:
            raise SuiteError(f"{source}: instance {e.instance.name!r} appears twice")
        seen.add(e.instance.name)
    return entries


def folder_entries(folder: str | Path, suite: Suite) -> list[Entry]:
    """Every instance in ``folder``: mortplan JSON files and upstream start/goal text pairs.

    The suite supplies backends, time limit and stability (its groups are not used).
    """
    from ..model.io import load_instance
    from ..model.upstream_format import find_pairs, read_pair

    d = Path(folder)
    if not d.is_dir():
        raise SuiteError(f"--instances {d}: not a folder")
    insts = [load_instance(p) for p in sorted(d.glob("*.json"))]
    insts += [read_pair(sp, gp) for sp, gp in find_pairs(d)]
    if not insts:
        raise SuiteError(f"--instances {d}: no instance files (*.json or start_<n>_<k>.txt + goal_<n>_<k>.txt)")
    entries = []
    for inst in insts:
        scenario, layout, seed = describe(inst)
        entries.append(
            Entry(inst, scenario, layout, seed, suite.backends, suite.time_limit, suite.stability, suite.tilt)
        )
    return _unique(entries, f"--instances {d}")
