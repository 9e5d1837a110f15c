"""Regions Ω = {eᵀPe ≤ c} of common-P certificates: holding the initial error, or the local P's.

Ω lies in |e23| ≤ b by c·(P⁻¹)₆₆ ≤ b² (docs/methods/common-lmi.md#nonlinear-term).  With an
initial state the search moves b on its grid b_ref·2^(i/4) until the region at a rate holds the
initial errors (:func:`_region_exists`), and the rate on a coarser grid
(:func:`_rate_with_region`); without one, the local certificate's own P proves the largest
grid b it can (:func:`_region_of_local`) (docs/methods/common-lmi.md#rate-and-region).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from fractions import Fraction

import numpy as np

from omnicert.analyses.grid import largest_true
from omnicert.analyses.lmi.search import (
    _BACKOFF,
    _INSIDE_SLACK,
    RATE_GRID,
    _errors,
    _Found,
    _Search,
)
from omnicert.analyses.margins import RATE_FLOOR
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import inverse_diagonal_entry
from omnicert.proofs.common import CommonCertificate, verify_common

__all__ = ["REGION_RATE_GRID"]


#: The coarser grid of the rate on a region that holds the initial error (see _rate_with_region).
REGION_RATE_GRID = 1 << 7
#: Region radii b are searched on b_ref·2^(i/4).
_B_STEPS_PER_OCTAVE = 4


def _b_grid(b_ref: float, i: int) -> Fraction:
    return Fraction(b_ref * 2.0 ** (i / _B_STEPS_PER_OCTAVE)).limit_denominator(1 << 30)


def _b_search_grid(errors: Sequence[np.ndarray]) -> tuple[float, int, int]:
    """(b_ref, lo, hi) of :func:`_region_exists`'s grid b_ref·2^(i/4), i in [lo, hi]."""
    need = max(abs(e[5]) for e in errors)
    # The grid's scale: |e0,23| (b must exceed it), or a twentieth of ‖e0‖ when the initial
    # yaw-rate error is small (the region must still hold the other components, and tiny b
    # make the problem badly scaled).
    scale = max(float(np.linalg.norm(e)) for e in errors)
    b_ref = max(need, 0.05 * scale, 1e-3)
    lo = 1 if need >= b_ref else -8  # b_grid(1) > need
    hi = 7 * _B_STEPS_PER_OCTAVE  # b up to 128·b_ref
    return b_ref, lo, hi


def _accepted(search: _Search, out: _sdp.SolveOutcome, alpha: float, b: Fraction) -> _Found | None:
    """A region solve's solution when it holds the initial errors (e0ᵀPe0 ≤ 1 − slack)."""
    if out.ok and out.value is not None and out.value <= 1.0 - _INSIDE_SLACK:
        return search.found(out, alpha, b, 1.0)
    return None


def _first_region(search: _Search, factors: tuple[Fraction, ...], alpha: float) -> _Found | None:
    """The first solve of :func:`_region_exists` without a hint, at the smallest grid b.

    When it holds the initial errors it is what :func:`_region_exists` returns; else None
    (which says nothing about the other b).
    """
    b_ref, lo, _ = _b_search_grid(_errors(search.spec, factors))
    b = _b_grid(b_ref, lo)
    return _accepted(search, search.region(factors, b, alpha), alpha, b)


def _hinted_region(
    search: _Search, factors: tuple[Fraction, ...], alpha: float, hint: Fraction
) -> _Found | None:
    """The region at the hinted b when it holds the initial errors (:func:`_region_exists`)."""
    errors = _errors(search.spec, factors)
    # Scale the hint with the initial yaw-rate error, which grows with the speed factor.
    base = _errors(search.spec, (Fraction(1),))
    ratio = max(abs(e[5]) for e in errors) / max(abs(base[0][5]), 1e-12) if base else 1.0
    b = Fraction(float(hint) * max(1.0, ratio)).limit_denominator(1 << 30)
    return _accepted(search, search.region(factors, b, alpha), alpha, b)


