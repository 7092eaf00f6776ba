"""Running a measurement script of the top-level ``benchmarks/`` folder as a user does."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


def run_benchmark(name: str, *args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    """``python benchmarks/NAME.py ARGS`` in a fresh process; fails the test on a non-zero exit."""
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / f"{name}.py"), *args], capture_output=True, text=True, timeout=timeout
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done
