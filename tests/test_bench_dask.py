"""The same sweep on a Dask cluster (a local one here) gives the same rows as on this machine."""

from __future__ import annotations

import pytest
from distributed import LocalCluster

from mortplan.bench.results import read_results
from mortplan.bench.runner import compare
from mortplan.cli import main

SUITE = """
backends = ["naive", "bench_planners:BfsPlanner"]
time_limit = 20

[[group]]
scenario = "pyramid2d"
layouts = ["in-place", "disjoint"]
layers = [2]
instances = 1
"""


def _essence(out):
    rows, rejected = read_results(out / "results.csv")
    assert rejected == []
    return sorted((r.instance, r.backend, r.status, r.moves, r.buffer_moves) for r in rows)


@pytest.mark.parametrize("processes", [True, False], ids=["worker-processes", "threads"])
def test_a_dask_sweep_matches_a_local_one(tmp_path, processes):
    suite = tmp_path / "s.toml"
    suite.write_text(SUITE)
    local = compare(str(suite), tmp_path / "local", jobs=2, notify=lambda m: None, progress=False)
    assert local.ran == 4
    # worker processes are daemonic by default: the runner must still start its own worker per run
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=processes, dashboard_address=None) as cluster:
        notes: list[str] = []
        remote = compare(
            str(suite),
            tmp_path / "dask",
            executor="dask",
            scheduler=cluster.scheduler_address,
            notify=notes.append,
            progress=False,
        )
    assert notes == [] and remote.ran == 4
    assert _essence(tmp_path / "dask") == _essence(tmp_path / "local")


def test_an_unreachable_scheduler_is_bad_input(tmp_path, capsys):
    code = main(
        [
            "compare",
            "--backends",
            "naive",
            "--executor",
            "dask",
            "--scheduler",
            "localhost",
            "-o",
            str(tmp_path / "out"),
        ]
    )
    assert code == 2
    assert capsys.readouterr().err.startswith("mortplan: error: --scheduler localhost: cannot reach")
    assert not (tmp_path / "out").exists()
