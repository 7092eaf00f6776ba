"""Blocksworld PDDL in: a domain recognised by its structure, a problem read into towers and goal facts.

The reader is the ``pddl`` package (a real PDDL grammar); unified-planning's reader reads the
same files in the tests, as a second opinion. Two things are done before the ``pddl`` package
sees the text, both lexical (:mod:`mortplan.pddl.sexpr`): letters are folded to lower case
(PDDL is case-insensitive, the package's keywords are not), and the problem's objects get
safe names (public problems call blocks ``on`` or ``or``), kept in :attr:`BlocksProblem.safe`
so every name written back is the problem's own.

The domain is recognised by :mod:`mortplan.pddl.blocks_domain`; anything that is not one legal
blocksworld problem is an :class:`~mortplan.errors.InputError` saying what is wrong.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ..errors import InputError
from . import sexpr
from .blocks_domain import STYLES, BlocksDomain, _first_line, _parsers, _read_text, parse_domain, read_domain

__all__ = [
    "STYLES", "BlocksDomain", "BlocksProblem", "parse_domain", "parse_problem", "read_domain", "read_problem", "replay",
]


@dataclass(frozen=True)
class BlocksProblem:
    """A blocksworld problem: blocks (as spelled in ``:objects``), start towers and goal facts.

    ``start`` lists towers bottom to top, in the order their bottom blocks are declared.
    ``goal_on`` holds (x, y) for each goal fact "x on y", ``goal_table`` the blocks the goal
    puts on the table; a block in neither is open at its bottom (docs/pddl.md).
    ``safe`` maps each block to the name the PDDL readers were given; ``safe_text`` is the
    problem file with those names (what unified-planning and the symbolic engines read).
    """

    name: str
    domain: BlocksDomain
    blocks: tuple[str, ...]
    start: tuple[tuple[str, ...], ...]
    goal_on: tuple[tuple[str, str], ...]
    goal_table: tuple[str, ...]
    safe: Mapping[str, str]
    safe_text: str = field(default="", repr=False, compare=False)

    @property
    def complete(self) -> bool:
        """Every block's place is fixed by the goal."""
        return len(self.goal_on) + len(self.goal_table) == len(self.blocks)

    def block(self, pddl_name: str) -> str | None:
        """The block a PDDL name denotes (case-insensitive), None if none."""
        return _lower_index(self.blocks).get(pddl_name.lower())


def _lower_index(blocks: tuple[str, ...]) -> dict[str, str]:
    return {b.lower(): b for b in blocks}


def read_problem(domain: BlocksDomain, path: str | Path) -> BlocksProblem:
    """Read a problem file of ``domain`` into towers and goal facts, or raise :class:`InputError`."""
    return parse_problem(domain, _read_text(path, "problem"), str(path))


def _objects_section(tree: list, source: str) -> tuple[list, list[str]]:
    """The ``(define ...)`` list of a problem and its declared object names (types skipped)."""
    if len(tree) != 1 or not isinstance(tree[0], list) or not tree[0] or str(tree[0][0]).lower() != "define":
        raise InputError(f"{source}: not a PDDL problem: expected one (define (problem ...) ...)")
    names: list[str] = []
    for part in tree[0][1:]:
        if isinstance(part, list) and part and isinstance(part[0], str) and part[0].lower() == ":objects":
            atoms = part[1:]
            k = 0
            while k < len(atoms):
                if atoms[k] == "-":
                    k += 2  # a type name follows
                    continue
                if isinstance(atoms[k], str):
                    names.append(atoms[k])
                k += 1
    return tree[0], names


