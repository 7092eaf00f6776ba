"""The ``mortplan`` command: a thin shell over the Python API.

Exit codes: 0 success; 1 no plan (infeasible, timeout, ...) or an illegal plan;
2 bad input or usage. Input errors print one line, never a traceback, and leave no
partial output file behind.

Over 400 lines: one thin handler per subcommand (``mortplan --help`` lists them), each
only parsing options and calling the API; splitting them apart would scatter the one table
of commands a reader looks for.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import click

from .model.settings import CORE_SEARCH_THREADS, DEFAULT_THREADS, STABILITY_MODES
from .scenarios import LAYOUTS, SCENARIOS

EXIT_OK, EXIT_NO_PLAN, EXIT_BAD_INPUT = 0, 1, 2

#: help examples, kept as data: a test runs each of them
EXAMPLES = {
    "generate": "mortplan generate pyramid2d --layers 3 --layout in-place --seed 1 -o p.json",
    "solve": "mortplan solve p.json --backend naive -o plan.json",
    "validate": "mortplan validate p.json plan.json",
    "export-pddl": "mortplan export-pddl p.json -o p-pddl --encoding grounded",
    "render": "mortplan render p.json --plan plan.json -o plan.gif",
    "execute": "mortplan execute p.json plan.json -o run.json",
}


def _fail(msg: str) -> None:
    click.echo(f"mortplan: error: {msg}", err=True)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="mortplan")
def cli() -> None:
    """Plan optimal, stable rearrangements of block piles (MORT)."""


@cli.command()
@click.argument("scenario", type=click.Choice([*SCENARIOS, "blocksworld"]))
@click.option("--layers", type=click.IntRange(min=1), help="pyramid layers (pyramid2d, pyramid3d)")
@click.option("--blocks", type=click.IntRange(min=1), help="number of blocks (blocksworld: writes PDDL)")
@click.option("--partial", is_flag=True, help="blocksworld: keep only the goal's on facts (IPC 2000 style)")
@click.option("--objects", type=click.IntRange(min=1), help="number of cubes (random-pile)")
@click.option("--layout", type=click.Choice(LAYOUTS), default=LAYOUTS[0], show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", "output", required=True, type=click.Path(dir_okay=False), help="instance JSON to write")
def generate(scenario: str, layers: int | None, blocks: int | None, partial: bool, objects: int | None, layout: str,
             seed: int, output: str) -> None:
    """Write a seeded scenario instance (example: mortplan generate pyramid2d --layers 3 -o p.json).

    ``blocksworld --blocks N [--partial]`` writes a PDDL problem with uniformly random start and
    goal states, and the domain as domain.pddl beside it unless one is there.
    """
    from . import scenarios
    from .model.io import save_instance

    if scenario == "blocksworld":
        if blocks is None or layers is not None or objects is not None:
            raise click.UsageError("blocksworld takes --blocks N (and no --layers or --objects)")
        _generate_blocks(blocks, seed, partial, output)
        return
    if blocks is not None or partial:
        raise click.UsageError("--blocks and --partial go with blocksworld")
    if scenarios.SIZE_KEY[scenario] == "objects":
        if objects is None or layers is not None:
            raise click.UsageError(f"{scenario} takes --objects N (and no --layers)")
        inst = scenarios.generate(scenario, objects, layout, seed)
    else:
        if layers is None or objects is not None:
            raise click.UsageError(f"{scenario} takes --layers M (and no --objects)")
        inst = scenarios.generate(scenario, layers, layout, seed)
    save_instance(inst, output)
    click.echo(f"wrote {output}: {inst.name}, {len(inst)} objects")


def _generate_blocks(blocks: int, seed: int, partial: bool, output: str) -> None:
    from pathlib import Path

    from .model.io import write_text_atomic
    from .scenarios.blocksworld import domain_text, problem_text, random_problem

    p = random_problem(blocks, seed, partial)
    write_text_atomic(output, problem_text(p))
    domain = Path(output).parent / "domain.pddl"
    note = ""
    if not domain.exists():
        write_text_atomic(domain, domain_text())
        note = f" and {domain}"
    click.echo(f"wrote {output}{note}: {p.name}, {blocks} blocks, {'partial' if partial else 'complete'} goal")


@cli.command()
@click.argument("instance", type=click.Path())
@click.argument("plan", type=click.Path())
@click.option("--physics", is_flag=True, help="also replay the plan in a stability checker")
@click.option(
    "--checker",
    type=click.Choice(["pybullet", "static", "combined"]),
    default="pybullet",
    show_default=True,
    help="with --physics: which stability checker; pybullet and combined simulate the whole pile (the referee)",
)
@click.option(
    "--tilt",
    type=float,
    default=0.0,
    show_default=True,
    metavar="DEG",
    help="with --physics: each arrangement must stand with gravity tilted DEG degrees (pybullet: 8 directions)",
)
@click.option("--domain", default=None, type=click.Path(),
              help="INSTANCE is a blocksworld PDDL problem of this domain: check PLAN text with unified-planning")
@click.option("--robot", default=None, metavar="NAME",
              help="add the arm's access to the rule book: room for tool and wrist over every grasp (panda)")
@click.option("--scale", "robot_scale", type=float, default=None, metavar="M",
              help="with --robot: metres per instance unit (default 0.04, as execute)")
def validate(instance: str, plan: str, physics: bool, checker: str, tilt: float, domain: str | None,
             robot: str | None = None, robot_scale: float | None = None) -> None:
    """Check that PLAN is legal and solves INSTANCE (exit 0), or say which move fails (exit 1).

    PLAN is a mort-plan/1 JSON file or a planner's plan text: one (action args) per line, ';'
    comments, as Fast Downward's sas_plan, in either PDDL encoding's names (docs/pddl.md).

    With --physics, also name the first move after which the pile is unstable (exit 1).
    With --robot, a move is illegal when a neighbour blocks the arm's access to its grasp.

    With --domain, INSTANCE is a blocksworld PDDL problem and PLAN its plan text in the
    domain's actions, checked by unified-planning's sequential plan validator (docs/pddl.md).
    """
    if domain is not None:
        if physics:
            raise click.UsageError("--physics does not go with --domain (PDDL has no physics)")
        _validate_pddl(domain, instance, plan)
        return
    from .api import read_plan, robot_setting
    from .model.io import load_instance
    from .model.settings import check_tilt
    from .rules import validate as check

    tilt = check_tilt(tilt, "--tilt")
    arm = robot_setting(robot, robot_scale)
    inst = load_instance(instance)
    moves, lines = read_plan(inst, plan)
    verdict = check(inst, moves, robot=arm)
    where = ""
    if lines is not None and verdict.failed_move is not None:
        where = f" (line {lines[verdict.failed_move]} of the plan file)"
    click.echo(f"{plan}: {verdict}{where}")
    if not verdict.ok:
        raise click.exceptions.Exit(EXIT_NO_PLAN)
    if physics:
        from .physics import make_checker, replay

        with make_checker(checker, tilt=tilt) as chk:
            rep = replay(inst, moves, chk)
        shown = f"{checker}, tilt {tilt:g} degrees" if tilt else checker
        click.echo(f"{plan}: {rep.describe(moves, shown)}")
        if not rep.stable:
            raise click.exceptions.Exit(EXIT_NO_PLAN)


def _validate_pddl(domain: str, problem: str, plan: str) -> None:
    from .pddl.blocks_validate import validate_file
    from .pddl.blocksworld import read_domain, read_problem

    p = read_problem(read_domain(domain), problem)
    verdict, lines = validate_file(domain, p, plan)
    where = ""
    if verdict.failed_action is not None:
        where = f" (line {lines[verdict.failed_action - 1]} of the plan file)"
    click.echo(f"{plan}: {verdict}{where}")
    if not verdict.ok:
        raise click.exceptions.Exit(EXIT_NO_PLAN)


@cli.command()
@click.argument("instance", type=click.Path())
@click.option("--backend", default="sipp", show_default=True, help="planner name (see list-planners)")
@click.option("--stability", default=None, help=f"{' | '.join(STABILITY_MODES)} (default: the backend's own)")
@click.option("--time-limit", type=float, default=None, help="seconds")
@click.option("--threads", type=int, default=None,
              help=f"solver threads  [default: {DEFAULT_THREADS} CP-SAT workers, {CORE_SEARCH_THREADS} in sipp's core search]")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--tilt",
    type=float,
    default=None,
    metavar="DEG",
    help="with physics: every arrangement must stand with gravity tilted DEG degrees any way (default: a 0.5 degree static margin, else standing in pybullet in both referee settings; 0 = plain gravity)",
)
@click.option("--solver", default=None, help="sipp: cp-sat | mip (short for -O solver=...)")
@click.option(
    "-O",
    "--option",
    "planner_options",
    multiple=True,
    metavar="KEY=VALUE",
    help="a backend-specific option (list-planners --options shows each backend's)",
)
@click.option(
    "--max-buffers",
    type=int,
    default=None,
    metavar="K",
    help="sipp, greedy: at most K objects in the buffer at once (short for -O max_buffers=K)",
)
@click.option(
    "--objective",
    default=None,
    help="sipp: moves (default) | buffers (fewest running buffers, then moves) | time (fewest moves, then "
    "least predicted robot seconds); buffers and time with --stability none",
)
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False), help="plan JSON to write")
@click.option("--domain", default=None, type=click.Path(),
              help="INSTANCE is a blocksworld PDDL problem of this domain file (docs/pddl.md)")
@click.option("--pddl-plan", "pddl_plan", default=None, type=click.Path(dir_okay=False),
              help="also write the plan as IPC plan text (the domain's actions; MORT's lifted domain for a JSON instance)")
@click.option("--robot", default=None, metavar="NAME",
              help="add the arm's access to the rule book: room for tool and wrist over every grasp (panda)")
@click.option("--scale", "robot_scale", type=float, default=None, metavar="M",
              help="with --robot: metres per instance unit (default 0.04, as execute)")
def solve(
    instance: str,
    backend: str,
    stability: str | None,
    time_limit: float | None,
    threads: int | None,
    seed: int,
    tilt: float | None,
    solver: str | None,
    planner_options: tuple[str, ...],
    max_buffers: int | None,
    objective: str | None,
    output: str | None,
    domain: str | None = None,
    pddl_plan: str | None = None,
    robot: str | None = None,
    robot_scale: float | None = None,
) -> None:
    """Plan a rearrangement of INSTANCE and print a summary (exit 0 plan found, 1 none).

    INSTANCE is a mort-instance/1 JSON file, or with --domain a blocksworld PDDL problem.
    With --robot panda, the plan leaves the arm room over every grasp, so `execute` at the
    same --scale does not hit a neighbouring stack (docs/format.md, "Access").
    """
    from .api import solve as run
    from .model.io import load_instance, save_plan

    extra = _key_values(planner_options, "-O")
    if solver:
        extra["solver"] = solver
    if max_buffers is not None:
        extra["max_buffers"] = max_buffers
    if objective is not None:
        extra["objective"] = objective
    if domain is None and instance.lower().endswith(".pddl"):
        raise click.UsageError(f"{instance} is PDDL: give its domain with --domain DOMAIN.pddl")
    if domain is not None:
        if tilt is not None:
            raise click.UsageError("--tilt does not go with --domain (PDDL has no physics)")
        _solve_pddl(domain, instance, backend, stability, time_limit, threads, seed, extra, output, pddl_plan)
        return
    inst = load_instance(instance)
    # an anytime run shows its progress on stderr
    progress = _print_progress if time_limit is not None else None
    res = run(
        inst,
        backend,
        time_limit=time_limit,
        threads=threads,
        seed=seed,
        stability=stability,
        tilt=tilt,
        progress=progress,
        robot=robot,
        scale=robot_scale,
        **extra,
    )
    click.echo(summary(res))
    if output:
        save_plan(res, output)
        click.echo(f"wrote {output}")
    if pddl_plan and res.status.has_plan:
        from .pddl.blocks_mort import plan_text
        from .pddl.plan_export import mort_actions

        _write_text(pddl_plan, plan_text(_native_actions(instance, inst, res.moves) or mort_actions(inst, res.moves)))
        click.echo(f"wrote {pddl_plan}")
    if not res.status.has_plan:
        raise click.exceptions.Exit(EXIT_NO_PLAN)


def _native_actions(path: str, inst, moves):  # noqa: ANN001, ANN202 - model values, imported lazily
    """For an instance made by import-pddl whose source files are still there: the moves as the domain's actions."""
    import json
    from pathlib import Path

    try:
        meta = json.loads(Path(path).read_text(encoding="utf-8")).get("meta") or {}
    except (OSError, ValueError):
        return None
    if meta.get("source") != "blocksworld-pddl":
        return None
    from .planners.blocks import load
    from .pddl.blocks_mort import plan_actions

    base = Path(path).parent
    dom, prob = (base / meta.get("domain_file", ""), base / meta.get("problem_file", ""))
    if not (dom.is_file() and prob.is_file()):
        _warn(f"{path}: the PDDL files it was imported from are gone; writing the plan in MORT's lifted domain")
        return None
    bi = load(dom, prob)
    if bi.instance.ids != inst.ids:
        return None
    return plan_actions(bi, moves)


