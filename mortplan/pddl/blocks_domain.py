"""Blocksworld domains recognised by their structure, not their names (docs/pddl.md, "Blocksworld import").

A domain is blocksworld when its predicates and actions match one of two templates up to
renaming of predicates, actions and parameters:

* 4 operators: ``on/2``, a table, clear and holding predicate ``/1``, an empty-hand ``/0``;
  pick-up, put-down, stack, unstack with the textbook preconditions and effects;
* 3 operators: ``on/2``, table and clear ``/1``; move block to block, block to table, table
  to block.

Anything else is an :class:`~mortplan.errors.InputError` saying what did not match. The text is
parsed by the ``pddl`` package after folding letters to lower case (PDDL is case-insensitive,
the package's keywords are not).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from ..errors import InputError
from . import sexpr

STYLES = ("4-op", "3-op")

# Templates: predicate roles with arities; each action as (parameters, preconditions,
# effects), a literal being (positive?, role, parameter indices).
_ROLES = {"4-op": {"on": 2, "table": 1, "clear": 1, "hold": 1, "empty": 0}, "3-op": {"on": 2, "table": 1, "clear": 1}}
Lit = tuple[bool, str, tuple[int, ...]]
_T = True
_F = False
_TEMPLATES: dict[str, dict[str, tuple[int, frozenset[Lit], frozenset[Lit]]]] = {
    "4-op": {
        "pickup": (1, frozenset({(_T, "clear", (0,)), (_T, "table", (0,)), (_T, "empty", ())}),
                   frozenset({(_F, "table", (0,)), (_F, "clear", (0,)), (_F, "empty", ()), (_T, "hold", (0,))})),
        "putdown": (1, frozenset({(_T, "hold", (0,))}),
                    frozenset({(_F, "hold", (0,)), (_T, "clear", (0,)), (_T, "empty", ()), (_T, "table", (0,))})),
        "stack": (2, frozenset({(_T, "hold", (0,)), (_T, "clear", (1,))}),
                  frozenset({(_F, "hold", (0,)), (_F, "clear", (1,)), (_T, "clear", (0,)), (_T, "empty", ()),
                             (_T, "on", (0, 1))})),
        "unstack": (2, frozenset({(_T, "on", (0, 1)), (_T, "clear", (0,)), (_T, "empty", ())}),
                    frozenset({(_T, "hold", (0,)), (_T, "clear", (1,)), (_F, "clear", (0,)), (_F, "empty", ()),
                               (_F, "on", (0, 1))})),
    },
    "3-op": {
        # parameters: block moved, from, to
        "block-to-block": (3, frozenset({(_T, "clear", (0,)), (_T, "clear", (2,)), (_T, "on", (0, 1))}),
                           frozenset({(_F, "clear", (2,)), (_F, "on", (0, 1)), (_T, "on", (0, 2)), (_T, "clear", (1,))})),
        "block-to-table": (2, frozenset({(_T, "clear", (0,)), (_T, "on", (0, 1))}),
                           frozenset({(_F, "on", (0, 1)), (_T, "table", (0,)), (_T, "clear", (1,))})),
        "table-to-block": (2, frozenset({(_T, "clear", (0,)), (_T, "clear", (1,)), (_T, "table", (0,))}),
                           frozenset({(_F, "clear", (1,)), (_F, "table", (0,)), (_T, "on", (0, 1))})),
    },
}


@dataclass(frozen=True)
class BlocksDomain:
    """A blocksworld domain as its file spells it.

    ``predicates`` maps each role (``on``, ``table``, ``clear``, and for 4 operators ``hold``,
    ``empty``) to the domain's predicate name; ``actions`` maps each role (``pickup``,
    ``putdown``, ``stack``, ``unstack``, or ``block-to-block``, ``block-to-table``,
    ``table-to-block``) to the domain's action name and, for each of the domain action's
    parameters in order, which template parameter it is.
    """

    name: str
    style: str
    predicates: Mapping[str, str]
    actions: Mapping[str, tuple[str, tuple[int, ...]]]
    #: the domain declares types (then the problem's object types are kept for the PDDL tools)
    typed: bool = False

    def action(self, role: str, *args: str) -> tuple[str, tuple[str, ...]]:
        """The domain's action for template ``role`` applied to ``args`` (in template order)."""
        name, order = self.actions[role]
        return name, tuple(args[k] for k in order)


def _read_text(path: str | Path, what: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what} file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read the {what} file: {e}") from None


