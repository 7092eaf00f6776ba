"""Pictures of piles and plans (``mortplan render``): matplotlib 3D on Agg, no display, deterministic.

>>> import mortplan, tempfile, os
>>> from mortplan.render import render_instance, render_plan
>>> inst = mortplan.pyramid2d(2, "in-place", seed=1)
>>> plan = mortplan.solve(inst, backend="naive")
>>> with tempfile.TemporaryDirectory() as d:
...     render_instance(inst, os.path.join(d, "pile.png"))
...     render_plan(inst, plan.moves, os.path.join(d, "plan.gif")) == len(plan.moves) + 1
True

The package is imported only by ``mortplan render`` (and the comparison report),
and matplotlib only inside the drawing functions.
"""

from ..errors import IllegalPlanError  # re-exported: what render raises for an illegal plan
from ..rules import legal_states  # re-exported: the states every frame shows
from .instance_view import render_instance
from .plan_view import physics_unstable_steps, plan_output_kind, render_plan
from .style import DPI, FRAME_FIGSIZE, INSTANCE_FIGSIZE, object_color

__all__ = [
    "DPI",
    "FRAME_FIGSIZE",
    "INSTANCE_FIGSIZE",
    "IllegalPlanError",
    "legal_states",
    "object_color",
    "physics_unstable_steps",
    "plan_output_kind",
    "render_instance",
    "render_plan",
]