def _write_text(path: str, text: str) -> None:
    from .model.io import write_text_atomic

    write_text_atomic(path, text)


def _solve_pddl(domain: str, problem: str, backend: str, stability: str | None, time_limit: float | None,
                threads: int | None, seed: int, extra: dict, output: str | None, pddl_plan: str | None) -> None:
    from .api import solve_pddl
    from .model.io import save_plan
    from .pddl.blocks_mort import plan_text

    progress = _print_progress if time_limit is not None else None
    run = solve_pddl(domain, problem, backend, time_limit=time_limit, threads=threads, seed=seed,
                     stability=stability, progress=progress, **extra)
    res = run.result
    line = summary(res)
    if not res.moves and res.status.has_plan:  # a symbolic engine's plan: domain actions, no MORT moves
        line = line.replace(f"moves {res.num_moves}, buffer moves {res.buffer_moves}",
                            f"block moves {res.stats.get('block_moves')}")
    click.echo(f"{line}, plan length {run.plan_length} ({run.imported.problem.domain.style})")
    if output:
        save_plan(res, output)
        click.echo(f"wrote {output}")
    if pddl_plan and res.status.has_plan:
        _write_text(pddl_plan, plan_text(run.actions))
        click.echo(f"wrote {pddl_plan}")
    if not res.status.has_plan:
        raise click.exceptions.Exit(EXIT_NO_PLAN)


