"""Ground truth for blocksworld: breadth-first search over block states, independent of mortplan.

A state gives each block what it stands on (a block index, or -1 for the table). A move takes a
clear block and puts it on the table or on another clear block. The goal is a set of facts
(x on y, x on the table); every other block may end anywhere. Nothing here reads PDDL, MORT
instances or mortplan's planners: the search knows only these rules.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

TABLE = -1


def fewest_moves(
    start: Iterable[Iterable[int]], goal_on: Iterable[tuple[int, int]], goal_table: Iterable[int], n: int
) -> int | None:
    """The fewest block moves from the start towers (bottom to top, block indices) to a state
    meeting the goal facts; None if no state does."""
    below = [TABLE] * n
    for tower in start:
        t = list(tower)
        for h in range(1, len(t)):
            below[t[h]] = t[h - 1]
    want = [(x, y) for x, y in goal_on] + [(x, TABLE) for x in goal_table]

    def done(s: tuple[int, ...]) -> bool:
        return all(s[x] == y for x, y in want)

    first = tuple(below)
    if done(first):
        return 0
    seen = {first}
    frontier = deque([(first, 0)])
    while frontier:
        s, d = frontier.popleft()
        covered = set(s)
        clear = [b for b in range(n) if b not in covered]
        for x in clear:
            targets = [TABLE] + [y for y in clear if y != x]
            for y in targets:
                if s[x] == y:
                    continue
                t = list(s)
                t[x] = y
                nxt = tuple(t)
                if nxt in seen:
                    continue
                if done(nxt):
                    return d + 1
                seen.add(nxt)
                frontier.append((nxt, d + 1))
    return None
