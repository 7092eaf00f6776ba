"""Plan frames: the table and the buffer after every move, as an animated GIF or one PNG per step.

States come from the rules engine (:func:`mortplan.rules.apply_move` from
``initial_locs()``) after the shared validator has accepted every move, so a picture
never shows a move the rule book forbids. :func:`physics_unstable_steps` asks a
:mod:`mortplan.physics` checker which of those arrangements would topple.
"""

from __future__ import annotations

import math
import os
from collections.abc import Collection, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import IllegalPlanError, InputError
from ..graphs import Dependencies, dependencies
from ..model.geometry import Placed, Pose
from ..model.instance import Instance, Loc, State
from ..model.plan import Move
from ..rules import legal_states
from . import output, scene, style
from .instance_view import add_panel, instance_extent, object_unit, settled_legend_handle

#: GIF frame durations (milliseconds): the start frame, each move, the last frame
FIRST_MS, STEP_MS, LAST_MS = 1500, 1000, 3000


def plan_output_kind(out: str | os.PathLike[str]) -> str:
    """``"dir"`` for a path that ends in a separator or is a directory, ``"gif"`` for ``*.gif``."""
    text = os.fspath(out)
    if text.endswith(("/", os.sep)) or Path(text).is_dir():
        return "dir"
    if text.lower().endswith(".gif"):
        return "gif"
    raise InputError(f"{text}: expected a .gif file or a directory (ending in '/') for the plan frames")