@cli.command("import-pddl")
@click.argument("domain", type=click.Path())
@click.argument("problem", type=click.Path())
@click.option("-o", "--output", "output", required=True, type=click.Path(dir_okay=False), help="instance JSON to write")
def import_pddl(domain: str, problem: str, output: str) -> None:
    """Import a blocksworld PDDL problem as a MORT instance of unit cubes (docs/pddl.md, "Blocksworld import")."""
    import os

    from .model.io import instance_to_json, write_json_atomic
    from .planners.blocks import load

    bi = load(domain, problem)
    data = instance_to_json(bi.instance)
    here = os.path.dirname(os.path.abspath(output))
    data["meta"] = bi.meta(os.path.relpath(os.path.abspath(domain), here), os.path.relpath(os.path.abspath(problem), here))
    write_json_atomic(output, data)
    p = bi.problem
    click.echo(f"wrote {output}: {bi.instance.name}, {len(p.blocks)} blocks, {len(p.start)} start towers, "
               f"{'complete' if p.complete else 'partial'} goal, {len(bi.staying)} blocks stay ({p.domain.style})")


def _print_progress(event: dict) -> None:
    click.echo(
        f"{event['elapsed_s']:8.2f} s  incumbent {event['incumbent']} moves, bound {event['bound']}, "
        f"gap {100 * event['gap']:.2f} %",
        err=True,
    )


