"""Planners that end in each outcome, for the CLI's exit-code tests (used as ``--backend cli_stubs:Name``)."""

from __future__ import annotations

from mortplan.graphs import Dependencies
from mortplan.model.instance import Instance, Loc
from mortplan.model.plan import Move, Status
from mortplan.planners.base import Options, Outcome, Planner


class _Fixed(Planner):
    status: Status

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        # moves on a no-plan outcome are dropped by Planner.solve
        return Outcome(self.status, (Move(instance.ids[0], Loc.START, Loc.BUFFER),), {"note": self.name})


class Infeasible(_Fixed):
    name, status = "stub-infeasible", Status.INFEASIBLE


class Timeout(_Fixed):
    name, status = "stub-timeout", Status.TIMEOUT


class Unsolved(_Fixed):
    name, status = "stub-unsolved", Status.UNSOLVED


class Crash(Planner):
    name = "stub-crash"

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        raise ZeroDivisionError("division by zero in the planner")


class Illegal(Planner):
    """Claims a plan that leaves every object where it is."""

    name = "stub-illegal"

    def _solve(self, instance: Instance, deps: Dependencies, options: Options) -> Outcome:
        return Outcome(Status.FEASIBLE, ())
