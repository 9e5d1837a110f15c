"""Robust analysis: certified tracking accuracy when the robot is not the model (``plant:``).

The controller (29) uses the nominal D̂, Ĉ, B̂; the real robot's parameters lie in the box of
``plant:`` (:mod:`omnicert.plant`).  For a real robot with effective parameters θ (D′ = Λ⁻¹D,
a′ = (r/r̂)a, Λ = B B̂⁻¹ constant; derived in docs/methods/robust.md and checked entry for entry
in tests/test_mismatch_symbolic.py) the error dynamics are

    ė = A(θ, x2*(t) + e23ê3) e + E d(t),   E = [0; I],
    A(θ, s) = [[0, I], [−D′⁻¹(I + K1), −D′⁻¹(R + K2 − a′G(s))]],
    d = D′⁻¹w = ((p1 d̂1 − 1)ẍ*_xy + (p1 â − g)φ̇*(ẏ*, −ẋ*), (p3 d̂3 − 1)φ̈*),

with (p1, g, p3) = (1/d1′, a′/d1′, 1/d3′).  A is affine in (p1, g, p3) for fixed s and affine in
s for fixed θ, so a quadratic form eᵀ(AᵀP + PA)e is bi-affine; over the product of the
θ-polytope (vertices :meth:`~omnicert.plant.ParameterBox.effective_vertices`) and the velocity
set S ⊕ [−b, b]ê3 its maximum is reached at a pair of vertices (fix one factor: an affine
function of the other is maximal at a vertex).  So the vertex pairs suffice, for every LMI
below (they are affine in A for fixed P and multipliers; the disc S-procedure of
:mod:`omnicert.analyses._sdp` is jointly affine in θ and its multiplier, so a convex combination
of the vertices' multipliers serves in between).

Claims, each proved in exact rational arithmetic (:func:`verify_decrease`) before it is called
certified:

``robust_stability``
    One P with A(θ, s)ᵀP + PA(θ, s) + 2αP ≺ 0 at every vertex pair (b = 0): the linear part is
    exponentially stable at rate ≥ α for every robot of the box and every reference velocity
    in S (the common-P argument of :mod:`omnicert.analyses.lmi`, with the box's vertices).
``ultimate_bound``
    Invariant ellipsoids for a peak-bounded disturbance (Boyd, El Ghaoui, Feron,
    Balakrishnan, *LMIs in System and Control Theory*, SIAM 1994, §6.1.3): with
    M = diag(μ_xy, μ_xy, μ_z) and ‖d_xy‖ ≤ δ_xy, |d_z| ≤ δ_z,

        [[AᵀP + PA + αP, PE], [EᵀP, −M]] ≺ 0  ⇒  V̇ ≤ −αV + dᵀMd ≤ −α(V − ρ),
        ρ = (μ_xyδ_xy² + μ_zδ_z²)/α,

    so {V ≤ c} is invariant for every c ≥ ρ on which |e23| ≤ b holds, and V(t) − ρ decays like
    e^(−αt).  Two stages: Ω1 = {eᵀQe ≤ 1} holds e0 (the region, |e23| ≤ b1) with level ρ1 < 1;
    then P (|e23| ≤ b2, b2 small) with ρ2 = 1, Ω2 = {eᵀPe ≤ c2} ⊂ {|e23| ≤ b2}, c2 ≥ 1 and
    c2·Q − ρ1·P ≻ 0, i.e. {V1 ≤ ρ1(1 + ε)} ⊂ Ω2 for some ε > 0: every trajectory stays in Ω1,
    enters Ω2 in finite time, stays there and V2 → [0, 1]: Ω∞ = {eᵀPe ≤ 1}.  The steady-state
    bounds are max over Ω∞ of ‖(e11, e12)‖ = √λmax((P⁻¹)_xy) and of |e13| = √((P⁻¹)₃₃).

δ_xy, δ_z are rigorous: ‖d_xy(t, θ)‖² is convex in θ (a square of an affine function), so its
maximum over the θ-polytope is at a vertex, where it is bounded by ball-arithmetic branch and
bound over the reference's time cover (:func:`omnicert.trajectory.rigorous_sup`).

Cross-checks (never certify): the linearised Floquet rate of every corner of the physical box
and of seeded random samples (a fixed-step RK4 screen of the monodromy for all robots at once,
an unstable one confirmed by :func:`omnicert.analyses.linearised.floquet` at full tolerance)
refutes ``robust_stability``; a fixed-step RK4 integration of the exact mismatch error
dynamics (validated against :func:`omnicert.analyses.simulation.simulate` of model (4) in the
tests) at the same robots gives the worst steady-state error observed, a lower bound of the
truth beside the certified upper bound, and their ratio (the conservatism).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt
from flint import arb, fmpq_mat

from omnicert.analyses import _sdp
from omnicert.analyses.base import AnalysisResult, Status, finite_or_none, skipped
from omnicert.analyses.lmi import velocity_set
from omnicert.error_dynamics import error_matrix, error_matrix_exact
from omnicert.exact import (
    dyadic_floor,
    float_matrix,
    prove_positive_definite,
    rational_lower_bound,
    rational_matrix,
    round_dyadic,
    round_symmetric,
)
from omnicert.model import RobotParameters, matrix_G
from omnicert.numbers import arb_bounds, arb_from_fraction, sqrt_upper, to_fmpq, to_fraction
from omnicert.plant import EffectiveParameters, ParameterBox, effective_parameters
from omnicert.proofs.velocity_set import Point, VelocitySet
from omnicert.spec import Spec
from omnicert.torque_bound import (
    certified_torque_bound,
    feedforward_sup,
    feedforward_torque,
    torque_scaling,
)
from omnicert.trajectory import rigorous_sup

__all__ = [
    "ROBUST_KEYS",
    "CrossCheck",
    "RobustRecord",
    "analyse",
    "disturbance_bounds",
    "floquet_screen",
    "simulate_mismatch",
    "verify_decrease",
]

FloatArray = npt.NDArray[np.float64]

#: Keys of ``analyses.robust`` in the JSON output.
ROBUST_KEYS = (
    "box",
    "vertices",
    "robust_stability",
    "ultimate_bound",
    "cross_check",
)
#: Margin m of the decrease conditions (−block − m(I₆ ⊕ 0) ⪰ 0), in the units of P: as in
#: :mod:`omnicert.analyses._sdp`, far above the solver's tolerance, far below any bound read.
MARGIN = 1e-6
#: Rational rounding of solver matrices before the exact proof [bits].
_ROUND_BITS = 48
#: Multipliers μ are raised by this factor (and 1e-12) before the proof: a larger M only makes
#: [[·, PE], [EᵀP, −M]] more negative (Schur complement), so this is always safe.
_MU_BUMP = 1 + 1e-6
#: Random robots drawn for the cross-checks inside ``check`` (the bench draws 50).
SAMPLES = 8
#: Seed of the sampled robots (deterministic).
SEED = 14
#: Rate grid of the robust local rate: α_ub·j/2¹⁰ as in :mod:`omnicert.analyses.lmi`.
RATE_GRID = 1 << 10
RATE_FLOOR = 1e-6
#: Fractions of the robust local rate tried for the two invariant-ellipsoid stages.
_STAGE1_RATES = (0.5, 0.25, 0.1)
_STAGE1_B = (Fraction(5, 4), Fraction(3, 2), Fraction(2))
_STAGE2_RATES = (1.0, 0.8, 0.6, 0.4)
#: Rates of the cascade's planar stage (its problems are the largest: 2 suffice on the lemniscate).
_CASCADE_RATES = (1.0, 0.7)
#: Solves per rate of the steady-state stage (e23 interval doublings, level updates).
_STAGE2_TRIES = 6
#: A Floquet rate below −this [1/s] on the RK4 screen is confirmed at full tolerance.
_SCREEN_TOL = 1e-3
#: Simulated steady state: the last period (or 10 s) of a horizon that lets the slowest
#: linearised mode fall by 10⁻⁶ (capped at 400 s).
_SETTLE_DECADES = 6.0
_HORIZON_CAP = 400.0
#: Box budget of the disturbance sup (rigorous whatever the budget; 0.1 % is all it needs).
_SUP_BOXES = 300


# -------------------------------------------------------------------------------------------
# Records
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CrossCheck:
    """What the simulations and Floquet screens of the box's robots showed (not proof).

    Attributes
    ----------
    robots
        How many robots were simulated (corners first, then seeded samples).
    worst_position_error
        Largest steady-state ‖(e11, e12)‖ observed [m].
    worst_heading_error
        Largest steady-state |e13| observed [rad].
    worst_robot
        The physical parameters of the robot with the largest position error.
    min_floquet_rate
        Smallest linearised rate over the robots [1/s]; negative: some robot is unstable.
    unstable_robot
        A robot whose linearisation is unstable (confirmed at full tolerance), or None.
    diverged
        Whether some simulated error passed the blow-up bound.
    horizon
        Simulated time [s]; steady state is read on its last ``window`` seconds.
    window
        Length of the steady-state window [s].
    """

    robots: int
    worst_position_error: float
    worst_heading_error: float
    worst_robot: dict[str, float]
    min_floquet_rate: float | None
    unstable_robot: dict[str, float] | None
    diverged: bool
    horizon: float
    window: float


@dataclass(frozen=True, slots=True)
class RobustRecord:
    """The numbers of ``analyses.robust`` (converted to the JSON object by :meth:`to_json`).

    Attributes
    ----------
    box
        (name, lo, hi) of each ``plant:`` interval [SI].
    vertices
        Number of vertices of the effective-parameter polytope.
    disturbance
        (δ_xy [m/s²], δ_z [rad/s²]) rigorous bounds of D′⁻¹w.
    robust_rate
        Certified rate of the linear part over the box [1/s], or None.
    robust_rate_min_pivot
        Smallest exact LDLᵀ pivot of its proof, or None.
    position_bound
        Certified steady-state ‖(e11, e12)‖ bound [m], or None.
    heading_bound
        Certified steady-state |e13| bound [rad], or None.
    region_b1, region_b2
        The e23 intervals of Ω1 and Ω2 [rad/s].
    level1
        ρ1: trajectories end in {eᵀQe ≤ ρ1} ⊂ Ω1 = {eᵀQe ≤ 1}.
    level2
        c2: Ω2 = {ẽᵀPẽ ≤ c2}, ẽ = e/σ; Ω∞ = {ẽᵀPẽ ≤ ρ2}, ρ2 = Σμ/α ≈ 1 ≤ c2.
    initial_error_inside
        e0 ∈ Ω1 proved (None without an initial state).
    torque_bound
        Certified |τ_i| bound over Ω1 (with an initial state) or Ω2 [N m], or None.
    ultimate_min_pivot
        Smallest exact pivot of the ultimate-bound proof, or None.
    cross_check
        The simulations and Floquet screens.
    solves
        SDP solves spent.
    """

    box: tuple[tuple[str, float, float], ...]
    vertices: int
    disturbance: tuple[float, float]
    robust_rate: float | None
    robust_rate_min_pivot: float | None
    position_bound: float | None
    heading_bound: float | None
    region_b1: float | None
    region_b2: float | None
    level1: float | None
    level2: float | None
    initial_error_inside: bool | None
    torque_bound: float | None
    ultimate_min_pivot: float | None
    cross_check: CrossCheck | None
    solves: int

    def to_json(self) -> dict[str, Any]:
        """The JSON object of ``analyses.robust`` (SI; the bounds also in mm and degrees)."""
        cc = self.cross_check
        ratio = None
        if cc is not None and self.position_bound is not None and cc.worst_position_error > 0:
            ratio = finite_or_none(self.position_bound / cc.worst_position_error)
        return {
            "box": [{"parameter": n, "lo": lo, "hi": hi} for n, lo, hi in self.box],
            "vertices": self.vertices,
            "disturbance_bound": list(self.disturbance),
            "robust_stability": {
                "certified": self.robust_rate is not None,
                "decay_rate": self.robust_rate,
                "verified": "exact" if self.robust_rate is not None else "none",
                "min_pivot": self.robust_rate_min_pivot,
            },
            "ultimate_bound": {
                "certified": self.position_bound is not None,
                "position_error": self.position_bound,
                "position_error_mm": None
                if self.position_bound is None
                else 1e3 * self.position_bound,
                "heading_error": self.heading_bound,
                "heading_error_deg": None
                if self.heading_bound is None
                else math.degrees(self.heading_bound),
                "e23_bound_region": self.region_b1,
                "e23_bound_steady": self.region_b2,
                "level_region": self.level1,
                "level_steady": self.level2,
                "initial_error_inside": self.initial_error_inside,
                "certified_peak_wheel_torque": None
                if self.torque_bound is None
                else [self.torque_bound] * 3,
                "verified": "exact" if self.position_bound is not None else "none",
                "min_pivot": self.ultimate_min_pivot,
            },
            "cross_check": None
            if cc is None
            else {
                "robots": cc.robots,
                "worst_simulated_position_error": cc.worst_position_error,
                "worst_simulated_position_error_mm": 1e3 * cc.worst_position_error,
                "worst_simulated_heading_error_deg": math.degrees(cc.worst_heading_error),
                "worst_robot": cc.worst_robot,
                "conservatism_ratio": ratio,
                "min_floquet_rate": cc.min_floquet_rate,
                "unstable_robot": cc.unstable_robot,
                "diverged": cc.diverged,
                "horizon": cc.horizon,
                "steady_window": cc.window,
            },
            "solves": self.solves,
        }


# -------------------------------------------------------------------------------------------
# Vertex pieces
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Piece:
    """One vertex pair: A(θ, s) (float and exact) and, for a disc, its scaled radius."""

    A: FloatArray
    A_exact: fmpq_mat
    radius: Fraction | None


@dataclass(frozen=True, slots=True)
class _Problem:
    """The data every LMI of one analysis shares."""

    spec: Spec
    box: ParameterBox
    thetas: tuple[EffectiveParameters, ...]
    S: VelocitySet
    coupling: Fraction  # g of the nominal model: B = g[ê5, −ê4] of the disc S-procedure

    def robots(self) -> list[RobotParameters]:
        return [t.robot(self.spec.robot) for t in self.thetas]

    def pieces(self, b: Fraction) -> list[_Piece]:
        """Every (θ-vertex, S ⊕ [−b, b]ê3 piece); a disc's radius scaled by g_θ/g (module doc)."""
        points, discs = self.S.pieces((Fraction(1),), b)
        out = []
        for theta, robot in zip(self.thetas, self.robots(), strict=True):
            kappa = (theta.a / theta.d1) / self.coupling
            for p in points:
                out.append(_piece(robot, self.spec, p, None))
            for c, radius in discs:
                out.append(_piece(robot, self.spec, c, kappa * radius))
        return out


