"""Periodic Lyapunov certificates V(t, e) = eᵀP(t)e, P periodic (issue 6), re-proved exactly.

A single quadratic V common to every reference velocity is nearly exact on circles and lines but
conservative where the yaw rate φ̇*(t) varies along the path.  Here P(t) is piecewise linear on
a grid 0 = θ_0 < … < θ_N = 1 of the period's phase (t_k = t0 + θ_k T), with P(θ_N) = P(θ_0).

**The interval condition.**  On interval k let θ ∈ [0, 1] be the local time, h its length,
P(θ) = P_k + θΔP (ΔP = P_{k+1} − P_k, so Ṗ = ΔP/h).  The reference velocity is written as a
chord plus a remainder, x2*(t) = ṽ_k + θΔṽ + r(t), with ṽ_k rational points near x2*(t_k) and
|r_i| ≤ δ_i: if ℓ interpolates x2* at the ends, g = x2* − ℓ vanishes at both ends and
ġ = ẋ2* − (mean of ẋ2*), so |g_i| ≤ θ(1−θ)h·W_i ≤ hW_i/4 with W_i the width of an enclosure of
ẋ2*_i on the interval; moving the ends to the rational ṽ adds their enclosure radii.  The e23
interval |e23| ≤ b of the region adds ±b to r3 (:mod:`omnicert.core.error_dynamics`: the nonlinear
system is A(x2* + e23 ê3)).  With A affine, A(θ, r) = A_k + θΔA + A_lin(r) and

    G(θ, r) = Ṗ + A(θ, r)ᵀP(θ) + P(θ)A(θ, r) + 2αP(θ)
            = (1−θ)[Q_0 + L_0(r)] + θ[Q_1 + L_1(r)] − θ(1−θ)F2,

where Q_j, L_j are G's parts at the ends and F2 = ΔAᵀΔP + ΔPΔA is the coefficient of θ² (the
only term that is not affine in θ).  If Y ⪰ 0 and Y + F2 ⪰ 0 then −θ(1−θ)F2 ⪯ θ(1−θ)Y ⪯ ¼Y, so

    Q_j + L_j(r) + ¼Y ⪯ −mI  for j ∈ {0, 1} and every vertex r of the remainder box

implies G(θ, r) ⪯ −mI on the whole interval and box (G is affine in r for fixed θ, and the
bound is a convex combination of the two ends).  Hence V̇ ≤ −2αV − m‖e‖² along every solution
that stays in |e23| ≤ b, for all t.  Ω(t) = {eᵀP(t)e ≤ c} lies in |e23| ≤ b for all t when
[[P(t), ê6], [ê6ᵀ, b²/c]] ⪰ 0, which is affine in θ and so holds between grid points when it
holds at them; the initial error is checked against P(t0), the phase at which the reference
starts.  1/h is irrational for trigonometric references (T = 2π/|w|): it enters as a rational
m_h with |1/h − m_h| ≤ ε_h, and the condition is proved with the extra −ε_h‖ΔP‖I.

**Cascade fast path.**  When K1, K2 and R do not couple the (x, y) rows to the φ row, the φ
error (e13, e23) obeys a linear time-invariant system of its own, and the (x, y) errors obey
ė_xy = A_xy(x23*(t) + e23)e_xy + c(t)e23, where A_xy depends on the yaw rate only.  The search
then solves the periodic LMI of the 4-dimensional (x, y) system (a yaw-rate interval, no planar
velocity at all), takes a constant Lyapunov matrix P_φ of the φ system, and assembles
P(t) = diag(P_xy(t), p·P_φ), Y = diag(Y_xy, q·I) with scalars p, q large enough that the cross
terms c(t) are dominated (Schur complements).  The assembled certificate is then proved with
the general conditions above; the fast path only makes the search cheap.

Exact verification (:func:`omnicert.proofs.periodic.verify_periodic`, re-exported here) rebuilds
every matrix from the decimal inputs and the rigorous chord data, and proves every condition by
exact LDLᵀ.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.margins import (
    PLANT_NOT_COVERED,
    feedforward_cap,
    initial_error_cap,
    margin_at,
    required_rate,
    torque_cap,
)
from omnicert.analyses.periodic.seeds import (
    FLOQUET_GRID_FACTOR,
    FloquetSeed,
    LyapunovSeed,
    a_lin_float,
    floquet_seed,
    lyapunov_seed,
)
from omnicert.analyses.records import SPEED_GRID, AnalysisResult, Status, speed_factor
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import (
    dyadic_floor,
    float_matrix,
    inverse_diagonal_entry,
    round_symmetric,
)
from omnicert.proofs.periodic import (
    ChordCache,
    ChordData,
    PeriodicCertificate,
    PeriodicVerification,
    chord_data,
    scale_chord,
    verify_periodic,
)
from omnicert.proofs.requirements import ProvedClaim, min_region_held
from omnicert.proofs.torque import periodic_torque_bound

__all__ = [
    "ChordCache",
    "ChordData",
    "FloquetSeed",
    "PeriodicCertificate",
    "PeriodicVerification",
    "analyse",
    "certificate_speed_margin",
    "chord_data",
    "floquet_seed",
    "lyapunov_seed",
    "region_of_local",
    "scale_chord",
    "search_goal",
    "search_local_rate",
    "search_seeded_rate",
    "search_seeded_region",
    "seeded_speed_margin",
    "verify_periodic",
]

Point = tuple[Fraction, Fraction, Fraction]

XY = (0, 1, 3, 4)
PHI = (2, 5)
#: Margin m of every LMI of the search, in the units of P (P ⪰ I): 10⁴× the solver's
#: tolerance so that rounded solutions stay strictly feasible; it costs < 1e-5 1/s of rate.
MARGIN = 1e-5
#: Rounding of solver floats to dyadic rationals before the exact proof.
_ROUND_BITS = 48
#: Default size budget of the adaptive search [intervals].
MAX_INTERVALS = 512
#: The adaptive search's goal, as a fraction of the Floquet rate: it stops at the first stage
#: that proves this much (docs/methods/periodic.md#budgets) ...
GOAL_FRACTION = 0.952
#: ... or, when the declared min_decay_rate is above that, this much above the requirement
#: (room for the rounding of the proved rate to a dyadic rational), up to
#: :data:`MAX_GOAL_FRACTION` of the Floquet rate (no certificate reaches the rate itself).
REQUIREMENT_ROOM = 1e-4
MAX_GOAL_FRACTION = 0.999
#: Work budgets of the adaptive search, in interval-solves (the sum over its SDP solves of the
#: grid's number of intervals, which the cost of a solve grows with).  Work, never seconds,
#: bounds the search, so its result is a function of the input alone
#: (docs/verdicts.md#one-answer-per-input).  The cascade path's 4-dimensional solves are cheap:
#: 4096 allows the stages 32, 64, 128, 256 and 512.  The 6-dimensional path costs about ten
#: times more per interval: 224 is its first stage (32 intervals, 7 bisection steps).
CASCADE_WORK_BUDGET = 4096
FULL_WORK_BUDGET = 224


# -------------------------------------------------------------------------------------------
# Float twins of the exact conditions (the proofs are in omnicert.proofs.periodic)
# -------------------------------------------------------------------------------------------


def _chord_matrices(spec: Spec, chord: ChordData) -> np.ndarray:
    """A(ṽ_k) at the chord points k = 0..N (ṽ_N = ṽ_0) in floats, shape (N + 1, 6, 6)."""
    pts = np.array([[float(x) for x in chord.point(k)] for k in range(chord.n + 1)])
    out: np.ndarray = error_matrix(spec.robot, spec.gains, pts)
    return out


# -------------------------------------------------------------------------------------------
# Search: the cascade fast path
# -------------------------------------------------------------------------------------------


def _embed(indices: Sequence[int]) -> np.ndarray:
    """E (len(indices)×6) with Eᵀ X E placing X at the given indices of a 6×6 matrix."""
    E = np.zeros((len(indices), 6))
    for a, i in enumerate(indices):
        E[a, i] = 1.0
    return E


@dataclass(frozen=True, slots=True)
class _ReducedSolution:
    alpha: float
    P: np.ndarray  # (N, 4, 4)
    Y: np.ndarray  # (N, 4, 4)
    solve_seconds: float


@dataclass(frozen=True, slots=True)
class _ReducedProblem:
    """The periodic LMI of the (x, y) subsystem on one grid, with its data, for every rate α.

    Its structure is compiled once per grid size (:func:`omnicert.numeric.sdp.reduced_periodic`);
    α is a parameter of it, so a bisection on one grid sets α and solves again.
    """

    problem: _sdp.PeriodicLmi

    def solve(self, alpha: float) -> tuple[_ReducedSolution | None, str, float]:
        """Solve at rate α [1/s]; (solution or None, solver status, solver seconds)."""
        out = self.problem.solve(alpha)
        if out.P is None or out.Y is None:
            return None, out.status, out.solve_seconds
        return (
            _ReducedSolution(alpha, out.P, out.Y, out.solve_seconds),
            out.status,
            out.solve_seconds,
        )


def _reduced_problem(
    spec: Spec,
    chord: ChordData,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
    trace_weight: float = 1.0,
) -> _ReducedProblem:
    """The periodic LMI of the (x, y) subsystem (cascade path), for Clarabel.

    ``speeds`` adds the decrease conditions at other speed factors s (chord data of the
    reference run s times faster), with the same P_k and Y scaled by s: see
    :func:`search_speed_margin` for why both ends of a speed interval cover it.  The objective
    is ``trace_weight``·(mean of tr P_k): a small weight leaves a feasibility problem that
    interior-point iterations settle quickly, where the conditions barely hold (the speed
    margin's at large factors), while P ⪰ I keeps the scale.  Per interval, speed, end and
    sign of the yaw remainder (±(δ3 + b)) one vertex matrix A_r.
    """
    n = chord.n
    ix = np.ix_(XY, XY)
    A3 = a_lin_float(spec)[1][2][ix]
    ends = [
        (factor, c, _chord_matrices(spec, c)[:, ix[0], ix[1]])
        for factor, c in ((1.0, chord), *speeds)
    ]
    A_pts = ends[0][2]
    Ar, inv_h, y_weight = [], [], []
    for factor, c, A_c in ends:
        for k in range(n):
            r3 = float(c.remainders[k][2]) + b
            for end in (0, 1):
                for sign in (-1.0, 1.0):
                    Ar.append(A_c[k + end] + sign * r3 * A3)
                    inv_h.append(float(c.inv_h[k]))
                    y_weight.append(0.25 * factor)
    dA = A_pts[1:] - A_pts[:-1]
    problem = _sdp.reduced_periodic(
        dA, np.array(Ar), np.array(inv_h), np.array(y_weight), trace_weight, MARGIN
    )
    return _ReducedProblem(problem)


def _solve_reduced(
    spec: Spec,
    chord: ChordData,
    alpha: float,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
    trace_weight: float = 1.0,
) -> tuple[_ReducedSolution | None, str, float]:
    """The periodic LMI of the (x, y) subsystem at one rate α (:func:`_reduced_problem`)."""
    return _reduced_problem(spec, chord, b, speeds, trace_weight).solve(alpha)


def _solve_full(
    spec: Spec, chord: ChordData, alpha: float, b: float
) -> tuple[tuple[np.ndarray, np.ndarray] | None, str, float]:
    """The periodic LMI of the whole 6-dimensional error system (general path).

    Per interval and end: the yaw remainder (and the e23 interval) at its two vertices, and the
    planar remainder as a disc of radius ρ = ‖(δ1, δ2)‖ through the S-procedure of
    :mod:`omnicert.numeric.sdp` (an 8×8 block with its own multiplier μ); plus Y ⪰ mI,
    Y + F2 ⪰ mI and P_k ⪰ I.  The disc holds the remainder box, so the box-vertex conditions
    that :func:`verify_periodic` proves follow from these.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    A3 = a_lin_float(spec)[1][2]
    g = float(spec.robot.a / spec.robot.d1)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    Ar, inv_h, rho_B = [], [], []
    for k in range(n):
        d = [float(x) for x in chord.remainders[k]]
        rho = float(np.hypot(d[0], d[1]))
        r3 = d[2] + b
        for end in (0, 1):
            for sign in (-1.0, 1.0):
                Ar.append(A_pts[k + end] + sign * r3 * A3)
                inv_h.append(float(chord.inv_h[k]))
                rho_B.append(rho * B)
    problem = _sdp.full_periodic(
        A_pts[1:] - A_pts[:-1], np.array(Ar), np.array(inv_h), np.array(rho_B), MARGIN
    )
    out = problem.solve(alpha)
    if out.P is None or out.Y is None:
        return None, out.status, out.solve_seconds
    return (out.P, out.Y), out.status, out.solve_seconds


def _phi_lyapunov(spec: Spec, alpha: float) -> np.ndarray | None:
    """A constant P_φ ≻ 0 with A_φᵀP_φ + P_φA_φ + 2αP_φ ≺ 0 (Lyapunov equation), or None."""
    from scipy.linalg import solve_continuous_lyapunov

    A = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
    shifted = A + alpha * np.eye(2)
    if np.max(np.linalg.eigvals(shifted).real) >= 0:
        return None
    P: np.ndarray = np.asarray(solve_continuous_lyapunov(shifted.T, -np.eye(2)), dtype=float)
    out: np.ndarray = 0.5 * (P + P.T)
    return out


def _assemble(
    spec: Spec,
    chord: ChordData,
    sol: _ReducedSolution,
    P_phi: np.ndarray,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
) -> tuple[list[np.ndarray], list[np.ndarray]] | None:
    """Full P_k = diag(P_xy, p·P_φ), Y_k = diag(Y_xy, q·I) with p, q from Schur complements.

    ``speeds`` adds speed factors s with their chord data (of the reference run s times
    faster): at speed s the same P_k certify with Y scaled by s (:func:`search_speed_margin`),
    and p must dominate the cross terms there too.  q needs no such care: at speed s both Y and
    F2 scale by s.
    """
    n = chord.n
    Exy, Ephi = _embed(XY), _embed(PHI)
    A0, basis = a_lin_float(spec)
    P_xy = [Exy.T @ sol.P[k] @ Exy for k in range(n)]
    Y_xy = [Exy.T @ sol.Y[k] @ Exy for k in range(n)]
    Pphi6 = Ephi.T @ P_phi @ Ephi
    Iphi6 = Ephi.T @ Ephi
    xy, ph = list(XY), list(PHI)
    A_pts = _chord_matrices(spec, chord)
    # q: Y + F2 ≻ 0 with the φ block qI dominating the cross terms of F2.
    q = 0.0
    for k in range(n):
        dP = P_xy[(k + 1) % n] - P_xy[k]
        dA = A_pts[k + 1] - A_pts[k]
        F2 = dA.T @ dP + dP @ dA
        Z = (Y_xy[k] + F2)[np.ix_(xy, xy)]
        S = F2[np.ix_(xy, ph)]
        try:
            need = np.linalg.eigvalsh(S.T @ np.linalg.solve(Z, S) - F2[np.ix_(ph, ph)])[-1]
        except np.linalg.LinAlgError:
            return None
        q = max(q, float(need))
    q = 4.0 * q + 1e-6
    Y_full = [Y_xy[k] + q * Iphi6 for k in range(n)]
    W = -(A0[np.ix_(ph, ph)].T @ P_phi + P_phi @ A0[np.ix_(ph, ph)] + 2 * sol.alpha * P_phi)
    if np.linalg.eigvalsh(W)[0] <= 0:
        return None
    W_isqrt = np.linalg.inv(np.linalg.cholesky(W))
    p = 0.0
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    for factor, c in ((1.0, chord), *speeds):
        A_c = A_pts if c is chord else _chord_matrices(spec, c)
        for k in range(n):
            dP = P_xy[(k + 1) % n] - P_xy[k]
            delta = [float(x) for x in c.remainders[k]]
            r3 = delta[2] + b
            inv_h = float(c.inv_h[k])
            # The 8 vertices of the remainder box at once, shape (8, 6, 6).
            Ls = np.tensordot(signs * np.array([delta[0], delta[1], r3]), basis, axes=1)
            for end, Pe in ((0, P_xy[k]), (1, P_xy[(k + 1) % n])):
                Ar = A_c[k + end] + Ls
                # M = M0 + p·M1 must be ≻ 0; M1 = embed(W), its xy block is zero.
                M0 = -(
                    inv_h * dP
                    + np.transpose(Ar, (0, 2, 1)) @ Pe
                    + Pe @ Ar
                    + 2 * sol.alpha * Pe
                    + 0.25 * factor * Y_full[k]
                )
                Mxy = M0[:, xy][:, :, xy]
                H = M0[:, xy][:, :, ph]
                if np.linalg.eigvalsh(Mxy)[:, 0].min() <= 0:
                    return None
                need_mat = np.transpose(H, (0, 2, 1)) @ np.linalg.solve(Mxy, H)
                need_mat = need_mat - M0[:, ph][:, :, ph]
                need = np.linalg.eigvalsh(W_isqrt @ need_mat @ W_isqrt.T)[:, -1].max()
                p = max(p, float(need))
    p = 4.0 * p + 1.0
    return [P_xy[k] + p * Pphi6 for k in range(n)], Y_full


def _prove_assembled(
    spec: Spec,
    chord: ChordData,
    P: list[np.ndarray],
    Y: list[np.ndarray],
    alpha: float,
    b: Fraction,
    level: Fraction | None,
) -> PeriodicCertificate | str:
    Pq = tuple(round_symmetric(M, _ROUND_BITS) for M in P)
    Yq = tuple(round_symmetric(M, _ROUND_BITS) for M in Y)
    aq = dyadic_floor(alpha)
    check = verify_periodic(spec, chord, Pq, Yq, aq, b, level)
    if not check.ok:
        return check.reason
    assert check.min_pivot is not None
    inside = None if level is None or spec.initial_state is None else True
    return PeriodicCertificate(chord, Pq, Yq, aq, b, level, check.min_pivot, inside)


@dataclass
class SearchLog:
    """What the adaptive search did: grid sizes, rates and times per stage (for reports)."""

    stages: list[dict[str, Any]]
    solves: int = 0
    work: int = 0
    solver_seconds: float = 0.0
    verify_seconds: float = 0.0
    #: The region Ω(t) proved with the local certificate (``with_region``): its proof implies
    #: the local one (:func:`_prove_local`).
    region: PeriodicCertificate | None = None
    #: The 6-D grid is the Floquet seed's (:func:`search_seeded_rate`).
    floquet: bool = False


def _prove_local(
    spec: Spec,
    chord: ChordData,
    P: list[np.ndarray],
    Y: list[np.ndarray],
    alpha: float,
    log: SearchLog,
    with_region: bool,
) -> PeriodicCertificate | str:
    """The local certificate of P_k, Y_k at rate α, proved exactly; or why not.

    With ``with_region`` the region of :func:`region_of_local` (the largest e23 bound b whose
    float conditions hold, c = b²/max_k (P_k⁻¹)₆₆) is proved instead, into ``log.region``, and
    the local claim follows from it without a proof of its own: the conditions differ only in
    the yaw remainder, ±δ3 locally against ±(δ3 + b), and each local vertex matrix is a convex
    combination of two region vertex matrices (affine in r), so it is positive definite when
    they are.  Its least LDLᵀ pivot is at least theirs too: each pivot is a Schur complement,
    concave on positive definite matrices.  When the region fails, the local claim is proved
    alone.
    """
    if with_region:
        Pq = tuple(round_symmetric(M, _ROUND_BITS) for M in P)
        Yq = tuple(round_symmetric(M, _ROUND_BITS) for M in Y)
        aq = dyadic_floor(alpha)
        b = _region_bound(spec, chord, Pq, Yq, aq)
        if b is not None:
            level = b * b / max(inverse_diagonal_entry(M, 5) for M in Pq)
            t0 = time.process_time()  # reported only (CPU seconds): no decision depends on it
            check = verify_periodic(spec, chord, Pq, Yq, aq, b, level)
            log.verify_seconds += time.process_time() - t0
            if check.ok:
                assert check.min_pivot is not None
                log.region = PeriodicCertificate(chord, Pq, Yq, aq, b, level, check.min_pivot, None)
                return PeriodicCertificate(
                    chord, Pq, Yq, aq, Fraction(0), None, check.min_pivot, None
                )
    t0 = time.process_time()
    cert = _prove_assembled(spec, chord, P, Y, alpha, Fraction(0), None)
    log.verify_seconds += time.process_time() - t0
    return cert


def _refine(phases: Sequence[Fraction], tight: Sequence[bool]) -> tuple[Fraction, ...]:
    out = [phases[0]]
    for k in range(len(phases) - 1):
        if tight[k]:
            out.append((phases[k] + phases[k + 1]) / 2)
        out.append(phases[k + 1])
    return tuple(out)


def _refined_mask(tight: Sequence[bool]) -> list[bool]:
    """The mask of :func:`_refine`'s output grid that refines the same intervals again."""
    out: list[bool] = []
    for t in tight:
        out.extend([t, t] if t else [False])
    return out


def _tightness(
    spec: Spec, chord: ChordData, sol: _ReducedSolution, target: float, b: float
) -> list[bool]:
    """Intervals whose reduced conditions, with this solution, fail at the rate ``target``."""
    n = chord.n
    ix = np.ix_(XY, XY)
    A_pts = _chord_matrices(spec, chord)[:, ix[0], ix[1]]
    A3 = a_lin_float(spec)[1][2][ix]
    out = []
    for k in range(n):
        k1 = (k + 1) % n
        dP = sol.P[k1] - sol.P[k]
        inv_h = float(chord.inv_h[k])
        r3 = float(chord.remainders[k][2]) + b
        worst = -math.inf
        for end, Pe in ((0, sol.P[k]), (1, sol.P[k1])):
            for sign in (-1.0, 1.0):
                Ar = A_pts[k + end] + sign * r3 * A3
                G = inv_h * dP + Ar.T @ Pe + Pe @ Ar + 2 * target * Pe + 0.25 * sol.Y[k]
                worst = max(worst, float(np.linalg.eigvalsh(G)[-1]))
        out.append(worst > -MARGIN)
    return out


#: Share of the gap between the proved rate and the upper bracket that one refinement of the
#: grid closes (measured on the Table 1 lemniscate: each doubling closes about 55 %).  A
#: stage whose predicted rate, lo + this·(upper − lo), is within 2 % of the goal tries the goal
#: first; the prediction orders the solves, it proves nothing.
GAP_CLOSED_PER_REFINEMENT = 0.55


@dataclass(frozen=True, slots=True)
class _Candidate:
    """The best float solution of one stage: its grid, solution and rate [1/s] (unproved)."""

    chord: ChordData
    solution: Any
    alpha: float


def _stage(
    spec: Spec,
    chord: ChordData,
    lo: float,
    hi: float,
    steps: int,
    log: SearchLog,
    budget: int,
    goal: float | None = None,
    goal_first: bool = False,
) -> tuple[_Candidate | None, str]:
    """Bisect α on one grid in floats; (the best feasible solution, the failure).

    Each solve costs ``chord.n`` units of work; no solve starts that would pass ``budget``.
    The bisection stops at the first feasible α ≥ ``goal`` (the search's target, when given),
    and with ``goal_first`` its first solve is at the goal.  Nothing is proved here: the
    search proves only the certificate it returns (:func:`_prove_candidate`).
    """
    cascade = spec.gains.phi_decoupled
    problem = _reduced_problem(spec, chord, 0.0) if cascade else None
    best: _Candidate | None = None
    failure = "no feasible rate"
    for step in range(steps):
        if log.work + chord.n > budget:
            failure = f"work budget of {budget} interval-solves spent"
            break
        if step == 0 and goal_first and goal is not None and lo < goal < hi:
            mid = goal
        else:
            mid = 0.5 * (lo + hi) if lo > 0 else 0.5 * hi
        sol: Any
        if problem is not None:
            sol, status, secs = problem.solve(mid)
        else:
            sol, status, secs = _solve_full(spec, chord, mid, 0.0)
            # An "AlmostSolved" answer must still satisfy the conditions it will be proved on.
            if sol is not None and not _float_conditions_hold(
                spec, chord, list(sol[0]), list(sol[1]), mid, 0.0
            ):
                sol, status = None, f"{status}, conditions violated"
        log.solves += 1
        log.work += chord.n
        log.solver_seconds += secs
        if sol is not None:
            lo, best = mid, _Candidate(chord, sol, mid)
            if goal is not None and mid >= goal:
                break
        else:
            hi = mid
            failure = f"solver status: {status}"
    return best, failure


def _prove_candidate(
    spec: Spec, cand: _Candidate, log: SearchLog, with_region: bool
) -> PeriodicCertificate | str:
    """The exact certificate of a stage's solution (cascade assembly first), or why not.

    ``with_region``: :func:`_prove_local`.
    """
    if spec.gains.phi_decoupled:
        P_phi = _phi_lyapunov(spec, cand.alpha)
        asm = _assemble(spec, cand.chord, cand.solution, P_phi, 0.0) if P_phi is not None else None
        if asm is None:
            return "the cascade assembly failed"
        P_full, Y_full = asm
    else:
        P_full, Y_full = list(cand.solution[0]), list(cand.solution[1])
    cert = _prove_local(spec, cand.chord, P_full, Y_full, cand.alpha, log, with_region)
    return cert if isinstance(cert, PeriodicCertificate) else f"exact verification failed: {cert}"


def search_local_rate(
    spec: Spec,
    upper: float | None = None,
    *,
    start_intervals: int = 32,
    max_intervals: int = MAX_INTERVALS,
    work_budget: int | None = None,
    target_fraction: float = GOAL_FRACTION,
    with_region: bool = False,
) -> tuple[PeriodicCertificate | None, SearchLog, str]:
    """Adaptive search for the largest local periodic rate, proved exactly.

    Starts from a uniform grid, bisects α (bracketed by ``upper``, e.g. the Floquet rate, when
    known), then refines the intervals whose conditions are tight at a higher rate, keeping the
    best rate as the next lower bracket (a certificate on a grid stays one on its refinement:
    every interval's data only shrinks).  Stops when the rate improves by less than 0.5 %,
    reaches ``target_fraction`` of ``upper``, or the size or work budget is spent (default
    :data:`CASCADE_WORK_BUDGET` or :data:`FULL_WORK_BUDGET`).  Uses the cascade path when the
    gains allow it (module docstring), else the full 6-dimensional LMI.

    The stages search in floats; only the best stage's solution is proved exactly, and the
    next best when that proof fails (one exact proof per certificate, not per stage).  With
    ``with_region`` that proof is the one of its region (no initial state: ``log.region``),
    which implies the local claim (:func:`_prove_local`).
    """
    log = SearchLog([])
    ref = spec.trajectory
    cascade = spec.gains.phi_decoupled
    if work_budget is None:
        work_budget = CASCADE_WORK_BUDGET if cascade else FULL_WORK_BUDGET
    hi = upper if upper is not None and upper > 0 else 10.0
    if cascade:
        phi = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
        hi = min(hi, -0.999 * float(np.max(np.linalg.eigvals(phi).real)))
    if not cascade and upper is not None and upper > 0:
        seeded, seed_log, _ = search_seeded_rate(spec, upper, with_region=with_region)
        if seeded is not None:
            return seeded, seed_log, ""
        # The SDP of the 6-D LMI, with its own budget, when the seeded grid proves nothing.
        log.stages.extend(seed_log.stages)
        log.solves += seed_log.solves
        work_budget += seed_log.work
        log.work = seed_log.work
    goal = target_fraction * upper if upper is not None and upper > 0 else None
    phases = tuple(Fraction(k, start_intervals) for k in range(start_intervals + 1))
    found: list[_Candidate] = []
    lo = 0.0
    jumped = 1  # refinements since the last stage
    failure = "no feasible rate"
    cache = ChordCache.empty()
    while True:
        chord = chord_data(ref, phases, cache)
        # A refined grid closes a part of the gap to the upper bracket, not all of it: its
        # bisection searches the lower three quarters of [best rate, upper] (15/16 after two
        # refinements).
        first = not found
        top = hi if first else lo + (1 - 0.25**jumped) * (hi - lo)
        predicted = lo + GAP_CLOSED_PER_REFINEMENT * (hi - lo) if jumped == 1 else lo
        if jumped == 2:
            predicted = lo + (1 - (1 - GAP_CLOSED_PER_REFINEMENT) ** 2) * (hi - lo)
        goal_first = not first and goal is not None and predicted >= 0.98 * goal
        # On the cascade path the first stage only brackets when a refinement can follow it:
        # 5 steps, else 7 (the 6-D SDP's budget is its first stage of 7).
        steps = 7 if first and (not cascade or 2 * chord.n > max_intervals) else 5
        cand, why = _stage(spec, chord, lo, top, steps, log, work_budget, goal, goal_first)
        failure = why or failure
        log.stages.append(
            {"intervals": chord.n, "rate": cand.alpha if cand else None, "solves": log.solves}
        )
        improved = cand is not None and (not found or cand.alpha > found[-1].alpha * 1.005)
        if cand is not None and (not found or cand.alpha > found[-1].alpha):
            found.append(cand)
            lo = cand.alpha
        if (
            not improved
            or chord.n * 2 > max_intervals
            or log.work + 2 * chord.n > work_budget
            or (goal is not None and found and found[-1].alpha >= goal)
        ):
            break
        if cascade and cand is not None:
            tight = _tightness(spec, chord, cand.solution, min(hi, 1.02 * cand.alpha), 0.0)
        else:
            tight = [True] * chord.n
        if sum(tight) == 0 or sum(tight) > 0.6 * chord.n:
            tight = [True] * chord.n
        phases = _refine(phases, tight)
        # Two refinements at once when one is predicted to fall short of the goal and two to
        # reach it (GAP_CLOSED_PER_REFINEMENT): the stage in between would only bracket.
        gap = hi - lo
        closed_twice = 1 - (1 - GAP_CLOSED_PER_REFINEMENT) ** 2
        grown = len(phases) - 1
        jumped = 1
        if (
            goal is not None
            and lo + GAP_CLOSED_PER_REFINEMENT * gap < 0.98 * goal <= lo + closed_twice * gap
            and 2 * grown <= max_intervals
            and log.work + 2 * grown <= work_budget
        ):
            doubled = [True] * grown if all(tight) else _refined_mask(tight)
            phases = _refine(phases, doubled)
            jumped = 2
    for cand in reversed(found):
        proved = _prove_candidate(spec, cand, log, with_region)
        if isinstance(proved, PeriodicCertificate):
            return proved, log, ""
        failure = proved
    return None, log, failure


# -------------------------------------------------------------------------------------------
# Search: the 6-dimensional path, seeded by the periodic Lyapunov differential equation
# -------------------------------------------------------------------------------------------

#: Rate of the periodic Lyapunov equation that seeds the 6-D search, as a fraction of the
#: Floquet rate, and the rate every interval must reach before the search stops refining it.
#: Measured on the coupled-gain cases (bench/bench_periodic.py): 0.97 / 0.955 reach 0.955 of the
#: Floquet rate on about 500 intervals; a seed closer to the Floquet rate needs more intervals
#: (P(t) grows ill-conditioned), a lower one caps the rate.
SEED_FRACTION = 0.96
TARGET_FRACTION = 0.951
#: (seed, target) fractions of the Floquet rate tried in turn while the previous ones fall short
#: of their target: a lower seed is better conditioned, so it needs fewer intervals for a lower
#: rate (full symmetric gains on a lemniscate: 0.96 proves nothing on 1024 intervals, 0.8 proves
#: 0.70 of the Floquet rate on about 1100; the Floquet seed, tried first, proves 0.95 on 788).
SEED_LADDER = ((SEED_FRACTION, TARGET_FRACTION), (0.8, 0.7), (0.5, 0.45))
#: Work budget of the seeded 6-D search, in interval evaluations (each costs one set of float
#: conditions; the exact proof of the final grid is not counted).
SEED_WORK_BUDGET = 8192
#: Seeded search: first grid [intervals] and largest grid [intervals].
SEED_START = 128
SEED_MAX_INTERVALS = 1536


def _interval_rates(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
) -> tuple[list[float], list[np.ndarray]]:
    """Per interval, the largest rate whose float decrease conditions hold, and the Y_k used.

    Y_k = (−F2_k)₊ + εI is the least Y with Y ⪰ 0 and Y + F2 ⪰ 0 (ε = 1e-9 tr P_k).  For fixed
    P and Y each condition B + 2αP_e ⪯ −m (:func:`verify_periodic`) holds exactly for α below
    the least generalised eigenvalue of (−B − mI, 2P_e).  ``speeds`` adds speed factors s with
    their chord data: Y is then scaled by s there (:func:`search_speed_margin`).  A float
    estimate: only the exact proof counts.
    """
    n = chord.n
    basis = a_lin_float(spec)[1]
    ends = [(1.0, chord, _chord_matrices(spec, chord))]
    ends += [(f, c, _chord_matrices(spec, c)) for f, c in speeds]
    A_pts = ends[0][2]
    # Every interval at once (stacked 6×6 matrices; the same arithmetic, interval by interval,
    # as a loop over k: identical floats, about 3× faster on 500 intervals).  The Cholesky
    # factors, traces and Frobenius norms stay per matrix, as numpy computes them for one.
    Ps = np.stack([np.asarray(M, dtype=float) for M in P])
    chols = np.stack([np.linalg.inv(np.linalg.cholesky(M)) for M in Ps])
    nxt = (np.arange(n) + 1) % n
    P1 = Ps[nxt]
    dP = P1 - Ps
    dA = A_pts[1 : n + 1] - A_pts[:n]
    F2 = np.swapaxes(dA, 1, 2) @ dP + dP @ dA
    w, V = np.linalg.eigh(F2)
    eps = np.array([1e-9 * float(np.trace(M)) for M in Ps])
    # Y_k = V max(−w, 0) Vᵀ + ε_k I: the least slack (docstring), ε_k = 1e-9 tr P_k.
    negative_part = (V * np.maximum(-w, 0.0)[:, None, :]) @ np.swapaxes(V, 1, 2)
    Y = negative_part + eps[:, None, None] * np.eye(6)
    dP_norm = np.array([float(np.linalg.norm(M)) for M in dP])
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    worst = np.full(n, math.inf)
    for factor, c, A_c in ends:
        d = np.array([[float(x) for x in r] for r in c.remainders])
        d[:, 2] += b
        inv_h = np.array([float(x) for x in c.inv_h])
        # The exact proof's −ε_h‖ΔP‖_F·I for the rational 1/h, and the margin.
        pad_k = np.array([float(x) for x in c.inv_h_err]) * dP_norm + MARGIN
        pad = pad_k[:, None, None] * np.eye(6)
        Ls = np.einsum("ksj,jab->ksab", signs[None, :, :] * d[:, None, :], basis)  # (n, 8, 6, 6)
        LsT = np.swapaxes(Ls, 2, 3)
        for Pe, Li, A_e in ((Ps, chols, A_c[:n]), (P1, chols[nxt], A_c[1 : n + 1])):
            base = (
                inv_h[:, None, None] * dP
                + np.swapaxes(A_e, 1, 2) @ Pe
                + Pe @ A_e
                + 0.25 * factor * Y
            )
            B = base[:, None] + LsT @ Pe[:, None] + Pe[:, None] @ Ls + pad[:, None]
            G = Li[:, None] @ (-B) @ np.swapaxes(Li, 1, 2)[:, None]
            worst = np.minimum(worst, 0.5 * np.linalg.eigvalsh(G)[..., 0].min(axis=1))
    return [float(x) for x in worst], [Y[k] for k in range(n)]


@dataclass(frozen=True, slots=True)
class _SeededGrid:
    chord: ChordData
    P: list[np.ndarray]
    Y: list[np.ndarray]
    rates: list[float]

    @property
    def alpha(self) -> float:
        return min(self.rates)


def _seeded_grid(
    spec: Spec,
    seed: LyapunovSeed | FloquetSeed,
    target: float,
    log: SearchLog,
    budget: int,
    start: tuple[Fraction, ...] | None = None,
) -> _SeededGrid | None:
    """Refine a grid where the seed's intervals miss ``target`` [1/s], within ``budget``.

    The first grid is ``start``, or uniform with :data:`SEED_START` intervals.  The refinement
    stops early when the grid proves no positive rate yet and the seed cannot reach the target
    on any grid the search allows (:func:`_seed_out_of_reach`).
    """
    n0 = SEED_START
    phases: tuple[Fraction, ...] = start or tuple(Fraction(k, n0) for k in range(n0 + 1))
    best: _SeededGrid | None = None
    cache = ChordCache.empty()
    previous: tuple[int, float] | None = None
    while True:
        chord = chord_data(spec.trajectory, phases, cache)
        P = [seed.at(float(th)) for th in phases[:-1]]
        rates, Y = _interval_rates(spec, chord, P, 0.0)
        log.work += chord.n
        grid = _SeededGrid(chord, P, Y, rates)
        log.stages.append({"intervals": chord.n, "rate": grid.alpha, "solves": log.solves})
        if best is None or grid.alpha > best.alpha:
            best = grid
        bad = [r < target for r in rates]
        grown = chord.n + sum(bad)
        if not any(bad) or grown > SEED_MAX_INTERVALS or log.work + grown > budget:
            return best
        # Only a seed whose grid proves nothing yet is given up (a near miss refines on).
        shortfall = target - grid.alpha
        if (
            previous is not None
            and grid.alpha < 0
            and _seed_out_of_reach(previous, (chord.n, shortfall))
        ):
            return best
        previous = (chord.n, shortfall)
        phases = _refine(phases, bad)


def _seed_out_of_reach(before: tuple[int, float], after: tuple[int, float]) -> bool:
    """Whether a seed's shortfall to its target extrapolates past every grid the search allows.

    ``before`` and ``after`` are (intervals, shortfall [1/s]) at two successive grids; "past"
    is more than twice :data:`SEED_MAX_INTERVALS` intervals.  The sampled P(t_k) miss the
    pointwise decrease condition by O(h) (the chord errors), so the shortfall is modelled as
    d(h) = d∞ + C·h with h = 1/N through the two grids; this is pessimistic when it falls
    faster (O(h²)), hence the factor 2.  Measured: the seed at 0.96 λ of full symmetric gains
    on a lemniscate falls short by 15.4, 7.8, 3.7, 1.6 1/s on 128 to 1024 intervals (d∞ ≥ 0
    from the first two: out of reach), while the seeds that succeed on circles extrapolate to
    351–469 intervals.  A heuristic that orders the work, never a proof.
    """
    (n1, d1), (n2, d2) = before, after
    if d2 <= 0 or n2 <= n1:
        return False
    slope = (d1 - d2) / (1 / n1 - 1 / n2)
    if slope <= 0:
        return False
    limit = d2 - slope / n2
    if limit >= 0:
        return True
    return slope / -limit > 2 * SEED_MAX_INTERVALS


def search_seeded_rate(
    spec: Spec, upper: float, *, work_budget: int = SEED_WORK_BUDGET, with_region: bool = False
) -> tuple[PeriodicCertificate | None, SearchLog, str]:
    """The 6-D path: a periodic seed P(t) sampled on an adaptive grid, proved exactly.

    The Floquet seed (:func:`floquet_seed`) first, on a grid of
    :data:`FLOQUET_GRID_FACTOR` times its predicted size placed by its predicted density, unless
    that exceeds :data:`SEED_MAX_INTERVALS`; then, while the best grid falls short, the periodic
    Lyapunov solutions.  No SDP: P_k = P(t_k) of the seed (the Lyapunov one at rate
    :data:`SEED_FRACTION`·``upper``, the Floquet rate, on a uniform grid of :data:`SEED_START`
    intervals), Y_k the least Y that the conditions allow, and the rate the float conditions
    give on the whole grid; intervals that miss :data:`TARGET_FRACTION`·``upper`` are halved
    until none does or the work budget is spent (counted in interval evaluations, never
    seconds).  When the grid falls short, the lower seeds of :data:`SEED_LADDER` follow.  The
    best grid is proved exactly, backing off the rate when the proof fails (``with_region``:
    the region's proof, which implies the local one, :func:`_prove_local`).  Measured on the
    coupled-gain cases: an SDP solve on 32 intervals of the 6-D LMI takes about 2 s, while a
    seeded grid of 500 intervals takes about 0.5 s to evaluate (bench/bench_periodic.py).
    """
    log = SearchLog([])
    if upper <= 0:
        return None, log, "the linearised rate is not positive"
    grid: _SeededGrid | None = None
    floquet = floquet_seed(spec, TARGET_FRACTION * upper)
    log.solves += 1
    n0 = 0 if floquet is None else max(math.ceil(FLOQUET_GRID_FACTOR * floquet.predicted), 16)
    # A seed predicted to need more than the largest grid is left to the Lyapunov seeds (on the
    # coupled circles at 0.3 rad/s it predicts 3100–3600 intervals, their seed needs about 500).
    if floquet is not None and n0 <= SEED_MAX_INTERVALS:
        grid = _seeded_grid(
            spec, floquet, TARGET_FRACTION * upper, log, work_budget, floquet.phases(n0)
        )
        if grid is not None and grid.alpha <= 0:
            grid = None
        log.floquet = grid is not None
    for seed_fraction, target_fraction in SEED_LADDER:
        if log.work >= work_budget or (
            grid is not None and grid.alpha >= 0.99 * TARGET_FRACTION * upper
        ):
            break
        seed = lyapunov_seed(spec, seed_fraction * upper)
        log.solves += 1
        if seed is None:
            continue
        got = _seeded_grid(spec, seed, target_fraction * upper, log, work_budget)
        if got is not None and got.alpha > 0 and (grid is None or got.alpha > grid.alpha):
            grid = got
            log.floquet = False
        if grid is not None and grid.alpha >= 0.99 * target_fraction * upper:
            break
    if grid is None:
        return None, log, "the seeded grids prove no positive rate"
    failure = ""
    for back in (1e-6, 1e-3, 1e-2):
        cert = _prove_local(
            spec, grid.chord, grid.P, grid.Y, grid.alpha * (1 - back), log, with_region
        )
        if isinstance(cert, PeriodicCertificate):
            return cert, log, ""
        failure = cert
    return None, log, f"exact verification failed: {failure}"


# -------------------------------------------------------------------------------------------
# Regions holding a declared initial error (cascade path)
# -------------------------------------------------------------------------------------------


def _phi_region(spec: Spec, alpha: float, e0_phi: np.ndarray) -> tuple[np.ndarray, float] | None:
    """P_φ at rate α whose ellipse through e0_φ reaches least far in e23, and that reach b_φ.

    The φ error (e13, e23) is autonomous on the cascade path, so |e23(t)| ≤ b_φ =
    √(e0_φᵀP_φe0_φ · (P_φ⁻¹)₂₂) for all t: minimise e0_φᵀP e0_φ subject to (P⁻¹)₂₂ ≤ 1 (a Schur
    complement) and A_φᵀP + PA_φ + 2αP ⪯ −mI, a 2×2 SDP.
    """
    A = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
    pr = _sdp.LmiProblem.empty()
    X = pr.matrix(2)
    I2 = np.eye(2)
    E3 = np.hstack([I2, np.zeros((2, 1))])  # embeds X in the top-left of a 3×3 block
    corner = np.zeros((3, 3))
    corner[2, 2] = 1.0
    corner[1, 2] = corner[2, 1] = 1.0  # [[P, ê2], [ê2ᵀ, 1]] ⪰ 0
    pr.lmi(corner, [(X, 0.5 * E3, E3)])
    pr.lmi(-MARGIN * I2, [(X, -(A + alpha * I2), I2)])
    e = np.asarray(e0_phi, dtype=float)
    if float(np.linalg.norm(e)) > 0:
        pr.minimise_inner(X, np.outer(e, e))
    else:
        pr.minimise_trace(X, 1.0)
    _, x, _ = pr.solve()
    if x is None:
        return None
    P = pr.value(x, X)
    reach = float(np.sqrt(max(e @ P @ e, 0.0) * np.linalg.inv(P)[1, 1]))
    return P, reach


def _assemble_region(
    spec: Spec,
    chord: ChordData,
    sol: _ReducedSolution,
    P_phi: np.ndarray,
    b: float,
    e0: np.ndarray,
) -> tuple[list[np.ndarray], list[np.ndarray], float] | None:
    """The cascade assembly (:func:`_assemble`) with a region.

    p is also made large enough that Ω(t) stays in |e23| ≤ b; returns (P_k, Y_k, c) with
    c = e0ᵀP(t0)e0.
    """
    asm = _assemble(spec, chord, sol, P_phi, b)
    if asm is None:
        return None
    P_full, Y_full = asm
    Ephi = _embed(PHI)
    Pphi6 = Ephi.T @ P_phi @ Ephi
    e_xy, e_phi = e0[list(XY)], e0[list(PHI)]
    xy_part = float(e_xy @ sol.P[0] @ e_xy)
    phi_part = float(e_phi @ P_phi @ e_phi)
    inv22 = float(np.linalg.inv(P_phi)[1, 1])
    # c·(P(t)⁻¹)₆₆ = (xy/p + φ)·(P_φ⁻¹)₂₂ ≤ b²  ⇐  p ≥ xy·(P_φ⁻¹)₂₂ / (b² − φ·(P_φ⁻¹)₂₂).
    room = b * b - phi_part * inv22
    if room <= 0:
        return None
    p_old = float(np.max(np.diag(P_full[0])[list(PHI)] / np.diag(P_phi)))
    p_need = 1.5 * xy_part * inv22 / room
    if p_need > p_old:
        P_full = [M + (p_need - p_old) * Pphi6 for M in P_full]
    p = max(p_old, p_need)
    c = (xy_part + p * phi_part) * (1.0 + 1e-9)
    return P_full, Y_full, c


def search_region_rate(
    spec: Spec, phases: Sequence[Fraction], upper: float
) -> tuple[PeriodicCertificate | None, str]:
    """The largest rate (≤ ``upper``) of a periodic certificate whose Ω(t0) holds e0.

    Cascade path: for a rate α, b is the reach in e23 of the φ system's best ellipse through
    e0 (:func:`_phi_region`) plus 1 %, the (x, y) problem is solved with the yaw-rate interval
    widened by ±b, and the assembly makes Ω(t) lie in |e23| ≤ b.  α is bisected on the local
    grid's phases; the best is proved exactly (backing off when the proof fails).  Its work is
    fixed: 8 bisection steps and at most 3 back-offs.
    """
    e0 = spec.initial_error()
    if e0 is None or not spec.gains.phi_decoupled:
        return None, "regions are searched on the cascade path with a declared initial state"
    chord = chord_data(spec.trajectory, phases)
    e_phi = e0[list(PHI)]

    def attempt(alpha: float) -> tuple[list[np.ndarray], list[np.ndarray], float, float] | None:
        phi = _phi_region(spec, alpha, e_phi)
        if phi is None:
            return None
        P_phi, reach = phi
        b = max(reach * 1.01, 1e-6)
        sol, _, _ = _solve_reduced(spec, chord, alpha, b)
        if sol is None:
            return None
        asm = _assemble_region(spec, chord, sol, P_phi, b, e0)
        return None if asm is None else (asm[0], asm[1], asm[2], b)

    lo, hi = 0.0, upper
    best: tuple[float, tuple[list[np.ndarray], list[np.ndarray], float, float]] | None = None
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        got = attempt(mid)
        if got is not None:
            lo, best = mid, (mid, got)
        else:
            hi = mid
    if best is None:
        return None, "no periodic region holds the initial error"
    failure = ""
    for scale in (1.0, 0.95, 0.9, 0.8):
        alpha = best[0] * scale
        got = best[1] if scale == 1.0 else attempt(alpha)
        if got is None:
            continue
        P_full, Y_full, c, b = got
        level = Fraction(c).limit_denominator(1 << 40) * Fraction(1 + 10**-9)
        cert = _prove_assembled(
            spec, chord, P_full, Y_full, alpha, Fraction(b).limit_denominator(1 << 30), level
        )
        if isinstance(cert, PeriodicCertificate):
            return cert, ""
        failure = cert
    return None, f"exact verification of the periodic region failed: {failure}"


# -------------------------------------------------------------------------------------------
# Speed margin (cascade path, local claim)
# -------------------------------------------------------------------------------------------


#: Objective weight of the speed margin's SDP (:func:`_reduced_problem`): at the largest
#: factors the conditions barely hold, and with the trace at full weight Clarabel spends its
#: 200 iterations there (lemniscate-table1 at K = 100: 200 iterations, against 22 at 1e-3).
MARGIN_TRACE_WEIGHT = 1e-3


def search_speed_margin(
    spec: Spec, phases: Sequence[Fraction], alpha: float, *, cap_only: bool = False
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """Largest grid factor K whose periodic certificate at rate α covers every speed in [1, K].

    One set of P_k serves every speed s on the same phase grid, with Y scaled by s.  At speed s
    the chord data are the declared ones scaled by s (:func:`scale_chord`) and A(s·v) =
    A(0) + s·A_lin(v), so each decrease condition of :func:`verify_periodic` is
    s·X + Z ⪯ −(margin) with X, Z independent of s, and Y_s + F2_s = s(Y + F2): affine in s.
    Proving the conditions exactly at s = 1 and s = K therefore proves them on [1, K].
    Cascade path, local claim (no initial state): with a declared limit its torque bound is the
    feed-forward's at K (Ω shrinks to the reference), so the search ends at the factor where
    that exceeds the limit (:func:`omnicert.analyses.margins.feedforward_cap`).  Returns (K,
    capped, the certificate at K, with its torque bound).  Its work is fixed: a bisection on the
    speed grid (at most 12 solves); with ``cap_only`` only the largest factor is tried (one
    solve), and K = 1 is returned when it fails.
    """
    chord = chord_data(spec.trajectory, phases)
    P_phi = _phi_lyapunov(spec, alpha)
    if P_phi is None or not spec.gains.phi_decoupled:
        return Fraction(1), False, None
    top = feedforward_cap(spec)
    if top <= 0:
        return Fraction(1), False, None
    proofs: dict[int, PeriodicCertificate | None] = {}

    def proved(i: int) -> PeriodicCertificate | None:
        if i in proofs:
            return proofs[i]
        K = speed_factor(i)
        fast = scale_chord(chord, K)
        sol, _, _ = _solve_reduced(
            spec, chord, alpha, 0.0, [(float(K), fast)], trace_weight=MARGIN_TRACE_WEIGHT
        )
        cert = None
        asm = None if sol is None else _assemble(spec, chord, sol, P_phi, 0.0, [(float(K), fast)])
        if asm is not None:
            at_one = _prove_assembled(spec, chord, asm[0], asm[1], alpha, Fraction(0), None)
            if isinstance(at_one, PeriodicCertificate):
                scaled_Y = tuple(M * fmpq(K.numerator, K.denominator) for M in at_one.Y)
                check = verify_periodic(
                    spec, fast, at_one.P, scaled_Y, at_one.alpha, Fraction(0), None
                )
                if check.ok:
                    cert = PeriodicCertificate(
                        chord,
                        at_one.P,
                        at_one.Y,
                        at_one.alpha,
                        Fraction(0),
                        None,
                        min(at_one.min_pivot, check.min_pivot or at_one.min_pivot),
                        None,
                        (Fraction(1), K),
                        _margin_torque(spec, at_one.P, None, K),
                    )
        proofs[i] = cert
        return cert

    if proved(top) is not None:
        return speed_factor(top), top >= SPEED_GRID, proofs[top]
    if cap_only:
        return Fraction(1), False, None
    lo, hi = 0, top
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if proved(mid) is not None:
            lo = mid
        else:
            hi = mid
    return speed_factor(lo), False, proofs.get(lo)


def _margin_torque(
    spec: Spec, P: Sequence[fmpq_mat], level: Fraction | None, factor: Fraction
) -> Fraction | None:
    """The certified torque bound over Ω(t) at ``factor`` when a limit is declared, else None."""
    if spec.limits is None:
        return None
    return periodic_torque_bound(spec, P, level, factor)


def _float_conditions_hold(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    alpha: float,
    b: float,
) -> bool:
    """Check the decrease conditions of :func:`verify_periodic` at e23 bound b, in floats.

    A fast pre-check (:func:`_conditions_rate`, with the margin); only the exact proof counts.
    """
    try:
        return _conditions_rate(spec, chord, P, Y, b, margin=1e-12) > alpha
    except np.linalg.LinAlgError:  # a P_k that is not positive definite
        return False


def _interval_data(
    chord: ChordData,
    A_pts: np.ndarray,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    k: int,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(P_{k+1} − P_k, the remainders δ of interval k) as floats, for the float pre-checks.

    None when Y_k ⪰ 0 or Y_k + F2 ⪰ 0 fails (F2 = ΔAᵀΔP + ΔPΔA, :func:`verify_periodic`).
    """
    dP = P[(k + 1) % chord.n] - P[k]
    dA = A_pts[k + 1] - A_pts[k]
    if min(np.linalg.eigvalsh(Y[k])[0], np.linalg.eigvalsh(Y[k] + dA.T @ dP + dP @ dA)[0]) <= 0:
        return None
    return dP, np.array([float(x) for x in chord.remainders[k]])


def _conditions_rate(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    b: float,
    margin: float = MARGIN,
) -> float:
    """The largest rate at which the float decrease conditions hold with these P_k and Y_k.

    As :func:`_interval_rates`, with Y given (−inf when Y ⪰ 0 or Y + F2 ⪰ 0 fails) and the
    given margin.  A float pre-check: only the exact proof counts.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    basis = a_lin_float(spec)[1]
    chols = [np.linalg.inv(np.linalg.cholesky(M)) for M in P]
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    worst = math.inf
    for k in range(n):
        k1 = (k + 1) % n
        data = _interval_data(chord, A_pts, P, Y, k)
        if data is None:
            return -math.inf
        dP, d = data
        d[2] += b
        pad = (float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) + margin) * np.eye(6)
        Ls = np.tensordot(signs * d, basis, axes=1)
        for end, Pe, Li in ((0, P[k], chols[k]), (1, P[k1], chols[k1])):
            Ae = A_pts[k + end]
            base = float(chord.inv_h[k]) * dP + Ae.T @ Pe + Pe @ Ae + 0.25 * Y[k] + pad
            B = base + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls
            G = Li @ (-B) @ Li.T
            worst = min(worst, 0.5 * float(np.linalg.eigvalsh(G)[:, 0].min()))
    return worst


#: The sign vertices (±1)³ of the remainder box, one row each.
_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))

