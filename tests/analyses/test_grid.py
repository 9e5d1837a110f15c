"""The one search on a declared grid (omnicert.analyses.grid), against the grids it serves.

- :func:`~omnicert.analyses.grid.largest_true` on every monotone test of a small grid: the
  plain bisection, with hi tried first, and steered by a cheap test that implies the expensive
  one (hypothesis), never evaluating lo, nor hi unless asked, and the count of expensive
  evaluations when the cheap test is exact or wrong by one step;
- :func:`~omnicert.analyses.grid.step_down` from an estimate;
- :func:`omnicert.analyses.margins.grid_cap`'s placement on the speed grid: the grid point
  below the estimate, so that the exact test is evaluated at the same points from there down.
"""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from omnicert.analyses import margins
from omnicert.analyses.grid import largest_true, step_down
from omnicert.analyses.records import SPEED_GRID, speed_factor


def _plain(pred, lo: int, hi: int) -> int:
    """hi when it holds, else the plain bisection of [lo, hi)."""
    return largest_true(pred, lo, hi, try_hi=True)


@given(lo=st.integers(min_value=-50, max_value=50), size=st.integers(0, 60), data=st.data())
def test_the_bisection_ends_at_the_edge_and_never_tests_its_ends(lo: int, size: int, data) -> None:
    hi = lo + size
    edge = data.draw(st.integers(min_value=lo, max_value=hi))
    seen: list[int] = []

    def holds(i: int) -> bool:
        seen.append(i)
        return i <= edge

    expected = min(edge, hi - 1) if hi > lo else lo  # hi is taken as false
    assert largest_true(holds, lo, hi) == expected
    assert lo not in seen and hi not in seen
    assert len(seen) <= max(size, 1).bit_length()
    seen.clear()
    assert largest_true(holds, lo, hi, try_hi=True) == edge
    assert seen[:1] == [hi] and lo not in seen[1:]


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

    got = largest_true(pred, 0, hi, cheap=cheap)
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

    assert largest_true(pred, 0, hi, cheap=lambda i: i <= b - 1) == b
    assert calls == ([b] if b == hi else [b, b + 1])


@given(hi=st.integers(min_value=1, max_value=1024), boundary=st.data())
def test_an_exact_cheap_test_costs_one_expensive_evaluation(hi: int, boundary) -> None:
    b = boundary.draw(st.integers(min_value=0, max_value=hi))
    calls: list[int] = []

    def pred(i: int) -> bool:
        calls.append(i)
        return i <= b

    assert largest_true(pred, 0, hi, cheap=lambda i: i <= b) == b
    assert calls == ([] if b == hi else [b + 1])


def test_step_down_walks_to_the_first_index_that_holds() -> None:
    seen: list[int] = []

    def holds(i: int) -> bool:
        seen.append(i)
        return i <= 3

    assert step_down(holds, 6, 0) == 3 and seen == [6, 5, 4, 3]
    assert step_down(lambda i: False, 2, 0) == -1  # none: one below lo
    assert step_down(lambda i: False, 2, 1) == 0  # lo one above the trivial end: that end
    assert step_down(lambda i: False, -1, 1) == -1  # a start below lo is returned untested


def test_the_speed_grid_placement_is_the_grid_point_below_the_estimate() -> None:
    # grid_cap starts the exact test at the largest grid point below the estimate (the cap
    # when the estimate reaches it, k = 1 when it is below 1) and steps down from there.
    points = [float(speed_factor(i)) for i in range(SPEED_GRID + 1)]
    estimates = [0.5, 1.0, 1.0001, 99.9, 100.0, 150.0, float("nan")]
    for i in (1, 2, 100, 511, 512, 1000, SPEED_GRID - 1):
        estimates += [points[i], points[i] * (1 + 1e-12), points[i] * (1 - 1e-12)]
    for estimate in estimates:
        if not estimate >= 1.0:
            start = 0
        elif estimate >= points[-1]:
            start = SPEED_GRID
        else:
            start = max((i for i in range(SPEED_GRID) if points[i] < estimate), default=0)
        seen: list[float] = []

        def fits(k, seen=seen) -> bool:
            seen.append(float(k))
            return False

        assert margins.grid_cap(fits, estimate) == -1
        assert seen == points[start::-1], estimate
