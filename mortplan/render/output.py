"""Figures without pyplot, and files written deterministically and atomically.

No pyplot means no global figure registry and no display: each figure owns an Agg
canvas. Pixels go to Pillow, which writes PNG and GIF without timestamps or
software tags, so the same input gives the same bytes. A file appears only when it
is complete (written to a temporary name beside it, then renamed).
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from . import style


def new_figure(figsize: tuple[float, float]) -> Any:
    """A matplotlib Figure on its own Agg canvas (call inside :func:`style.drawing_context`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=style.DPI, facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def pixels(fig: Any) -> np.ndarray:
    """Render ``fig`` and return its pixels as an (height, width, 3) uint8 array."""
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


@contextmanager
def _atomic(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a picture is an ordinary file
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_png(rgb: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write pixels as an RGB PNG, with no metadata (lossless: equal pixels stay equal across frames)."""
    from PIL import Image

    img = Image.fromarray(np.ascontiguousarray(rgb))
    with _atomic(Path(path)) as tmp:
        img.save(tmp, format="PNG", optimize=False, compress_level=6)


def write_gif(frames: Iterable[np.ndarray], durations_ms: list[int], path: str | os.PathLike[str]) -> int:
    """Write an animated GIF that loops forever; returns the number of frames.

    All frames share one palette, made from the first two (every object is on the
    table or in the buffer in each frame, and the second adds the highlight colours):
    a shared palette lets the GIF store only what changes, at half the size.
    """
    from PIL import Image

    it = iter(frames)
    first = next(it, None)
    if first is None:
        raise ValueError("a GIF needs at least one frame")
    second = next(it, None)
    sample = first[::2, ::2] if second is None else np.concatenate([first[::2, ::2], second[::2, ::2]])
    palette = Image.fromarray(np.ascontiguousarray(sample)).quantize(
        colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )

    def indexed(rgb: np.ndarray) -> Any:
        return Image.fromarray(rgb).quantize(palette=palette, dither=Image.Dither.NONE)

    images = [indexed(first)] + ([indexed(second)] if second is not None else []) + [indexed(f) for f in it]
    with _atomic(Path(path)) as tmp:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=durations_ms[: len(images)],
            loop=0,
            optimize=False,
        )
    return len(images)


STEP_FILE = re.compile(r"step-(\d+)\.png")


def frame_name(k: int, n_frames: int) -> str:
    """``step-000.png`` ...; more digits only when a plan has 1000 steps or more."""
    return f"step-{k:0{max(3, len(str(n_frames - 1)))}d}.png"


def remove_stale_frames(directory: Path, keep: set[str]) -> None:
    """Delete ``step-N.png`` files a longer earlier render left behind (nothing else)."""
    for p in sorted(directory.iterdir()):
        if STEP_FILE.fullmatch(p.name) and p.name not in keep and p.is_file():
            p.unlink()
