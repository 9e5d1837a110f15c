"""LMI Lyapunov certificates V = eᵀPe common to every reference velocity, re-proved exactly.

The error dynamics of (29) are ė = A(x2*(t) + e23·ê3) e with A affine in its argument
(:mod:`omnicert.core.error_dynamics`).  Let S be a polytope with vertices {v_i} that provably holds
every x2*(t), and let |e23| ≤ b on the region.  Then at every time the argument lies in the
polytope S ⊕ [−b, b]ê3, whose vertices are s_ij = v_i ± b ê3, and since A is affine the matrix
A(x2*(t) + e23 ê3) is a convex combination Σλ_ij A(s_ij) of the vertex matrices.  The
decrease condition is affine in A, so

    A(s_ij)ᵀP + P A(s_ij) + 2αP ⪯ −mI   for every vertex

implies Aᵀ P + P A + 2αP ⪯ −mI along every trajectory that stays in |e23| ≤ b: the vertices
suffice.  On Ω = {eᵀPe ≤ c} with c·(P⁻¹)₆₆ ≤ b² (so |e23| ≤ b on Ω) V decreases, hence Ω is
invariant and ‖e(t)‖ ≤ √(λmax/λmin)·e^(−αt)‖e(0)‖: α is the certified rate of the error norm.

S is the H-polytope {v : n_jᵀv ≤ c_j} for a fixed set of integer directions n_j, with c_j a
rigorous upper bound of sup_t n_jᵀx2*(t) (:meth:`~omnicert.core.trajectory.Reference.support_upper`;
closed form for circles and lines, ball-arithmetic branch and bound otherwise); each halfspace
contains the whole velocity curve, so S does, and its vertices are enumerated exactly.  When
the planar velocity runs on a circle at a constant yaw rate (circles, constant-heading circles)
S is instead that disc at that yaw rate, handled exactly by the S-procedure LMI of
:mod:`omnicert.numeric.sdp` (the e23 interval then gives two discs).  Running the trajectory k
times faster multiplies x2* by k, and conv(S ∪ kS) holds k'x2* for every k' in [1, k]
(docs/methods/common-lmi.md#speed-margin); as every condition is affine in s, holding on the
of kS is holding on their convex hull.

Everything the solver returns is re-proved from the decimal inputs in exact rational arithmetic
(:func:`omnicert.proofs.common.verify_common`, re-exported here) before this analysis may say
"certified".
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.margins import (
    PLANT_NOT_COVERED,
    RATE_FLOOR,
    feedforward_cap,
    margin_at,
    margin_tag,
    margin_text,
    required_rate,
)
from omnicert.analyses.records import (
    SPEED_GRID,
    AnalysisResult,
    Status,
    finite_or_none,
    speed_factor,
)
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import (
    dyadic_floor,
    inverse_diagonal_entry,
    round_dyadic,
    round_symmetric,
)
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.requirements import ProvedClaim, min_region_held
from omnicert.proofs.torque_bound import (
    certified_torque_bound,
    feedforward_sup,
    feedforward_torque,
    torque_scaling,
)
from omnicert.proofs.velocity_set import Point, VelocitySet, velocity_set

__all__ = [
    "CommonCertificate",
    "VelocitySet",
    "analyse",
    "certify_at",
    "local_decay_rate",
    "velocity_set",
    "verify_common",
]

#: Bisections on α end on the grid α_j = α_ub·j/2¹⁰ (α_ub the slowest frozen piece's rate, an
#: upper bound of any common-P rate): the result depends on the problem, never on the bracket.
#: 2⁻¹⁰ of α_ub is 0.1 % of the rate, well inside what a user reads.
RATE_GRID = 1 << 10
#: The coarser grid of the rate on a region that holds the initial error (see _rate_with_region).
REGION_RATE_GRID = 1 << 7
#: Speed factors k ≥ 1 are searched on the log grid of :func:`base.speed_factor`, factors
#: below 1 on i/2¹⁰.
#: Region radii b are searched on b_ref·2^(i/4).
_B_STEPS_PER_OCTAVE = 4
#: P is rounded to this dyadic grid before the exact test (keeps the rationals short).
_ROUND_BITS = 48
#: Relative slack kept between e0ᵀPe0 and the level c, so that the exact test of "inside" has
#: room for the rounding of P.
_INSIDE_SLACK = 1e-6

#: How many grid steps a search backs off when an exact proof fails at its tightest point.
_BACKOFF = 6


# -------------------------------------------------------------------------------------------
# The velocity polytope S
# -------------------------------------------------------------------------------------------


def _coupling(spec: Spec) -> np.ndarray:
    """B = (a/d1)[ê5, −ê4] of the disc S-procedure (:mod:`omnicert.numeric.sdp`), floats."""
    g = float(spec.robot.a / spec.robot.d1)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    return B


# -------------------------------------------------------------------------------------------
# Search
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Found:
    """A float solution the search accepted, before its exact proof."""

    alpha: float
    b: Fraction
    P: np.ndarray
    multipliers: np.ndarray
    level: float | None


@dataclass(slots=True)
class _Search:
    """Bookkeeping of one LMI analysis: the solve cache, counts and times (not a result)."""

    spec: Spec
    S: VelocitySet
    solves: int = 0
    solver_seconds: float = 0.0
    wall_seconds: float = 0.0
    last_failure: str = ""
    cache: dict[tuple[Any, ...], _sdp.SolveOutcome] = field(default_factory=dict)
    #: :func:`_coupling` of the spec, made once per search (read-only: shared by the pieces).
    coupling: np.ndarray | None = None
    #: :meth:`pieces` by (factors, b).
    piece_cache: dict[tuple[Any, ...], _sdp.Pieces] = field(default_factory=dict)

    def pieces(self, factors: Sequence[Fraction], b: Fraction) -> _sdp.Pieces:
        """The float pieces of S at the factors and e23 interval b, once per search.

        A pure function of the search's spec and S; the arrays are read-only (shared by the
        solves and candidate tests that ask for the same factors and b).
        """
        key = (tuple(factors), b)
        cached = self.piece_cache.get(key)
        if cached is None:
            cached = self.piece_cache[key] = self._pieces(factors, b)
        return cached

    def _pieces(self, factors: Sequence[Fraction], b: Fraction) -> _sdp.Pieces:
        points, discs = self.S.pieces(factors, b)
        robot, gains = self.spec.robot, self.spec.gains

        def mats(ss: Sequence[Point]) -> np.ndarray:
            if not ss:
                return np.zeros((0, 6, 6))
            return error_matrix(robot, gains, np.array([[float(x) for x in p] for p in ss]))

        if self.coupling is None:
            self.coupling = _coupling(self.spec)
            self.coupling.flags.writeable = False
        out = _sdp.Pieces(
            points=mats(points),
            discs=mats([c for c, _ in discs]),
            radii2=np.array([float(r) ** 2 for _, r in discs]),
            coupling=self.coupling,
        )
        for array in (out.points, out.discs, out.radii2):
            array.flags.writeable = False
        return out

    def rate(self, factors: tuple[Fraction, ...], b: Fraction, alpha: float) -> _sdp.SolveOutcome:
        key = ("rate", factors, b, alpha)
        if key not in self.cache:
            self.cache[key] = self._count(_sdp.solve_rate(self.pieces(factors, b), alpha))
        return self.cache[key]

    def region(self, factors: tuple[Fraction, ...], b: Fraction, alpha: float) -> _sdp.SolveOutcome:
        key = ("region", factors, b, alpha)
        if key not in self.cache:
            errors = _errors(self.spec, factors)
            self.cache[key] = self._count(
                _sdp.solve_region(
                    self.pieces(factors, b), alpha, float(b), errors, self._torque(factors)
                )
            )
        return self.cache[key]

    def feedforward_bounds(self) -> tuple[Fraction, Fraction]:
        """:func:`feedforward_sup` of the spec (a branch and bound, which keeps its last result)."""
        return feedforward_sup(self.spec)

    def _torque(self, factors: Sequence[Fraction]) -> tuple[np.ndarray, float] | None:
        """The region problem's torque budget when a limit is declared (torque_bound).

        On Ω = {eᵀPe ≤ 1} the feedback torque is at most √2·τ when S M P⁻¹ Mᵀ S ⪯ τ²I, so
        τ = (limit − feed-forward at the fastest factor)/√2, with 0.1 % kept for the proof.
        """
        limits = self.spec.limits
        if limits is None:
            return None
        room = float(limits.wheel_torque) - feedforward_torque(
            self.spec, max(factors), self.feedforward_bounds()
        )
        # Ω = {eᵀPe ≤ 1}: the feedback torque is at most τ (torque_scaling), 0.1 % kept for the
        # rounding of P.
        tau = max(room, 0.0) * 0.999
        return torque_scaling(self.spec), tau * tau

    def count(self, out: _sdp.SolveOutcome) -> _sdp.SolveOutcome:
        """Count one solve of this search (its time and its failure, if any)."""
        return self._count(out)

    def _count(self, out: _sdp.SolveOutcome) -> _sdp.SolveOutcome:
        self.solves += 1
        self.solver_seconds += out.solve_seconds
        self.wall_seconds += out.wall_seconds
        if not out.ok:
            self.last_failure = out.message
        return out

    def found(
        self, out: _sdp.SolveOutcome, alpha: float, b: Fraction, level: float | None
    ) -> _Found:
        assert out.P is not None and out.multipliers is not None
        return _Found(alpha, b, out.P, out.multipliers, level)


def _bisect(pred: Callable[[int], bool], lo: int, hi: int) -> int:
    """Largest integer in [lo, hi) with pred true, given pred(lo) true and pred(hi) false."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _bisect_cheap_first(
    cheap: Callable[[int], bool], pred: Callable[[int], bool], lo: int, hi: int
) -> int:
    """Largest integer in [lo, hi] with ``pred`` true, given ``pred(lo)``; steered by ``cheap``.

    ``cheap(i)`` true must imply ``pred(i)`` true (here: the first solve of ``pred``, at the
    hinted or smallest b, accepted).  A bisection on ``cheap`` ends at some i₀ with ``pred(i₀)``
    true; when ``pred(i₀ + 1)`` is false that is the answer, with one expensive false ``pred``
    instead of about half of the steps of a bisection.  Otherwise (``cheap`` said false where
    ``pred`` holds) ``pred`` is bisected on [i₀ + 1, hi] as :func:`_bisect` would.  When
    ``pred`` is monotone on [lo, hi] the result is what ``hi if pred(hi) else _bisect(pred,
    lo, hi)`` returns (the one i with ``pred(i)`` and not ``pred(i + 1)``); the grid is the
    same, so the answer is a function of the problem alone.

    When ``cheap`` was wrong at i₀ + 1 the boundary is usually right there (the cheap test
    fails near the edge of feasibility first): ``pred(i₀ + 2)`` is tried next, and when it is
    false the answer is i₀ + 1 without the bisection of [i₀ + 1, hi] (about log₂(hi − i₀)
    expensive evaluations that are all false); under a monotone ``pred`` that is the answer
    above.  When it holds, the search goes on exactly as above (``pred(hi)``, then the
    bisection of [i₀ + 1, hi]), one expensive evaluation more than without the probe.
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


def _rate_upper_bound(search: _Search, factors: tuple[Fraction, ...]) -> float:
    """Min over the pieces' centre matrices of −max Re λ(A) [1/s].

    No common P certifies a faster rate: a point of S is a frozen system that V must certify at
    rate α.
    """
    p = search.pieces(factors, Fraction(0))
    mats = np.concatenate([p.points, p.discs])
    return float(min(-np.max(np.linalg.eigvals(A).real) for A in mats))


def _b_grid(b_ref: float, i: int) -> Fraction:
    return Fraction(b_ref * 2.0 ** (i / _B_STEPS_PER_OCTAVE)).limit_denominator(1 << 30)


def _errors(spec: Spec, factors: Sequence[Fraction]) -> list[np.ndarray]:
    out = []
    for k in factors:
        e = spec.initial_error(float(k))
        if e is not None:
            out.append(e)
    return out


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
    top = hi if solve(hi).ok else _bisect(lambda i: solve(i).ok, lo, hi)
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


def _local_rate(
    search: _Search, factors: tuple[Fraction, ...]
) -> tuple[float, int, CommonCertificate] | str:
    """Largest α on its grid with a proved common P at b = 0: (α_ub, grid index, certificate).

    The tightest grid point's solution is the worst conditioned; when its exact proof fails the
    search backs off a few grid steps (each one costs 2⁻¹⁰ of α_ub, see RATE_GRID).  Returns
    the reason when there is none.
    """
    ub = _rate_upper_bound(search, factors)
    if ub <= RATE_FLOOR:
        return f"a frozen system of S decays at only {ub:.4g} 1/s"

    def alpha_of(j: int) -> float:
        return max(ub * j / RATE_GRID, RATE_FLOOR)

    def ok(j: int) -> bool:
        return search.rate(factors, Fraction(0), alpha_of(j)).ok

    if not ok(0):
        return search.last_failure or "no common P exists at any positive rate"
    top = _bisect(ok, 0, RATE_GRID)
    failure = ""
    for j in range(top, max(top - _BACKOFF, -1), -1):
        out = search.rate(factors, Fraction(0), alpha_of(j))
        if not out.ok:
            continue
        cert = _prove(search, factors, search.found(out, alpha_of(j), Fraction(0), None))
        if isinstance(cert, CommonCertificate):
            return ub, j, cert
        failure = cert
    return f"exact re-verification failed: {failure}"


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

    def cheap(j: int) -> bool:  # the first solve of ok(j) (_bisect_cheap_first)
        return _first_region(search, factors, alpha_of(j)) is not None

    if not ok(0):
        return
    top = _bisect_cheap_first(cheap, ok, 0, local_j // coarse)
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
    top = hi if attempt(hi) is not None else _bisect(lambda i: attempt(i) is not None, lo, hi)
    return attempt(top)


def _prove(
    search: _Search, factors: tuple[Fraction, ...], found: _Found
) -> CommonCertificate | str:
    """Round a float solution and prove it exactly; the certificate, or the failing condition."""
    spec = search.spec
    P = round_symmetric(found.P, _ROUND_BITS)
    multipliers = tuple(round_dyadic(float(x), _ROUND_BITS) for x in found.multipliers)
    alpha = dyadic_floor(found.alpha)
    level: Fraction | None = None
    if found.level is not None:
        # The largest level whose Ω lies in |e23| ≤ b, computed exactly from the rounded P
        # (the solve made (P⁻¹)₆₆ ≤ b² tight, so rounding may move it either way); with an
        # initial state Ω = {eᵀPe ≤ 1} was solved for, and the slack on e0ᵀPe0 ≤ 1 absorbs it.
        level = found.b**2 / inverse_diagonal_entry(P, 5)
        if spec.initial_state is not None:
            level = min(level, Fraction(1))
    check = verify_common(spec, P, multipliers, alpha, search.S, factors, found.b, level)
    if not check.ok:
        return check.reason
    assert check.min_pivot is not None
    inside = None if spec.initial_state is None or level is None else True
    return CommonCertificate(
        P, multipliers, alpha, found.b, level, factors, search.S, check.min_pivot, inside
    )


# -------------------------------------------------------------------------------------------
# A structured candidate before the solve (the verdict plan's quick test)
# -------------------------------------------------------------------------------------------

#: The heading and yaw-rate errors (e13, e23) and the planar errors (e11, e12, e21, e22):
#: blocks of e (0-based indices); with diagonal gains the planar errors never drive the yaw
#: errors (paper eq. 29; :mod:`omnicert.core.error_dynamics`).
_YAW = (2, 5)
_PLANAR = (0, 1, 3, 4)
#: The candidates (ε, p, μ) of :func:`_lyapunov_candidate`, in the order they are tried:
#: heading weights ε, cross terms p of the planar energy function, planar scales μ.
_CANDIDATES = tuple(itertools.product((1e-2, 1e-3), (1e-2, 3e-2, 3e-3), (1e-3, 1e-4, 1e-2)))
#: What the float test of a candidate asks before its exact proof: every decrease matrix
#: below −10⁻⁹·λmax(P), every disc's whitened S-procedure value below 1 − 10⁻⁶.
_CANDIDATE_MARGIN = 1e-9
_CANDIDATE_DISC_MARGIN = 1e-6
#: The log₁₀ grid of the disc multiplier λ around its scale, and its refinement.
_LAMBDA_GRID = np.linspace(-6.0, 6.0, 49)
_LAMBDA_REFINE = np.linspace(-0.25, 0.25, 21)


def _lyap2(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The symmetric 2×2 P of AᵀP + PA = −Q (A Hurwitz): three linear equations in P's entries.

    With P = [[x, y], [y, z]] the entries (1,1), (1,2) and (2,2) of AᵀP + PA are
    2(a11x + a21y), a12x + (a11 + a22)y + a21z and 2(a12y + a22z).
    """
    (a11, a12), (a21, a22) = A
    M = np.array([[2 * a11, 2 * a21, 0.0], [a12, a11 + a22, a21], [0.0, 2 * a12, 2 * a22]])
    x, y, z = np.linalg.solve(M, -np.array([Q[0, 0], 0.5 * (Q[0, 1] + Q[1, 0]), Q[1, 1]]))
    return np.array([[x, y], [y, z]])


