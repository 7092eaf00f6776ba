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
from .planners.base import Options
from .planners.registry import get_planner


def solve(
    instance: Instance,
    backend: str = "sipp",
    *,
    time_limit: float | None = None,
    threads: int | None = None,
    seed: int = 0,
    stability: str | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    **extra: Any,
) -> PlanResult:
    """Plan a rearrangement of ``instance`` with the planner registered as ``backend``.

    ``stability`` defaults to the planner's first supported mode. Every returned plan
    has passed the shared validator. Planner-specific options go in ``extra``
    (e.g. ``solver="mip"`` for sipp). ``progress``, if given, is called with
    ``{incumbent, bound, gap, elapsed_s}`` whenever a planner that reports progress improves.
    """
    planner = get_planner(backend)
    mode = stability or planner.stability_modes[0]
    if mode not in planner.stability_modes:
        raise InputError(
            f"backend {backend!r} does not support --stability {mode}; it supports: {', '.join(planner.stability_modes)}"
        )
    if time_limit is not None and not time_limit > 0:
        raise InputError(f"time limit must be positive, got {time_limit}")
    if threads is not None and threads < 1:
        raise InputError(f"threads must be >= 1, got {threads}")
    opts = Options(time_limit, threads, seed, mode, tuple(sorted(extra.items())), progress)
    return planner.solve(instance, opts)
