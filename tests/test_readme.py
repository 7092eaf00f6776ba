"""The README's Python example runs and prints what the README says it prints."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).parent.parent / "README.md"


def test_readme_python_example():
    text = README.read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, "README.md", "exec"), {})
    printed = re.search(r"print\(.*\)\s+# (.*)", block).group(1)
    assert out.getvalue().strip() == printed.strip()


def test_readme_quick_start_is_two_commands_and_ci_runs_the_test_one():
    text = README.read_text()
    quick = text.split("## Quick start", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    commands = [line for line in quick.splitlines() if line.strip()]
    assert len(commands) == 2
    assert "compare --suite quick" in commands[0]
    ci = (README.parent / ".ci" / "run").read_text()
    assert commands[1] in ci