def _literals(formula: object, params: dict[str, int], where: str) -> frozenset[Lit]:
    """A conjunction of (negated) atoms over the action's parameters, as template literals."""
    from pddl.logic.base import And, Not
    from pddl.logic.predicates import Predicate

    parts = formula.operands if isinstance(formula, And) else (() if formula is None else (formula,))
    out = set()
    for part in parts:
        positive = not isinstance(part, Not)
        atom = part if positive else part.argument
        if not isinstance(atom, Predicate):
            raise InputError(f"{where}: {_short(part)} is not a (negated) predicate; blocksworld has only those")
        idx = []
        for t in atom.terms:
            if getattr(t, "name", None) not in params or type(t).__name__ != "Variable":
                raise InputError(f"{where}: {_short(atom)} names a constant; blocksworld's actions use only parameters")
            idx.append(params[t.name])
        out.add((positive, atom.name, tuple(idx)))
    return frozenset(out)


def _short(x: object) -> str:
    text = " ".join(str(x).split())
    return text if len(text) <= 60 else text[:57] + "..."


def read_domain(path: str | Path) -> BlocksDomain:
    """Read a domain file and recognise it as 4- or 3-operator blocksworld, or raise :class:`InputError`."""
    text = _read_text(path, "domain")
    return parse_domain(text, str(path))


@functools.lru_cache(maxsize=1)
def _parsers() -> tuple:
    """The ``pddl`` package's domain and problem parsers, built once (building the grammar is slow)."""
    from pddl.parser.domain import DomainParser
    from pddl.parser.problem import ProblemParser

    return DomainParser(), ProblemParser()


def parse_domain(text: str, source: str = "<domain>") -> BlocksDomain:
    """:func:`read_domain` on domain text."""
    sexpr.read(text, source)  # balanced parentheses, with a line number if not
    try:
        dom = _parsers()[0](text.lower())
    except Exception as e:  # the package raises lark and its own errors
        raise InputError(f"{source}: not a PDDL domain: {_first_line(e)}") from None
    preds = {p.name: p.arity for p in dom.predicates}
    actions = {}
    for a in dom.actions:
        params = {v.name: k for k, v in enumerate(a.parameters)}
        where = f"{source}: not a blocksworld domain: action {a.name}"
        actions[a.name] = (len(params), _literals(a.precondition, params, where), _literals(a.effect, params, where))
    why = []
    for style in STYLES:
        found = _match(style, preds, actions)
        if isinstance(found, BlocksDomain):
            return BlocksDomain(dom.name, style, found.predicates, found.actions, bool(dom.types))
        why.append(found)
    raise InputError(f"{source}: not a blocksworld domain: {why[0]}; {why[1]}")


def _first_line(e: Exception) -> str:
    s = str(e).strip().splitlines()
    return s[0] if s else type(e).__name__


def _match(style: str, preds: dict[str, int], actions: dict) -> BlocksDomain | str:
    """The role assignment that makes the domain equal to ``style``'s template, else why not."""
    roles = _ROLES[style]
    templates = _TEMPLATES[style]
    if sorted(preds.values()) != sorted(roles.values()):
        want = ", ".join(f"{r}/{a}" for r, a in roles.items())
        return f"{style} wants {len(roles)} predicates ({want}), got {', '.join(f'{p}/{a}' for p, a in preds.items())}"
    if len(actions) != len(templates):
        return f"{style} wants {len(templates)} actions, got {len(actions)} ({', '.join(actions)})"
    role_names = list(roles)
    pred_names = list(preds)
    for perm in itertools.permutations(pred_names):
        assign = dict(zip(role_names, perm))
        if any(preds[assign[r]] != roles[r] for r in role_names):
            continue
        back = {v: k for k, v in assign.items()}
        matched = {}
        for aname, (arity, pre, eff) in actions.items():
            pre_r = frozenset((s, back[p], i) for s, p, i in pre)
            eff_r = frozenset((s, back[p], i) for s, p, i in eff)
            for role, (t_arity, t_pre, t_eff) in templates.items():
                if t_arity != arity or role in matched:
                    continue
                for order in itertools.permutations(range(arity)):
                    # domain parameter k is template parameter order[k]
                    pre_t = frozenset((s, r, tuple(order[k] for k in i)) for s, r, i in pre_r)
                    eff_t = frozenset((s, r, tuple(order[k] for k in i)) for s, r, i in eff_r)
                    if pre_t == t_pre and eff_t == t_eff:
                        matched[role] = (aname, tuple(order))
                        break
                if role in matched and matched[role][0] == aname:
                    break
        if len(matched) == len(templates):
            return BlocksDomain("", style, MappingProxyType(assign), MappingProxyType(matched))
    return f"no renaming of its predicates and parameters makes its actions the {style} ones ({', '.join(templates)})"
