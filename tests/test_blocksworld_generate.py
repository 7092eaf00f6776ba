"""``generate blocksworld``: uniform random states (checked by a chi-square test on tiny sizes), seeded
problems, the bundled problems and their optima."""

from __future__ import annotations

import csv
import math
import random
from collections import Counter
from pathlib import Path

import pytest
from bw_bfs import fewest_moves

import mortplan
from mortplan.cli import main
from mortplan.pddl.blocks_mort import to_instance
from mortplan.pddl.blocksworld import parse_domain, parse_problem, read_domain, read_problem
from mortplan.scenarios.blocksworld import _log_counts, domain_text, random_problem, random_state

ROOT = Path(__file__).resolve().parent.parent
#: states of n labelled blocks (OEIS A000262: sets of lists)
STATES = {1: 1, 2: 3, 3: 13, 4: 73, 5: 501}


def _canonical(towers) -> tuple:
    return tuple(sorted(towers))


def _all_states(blocks: tuple[str, ...]) -> set:
    """Every state, by inserting the blocks one at a time in every possible way (independent of the sampler's counts)."""
    states = {()}
    for b in blocks:
        nxt = set()
        for s in states:
            towers = [list(t) for t in s]
            nxt.add(_canonical([tuple(t) for t in towers] + [(b,)]))
            for k, t in enumerate(towers):
                for pos in range(len(t) + 1):
                    new = [tuple(u) for u in towers]
                    new[k] = tuple(t[:pos] + [b] + t[pos:])
                    nxt.add(_canonical(new))
        states = nxt
    return states


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_the_state_count_is_the_known_sequence(n):
    blocks = tuple(f"b{k}" for k in range(n))
    assert len(_all_states(blocks)) == STATES[n]
    f = _log_counts(n)
    assert round(math.exp(f[n][0])) == STATES[n]


@pytest.mark.parametrize("n", [3, 4])
def test_states_are_drawn_uniformly(n):
    from scipy.stats import chisquare

    blocks = tuple(f"b{k}" for k in range(n))
    everything = _all_states(blocks)
    rng = random.Random(7)
    counts = _log_counts(n)
    draws = 200 * len(everything)
    seen = Counter(_canonical(random_state(blocks, rng, counts)) for _ in range(draws))
    assert set(seen) == everything
    stat, p = chisquare([seen[s] for s in sorted(everything)])
    assert p > 0.001, (stat, p)


def test_large_sizes_use_logarithms_and_agree_with_exact_counts():
    import math

    exact = _log_counts(40)
    from mortplan.scenarios import blocksworld as bw

    old = bw.EXACT_UP_TO
    try:
        bw.EXACT_UP_TO = 0
        logs = _log_counts(40)
    finally:
        bw.EXACT_UP_TO = old
    for r in (1, 10, 40):
        for k in (0, 1, 5):
            if k <= 40 - r:
                assert math.isclose(exact[r][k], logs[r][k], rel_tol=1e-9)


def test_generate_is_seeded_and_writes_the_domain(tmp_path):
    a, b = tmp_path / "a" / "p.pddl", tmp_path / "b" / "p.pddl"
    assert main(["generate", "blocksworld", "--blocks", "12", "--seed", "4", "--partial", "-o", str(a)]) == 0
    assert main(["generate", "blocksworld", "--blocks", "12", "--seed", "4", "--partial", "-o", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert (a.parent / "domain.pddl").read_text() == domain_text()
    p = read_problem(read_domain(a.parent / "domain.pddl"), a)
    assert not p.goal_table and len(p.blocks) == 12
    assert random_problem(12, 5).start != random_problem(12, 4).start


def test_the_shipped_domain_is_checked_in_unchanged():
    text = domain_text()
    assert (ROOT / "domains" / "blocksworld.pddl").read_text() == text
    assert (ROOT / "problems" / "blocksworld" / "domain.pddl").read_text() == text
    assert parse_domain(text).style == "4-op"


def _bundled():
    with open(ROOT / "problems" / "blocksworld" / "optima.csv") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("row", _bundled(), ids=lambda r: r["problem"])
def test_bundled_problems_have_their_optima(row):
    folder = ROOT / "problems" / "blocksworld"
    p = parse_problem(parse_domain(domain_text()), (folder / f"{row['problem']}.pddl").read_text())
    assert int(row["blocks"]) == len(p.blocks) and row["goal"] == ("complete" if p.complete else "partial")
    res = mortplan.solve(to_instance(p).instance, "sipp", stability="none")
    assert res.status.value == "optimal" and res.num_moves == int(row["moves"])
    assert int(row["plan_length"]) == 2 * int(row["moves"])
    if len(p.blocks) <= 8:  # small enough for the exhaustive search
        idx = {b: k for k, b in enumerate(p.blocks)}
        start = [[idx[b] for b in t] for t in p.start]
        on = [(idx[x], idx[y]) for x, y in p.goal_on]
        assert fewest_moves(start, on, [idx[x] for x in p.goal_table], len(p.blocks)) == int(row["moves"])