def parse_problem(domain: BlocksDomain, text: str, source: str = "<problem>") -> BlocksProblem:
    """:func:`read_problem` on problem text."""
    from pddl.logic.base import And
    from pddl.logic.predicates import Predicate

    tree = sexpr.read(text, source)
    define, names = _objects_section(tree, source)
    lower = {}
    for n in names:
        if n.lower() in lower:
            raise InputError(f"{source}: object {n} is declared twice (PDDL names ignore case)")
        lower[n.lower()] = n
    safe = {n: f"mortplan-obj-{k}" for k, n in enumerate(names)}
    by_safe = {v: k for k, v in safe.items()}
    renamed = []
    for part in define:
        head = part[0].lower() if isinstance(part, list) and part and isinstance(part[0], str) else ""
        if head in (":objects", ":init", ":goal"):
            part = sexpr.rename_arguments(part, lambda a: safe.get(lower.get(a.lower(), ""), a))
        if head == ":objects" and not domain.typed:
            # object types an untyped domain never declared: unified-planning refuses them, and they mean nothing
            part = [a for k, a in enumerate(part) if a != "-" and (k == 0 or part[k - 1] != "-")]
        renamed.append(part)
    try:
        prob = _parsers()[1](sexpr.write(renamed).lower())
    except Exception as e:
        raise InputError(f"{source}: not a PDDL problem: {_first_line(e)}") from None
    if domain.name and prob.domain_name != domain.name:
        raise InputError(f"{source}: the problem is for domain {prob.domain_name!r}, the domain file defines {domain.name!r}")
    blocks = tuple(names)
    if not blocks:
        raise InputError(f"{source}: no objects: a blocksworld problem needs blocks")
    roles = {v: k for k, v in domain.predicates.items()}

    def facts(atoms, where: str) -> list[tuple[str, tuple[str, ...]]]:
        out = []
        for atom in atoms:
            if not isinstance(atom, Predicate):
                raise InputError(f"{source}: {where}: {_unsafe(str(atom), by_safe)} is not a positive fact")
            if atom.name not in roles:
                raise InputError(f"{source}: {where}: unknown predicate {atom.name!r}")
            args = []
            for t in atom.terms:
                if t.name not in by_safe:
                    raise InputError(f"{source}: {where}: {t.name!r} is not a declared object")
                args.append(by_safe[t.name])
            out.append((roles[atom.name], tuple(args)))
        return out

    init = facts(prob.init, "init")
    goal_f = prob.goal
    goal = facts(goal_f.operands if isinstance(goal_f, And) else [goal_f], "goal")
    start = _start_towers(domain, blocks, init, source)
    goal_on, goal_table = _goal_facts(domain, blocks, goal, source)
    return BlocksProblem(
        prob.name, domain, blocks, start, goal_on, goal_table, MappingProxyType(safe), sexpr.write(renamed) + "\n"
    )


def _unsafe(text: str, by_safe: Mapping[str, str]) -> str:
    return " ".join(by_safe.get(w.strip("()"), w) for w in text.split())


def _start_towers(domain: BlocksDomain, blocks: tuple[str, ...], init: list, source: str) -> tuple[tuple[str, ...], ...]:
    """The init facts as towers, refusing anything that is not one legal state with an empty hand."""
    below: dict[str, str] = {}
    table: set[str] = set()
    clear: set[str] = set()
    empty = False
    for role, args in init:
        if role == "on":
            x, y = args
            if x in below or x in table:
                raise InputError(f"{source}: init: block {x} is placed twice")
            if x == y:
                raise InputError(f"{source}: init: block {x} is on itself")
            below[x] = y
        elif role == "table":
            if args[0] in below:
                raise InputError(f"{source}: init: block {args[0]} is placed twice")
            table.add(args[0])
        elif role == "clear":
            clear.add(args[0])
        elif role == "empty":
            empty = True
        else:
            raise InputError(f"{source}: init: the hand holds {args[0]}; mortplan starts from an empty hand")
    if domain.style == "4-op" and not empty:
        raise InputError(f"{source}: init: no ({domain.predicates['empty']}): the hand must start empty")
    above: dict[str, str] = {}
    for x, y in below.items():
        if y in above:
            raise InputError(f"{source}: init: blocks {above[y]} and {x} are both on {y}")
        above[y] = x
    for b in blocks:
        if b not in below and b not in table:
            raise InputError(f"{source}: init: block {b} is neither on the table nor on a block")
        if (b not in above) != (b in clear):
            state = "has a block on it" if b in above else "has nothing on it"
            raise InputError(f"{source}: init: block {b} {state}, but its clear fact says otherwise")
    towers = []
    for b in blocks:
        if b in table:
            t = [b]
            while t[-1] in above:
                t.append(above[t[-1]])
            towers.append(tuple(t))
    if sum(map(len, towers)) != len(blocks):
        raise InputError(f"{source}: init: some blocks stand on each other in a cycle, never reaching the table")
    return tuple(towers)


