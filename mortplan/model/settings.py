"""Settings every part of mortplan shares: the stability setting (mode and tilt margin) and the
default number of solver threads.

The setting is one frozen value, made and checked once where the words come in (the CLI,
:func:`mortplan.solve`, a suite file) and passed whole to the planners and to
:func:`mortplan.physics.checker_for`, so the same words mean the same test everywhere.

>>> Stability.parse("static")
<Stability.STATIC: 'static'>
>>> Stability.parse("pybulet", "--stability")
Traceback (most recent call last):
...
mortplan.errors.InputError: --stability: unknown mode 'pybulet'; choose one of: none, static, pybullet
>>> StabilitySetting()
StabilitySetting(mode=<Stability.PYBULLET: 'pybullet'>, tilt=None)
>>> StabilitySetting("none").tilt, StabilitySetting("static", 2).tilt
(0.0, 2.0)
>>> StabilitySetting("none", 1)
Traceback (most recent call last):
...
mortplan.errors.InputError: --tilt 1 needs physics: --stability static or pybullet, not none
>>> StabilitySetting("pybullet", 45)
Traceback (most recent call last):
...
mortplan.errors.InputError: --tilt: expected degrees in [0, 30), got 45
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum

from ..errors import InputError

#: degrees; the static half of the default stability test (docs/physics.md, "The default margin")
DEFAULT_TILT = 0.5
#: degrees; a tilt margin must lie in [0, MAX_TILT): beyond it no pile of blocks stands
MAX_TILT = 30.0


class Stability(str, Enum):
    """How a plan's intermediate arrangements are judged physically.

    A ``str`` enum, so it compares equal to (and serialises as) its value.
    """

    #: the combinatorial rule book alone (the paper's setting for pyramids)
    NONE = "none"
    #: a rigid-block static-equilibrium LP
    STATIC = "static"
    #: a pybullet simulation (the static LP answers alone only where it is clearly stable)
    PYBULLET = "pybullet"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    @property
    def physical(self) -> bool:
        """True when a physics checker judges the arrangements."""
        return self is not Stability.NONE

    @classmethod
    def parse(cls, value: str | Stability, where: str = "stability") -> Stability:
        """The mode named ``value``, or an :class:`~mortplan.errors.InputError` saying where."""
        try:
            return cls(value)
        except ValueError:
            choices = ", ".join(m.value for m in cls)
            raise InputError(f"{where}: unknown mode {value!r}; choose one of: {choices}") from None


#: every mode's name, in the order the CLI lists them
STABILITY_MODES: tuple[str, ...] = tuple(m.value for m in Stability)


def check_tilt(tilt: object, where: str = "--tilt") -> float:
    """``tilt`` as degrees in [0, :data:`MAX_TILT`), or an :class:`~mortplan.errors.InputError` saying where.

    >>> check_tilt(2)
    2.0
    >>> check_tilt(True, "suite.toml: tilt")
    Traceback (most recent call last):
    ...
    mortplan.errors.InputError: suite.toml: tilt: expected degrees in [0, 30), got True
    """
    if isinstance(tilt, bool) or not isinstance(tilt, (int, float)) or not 0.0 <= tilt < MAX_TILT:
        shown = f"{tilt:g}" if isinstance(tilt, float) else repr(tilt)
        raise InputError(f"{where}: expected degrees in [0, {MAX_TILT:g}), got {shown}")
    return float(tilt)


@dataclass(frozen=True, slots=True)
class StabilitySetting:
    """Which physical test every arrangement of a plan must pass: a mode and a tilt margin.

    ``tilt`` is in degrees: with physics on, every arrangement must stand with gravity turned
    that far towards any direction (docs/physics.md, "Tilt margin"); 0 is plain gravity.
    ``tilt=None`` is the default test (:mod:`mortplan.physics.margin`: a static margin of
    :data:`DEFAULT_TILT` degrees, else standing in pybullet in both referee settings), so the
    default value, ``StabilitySetting()``, is pybullet with the default test, what sipp and
    greedy run when nothing is said. Without physics no tilt applies and it reads 0; asking
    for a positive one there is refused, since nothing would check it.
    """

    mode: Stability = Stability.PYBULLET
    tilt: float | None = None

    def __post_init__(self) -> None:
        mode = Stability.parse(self.mode, "--stability")
        tilt = None if self.tilt is None else check_tilt(self.tilt)
        if not mode.physical:
            if tilt:
                raise InputError(f"--tilt {tilt:g} needs physics: --stability static or pybullet, not {mode}")
            tilt = 0.0
        object.__setattr__(self, "mode", mode)
        object.__setattr__(self, "tilt", tilt)

    @classmethod
    def physics_tilt(cls, mode: Stability | str, tilt: float | None) -> StabilitySetting:
        """``mode`` with a tilt that applies to physics runs only (a suite's ``tilt``, which
        covers the suite's runs without physics too).

        >>> StabilitySetting.physics_tilt("none", 2)
        StabilitySetting(mode=<Stability.NONE: 'none'>, tilt=0.0)
        """
        mode = Stability.parse(mode, "stability")
        return cls(mode, tilt if mode.physical else None)

    @property
    def physical(self) -> bool:
        """True when a physics checker judges the arrangements."""
        return self.mode.physical

    @property
    def default_test(self) -> bool:
        """True for the default test (physics on, no tilt asked)."""
        return self.tilt is None



#: CP-SAT workers when no thread count is asked for: its own portfolio size. On fewer cores the
#: workers share them, and that is still the faster default: on a 2-core machine the order model
#: proves a 3D pyramid of 7 layers in under 2 s with 8 workers and not in 90 s with 2
#: (docs/benchmarks.md, "Solver threads")
DEFAULT_THREADS = 8
#: workers of sipp's core-guided search when none are asked for: the core search beside one that
#: keeps finding solutions (docs/algorithms.md, "Formulations")
CORE_SEARCH_THREADS = 2


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity where the system says, else the CPU count):
    how many runs ``mortplan compare`` starts at a time by default."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