def _key_values(pairs: Sequence[str], flag: str) -> dict[str, str]:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise click.UsageError(f"{flag} takes KEY=VALUE, got {pair!r}")
        out[key.strip()] = value.strip()
    return out


def summary(res) -> str:  # noqa: ANN001 - PlanResult, imported lazily
    """One readable line per plan result."""
    s = res.stats
    parts = [
        f"{res.instance}: {res.planner}",
        f"status {res.status.value}",
        f"moves {res.num_moves}",
        f"buffer moves {res.buffer_moves}",
        f"time {s.get('time_s', 0):.3f} s",
    ]
    if res.status.has_plan:
        parts.append(f"running buffers {res.running_buffers}")
    if "gap" in s:
        parts.append(f"gap {s['gap']:.3g}")
    if "error" in s:
        parts.append(f"error: {s['error']}")
    elif "reason" in s and not res.status.has_plan:
        parts.append(f"reason: {s['reason']}")
    return ", ".join(parts)


@cli.command("list-planners")
@click.option("--options", "show_options", is_flag=True, help="also list each backend's -O options")
def list_planners(show_options: bool) -> None:
    """List the registered planner backends, whether each can run here, and how to install a missing one."""
    from .planners.registry import PLANNERS, get_planner

    for name in PLANNERS:
        p = get_planner(name)
        missing = p.missing()
        state = "installed" if missing is None else "MISSING"
        click.echo(f"{name:20s} {state:10s} {p.description}")
        if missing is not None:
            click.echo(f"{'':31s} -> {missing}")
        if show_options:
            for o in p.extra_options:
                choices = f" ({' | '.join(map(str, o.choices))})" if o.choices else ""
                click.echo(f"{'':22s}-O {o.name}=...{choices}: {o.help} [default: {o.describe_default()}]")