def _piece(robot: RobotParameters, spec: Spec, s: Point, radius: Fraction | None) -> _Piece:
    A = error_matrix(robot, spec.gains, np.array([float(x) for x in s]))
    return _Piece(A, rational_matrix(error_matrix_exact(robot, spec.gains, s)), radius)


def _problem(spec: Spec, box: ParameterBox) -> _Problem:
    return _Problem(
        spec,
        box,
        tuple(box.effective_vertices()),
        velocity_set(spec.trajectory),
        spec.robot.a / spec.robot.d1,
    )


# -------------------------------------------------------------------------------------------
# The disturbance bound
# -------------------------------------------------------------------------------------------


def disturbance_bounds(
    spec: Spec, thetas: Sequence[EffectiveParameters]
) -> tuple[Fraction, Fraction]:
    """Rigorous (δ_xy, δ_z) with ‖d_xy(t)‖ ≤ δ_xy and |d_z(t)| ≤ δ_z for every t and robot.

    d = D′⁻¹w (module docstring) is affine in (p1, g, p3); ‖d_xy‖² is convex in θ, so the
    vertices bound it; at each vertex sup_t ‖d_xy‖² comes from ball-arithmetic branch and bound
    (0.1 % is all a bound needs).  d_z = (p3 d̂3 − 1)φ̈* gives δ_z = max|p3 d̂3 − 1|·sup|φ̈*|.
    Exactly 0 when every vertex is the nominal model.
    """
    ref = spec.trajectory
    d1h, ah, d3h = spec.robot.d1, spec.robot.a, spec.robot.d3
    cover = ref.time_cover()
    xy = Fraction(0)
    seen: set[tuple[Fraction, Fraction]] = set()
    for th in thetas:
        p1, g, _ = th.coordinates
        c1, c2 = p1 * d1h - 1, p1 * ah - g
        if (c1, c2) in seen or (c1 == 0 and c2 == 0):
            continue
        seen.add((c1, c2))
        b1, b2 = arb_from_fraction(c1), arb_from_fraction(c2)

        def sq(t: arb, b1: arb = b1, b2: arb = b2) -> arb:
            v, acc = ref.velocity_ball(t), ref.acceleration_ball(t)
            fx = b1 * acc[0] + b2 * v[2] * v[1]
            fy = b1 * acc[1] - b2 * v[2] * v[0]
            return fx * fx + fy * fy

        xy = max(xy, rigorous_sup(sq, cover=cover, rtol=1e-3, max_boxes=_SUP_BOXES))
    factors = [abs(th.coordinates[2] * d3h - 1) for th in thetas]
    z = Fraction(0)
    if max(factors) > 0:
        sup = rigorous_sup(
            lambda t: abs(ref.acceleration_ball(t)[2]), cover=cover, rtol=1e-3, max_boxes=_SUP_BOXES
        )
        z = max(factors) * max(sup, Fraction(0))
    xy_up = sqrt_upper(xy) if xy > 0 else Fraction(0)
    return xy_up, z