def _disc_multiplier(L: np.ndarray, PB: np.ndarray, r2: float) -> tuple[float, float]:
    """(λ, value) minimising the whitened S-procedure value of one disc piece.

    The disc condition T + λr²ê6ê6ᵀ + λ⁻¹PBBᵀP ≺ 0 (the Schur complement of the 8×8 LMI of
    :mod:`omnicert.numeric.sdp`) holds when, with LLᵀ ⪯ −T, u = L⁻¹ê6·r and H = L⁻¹PB,
    λuuᵀ + λ⁻¹HHᵀ ≺ I, i.e. λmax of the 3×3 Gram matrix [[λ|u|², uᵀH], [Hᵀu, λ⁻¹HᵀH]] (the
    value) is below 1.  It is convex in λ; λ is found on a log grid, then refined.
    """
    e6 = np.zeros(6)
    e6[5] = math.sqrt(r2)
    u = np.linalg.solve(L, e6)
    H = np.linalg.solve(L, PB)
    uu, uH, HH = float(u @ u), u @ H, H.T @ H
    best_log = 0.5 * math.log10(max(float(np.trace(HH)), 1e-300) / max(uu, 1e-300))
    best = math.inf
    for offsets in (_LAMBDA_GRID, _LAMBDA_REFINE):
        logs = best_log + offsets
        lam = 10.0**logs
        G = np.empty((logs.size, 3, 3))
        G[:, 0, 0] = lam * uu
        G[:, 0, 1:] = uH
        G[:, 1:, 0] = uH
        G[:, 1:, 1:] = HH[None] / lam[:, None, None]
        values = np.linalg.eigvalsh(G)[:, -1]
        k = int(np.argmin(values))
        best_log, best = float(logs[k]), float(values[k])
    return 10.0**best_log, best