def _region_exists(
    search: _Search, factors: tuple[Fraction, ...], alpha: float, hint: Fraction | None = None
) -> _Found | None:
    """Find b on its grid whose region certificate at α holds the initial errors, if any.

    ``hint`` (a b that worked nearby, e.g. at the declared speed) is tried first: one solve
    when it works.

    The smallest grid b that solves is tried first (one solve when it holds the initial
    errors).  Feasibility of the region problem is monotone in b (a wider yaw-rate interval
    makes every piece's condition harder), so the largest feasible grid b is found by
    bisection; the value max e0ᵀPe0 (≤ 1 means e0 ∈ Ω) is then minimised over the feasible b by
    a ternary search on the grid, stopping at the first b whose value is ≤ 1 − slack.
    """
    errors = _errors(search.spec, factors)
    if hint is not None and (found := _hinted_region(search, factors, alpha, hint)) is not None:
        return found
    b_ref, lo, hi = _b_search_grid(errors)

    def solve(i: int) -> _sdp.SolveOutcome:
        return search.region(factors, _b_grid(b_ref, i), alpha)

    def accept(i: int) -> _Found | None:
        return _accepted(search, solve(i), alpha, _b_grid(b_ref, i))

    # The smallest b may fail numerically (tiny b scale the problem badly): then step up an
    # octave at a time.  "infeasible" at the smallest b is final, as feasibility only gets
    # harder with b.
    while not solve(lo).ok:
        if solve(lo).status == "infeasible" or lo + _B_STEPS_PER_OCTAVE >= hi:
            return None
        lo += _B_STEPS_PER_OCTAVE
    # The smallest feasible b is tried first: when it holds the initial errors it is the answer
    # (the order below is lo, then the largest feasible b), and the bisection for that one is
    # not needed.
    if (f := accept(lo)) is not None:
        return f
    top = largest_true(lambda i: solve(i).ok, lo, hi, try_hi=True)
    if (f := accept(top)) is not None:
        return f

    def value(i: int) -> float:
        out = solve(i)
        return out.value if out.ok and out.value is not None else math.inf

    a, b = lo, top
    while b - a > 2:
        m1 = a + (b - a) // 3
        m2 = b - (b - a) // 3
        for m in (m1, m2):
            if (f := accept(m)) is not None:
                return f
        if value(m1) <= value(m2):
            b = m2
        else:
            a = m1
    for i in range(a, b + 1):
        if (f := accept(i)) is not None:
            return f
    return None


def _rate_with_region(
    search: _Search, factors: tuple[Fraction, ...], ub: float, local_j: int
) -> Iterator[_Found]:
    """With an initial state: the largest grid α (≤ the local one) whose region holds it.

    The grid is α_ub·j/2⁷ (each probe costs a search over b, so the region's rate is resolved
    to 0.8 % of α_ub rather than the local rate's 0.1 %).  A few smaller α (better conditioned)
    follow, for when the exact proof of the first fails.
    """
    coarse = RATE_GRID // REGION_RATE_GRID

    def alpha_of(j: int) -> float:
        return max(ub * j / REGION_RATE_GRID, RATE_FLOOR)

    def ok(j: int) -> bool:
        return _region_exists(search, factors, alpha_of(j)) is not None

    def cheap(j: int) -> bool:  # the first solve of ok(j) (largest_true's cheap)
        return _first_region(search, factors, alpha_of(j)) is not None

    if not ok(0):
        return
    top = largest_true(ok, 0, local_j // coarse, cheap=cheap)
    for j in range(top, max(top - _BACKOFF, -1), -1):
        found = _region_exists(search, factors, alpha_of(j))
        if found is not None:
            yield found


def _region_of_local(search: _Search, local: CommonCertificate) -> CommonCertificate | None:
    """Without an initial state: the region the local certificate's own P proves.

    The local P satisfies every condition strictly at b = 0, so by continuity it does for small
    b > 0; the largest grid b for which the exact proof still passes (same P, same λ for the
    discs at s3 ± b) gives Ω = {eᵀPe ≤ b²/(P⁻¹)₆₆}, which lies exactly inside |e23| ≤ b, at the
    local rate itself.
    """
    spec = search.spec
    pinv66 = inverse_diagonal_entry(local.P, 5)
    b_ref = 1e-2
    lam = local.multipliers[0] if local.multipliers else None

    def attempt(i: int) -> CommonCertificate | None:
        b = _b_grid(b_ref, i)
        n_discs = len(search.S.pieces(local.factors, b)[1])
        mult = (lam,) * n_discs if lam is not None else ()
        level = b * b / pinv66
        check = verify_common(spec, local.P, mult, local.alpha, search.S, local.factors, b, level)
        if not check.ok:
            return None
        assert check.min_pivot is not None
        return CommonCertificate(
            local.P, mult, local.alpha, b, level, local.factors, search.S, check.min_pivot, None
        )

    lo, hi = -24 * _B_STEPS_PER_OCTAVE, 10 * _B_STEPS_PER_OCTAVE
    if attempt(lo) is None:
        return None
    top = largest_true(lambda i: attempt(i) is not None, lo, hi, try_hi=True)
    return attempt(top)