# -------------------------------------------------------------------------------------------
# Exact verification
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Decrease:
    """A decrease certificate: P, its rate, disturbance multipliers, disc multipliers, E."""

    P: fmpq_mat
    alpha: Fraction
    mu: tuple[Fraction, ...]  # one per disturbance channel group (xy, z), present ones only
    lam: tuple[Fraction, ...]  # one per disc piece, in piece order
    E: tuple[tuple[int, Fraction, int], ...]  # (state row, coefficient, group) per column
    b: Fraction
    tau: Fraction = Fraction(0)  # S-procedure multiplier of the heading set (cascade)
    Pz: fmpq_mat | None = None  # its matrix, embedded 6×6 in the coordinates of P


def _E_columns(
    delta: tuple[Fraction, Fraction], scale: Fraction
) -> tuple[tuple[int, Fraction, int], ...]:
    """Columns of E (state row, δ/scale, multiplier group); channels with δ = 0 are dropped."""
    cols: list[tuple[int, Fraction, int]] = []
    group = 0
    if delta[0] > 0:
        cols += [(3, delta[0] / scale, group), (4, delta[0] / scale, group)]
        group += 1
    if delta[1] > 0:
        cols.append((5, delta[1] / scale, group))
    return tuple(cols)


def verify_decrease(problem: _Problem, cert: _Decrease) -> tuple[bool, str, Fraction]:
    """Prove every vertex pair's decrease LMI exactly; (ok, failing condition, min pivot).

    Point pieces: −[[AᵀP + PA + αP, PE], [EᵀP, −M]] ≻ 0 (with no disturbance columns this is
    −(AᵀP + PA + αP) ≻ 0).  Disc pieces: the S-procedure block with [ê5, −ê4]·g and the scaled
    radius, λ > 0.  Every A is rebuilt exactly from the spec's decimals and the box's vertices;
    every multiplier must be > 0.
    """
    P = cert.P
    proof = prove_positive_definite(P)
    if not proof.positive_definite:
        return False, "P is not positive definite", proof.min_pivot
    if any(m <= 0 for m in cert.mu) or any(lam <= 0 for lam in cert.lam) or cert.tau < 0:
        return False, "a multiplier is not positive", Fraction(0)
    pieces = problem.pieces(cert.b)
    n_disc = sum(1 for p in pieces if p.radius is not None)
    if n_disc != len(cert.lam):
        return False, f"{len(cert.lam)} disc multipliers for {n_disc} discs", Fraction(0)
    g = to_fmpq(problem.coupling)
    alpha = to_fmpq(cert.alpha)
    nd = len(cert.E)
    min_pivot = proof.min_pivot
    k = 0
    for piece in pieces:
        A = piece.A_exact
        top = A.transpose() * P + P * A + alpha * P
        if cert.Pz is not None:
            top -= to_fmpq(cert.tau) * cert.Pz
        extra = 0 if piece.radius is None else 2
        n = 6 + extra + nd
        block = fmpq_mat(n, n)
        for i in range(6):
            for j in range(6):
                block[i, j] = -top[i, j]
        if piece.radius is not None:
            lam = to_fmpq(cert.lam[k])
            k += 1
            block[5, 5] -= lam * to_fmpq(piece.radius) ** 2
            # −PB with B = g[ê5, −ê4]: column 0 is g·P[:, 4], column 1 is −g·P[:, 3].
            for i in range(6):
                block[i, 6] = block[6, i] = -g * P[i, 4]
                block[i, 7] = block[7, i] = g * P[i, 3]
            block[6, 6] = block[7, 7] = lam
        for c, (row, coef, group) in enumerate(cert.E):
            col = 6 + extra + c
            q = to_fmpq(coef)
            for i in range(6):
                block[i, col] = block[col, i] = -q * P[i, row]
            block[col, col] = to_fmpq(cert.mu[group])
        pr = prove_positive_definite(block)
        if not pr.positive_definite:
            return False, "a vertex decrease condition fails", pr.min_pivot
        min_pivot = min(min_pivot, pr.min_pivot)
    return True, "", min_pivot


def _quad_upper(P: fmpq_mat, box: Sequence[tuple[Fraction, Fraction]], scale: Fraction) -> Fraction:
    """Rigorous upper bound of (e/scale)ᵀP(e/scale) over a box of e (ball arithmetic)."""
    s = arb_from_fraction(scale)
    balls = [arb_from_fraction(lo).union(arb_from_fraction(hi)) / s for lo, hi in box]
    total = arb(0)
    for i in range(6):
        for j in range(6):
            total += arb(P[i, j]) * balls[i] * balls[j]
    return arb_bounds(total)[1]


def _lambda_max_upper(M: fmpq_mat) -> Fraction | None:
    """A proved rational upper bound of λmax of a small symmetric rational matrix, or None."""
    n = M.nrows()
    lam = float(np.linalg.eigvalsh(float_matrix(M))[-1])
    up = -rational_lower_bound(-lam, relative=1e-7, absolute=1e-30)
    shifted = fmpq_mat(n, n)
    for i in range(n):
        for j in range(n):
            shifted[i, j] = (to_fmpq(up) if i == j else 0) - M[i, j]
    return up if prove_positive_definite(shifted).positive_definite else None


# -------------------------------------------------------------------------------------------
# LMI problems (Clarabel through the conic assembly of _sdp)
# -------------------------------------------------------------------------------------------


def _unit(n: int, i: int, c: float = 1.0) -> FloatArray:
    v = np.zeros((1, n))
    v[0, i] = c
    return v


def _add_decrease(
    prob: _sdp.ConicLmiProblem,
    P: int,
    mus: Sequence[int],
    pieces: Sequence[_Piece],
    alpha: float,
    E: Sequence[tuple[int, Fraction, int]],
    coupling: float,
    tau: tuple[int, FloatArray] | None = None,
) -> list[int]:
    """Add every piece's decrease LMI (module docstring); returns the discs' λ variables.

    ``tau`` = (variable, L) adds +τ·LLᵀ to the negated top-left block (−τP_z of the cascade,
    P_z = LLᵀ embedded 6×6).
    """
    lams = []
    nd = len(E)
    for piece in pieces:
        extra = 0 if piece.radius is None else 2
        n = 6 + extra + nd
        U = np.zeros((6, n))
        U[:, :6] = piece.A + 0.5 * alpha * np.eye(6)
        if piece.radius is not None:
            U[4, 6] = coupling
            U[3, 7] = -coupling
        for c, (row, coef, _) in enumerate(E):
            U[row, 6 + extra + c] = float(coef)
        W = np.zeros((6, n))
        W[:, :6] = np.eye(6)
        const = np.zeros((n, n))
        const[:6, :6] = -MARGIN * np.eye(6)
        terms: list[tuple[int, FloatArray, FloatArray]] = [(P, -U, W)]
        if piece.radius is not None:
            lam = prob.matrix(1)
            lams.append(lam)
            r2 = float(piece.radius) ** 2
            terms += [
                (lam, _unit(n, 5, -0.5 * r2), _unit(n, 5)),
                (lam, _unit(n, 6, 0.5), _unit(n, 6)),
                (lam, _unit(n, 7, 0.5), _unit(n, 7)),
            ]
        for c, (_, _, group) in enumerate(E):
            col = 6 + extra + c
            terms.append((mus[group], _unit(n, col, 0.5), _unit(n, col)))
        if tau is not None:
            for k in range(tau[1].shape[1]):
                vec = np.zeros((1, n))
                vec[0, :6] = tau[1][:, k]
                terms.append((tau[0], 0.5 * vec, vec))
        prob.lmi(const, terms)
    for lam in lams:
        prob.lmi(np.zeros((1, 1)), [(lam, np.array([[0.5]]), np.array([[1.0]]))])
    return lams


