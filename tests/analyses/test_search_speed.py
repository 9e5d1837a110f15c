"""The speed work of issue 16 changes which points are tried, never which one a search ends on.

- :func:`omnicert.analyses.lmi._bisect_cheap_first` against the plain bisection it replaces, on
  every monotone predicate of a small grid and every cheap test that implies it (hypothesis),
  and the count of expensive evaluations when the cheap test is exact or wrong by one step;
- :func:`omnicert.analyses.simulation._next_piece`, the pieces a simulation is integrated in,
  on hand-made knot sequences: dense knots are stepped over, jumps and sparse knots are not;
- :func:`omnicert.pipeline.versions._dist_version` against ``importlib.metadata.version``.
"""

from __future__ import annotations

import importlib.metadata

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnicert.analyses import lmi
from omnicert.analyses import simulation as sim
from omnicert.pipeline.versions import _dist_version


def _plain(pred, lo: int, hi: int) -> int:
    """The search before the change: hi when it holds, else a bisection of [lo, hi)."""
    return hi if pred(hi) else lmi._bisect(pred, lo, hi)


@given(
    hi=st.integers(min_value=1, max_value=40),
    data=st.data(),
)
def test_the_steered_bisection_ends_where_the_plain_one_does(hi: int, data) -> None:
    # A monotone predicate on [0, hi] with pred(0) true: true up to its boundary.
    boundary = data.draw(st.integers(min_value=0, max_value=hi))
    # A cheap test implying it: true on an arbitrary subset of [0, boundary].
    subset = data.draw(st.sets(st.integers(min_value=0, max_value=boundary)))
    expensive: list[int] = []

    def pred(i: int) -> bool:
        expensive.append(i)
        return i <= boundary

    def cheap(i: int) -> bool:
        return i in subset

    got = lmi._bisect_cheap_first(cheap, pred, 0, hi)
    assert got == boundary == _plain(lambda i: i <= boundary, 0, hi)
    # Never more expensive tests than the plain bisection, plus the two next to the cheap end.
    assert len(expensive) <= 3 + hi.bit_length()


@given(hi=st.integers(min_value=1, max_value=1024), boundary=st.data())
def test_a_cheap_test_wrong_by_one_step_costs_two_expensive_evaluations(hi: int, boundary) -> None:
    # The cheap test fails one step before the boundary (the hinted region solve fails at the
    # edge, another b works): pred at the two points after the cheap end decides, without the
    # bisection of the rest of the grid (whose evaluations would all be false).
    b = boundary.draw(st.integers(min_value=1, max_value=hi))
    calls: list[int] = []

    def pred(i: int) -> bool:
        calls.append(i)
        return i <= b

    assert lmi._bisect_cheap_first(lambda i: i <= b - 1, pred, 0, hi) == b
    assert calls == ([b] if b == hi else [b, b + 1])


@given(hi=st.integers(min_value=1, max_value=1024), boundary=st.data())
def test_an_exact_cheap_test_costs_one_expensive_evaluation(hi: int, boundary) -> None:
    b = boundary.draw(st.integers(min_value=0, max_value=hi))
    calls: list[int] = []

    def pred(i: int) -> bool:
        calls.append(i)
        return i <= b

    assert lmi._bisect_cheap_first(lambda i: i <= b, pred, 0, hi) == b
    assert calls == ([] if b == hi else [b + 1])


def test_dense_knots_are_stepped_over_and_jumps_are_not() -> None:
    breaks = np.array([0.05 * k for k in range(1, 40)])  # knots 0.05 s apart up to 1.95 s
    jumps = [False] * len(breaks)
    jumps[29] = True  # a jump of the reference at 1.5 s
    # No step size yet: the first piece ends at the first knot.
    assert sim._next_piece(0.0, 3.0, breaks, jumps, 0, None) == (0.0, 0.05, 1)
    # A natural step of 0.09 s: the first knot at least 8 steps (0.72 s) on is 0.8 s.
    a, b, nxt = sim._next_piece(0.05, 3.0, breaks, jumps, 1, 0.09)
    assert (a, nxt) == (0.05, 16) and b == breaks[15]
    # A jump inside the reach ends the piece there.
    a, b, nxt = sim._next_piece(1.0, 3.0, breaks, jumps, 20, 0.1)
    assert b == breaks[29] and nxt == 30
    # Past the last knot the piece runs to the end of the horizon.
    assert sim._next_piece(1.96, 3.0, breaks, jumps, 39, 0.1) == (1.96, 3.0, 39)


def test_sparse_knots_are_each_restarted_at() -> None:
    breaks = np.array([10.0, 20.0, 30.0])
    jumps = [False, False, False]
    ends = []
    a, nxt = 0.0, 0
    while a < 40.0:
        _, b, nxt = sim._next_piece(a, 40.0, breaks, jumps, nxt, 0.5)
        ends.append(b)
        a = b
    assert ends == [10.0, 20.0, 30.0, 40.0]


@pytest.mark.parametrize("name", ["numpy", "scipy", "clarabel", "python-flint", "pydantic"])
def test_the_header_version_is_importlib_metadatas(name: str) -> None:
    assert _dist_version(name) == importlib.metadata.version(name)


def test_a_missing_distribution_is_not_found() -> None:
    with pytest.raises(importlib.metadata.PackageNotFoundError):
        _dist_version("no-such-distribution-omnicert")
