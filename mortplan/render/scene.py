"""Drawing one arrangement in a 3D axes: prisms as polygons, the table, labels, painter's order.

Each object is its own :class:`~mpl_toolkits.mplot3d.art3d.Poly3DCollection` (top face
and side faces; the bottom never shows from above the table). mplot3d sorts
collections by one depth number, which puts a flat slab in front of the block on
top of it; this module orders the objects itself instead: two disjoint prisms with
vertical sides are always separated by a horizontal plane or by a vertical plane
through an edge of one footprint, and the one on the far side of that plane from
the eye is drawn first. Labels sit on top faces; a label goes where its object can be
seen (top face, else a side face); an object hidden behind nearer ones gets none,
rather than a label over somebody else's face.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.geometry import EPS, Placed
from . import style
from .style import Extent

_ITEM_ZORDER = 10
_LABEL_ZORDER = 10_000


@dataclass(frozen=True, slots=True)
class Item:
    """One thing to draw: an object at a pose, with how to mark it."""

    oid: str
    placed: Placed
    settled: bool = False
    highlight: bool = False
    ghost: bool = False  # the dashed outline of a pose the highlighted object just left


def _hull(points: Sequence[tuple[float, float]]) -> np.ndarray:
    """Convex hull (counter-clockwise) of 2D points: the footprint the painter's test uses."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return np.array(pts, dtype=float)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while (
                len(out) >= 2
                and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]))
                <= 0
            ):
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _faces(p: Placed) -> tuple[list[np.ndarray], list[float]]:
    """Top face and side faces of a prism, with a brightness factor per face (light from front left)."""
    ring = p.polygon
    lo, hi = p.bottom, p.top
    faces = [np.array([(x, y, hi) for x, y in ring])]
    light = [1.0]
    lx, ly = -0.45, -0.89
    for k in range(len(ring)):
        (x1, y1), (x2, y2) = ring[k], ring[(k + 1) % len(ring)]
        faces.append(np.array([(x1, y1, lo), (x2, y2, lo), (x2, y2, hi), (x1, y1, hi)]))
        nx_, ny_ = y2 - y1, x1 - x2  # outward normal of a counter-clockwise ring
        norm = math.hypot(nx_, ny_) or 1.0
        light.append(0.58 + 0.32 * max(0.0, (nx_ * lx + ny_ * ly) / norm))
    return faces, light


def _separation(a: Placed, ha: np.ndarray, b: Placed, hb: np.ndarray) -> tuple[np.ndarray, float] | None:
    """A plane n.x = c with ``a`` on its low side and ``b`` on its high side, or None if they interlock."""
    if a.top <= b.bottom + EPS:
        return np.array([0.0, 0.0, 1.0]), a.top
    if b.top <= a.bottom + EPS:
        return np.array([0.0, 0.0, -1.0]), -a.bottom
    for hull in (ha, hb):
        m = len(hull)
        for k in range(m):
            ex, ey = hull[(k + 1) % m] - hull[k]
            n2 = np.array([ey, -ex]) / (math.hypot(ex, ey) or 1.0)
            pa, pb = ha @ n2, hb @ n2
            if pa.max() <= pb.min() + EPS:
                return np.array([n2[0], n2[1], 0.0]), float(pa.max())
            if pb.max() <= pa.min() + EPS:
                return np.array([-n2[0], -n2[1], 0.0]), float(-pa.min())
    return None


def eye_position(ax: Any) -> np.ndarray:
    """Where the perspective camera of ``ax`` sits, in data coordinates (public API only).

    Two screen points each back-project to a line through the eye; the lines meet there.
    """
    from mpl_toolkits.mplot3d import proj3d

    inv = np.linalg.inv(ax.get_proj())

    def back(sx: float, sy: float, sz: float) -> np.ndarray:
        return np.array(proj3d.inv_transform([sx], [sy], [sz], inv), dtype=float).ravel()

    p1, p2, q1, q2 = back(0, 0, -0.5), back(0, 0, 0.5), back(0.4, 0.3, -0.5), back(0.4, 0.3, 0.5)
    d1, d2 = p2 - p1, q2 - q1
    t = np.linalg.lstsq(np.array([d1, -d2]).T, q1 - p1, rcond=None)[0]
    return p1 + t[0] * d1


