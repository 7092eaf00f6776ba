"""The ``mortplan`` command: a thin shell over the Python API.

Exit codes: 0 success; 1 no plan (infeasible, timeout, ...) or an illegal plan;
2 bad input or usage. Input errors print one line, never a traceback, and leave no
partial output file behind.

Over 400 lines: one thin handler per subcommand (ten of them, ``execute`` the latest), each
only parsing options and calling the API; splitting them apart would scatter the one table
of commands a reader looks for.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import click

from .model.settings import STABILITY_MODES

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
@click.argument("scenario", type=click.Choice(["pyramid2d", "pyramid3d", "random-pile"]))
@click.option("--layers", type=click.IntRange(min=1), help="pyramid layers (pyramid2d, pyramid3d)")
@click.option("--objects", type=click.IntRange(min=1), help="number of cubes (random-pile)")
@click.option("--layout", type=click.Choice(["in-place", "disjoint"]), default="in-place", show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", "output", required=True, type=click.Path(dir_okay=False), help="instance JSON to write")
def generate(scenario: str, layers: int | None, objects: int | None, layout: str, seed: int, output: str) -> None:
    """Write a seeded scenario instance (example: mortplan generate pyramid2d --layers 3 -o p.json)."""
    from . import scenarios
    from .model.io import save_instance

    if scenario == "random-pile":
        if objects is None or layers is not None:
            raise click.UsageError("random-pile takes --objects N (and no --layers)")
        inst = scenarios.random_pile(objects, layout, seed)
    else:
        if layers is None or objects is not None:
            raise click.UsageError(f"{scenario} takes --layers M (and no --objects)")
        inst = getattr(scenarios, scenario)(layers, layout, seed)
    save_instance(inst, output)
    click.echo(f"wrote {output}: {inst.name}, {len(inst)} objects")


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
@click.option("--robot", default=None, metavar="NAME",
              help="add the arm's access to the rule book: room for tool and wrist over every grasp (panda)")
@click.option("--scale", "robot_scale", type=float, default=None, metavar="M",
              help="with --robot: metres per instance unit (default 0.04, as execute)")
def validate(instance: str, plan: str, physics: bool, checker: str, tilt: float, robot: str | None,
             robot_scale: float | None) -> None:
    """Check that PLAN is legal and solves INSTANCE (exit 0), or say which move fails (exit 1).

    PLAN is a mort-plan/1 JSON file or a planner's plan text: one (action args) per line, ';'
    comments, as Fast Downward's sas_plan, in either PDDL encoding's names (docs/pddl.md).

    With --physics, also name the first move after which the pile is unstable (exit 1).
    With --robot, a move is illegal when a neighbour blocks the arm's access to its grasp.
    """
    from .api import read_plan, robot_setting
    from .errors import InputError
    from .model.io import load_instance
    from .rules import validate as check

    if not 0.0 <= tilt < 30.0:
        raise InputError(f"--tilt: expected degrees in [0, 30), got {tilt:g}")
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


def _planner_choices() -> list[str]:
    from .planners.registry import planner_names

    return planner_names()


@cli.command()
@click.argument("instance", type=click.Path())
@click.option("--backend", default="sipp", show_default=True, help="planner name (see list-planners)")
@click.option("--stability", default=None, help=f"{' | '.join(STABILITY_MODES)} (default: the backend's own)")
@click.option("--time-limit", type=float, default=None, help="seconds")
@click.option("--threads", type=int, default=None)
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
@click.option("-o", "--output", "output", type=click.Path(dir_okay=False), help="plan JSON to write")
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
    output: str | None,
    robot: str | None,
    robot_scale: float | None,
) -> None:
    """Plan a rearrangement of INSTANCE and print a summary (exit 0 plan found, 1 none).

    With --robot panda, the plan leaves the arm room over every grasp, so `execute` at the
    same --scale does not hit a neighbouring stack (docs/format.md, "Access").
    """
    from .api import solve as run
    from .model.io import load_instance, save_plan

    extra = _key_values(planner_options, "-O")
    if solver:
        extra["solver"] = solver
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
    if not res.status.has_plan:
        raise click.exceptions.Exit(EXIT_NO_PLAN)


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
                click.echo(f"{'':22s}-O {o.name}=...{choices}: {o.help} [default: {o.default}]")


def _warn(msg: str) -> None:
    from .errors import warn

    warn(msg)


def _cpu_count() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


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
    robot: str | None = None,
    robot_scale: float | None = None,
) -> None:
    """Run a suite's backends on its instances; results, plans and a report go to OUTPUT (docs/compare.md).

    Re-running the same command resumes where it stopped.
    """
    from pathlib import Path

    from .bench.report import build_report
    from .bench.runner import compare as run

    names = tuple(b.strip() for b in backends.split(",") if b.strip()) if backends is not None else None
    from .api import robot_setting

    arm = robot_setting(robot, robot_scale)
    summary = run(suite, output, instances=instances, backends=names, time_limit=time_limit, stability=stability,
                  jobs=jobs or _cpu_count(), executor=executor, scheduler=scheduler, notify=_warn,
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
    from .render import IllegalPlanError, physics_unstable_steps, plan_output_kind, render_plan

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
    report = run(inst, res.moves, robot=robot, scale=scale, speed=speed, gif=gif)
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
