"""The blocksworld ground truth itself, on cases whose optimum is known by hand."""

from bw_bfs import fewest_moves


def test_known_optima():
    # a 3-tower reversed: 0 1 2 -> 2 1 0 (2 on the table, 1 on 2, 0 on 1): move 2, 1, then 0 = 3 moves
    assert fewest_moves([[0, 1, 2]], [(1, 2), (0, 1)], [2], 3) == 3
    # Sussman anomaly: C on A, A and B on the table; goal A on B on C: 3 moves
    a, b, c = 0, 1, 2
    assert fewest_moves([[a, c], [b]], [(a, b), (b, c)], [], 3) == 3
    # nothing to do
    assert fewest_moves([[0, 1]], [(1, 0)], [0], 2) == 0
    # an open base can stay where it is: 1 on 0 at the start, goal only "2 on 1"
    assert fewest_moves([[0, 1], [2]], [(2, 1)], [], 3) == 1
    # a swap of two blocks: 1 on 0 -> 0 on 1: 2 moves
    assert fewest_moves([[0, 1]], [(0, 1)], [1], 2) == 2
