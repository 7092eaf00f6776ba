"""Safe PDDL names: valid, unique even case-insensitively, order-independent, and reversible."""

from __future__ import annotations

import random
import re

import pytest
from pddl_support import WEIRD_IDS

from mortplan.pddl.names import name_map

PDDL_NAME = re.compile(r"[a-z][a-z0-9_-]*")  # the PDDL name syntax, in the lower case we emit
KEYWORDS = {"and", "or", "not", "imply", "forall", "exists", "either", "object", "define", "domain", "problem"}
OUR_SYMBOLS = {  # predicate, type and action names of our encodings: unified-planning has one namespace
    "block", "at-start", "at-goal", "in-buffer", "off-start", "off-goal", "start-over-start", "goal-over-start",
    "start-over-goal", "goal-over-goal", "start-collides-goal", "goal-rests-on", "start-to-buffer",
    "start-to-goal", "buffer-to-goal", "goal-to-buffer",
}  # fmt: skip


def _random_ids(rng: random.Random, k: int) -> list[str]:
    alphabet = "aAbB09 -_();?\"'\n\téÉ箱"
    ids = {"".join(rng.choice(alphabet) for _ in range(rng.randint(1, 6))) for _ in range(k)}
    return sorted(ids)


def _check(ids: list[str]) -> None:
    m = name_map(ids)
    names = [m.name(i) for i in ids]
    for i, n in zip(ids, names):
        assert PDDL_NAME.fullmatch(n), (i, n)
        assert n not in KEYWORDS and n not in OUR_SYMBOLS
        assert m.object_id(n) == i and m.object_id(n.upper()) == i
    assert len({n.lower() for n in names}) == len(ids), "two ids share a name (case-insensitively)"


def test_weird_ids_get_valid_unique_names():
    _check(WEIRD_IDS)


@pytest.mark.parametrize("seed", range(20))
def test_random_ids_get_valid_unique_names(seed):
    _check(_random_ids(random.Random(seed), 40))


def test_plain_ids_stay_readable():
    m = name_map(["b0", "b1", "cube-7", "x_y"])
    assert [m.name(i) for i in ("b0", "b1", "cube-7", "x_y")] == ["o-b0", "o-b1", "o-cube-7", "o-x_y"]


def test_ids_equal_but_for_case_differ():
    m = name_map(["Box", "box", "BOX"])
    assert m.name("box") == "o-box"  # the id that is already a safe name keeps it
    assert len({m.name("Box"), m.name("BOX"), "o-box"}) == 3


def test_names_do_not_depend_on_order():
    rng = random.Random(7)
    ids = list(WEIRD_IDS)
    first = dict(name_map(ids).to_pddl)
    for _ in range(5):
        rng.shuffle(ids)
        assert dict(name_map(ids).to_pddl) == first


def test_collision_with_a_hashed_name_is_resolved():
    # an id spelled exactly like the hashed name another id gets must not steal or share it
    hashed = name_map(["Box"]).name("Box")
    m = name_map(["Box", hashed[len("o-") :]])
    assert m.name(hashed[len("o-") :]) == hashed  # the safe id keeps its own text
    assert m.name("Box") != hashed and m.object_id(m.name("Box")) == "Box"


def test_unknown_name_is_a_key_error():
    with pytest.raises(KeyError):
        name_map(["a"]).object_id("o-b")