def _screen_boxes(ax: Any, items: Sequence[Item]) -> list[tuple[np.ndarray, tuple[float, float, float, float]]]:
    """Projected outline points and their bounding box, per item."""
    from mpl_toolkits.mplot3d import proj3d

    out = []
    m = ax.get_proj()
    for it in items:
        ring = it.placed.polygon
        xs = [x for x, _ in ring] * 2
        ys = [y for _, y in ring] * 2
        zs = [it.placed.bottom] * len(ring) + [it.placed.top] * len(ring)
        px, py, _ = proj3d.proj_transform(np.array(xs), np.array(ys), np.array(zs), m)
        pts = np.column_stack([px, py])
        out.append((pts, (float(px.min()), float(py.min()), float(px.max()), float(py.max()))))
    return out


def paint_order(items: Sequence[Item], eye: np.ndarray, screen: Sequence[tuple[np.ndarray, tuple]]) -> list[int]:
    """Indices of ``items`` from farthest to nearest, by separating planes (see the module doc).

    Only pairs whose pictures overlap constrain the order; ties and the rare cycle
    fall back to distance from the eye, then index, so the order is deterministic.
    """
    n = len(items)
    hulls = [_hull(it.placed.polygon) for it in items]
    dist = [
        float(np.linalg.norm(np.array([it.placed.pose.x, it.placed.pose.y, it.placed.pose.z]) - eye)) for it in items
    ]
    after: list[list[int]] = [[] for _ in range(n)]
    indeg = [0] * n
    for i in range(n):
        bi = screen[i][1]
        for j in range(i + 1, n):
            bj = screen[j][1]
            if bi[2] <= bj[0] or bj[2] <= bi[0] or bi[3] <= bj[1] or bj[3] <= bi[1]:
                continue
            sep = _separation(items[i].placed, hulls[i], items[j].placed, hulls[j])
            if sep is None:
                continue
            normal, c = sep
            first, second = (i, j) if float(normal @ eye) > c else (j, i)
            after[first].append(second)
            indeg[second] += 1
    heap = [(-dist[i], i) for i in range(n) if indeg[i] == 0]
    heapq.heapify(heap)
    done = [False] * n
    order: list[int] = []
    while len(order) < n:
        if not heap:  # a cycle: release the farthest object left
            k = min((i for i in range(n) if not done[i]), key=lambda i: (-dist[i], i))
            heap.append((-dist[k], k))
            indeg[k] = 0
        _, i = heapq.heappop(heap)
        if done[i]:
            continue
        done[i] = True
        order.append(i)
        for j in after[i]:
            indeg[j] -= 1
            if indeg[j] == 0 and not done[j]:
                heapq.heappush(heap, (-dist[j], j))
    return order


def setup_axes(ax: Any, extent: Extent, view: tuple[float, float], axes_visible: bool = True) -> float:
    """Limits, equal scale, perspective and camera, zoomed to fit; returns the table slab thickness."""
    th = 0.025 * max(extent.dx, extent.dy)
    ax.set_xlim(extent.x0, extent.x1)
    ax.set_ylim(extent.y0, extent.y1)
    ax.set_zlim(-th, extent.z1)
    ax.set_box_aspect((extent.dx, extent.dy, extent.z1 + th))
    ax.set_proj_type("persp", focal_length=2.2)
    ax.view_init(elev=view[0], azim=view[1])
    _fit_view(ax, extent, th, margin=0.2 if axes_visible else 0.04)
    if not axes_visible:
        ax.set_axis_off()
        return th
    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_pane_color((0.97, 0.97, 0.97, 1.0))
        axis.label.set_text(name)
        axis.label.set_fontsize(8)
        axis._axinfo["grid"].update(color=(0.85, 0.85, 0.85, 1.0), linewidth=0.5)
    from matplotlib.ticker import MaxNLocator

    longest = max(extent.dx, extent.dy, extent.z1)
    for axis, length in ((ax.xaxis, extent.dx), (ax.yaxis, extent.dy), (ax.zaxis, extent.z1)):
        axis.set_major_locator(MaxNLocator(nbins=max(2, round(6 * length / longest)), steps=[1, 2, 2.5, 5, 10]))
    ax.tick_params(labelsize=6.5, pad=0)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.labelpad = -4
    return th


