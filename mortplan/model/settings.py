"""Settings every part of mortplan shares: the stability mode.

>>> Stability.parse("static")
<Stability.STATIC: 'static'>
>>> Stability.parse("pybulet", "--stability")
Traceback (most recent call last):
...
mortplan.errors.InputError: --stability: unknown mode 'pybulet'; choose one of: none, static, pybullet
"""

from __future__ import annotations

from enum import Enum

from ..errors import InputError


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
