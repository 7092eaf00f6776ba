"""The fixed look of every picture: sizes, fonts, colours per object id, label size, camera.

Everything here is a pure function of its arguments, so the same instance always
gives the same picture (byte for byte, together with :mod:`.output`).
"""

from __future__ import annotations

import colorsys
import math
import re
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

#: start/goal picture: figure size in inches and dots per inch (1320 x 600 pixels)
INSTANCE_FIGSIZE = (13.2, 6.0)
#: one plan frame (1200 x 560 pixels)
FRAME_FIGSIZE = (12.0, 5.6)
DPI = 100

TABLE_FACE = "#e9e1d0"
TABLE_EDGE = "#a39a86"
BUFFER_FACE = "#dde3ea"
BUFFER_EDGE = "#8c98a6"
SETTLED_HATCH = "////"
SETTLED_EDGE = "#3c3c3c"
HIGHLIGHT_EDGE = "#000000"
HIGHLIGHT_LABEL = "#ffe14d"
UNSTABLE = "#d62728"

#: the rc settings every picture is drawn with (on top of matplotlib's defaults, not the user's rc)
RC = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 11,
    "hatch.linewidth": 0.6,
    "path.simplify": False,
    "svg.hashsalt": "mortplan",
}

_PHI = (math.sqrt(5) - 1) / 2
_TRAILING_NUMBER = re.compile(r"(.*?)(\d+)")


@contextmanager
def drawing_context() -> Iterator[None]:
    """matplotlib's default style plus :data:`RC`, whatever the user's matplotlibrc says."""
    import matplotlib
    import matplotlib.style

    with matplotlib.style.context("default"), matplotlib.rc_context(RC):
        yield


def object_color(object_id: str) -> tuple[float, float, float]:
    """The RGB colour of an object id: the same in every picture, for every instance.

    Ids that end in a number (``o0``, ``o1``, ``17``) walk round the colour wheel by
    the golden angle, so neighbouring numbers get clearly different hues; saturation
    and brightness cycle too, which separates ids whose hues come out close.

    >>> object_color("o3") == object_color("o3") != object_color("o4")
    True
    """
    m = _TRAILING_NUMBER.fullmatch(object_id)
    prefix, num = (m.group(1), int(m.group(2))) if m else (object_id, 0)
    base = zlib.crc32(prefix.encode("utf-8")) / 2**32
    hue = (base + num * _PHI) % 1.0
    sat = (0.62, 0.85, 0.45)[num % 3]
    val = (0.95, 0.80, 0.88)[(num // 3) % 3]
    return colorsys.hsv_to_rgb(hue, sat, val)


def settled_tint(rgb: tuple[float, float, float]) -> tuple[float, float, float]:
    """Settled objects keep their hue but are washed out, so the hatch over them shows."""
    return tuple(0.55 * c + 0.45 for c in rgb)  # type: ignore[return-value]


def shade(rgb: tuple[float, float, float], factor: float) -> tuple[float, float, float]:
    return (rgb[0] * factor, rgb[1] * factor, rgb[2] * factor)


def label_size(n: int) -> float:
    """Label font size in points: 10 for a handful of objects, down to 6 for 60 and more."""
    return max(6.0, min(10.0, 12.5 - 1.1 * math.log2(max(n, 1))))


def edge_width(n: int) -> float:
    return 0.9 if n <= 15 else 0.6 if n <= 40 else 0.45


@dataclass(frozen=True, slots=True)
class Extent:
    """The box a scene is drawn in: table region (x, y) and height, margins included."""

    x0: float
    x1: float
    y0: float
    y1: float
    z1: float

    @property
    def dx(self) -> float:
        return self.x1 - self.x0

    @property
    def dy(self) -> float:
        return self.y1 - self.y0


def padded_extent(bounds: tuple[float, float, float, float], top: float, unit: float) -> Extent:
    """Table region around footprint ``bounds`` (x0, y0, x1, y1) with a margin of ``unit``.

    The shorter side is widened to at least a fifth of the longer one, so a flat
    row of blocks (a 2D pyramid) still stands on a visible table.
    """
    x0, y0, x1, y1 = bounds
    x0, y0, x1, y1 = x0 - unit, y0 - unit, x1 + unit, y1 + unit
    longest = max(x1 - x0, y1 - y0)
    for lo, hi, axis in ((x0, x1, "x"), (y0, y1, "y")):
        short = longest / 5 - (hi - lo)
        if short > 0:
            if axis == "x":
                x0, x1 = lo - short / 2, hi + short / 2
            else:
                y0, y1 = lo - short / 2, hi + short / 2
    return Extent(x0, x1, y0, y1, max(top + unit / 2, longest / 8))


def camera(extent: Extent) -> tuple[float, float]:
    """(elevation, azimuth) in degrees, picked from the extent so that layers show.

    The camera looks across the short side of the table (from -y when the region is
    wider than deep, from -x otherwise), nearly straight on for a flat row (whose
    layers show from the front) and turned towards 45 degrees and raised for a
    square region (whose inner layers show only from above); tall piles are seen
    from lower down so the layers separate.
    """
    dx, dy = extent.dx, extent.dy
    ratio = min(dx, dy) / max(dx, dy)
    turn = 12 + 30 * ratio
    azim = -90 + turn if dx >= dy else -180 + turn
    tall = extent.z1 / max(dx, dy)
    elev = max(15.0, min(60.0, 40 + 15 * ratio - 30 * tall))
    return round(elev, 1), round(azim, 1)
