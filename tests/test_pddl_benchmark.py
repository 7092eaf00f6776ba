"""MORT as a PDDL benchmark: optima.csv equals the exhaustive optimum, re-export is byte-identical,
and a plan Fast Downward writes when run directly on the exported files validates (a corrupted
one is refused, naming its line)."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
from bfs import optimum
from instances import small_random

from mortplan.cli import main
from mortplan.model.io import save_instance

SEEDS = range(6)


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """A folder of small random instances exported as a benchmark (through the CLI)."""
    root = tmp_path_factory.mktemp("bench")
    src = root / "small"
    src.mkdir()
    for seed in SEEDS:
        save_instance(small_random(seed), src / f"small-{seed}.json")
    assert main(["export-pddl", "--suite", str(src), "--benchmark", str(root / "out")]) == 0
    return src, root / "out"


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_the_certificate_is_the_exhaustive_optimum(bench):
    src, out = bench
    with open(out / "optima.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["problem", "objects", "optimal_length", "status"]
    assert [r["problem"] for r in rows] == [f"p{k:02d}" for k in range(1, len(SEEDS) + 1)]
    for seed, row in zip(SEEDS, rows, strict=True):
        inst = small_random(seed)  # folder order is file-name order: small-0 ... small-5
        best = optimum(inst)
        assert best is not None
        assert (row["status"], int(row["optimal_length"]), int(row["objects"])) == ("optimal", best[0], len(inst))


def test_every_problem_has_both_encodings_its_instance_and_a_readme_line(bench):
    src, out = bench
    names = set(_files(out))
    assert {"domain.pddl", "optima.csv", "README.md"} <= names
    readme = (out / "README.md").read_text()
    for k, seed in enumerate(SEEDS, 1):
        key = f"p{k:02d}"
        assert {f"{key}.pddl", f"{key}-grounded-domain.pddl", f"{key}-grounded.pddl", f"{key}.json"} <= names
        assert (out / f"{key}.json").read_bytes().decode() and f"file `small-{seed}.json` of `small/`" in readme
    assert len(names) == 3 + 4 * len(SEEDS)


def test_a_second_parser_reads_the_lifted_and_grounded_files(bench):
    from pddl import parse_domain, parse_problem

    _, out = bench
    assert parse_domain(out / "domain.pddl").name == "mort"
    assert parse_problem(out / "p01.pddl").name.startswith("mort-")
    dom = parse_domain(out / "p01-grounded-domain.pddl")
    assert all(not a.parameters for a in dom.actions)
    parse_problem(out / "p01-grounded.pddl")


def test_re_export_is_byte_identical_in_place_and_under_another_hash_seed(bench, tmp_path):
    src, out = bench
    before = _files(out)
    assert main(["export-pddl", "--suite", str(src), "--benchmark", str(out)]) == 0
    assert _files(out) == before
    env = dict(os.environ, PYTHONHASHSEED="12345", PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    code = "import sys; from mortplan.cli import main; sys.exit(main(sys.argv[1:]))"
    again = tmp_path / "again"
    args = ["export-pddl", "--suite", str(src), "--benchmark", str(again)]
    subprocess.run([sys.executable, "-c", code, *args], env=env, check=True, capture_output=True)
    assert _files(again) == before


def test_benchmark_usage_errors_are_one_line(tmp_path, capsys):
    inst = tmp_path / "p.json"
    save_instance(small_random(0), inst)
    assert main(["export-pddl", str(inst), "--benchmark", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--benchmark DIR goes with --suite" in err
    assert not (tmp_path / "b").exists()


def _fast_downward(tmp: Path, before: list[str], domain: Path, problem: Path, after: list[str]) -> str:
    """Run the Fast Downward driver the up-fast-downward wheel ships, directly, as a user would."""
    import up_fast_downward

    driver = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
    subprocess.run(
        [sys.executable, str(driver), *before, str(domain), str(problem), *after],
        cwd=tmp,
        check=True,
        capture_output=True,
        timeout=120,
    )
    return (tmp / "sas_plan").read_text()


@pytest.mark.parametrize("encoding", ["lifted", "grounded"])
def test_a_plan_fast_downward_wrote_validates_and_corruptions_are_refused(bench, tmp_path, encoding, capsys):
    _, out = bench
    if encoding == "lifted":  # LAMA handles the lifted domain's axioms
        plan = _fast_downward(tmp_path, ["--alias", "lama-first"], out / "domain.pddl", out / "p04.pddl", [])
    else:  # the optimal configuration on the grounded STRIPS variant
        grounded = (out / "p04-grounded-domain.pddl", out / "p04-grounded.pddl")
        plan = _fast_downward(tmp_path, [], *grounded, ["--search", "astar(lmcut())"])
    assert plan.rstrip().splitlines()[-1].startswith("; cost = ")
    inst = str(out / "p04.json")
    good = tmp_path / "sas_plan"
    assert main(["validate", inst, str(good)]) == 0
    assert "plan is legal and solves the instance" in capsys.readouterr().out
    steps = plan.splitlines()
    if encoding == "grounded":
        with open(out / "optima.csv", newline="") as f:
            best = next(r for r in csv.DictReader(f) if r["problem"] == "p04")
        assert len([s for s in steps if s.startswith("(")]) == int(best["optimal_length"])

    unknown = tmp_path / "unknown.plan"
    bad = "(start-to-buffer o-nosuchblock)" if encoding == "lifted" else "(start-to-buffer-o-nosuchblock)"
    unknown.write_text("\n".join([*steps[:2], bad, *steps[3:]]) + "\n")
    assert main(["validate", inst, str(unknown)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{unknown}: line 3: " in err and "nosuchblock" in err

    twice = tmp_path / "twice.plan"  # the first move again, after a comment line: its object has left
    twice.write_text("\n".join([steps[0], "; moved already", *steps]) + "\n")
    assert main(["validate", inst, str(twice)]) == 1
    assert "move 2 (1-based) is illegal" in (said := capsys.readouterr().out) and "(line 3 of the plan file)" in said

    short = tmp_path / "short.plan"  # legal moves that stop short of the goal, naming no line
    short.write_text("\n".join(steps[:1]) + "\n")
    assert main(["validate", inst, str(short)]) == 1

    garbage = tmp_path / "garbage.plan"
    garbage.write_text(steps[0] + "\nstart-to-goal o-o1\n")
    assert main(["validate", inst, str(garbage)]) == 2
    assert "line 2: expected '(action arg ...)'" in capsys.readouterr().err