def _solve(prob: _sdp.ConicLmiProblem) -> np.ndarray | None:
    status, x, _ = prob.solve(max_iter=300)
    return x if status == "Solved" and x is not None and np.all(np.isfinite(x)) else None


def _round_decrease(
    prob: _sdp.ConicLmiProblem,
    x: np.ndarray,
    P: int,
    mus: Sequence[int],
    lams: Sequence[int],
    alpha: float,
    E: tuple[tuple[int, Fraction, int], ...],
    b: Fraction,
) -> _Decrease:
    Pq = round_symmetric(prob.value(x, P), _ROUND_BITS)
    mu = tuple(
        round_dyadic(max(float(prob.value(x, m)[0, 0]), 0.0) * _MU_BUMP + 1e-12, _ROUND_BITS)
        for m in mus
    )
    lam = tuple(round_dyadic(float(prob.value(x, v)[0, 0]), _ROUND_BITS) for v in lams)
    return _Decrease(Pq, Fraction(alpha).limit_denominator(1 << 20), mu, lam, E, b)


# -------------------------------------------------------------------------------------------
# robust_stability: the common-P rate over the box's vertices
# -------------------------------------------------------------------------------------------


def _rate_pieces(problem: _Problem) -> _sdp.Pieces:
    """The b = 0 pieces in :mod:`omnicert.analyses._sdp`'s form (discs in piece order)."""
    pieces = problem.pieces(Fraction(0))
    pts = [p for p in pieces if p.radius is None]
    dsc = [p for p in pieces if p.radius is not None]
    g = float(problem.coupling)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    return _sdp.Pieces(
        points=np.array([p.A for p in pts]).reshape(-1, 6, 6),
        discs=np.array([p.A for p in dsc]).reshape(-1, 6, 6),
        radii2=np.array([float(p.radius) ** 2 for p in dsc if p.radius is not None]),
        coupling=B,
    )


def robust_rate(problem: _Problem) -> tuple[Fraction, Fraction, int] | str:
    """Largest grid α with a proved common P at every vertex pair: (α, min pivot, solves).

    The search is :mod:`omnicert.analyses.lmi`'s local-rate search (grid α_ub·j/2¹⁰, α_ub the
    slowest vertex matrix's rate, bisection, a few back-off steps when the exact proof fails)
    over the box's vertices as well, so a zero-width box gives the nominal local rate.
    """
    sdp_pieces = _rate_pieces(problem)
    mats = np.concatenate([sdp_pieces.points, sdp_pieces.discs])
    ub = float(min(-np.max(np.linalg.eigvals(A).real) for A in mats))
    if ub <= RATE_FLOOR:
        return f"a vertex robot's frozen system decays at only {ub:.4g} 1/s"
    solves = 0
    cache: dict[int, _sdp.SolveOutcome] = {}

    def alpha_of(j: int) -> float:
        return max(ub * j / RATE_GRID, RATE_FLOOR)

    def out(j: int) -> _sdp.SolveOutcome:
        nonlocal solves
        if j not in cache:
            solves += 1
            cache[j] = _sdp.solve_rate(sdp_pieces, alpha_of(j))
        return cache[j]

    if not out(0).ok:
        return f"no common P over the box at any positive rate ({out(0).message})"
    lo, hi = 0, RATE_GRID
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if out(mid).ok else (lo, mid)
    # Back off as lmi.py does (5 steps), then geometrically: near α_ub the solution is badly
    # conditioned (its exact proof failed for a dozen steps, 1 % of α_ub, on the lemniscate).
    for j in sorted({max(lo - d, 0) for d in (0, 1, 2, 3, 4, 5, 8, 16, 32, 64)}, reverse=True):
        o = out(j)
        if not o.ok or o.P is None or o.multipliers is None:
            continue
        # The discs' λ come in piece order, the order verify_decrease walks them in.
        lam = tuple(round_dyadic(float(m), _ROUND_BITS) for m in o.multipliers)
        # The proved rate is the 40-bit dyadic below the grid rate, as lmi.py's _prove claims.
        alpha = 2 * dyadic_floor(alpha_of(j))
        cert = _Decrease(round_symmetric(o.P, _ROUND_BITS), alpha, (), lam, (), Fraction(0))
        ok, _, pivot = verify_decrease(problem, cert)
        if ok:
            return alpha / 2, pivot, solves
    return "exact re-verification failed at every grid rate tried"


# -------------------------------------------------------------------------------------------
# ultimate_bound: two invariant-ellipsoid stages
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Ultimate:
    position: Fraction  # bound on ‖(e11, e12)‖ [m]
    heading: Fraction  # bound on |e13| [rad]
    b1: Fraction | None
    b2: Fraction
    level1: Fraction | None
    level2: Fraction
    Q: fmpq_mat | None  # Ω1 = {eᵀQe ≤ 1} in physical units
    P: fmpq_mat  # Ω∞ = {(e/σ)ᵀP(e/σ) ≤ 1}
    scale: Fraction  # σ
    min_pivot: Fraction


def _torque_budget(spec: Spec) -> tuple[FloatArray, float] | None:
    """(S M, τ²) with τ = (limit − feed-forward)/√2 less 0.1 %, or None without a limit.

    The law's torque does not depend on the real robot (it is computed from the nominal model
    and the measured state), so the nominal budget of :mod:`omnicert.torque_bound` applies.
    """
    if spec.limits is None:
        return None
    room = float(spec.limits.wheel_torque) - feedforward_torque(
        spec, Fraction(1), feedforward_sup(spec)
    )
    tau = max(room, 0.0) * 0.999 / math.sqrt(2.0)
    return torque_scaling(spec), tau * tau


def _stage1(
    problem: _Problem,
    delta: tuple[Fraction, Fraction],
    e0: FloatArray,
    box0: list[tuple[Fraction, Fraction]],
    alpha: float,
    b: Fraction,
) -> tuple[_Decrease, Fraction, Fraction] | None:
    """Ω1 = {eᵀQe ≤ 1} ∋ e0, ⊂ {|e23| ≤ b}, min ρ1 (physical units); proved, or None."""
    E = _E_columns(delta, Fraction(1))
    prob = _sdp.ConicLmiProblem.empty()
    Q = prob.matrix(6)
    groups = sorted({g for _, _, g in E})
    mus = [prob.matrix(1) for _ in groups]
    pieces = problem.pieces(b)
    lams = _add_decrease(prob, Q, mus, pieces, alpha, E, float(problem.coupling))
    for m in mus:
        prob.minimise_trace(m, 1.0)
        prob.lmi(np.zeros((1, 1)), [(m, np.array([[0.5]]), np.array([[1.0]]))])
    if not mus:
        prob.minimise_trace(Q, 1e-6)
    # e0ᵀQe0 ≤ 1 − 10⁻⁶ (room for rounding) and (Q⁻¹)₆₆ ≤ b².
    v = e0.reshape(6, 1)
    prob.lmi(np.array([[1.0 - 1e-6]]), [(Q, -v / np.sqrt(2.0), v / np.sqrt(2.0))])
    const = np.zeros((7, 7))
    const[5, 6] = const[6, 5] = 1.0
    const[6, 6] = float(b) ** 2
    W = np.zeros((6, 7))
    W[:, :6] = np.eye(6)
    prob.lmi(const, [(Q, 0.5 * W, W)])
    budget = _torque_budget(problem.spec)
    if budget is not None:
        # Wheel torques over Ω1: S M Q⁻¹ Mᵀ S ⪯ τ²I (the budget of omnicert.torque_bound); the
        # bound itself is proved afterwards by certified_torque_bound.
        SM, tau2 = budget
        const = np.zeros((9, 9))
        const[6:, :6] = SM
        const[:6, 6:] = SM.T
        const[6:, 6:] = tau2 * np.eye(3)
        W9 = np.zeros((6, 9))
        W9[:, :6] = np.eye(6)
        prob.lmi(const, [(Q, 0.5 * W9, W9)])
    x = _solve(prob)
    if x is None:
        return None
    cert = _round_decrease(prob, x, Q, mus, lams, alpha, E, b)
    ok, _, pivot = verify_decrease(problem, cert)
    if not ok:
        return None
    Qinv66 = to_fraction(cert.P.inv()[5, 5])
    if Qinv66 > b * b or _quad_upper(cert.P, box0, Fraction(1)) > 1:
        return None
    # E's columns carry δ, so each group's ‖d̃‖ ≤ 1 and ρ1 = Σμ/α.
    rho = sum(cert.mu, Fraction(0)) / cert.alpha
    if rho >= 1:
        return None
    return cert, rho, pivot


