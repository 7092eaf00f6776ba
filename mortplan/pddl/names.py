"""Safe, unique, deterministic PDDL names for arbitrary object ids, and the way back.

PDDL names are case-insensitive and must look like ``[a-z][a-z0-9_-]*``; object ids in
mortplan are any non-empty strings (spaces, parentheses, semicolons, non-ASCII, PDDL
keywords, leading digits, ids that differ only in case). The scheme:

* every name starts with ``o-``, so no name starts with a digit or dash, none is a PDDL
  keyword, and none clashes with a predicate, type or action name of our encodings
  (unified-planning keeps all of those in one namespace);
* an id made only of ``a-z0-9_-`` (lower case) keeps its text: ``b3`` -> ``o-b3``;
* any other id is slugged (lower case, unsafe characters -> ``_``, at most 40 characters)
  and gets 8 hex digits of its SHA-256, so ``Box`` and ``box`` differ: ``o-box-3a9c...``;
* should two names still coincide, the later id (in sorted order) gets ``-2``, ``-3``, ...

The result depends only on the set of ids, not on their order, so re-export is
byte-identical.

>>> m = name_map(["b3", "Box", "box", "a b(c);", "and", "9lives", "-x", "é"])
>>> m.name("b3"), m.name("box"), m.name("and")
('o-b3', 'o-box', 'o-and')
>>> m.name("Box").startswith("o-box-"), m.name("a b(c);").startswith("o-a_b_c__-")
(True, True)
>>> m.object_id(m.name("Box").upper())  # PDDL is case-insensitive; so is the way back
'Box'
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

PREFIX = "o-"
_SAFE = re.compile(r"[a-z0-9_-]+")
_UNSAFE_CHAR = re.compile(r"[^a-z0-9_-]")
_MAX_SLUG = 40
#: what a PDDL name may look like (ASCII letter first); every name we emit matches it
PDDL_NAME = re.compile(r"[a-z][a-z0-9_-]*")


def slug(text: str, max_len: int = _MAX_SLUG) -> str:
    """``text`` in lower case with every character outside ``a-z0-9_-`` replaced by ``_``."""
    return _UNSAFE_CHAR.sub("_", text.lower())[:max_len]


def candidate_name(object_id: str) -> str:
    """The name ``object_id`` gets unless another id already took it (see the module docstring)."""
    if _SAFE.fullmatch(object_id) and len(object_id) <= _MAX_SLUG:
        return PREFIX + object_id
    digest = hashlib.sha256(object_id.encode("utf-8")).hexdigest()[:8]
    return f"{PREFIX}{slug(object_id)}-{digest}"


@dataclass(frozen=True)
class NameMap:
    """A one-to-one map between object ids and PDDL names (both directions)."""

    to_pddl: Mapping[str, str]
    to_id: Mapping[str, str]

    def name(self, object_id: str) -> str:
        """The PDDL name of ``object_id`` (KeyError if the id is unknown)."""
        return self.to_pddl[object_id]

    def object_id(self, pddl_name: str) -> str:
        """The object id behind ``pddl_name``, looked up case-insensitively (KeyError if unknown)."""
        return self.to_id[pddl_name.lower()]


def name_map(ids: Iterable[str]) -> NameMap:
    """Assign every id a safe PDDL name, unique even when compared case-insensitively."""
    unique = sorted(set(ids))
    taken: set[str] = set()
    to_pddl: dict[str, str] = {}
    # ids whose name is their own text go first, so they keep it whatever else is present
    for oid in sorted(unique, key=lambda i: (not _SAFE.fullmatch(i), i)):
        base = candidate_name(oid)
        name, k = base, 1
        while name in taken:
            k += 1
            name = f"{base}-{k}"
        taken.add(name)
        to_pddl[oid] = name
    to_id = {v: k for k, v in to_pddl.items()}
    return NameMap(MappingProxyType(dict(sorted(to_pddl.items()))), MappingProxyType(dict(sorted(to_id.items()))))