def _warn(msg: str) -> None:
    from .errors import warn

    warn(msg)


@cli.command()
@click.option("--suite", default=None, help="quick | paper | a suite TOML file  [default: quick]")
@click.option("--instances", default=None, type=click.Path(),
              help="folder of instance files (*.json, or start_<n>_<k>.txt + goal_<n>_<k>.txt) to run instead")
@click.option("--backends", default=None, help="comma-separated backend names  [default: the suite's]")
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="runs at a time  [default: CPU count]")
@click.option("--time-limit", type=float, default=None, help="seconds per run  [default: the suite's]")
@click.option("--stability", type=click.Choice(STABILITY_MODES), default=None,
              help="for every run  [default: the suite's]")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local", show_default=True)
@click.option("--scheduler", default=None, help="with --executor dask: the scheduler address")
@click.option("--execute", "execute_plans", is_flag=True,
              help="also execute every plan with the simulated arm (exec_time_s, tool_path_m; docs/execute.md)")
@click.option("--pddl", "pddl_dir", default=None, type=click.Path(),
              help="folder of blocksworld PDDL (domain.pddl + problems) to run instead  [backends: sipp,greedy,fast-downward]")
@click.option("-o", "--output", "output", required=True, type=click.Path(file_okay=False), help="folder to write into")
@click.option("--robot", default=None, metavar="NAME",
              help="add the arm's access to every run's rule book (panda; docs/format.md, Access)")
@click.option("--scale", "robot_scale", type=float, default=None, metavar="M",
              help="with --robot: metres per instance unit (default 0.04, as execute)")
def compare(
    suite: str | None,
    instances: str | None,
    backends: str | None,
    jobs: int | None,
    time_limit: float | None,
    stability: str | None,
    executor: str,
    scheduler: str | None,
    execute_plans: bool,
    output: str,
    pddl_dir: str | None = None,
    robot: str | None = None,
    robot_scale: float | None = None,
) -> None:
    """Run a suite's backends on its instances; results, plans and a report go to OUTPUT (docs/compare.md).

    Re-running the same command resumes where it stopped. With --pddl DIR, every backend runs on
    every blocksworld problem of DIR (one after another, rerun whole; docs/pddl.md).
    """
    from pathlib import Path

    if pddl_dir is not None:
        if suite is not None or instances is not None or execute_plans:
            raise click.UsageError("--pddl DIR takes no --suite, --instances or --execute")
        from .bench.pddl_compare import compare_pddl

        names = tuple(b.strip() for b in backends.split(",") if b.strip()) if backends else None
        rows = compare_pddl(pddl_dir, output, names, time_limit, notify=lambda m: click.echo(m))
        solved = sum(1 for r in rows if r.plan_length is not None)
        click.echo(f"{len(rows)} runs, {solved} with a plan; results.csv, plans/ and report.md in {output}")
        return

    from .bench.report import build_report
    from .bench.runner import compare as run
    from .model.settings import available_cpus

    names = tuple(b.strip() for b in backends.split(",") if b.strip()) if backends is not None else None
    from .api import robot_setting

    arm = robot_setting(robot, robot_scale)
    summary = run(suite, output, instances=instances, backends=names, time_limit=time_limit, stability=stability,
                  jobs=jobs or available_cpus(), executor=executor, scheduler=scheduler, notify=_warn,
                  execute=execute_plans, robot=arm)
    click.echo(summary.line())
    if summary.interrupted:
        raise click.Abort()
    files = build_report(output, notify=_warn)
    click.echo(f"report: {files.html} and {files.markdown.name}, {len(files.plots)} plots in {Path(output) / 'plots'}")
    if summary.illegal:
        raise click.exceptions.Exit(EXIT_NO_PLAN)


