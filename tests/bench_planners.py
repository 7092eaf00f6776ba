"""Test-only planners for the benchmark tests, given to ``compare`` as ``bench_planners:Class``.

The worker processes import them by that path: they see the test process's ``sys.path``
(conftest puts ``tests/`` on it), as mortplan's worker passes it on.
"""

from __future__ import annotations

import os
import subprocess
import time

from bfs import optimum

from mortplan.model.plan import Status
from mortplan.planners.base import Outcome, Planner
from mortplan.planners.naive import NaivePlanner

#: a file the hanging planner writes the pid of its own child process to
PIDFILE_ENV = "MORTPLAN_TEST_PIDFILE"


class BfsPlanner(Planner):
    """Exhaustive BFS (tests/bfs.py): optimal, independent of mortplan's planners. Small instances only."""

    name = "bfs-test"

    def _solve(self, instance, deps, options):
        found = optimum(instance)
        if found is None:
            return Outcome(Status.INFEASIBLE)
        return Outcome(Status.OPTIMAL, tuple(found[1]))


class HangingPlanner(Planner):
    """Never returns, and leaves a grandchild process behind that must die with it."""

    name = "hang-test"

    def _solve(self, instance, deps, options):
        child = subprocess.Popen(["sleep", "300"])
        pidfile = os.environ.get(PIDFILE_ENV)
        if pidfile:
            with open(pidfile, "w") as f:
                f.write(str(child.pid))
        while True:
            time.sleep(1)


class CrashingPlanner(Planner):
    """Takes the whole worker process down, as a segfaulting native engine would."""

    name = "crash-test"

    def _solve(self, instance, deps, options):
        os._exit(7)


class SlowNaivePlanner(NaivePlanner):
    """The naive plan after a short pause, so a sweep can be interrupted between runs."""

    name = "slow-naive-test"

    def _solve(self, instance, deps, options):
        time.sleep(0.3)
        return super()._solve(instance, deps, options)


class FlatOnlyPlanner(NaivePlanner):
    """A planner that accepts no stability mode but ``none``."""

    name = "flat-only-test"
    stability_modes = ("none",)


class IllegalPlanner(NaivePlanner):
    """Claims the naive plan without its first move: an illegal plan (a planner bug)."""

    name = "illegal-test"

    def _solve(self, instance, deps, options):
        out = super()._solve(instance, deps, options)
        return Outcome(out.status, out.moves[1:])
