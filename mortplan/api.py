"""The Python API: what the CLI calls, and what users script against.

>>> import mortplan
>>> inst = mortplan.pyramid2d(3, "in-place", seed=1)
>>> res = mortplan.solve(inst, backend="naive")
>>> res.status.value, mortplan.validate(inst, res.moves).ok
('feasible', True)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .errors import InputError
from .model.instance import Instance
from .model.plan import PlanResult
from .model.settings import Stability
from .planners.base import Options
from .planners.registry import get_planner


def solve(
    instance: Instance,
    backend: str = "sipp",
    *,
    time_limit: float | None = None,
    threads: int | None = None,
    seed: int = 0,
    stability: str | Stability | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    **extra: Any,
) -> PlanResult:
    """Plan a rearrangement of ``instance`` with the planner registered as ``backend``.

    ``stability`` defaults to the planner's first supported mode. Every returned plan
    has passed the shared validator. Planner-specific options go in ``extra``
    (e.g. ``solver="mip"`` for sipp); each planner declares its own
    (:attr:`~mortplan.planners.base.Planner.extra_options`), and an unknown one is an
    :class:`~mortplan.errors.InputError` naming the valid ones. ``progress``, if given, is
    called with ``{incumbent, bound, gap, elapsed_s}`` whenever a planner that reports
    progress improves (sipp's combinatorial solve does).
    """
    planner = get_planner(backend)
    mode = planner.stability_modes[0] if stability is None else Stability.parse(stability, "--stability")
    if mode not in planner.stability_modes:
        raise InputError(
            f"backend {backend!r} does not support --stability {mode}; "
            f"it supports: {', '.join(m.value for m in planner.stability_modes)}"
        )
    opts = Options(time_limit, threads, seed, mode, planner.check_options(extra), progress)
    return planner.solve(instance, opts)