#: A matrix pencil of one end of one grid interval: (k, A at the end, P at the end, P_{k+1} −
#: P_k, the interval's remainders) ↦ (N, T), batched over :data:`_SIGNS`.
_Pencil = Callable[
    [int, np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]
]


def _pencil_edge(
    spec: Spec, chord: ChordData, P: Sequence[np.ndarray], Y: Sequence[np.ndarray], pencil: _Pencil
) -> float | None:
    """The largest t ≥ 0 with N − t·T ≻ 0 at every end of every interval (inf if unbounded).

    With N = CCᵀ ≻ 0 the condition holds for t < 1/λ_max(C⁻¹TC⁻ᵀ).  None when a condition
    fails at t = 0 (Y_k ⪰ 0, Y_k + F2 ⪰ 0, or an N not ≻ 0).  A float estimate for
    :func:`_largest_b` and :func:`_largest_speed`: only the exact proof counts.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    best = math.inf
    try:
        for k in range(n):
            k1 = (k + 1) % n
            data = _interval_data(chord, A_pts, P, Y, k)
            if data is None:
                return None
            dP, d = data
            for end, Pe in ((0, P[k]), (1, P[k1])):
                N, T = pencil(k, A_pts[k + end], Pe, dP, d)
                Ci = np.linalg.inv(np.linalg.cholesky(N))  # raises when N is not ≻ 0
                top = np.linalg.eigvalsh(Ci @ T @ np.transpose(Ci, (0, 2, 1)))[:, -1].max()
                if top > 0:
                    best = min(best, 1.0 / float(top))
    except np.linalg.LinAlgError:
        return None
    return best


def _largest_b(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    alpha: float,
    margin: float = 1e-12,
) -> float:
    """The supremum of the e23 bounds b at which the float conditions hold at rate α.

    The e23 interval enters only the yaw remainder, r3 = ±(δ3 + b), so each decrease condition
    of :func:`_conditions_rate` is N − b·T ≻ 0 with N its matrix at b = 0 and T = ±(A_lin(ê3)ᵀP_e
    + P_eA_lin(ê3)): it holds for b < 1/λ_max(C⁻¹TC⁻ᵀ) (N = CCᵀ, :func:`_pencil_edge`).  0 when
    a condition fails at b = 0.  A float estimate: only the exact proof counts.
    """
    basis = a_lin_float(spec)[1]

    def pencil(
        k: int, Ae: np.ndarray, Pe: np.ndarray, dP: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        pad = (float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) + margin) * np.eye(6)
        Ls = np.tensordot(_SIGNS * d, basis, axes=1)
        base = float(chord.inv_h[k]) * dP + Ae.T @ Pe + Pe @ Ae + 0.25 * Y[k] + pad
        N = -(base + 2 * alpha * Pe + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls)
        T3 = basis[2].T @ Pe + Pe @ basis[2]
        return N, _SIGNS[:, 2, None, None] * T3

    edge = _pencil_edge(spec, chord, P, Y, pencil)
    return 0.0 if edge is None else edge


def _largest_speed(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    b: float,
    alpha: float,
    margin: float = MARGIN,
) -> float:
    """The supremum of the speed factors K ≥ 1 at which the float conditions hold at rate α.

    At speed K (:func:`scale_chord`, Y scaled by K) each decrease condition of
    :func:`_conditions_rate` is Z + K·X ⪯ −(margin) (:func:`search_speed_margin`; the e23
    interval ±b and 2αP_e are in Z): with N = −(Z + X) = CCᵀ ≻ 0 at K = 1 it holds for
    K < 1 + 1/λ_max(C⁻¹XC⁻ᵀ) (:func:`_pencil_edge`).  Y ⪰ 0 and Y + F2 ⪰ 0 do not depend on K.
    1 when a condition fails at K = 1.  A float estimate: only the exact proof counts.
    """
    A0, basis = a_lin_float(spec)

    def pencil(
        k: int, Ae: np.ndarray, Pe: np.ndarray, dP: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        Ls = np.tensordot(_SIGNS * d, basis, axes=1)  # the part of L(r) that scales with K
        Lb = _SIGNS[:, 2, None, None] * (b * basis[2])  # the e23 interval's, which does not
        pad = float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) * np.eye(6)
        Av = Ae - A0  # A_lin(ṽ): scales with K
        X1 = float(chord.inv_h[k]) * dP + Av.T @ Pe + Pe @ Av + 0.25 * Y[k] + pad
        X = X1 + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls
        Z1 = A0.T @ Pe + Pe @ A0 + 2 * alpha * Pe + margin * np.eye(6)
        Z = Z1 + np.transpose(Lb, (0, 2, 1)) @ Pe + Pe @ Lb
        return -(Z + X), X

    edge = _pencil_edge(spec, chord, P, Y, pencil)
    return 1.0 if edge is None else 1.0 + edge


def certificate_speed_margin(
    spec: Spec, cert: PeriodicCertificate, alpha: float
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """Largest grid factor K at which ``cert``'s own P_k (Y scaled by K) prove the claim on [1, K].

    Either path, local or region claim (the e23 bound b and the level c are the certificate's):
    at speed s the decrease conditions are s·X + Z ⪯ −(margin) with X, Z independent of s
    (:func:`search_speed_margin`; the e23 interval adds the same ±b at every speed, and Ω(t)
    does not depend on s), so the exact proofs at s = 1 (``cert`` itself, at a rate ≥ α) and at
    s = K prove the rate on [1, K].  The other requirements at K (docs/verdicts.md#speed-margin):
    the initial error e0(K), affine in K, inside Ω(t0) (both ends then hold every factor
    between, Ω being convex), and the certified torque bound at K within a declared limit (it
    grows with K², so K bounds every factor below).  K is the speed-grid point below the least
    of the float estimates (:func:`_largest_speed`, :func:`omnicert.analyses.margins.torque_cap`,
    :func:`omnicert.analyses.margins.initial_error_cap`), confirmed by the rate's pre-check; the
    exact proof at K backs off down the grid when it fails.  Returns (K, capped, the
    certificate with factors (1, K) and its torque bound); K = 1 and None when nothing is
    proved beyond the declared speed.
    """
    if float(cert.alpha) < alpha:
        return Fraction(1), False, None
    Pf = [float_matrix(M) for M in cert.P]
    Yf = [float_matrix(M) for M in cert.Y]
    b = float(cert.e23_bound)

    def holds(i: int) -> bool:
        K = speed_factor(i)
        fast = scale_chord(cert.chord, K)
        return _conditions_rate(spec, fast, Pf, [float(K) * M for M in Yf], b) > alpha

    # The grid point below the supremum (:func:`_largest_speed`), confirmed by the pre-check
    # and moved down while it fails (float rounding at the edge).
    sup = _largest_speed(spec, cert.chord, Pf, Yf, b, alpha)
    lo, hi = 0, SPEED_GRID
    if float(speed_factor(hi)) < sup:
        lo = hi
    else:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if float(speed_factor(mid)) < sup:
                lo = mid
            else:
                hi = mid
    # The requirements with a known dependence on K cap it (each exactly at its grid point).
    lo = min(lo, torque_cap(spec, list(cert.P), cert.level, lo))
    if cert.level is not None and spec.initial_state is not None:
        lo = min(lo, initial_error_cap(spec, cert.P[0], cert.level, lo))
    while lo > 0 and not holds(lo):
        lo -= 1
    aq = dyadic_floor(alpha)
    for i in (lo, lo * 15 // 16, lo * 3 // 4, lo // 2):
        if i <= 0:
            break
        K = speed_factor(i)
        scaled_Y = tuple(M * fmpq(K.numerator, K.denominator) for M in cert.Y)
        fast = scale_chord(cert.chord, K)
        check = verify_periodic(
            spec, fast, cert.P, scaled_Y, aq, cert.e23_bound, cert.level, initial_factor=K
        )
        torque = _margin_torque(spec, cert.P, cert.level, K)
        if check.ok and (torque is None or torque <= _limit(spec)):
            # Both ends are proved at the requirement's dyadic floor (the end s = 1 at a rate
            # ≥ it): the claim on [1, K] is that rate, not the certificate's own.
            proved = PeriodicCertificate(
                cert.chord,
                cert.P,
                cert.Y,
                aq,
                cert.e23_bound,
                cert.level,
                min(cert.min_pivot, check.min_pivot or cert.min_pivot),
                cert.initial_error_inside,
                (Fraction(1), K),
                torque,
            )
            return K, i >= SPEED_GRID, proved
    return Fraction(1), False, None


def _limit(spec: Spec) -> Fraction:
    assert spec.limits is not None
    return spec.limits.wheel_torque


def proved_claim(spec: Spec, cert: PeriodicCertificate) -> ProvedClaim:
    """What a proved periodic certificate establishes (:mod:`omnicert.proofs.requirements`)."""
    return ProvedClaim(
        cert.alpha,
        cert.factors,
        cert.level,
        bool(cert.initial_error_inside),
        cert.torque_bound,
        min_region_held(spec, cert.P, cert.level),
    )


#: The 6-D speed margin's certificate: its grid [intervals] and seed rate (fraction of the
#: Floquet rate).  The margin is proved at the requirement, usually far below the Floquet
#: rate, so a coarse grid and a well-conditioned seed serve (bench/bench_periodic.py).
MARGIN_INTERVALS = 128
MARGIN_SEED_FRACTION = 0.5


def seeded_speed_margin(
    spec: Spec, upper: float, alpha: float
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """The 6-D path's speed margin of the local claim at rate α, from a certificate of its own.

    The seed at :data:`MARGIN_SEED_FRACTION`·``upper`` on a uniform grid of
    :data:`MARGIN_INTERVALS` intervals gives P_k and Y_k; when its float conditions reach α,
    it is proved exactly at s = 1 and :func:`certificate_speed_margin` moves the speed.  Fixed
    work: one seed, one grid.  Returns (K, capped, the certificate with factors (1, K)).
    """
    if upper <= alpha:
        return Fraction(1), False, None
    seed = lyapunov_seed(spec, max(MARGIN_SEED_FRACTION * upper, alpha))
    if seed is None:
        return Fraction(1), False, None
    n = MARGIN_INTERVALS
    phases = tuple(Fraction(k, n) for k in range(n + 1))
    chord = chord_data(spec.trajectory, phases)
    P = [seed.at(float(th)) for th in phases[:-1]]
    rates, Y = _interval_rates(spec, chord, P, 0.0)
    if min(rates) <= alpha:
        return Fraction(1), False, None
    cert = _prove_assembled(spec, chord, P, Y, min(rates) * (1 - 1e-6), Fraction(0), None)
    if isinstance(cert, str):
        return Fraction(1), False, None
    return certificate_speed_margin(spec, cert, alpha)


def search_seeded_region(
    spec: Spec, local: PeriodicCertificate, upper: float, *, floquet: bool = False
) -> tuple[PeriodicCertificate | None, str]:
    """A periodic region Ω(t) holding the declared initial error on the 6-D path, proved.

    For a seed P(t) (:func:`lyapunov_seed`) sampled on the local certificate's grid, the level
    is c = e0ᵀP(t0)e0 (the initial error on Ω(t0)'s boundary) and the e23 bound the least b with
    c·(P_k⁻¹)₆₆ ≤ b² at every grid point (Ω(t) ⊂ |e23| ≤ b); the rate is the one the float
    conditions give with the e23 interval ±b.  The Lyapunov seeds at 0.96, 0.8, 0.6, 0.4 and
    0.2 of the Floquet rate ``upper`` are tried (a lower seed rate gives a better conditioned
    P(t), hence a smaller b); on a grid of the Floquet seed (``floquet``: the grid equidistributes
    that seed's needs, not theirs) the Floquet seeds with the weights for 0.7, 0.5, 0.3 and 0.1 of
    ``upper`` instead (the e23 interval, not the grid, bounds the region's rate, and the lower
    targets weight the fast modes less: measured on full symmetric gains on a lemniscate from a
    start 1 mm and 0.001 rad off, 0.49, 0.55, 0.58 and 0.57 λ, where the Lyapunov seeds reach
    0.28 λ on that grid).  The best is proved exactly.  Its work is fixed: four or five seeds on
    one grid.
    """
    e0 = spec.initial_error()
    if e0 is None:
        return None, "no initial state is declared"
    chord = local.chord
    best: tuple[float, list[np.ndarray], list[np.ndarray], Fraction, Fraction] | None = None

    def seeds() -> Iterator[LyapunovSeed | FloquetSeed | None]:
        if floquet:
            for frac in (0.7, 0.5, 0.3, 0.1):
                yield floquet_seed(spec, frac * upper)
        else:
            for frac in (SEED_FRACTION, 0.8, 0.6, 0.4, 0.2):
                yield lyapunov_seed(spec, frac * upper)

    for seed in seeds():
        if seed is None:
            continue
        P = [seed.at(float(th)) for th in chord.phases[:-1]]
        # The rounded P(t0) the proof will see, so that the level holds e0 exactly.
        P0q = float_matrix(round_symmetric(P[0], _ROUND_BITS))
        level = Fraction(float(e0 @ P0q @ e0) * (1 + 1e-6) + 1e-300)
        worst = max(float(np.linalg.inv(M)[5, 5]) for M in P)
        b = Fraction(math.sqrt(float(level) * worst) * (1 + 1e-6)).limit_denominator(1 << 40)
        if b * b < level * Fraction(worst):
            b = b * Fraction(1 + 10**-6)
        rates, Y = _interval_rates(spec, chord, P, float(b))
        alpha = min(rates)
        if alpha > 0 and (best is None or alpha > best[0]):
            best = (alpha, P, Y, b, level)
    if best is None:
        return None, "no seeded region holding the initial error decays"
    alpha, P, Y, b, level = best
    failure = ""
    for back in (1e-6, 1e-3, 1e-2):
        cert = _prove_assembled(spec, chord, P, Y, alpha * (1 - back), b, level)
        if isinstance(cert, PeriodicCertificate):
            return cert, ""
        failure = cert
    return None, f"exact verification of the seeded region failed: {failure}"


def _region_bound(
    spec: Spec,
    chord: ChordData,
    P: Sequence[fmpq_mat],
    Y: Sequence[fmpq_mat],
    alpha: Fraction,
) -> Fraction | None:
    """The largest e23 bound b on a log grid whose float conditions hold with P_k, Y_k at α.

    b = 10⁻²·2^(i/4) for an integer i in [−96, 39]; None when even the least fails.  A float
    estimate: only the exact proof counts.
    """
    Pf = [float_matrix(M) for M in P]
    Yf = [float_matrix(M) for M in Y]
    a = float(alpha)

    def holds(i: int) -> bool:
        return _float_conditions_hold(spec, chord, Pf, Yf, a, _region_b(i))

    # The grid point below the supremum (:func:`_largest_b`), confirmed by the pre-check and
    # moved down while it fails (float rounding at the edge).
    sup = _largest_b(spec, chord, Pf, Yf, a)
    if not sup > _region_b(-96):
        return None
    i = min(39, math.floor(4 * math.log2(sup / 1e-2)))
    while i >= -96 and not holds(i):
        i -= 1
    return Fraction(_region_b(i)).limit_denominator(1 << 30) if i >= -96 else None


def _region_b(i: int) -> float:
    """The log grid of e23 bounds of :func:`_region_bound` [rad/s]."""
    return float(1e-2 * 2.0 ** (i / 4))


def region_of_local(spec: Spec, local: PeriodicCertificate) -> PeriodicCertificate | None:
    """The region the local certificate's own P(t) proves (no initial state declared).

    As for the common method: the local P(t) satisfies every condition strictly at b = 0, so
    also for small b > 0; the largest b on a log grid whose float pre-check passes is then
    proved exactly, with c = b² / max_k (P_k⁻¹)₆₆ so that Ω(t) lies in |e23| ≤ b at every grid
    point (hence, by affinity, at every t); down the grid, 8 steps at most, when it fails.
    """
    first = _region_bound(spec, local.chord, local.P, local.Y, local.alpha)
    if first is None:
        return None
    start = round(4 * math.log2(float(first) / 1e-2))
    worst = max(inverse_diagonal_entry(M, 5) for M in local.P)
    for i in range(start, start - 8, -1):
        b = Fraction(_region_b(i)).limit_denominator(1 << 30)
        level = b * b / worst
        check = verify_periodic(spec, local.chord, local.P, local.Y, local.alpha, b, level)
        if check.ok:
            assert check.min_pivot is not None
            return PeriodicCertificate(
                local.chord, local.P, local.Y, local.alpha, b, level, check.min_pivot, None
            )
    return None


def search_goal(required: float, upper: float | None) -> float:
    """The adaptive search's goal as a fraction of the Floquet rate ``upper``.

    :data:`GOAL_FRACTION`, or just above the declared rate ``required`` when that is higher
    (a requirement between 0.952 and 1 of the Floquet rate is then proved when the grid allows
    it, instead of the search stopping below it), at most :data:`MAX_GOAL_FRACTION`.  A
    function of the input alone: the requirement and the linearised rate.
    """
    if upper is None or upper <= 0:
        return GOAL_FRACTION
    wanted = required * (1.0 + REQUIREMENT_ROOM) / upper
    return max(GOAL_FRACTION, min(wanted, MAX_GOAL_FRACTION))


def _coarsened(phases: tuple[Fraction, ...], most: int) -> tuple[Fraction, ...]:
    """Every other point of the grid, repeatedly, until it has at most ``most`` intervals."""
    while len(phases) - 1 > most:
        phases = phases[::2]
    return phases


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The periodic method: the local rate, a region and (full plan) a speed margin, proved.

    The adaptive search is bracketed by the linearised rate, a shared fact of the check
    (:class:`~omnicert.analyses.context.Context`).  Under the verdict plan the speed-margin
    search is skipped: it does not change the status.
    """
    ctx = ctx or Context()
    if spec.trajectory.period is None:
        return AnalysisResult(
            name="periodic",
            sound=True,
            status=Status.SKIPPED,
            reason="the reference is not periodic",
            margin="not run",
            record={"method": "periodic"},
        )
    # With an initial state the region's grid has at most 128 intervals (below), and so does
    # the local search: a finer local grid would not raise the region's rate.
    # Without an initial state the region of the local P(t) is proved with it (one proof).
    upper = ctx.linearised_decay_rate()
    cert, log, why = search_local_rate(
        spec,
        upper,
        max_intervals=128 if spec.initial_state is not None else MAX_INTERVALS,
        target_fraction=search_goal(float(spec.requirements.min_decay_rate), upper),
        with_region=spec.initial_state is None,
    )
    record: dict[str, Any] = {
        "method": "periodic",
        "local_decay_rate": float(cert.alpha) if cert else None,
        "grid_intervals": cert.chord.n if cert else None,
        "stages": log.stages,
        "solves": log.solves,
        "work": log.work,
        "solver_seconds": log.solver_seconds,
        "verify_seconds": log.verify_seconds,
        "verified": "exact" if cert else "none",
        "min_pivot": float(cert.min_pivot) if cert else None,
    }
    if cert is None:
        return AnalysisResult(
            name="periodic",
            sound=True,
            status=Status.NOT_CERTIFIED,
            reason=f"periodic method: {why}",
            margin="no periodic certificate",
            record=record,
        )
    margin_cert: PeriodicCertificate | None = None
    region: PeriodicCertificate | None = None
    alpha_req = required_rate(spec)
    # Margins carry every requirement (omnicert.analyses.margins): none covers a plant: box.
    margins = ctx.plan is Plan.FULL and spec.plant is None
    if spec.plant is not None and ctx.plan is Plan.FULL:
        record.update(
            speed_margin=None, speed_margin_at=None, speed_margin_reason=PLANT_NOT_COVERED
        )
    if spec.initial_state is None:
        region = log.region or region_of_local(spec, cert)
    if spec.initial_state is None and margins:
        if spec.gains.phi_decoupled:
            # The speed margin of the local claim with the requirement (speed is what the
            # search moves, not the rate): the largest factor on a grid of at most 16
            # intervals first (one cheap solve that often proves it), then the bisection on a
            # grid of at most 64.
            margin, capped, margin_cert = search_speed_margin(
                spec, _coarsened(cert.chord.phases, 16), alpha_req, cap_only=True
            )
            if not capped:
                margin, capped, margin_cert = search_speed_margin(
                    spec, _coarsened(cert.chord.phases, 64), alpha_req
                )
        else:
            # The 6-D path: a coarser certificate of its own at the requirement.
            margin, capped, margin_cert = (
                seeded_speed_margin(spec, upper, alpha_req)
                if upper is not None
                else (Fraction(1), False, None)
            )
        record.update(
            speed_margin=float(margin),
            speed_margin_capped=capped,
            speed_margin_at=margin_at(spec, proved_claim(spec, margin_cert))
            if margin_cert is not None
            else None,
        )
        if margin_cert is not None:
            record["speed_certificate_factors"] = [float(k) for k in margin_cert.factors]
    elif spec.initial_state is not None:
        if spec.gains.phi_decoupled:
            # The region's rate is bounded by the e23 interval it needs, not by the grid: a
            # grid of at most 128 intervals (every other point of a finer one) keeps it cheap.
            phases = _coarsened(cert.chord.phases, 128)
            region, why_region = search_region_rate(spec, phases, float(cert.alpha))
        elif upper is not None and upper > 0:
            region, why_region = search_seeded_region(spec, cert, upper, floquet=log.floquet)
        else:
            region, why_region = None, "the 6-D region needs the linearised rate"
        record["region_failure"] = why_region or None
        if region is not None and region.initial_error_inside and margins:
            # The speed margin of the region claim: the region's own P_k, b and c.
            margin, capped, margin_cert = certificate_speed_margin(spec, region, alpha_req)
            record.update(
                speed_margin=float(margin),
                speed_margin_capped=capped,
                speed_margin_at=margin_at(spec, proved_claim(spec, margin_cert))
                if margin_cert is not None
                else None,
            )
            if margin_cert is not None:
                record["speed_certificate_factors"] = [float(k) for k in margin_cert.factors]
    record.update(
        region_level=float(region.level) if region and region.level is not None else None,
        e23_bound=float(region.e23_bound) if region else None,
        decay_rate=float(region.alpha) if region else None,
        initial_error_inside=region.initial_error_inside if region else None,
        # P(t0): the region Ω(t0) = {eᵀP(t0)e ≤ c} the report draws with the initial error.
        lyapunov_matrix=float_matrix((region or cert).P[0]).tolist(),
    )
    reason = (
        f"periodic P(t) on {cert.chord.n} intervals proved exactly: local rate "
        f"{float(cert.alpha):.4g} 1/s"
    )
    if region is not None and region.initial_error_inside:
        reason += (
            f"; rate {float(region.alpha):.4g} 1/s on Ω(t) = {{eᵀP(t)e ≤ c}} holding the initial "
            f"error (|e23| ≤ {float(region.e23_bound):.3g})"
        )
    return AnalysisResult(
        name="periodic",
        sound=True,
        status=Status.CERTIFIED,
        reason=reason,
        margin=f"local α = {float(cert.alpha):.4g} 1/s (N = {cert.chord.n})",
        record=record,
        data={
            "certificate": region or cert,
            "local_certificate": cert,
            "speed_certificate": margin_cert,
        },
    )