def _fit_view(ax: Any, extent: Extent, thickness: float, margin: float) -> None:
    """Zoom the 3D axes so the drawn box fills its whole panel, whatever the box's proportions.

    mplot3d shrinks a 3D axes to a square and shows a fixed window of projected
    coordinates sized for a cube, so a long, flat table fills a fraction of a wide
    panel. Here the axes keeps its full panel, and the window is set around the
    projected corners of the box with the panel's own width:height ratio (so nothing
    is stretched), plus a margin for tick labels.
    """
    from mpl_toolkits.mplot3d import proj3d

    def keep_panel(position: Any = None) -> None:
        ax.set_position(ax.get_position(original=True), which="active")

    ax.apply_aspect = keep_panel  # instead of the square shrink (mplot3d's own method)
    fig_w, fig_h = ax.get_figure().get_size_inches()
    pos = ax.get_position(original=True)
    aspect = (pos.width * fig_w) / (pos.height * fig_h)
    xs = np.array([extent.x0, extent.x1] * 4)
    ys = np.array([extent.y0, extent.y0, extent.y1, extent.y1] * 2)
    zs = np.array([-thickness] * 4 + [extent.z1] * 4)
    px, py, _ = proj3d.proj_transform(xs, ys, zs, ax.get_proj())
    cx, cy = (px.min() + px.max()) / 2, (py.min() + py.max()) / 2
    half_w = max((px.max() - px.min()) / 2, (py.max() - py.min()) / 2 * aspect) * (1 + margin)
    ax.viewLim.intervalx = (cx - half_w, cx + half_w)
    ax.viewLim.intervaly = (cy - half_w / aspect, cy + half_w / aspect)