def _stage2(
    problem: _Problem,
    delta: tuple[Fraction, Fraction],
    alpha: float,
    b: Fraction,
    scale: Fraction,
    outer: tuple[fmpq_mat, Fraction] | None,
    c2_guess: float = 1.0,
) -> tuple[_Decrease, Fraction, Fraction, Fraction, Fraction] | str:
    """Ω∞ = {ẽᵀPẽ ≤ ρ2}, ẽ = e/σ, min position bound; (cert, c2, t_xy, t_z, pivot) or why not.

    t_xy and t_z bound ‖ẽ_xy‖² and ẽ13² over Ω∞; Ω2 = {ẽᵀPẽ ≤ c2}, c2 ≥ ρ2.

    ``outer`` = (Q, ρ1) of stage 1: then c2 is the least level with c2σ²·Q − ρ1·P ≻ 0.
    """
    E = _E_columns(delta, scale)
    prob = _sdp.ConicLmiProblem.empty()
    P = prob.matrix(6)
    mus = [prob.matrix(1) for _ in sorted({g for _, _, g in E})]
    pieces = problem.pieces(b)
    lams = _add_decrease(prob, P, mus, pieces, alpha, E, float(problem.coupling))
    # ρ2 = Σμ ≤ α (each group's ‖d̃‖ ≤ 1): Ω∞ = {ẽᵀPẽ ≤ 1}.
    prob.lmi(
        np.array([[alpha * (1 - 1e-6)]]),
        [(m, np.array([[-0.5]]), np.array([[1.0]])) for m in mus],
    )
    t = prob.matrix(1)
    const = np.zeros((8, 8))
    const[6, 0] = const[0, 6] = const[7, 1] = const[1, 7] = 1.0
    W = np.zeros((6, 8))
    W[:, :6] = np.eye(6)
    prob.lmi(
        const,
        [(P, 0.5 * W, W), (t, _unit(8, 6, 0.5), _unit(8, 6)), (t, _unit(8, 7, 0.5), _unit(8, 7))],
    )
    # Ω2 ⊂ {|e23| ≤ b} for the expected level c2: c2·σ²(P⁻¹)₆₆ ≤ b² (Schur complement).
    const = np.zeros((7, 7))
    const[5, 6] = const[6, 5] = 1.0
    const[6, 6] = float(b / scale) ** 2 / c2_guess
    W7 = np.zeros((6, 7))
    W7[:, :6] = np.eye(6)
    prob.lmi(const, [(P, 0.5 * W7, W7)])
    prob.minimise_trace(t, 1.0)
    x = _solve(prob)
    if x is None:
        return "the steady-state LMI has no solution"
    cert = _round_decrease(prob, x, P, mus, lams, alpha, E, b)
    # ρ2 = Σμ/α (≈ 1 by the constraint; exact after rounding): Ω∞ = {ẽᵀPẽ ≤ ρ2}.
    rho2 = sum(cert.mu, Fraction(0)) / cert.alpha
    ok, why, pivot = verify_decrease(problem, cert)
    if not ok:
        return f"exact re-verification failed: {why}"
    Pinv = cert.P.inv()
    # Ω2 = {ẽᵀPẽ ≤ c2} = {eᵀ(P/σ²)e ≤ c2} must hold {eᵀQe ≤ ρ1(1+ε)}: ρ1·P ≺ c2σ²·Q.
    c2 = rho2
    if outer is not None:
        Q, rho1 = outer
        s2 = scale * scale
        Qf, Pf = float_matrix(Q), float_matrix(cert.P)
        lam = float(np.max(np.linalg.eigvals(np.linalg.solve(Qf, Pf)).real))
        c2 = max(rho2, Fraction(float(rho1 / s2) * lam * (1 + 1e-6)).limit_denominator(1 << 40))
        M = to_fmpq(c2 * s2) * Q - to_fmpq(rho1) * cert.P
        pr = prove_positive_definite(M)
        if not pr.positive_definite:
            return "Ω2 does not hold the end of stage 1"
    # Ω2 ⊂ {|e23| ≤ b}: c2·σ²(P⁻¹)₆₆ ≤ b².
    if c2 * scale * scale * to_fraction(Pinv[5, 5]) > b * b:
        return f"needs c2 ≥ {float(c2):.17g}"
    sub = fmpq_mat(2, 2, [Pinv[0, 0], Pinv[0, 1], Pinv[1, 0], Pinv[1, 1]])
    t_xy = _lambda_max_upper(sub)
    if t_xy is None:
        return "the position bound could not be proved"
    return cert, c2, rho2 * t_xy, rho2 * to_fraction(Pinv[2, 2]), pivot


def heading_decoupled(spec: Spec) -> bool:
    """Whether rows and columns 3 of K1, K2 and R are diagonal.

    Then the heading channel is linear and autonomous, d3′ë13 + (r3 + k2,3)ė13 + (1 + k1,3)e13 =
    w3, since G(s)'s row 3 is 0.
    """
    return all(
        M[2][j] == 0 and M[j][2] == 0
        for M in (spec.gains.K1, spec.gains.K2, spec.gains.R)
        for j in (0, 1)
    )


@dataclass(frozen=True, slots=True)
class _Heading:
    """Z∞ = {zᵀP_z z ≤ ρ_z′}, z = (e13, e23): entered in finite time, invariant afterwards."""

    Pz: fmpq_mat
    level: Fraction  # ρ_z′ > ρ_z
    e13: Fraction  # bound of |e13| on Z∞ [rad]
    e23: Fraction  # bound of |e23| on Z∞ [rad/s]
    alpha: Fraction
    min_pivot: Fraction


def heading_stage(problem: _Problem, delta_z: Fraction) -> _Heading | None:
    """Invariant ellipsoid of the decoupled heading channel at every p3 vertex, proved exactly.

    ż = A_z(p3)z + (0, d_z), A_z = [[0, 1], [−p3(1 + k1,3), −p3(r3 + k2,3)]], |d_z| ≤ δ_z:
    −[[A_zᵀP_z + P_zA_z + αP_z, P_z e2 δ_z], [·, −μ]] ≻ 0 at each vertex and ρ_z = μ/α; V_z then
    decays to [0, ρ_z] from any start (the channel is linear).  α and the shape are chosen to
    minimise the e23 extent √(ρ_z (P_z⁻¹)₂₂), which is what the planar stage needs.
    """
    d3s = sorted({t.d3 for t in problem.thetas})
    gains = problem.spec.gains
    k1, k2, r = gains.K1[2][2], gains.K2[2][2], gains.R[2][2]
    mats = [((Fraction(0), Fraction(1)), (-(1 + k1) / d3, -(r + k2) / d3)) for d3 in d3s]
    rate = min(-float(np.max(np.linalg.eigvals(np.array(m, dtype=float)).real)) for m in mats)
    best: _Heading | None = None
    for fa in (1.8, 1.4, 1.0, 0.6):
        alpha = fa * rate
        prob = _sdp.ConicLmiProblem.empty()
        Pz = prob.matrix(2)
        mu = prob.matrix(1)
        t = prob.matrix(1)
        for m in mats:
            Af = np.array(m, dtype=float)
            U = np.zeros((2, 3))
            U[:, :2] = Af + 0.5 * alpha * np.eye(2)
            U[1, 2] = float(delta_z)
            W = np.zeros((2, 3))
            W[:, :2] = np.eye(2)
            const = np.zeros((3, 3))
            const[:2, :2] = -MARGIN * np.eye(2)
            prob.lmi(const, [(Pz, -U, W), (mu, _unit(3, 2, 0.5), _unit(3, 2))])
        prob.lmi(np.array([[alpha * (1 - 1e-6)]]), [(mu, np.array([[-0.5]]), np.array([[1.0]]))])
        const = np.zeros((3, 3))
        const[1, 2] = const[2, 1] = 1.0
        W = np.zeros((2, 3))
        W[:, :2] = np.eye(2)
        prob.lmi(const, [(Pz, 0.5 * W, W), (t, _unit(3, 2, 0.5), _unit(3, 2))])
        prob.minimise_trace(t, 1.0)
        x = _solve(prob)
        if x is None:
            continue
        P = round_symmetric(prob.value(x, Pz), _ROUND_BITS)
        muq = round_dyadic(float(prob.value(x, mu)[0, 0]) * _MU_BUMP + 1e-12, _ROUND_BITS)
        aq = dyadic_floor(alpha)
        ok = prove_positive_definite(P)
        pivot = ok.min_pivot
        if not ok.positive_definite or muq <= 0:
            continue
        for m in mats:
            A = rational_matrix([list(row) for row in m])
            top = A.transpose() * P + P * A + to_fmpq(aq) * P
            block = fmpq_mat(3, 3)
            for i in range(2):
                for j in range(2):
                    block[i, j] = -top[i, j]
                block[i, 2] = block[2, i] = -to_fmpq(delta_z) * P[i, 1]
            block[2, 2] = to_fmpq(muq)
            pr = prove_positive_definite(block)
            if not pr.positive_definite:
                break
            pivot = min(pivot, pr.min_pivot)
        else:
            level = (muq / aq) * (1 + Fraction(1, 10**6))
            inv = P.inv()
            e13 = sqrt_upper(level * to_fraction(inv[0, 0]))
            e23 = sqrt_upper(level * to_fraction(inv[1, 1]))
            if best is None or e23 < best.e23:
                best = _Heading(P, level, e13, e23, aq, pivot)
    return best