def _lyapunov_candidate(
    search: _Search, factors: tuple[Fraction, ...], b: Fraction, alpha: float
) -> _Found | None:
    """A region certificate at rate α and interval b from a structured P, without a solve.

    None when no candidate passes the float test (the caller then solves).

    P is block diagonal in the yaw errors (e13, e23) and the planar errors (paper eq. 29;
    :mod:`omnicert.core.error_dynamics`; with diagonal gains the planar errors do not drive the yaw
    errors, and the yaw errors drive the planar ones only through s and e23):

    - the yaw block solves the 2×2 Lyapunov equation (A_y + αI)ᵀP_y + P_y(A_y + αI) = −Q,
      Q = diag(ε, 1), A_y the yaw block of A at the centre of S: weighting e23 keeps the
      region thin in e23 (the region must hold e0 within |e23| ≤ b);
    - the planar block is μ·(P_y)₂₂·[[K̃ + pC̃, pI], [pI, I]] with K̃ = D⁻¹(I + K1) and
      C̃ = D⁻¹(R + K2) on (x, y): the energy function of the planar errors plus a small cross
      term p; the yaw-rate term of A is skew in the planar velocities, so the energy
      function's derivative does not depend on s3 and holds over the whole interval s3 ± b;
      μ small makes the coupling of e23 into the planar accelerations a small perturbation of
      the yaw block's decrease.

    The candidates (:data:`_CANDIDATES`) are tried in a fixed order; the first that holds every
    initial error inside Ω ⊂ {|e23| ≤ b} and passes the float test of every piece (decrease
    matrices; the discs' S-procedure with λ from :func:`_disc_multiplier`) is returned, scaled
    to max e0ᵀPe0 = 1 − 2·slack.  It is only a candidate: :func:`_prove` proves it exactly like
    a solver's solution.  Everything here depends on the spec alone
    (docs/methods/common-lmi.md#at-the-requirement).
    """
    errors = _errors(search.spec, factors)
    if not errors:
        return None
    centre = search.pieces(factors, Fraction(0))
    A_c = np.concatenate([centre.points, centre.discs]).mean(axis=0)
    if np.any(A_c[np.ix_(_YAW, _PLANAR)]):
        return None  # gains that couple the planar errors into the yaw errors
    yaw, planar = np.ix_(_YAW, _YAW), np.ix_(_PLANAR, _PLANAR)
    A_y = A_c[yaw] + alpha * np.eye(2)
    if np.max(np.linalg.eigvals(A_y).real) >= 0:
        return None
    K = -A_c[3:5, 0:2]
    C = -A_c[3:5, 3:5]
    K, C = 0.5 * (K + K.T), 0.5 * (C + C.T)
    pieces = search.pieces(factors, b)
    limit = float(b) ** 2 * (1.0 - 4.0 * _INSIDE_SLACK)
    E = np.array(errors)
    E_y, E_z = E[:, list(_YAW)], E[:, list(_PLANAR)]
    eye2 = np.eye(2)
    yaw_blocks: dict[float, tuple[np.ndarray, np.ndarray, float] | None] = {}
    planar_blocks: dict[float, tuple[np.ndarray, np.ndarray] | None] = {}
    for eps, p, mu in _CANDIDATES:
        if eps not in yaw_blocks:
            P_y = _lyap2(A_y, np.diag([eps, 1.0]))
            det = P_y[0, 0] * P_y[1, 1] - P_y[0, 1] ** 2
            # (P⁻¹)₆₆ of the block diagonal P is the yaw block's own, P_y,11/det.
            ok_y = P_y[0, 0] > 0 and det > 0
            yaw_blocks[eps] = (
                (P_y, np.einsum("ni,ij,nj->n", E_y, P_y, E_y), P_y[0, 0] / det) if ok_y else None
            )
        if p not in planar_blocks:
            P_z = np.block([[K + p * C, p * eye2], [p * eye2, eye2]])
            ok_z = np.linalg.eigvalsh(P_z)[0] > 0
            planar_blocks[p] = (P_z, np.einsum("ni,ij,nj->n", E_z, P_z, E_z)) if ok_z else None
        yb, zb = yaw_blocks[eps], planar_blocks[p]
        if yb is None or zb is None:
            continue
        P_y, q_y, pinv66 = yb
        scale_z = mu * P_y[1, 1]
        value = float(np.max(q_y + scale_z * zb[1]))
        if value * pinv66 >= limit:
            continue
        P = np.zeros((6, 6))
        P[yaw] = P_y
        P[planar] = scale_z * zb[0]
        P *= (1.0 - 2.0 * _INSIDE_SLACK) / value
        lams = _candidate_test(pieces, P, alpha)
        if lams is not None:
            return _Found(alpha, b, P, lams, 1.0)
    return None