@cli.command()
@click.argument("directory", type=click.Path())
def report(directory: str) -> None:
    """Rebuild DIRECTORY/report.md, report.html and plots/ from DIRECTORY/results.csv alone."""
    from .bench.report import build_report

    files = build_report(directory, notify=_warn)
    click.echo(f"report: {files.html} and {files.markdown.name} from {files.rows} rows, {len(files.plots)} plots")


@cli.command("export-pddl")
@click.argument("instance", required=False, type=click.Path())
@click.option("--suite", default=None, help="export every instance of a folder (*.json) or a benchmark suite")
@click.option("--encoding", type=click.Choice(["lifted", "grounded"]), default="lifted", show_default=True)
@click.option("-o", "--output", "output", default=None, type=click.Path(), help="folder to write into")
@click.option("--benchmark", "benchmark", default=None, type=click.Path(file_okay=False),
              help="with --suite: write an IPC-style benchmark (both encodings, optima.csv, README) into this folder")
@click.option("--time-limit", type=float, default=60.0, show_default=True,
              help="with --benchmark: seconds sipp gets to prove each optimum")
@click.option("--robot", default=None, metavar="NAME",
              help="INSTANCE only: write the arm's access into the preconditions (panda)")
@click.option("--scale", "robot_scale", type=float, default=None, metavar="M",
              help="with --robot: metres per instance unit (default 0.04, as execute)")
def export_pddl(
    instance: str | None, suite: str | None, encoding: str, output: str | None, benchmark: str | None, time_limit: float,
    robot: str | None = None, robot_scale: float | None = None,
) -> None:
    """Write INSTANCE as OUTPUT/domain.pddl + OUTPUT/problem.pddl, or a --suite as OUTPUT/<name>/ (docs/pddl.md).

    With --suite and --benchmark DIR: MORT as a PDDL benchmark with sipp's certified optima.
    """
    from .api import robot_setting
    from .bench.pddl_suite import export_suite
    from .graphs import dependencies
    from .model.io import load_instance
    from .pddl.export import export, write_task

    if (instance is None) == (suite is None):
        raise click.UsageError("export-pddl takes an INSTANCE file or --suite FOLDER_OR_NAME (exactly one)")
    arm = robot_setting(robot, robot_scale)
    if arm is not None and suite is not None:
        raise click.UsageError("--robot goes with one INSTANCE (not --suite)")
    if benchmark is not None:
        if suite is None or output is not None:
            raise click.UsageError("--benchmark DIR goes with --suite (and takes no INSTANCE or -o)")
        from .bench.pddl_suite import export_benchmark

        written = export_benchmark(suite, benchmark, time_limit=time_limit)
        problems = sum(1 for p in written if p.suffix == ".json")
        click.echo(f"wrote {problems} problem(s), optima.csv and README.md to {benchmark}/")
        return
    if output is None:
        raise click.UsageError("export-pddl needs -o FOLDER (or --suite ... --benchmark DIR)")
    if suite is not None:
        written, skipped = export_suite(suite, output, encoding)
        for p in skipped:
            click.echo(f"skipped {p}: not an instance file")
        click.echo(f"wrote {len(written)} instance(s) to {output}/ ({encoding} encoding)")
        return
    inst = load_instance(instance)
    task = export(inst, encoding, dependencies(inst, arm))
    domain, problem = write_task(task, output)
    click.echo(f"wrote {domain} and {problem} ({encoding} encoding)")


@cli.command()
@click.argument("instance", type=click.Path())
@click.option("--plan", "plan", default=None, type=click.Path(), help="plan JSON: draw one frame per move")
@click.option("--physics", is_flag=True, help="with --plan: mark steps after which the pile is unstable, in red")
@click.option("--checker", default="pybullet", show_default=True, help="with --physics: static | pybullet | combined")
@click.option("-o", "--output", "output", required=True, type=click.Path(),
              help="FILE.png (start/goal picture), or with --plan FILE.gif or DIR/ (step-000.png ...)")
