"""The package's architecture, computed from its code: no import cycles, arrows run downwards.

Every import counts, the lazy ones inside functions too: a cycle through a lazy import
is still two modules that each need the other.
"""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import networkx as nx

import mortplan

ROOT = Path(mortplan.__file__).parent
MAX_LINES = 400

#: layers from the bottom up: a module may import from its own layer and the ones below
LAYERS = [
    {"errors", "model", "procs"},
    {"graphs", "rules"},
    {"scenarios", "physics", "pddl"},
    {"planners"},
    {"api", "render", "execution"},
    {"bench"},
    {"cli", "__main__"},
]


def module_name(path: Path) -> str:
    parts = ["mortplan", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's modules that ``name`` imports (``from pkg import sub`` names the submodule)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.add(sub if sub in known else target)
    return {m for m in out if m in known and m != name}


def graph() -> nx.DiGraph:
    mods = modules()
    g = nx.DiGraph()
    g.add_nodes_from(mods)
    for name, path in mods.items():
        g.add_edges_from((name, dep) for dep in imports(name, path, set(mods)))
    return g


def layer(name: str) -> int:
    top = name.split(".")[1] if "." in name else ""
    return next(k for k, names in enumerate(LAYERS) if top in names)


def test_the_graph_is_read_from_the_code():
    g = graph()
    # spot checks that the reader sees absolute, relative and lazy imports
    assert g.has_edge("mortplan.planners.base", "mortplan.rules")
    assert g.has_edge("mortplan.cli", "mortplan.api")  # lazy, inside a command
    assert g.has_edge("mortplan.planners.sipp", "mortplan.planners.sipp.solve")
    assert len(g) > 40


def test_no_import_cycle_between_modules():
    g = graph()
    # a package's __init__ re-exporting its submodules is not a cycle unless a submodule
    # needs the package back; the graph keeps both arrows, so any cycle is a real one
    cycles = sorted(sorted(c) for c in nx.simple_cycles(g))
    assert cycles == [], f"import cycles: {cycles[:5]}"


def test_arrows_run_from_the_cli_down_to_the_model():
    upward = sorted((a, b) for a, b in graph().edges if a != "mortplan" and b != "mortplan" and layer(a) < layer(b))
    assert upward == [], f"imports that run upwards: {upward}"


def test_every_top_level_part_has_a_layer():
    for name in modules():
        if name != "mortplan":
            layer(name)


def test_no_module_over_400_lines_without_a_reason():
    long = []
    for name, path in modules().items():
        text = path.read_text(encoding="utf-8")
        if text.count("\n") > MAX_LINES:
            doc = ast.get_docstring(ast.parse(text)) or ""
            if "Over 400 lines" not in doc:
                long.append(name)
    assert long == [], f"modules over {MAX_LINES} lines with no reason in their docstring: {long}"


def test_the_rule_table_names_modules_and_names_that_exist():
    import importlib
    import re

    doc = (ROOT.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    cells = re.findall(r"`(mortplan/[\w/]+\.py)`(?: \(([^)]*)\))?", doc)
    assert len(cells) >= 12
    for path, names in cells:
        assert (ROOT.parent / path).is_file(), path
        module = importlib.import_module(path[:-3].replace("/", ".").removesuffix(".__init__"))
        for name in re.findall(r"`([A-Za-z_][\w.]*)`", names):
            obj = module
            for part in name.split("."):
                obj = getattr(obj, part)


# --- measurement code stays outside the product -----------------------------------------------

REPO = ROOT.parent
BENCHMARKS = REPO / "benchmarks"


def test_measurement_scripts_live_outside_the_package():
    assert not (ROOT / "benchmarks").exists(), "mortplan/benchmarks/ is back: scripts go in the top-level benchmarks/"
    assert sorted(BENCHMARKS.glob("*.py")), "no top-level benchmarks/ scripts found"
    assert not (BENCHMARKS / "__init__.py").exists(), "benchmarks/ is a folder of scripts, not a package"
    pyproject = (REPO / "pyproject.toml").read_text(encoding="utf-8")
    assert re.search(r'include = \["mortplan\*"\]', pyproject), "the wheel must hold mortplan* only"


def test_nothing_in_the_package_imports_from_benchmarks():
    scripts = {p.stem for p in BENCHMARKS.glob("*.py")} | {"benchmarks"}
    found = []
    for name, path in modules().items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                targets = [node.module or ""]
            else:
                continue
            for t in targets:
                top = t.split(".")[0]
                if top in scripts or t.startswith("mortplan.benchmarks"):
                    found.append(f"{name} imports {t}")
    assert found == [], found


# --- no tracked file names a path of one machine -------------------------------------------------

#: what only one machine has: absolute folders of a user or a shared disk, a named scratch folder
#: under /tmp, and CPU lock files (pieces joined, so this file does not name them itself)
MACHINE_PATH = re.compile(
    "|".join(
        [
            r"(?<![\w.~-])/" + "(?:work|root|mnt|scratch|srv)" + r"/[\w.-]",  # a machine's own top-level folders
            r"(?<![\w.~-])/" + "(?:home|Users)" + r"/[\w.-]+/",  # a user's home
            r"(?<![\w.~-])/" + "tmp" + r"/[\w][\w.-]*",  # a specific scratch folder (a bare /tmp is fine)
            r"[A-Za-z]:\\" + "Users" + r"\\",  # a Windows home
            r"\b[\w-]+\." + "lock" + r"\b",  # lock files (a CPU lock of a shared machine)
            r"\bf" + "lock" + r" ",  # taking one
        ]
    )
)


def machine_paths(text: str) -> list[str]:
    """Every place in ``text`` that names a path of one machine."""
    return [m.group(0) for m in MACHINE_PATH.finditer(text)]


def tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
        return [REPO / p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout (an unpacked sdist): every file
        return [p for p in REPO.rglob("*") if p.is_file() and ".git" not in p.parts]


def test_the_machine_path_rule_catches_planted_examples(tmp_path):
    planted = {
        "folder": "python benchmarks/x.py " + "/wo" + "rk/shared/upstream-mort/instances",
        "home": "see " + "/ho" + "me/alice/runs",
        "scratch": "plans in " + "/tm" + "p/s4/plans",
        "lock": "run under " + "f" + "lock " + "/w" + "ork/cpu." + "lock",
        "root": "cache in " + "/ro" + "ot/.cache/x",
    }
    for what, text in planted.items():
        assert machine_paths(text), what
    clean = "python benchmarks/x.py INSTANCES -o docs/results/x.json; temp files go to /tmp; ~/work/x; a/work/b"
    assert machine_paths(clean) == []
    bad = tmp_path / "notes.md"
    bad.write_text("fine line\n" + planted["lock"] + "\n", encoding="utf-8")
    assert machine_paths(bad.read_text(encoding="utf-8"))


def test_no_tracked_file_names_a_path_of_one_machine():
    found = []
    for path in tracked_files():
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue  # binary (pictures) or gone
        for k, line in enumerate(text.splitlines(), 1):
            for hit in machine_paths(line):
                found.append(f"{path.relative_to(REPO)}:{k}: {hit}")
    assert found == [], "\n".join(found[:20])