def _candidate_test(pieces: _sdp.Pieces, P: np.ndarray, alpha: float) -> np.ndarray | None:
    """The float test of a candidate P on every piece: the discs' multipliers, or None."""
    margin = _CANDIDATE_MARGIN * float(np.linalg.eigvalsh(P)[-1])
    if pieces.points.shape[0]:
        T = np.swapaxes(pieces.points, -1, -2) @ P + P @ pieces.points + 2.0 * alpha * P
        if np.max(np.linalg.eigvalsh(T)[:, -1]) >= -margin:
            return None
    lams = []
    shift = margin * np.eye(6)
    PB = P @ pieces.coupling
    for A, r2 in zip(pieces.discs, pieces.radii2, strict=True):
        T = A.T @ P + P @ A + 2.0 * alpha * P
        try:
            L = np.linalg.cholesky(-T - shift)  # −T ⪰ margin·I, and LLᵀ ⪯ −T
        except np.linalg.LinAlgError:
            return None
        lam, value = _disc_multiplier(L, PB, float(r2))
        if not value < 1.0 - _CANDIDATE_DISC_MARGIN:
            return None
        lams.append(lam)
    return np.array(lams)


def _speed_factor(i: int, below: bool) -> Fraction:
    """Grid point i of the speed-factor search (see SPEED_GRID), as a short rational."""
    if below:
        return Fraction(i, SPEED_GRID)
    return speed_factor(i)


