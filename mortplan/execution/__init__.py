"""Executing plans with a simulated robot arm (``mortplan execute``), headless in pybullet.

>>> import mortplan
>>> inst = mortplan.pyramid2d(2, "in-place", seed=1)
>>> plan = mortplan.solve(inst, backend="sipp", stability="none")
>>> report = mortplan.execute(inst, plan.moves)
>>> report.ok, report.moves_executed == len(plan.moves), report.execution_time_s > 0
(True, True, True)

Modules, one job each: :mod:`.robot` (arm model, tool, IK), :mod:`.motion` (timing of
joint motions), :mod:`.layout` (scale, workspace, buffer slots), :mod:`.scene` (the
pybullet world and its contact and settling queries), :mod:`.executor` (the move loop
and its checks), :mod:`.report` (the ``mort-execution/1`` report), :mod:`.storyboard`
(the GIF). pybullet is imported only when a plan is executed.
"""

from .executor import ExecuteSettings, execute
from .report import EXECUTION_FORMAT, Check, ExecutionReport, Failure, MoveRecord, write_report

__all__ = ["EXECUTION_FORMAT", "Check", "ExecuteSettings", "ExecutionReport", "Failure", "MoveRecord", "execute",
           "write_report"]
