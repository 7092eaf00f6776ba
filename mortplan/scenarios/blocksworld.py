"""Random blocksworld problems with start and goal states drawn uniformly (Slaney and Thiébaux's method).

A state of n labelled blocks is a set of towers. Put the blocks down one at a time, in a fixed
order: each goes either on the table as a new tower, or into one of the towers already there,
at one of its (height + 1) positions counting from the bottom. Every state arises from exactly
one such sequence of choices, so drawing each choice with probability proportional to the
number of states it leads to draws states uniformly. With k towers and m blocks placed, a new
block has m + k insertion positions; ``f(r, k)``, the number of ways to place the last r blocks,
obeys ``f(0, k) = 1`` and ``f(r, k) = f(r - 1, k + 1) + (n - r + k) f(r - 1, k)`` (bwstates'
recurrence, in the counting of this construction). The counts are exact integers for small n and
logarithms beyond (their ratios are all the sampler needs).

With ``partial``, the goal keeps only its ``on`` facts, as the IPC 2000 problems do: every goal
tower's base is open, and a block alone in its goal tower appears in no goal fact.

>>> p = random_problem(5, seed=1)
>>> sorted(sum(p.start, ())) == sorted(p.blocks)
True
>>> text = problem_text(p)
>>> text.startswith("(define (problem bw-n5-s1)")
True
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from importlib import resources

#: below this many blocks the counts are exact integers
EXACT_UP_TO = 60


@dataclass(frozen=True)
class RandomProblem:
    """A generated problem: blocks, start and goal towers (bottom to top), and whether the goal is partial."""

    name: str
    blocks: tuple[str, ...]
    start: tuple[tuple[str, ...], ...]
    goal: tuple[tuple[str, ...], ...]
    partial: bool


def _log_counts(n: int) -> list[list[float]]:
    """``f[r][k]`` of the module docstring, as natural logarithms (exact integers turned into floats when small)."""
    if n <= EXACT_UP_TO:
        exact = [[1] * (n + 2)]
        for r in range(1, n + 1):
            prev = exact[-1]
            exact.append([prev[k + 1] + (n - r + k) * prev[k] for k in range(n - r + 1)] + [0])
        return [[math.log(v) if v else -math.inf for v in row] for row in exact]
    logs = [[0.0] * (n + 2)]
    for r in range(1, n + 1):
        prev = logs[-1]
        row = []
        for k in range(n - r + 1):
            a, b = prev[k + 1], math.log(n - r + k) + prev[k] if n - r + k else -math.inf
            hi = max(a, b)
            row.append(hi + math.log(math.exp(a - hi) + math.exp(b - hi)) if hi > -math.inf else -math.inf)
        logs.append(row + [-math.inf])
    return logs


def random_state(blocks: tuple[str, ...], rng: random.Random, counts: list[list[float]] | None = None) -> tuple[tuple[str, ...], ...]:
    """A uniformly random state of ``blocks`` as towers, bottom to top."""
    n = len(blocks)
    f = counts if counts is not None else _log_counts(n)
    towers: list[list[str]] = []
    for m, b in enumerate(blocks):
        r, k = n - m, len(towers)
        # new tower: f(r-1, k+1) of the f(r, k) completions
        p_new = math.exp(f[r - 1][k + 1] - f[r][k])
        if rng.random() < p_new:
            towers.append([b])
            continue
        slot = rng.randrange(m + k)  # one of the m + k insertion positions
        for t in towers:
            if slot <= len(t):
                t.insert(slot, b)
                break
            slot -= len(t) + 1
    return tuple(tuple(t) for t in towers)


def random_problem(n: int, seed: int = 0, partial: bool = False) -> RandomProblem:
    """A problem of ``n`` blocks ``b1..bn`` with independent uniform start and goal states."""
    if n < 1:
        raise ValueError(f"blocks must be >= 1, got {n}")
    rng = random.Random(f"blocksworld-{n}-{seed}")
    blocks = tuple(f"b{k}" for k in range(1, n + 1))
    counts = _log_counts(n)
    start = random_state(blocks, rng, counts)
    goal = random_state(blocks, rng, counts)
    name = f"bw-n{n}-s{seed}" + ("-partial" if partial else "")
    return RandomProblem(name, blocks, start, goal, partial)


def problem_text(p: RandomProblem) -> str:
    """The problem in the domain of :func:`domain_text` (IPC 2000 spelling)."""
    init = ["(handempty)"]
    for t in p.start:
        init.append(f"(ontable {t[0]})")
        init += [f"(on {t[h]} {t[h - 1]})" for h in range(1, len(t))]
        init.append(f"(clear {t[-1]})")
    goal = []
    for t in p.goal:
        if not p.partial:
            goal.append(f"(ontable {t[0]})")
        goal += [f"(on {t[h]} {t[h - 1]})" for h in range(1, len(t))]
    lines = [
        f"(define (problem {p.name})",
        "  (:domain blocks)",
        f"  (:objects {' '.join(p.blocks)})",
        f"  (:init {' '.join(init)})",
        f"  (:goal (and {' '.join(goal)})))",
    ]
    return "\n".join(lines) + "\n"


def domain_text() -> str:
    """The 4-operator blocksworld domain mortplan ships (``domains/blocksworld.pddl``)."""
    return resources.files("mortplan").joinpath("data/blocksworld.pddl").read_text(encoding="utf-8")