def _claim_holds(
    search: _Search, factors: tuple[Fraction, ...], alpha: float, hint: Fraction | None = None
) -> _Found | None:
    """The declared claim at rate α over the factors.

    With a region holding the initial errors when an initial state is declared, else local.
    """
    if search.spec.initial_state is not None:
        return _region_exists(search, factors, alpha, hint)
    out = search.rate(factors, Fraction(0), alpha)
    return search.found(out, alpha, Fraction(0), None) if out.ok else None


def _speed_margin(
    search: _Search,
    holds_at_one: bool,
    alpha_req: float,
    meets: Callable[[CommonCertificate], CommonCertificate | None],
    hint: Fraction | None = None,
) -> tuple[Fraction, bool, CommonCertificate | None]:
    """Largest grid factor k whose claim (with requirements) is proved on [1, k] (or [0, k]).

    ``meets`` returns the proved certificate with what it needs to meet every requirement (its
    torque bound at k) or None when it misses one.  Above the factor where the feed-forward
    torque alone exceeds a declared limit no claim holds (:func:`margins.feedforward_cap`): the
    search ends there.
    """
    below = not holds_at_one
    proofs: dict[int, CommonCertificate | None] = {}

    def factors_of(i: int) -> tuple[Fraction, ...]:
        k = _speed_factor(i, below)
        return (Fraction(0), k) if below else (Fraction(1), k)

    def settle(f: tuple[Fraction, ...], found: _Found | None) -> CommonCertificate | None:
        cert = None if found is None else _prove(search, f, found)
        return meets(cert) if isinstance(cert, CommonCertificate) else None

    def proved(i: int) -> CommonCertificate | None:
        if i not in proofs:
            f = factors_of(i)
            proofs[i] = settle(f, _claim_holds(search, f, alpha_req, hint))
        return proofs[i]

    def ok(i: int) -> bool:
        return proved(i) is not None

    def cheap(i: int) -> bool:
        # The first solve of ``ok(i)``: the region at the hinted b (cached, so ``ok`` reuses
        # it); when it holds the initial errors and its proof passes, ``ok(i)`` is that result.
        if i in proofs:
            return proofs[i] is not None
        f = factors_of(i)
        if search.spec.initial_state is None or hint is None:
            return ok(i)
        found = _hinted_region(search, f, alpha_req, hint)
        if found is None:
            return False
        proofs[i] = settle(f, found)  # what ok(i) computes from the same solve
        return proofs[i] is not None

    if below:
        if not ok(1):
            return Fraction(0), False, None
        i = _bisect_cheap_first(cheap, ok, 1, SPEED_GRID - 1)
        return _speed_factor(i, True), False, proved(i)
    # pred(0), the declared speed, holds (holds_at_one); the cap SPEED_GRID is k = SPEED_CAP.
    top = max(0, feedforward_cap(search.spec))
    i = _bisect_cheap_first(cheap, ok, 0, top) if top > 0 else 0
    capped = i == SPEED_GRID
    return _speed_factor(i, False), capped, proved(i) if i > 0 else None


def _with_torque(
    spec: Spec, cert: CommonCertificate, ff: tuple[Fraction, Fraction] | None
) -> CommonCertificate:
    # The local certificate's region is a point: its torques are the feed-forward's.
    level = cert.level if cert.level is not None else Fraction(0)
    bound = certified_torque_bound(spec, cert.P, level, max(cert.factors), ff)
    return CommonCertificate(
        cert.P,
        cert.multipliers,
        cert.alpha,
        cert.e23_bound,
        cert.level,
        cert.factors,
        cert.velocities,
        cert.min_pivot,
        cert.initial_error_inside,
        bound,
    )