def draw_table(ax: Any, extent: Extent, thickness: float, face: str, edge: str) -> None:
    """The table top at z = 0 and its slab edges, behind every object."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x0, x1, y0, y1, t = extent.x0, extent.x1, extent.y0, extent.y1, -thickness
    top = [(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)]
    sides = [
        [(x0, y0, t), (x1, y0, t), (x1, y0, 0), (x0, y0, 0)],
        [(x1, y0, t), (x1, y1, t), (x1, y1, 0), (x1, y0, 0)],
        [(x0, y1, t), (x0, y0, t), (x0, y0, 0), (x0, y1, 0)],
        [(x1, y1, t), (x0, y1, t), (x0, y1, 0), (x1, y1, 0)],
    ]
    from matplotlib.colors import to_rgb

    rgb = to_rgb(face)
    coll = Poly3DCollection(
        [top, *sides],
        facecolors=[rgb] + [style.shade(rgb, 0.8)] * 4,
        edgecolors=edge,
        linewidths=0.6,
        zorder=1,
    )
    ax.add_collection3d(coll)


def draw_items(ax: Any, items: Sequence[Item], n_objects: int) -> int:
    """Draw ``items`` in painter's order, then their labels; returns how many labels are hidden.

    A label goes where the eye sees its object (top face, else a side face); an object
    hidden behind nearer ones gets no label rather than one over somebody else's face.
    The highlighted object is always labelled.
    """
    from matplotlib.collections import Collection
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if not items:
        return 0
    screen = _screen_boxes(ax, items)
    order = paint_order(items, eye_position(ax), screen)
    lw = style.edge_width(n_objects)
    fs = style.label_size(n_objects)
    hatch_color = hasattr(Collection, "set_hatchcolor")
    for rank, k in enumerate(order):
        it = items[k]
        faces, light = _faces(it.placed)
        rgb = style.object_color(it.oid)
        kw: dict[str, Any] = {"zorder": _ITEM_ZORDER + rank}
        if it.ghost:
            kw.update(facecolors=(0.5, 0.5, 0.5, 0.12), edgecolors="#333333", linewidths=1.1, linestyles="--")
        else:
            base = style.settled_tint(rgb) if it.settled else rgb
            kw.update(facecolors=[style.shade(base, f) for f in light], linewidths=lw)
            kw["edgecolors"] = style.SETTLED_EDGE if it.settled else style.shade(rgb, 0.45)
            if it.settled:
                kw["hatch"] = style.SETTLED_HATCH
                if hatch_color:
                    kw["hatchcolor"] = style.SETTLED_EDGE
            if it.highlight:
                kw.update(edgecolors=style.HIGHLIGHT_EDGE, linewidths=2.4)
        ax.add_collection3d(Poly3DCollection(faces, **kw))
    return _draw_labels(ax, items, order, screen, fs)


def _label_spots(p: Placed, eye: np.ndarray) -> list[tuple[float, float, float]]:
    """Where a label may go, best first: the top face's middle, then the middles of side faces the eye sees."""
    if p.shape.box is not None:
        top = (p.pose.x, p.pose.y, p.top)
    else:
        from shapely.geometry import Polygon

        rp = Polygon(p.polygon).representative_point()
        top = (rp.x, rp.y, p.top)
    ring, zmid = p.polygon, (p.bottom + p.top) / 2
    sides = []
    for k in range(len(ring)):
        (x1, y1), (x2, y2) = ring[k], ring[(k + 1) % len(ring)]
        mx, my = (x1 + x2) / 2, (y1 + y2) / 2
        to_eye = eye - np.array([mx, my, zmid])
        facing = ((y2 - y1) * to_eye[0] + (x1 - x2) * to_eye[1]) / (math.hypot(x2 - x1, y2 - y1) or 1.0)
        if facing > 0:
            sides.append((-facing / float(np.linalg.norm(to_eye)), k, (mx, my, zmid)))
    return [top] + [spot for *_, spot in sorted(sides)]


def _draw_labels(ax: Any, items: Sequence[Item], order: list[int], screen: Sequence[tuple], fs: float) -> int:
    """Label each object at its first visible spot; returns how many objects had none (hidden)."""
    from mpl_toolkits.mplot3d import proj3d
    from shapely.geometry import MultiPoint, Point

    rank_of = {k: r for r, k in enumerate(order)}
    silhouettes = [MultiPoint([tuple(p) for p in pts]).convex_hull for pts, _ in screen]
    m = ax.get_proj()
    eye = eye_position(ax)
    hidden = 0
    for k, it in enumerate(items):
        if it.ghost:
            continue
        front = [s for j, s in enumerate(silhouettes) if rank_of[j] > rank_of[k] and not items[j].ghost]
        spot = None
        for x, y, z in _label_spots(it.placed, eye):
            px, py, _ = proj3d.proj_transform(np.array([x]), np.array([y]), np.array([z]), m)
            pt = Point(float(px[0]), float(py[0]))
            if not any(s.contains(pt) for s in front):
                spot = (x, y, z)
                break
        if spot is None and not it.highlight:
            hidden += 1
            continue
        x, y, z = spot if spot is not None else _label_spots(it.placed, eye)[0]
        if it.highlight:
            box = {"boxstyle": "round,pad=0.2", "fc": style.HIGHLIGHT_LABEL, "ec": "black", "lw": 0.8}
            ax.text(
                x,
                y,
                z,
                it.oid,
                ha="center",
                va="center",
                fontsize=fs + 1,
                fontweight="bold",
                bbox=box,
                zorder=_LABEL_ZORDER + 1,
            )
        else:
            box = {"boxstyle": "round,pad=0.12", "fc": "white", "ec": "none", "alpha": 0.8}
            ax.text(x, y, z, it.oid, ha="center", va="center", fontsize=fs, bbox=box, zorder=_LABEL_ZORDER)
    return hidden
