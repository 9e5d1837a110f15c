"""The largest index of a declared grid at which a monotone test holds: one search for every grid.

The searches of the analyses end on fixed grids (speed factors 100^(i/2¹⁰) of
:func:`omnicert.analyses.records.speed_factor`, rates α_ub·j/2¹⁰, e23 bounds b_ref·2^(i/4), the
closed forms' 2¹⁶ steps of [1, 100]), so that a result depends on the problem, never on the
bracket a search started from (docs/verdicts.md#one-answer-per-input).  Each asks the same
question of a test that holds up to some index and fails above it: where is its edge?

- :func:`largest_true` bisects [lo, hi], optionally trying hi first or steering the bisection
  by a cheaper test that implies the expensive one;
- :func:`step_down` walks down from an index (a float estimate of the edge) to the first index
  where the test holds, for when the estimate is a step or two too high.

Both visit a fixed sequence of indices for a given test, so the same problem always evaluates
the same grid points.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["largest_true", "step_down"]


def largest_true(
    holds: Callable[[int], bool],
    lo: int,
    hi: int,
    *,
    try_hi: bool = False,
    cheap: Callable[[int], bool] | None = None,
) -> int:
    """The largest index i in [lo, hi] with ``holds(i)``, for a monotone ``holds``.

    Parameters
    ----------
    holds
        The test, monotone on [lo, hi]: true up to some index, false above it.
    lo
        An index where ``holds`` is true.  Taken as true, never evaluated: the caller has
        tested it, or it is the grid's trivial end.
    hi
        The top of the grid.  Taken as false, never evaluated (the cap: an index known to
        fail, or one past the grid), unless ``try_hi`` or ``cheap`` is given.
    try_hi
        Evaluate ``holds(hi)`` first and return hi when it holds (one evaluation when the whole
        grid holds); else bisect as without it.
    cheap
        A cheap test that implies ``holds`` (``cheap(i)`` true ⇒ ``holds(i)`` true), to steer
        the bisection: hi is then always tried, by ``cheap(hi)`` first.  A bisection on
        ``cheap`` ends at some i₀ where ``holds`` is true; when ``holds(i₀ + 1)`` is false that
        is the answer, with one expensive false evaluation instead of about half of the steps
        of a bisection.  Otherwise (``cheap`` said false where ``holds`` is true) the edge is
        usually right there, as the cheap test fails near the edge first: ``holds(i₀ + 2)`` is
        tried next, and when it is false the answer is i₀ + 1, without the bisection of
        [i₀ + 1, hi] (about log₂(hi − i₀) expensive evaluations, all false).  When it holds,
        ``holds(hi)`` and then that bisection follow, one expensive evaluation more than
        without the probe.

    Returns
    -------
    int
        The i with ``holds(i)`` and not ``holds(i + 1)``: lo when no index above it holds, hi
        only when it is tried and holds.  Where ``holds(hi)`` is false the three ways end at
        the same index, so the answer is a function of the problem alone, never of the way.
    """
    if cheap is not None:
        return _cheap_first(cheap, holds, lo, hi)
    if try_hi and holds(hi):
        return hi
    return _bisect(holds, lo, hi)


def step_down(holds: Callable[[int], bool], start: int, lo: int) -> int:
    """The largest index i in [lo, ``start``] with ``holds(i)``, walking down from ``start``.

    For a start that is a float estimate of the edge, off by the rounding of a few steps: each
    index from ``start`` down is evaluated until one holds.  lo − 1 when none does (so with lo
    one above a grid's trivial end, that end, never evaluated).
    """
    i = start
    while i >= lo and not holds(i):
        i -= 1
    return i


def _bisect(pred: Callable[[int], bool], lo: int, hi: int) -> int:
    """Largest integer in [lo, hi) with pred true, given pred(lo) true and pred(hi) false."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _cheap_first(
    cheap: Callable[[int], bool], pred: Callable[[int], bool], lo: int, hi: int
) -> int:
    """Largest integer in [lo, hi] with ``pred`` true, given ``pred(lo)``; steered by ``cheap``.

    The ``cheap`` option of :func:`largest_true`.
    """
    if cheap(hi):
        return hi
    start = _bisect(cheap, lo, hi)
    if not pred(start + 1):
        return start
    if start + 1 == hi:
        return hi
    if not pred(start + 2):
        return start + 1
    if pred(hi):
        return hi
    return _bisect(pred, start + 1, hi)