def _stage2_cascade(
    problem: _Problem,
    delta: tuple[Fraction, Fraction],
    alpha: float,
    heading: _Heading,
    scale: Fraction,
) -> tuple[_Decrease, Fraction, Fraction, Fraction] | str:
    """The planar steady state given z ∈ Z∞ (S-procedure term τ(ρ_z′ − V_z), module docstring).

    V̇ + α(V − ρ2) + τ(ρ_z′ − V_z) + Σμ(1 − ‖d̃‖²) ≤ 0 for all e, d, with ρ2 = (Σμ + τρ_z′)/α:
    once z ∈ Z∞ (|e23| ≤ b2 = the heading bound, which is what the pieces assume), V̇ ≤ −α(V − ρ2)
    for every e, so V → [0, ρ2] from anywhere.  Returns (cert, ρ2, t_xy, pivot) or why not.
    """
    # d_z drives ė23, a state of this V too: its column stays (only Z∞ bounds e23 here).
    E = _E_columns(delta, scale)
    prob = _sdp.ConicLmiProblem.empty()
    P = prob.matrix(6)
    mus = [prob.matrix(1) for _ in sorted({g for _, _, g in E})]
    tau = prob.matrix(1)
    # P_z in ẽ = e/σ coordinates: σ²·P_z on (e13, e23), embedded.
    s2 = float(scale) ** 2
    Pz = float_matrix(heading.Pz) * s2
    L2 = np.linalg.cholesky(Pz)
    L6 = np.zeros((6, 2))
    L6[2, :] = L2[0, :]
    L6[5, :] = L2[1, :]
    pieces = problem.pieces(heading.e23)
    lams = _add_decrease(prob, P, mus, pieces, alpha, E, float(problem.coupling), (tau, L6))
    prob.lmi(np.zeros((1, 1)), [(tau, np.array([[0.5]]), np.array([[1.0]]))])
    rho_z = float(heading.level)
    prob.lmi(
        np.array([[alpha * (1 - 1e-6)]]),
        [(m, np.array([[-0.5]]), np.array([[1.0]])) for m in mus]
        + [(tau, np.array([[-0.5 * rho_z]]), np.array([[1.0]]))],
    )
    t = prob.matrix(1)
    const = np.zeros((8, 8))
    const[6, 0] = const[0, 6] = const[7, 1] = const[1, 7] = 1.0
    W = np.zeros((6, 8))
    W[:, :6] = np.eye(6)
    prob.lmi(
        const,
        [(P, 0.5 * W, W), (t, _unit(8, 6, 0.5), _unit(8, 6)), (t, _unit(8, 7, 0.5), _unit(8, 7))],
    )
    prob.minimise_trace(t, 1.0)
    x = _solve(prob)
    if x is None:
        return "the planar steady-state LMI has no solution"
    base = _round_decrease(prob, x, P, mus, lams, alpha, E, heading.e23)
    tau_q = round_dyadic(max(float(prob.value(x, tau)[0, 0]), 0.0), _ROUND_BITS)
    emb = fmpq_mat(6, 6)
    s2q = to_fmpq(scale * scale)
    for i, a in enumerate((2, 5)):
        for j, b in enumerate((2, 5)):
            emb[a, b] = s2q * heading.Pz[i, j]
    cert = _Decrease(base.P, base.alpha, base.mu, base.lam, base.E, base.b, tau_q, emb)
    ok, why, pivot = verify_decrease(problem, cert)
    if not ok:
        return f"exact re-verification failed: {why}"
    rho2 = (sum(cert.mu, Fraction(0)) + tau_q * heading.level) / cert.alpha
    Pinv = cert.P.inv()
    sub = fmpq_mat(2, 2, [Pinv[0, 0], Pinv[0, 1], Pinv[1, 0], Pinv[1, 1]])
    t_xy = _lambda_max_upper(sub)
    if t_xy is None:
        return "the position bound could not be proved"
    return cert, rho2, rho2 * t_xy, pivot


def ultimate_bound(
    problem: _Problem, delta: tuple[Fraction, Fraction], rate: float
) -> tuple[_Ultimate | None, str, int]:
    """The two stages (module docstring): the best proved bound, or the reason; and solves."""
    spec = problem.spec
    solves = 0
    e0 = spec.initial_error()
    outer: tuple[fmpq_mat, Fraction] | None = None
    b1: Fraction | None = None
    min_pivot: Fraction | None = None
    if e0 is not None and float(np.linalg.norm(e0)) > 0:
        box0 = spec.initial_error_enclosure()
        assert box0 is not None
        found = None
        for fb in _STAGE1_B:
            b = Fraction(fb * Fraction(abs(float(e0[5]))) + Fraction(1, 100)).limit_denominator(
                1 << 30
            )
            for fa in _STAGE1_RATES:
                solves += 1
                found = _stage1(problem, delta, e0, box0, fa * rate, b)
                if found is not None:
                    b1 = b
                    break
            if found is not None:
                break
        if found is None:
            return None, "no invariant region holds the initial error (stage 1)", solves
        outer = (found[0].P, found[1])
        min_pivot = found[2]
    if delta[0] == 0 and delta[1] == 0:
        # No disturbance: every trajectory from Ω1 converges to 0 (stage 1 with ρ1 = 0).
        if outer is None:
            return None, "no disturbance and no initial state: the nominal analyses apply", solves
        return (
            _Ultimate(
                Fraction(0),
                Fraction(0),
                b1,
                Fraction(0),
                Fraction(0),
                Fraction(0),
                outer[0],
                outer[0],
                Fraction(1),
                min_pivot or Fraction(0),
            ),
            "",
            solves,
        )
    scale = max(delta)
    best: _Ultimate | None = None
    why = "no steady-state certificate"
    if delta[1] > 0 and heading_decoupled(spec):
        # The cascade (heading channel first) needs no region: it is global (module docstring).
        heading = heading_stage(problem, delta[1])
        solves += 4
        if heading is None:
            return None, "no invariant ellipsoid of the heading channel", solves
        for fa in _CASCADE_RATES:
            solves += 1
            cres = _stage2_cascade(problem, delta, fa * rate, heading, scale)
            if isinstance(cres, str):
                why = cres
                continue
            cert, rho2, t_xy, pivot = cres
            pos = scale * sqrt_upper(t_xy)
            if best is None or pos < best.position:
                mp = min(pivot, heading.min_pivot)
                if min_pivot is not None:
                    mp = min(mp, min_pivot)
                best = _Ultimate(
                    pos,
                    heading.e13,
                    b1,
                    heading.e23,
                    outer[1] if outer else None,
                    rho2,
                    outer[0] if outer else None,
                    cert.P,
                    scale,
                    mp,
                )
        return (best, "", solves) if best is not None else (None, why, solves)
    b_start = Fraction(1, 1000)
    if outer is not None:
        # The e23 extent of {V1 ≤ ρ1} is √(ρ1 (Q⁻¹)₆₆): Ω2 must reach past it.
        Q, rho1 = outer
        ext = math.sqrt(float(rho1) * float(to_fraction(Q.inv()[5, 5])))
        b_start = max(b_start, Fraction(2 * ext).limit_denominator(1 << 30))
    for fa in _STAGE2_RATES:
        b, c2_guess = b_start, 1.0
        for _ in range(_STAGE2_TRIES):
            solves += 1
            res = _stage2(problem, delta, fa * rate, b, scale, outer, c2_guess)
            if isinstance(res, str):
                why = res
                if res.startswith("needs c2 ≥ "):
                    c2_guess = 1.01 * float(res.split("≥ ")[1])
                else:
                    # Infeasible or unproved: a wider e23 interval makes the region easier to
                    # fit, the vertex conditions harder; double it.
                    b = 2 * b
                continue
            cert, c2, t_xy, t_z, pivot = res
            pos = scale * sqrt_upper(t_xy)
            head = scale * sqrt_upper(t_z)
            if best is None or pos < best.position:
                mp = pivot if min_pivot is None else min(min_pivot, pivot)
                best = _Ultimate(
                    pos,
                    head,
                    b1,
                    b,
                    outer[1] if outer else None,
                    c2,
                    outer[0] if outer else None,
                    cert.P,
                    scale,
                    mp,
                )
            break
    if best is None:
        return None, why, solves
    return best, "", solves


