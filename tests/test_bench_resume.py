"""A sweep killed mid-way and resumed ends with the same rows as one that ran through, and no duplicates."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from mortplan.bench.results import read_results
from mortplan.bench.runner import compare
from mortplan.model.io import load_plan

SLOW = "bench_planners:SlowNaivePlanner"
SUITE = f"""
backends = ["{SLOW}", "naive"]
time_limit = 20

[[group]]
scenario = "pyramid2d"
layouts = ["in-place"]
layers = [2, 3]
instances = 3
"""
TOTAL = 2 * 3 * 2


def _essence(out):
    rows, rejected = read_results(out / "results.csv")
    assert rejected == []
    keys = [r.key for r in rows]
    assert len(keys) == len(set(keys)), "duplicate rows"
    return {
        r.key: (r.scenario, r.layout, r.n, r.seed, r.status, r.moves, r.buffer_moves, load_plan(out / r.plan).moves)
        for r in rows
    }


def _rows_written(csv_path) -> int:
    try:
        return max(0, len(csv_path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["SIGKILL", "SIGINT"])
def test_killed_and_resumed_equals_uninterrupted(tmp_path, sig):
    suite = tmp_path / "s.toml"
    suite.write_text(SUITE)
    whole = compare(str(suite), tmp_path / "whole", jobs=2, notify=lambda m: None, progress=False)
    assert whole.ran == TOTAL
    expected = _essence(tmp_path / "whole")

    out = tmp_path / "cut"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    cmd = [
        sys.executable,
        "-c",
        "import sys; from mortplan.cli import main; sys.exit(main(sys.argv[1:]))",
        "compare",
        "--suite",
        str(suite),
        "--jobs",
        "1",
        "-o",
        str(out),
    ]
    # SIGINT must reach the sweep as a Ctrl-C would, whoever started this test: a shell starts a
    # background job with SIGINT ignored, and a child inherits that (the suite once ran so here).
    proc = subprocess.Popen(
        cmd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    while _rows_written(out / "results.csv") < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=30)
    done_before = _rows_written(out / "results.csv")
    assert 3 <= done_before < TOTAL, "the sweep was not interrupted mid-way"
    if sig == signal.SIGINT:
        assert proc.returncode == 130
        assert "interrupted" in stdout and stderr.strip().endswith("mortplan: error: interrupted")

    notes: list[str] = []
    resumed = compare(str(suite), out, jobs=2, notify=notes.append, progress=False)
    assert notes == []  # nothing the killed run wrote is untrusted
    assert resumed.resumed == done_before and resumed.ran == TOTAL - done_before
    assert _essence(out) == expected