def render(instance: str, plan: str | None, physics: bool, checker: str, output: str) -> None:
    """Draw INSTANCE's start and goal side by side, or with --plan every step of PLAN (docs/render.md)."""
    from .errors import InputError
    from .model.io import load_instance, load_plan

    if plan is None:
        if physics:
            raise click.UsageError("--physics needs --plan")
        if not output.lower().endswith(".png"):
            raise click.UsageError(f"-o {output}: expected a .png file (or use --plan for .gif / DIR/)")
    inst = load_instance(instance)
    if plan is None:
        from .render import render_instance

        render_instance(inst, output)
        click.echo(f"wrote {output}: start and goal of {inst.name}, {len(inst)} objects")
        return
    from .errors import IllegalPlanError
    from .render import physics_unstable_steps, plan_output_kind, render_plan

    plan_output_kind(output)
    res = load_plan(plan)
    if res.instance is not None and res.instance != inst.name:
        raise InputError(f"{plan}: plan is for instance {res.instance!r}, not {inst.name!r} ({instance})")
    try:
        unstable = physics_unstable_steps(inst, res.moves, checker) if physics else frozenset()
        frames = render_plan(inst, res.moves, output, unstable)
    except IllegalPlanError as e:
        raise IllegalPlanError(f"{plan}: {e}; nothing drawn") from None
    note = f", unstable after step(s) {', '.join(map(str, sorted(unstable)))}" if unstable else ""
    click.echo(f"wrote {output}: {frames} frames ({len(res.moves)} moves){note}")


@cli.command()
@click.argument("instance", type=click.Path())
@click.argument("plan", type=click.Path())
@click.option("--robot", default="panda", show_default=True, help="the arm (a model from the pybullet wheel)")
@click.option("--scale", type=float, default=None, help="metres per instance unit  [default: 0.04]")
@click.option("--speed", type=float, default=1.0, show_default=True,
              help="fraction of the arm's published joint velocity limits, in (0, 1]")
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False), help="report JSON (mort-execution/1)")
@click.option("--gif", type=click.Path(dir_okay=False), help="storyboard GIF, one frame per move")
def execute(instance: str, plan: str, robot: str, scale: float | None, speed: float, output: str | None,
            gif: str | None) -> None:
    """Execute PLAN on INSTANCE with a simulated arm in pybullet (exit 0 every move passed its checks,
    1 at the first failing move; docs/execute.md)."""
    from .api import execute as run
    from .errors import InputError
    from .model.io import load_instance, load_plan

    if gif is not None and not gif.lower().endswith(".gif"):
        raise click.UsageError(f"--gif {gif}: expected a .gif file")
    inst = load_instance(instance)
    res = load_plan(plan)
    if res.instance != inst.name:
        raise InputError(f"{plan}: plan is for instance {res.instance!r}, not {inst.name!r} ({instance})")
    # a plan made for a cell of K buffer slots (--max-buffers K) is executed with K slots
    slots = res.stats.get("max_buffers")
    slots = slots if isinstance(slots, int) and not isinstance(slots, bool) else None
    report = run(inst, res.moves, robot=robot, scale=scale, speed=speed, gif=gif, buffer_slots=slots)
    click.echo(report.describe())
    if output:
        from .execution import write_report

        write_report(report, output)
        click.echo(f"wrote {output}")
    if gif:
        click.echo(f"wrote {gif}")
    if not report.ok:
        _fail(report.describe())
        raise click.exceptions.Exit(EXIT_NO_PLAN)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code (tests call this in-process)."""
    from .errors import InputError, MortError

    try:
        rv = cli.main(args=list(argv) if argv is not None else None, prog_name="mortplan", standalone_mode=False)
        return int(rv) if isinstance(rv, int) else EXIT_OK
    except click.exceptions.Exit as e:
        return e.exit_code
    except click.UsageError as e:
        _fail(e.format_message())
        return EXIT_BAD_INPUT
    except click.Abort:
        _fail("interrupted")
        return 130
    except InputError as e:
        _fail(str(e))
        return EXIT_BAD_INPUT
    except MortError as e:
        _fail(str(e))
        return EXIT_NO_PLAN


def entry() -> None:
    sys.exit(main())
