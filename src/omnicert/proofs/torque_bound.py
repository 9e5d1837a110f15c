"""A certified bound on the wheel torques of law (29) while the error stays in an ellipsoid.

Shared by the sound analyses (the LMI certificates and the corrected closed form) and by
``omnicert verify``: where a torque limit is declared, a certificate must also bound every
wheel torque over its region Ω (docs/verdicts.md#certified); a simulated peak can only refute.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
from flint import arb, fmpq_mat, fmpz

from omnicert.core.spec import Spec
from omnicert.core.trajectory import Circle, rigorous_sup
from omnicert.numeric.exact import prove_positive_definite, rational_lower_bound, rational_matrix
from omnicert.numeric.numbers import arb_bounds, arb_from_fraction, to_fraction

__all__ = [
    "certified_torque_bound",
    "circle_sup_upper",
    "feedforward_sup",
    "feedforward_torque",
    "torque_bound_parts",
    "torque_scaling",
]


#: The last :func:`feedforward_sup`: (robot, reference, value), recognised by identity.  One
#: check asks for the same spec's bound up to three times (the corrected closed form, the common
#: LMI, the periodic torque bound), each a branch and bound of about 0.2 s on a lemniscate.  The
#: objects are held, so their ids cannot be reused meanwhile; the value is a pure function of the
#: two, so a hit returns exactly what a new search would.
_LAST_FEEDFORWARD: tuple[Any, Any, tuple[Fraction, Fraction]] | None = None


def feedforward_sup(spec: Spec) -> tuple[Fraction, Fraction]:
    """Rigorous upper bounds of sup_t ‖(D q̈_d + C(q̇_d)q̇_d)_xy‖ [N] and sup_t |d3 φ̈_d| [N m].

    The feed-forward of (29) (docs/paper-errata.md#controller-29) is D q̈_d + C(q̇_d)q̇_d, with
    C(q̇)q̇ = a φ̇ (ẏ, −ẋ, 0).  A circle's are exact (:func:`_circle_feedforward`); the other
    shapes' come from a branch and bound (:func:`_feedforward_search`).  It depends on the robot
    and the reference only; the last call's result is kept (:data:`_LAST_FEEDFORWARD`).
    """
    global _LAST_FEEDFORWARD
    last = _LAST_FEEDFORWARD  # one read: another thread may replace it
    if last is not None and last[0] is spec.robot and last[1] is spec.trajectory:
        return last[2]
    value = _feedforward_sup(spec)
    _LAST_FEEDFORWARD = (spec.robot, spec.trajectory, value)
    return value


def _feedforward_sup(spec: Spec) -> tuple[Fraction, Fraction]:
    ref = spec.trajectory
    if isinstance(ref, Circle):
        return _circle_feedforward(spec, ref)
    return _feedforward_search(spec)


def _feedforward_search(spec: Spec) -> tuple[Fraction, Fraction]:
    """:func:`feedforward_sup` by a rigorous branch and bound over the reference's time cover."""
    ref = spec.trajectory
    d1 = arb_from_fraction(spec.robot.d1)
    d3 = arb_from_fraction(spec.robot.d3)
    a = arb_from_fraction(spec.robot.a)

    # Both searches start from the same cover: a waypoint spline's acceleration balls (each an
    # exact search over its segments) are computed once per box, a ball (mid, rad) being
    # exactly its key.  The analytic shapes' balls cost less than the key.
    accelerations: dict[tuple[tuple[fmpz, fmpz], tuple[fmpz, fmpz]], tuple[arb, arb, arb]] = {}
    cached = ref.kind == "waypoints"

    def acceleration(t: arb) -> tuple[arb, arb, arb]:
        if not cached:
            return ref.acceleration_ball(t)
        key = (t.mid().man_exp(), t.rad().man_exp())
        if key not in accelerations:
            accelerations[key] = ref.acceleration_ball(t)
        return accelerations[key]

    def xy2(t: arb) -> arb:
        v, acc = ref.velocity_ball(t), acceleration(t)
        fx = d1 * acc[0] + a * v[2] * v[1]
        fy = d1 * acc[1] - a * v[2] * v[0]
        return fx * fx + fy * fy

    def z(t: arb) -> arb:
        return abs(d3 * acceleration(t)[2])

    # A torque bound needs no more than 0.1 % accuracy; the box budget bounds the cost on
    # flat stretches (where no box can be discarded), where the result stays rigorous.
    cover = ref.time_cover()
    xy = rigorous_sup(xy2, cover=cover, rtol=1e-3, max_boxes=1000)
    zz = rigorous_sup(z, cover=cover, rtol=1e-3, max_boxes=1000)
    xy_up = arb_bounds(arb_from_fraction(max(xy, Fraction(0))).sqrt())[1]
    return xy_up, max(zz, Fraction(0))


def _circle_feedforward(spec: Spec, ref: Circle) -> tuple[Fraction, Fraction]:
    """A circle's feed-forward, exactly: (ρ|w|·|a φ̇* − d1 w|, 0).

    With x*(t) = c + ρ(cos u, sin u), u = θ0 + w t, the acceleration is −ρw²(cos u, sin u) and
    (ẏ*, −ẋ*) = ρw(cos u, sin u), so ff_xy = d1 ẍ* + a φ̇*(ẏ*, −ẋ*) = ρw(a φ̇* − d1 w)(cos u, sin u)
    has the constant norm ρ|w|·|a φ̇* − d1 w|, with φ̇* = w for the tangent heading and 0 for a
    constant one; φ̈* = 0 (docs/methods/common-lmi.md#torque-bound).  Both are rational: the
    supremum itself, where the branch and bound of the other shapes over-estimates a circle's
    by about a third (its two terms nearly cancel when a ≈ d1, and interval arithmetic does not
    see the cancellation).
    """
    w = ref.angular_rate
    yaw_rate = w if ref.heading == "tangent" else Fraction(0)
    xy = ref.radius * abs(w) * abs(spec.robot.a * yaw_rate - spec.robot.d1 * w)
    return xy, Fraction(0)


def certified_torque_bound(
    spec: Spec,
    P: fmpq_mat,
    level: Fraction,
    factor: Fraction = Fraction(1),
    feedforward: tuple[Fraction, Fraction] | None = None,
) -> Fraction:
    """Rigorous bound of every |τ_i| while the error stays in Ω = {eᵀPe ≤ c} [N m].

    τ = B⁻¹(φ)[ff(t) − M e] with M = [I + K1, R + K2] (docs/paper-errata.md#controller-29).
    Row i of B⁻¹(φ) = r J1 R(φ) diag(2/3, 2/3, 1/(3L²)) is u_i(φ) = r((2/3)ĉ_i(φ), 1/(3L)) with
    ĉ_i a unit vector turning with φ, whatever the wheel.  Hence, for any heading,

        |u_i·ff| ≤ (2r/3)‖ff_xy‖ + (r/(3L))|ff_z|,
        max_Ω |u_i·M e| = √c·√(u_iᵀQu_i) ≤ √c·√((2r/3)²λM(Q_xy) + 2(2r/3)(r/3L)‖Q_xz‖ + (r/3L)²Q_zz)

    with Q = M P⁻¹ Mᵀ, computed exactly and bounded by ball arithmetic.  The feed-forward scales
    with the square of the speed factor.  The bound holds for each of the three wheels.
    """
    ff, feedback = _torque_parts(spec, P, level, feedforward)
    return arb_bounds(arb_from_fraction(factor * factor) * ff + feedback)[1]


def torque_bound_parts(
    spec: Spec,
    P: fmpq_mat,
    level: Fraction,
    feedforward: tuple[Fraction, Fraction] | None = None,
) -> tuple[Fraction, Fraction]:
    """(F, G) with every |τ_i| over Ω at speed factor k at most k²·F + G [N m].

    The two parts of :func:`certified_torque_bound`, each a rigorous upper bound: F the
    feed-forward's at k = 1 (it scales with k², docs/verdicts.md#speed-margin), G the feedback's
    over Ω (independent of k).  A float search uses them to place the largest factor within a
    limit; only :func:`certified_torque_bound` at that factor is a claim.
    """
    ff, feedback = _torque_parts(spec, P, level, feedforward)
    return arb_bounds(ff)[1], arb_bounds(feedback)[1]


def _torque_parts(
    spec: Spec,
    P: fmpq_mat,
    level: Fraction,
    feedforward: tuple[Fraction, Fraction] | None,
) -> tuple[arb, arb]:
    """The feed-forward part at k = 1 and the feedback part of :func:`certified_torque_bound`."""
    r = arb_from_fraction(spec.robot.wheel_radius)
    L = arb_from_fraction(spec.robot.wheel_distance)
    ff_xy, ff_z = feedforward if feedforward is not None else feedforward_sup(spec)
    K1, K2, R = spec.gains.K1, spec.gains.K2, spec.gains.R
    M = rational_matrix(
        [
            [(1 if i == j else 0) + K1[i][j] for j in range(3)]
            + [R[i][j] + K2[i][j] for j in range(3)]
            for i in range(3)
        ]
    )
    Q = M * P.solve(M.transpose())  # M P⁻¹ Mᵀ, exactly, without the whole inverse
    q = [[arb(Q[i, j]) for j in range(3)] for i in range(3)]
    half_tr = (q[0][0] + q[1][1]) / 2
    # Squares by multiplication (arb's ** is NaN on balls centred at 0, trajectory.py), and
    # sums of squares cut to [0, ∞) before the square root (a ball around 0 reaches below it).
    diff = (q[0][0] - q[1][1]) / 2
    lam_xy = half_tr + (diff * diff + q[0][1] * q[0][1]).nonnegative_part().sqrt()
    xz = (q[0][2] * q[0][2] + q[1][2] * q[1][2]).nonnegative_part().sqrt()
    u_xy, u_z = 2 * r / 3, r / (3 * L)
    quad = u_xy * u_xy * lam_xy + 2 * u_xy * u_z * xz + u_z * u_z * q[2][2]
    # A second bound: uᵀQu = (ĉ, 1)ᵀ W (ĉ, 1) ≤ 2λmax(W) with W = S Q S, S the row scaling;
    # a third, the tightest: the S-procedure bound of (ĉ, 1)ᵀ W (ĉ, 1) over the unit circle of
    # ĉ (what the LMI's torque budget controls, :func:`circle_sup_upper`).  All of them hold.
    W = _scaled(Q, spec)
    lam_w = _lambda_max_upper(W)
    if lam_w is not None:
        quad = quad.min(arb_from_fraction(2 * lam_w))
    circle = circle_sup_upper(W)
    if circle is not None:
        quad = quad.min(arb_from_fraction(circle))
    ff = u_xy * arb_from_fraction(ff_xy) + u_z * arb_from_fraction(ff_z)
    return ff, (arb_from_fraction(level) * quad).nonnegative_part().sqrt()


def _scaled(Q: fmpq_mat, spec: Spec) -> list[list[Fraction]]:
    """W = S Q S with S = diag(2r/3, 2r/3, r/(3L)) (the rows of B⁻¹(φ), exactly)."""
    r, L = spec.robot.wheel_radius, spec.robot.wheel_distance
    s = [2 * r / 3, 2 * r / 3, r / (3 * L)]
    return [[s[i] * to_fraction(Q[i, j]) * s[j] for j in range(3)] for i in range(3)]


def circle_sup_upper(W: list[list[Fraction]]) -> Fraction | None:
    """A proved upper bound γ of max over unit ĉ ∈ R² of (ĉ, 1)ᵀ W (ĉ, 1), or None.

    The S-procedure for the one constraint ‖ĉ‖² = 1: if D = diag(μ, μ, γ − μ) ⪰ W then
    (ĉ, 1)ᵀ W (ĉ, 1) ≤ (ĉ, 1)ᵀ D (ĉ, 1) = μ‖ĉ‖² + γ − μ = γ.  With W = [[W_xy, w], [wᵀ, w_zz]],
    D − W ⪰ 0 holds when μI − W_xy ≻ 0 and γ ≥ μ + w_zz + wᵀ(μI − W_xy)⁻¹w (Schur complement);
    so μ is chosen in floats (the minimiser of that right-hand side, in (λmax(W_xy),
    λmax(W_xy) + ‖w‖]) and rounded up, μI − W_xy ≻ 0 is decided exactly, and γ is the exact value
    of the right-hand side.  For one quadratic constraint the S-procedure is lossless, so γ is
    the maximum up to the rounding of μ.
    """
    Wxy = np.array([[float(W[i][j]) for j in range(2)] for i in range(2)])
    w = np.array([float(W[0][2]), float(W[1][2])])
    lam, vec = np.linalg.eigh(Wxy)
    wt = vec.T @ w
    norm = float(np.hypot(w[0], w[1]))

    def slope(mu: float) -> float:
        return float(1.0 - sum(wt[i] ** 2 / (mu - lam[i]) ** 2 for i in range(2)))

    lo, hi = float(lam[-1]), float(lam[-1]) + norm
    if norm > 0:
        for _ in range(100):  # bisection on the derivative of the convex right-hand side
            mid = 0.5 * (lo + hi)
            if mid <= lam[-1] or slope(mid) < 0:
                lo = mid
            else:
                hi = mid
    scale = max(abs(float(lam[-1])), norm, 1e-300)
    mu = -rational_lower_bound(-(hi + 1e-9 * scale))
    a, b, d = mu - W[0][0], -W[0][1], mu - W[1][1]
    det = a * d - b * b
    if a <= 0 or det <= 0:
        return None
    # (μI − W_xy)⁻¹ = [[d, −b], [−b, a]] / det, exactly.
    x, y = W[0][2], W[1][2]
    return mu + W[2][2] + (d * x * x - 2 * b * x * y + a * y * y) / det


def _lambda_max_upper(W: list[list[Fraction]]) -> Fraction | None:
    """A proved rational upper bound of λmax(W) (W = S Q S of :func:`_scaled`), or None."""
    lam = float(np.linalg.eigvalsh(np.array([[float(x) for x in row] for row in W]))[-1])
    up = -rational_lower_bound(-lam)
    shifted = [[(up if i == j else 0) - W[i][j] for j in range(3)] for i in range(3)]
    return up if prove_positive_definite(rational_matrix(shifted)).positive_definite else None


def torque_scaling(spec: Spec) -> np.ndarray:
    """S·M (3×6) of the LMI torque budget, as floats.

    With S = diag(2r/3, 2r/3, r/(3L)) and M = [I + K1, R + K2], the feedback torque of any wheel
    over Ω = {eᵀPe ≤ c} is at most √(c·γ) when S M P⁻¹ Mᵀ S ⪯ diag(μ, μ, γ − μ)
    (:func:`circle_sup_upper`, the S-procedure over the heading), so that LMI with γ = τ² keeps
    it within √c·τ.
    """
    r = float(spec.robot.wheel_radius)
    L = float(spec.robot.wheel_distance)
    K1, K2, R = spec.gains.as_float()
    M = np.hstack([np.eye(3) + K1, R + K2])
    S = np.diag([2 * r / 3, 2 * r / 3, r / (3 * L)])
    out: np.ndarray = S @ M
    return out


def feedforward_torque(
    spec: Spec, factor: Fraction, feedforward: tuple[Fraction, Fraction]
) -> float:
    """Upper bound of the feed-forward part of any wheel torque at speed factor k [N m]."""
    r = float(spec.robot.wheel_radius)
    L = float(spec.robot.wheel_distance)
    ff_xy, ff_z = feedforward
    return float(factor) ** 2 * (2 * r / 3 * float(ff_xy) + r / (3 * L) * float(ff_z))