# -------------------------------------------------------------------------------------------
# Cross-checks: vectorised RK4 of the error dynamics and of the monodromy
# -------------------------------------------------------------------------------------------


def _effective_arrays(
    spec: Spec, robots: Sequence[RobotParameters]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(d1′, a′, d3′) of each robot, as floats (shape (n,))."""
    eff = [effective_parameters(r, spec.robot) for r in robots]
    return (
        np.array([float(e.d1) for e in eff]),
        np.array([float(e.a) for e in eff]),
        np.array([float(e.d3) for e in eff]),
    )


def _rk4_step_size(spec: Spec, d1: FloatArray, a: FloatArray, d3: FloatArray) -> float:
    """H with h·max|λ(A)| ≤ 0.2 over the robots at the reference's fastest velocity [s]."""
    ref = spec.trajectory
    period = ref.period or 10.0
    t = ref.start_time + np.linspace(0.0, period, 17)
    v = ref.sample(t).velocity
    K1, K2, R = spec.gains.as_float()
    top = 0.0
    for i in range(len(d1)):
        Dinv = np.diag(1.0 / np.array([d1[i], d1[i], d3[i]]))
        for s in v:
            A = np.zeros((6, 6))
            A[:3, 3:] = np.eye(3)
            A[3:, :3] = -Dinv @ (np.eye(3) + K1)
            A[3:, 3:] = -Dinv @ (R + K2 - a[i] * matrix_G(s))
            top = max(top, float(np.abs(np.linalg.eigvals(A)).max()))
    return min(0.05, 0.2 / max(top, 1e-9))


def simulate_mismatch(
    spec: Spec, robots: Sequence[RobotParameters], duration: float, e0: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """Integrate the exact mismatch error dynamics of every robot at once (RK4, fixed step).

    D′ė2 = −(I + K1)e1 − (R + K2 − a′G(x2* + e23ê3))e2 + w (module docstring; the same closed
    loop as model (4) under law (29), tests/test_mismatch_symbolic.py).

    Returns
    -------
    times, errors
        Times [s] of shape (m,) and errors of shape (m, n, 6) [SI].
    """
    d1, a, d3 = _effective_arrays(spec, robots)
    n = len(robots)
    h = _rk4_step_size(spec, d1, a, d3)
    steps = max(1, math.ceil(duration / h))
    h = duration / steps
    ref = spec.trajectory
    t0 = ref.start_time
    grid = t0 + h * np.arange(2 * steps + 1) / 2.0
    sample = ref.sample(grid)
    vel, acc = sample.velocity, sample.acceleration
    K1, K2, R = spec.gains.as_float()
    Kp = np.eye(3) + K1
    Kd = R + K2
    d1h, ah, d3h = float(spec.robot.d1), float(spec.robot.a), float(spec.robot.d3)
    # State as rows (e11, e12, e13, e21, e22, e23) × robots; w precomputed on the grid:
    # w = (D̂ − D′)ẍ2* + (â − a′)φ̇*(ẏ*, −ẋ*, 0), divided by D′.
    wx = ((d1h - d1)[None] * acc[:, :1] + (ah - a)[None] * (vel[:, 2] * vel[:, 1])[:, None]) / d1
    wy = ((d1h - d1)[None] * acc[:, 1:2] - (ah - a)[None] * (vel[:, 2] * vel[:, 0])[:, None]) / d1
    wz = ((d3h - d3)[None] * acc[:, 2:3]) / d3
    g1, g3 = a / d1, 1.0 / d3
    inv_rows = (1.0 / d1, 1.0 / d1, 1.0 / d3)

    def rhs(k: int, e: FloatArray) -> FloatArray:
        v = vel[k]
        e1, e2 = e[:3], e[3:]
        force = -(Kp @ e1) - (Kd @ e2)
        # a′G(s)e2 with s = x2* + e23ê3: a′(−s3e22 − s2e23, s3e21 + s1e23, 0).
        s3 = v[2] + e2[2]
        out = np.empty_like(e)
        out[:3] = e2
        out[3] = force[0] * inv_rows[0] + g1 * (-s3 * e2[1] - v[1] * e2[2]) + wx[k]
        out[4] = force[1] * inv_rows[1] + g1 * (s3 * e2[0] + v[0] * e2[2]) + wy[k]
        out[5] = force[2] * g3 + wz[k]
        return out

    e = np.zeros((6, n)) if e0 is None else np.tile(np.asarray(e0, float)[:, None], (1, n))
    out = np.empty((steps + 1, n, 6))
    out[0] = e.T
    for i in range(steps):
        k = 2 * i
        k1 = rhs(k, e)
        k2 = rhs(k + 1, e + 0.5 * h * k1)
        k3 = rhs(k + 1, e + 0.5 * h * k2)
        k4 = rhs(k + 2, e + h * k3)
        e = e + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i + 1] = e.T
    return np.asarray(grid[::2], dtype=float), out


def floquet_screen(spec: Spec, robots: Sequence[RobotParameters]) -> FloatArray | None:
    """Linearised Floquet rate of every robot at once (RK4 monodromy) [1/s], or None (aperiodic).

    A screen: an unstable result is confirmed by :func:`omnicert.analyses.linearised.floquet`.
    """
    ref = spec.trajectory
    period = ref.period
    if period is None:
        return None
    d1, a, d3 = _effective_arrays(spec, robots)
    n = len(robots)
    h = _rk4_step_size(spec, d1, a, d3)
    steps = max(8, math.ceil(period / h))
    h = period / steps
    grid = ref.start_time + h * np.arange(2 * steps + 1) / 2.0
    vel = ref.sample(grid).velocity
    K1, K2, R = spec.gains.as_float()
    inv = np.stack([1.0 / d1, 1.0 / d1, 1.0 / d3], axis=1)
    base = np.zeros((n, 6, 6))
    base[:, :3, 3:] = np.eye(3)
    base[:, 3:, :3] = -(np.eye(3) + K1)[None] * inv[:, :, None]
    damp = -(R + K2)[None] * inv[:, :, None]
    Gs = matrix_G(vel)  # (m, 3, 3)

    def A(k: int) -> FloatArray:
        out = base.copy()
        out[:, 3:, 3:] = damp + (a[:, None, None] * Gs[k][None]) * inv[:, :, None]
        return out

    Phi = np.tile(np.eye(6), (n, 1, 1))
    log_scale = np.zeros(n)
    for i in range(steps):
        k = 2 * i
        A0, Am, A1 = A(k), A(k + 1), A(k + 2)
        k1 = A0 @ Phi
        k2 = Am @ (Phi + 0.5 * h * k1)
        k3 = Am @ (Phi + 0.5 * h * k2)
        k4 = A1 @ (Phi + h * k3)
        Phi = Phi + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        norms = np.linalg.norm(Phi, axis=(1, 2))
        Phi = Phi / norms[:, None, None]
        log_scale += np.log(norms)
    mult = np.abs(np.linalg.eigvals(Phi)).max(axis=1)
    with np.errstate(divide="ignore"):
        return np.asarray(-(np.log(mult) + log_scale) / period, dtype=float)


def _params(robot: RobotParameters, box: ParameterBox) -> dict[str, float]:
    return {n: float(getattr(robot, n)) for n, _, _ in box.intervals}


def _horizon(spec: Spec, rate: float | None) -> tuple[float, float]:
    ref = spec.trajectory
    window = ref.period if ref.period is not None else 10.0
    settle = _SETTLE_DECADES * math.log(10.0) / rate if rate and rate > 0 else 120.0
    extra = 0.0 if ref.moving_end is None else max(0.0, ref.moving_end - ref.start_time)
    horizon = min(_HORIZON_CAP, max(settle + window, 3 * window) + extra)
    return horizon, window


def cross_check(
    spec: Spec, box: ParameterBox, samples: int = SAMPLES, seed: int = SEED
) -> CrossCheck:
    """Floquet screen and simulations at the box's corners and ``samples`` seeded robots."""
    from omnicert.analyses.linearised import floquet, linearised_rate

    robots = box.corners() + box.samples(samples, seed)
    rates = floquet_screen(spec, robots)
    unstable = None
    min_rate: float | None = None
    if rates is not None:
        min_rate = float(np.min(rates))
        worst = int(np.argmin(rates))
        if rates[worst] < -_SCREEN_TOL:
            eff = effective_parameters(robots[worst], spec.robot).robot(spec.robot)
            confirmed = floquet(eff, spec.gains, spec.trajectory).decay_rate
            min_rate = confirmed
            if confirmed < 0:
                unstable = _params(robots[worst], box)
    else:
        values = []
        for r in box.corners():
            eff = effective_parameters(r, spec.robot).robot(spec.robot)
            values.append(
                linearised_rate(eff, spec.gains, spec.trajectory, error_estimate=False).decay_rate
            )
        min_rate = min(values)
        if min_rate < 0:
            unstable = _params(box.corners()[int(np.argmin(values))], box)
    horizon, window = _horizon(spec, min_rate if min_rate and min_rate > 0 else None)
    e0 = spec.initial_error()
    times, errors = simulate_mismatch(spec, robots, horizon, e0)
    norm0 = 0.0 if e0 is None else float(np.linalg.norm(e0))
    diverged = bool(
        not np.all(np.isfinite(errors))
        or np.nanmax(np.linalg.norm(errors, axis=2)) > 1e3 * max(1.0, norm0)
    )
    tail = times >= times[-1] - window
    pos = np.linalg.norm(errors[tail][:, :, :2], axis=2).max(axis=0)
    head = np.abs(errors[tail][:, :, 2]).max(axis=0)
    k = int(np.nanargmax(pos))
    return CrossCheck(
        robots=len(robots),
        worst_position_error=float(np.nanmax(pos)),
        worst_heading_error=float(np.nanmax(head)),
        worst_robot=_params(robots[k], box),
        min_floquet_rate=finite_or_none(min_rate),
        unstable_robot=unstable,
        diverged=diverged,
        horizon=float(horizon),
        window=float(window),
    )


# -------------------------------------------------------------------------------------------
# The analysis
# -------------------------------------------------------------------------------------------


def _heading_deg_upper(rad: Fraction) -> Fraction:
    """A rational upper bound of rad·180/π [deg] (rigorous)."""
    return arb_bounds(arb_from_fraction(rad) * 180 / arb.pi())[1]


def analyse(spec: Spec, ctx: Any = None) -> AnalysisResult:
    """The robust analysis (module docstring); skipped without ``plant:``."""
    del ctx  # its Floquet screen is of the box's robots, not the nominal shared rate
    box = spec.plant
    if box is None:
        return skipped(
            "robust", True, "the spec has no plant: section (the robot is the model)", ROBUST_KEYS
        )
    t0 = time.perf_counter()
    problem = _problem(spec, box)
    delta = disturbance_bounds(spec, problem.thetas)
    rate = robust_rate(problem)
    solves = 0
    reasons: list[str] = []
    ult: _Ultimate | None = None
    rate_value: Fraction | None = None
    rate_pivot: Fraction | None = None
    if isinstance(rate, str):
        reasons.append(f"robust stability not proved: {rate}")
    else:
        rate_value, rate_pivot, solves = rate
        ult, why, n = ultimate_bound(problem, delta, float(rate_value))
        solves += n
        if ult is None:
            reasons.append(f"ultimate bound not proved: {why}")
    torque: Fraction | None = None
    if ult is not None and spec.limits is not None:
        if ult.Q is not None and spec.initial_state is not None:
            torque = certified_torque_bound(spec, ult.Q, Fraction(1))
        else:
            s2 = ult.scale * ult.scale
            torque = certified_torque_bound(spec, ult.P * to_fmpq(1 / s2), ult.level2)
    cc = cross_check(spec, box)
    record = RobustRecord(
        box=tuple((n, float(lo), float(hi)) for n, lo, hi in box.intervals),
        vertices=len(problem.thetas),
        disturbance=(float(delta[0]), float(delta[1])),
        robust_rate=None if rate_value is None else float(rate_value),
        robust_rate_min_pivot=None if rate_pivot is None else float(rate_pivot),
        position_bound=None if ult is None else float(ult.position),
        heading_bound=None if ult is None else float(ult.heading),
        region_b1=None if ult is None or ult.b1 is None else float(ult.b1),
        region_b2=None if ult is None else float(ult.b2),
        level1=None if ult is None or ult.level1 is None else float(ult.level1),
        level2=None if ult is None else float(ult.level2),
        initial_error_inside=None if ult is None or spec.initial_state is None else True,
        torque_bound=None if torque is None else float(torque),
        ultimate_min_pivot=None if ult is None else float(ult.min_pivot),
        cross_check=cc,
        solves=solves,
    )
    req = spec.requirements
    refuted: list[str] = []
    if cc.unstable_robot is not None:
        refuted.append(f"the linearisation of the robot {cc.unstable_robot} is unstable (Floquet)")
    if cc.diverged:
        refuted.append("a simulated robot of the box diverges")
    if req.max_tracking_error is not None and cc.worst_position_error > float(
        req.max_tracking_error
    ):
        refuted.append(
            f"a simulated robot's steady-state position error "
            f"{1e3 * cc.worst_position_error:.4g} mm "
            f"exceeds requirements.max_tracking_error {1e3 * float(req.max_tracking_error):g} mm"
        )
    if req.max_heading_error_deg is not None and math.degrees(cc.worst_heading_error) > float(
        req.max_heading_error_deg
    ):
        refuted.append(
            f"a simulated robot's steady-state heading error "
            f"{math.degrees(cc.worst_heading_error):.4g}° "
            f"exceeds requirements.max_heading_error_deg {float(req.max_heading_error_deg):g}°"
        )
    if ult is not None:
        if req.max_tracking_error is not None and ult.position > req.max_tracking_error:
            reasons.append(
                f"certified position bound {1e3 * float(ult.position):.4g} mm exceeds the required "
                f"{1e3 * float(req.max_tracking_error):g} mm"
            )
        if (
            req.max_heading_error_deg is not None
            and _heading_deg_upper(ult.heading) > req.max_heading_error_deg
        ):
            reasons.append(
                f"certified heading bound {math.degrees(float(ult.heading)):.4g}° exceeds the "
                f"required {float(req.max_heading_error_deg):g}°"
            )
        if spec.limits is not None and (torque is None or torque > spec.limits.wheel_torque):
            reasons.append("the certified torque bound exceeds the wheel-torque limit")
        if rate_value is not None and rate_value < req.min_decay_rate:
            reasons.append("the robust rate is below requirements.min_decay_rate")
    json = record.to_json()
    json["seconds"] = time.perf_counter() - t0
    if refuted:
        status, reason = Status.REFUTED, "; ".join(refuted)
    elif reasons or ult is None or rate_value is None:
        status, reason = Status.NOT_CERTIFIED, "; ".join(reasons) or "not proved"
    else:
        status = Status.CERTIFIED
        reason = (
            f"for every robot of the box: linear part exponentially stable at ≥ "
            f"{float(rate_value):.4g} 1/s, steady-state ‖e1,xy‖ ≤ "
            f"{1e3 * float(ult.position):.4g} mm "
            f"and |e13| ≤ {math.degrees(float(ult.heading)):.4g}° (proved exactly)"
        )
    if ult is not None:
        ratio = json["cross_check"]["conservatism_ratio"]
        margin = (
            f"‖e1,xy‖∞ ≤ {1e3 * float(ult.position):.4g} mm (simulated "
            f"{1e3 * cc.worst_position_error:.4g} mm, ratio {ratio:.3g})"
            if ratio is not None
            else f"‖e1,xy‖∞ ≤ {1e3 * float(ult.position):.4g} mm"
        )
    elif rate_value is not None:
        margin = f"robust α = {float(rate_value):.4g} 1/s; no ultimate bound"
    else:
        margin = "not proved"
    return AnalysisResult(
        name="robust",
        sound=True,
        status=status,
        reason=reason,
        margin=margin,
        record=json,
        data={"record": record},
    )