def _goal_facts(domain: BlocksDomain, blocks: tuple[str, ...], goal: list, source: str):
    """The goal's on and table facts, refusing a goal no state satisfies (and clear facts that constrain)."""
    below: dict[str, str] = {}
    above: dict[str, str] = {}
    table: set[str] = set()
    clear: set[str] = set()
    for role, args in goal:
        if role == "on":
            x, y = args
            if below.get(x, y) != y or x in table or x == y:
                raise InputError(f"{source}: goal: block {x} is asked to be in two places")
            if above.get(y, x) != x:
                raise InputError(f"{source}: goal: blocks {above[y]} and {x} are both asked on {y}")
            below[x], above[y] = y, x
        elif role == "table":
            if args[0] in below:
                raise InputError(f"{source}: goal: block {args[0]} is asked to be in two places")
            table.add(args[0])
        elif role == "clear":
            clear.add(args[0])
        elif role == "hold":
            raise InputError(f"{source}: goal: holding a block is not a blocksworld goal mortplan reads")
    for x in below:  # a goal cycle: x on y on ... on x
        seen, b = set(), x
        while b in below:
            if b in seen:
                raise InputError(f"{source}: goal: blocks on each other in a cycle (through {b})")
            seen.add(b)
            b = below[b]
    complete = len(below) + len(table) == len(blocks)
    for c in sorted(clear):
        if c in above:
            raise InputError(f"{source}: goal: block {c} is asked clear and under {above[c]}")
        if not complete:
            raise InputError(f"{source}: goal: (clear {c}) in a partial goal is not supported")
    order = {b: k for k, b in enumerate(blocks)}
    goal_on = tuple(sorted(below.items(), key=lambda xy: order[xy[0]]))
    return goal_on, tuple(b for b in blocks if b in table)


def replay(problem: BlocksProblem, actions: list[tuple[str, tuple[str, ...]]]) -> str | None:
    """Apply ``actions`` (the domain's names, any case) from the start; None if they are legal and
    reach the goal, else what went wrong first (``action 3 (stack a b): b is not clear``).

    This is blocksworld's own semantics written out, independent of any PDDL tool: the plan
    check beside unified-planning's validator.
    """
    d = problem.domain
    by_name = {a.lower(): (role, order) for role, (a, order) in d.actions.items()}
    on = {b: TABLE_NAME for b in problem.blocks}
    for tower in problem.start:
        for h in range(1, len(tower)):
            on[tower[h]] = tower[h - 1]
    top: dict[str, str] = {v: k for k, v in on.items() if v != TABLE_NAME}
    held: str | None = None
    for k, (name, args) in enumerate(actions, 1):
        shown = f"action {k} ({' '.join((name, *args))})"
        if name.lower() not in by_name:
            return f"{shown}: the domain has no action {name}"
        role, order = by_name[name.lower()]
        if len(args) != len(order):
            return f"{shown}: expected {len(order)} arguments"
        blocks = [problem.block(a) for a in args]
        if None in blocks:
            return f"{shown}: {args[blocks.index(None)]} is not a block of the problem"
        t = [""] * len(order)
        for pos, tpos in enumerate(order):
            t[tpos] = blocks[pos]
        x = t[0]
        picks = role in ("pickup", "unstack", "block-to-block", "block-to-table", "table-to-block")
        if picks:
            src = TABLE_NAME if role in ("pickup", "table-to-block") else t[1]
            if held is not None:
                return f"{shown}: the hand holds {held}"
            if on.get(x) is None or on[x] != src:
                return f"{shown}: {x} is not on {'the table' if src == TABLE_NAME else src}"
            if x in top:
                return f"{shown}: {x} is not clear ({top[x]} is on it)"
            if src != TABLE_NAME:
                del top[src]
            on[x] = None  # type: ignore[assignment]
            held = x
        if role in ("putdown", "stack", "block-to-block", "block-to-table", "table-to-block"):
            if held != x:
                return f"{shown}: the hand does not hold {x}"
            dst = TABLE_NAME if role in ("putdown", "block-to-table") else t[-1]
            if dst != TABLE_NAME:
                if dst == x or on.get(dst) is None or dst in top:
                    return f"{shown}: {dst} is not clear"
                top[dst] = x
            on[x] = dst
            held = None
    for x, y in problem.goal_on:
        if on[x] != y:
            return f"the goal ({x} on {y}) is not met"
    for x in problem.goal_table:
        if on[x] != TABLE_NAME:
            return f"the goal ({x} on the table) is not met"
    if held is not None:
        return f"the plan ends holding {held}"
    return None


#: the table, as a support (no block is called "")
TABLE_NAME = ""
