"""The blocksworld import is exact: sipp's optimum equals exhaustive search over block moves and
Fast Downward's A* with LM-cut on the PDDL itself, for complete and partial goals, in both domains.

The default run checks 24 problems of 3 to 6 blocks; ``-m slow`` checks 300 of 3 to 8 blocks.
"""

from __future__ import annotations

import pytest
from blocks_cases import Case, cases
from bw_bfs import fewest_moves

import mortplan
from mortplan.pddl.blocks_mort import plan_actions, to_instance
from mortplan.pddl.blocksworld import parse_domain, parse_problem, replay

FAST = cases(range(3, 7), 6)
FULL = cases(range(3, 9), 50)


def _fd_opt_length(c: Case, tmp_path) -> int:
    from mortplan.planners.up_engine import run_engine

    (tmp_path / "d.pddl").write_text(c.domain)
    (tmp_path / "p.pddl").write_text(c.problem)
    res = run_engine("fast-downward-opt", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), 120)
    assert res.get("status") == "SOLVED_OPTIMALLY", res
    return len(res["steps"])


def check(c: Case, tmp_path) -> None:
    truth = fewest_moves(c.start, c.goal_on, c.goal_table, c.n)
    assert truth is not None
    p = parse_problem(parse_domain(c.domain), c.problem)
    bi = to_instance(p)
    res = mortplan.solve(bi.instance, "sipp", stability="none")
    assert res.status.value == "optimal"
    assert res.num_moves == truth, c.name
    actions = plan_actions(bi, res.moves)
    assert replay(p, actions) is None
    per_move = 2 if c.style == "4-op" else 1
    assert len(actions) == per_move * truth
    assert _fd_opt_length(c, tmp_path) == per_move * truth, c.name


@pytest.mark.parametrize("c", FAST, ids=lambda c: c.name)
def test_sipp_equals_bfs_and_fast_downward(c, tmp_path):
    check(c, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("c", FULL, ids=lambda c: c.name)
def test_sipp_equals_bfs_and_fast_downward_300(c, tmp_path):
    check(c, tmp_path)


def test_the_cases_cover_both_goal_kinds_and_open_blocks():
    kinds = {c.name.split("-")[3] for c in FULL}
    assert kinds == {"complete", "ipc", "random"}
    assert len(FULL) >= 300
    # some problems have a block in no goal fact, and some an open block that can stay
    free = [c for c in FULL if any(all(b not in f for f in c.goal_on) and b not in c.goal_table for b in range(c.n))]
    assert len(free) > 50
