"""S-expressions: the lexical layer under PDDL, used to give a problem's objects safe names.

Public blocksworld problems name their blocks with any letters, so the 500-block IPC problems
have blocks called ``on`` and ``or``: the ``pddl`` package refuses a keyword as a name, and
unified-planning's reader confuses an object named like a predicate with the predicate. This
module does no PDDL parsing of its own: it splits text into atoms and nested lists (``;``
starts a comment), lets the caller rename the atoms of one section, and writes the lists back,
so that the real PDDL readers see names they accept.

>>> tree = read("(define (problem p) ; a comment\\n (:objects on OR))")
>>> tree
[['define', ['problem', 'p'], [':objects', 'on', 'OR']]]
>>> write(tree[0])
'(define (problem p) (:objects on OR))'
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Union

from ..errors import InputError

SExpr = Union[str, list["SExpr"]]


def _tokens(text: str, source: str) -> list[tuple[str, int]]:
    """Atoms and parentheses with their line numbers; comments dropped."""
    out: list[tuple[str, int]] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split(";", 1)[0]
        for tok in line.replace("(", " ( ").replace(")", " ) ").split():
            out.append((tok, lineno))
    return out


def read(text: str, source: str = "<pddl>") -> list[SExpr]:
    """The top-level expressions of ``text``; unbalanced parentheses are an :class:`InputError` naming the line."""
    stack: list[list[SExpr]] = [[]]
    opened: list[int] = []
    for tok, lineno in _tokens(text, source):
        if tok == "(":
            stack.append([])
            opened.append(lineno)
        elif tok == ")":
            if len(stack) == 1:
                raise InputError(f"{source}: line {lineno}: ')' closes nothing")
            done = stack.pop()
            opened.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) > 1:
        raise InputError(f"{source}: line {opened[-1]}: '(' is never closed")
    return stack[0]


def write(expr: SExpr) -> str:
    """``expr`` as PDDL text on one line."""
    if isinstance(expr, str):
        return expr
    return "(" + " ".join(write(e) for e in expr) + ")"


def rename_arguments(expr: SExpr, rename: Callable[[str], str]) -> SExpr:
    """``expr`` with every atom that is not the head of its list passed through ``rename``.

    Heads are predicates and connectives (``(on a b)``, ``(and ...)``), so a block called ``on``
    is renamed where it is an argument and the predicate ``on`` is kept. An atom after ``-`` (a
    type name in a typed list) is kept too.

    >>> write(rename_arguments(read("(:goal (and (on on or)))")[0], str.upper))
    '(:goal (and (on ON OR)))'
    """
    if isinstance(expr, str):
        return expr
    out: list[SExpr] = expr[:1]
    for k, e in enumerate(expr[1:], 1):
        if isinstance(e, list):
            out.append(rename_arguments(e, rename))
        else:
            out.append(e if e == "-" or expr[k - 1] == "-" else rename(e))
    return out