def _least_torque(
    search: _Search, cert: CommonCertificate, ff: tuple[Fraction, Fraction]
) -> CommonCertificate:
    """The region certificate of least torque bound at ``cert``'s rate, b and speed factors.

    ``cert`` holds the initial error and carries its torque bound.  One more solve (the
    ``torque`` problem of :mod:`omnicert.numeric.sdp`: minimise the S-procedure bound γ of the
    feedback torque over Ω at the proved rate and e23 interval, with Ω still holding e0), proved
    exactly like every certificate (docs/methods/common-lmi.md#torque-bound).  The optimum sits
    on the boundary of the decrease conditions; when its exact proof fails, the region problem
    is solved with the budget γ·(1 + δ) for δ in :data:`_TORQUE_BACKOFF` (its solutions are
    centred by minimising e0ᵀPe0) and the first one proved is taken.  The new certificate
    replaces ``cert`` only when its proved bound is smaller and it still meets every
    requirement; otherwise ``cert`` is returned.
    """
    spec = search.spec
    factors, b, alpha = cert.factors, cert.e23_bound, float(cert.alpha)
    pieces = search.pieces(factors, b)
    errors = _errors(spec, factors)
    out = search.count(_sdp.solve_torque(pieces, alpha, float(b), errors, torque_scaling(spec)))
    if not out.ok or out.value is None:
        return cert
    gamma = out.value

    def tries() -> Iterator[_sdp.SolveOutcome]:
        yield out
        for g in _TORQUE_BACKOFF:  # solved only when the earlier ones' proofs fail
            budget = (torque_scaling(spec), gamma * g)
            yield search.count(_sdp.solve_region(pieces, alpha, float(b), errors, budget))

    for attempt in tries():
        # The torque problem imposes e0ᵀPe0 ≤ 1 − 10⁻⁵ (its value is γ); a region solve's
        # value is max e0ᵀPe0.
        inside = attempt is out or (
            attempt.value is not None and attempt.value <= 1.0 - _INSIDE_SLACK
        )
        if not attempt.ok or not inside:
            continue
        proved = _prove(search, factors, search.found(attempt, alpha, b, 1.0))
        if isinstance(proved, str) or not proved.initial_error_inside:
            continue
        tight = _with_torque(spec, proved, ff)
        assert tight.torque_bound is not None and cert.torque_bound is not None
        if tight.torque_bound >= cert.torque_bound or _requirements_unmet(spec, tight):
            return cert
        return tight
    return cert


#: Relative torque budgets above the least one tried when the least one's proof fails.
_TORQUE_BACKOFF = (1.02, 1.1, 1.3)


def _e1_radius(cert: CommonCertificate) -> float | None:
    """Radius of the largest ball of e1 (e2 = 0) inside Ω: √(c / λmax(P11)) [SI]."""
    if cert.level is None:
        return None
    lam = float(np.linalg.eigvalsh(cert.P_float()[:3, :3])[-1])
    return finite_or_none(math.sqrt(float(cert.level) / lam))


def _requirements_unmet(spec: Spec, cert: CommonCertificate) -> str:
    """Why ``cert`` does not meet the spec's requirements, or "" when it does."""
    min_rate = spec.requirements.min_decay_rate
    if cert.alpha < min_rate:
        return (
            f"certified rate {float(cert.alpha):.6g} 1/s is below the required "
            f"{float(min_rate):g} 1/s"
        )
    limit = spec.limits.wheel_torque if spec.limits is not None else None
    if limit is not None and (cert.torque_bound is None or cert.torque_bound > limit):
        bound = "none" if cert.torque_bound is None else f"{float(cert.torque_bound):.4g} N m"
        return f"certified torque bound {bound} over Ω exceeds the limit {float(limit):g} N m"
    radius = spec.requirements.min_region
    if radius is not None and not min_region_held(spec, [cert.P], cert.level):
        return f"Ω does not hold the ball ‖e1‖ ≤ {float(radius):g} m of requirements.min_region"
    return ""