@dataclass(frozen=True)
class BufferLayout:
    """Fixed slots in the buffer area, one per object that ever visits it, in order of first visit.

    Fixed slots keep every frame's buffer in the same place, so only what moved changes.
    """

    slots: dict[int, tuple[float, float]]
    extent: style.Extent

    @staticmethod
    def for_plan(instance: Instance, moves: Sequence[Move]) -> BufferLayout:
        order: list[int] = []
        for m in moves:
            i = instance.index[m.object]
            if m.dst is Loc.BUFFER and i not in order:
                order.append(i)
        sides = [
            max(b[2] - b[0], b[3] - b[1])
            for b in (Placed(instance.objects[i].shape, Pose(0, 0, 0)).bounds for i in order)
        ]
        unit = max(sides, default=object_unit(instance))
        pitch = 1.3 * unit
        count = max(len(order), 1)
        cols = count if count <= 8 else math.ceil(math.sqrt(2.5 * count))
        rows = math.ceil(count / cols)
        slots = {i: ((k % cols + 0.5) * pitch, (k // cols + 0.5) * pitch) for k, i in enumerate(order)}
        top = max((instance.objects[i].shape.height for i in order), default=unit)
        ext = style.padded_extent((0.0, 0.0, max(cols, 4) * pitch, rows * pitch), top, unit * 0.3)
        return BufferLayout(slots, ext)

    def placed(self, instance: Instance, i: int) -> Placed:
        o = instance.objects[i]
        x, y = self.slots[i]
        return Placed(o.shape, Pose(x, y, o.shape.height / 2))


def physics_unstable_steps(instance: Instance, moves: Iterable[Move], checker: str = "pybullet") -> frozenset[int]:
    """The steps (0 = start, k = after move k) whose table a :mod:`mortplan.physics` checker finds unstable.

    Every arrangement is judged, not only up to the first unstable one, so a picture
    shows each step that would topple. Raises :class:`IllegalPlanError` for an illegal
    plan and :class:`InputError` when the checker is unknown or not available.
    """
    moves = tuple(moves)
    states = legal_states(instance, moves)
    from ..physics import make_checker

    try:
        chk = make_checker(checker)
    except ValueError as e:
        raise InputError(f"--checker: {e}") from None
    except ImportError as e:
        raise InputError(f"--checker {checker}: not available ({e})") from None
    with chk:
        return frozenset(k for k, state in enumerate(states) if not chk.check(instance, state).stable)


def caption(k: int, moves: Sequence[Move], final: bool) -> str:
    n = len(moves)
    if k == 0:
        return f"step 0/{n}: start arrangement"
    m = moves[k - 1]
    text = f"step {k}/{n}: {m.object} {m.src.value} -> {m.dst.value}"
    return text + ("  (done: every object at its goal)" if final else "")


def _frame(
    instance: Instance,
    deps: Dependencies,
    moves: Sequence[Move],
    states: list[State],
    k: int,
    buf: BufferLayout,
    unstable: bool,
) -> np.ndarray:
    """Pixels of frame ``k``: the state after move ``k`` (0 = before the first move)."""
    state = states[k]
    moved = instance.index[moves[k - 1].object] if k else None
    settled = deps.settled
    table: list[scene.Item] = []
    buffered: list[scene.Item] = []
    for i, o in enumerate(instance.objects):
        where = state[i]
        item_kw = {"settled": i in settled, "highlight": i == moved}
        if where is Loc.BUFFER:
            buffered.append(scene.Item(o.id, buf.placed(instance, i), **item_kw))
        else:
            table.append(scene.Item(o.id, o.placed(where), **item_kw))
    if moved is not None:
        src = states[k - 1][moved]
        o = instance.objects[moved]
        ghost_at = buf.placed(instance, moved) if src is Loc.BUFFER else o.placed(src)
        (buffered if src is Loc.BUFFER else table).append(scene.Item(o.id, ghost_at, ghost=True))
    n = len(instance)
    extent = instance_extent(instance)
    with style.drawing_context():
        fig = output.new_figure(style.FRAME_FIGSIZE)
        hidden = add_panel(fig, (0.0, 0.07, 0.66, 0.83), extent, style.camera(extent), table, n)
        add_panel(
            fig,
            (0.66, 0.12, 0.33, 0.7),
            buf.extent,
            style.camera(buf.extent),
            buffered,
            n,
            face=style.BUFFER_FACE,
            edge=style.BUFFER_EDGE,
            axes_visible=False,
        )
        final = k == len(moves) and all(loc is Loc.GOAL for loc in state)
        color = style.UNSTABLE if unstable else "black"
        text = caption(k, moves, final) + ("  -  UNSTABLE after this move" if unstable else "")
        fig.text(0.015, 0.975, text, ha="left", va="top", fontsize=14, fontweight="bold", color=color)
        counts = [sum(1 for loc in state if loc is where) for where in (Loc.START, Loc.GOAL, Loc.BUFFER)]
        fig.text(
            0.015,
            0.905,
            f"{instance.name}   at start {counts[0]}, at goal {counts[1]}, in buffer {counts[2]}"
            + (f"   ({hidden} hidden, unlabelled)" if hidden else ""),
            ha="left",
            va="top",
            fontsize=9,
            color="#444444",
        )
        fig.text(0.82, 0.86, f"buffer ({counts[2]})", ha="center", va="bottom", fontsize=12, fontweight="bold")
        fig.legend(handles=_legend(bool(settled)), loc="lower left", ncols=3, frameon=False, fontsize=8.5)
        if unstable:
            from matplotlib.patches import Rectangle

            fig.patches.append(
                Rectangle(
                    (0.003, 0.003),
                    0.994,
                    0.994,
                    transform=fig.transFigure,
                    fill=False,
                    edgecolor=style.UNSTABLE,
                    linewidth=6,
                )
            )
        return output.pixels(fig)


def _legend(with_settled: bool) -> list:
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor="white", edgecolor=style.HIGHLIGHT_EDGE, linewidth=2.4, label="moved in this step"),
        Patch(facecolor=(0.5, 0.5, 0.5, 0.12), edgecolor="#333333", linestyle="--", label="where it came from"),
    ]
    if with_settled:
        handles.append(settled_legend_handle())
    return handles


def _checked_steps(unstable_steps: Iterable[int], n_moves: int) -> frozenset[int]:
    steps = frozenset(unstable_steps)
    bad = sorted((s for s in steps if not isinstance(s, int) or not 0 <= s <= n_moves), key=repr)
    if bad:
        raise ValueError(f"unstable_steps: expected step numbers 0..{n_moves}, got {bad[:5]}")
    return steps


def render_plan(
    instance: Instance, moves: Iterable[Move], out: str | os.PathLike[str], unstable_steps: Collection[int] = ()
) -> int:
    """Draw ``moves`` on ``instance``: a frame for the start and one after each move; returns the frame count.

    ``out`` ending in ``.gif`` gets an animated GIF; a directory (a path ending in
    ``/`` or an existing directory) gets ``step-000.png``, ``step-001.png``, ... (older
    ``step-*.png`` files beyond the new last step are removed). Step ``k`` is the
    arrangement after the ``k``-th move, as in the caption "step k/N"; steps listed in
    ``unstable_steps`` are marked in red. Raises :class:`IllegalPlanError` (saying
    which move) for a plan the rule book forbids, before anything is written; a legal
    plan that stops short of the goal is drawn as far as it goes.
    """
    kind = plan_output_kind(out)
    moves = tuple(moves)
    deps = dependencies(instance)
    states = legal_states(instance, moves, deps)
    unstable = _checked_steps(unstable_steps, len(moves))
    buf = BufferLayout.for_plan(instance, moves)
    frames: Iterator[np.ndarray] = (
        _frame(instance, deps, moves, states, k, buf, k in unstable) for k in range(len(states))
    )
    n_frames = len(states)
    if kind == "gif":
        durations = [FIRST_MS] + [STEP_MS] * (n_frames - 2) + [LAST_MS] if n_frames > 1 else [LAST_MS]
        return output.write_gif(frames, durations, out)
    directory = Path(out)
    directory.mkdir(parents=True, exist_ok=True)
    names = [output.frame_name(k, n_frames) for k in range(n_frames)]
    for name, rgb in zip(names, frames):
        output.write_png(rgb, directory / name)
    output.remove_stale_frames(directory, set(names))
    return n_frames
