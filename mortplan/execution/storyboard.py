"""The storyboard GIF of an execution: pybullet's headless TinyRenderer, one frame per move.

Frames come from ``getCameraImage`` with the CPU TinyRenderer (no GUI, no OpenGL), from a
fixed camera in front of and above the robot, so that the same execution gives the
same pictures. Blocks wear the colour every mortplan picture gives their id
(:func:`mortplan.render.style.object_color`); each frame is captioned with the move and
the robot time. The GIF is written by :func:`mortplan.render.output.write_gif`
(deterministic, atomic).
"""

from __future__ import annotations

import os
from typing import Any

from ..render.output import write_gif
from ..render.style import object_color
from .scene import Scene

WIDTH, HEIGHT = 480, 360
#: the camera: looking at this point (metres) from this distance, yaw and pitch (degrees)
TARGET = (0.38, 0.0, 0.12)
DISTANCE = 1.15
YAW, PITCH = 60.0, -35.0
FIRST_MS, STEP_MS, LAST_MS = 1200, 500, 2500


class Storyboard:
    """Collects one captioned frame after the start and after each move (an :class:`.executor.Frames`);
    :meth:`write` makes the GIF."""

    def __init__(self) -> None:
        self.frames: list[Any] = []
        self._coloured = False

    def capture(self, scene: Scene, caption: str) -> None:
        if not self._coloured:
            for k, name in enumerate(scene.ids):
                scene.color(k, object_color(name))
            self._coloured = True
        rgb = scene.camera(WIDTH, HEIGHT, TARGET, DISTANCE, YAW, PITCH)
        self.frames.append(_caption(rgb, caption))

    def write(self, path: str | os.PathLike[str]) -> int:
        """Write the GIF; the number of frames."""
        n = len(self.frames)
        durations = [FIRST_MS] + [STEP_MS] * max(0, n - 2) + ([LAST_MS] if n > 1 else [])
        return write_gif(self.frames, durations, path)


def _caption(rgb: Any, text: str) -> Any:
    import numpy as np
    from PIL import Image, ImageDraw

    img = Image.fromarray(rgb)
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, WIDTH, 18], fill=(255, 255, 255))
    draw.text((6, 4), text, fill=(0, 0, 0))
    return np.asarray(img)