def proved_claim(spec: Spec, cert: CommonCertificate) -> ProvedClaim:
    """What a proved common certificate establishes, for :mod:`omnicert.proofs.requirements`."""
    return ProvedClaim(
        cert.alpha,
        cert.factors,
        cert.level,
        bool(cert.initial_error_inside),
        cert.torque_bound,
        min_region_held(spec, [cert.P], cert.level),
    )


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The common-P LMI analysis (docs/methods/common-lmi.md); solver failures become reasons.

    The status is decided by two searches, in this order under the verdict plan and the other
    way round under the full plan, so both plans reach the same status
    (docs/verdicts.md#one-answer-per-input):

    1. one solve at the required rate (:func:`certify_at`), proved exactly;
    2. the largest rate on its grid, with a region holding the initial error and the torque
       bound, proved exactly.

    The case is certified when either proves the requirements.  The full plan then reports
    the best proved numbers and the speed margin; the verdict plan stops at the first proof
    and reports only what it proved (``proved_rate``), never a maximised rate.
    """
    ctx = ctx or Context()
    quick: CommonCertificate | str | None = None
    if ctx.plan is Plan.VERDICT:
        if "lmi" in ctx.quick_failed:  # the pipeline tried it already (quick_test)
            quick = "the solve at the required rate did not prove it"
        else:
            quick, solves = _certify_at(spec)
            if isinstance(quick, CommonCertificate):
                return _verdict_result(spec, quick, solves)
    t0 = time.perf_counter()
    S = velocity_set(spec.trajectory)
    search = _Search(spec, S)
    one = (Fraction(1),)
    alpha_req = required_rate(spec)
    limit = spec.limits.wheel_torque if spec.limits is not None else None
    ff = search.feedforward_bounds() if limit is not None else None

    def torqued(cert: CommonCertificate) -> CommonCertificate:
        # The torque bound is a claim only with a declared limit; without one the full plan
        # still reports it, the verdict plan skips it (it cannot change the status).
        if limit is None and ctx.plan is Plan.VERDICT:
            return cert
        return _with_torque(spec, cert, ff)

    def meets(cert: CommonCertificate) -> CommonCertificate | None:
        # A margin's claim at [1, k] with every requirement (docs/verdicts.md#speed-margin):
        # its torque bound at k, and a region of its own P for requirements.min_region.
        if limit is not None:
            cert = _with_torque(spec, cert, ff)
        if spec.requirements.min_region is not None and cert.level is None:
            cert = _region_of_local(search, cert) or cert
            if limit is not None:
                cert = _with_torque(spec, cert, ff)
        return None if _requirements_unmet(spec, cert) else cert

    record: dict[str, Any] = {
        "method": "common",
        "local_decay_rate": None,
        "decay_rate": None,
        "speed_margin": None,
        "speed_margin_capped": False,
        "region_level": None,
        "e23_bound": None,
        "region_e1_radius": None,
        "initial_error_inside": None,
        "certified_peak_wheel_torque": None,
        "verified": "none",
        "min_pivot": None,
        "certificate": None,
        "velocity_set": S.describe(),
        "kappa": _sdp.KAPPA,
        "margin": _sdp.MARGIN,
    }
    reason = ""
    cert: CommonCertificate | None = None
    local = _local_rate(search, one)
    local_proof = None if isinstance(local, str) else local[2]
    if isinstance(local, str):
        reason = f"no common quadratic Lyapunov function proved at any positive rate: {local}"
    else:
        ub, local_j, local_cert = local
        record["local_decay_rate"] = float(local_cert.alpha)
        if spec.initial_state is not None:
            failure = "no region certificate holds the initial error (at any rate)"
            for region in _rate_with_region(search, one, ub, local_j):
                proved = _prove(search, one, region)
                if isinstance(proved, CommonCertificate):
                    cert = torqued(proved)
                    break
                failure = f"exact re-verification of the region failed: {proved}"
        else:
            failure = "the local certificate proves no region of positive size"
            own = _region_of_local(search, local_cert)
            cert = torqued(own) if own is not None else None
        if cert is None:
            reason = failure
    if cert is not None and limit is not None and cert.initial_error_inside:
        # The torque bound is then a claim: make it the least one at the proved rate.  Without
        # a limit the region stays the one the search shaped for the initial error (the larger
        # Ω, a stronger claim of attraction); its torque bound is only reported.
        cert = _least_torque(search, cert, search.feedforward_bounds())
    holds = False
    if cert is not None:
        record.update(_certificate_record(cert))
        unmet = _requirements_unmet(spec, cert)
        holds = not unmet
        reason = unmet or reason
    if not holds:
        # The verdict plan's first search (the docstring): the requirement itself.
        if quick is None:
            quick, solves = _certify_at(spec)
            search.solves += solves
        if isinstance(quick, CommonCertificate):
            cert, holds = quick, True
            record.update(_certificate_record(cert), proved_rate=float(cert.alpha))
    # What the certified rate (and the torque bound, the region) holds at: the declared speed.
    record["decay_rate_at"] = (
        margin_at(spec, proved_claim(spec, cert)) if holds and cert is not None else None
    )
    hint = cert.e23_bound if cert is not None and cert.e23_bound > 0 else None
    margin_cert: CommonCertificate | None = None
    if ctx.plan is Plan.FULL and spec.plant is not None:
        record.update(speed_margin_at=None, speed_margin_reason=PLANT_NOT_COVERED)
    elif ctx.plan is Plan.FULL:
        margin, capped, margin_cert = _speed_margin(search, holds, alpha_req, meets, hint)
        # What the margin holds at: its own proof, or the declared speed's (k = 1).
        at = margin_cert if margin_cert is not None else (cert if holds and margin else None)
        record.update(
            speed_margin=float(margin),
            speed_margin_capped=capped,
            speed_margin_at=margin_at(spec, proved_claim(spec, at) if at else None),
            speed_margin_reason=None,
        )
    record.update(
        solves=search.solves,
        solver_seconds=search.solver_seconds,
        cvxpy_seconds=search.wall_seconds,
        seconds=time.perf_counter() - t0,
    )
    speed = (
        f"speed margin ×{record['speed_margin']:.4g} " + margin_text(record.get("speed_margin_at"))
        if record["speed_margin"] is not None
        else "speed margin not searched"
        + (" (plant: box declared)" if spec.plant is not None else " (verdict plan)")
    )
    if holds and cert is not None:
        status = Status.CERTIFIED
        reason = f"common P proved exactly: {_claim_text(cert)}, {speed}"
        local = record["local_decay_rate"]
        summary = f"α = {float(cert.alpha):.4g} 1/s" + (
            f" (local {local:.4g})" if local is not None else ""
        )
        if record["speed_margin"] is not None:
            summary += "; " + margin_tag(record["speed_margin"], record.get("speed_margin_at"))
    else:
        status = Status.NOT_CERTIFIED
        summary = (
            margin_tag(record["speed_margin"], record.get("speed_margin_at"))
            if record["speed_margin"]
            else "none"
        )
        if record["local_decay_rate"] is not None:
            summary = f"local α = {record['local_decay_rate']:.4g} 1/s; " + summary
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=status,
        reason=reason,
        margin=summary,
        record=record,
        data={
            "certificate": cert,
            "speed_certificate": margin_cert,
            "local_certificate": local_proof,
        },
    )


def quick_test(spec: Spec, ctx: Context | None = None) -> AnalysisResult | None:
    """The verdict plan's cheap sufficient test: one solve at the requirement, proved exactly.

    The certified result of :func:`analyse` under the verdict plan when it proves the
    requirements, else None (the pipeline then tries the cheaper analyses before the full
    search, docs/verdicts.md#one-answer-per-input).
    """
    del ctx
    cert, solves = _certify_at(spec)
    return _verdict_result(spec, cert, solves) if isinstance(cert, CommonCertificate) else None


def _claim_text(cert: CommonCertificate) -> str:
    where = "holding the initial error" if cert.initial_error_inside else "local"
    return (
        f"rate {float(cert.alpha):.4g} 1/s on Ω = {{eᵀPe ≤ {float(cert.level or 0):.4g}}} "
        f"({where}, |e23| ≤ {float(cert.e23_bound):.3g})"
    )


def _certificate_record(cert: CommonCertificate) -> dict[str, Any]:
    """The record keys that describe one proved certificate."""
    return {
        "decay_rate": float(cert.alpha),
        "region_level": float(cert.level) if cert.level is not None else None,
        "e23_bound": float(cert.e23_bound),
        "region_e1_radius": _e1_radius(cert),
        "initial_error_inside": cert.initial_error_inside,
        "certified_peak_wheel_torque": [float(cert.torque_bound)] * 3
        if cert.torque_bound is not None
        else None,
        "verified": "exact",
        "min_pivot": float(cert.min_pivot),
        "lyapunov_matrix": cert.P_float().tolist(),
    }


def _verdict_result(spec: Spec, cert: CommonCertificate, solves: int = 1) -> AnalysisResult:
    """The verdict plan's result when the solve at the requirement proves it.

    ``solves`` is the number of solves made (0 when the structured candidate was proved).

    It reports what was proved (``proved_rate``: the required rate, or the rate floor) and the
    certificate's region and torque bound, never a maximised rate: ``decay_rate``,
    ``local_decay_rate`` and ``speed_margin`` are the full plan's numbers, null here.
    """
    record: dict[str, Any] = {key: None for key in _RECORD_KEYS}
    record.update(_certificate_record(cert))
    record.update(
        method="common",
        decay_rate=None,
        proved_rate=float(cert.alpha),
        speed_margin_capped=False,
        velocity_set=cert.velocities.describe(),
        kappa=_sdp.KAPPA,
        margin=_sdp.MARGIN,
        solves=solves,
    )
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=Status.CERTIFIED,
        reason=f"common P proved exactly at the required rate: {_claim_text(cert)}",
        margin=f"α ≥ {float(cert.alpha):.4g} 1/s (verdict plan)",
        record=record,
        data={"certificate": cert, "speed_certificate": None},
    )


_RECORD_KEYS = (
    "method",
    "local_decay_rate",
    "decay_rate",
    "speed_margin",
    "speed_margin_capped",
    "region_level",
    "e23_bound",
    "region_e1_radius",
    "initial_error_inside",
    "certified_peak_wheel_torque",
    "verified",
    "min_pivot",
    "certificate",
)


def local_decay_rate(spec: Spec, factor: Fraction = Fraction(1)) -> float | None:
    """The proved local common-P rate at one speed factor k [1/s], or None (for plots).

    The same search and exact proof as :func:`analyse`'s ``local_decay_rate``, for the declared
    trajectory run k times faster (only k·S is covered, not [1, k]).
    """
    scaled = spec.trajectory.scaled(Fraction(factor)) if factor != 1 else spec.trajectory
    search = _Search(spec, velocity_set(scaled))
    one = (Fraction(1),)
    local = _local_rate(search, one)
    return None if isinstance(local, str) else float(local[2].alpha)


#: The e23 interval of :func:`certify_at` with an initial state: b = 5/4·|e0,23| + 1/100 [rad/s].
#: The region must hold e0, so b > |e0,23|; a wider interval makes every vertex condition
#: harder.  On the paper's case the full search settles at b ≈ 1.19·|e0,23|.
VERDICT_B_FACTOR = Fraction(5, 4)
VERDICT_B_OFFSET = Fraction(1, 100)


def certify_at(
    spec: Spec, alpha: float | None = None, e23_bound: Fraction | None = None
) -> CommonCertificate | str:
    """One LMI solve at a fixed rate, proved exactly: the ``--metric verdict`` of sweeps.

    Solves the common-P problem once at α = ``alpha`` (default: the requirement, at least
    :data:`RATE_FLOOR`) and proves the result exactly, with the region holding the initial error
    when one is declared (e23 interval b = ``e23_bound``, default 5/4·|e0,23| + 1/100) and the
    torque bound checked against the limit when one is declared.  Returns the certificate or
    the reason there is none.  Its certificates are proved like :func:`analyse`'s, by the same
    exact conditions.  It may say "not certified" where the full search, which also moves b
    and α, succeeds; and it may certify a requirement that lies just above the last point of
    :func:`analyse`'s rate grid (within one step of 2⁻¹⁰ of α_ub), which solves at the grid's
    rates only.

    With an initial state a structured candidate P (:func:`_lyapunov_candidate`) is tried
    before the solve; when it is proved exactly and meets every requirement no solve is made.
    """
    return _certify_at(spec, alpha, e23_bound)[0]


def _certify_at(
    spec: Spec, alpha: float | None = None, e23_bound: Fraction | None = None
) -> tuple[CommonCertificate | str, int]:
    """:func:`certify_at`, with the number of solves it made (0 when the candidate proves it)."""
    # The proof claims α rounded down to a multiple of 2⁻⁴⁰ (exact.dyadic_floor): solving 2⁻³⁹
    # above the requirement keeps the proved rate at or above it.
    a = (
        max(float(spec.requirements.min_decay_rate), RATE_FLOOR) + 2.0**-39
        if alpha is None
        else alpha
    )
    search = _Search(spec, velocity_set(spec.trajectory))
    one = (Fraction(1),)

    def meets(cert: CommonCertificate) -> CommonCertificate | str:
        if spec.limits is not None:
            cert = _with_torque(spec, cert, search.feedforward_bounds())
        unmet = _requirements_unmet(spec, cert)
        return unmet if unmet else cert

    if spec.initial_state is None:
        out = search.rate(one, Fraction(0), a)
        if not out.ok:
            return out.message, search.solves
        found = search.found(out, a, Fraction(0), None)
        cert = _prove(search, one, found)
        if isinstance(cert, str):
            return cert, search.solves
        own = _region_of_local(search, cert)
        cert = own if own is not None else cert
    else:
        e0 = spec.initial_error()
        assert e0 is not None
        b = (
            e23_bound
            if e23_bound is not None
            else VERDICT_B_FACTOR * Fraction(abs(float(e0[5]))) + VERDICT_B_OFFSET
        )
        b = Fraction(b).limit_denominator(1 << 30)
        # A structured candidate first (no solve): when it is proved and meets every
        # requirement it is the answer; otherwise the solve decides, as without it.
        candidate = _lyapunov_candidate(search, one, b, a)
        if candidate is not None:
            proved = _prove(search, one, candidate)
            if isinstance(proved, CommonCertificate):
                done = meets(proved)
                if isinstance(done, CommonCertificate):
                    return done, 0
        out = search.region(one, b, a)
        if not out.ok or out.value is None:
            return out.message or "no region certificate at this rate", search.solves
        if out.value > 1.0 - _INSIDE_SLACK:
            return (
                "the region at this rate and e23 interval does not hold the initial error",
                search.solves,
            )
        proved = _prove(search, one, search.found(out, a, b, 1.0))
        if isinstance(proved, str):
            return proved, search.solves
        cert = proved
    return meets(cert), search.solves
