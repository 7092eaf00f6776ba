"""What the measurement scripts of this folder share.

These scripts are not the product (that is ``mortplan``, and its comparison runner
``mortplan.bench``); they are the measurements behind docs/benchmarks.md, each run from a
checkout as ``python benchmarks/NAME.py ARGS``, with every input given as an argument.
Importing this module puts the checkout's own ``mortplan`` first on the path (its own and
that of the ``python -m mortplan`` commands a script times), so a script measures the code
beside it, not whichever copy happens to be installed. The paper code's instances, in our
format, are a folder the scripts take as an argument (``INSTANCES`` in their usage lines).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parent.parent
if str(CHECKOUT) not in sys.path:
    sys.path.insert(0, str(CHECKOUT))
# the ``python -m mortplan`` children a script times run the same code
os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(CHECKOUT), os.environ.get("PYTHONPATH")) if p)


def parse_points(text: str) -> list[tuple[str, int]]:
    """``pyramid2d:11,pyramid3d:5`` as [(scenario, size), ...], the --points flag of the SIPP benchmarks."""
    out = []
    for part in text.split(","):
        scenario, _, size = part.strip().partition(":")
        out.append((scenario, int(size)))
    return out


def parse_piles(spec: str) -> list[str]:
    """``1,3,5`` or ``1-20`` (or both, comma separated): the --piles flag of the pile benchmarks."""
    out: list[str] = []
    for part in spec.split(","):
        lo, _, hi = part.partition("-")
        out += [str(k) for k in range(int(lo), int(hi) + 1)] if hi else [lo]
    return out
