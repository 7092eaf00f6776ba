"""The start/goal picture of an instance: both arrangements side by side, same camera, same colours."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

from ..graphs import dependencies
from ..model.geometry import Placed
from ..model.instance import Instance
from . import output, scene, style
from .style import Extent


def object_unit(instance: Instance) -> float:
    """The largest footprint side of any object: the margin and spacing unit of a picture."""
    return max(
        max(o.at_start.bounds[2] - o.at_start.bounds[0], o.at_start.bounds[3] - o.at_start.bounds[1])
        for o in instance.objects
    )


def table_extent(placed: Iterable[Placed], unit: float) -> Extent:
    """The table region that holds every given placement, with a margin of half a ``unit``."""
    ps = list(placed)
    bounds = (
        min(p.bounds[0] for p in ps),
        min(p.bounds[1] for p in ps),
        max(p.bounds[2] for p in ps),
        max(p.bounds[3] for p in ps),
    )
    return style.padded_extent(bounds, max(p.top for p in ps), unit / 2)


def instance_extent(instance: Instance) -> Extent:
    """One region for start and goal together, so both panels (and every plan frame) share a scale."""
    placed = [o.at_start for o in instance.objects] + [o.at_goal for o in instance.objects]
    return table_extent(placed, object_unit(instance))


def add_panel(
    fig: Any,
    rect: tuple[float, float, float, float],
    extent: Extent,
    view: tuple[float, float],
    items: list[scene.Item],
    n_objects: int,
    *,
    face: str = style.TABLE_FACE,
    edge: str = style.TABLE_EDGE,
    axes_visible: bool = True,
) -> int:
    """A 3D axes at ``rect`` (figure fractions) showing ``items`` on a table; returns the hidden-label count."""
    ax = fig.add_axes(rect, projection="3d", computed_zorder=False)
    th = scene.setup_axes(ax, extent, view, axes_visible)
    scene.draw_table(ax, extent, th, face, edge)
    return scene.draw_items(ax, items, n_objects)


def settled_legend_handle() -> Any:
    from matplotlib.patches import Patch

    kw: dict[str, Any] = {"facecolor": "white", "edgecolor": style.SETTLED_EDGE, "hatch": style.SETTLED_HATCH}
    return Patch(label="stays in place (start = goal, never moves)", **kw)


def render_instance(instance: Instance, out_png: str | os.PathLike[str]) -> None:
    """Write a PNG of ``instance``: start (left) and goal (right) in 3D perspective.

    Every object is labelled with its id and has the colour :func:`style.object_color`
    gives its id in both panels; objects that never need to move
    (``dependencies(instance).settled``) are hatched with a grey edge. The picture is
    :data:`style.INSTANCE_FIGSIZE` x :data:`style.DPI` (1320 x 600 pixels) and the file
    is the same, byte for byte, for the same instance.
    """
    settled = dependencies(instance).settled
    extent = instance_extent(instance)
    view = style.camera(extent)
    n = len(instance)
    with style.drawing_context():
        fig = output.new_figure(style.INSTANCE_FIGSIZE)
        hidden: list[int] = []
        for k, (title, x0) in enumerate((("start", 0.0), ("goal", 0.5))):
            items = [
                scene.Item(o.id, o.at_start if k == 0 else o.at_goal, settled=i in settled)
                for i, o in enumerate(instance.objects)
            ]
            hidden.append(add_panel(fig, (x0, 0.04, 0.5, 0.86), extent, view, items, n))
            fig.text(x0 + 0.25, 0.9, title, ha="center", va="bottom", fontsize=13, fontweight="bold")
        moving = n - len(settled)
        fig.text(0.01, 0.985, f"{instance.name}: {n} objects, {moving} to move", ha="left", va="top", fontsize=10)
        if any(hidden):
            fig.text(
                0.99,
                0.01,
                f"hidden behind nearer objects, unlabelled: {hidden[0]} at start, {hidden[1]} at goal",
                ha="right",
                va="bottom",
                fontsize=8,
                color="#555555",
            )
        if settled:
            fig.legend(handles=[settled_legend_handle()], loc="upper right", frameon=False, fontsize=9)
        rgb = output.pixels(fig)
    output.write_png(rgb, out_png)
