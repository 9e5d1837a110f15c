"""Speed work that must not change an answer (the search on a grid: tests/analyses/test_grid.py).

:func:`omnicert.analyses.simulation.integrate._next_piece`, the pieces a simulation is integrated
in, on hand-made knot sequences: dense knots are stepped over, jumps and sparse knots are not.
"""

from __future__ import annotations

import numpy as np

from omnicert.analyses.simulation import integrate


def test_dense_knots_are_stepped_over_and_jumps_are_not() -> None:
    breaks = np.array([0.05 * k for k in range(1, 40)])  # knots 0.05 s apart up to 1.95 s
    jumps = [False] * len(breaks)
    jumps[29] = True  # a jump of the reference at 1.5 s
    # No step size yet: the first piece ends at the first knot.
    assert integrate._next_piece(0.0, 3.0, breaks, jumps, 0, None) == (0.0, 0.05, 1)
    # A natural step of 0.09 s: the first knot at least 8 steps (0.72 s) on is 0.8 s.
    a, b, nxt = integrate._next_piece(0.05, 3.0, breaks, jumps, 1, 0.09)
    assert (a, nxt) == (0.05, 16) and b == breaks[15]
    # A jump inside the reach ends the piece there.
    a, b, nxt = integrate._next_piece(1.0, 3.0, breaks, jumps, 20, 0.1)
    assert b == breaks[29] and nxt == 30
    # Past the last knot the piece runs to the end of the horizon.
    assert integrate._next_piece(1.96, 3.0, breaks, jumps, 39, 0.1) == (1.96, 3.0, 39)


def test_sparse_knots_are_each_restarted_at() -> None:
    breaks = np.array([10.0, 20.0, 30.0])
    jumps = [False, False, False]
    ends = []
    a, nxt = 0.0, 0
    while a < 40.0:
        _, b, nxt = integrate._next_piece(a, 40.0, breaks, jumps, nxt, 0.5)
        ends.append(b)
        a = b
    assert ends == [10.0, 20.0, 30.0, 40.0]
