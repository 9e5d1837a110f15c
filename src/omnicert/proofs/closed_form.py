"""The exact proof of a V2 certificate of the corrected closed-form test.

V2 = ½e2ᵀDe2 + ½e1ᵀ(I+K1)e1 + εe1ᵀDe2 + ½εe1ᵀK2e1 (docs/paper-errata.md#v2) with its
conditions C0 (H2 ≻ 0), C1 (β > 0, from the corrected (23) or the pointwise bound) and C2
(the 2×2 P ≻ 0) of docs/paper-errata.md#v2-conditions: under them every error in
Ω = {V2 ≤ ½λmin(H2)ē²} decays with the norm rate α = λmin(P)/λmax(H2)
(docs/methods/closed-forms.md#corrected).

:func:`prove_v2` re-proves a choice of the float search
(:mod:`omnicert.analyses.closed_form.corrected`) in exact rational arithmetic from the decimal
inputs (docs/methods/closed-forms.md#exact): LDLᵀ pivots and Sylvester's criterion, proved
rational eigenvalue bounds of full gains, rigorous enclosures for π and square roots, and every
requirement the spec declares (rate, ``min_region``, a certified torque bound over Ω).  The
float search hands over only hints (:class:`V2Candidate`): a float is where a proved bound is
shifted from, never part of the claim.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import arb, fmpq

from omnicert.core.gains import is_diagonal
from omnicert.core.spec import Spec
from omnicert.numeric.display import Summarised, decimal, quantity
from omnicert.numeric.exact import prove_positive_definite, rational_lower_bound, rational_matrix
from omnicert.numeric.numbers import Matrix3, arb_from_fraction, matrix_to_float, to_fmpq
from omnicert.proofs.strength import ball_inside
from omnicert.proofs.torque_bound import certified_torque_bound

__all__ = ["V2Candidate", "V2Certificate", "prove_v2"]


@dataclass(frozen=True, slots=True, repr=False)
class V2Certificate(Summarised):
    """A V2 certificate proved in exact arithmetic (all numbers are the proved rationals).

    Its repr is one line of decimals.

    Attributes
    ----------
    test
        ``"eq23"`` (β from the corrected (23)) or ``"pointwise"``.
    factor_lo, factor_hi
        The speed factors covered, [k_lo, k_hi].
    epsilon
        ε of V2.
    region_radius
        ē: Ω implies ‖e‖ ≤ ē, and the bound used ‖e1‖ ≤ ē.
    region_level
        c: Ω = {V2 ≤ c}.
    decay_rate
        Proved α = λmin(P)/λmax(H2) lower bound [1/s].
    beta
        Proved β of C1 [N s/m].
    initial_error_inside
        Whether V2(e0) ≤ c was proved (None without an initial state).
    torque_bound
        Certified bound on every |τ_i| over Ω when a torque limit is declared [N m], else None.
    """

    test: str
    factor_lo: Fraction
    factor_hi: Fraction
    epsilon: Fraction
    region_radius: Fraction
    region_level: Fraction
    decay_rate: Fraction
    beta: Fraction
    initial_error_inside: bool | None
    torque_bound: Fraction | None = None

    _repr_keys = ("test", "decay_rate", "region_level", "factors", "torque_bound")

    def _summary(self) -> list[tuple[str, str]]:
        return [
            ("test", self.test),
            ("decay_rate", quantity(self.decay_rate, "1/s")),
            ("region_level", decimal(self.region_level)),
            ("region_radius", decimal(self.region_radius)),
            ("factors", f"[{decimal(self.factor_lo)}, {decimal(self.factor_hi)}]"),
            ("epsilon", decimal(self.epsilon)),
            ("beta", quantity(self.beta, "N s/m")),
            ("initial_error_inside", str(self.initial_error_inside)),
            ("torque_bound", quantity(self.torque_bound, "N m")),
        ]


@dataclass(frozen=True, slots=True)
class V2Candidate:
    """What the float search hands the exact proof: where to look, never what is proved.

    Attributes
    ----------
    epsilon
        ε of V2 chosen by the float search (its 9-digit decimal is proved).
    e_bar
        The region radius ē chosen by the float search [SI] (its 12-digit decimal is proved).
    k1_min, k2_min, r_min, r_max
        Float λm(K1), λm(K2), λm(R), λM(R) [SI gain units]: the proved bounds of full gains
        are rationals just beside them (those of diagonal gains are exact).
    beta
        The float β of the pointwise C1 over the speed factors [N s/m], the proved β is a
        rational just below it; None for the corrected (23), whose β is exact.
    polygon
        Vertices (x, y) [m/s] of a polygon that holds every planar reference velocity
        (:func:`omnicert.core.trajectory.planar_velocity_polygon`), as FLINT rationals.
    feedforward
        :func:`omnicert.proofs.torque_bound.feedforward_sup` of the spec when a torque limit is
        declared, else None.
    """

    epsilon: float
    e_bar: float
    k1_min: float
    k2_min: float
    r_min: float
    r_max: float
    beta: float | None
    polygon: tuple[tuple[fmpq, fmpq], ...]
    feedforward: tuple[Fraction, Fraction] | None


def _positive_definite_3(m00: fmpq, m01: fmpq, m02: fmpq, m11: fmpq, m12: fmpq, m22: fmpq) -> bool:
    """Decide [[m00, m01, m02], [·, m11, m12], [·, ·, m22]] ≻ 0 exactly (Sylvester's criterion)."""
    if not m00 > 0:
        return False
    if not m00 * m11 - m01 * m01 > 0:
        return False
    det = (
        m00 * (m11 * m22 - m12 * m12)
        - m01 * (m01 * m22 - m12 * m02)
        + m02 * (m01 * m12 - m11 * m02)
    )
    return bool(det > 0)


def _pointwise_c1_exact(
    base: list[list[fmpq]],
    half_a: fmpq,
    factors: Sequence[Fraction],
    polygon: Sequence[tuple[fmpq, fmpq]],
) -> bool:
    """Decide base + (a/2)F(k·v) ≻ 0 exactly for every factor k and polygon vertex v.

    The same decision as :func:`_positive_definite_3` at every vertex (Sylvester's criterion),
    with what does not depend on the vertex taken out of the loop: F(v) only changes the
    entries m02 = b02 + (a/2)k·vy and m12 = b12 − (a/2)k·vx (:func:`omnicert.core.model.matrix_F`),
    so the first two leading minors m00 and d2 = m00·m11 − m01² are the base's, and the
    determinant of the symmetric matrix is
    m22·d2 − (m11·m02² − 2·m01·m02·m12 + m00·m12²).  (k = 0 tests the base itself.)
    """
    m00, m01, m11, m22 = base[0][0], base[0][1], base[1][1], base[2][2]
    if not m00 > 0:
        return False
    d2 = m00 * m11 - m01 * m01
    if not d2 > 0:
        return False
    top = m22 * d2
    two_m01 = 2 * m01
    for k in factors:
        hk = half_a * to_fmpq(k)
        for vx, vy in polygon if k != 0 else ((fmpq(0), fmpq(0)),):
            m02 = base[0][2] + hk * vy
            m12 = base[1][2] - hk * vx
            if not top > m11 * m02 * m02 - two_m01 * m02 * m12 + m00 * m12 * m12:
                return False
    return True


def _lower_eigen_bound(m: Matrix3, float_value: float) -> Fraction | None:
    """A proved rational ℓ ≤ λmin(m) (exact for diagonal m), or None if the proof fails."""
    if is_diagonal(m):
        return min(m[i][i] for i in range(3))
    ell = rational_lower_bound(float_value)
    if ell <= 0:
        return Fraction(0) if float_value >= 0 else ell  # K1 ⪰ 0 was proved at input time
    shifted = [[m[i][j] - (ell if i == j else 0) for j in range(3)] for i in range(3)]
    return ell if prove_positive_definite(rational_matrix(shifted)).positive_definite else None


def _upper_eigen_bound(m: Matrix3, float_value: float) -> Fraction | None:
    """A proved rational u ≥ λmax(m), or None."""
    if is_diagonal(m):
        return max(m[i][i] for i in range(3))
    u = -rational_lower_bound(-float_value)
    shifted = [[(u if i == j else 0) - m[i][j] for j in range(3)] for i in range(3)]
    return u if prove_positive_definite(rational_matrix(shifted)).positive_definite else None


def _h2_exact(spec: Spec, eps: Fraction) -> list[list[Fraction]]:
    """H2(ε) = [[I + K1 + εK2, εD], [εD, D]] from the spec's decimals, in exact rationals."""
    K1, K2, D = spec.gains.K1, spec.gains.K2, spec.robot.inertia_exact
    H = [[Fraction(0)] * 6 for _ in range(6)]
    for i in range(3):
        for j in range(3):
            H[i][j] = (1 if i == j else 0) + K1[i][j] + eps * K2[i][j]
            H[i][j + 3] = H[j + 3][i] = eps * D[i][j]
            H[i + 3][j + 3] = D[i][j]
    return H


def _quadratic_upper(H: list[list[Fraction]], e: Sequence[tuple[Fraction, Fraction]]) -> Fraction:
    """Rigorous upper bound of ½eᵀHe over the box e (rational intervals), by ball arithmetic."""
    balls = [arb_from_fraction(lo).union(arb_from_fraction(hi)) for lo, hi in e]
    total = arb(0)
    for i in range(6):
        for j in range(6):
            if H[i][j] != 0:
                total += arb_from_fraction(H[i][j]) * balls[i] * balls[j]
    up = (total / 2).upper()
    man, exp = up.man_exp()
    m, x = int(man), int(exp)
    return Fraction(m * 2**x) if x >= 0 else Fraction(m, 2 ** (-x))


def prove_v2(
    spec: Spec, test: str, factors: tuple[Fraction, ...], candidate: V2Candidate
) -> tuple[V2Certificate | None, str]:
    """Re-prove a float V2 choice exactly (module docstring).

    Parameters
    ----------
    spec
        The validated spec: every matrix is rebuilt from its decimals.
    test
        ``"eq23"`` (β from the corrected (23)) or ``"pointwise"``.
    factors
        The speed factors whose worst case is proved: (1, k) covers [1, k], (0, k) covers [0, k].
    candidate
        The float search's choice (:class:`V2Candidate`).

    Returns
    -------
    tuple
        (certificate, '') when every condition and requirement is proved, else (None, why not).
    """
    eps = Fraction(f"{candidate.epsilon:.9g}")
    H = _h2_exact(spec, eps)
    Hf = matrix_to_float(H)
    lam = np.linalg.eigvalsh(Hf)
    eta = rational_lower_bound(float(lam[0]))
    h_up = -rational_lower_bound(-float(lam[-1]))
    if eta <= 0:
        return None, "C0 fails: H2 is not positive definite"
    low = [[H[i][j] - (eta if i == j else 0) for j in range(6)] for i in range(6)]
    high = [[(h_up if i == j else 0) - H[i][j] for j in range(6)] for i in range(6)]
    if not prove_positive_definite(rational_matrix(low)).positive_definite:
        return None, "C0: the lower bound of λmin(H2) did not pass the exact test"
    if not prove_positive_definite(rational_matrix(high)).positive_definite:
        return None, "the upper bound of λmax(H2) did not pass the exact test"
    K1, K2, R = spec.gains.K1, spec.gains.K2, spec.gains.R
    l_k1 = _lower_eigen_bound(K1, candidate.k1_min)
    u_r = _upper_eigen_bound(R, candidate.r_max)
    if l_k1 is None or u_r is None:
        return None, "eigenvalue bounds of K1 or R did not pass the exact test"
    n_up, rho_up, _ = spec.trajectory.sup_bounds()
    k_hi = max(factors)
    a = spec.robot.a
    # β of C1, proved.
    if test == "eq23":
        l_k2 = _lower_eigen_bound(K2, candidate.k2_min)
        l_r = _lower_eigen_bound(R, candidate.r_min)
        if l_k2 is None or l_r is None:
            return None, "eigenvalue bounds of K2 or R did not pass the exact test"
        beta = l_k2 + l_r - a / 2 * k_hi * rho_up
    else:
        if candidate.beta is None:
            raise ValueError("the pointwise C1 needs the float search's β")
        beta = rational_lower_bound(candidate.beta)
        # R + K2 + (a/2)F(v) − βI ≻ 0 at every vertex v of k·polygon, in exact rationals
        # (FLINT's fmpq: this loop over 128 vertices per factor dominated the check's time
        # with Fraction matrices).  F(v) only changes the (0, 2) and (1, 2) entries.
        base = [
            [to_fmpq(R[i][j] + K2[i][j] - (beta if i == j else 0)) for j in range(3)]
            for i in range(3)
        ]
        half_a = to_fmpq(a / 2)
        if not _pointwise_c1_exact(base, half_a, factors, candidate.polygon):
            return None, "C1: the pointwise bound did not pass the exact test at a polygon vertex"
    if beta <= 0:
        return None, f"C1 fails: β = {float(beta):.6g} ≤ 0"
    # Initial errors and region.
    encl = [e for k in factors if (e := spec.initial_error_enclosure(k)) is not None]
    if encl:
        v0 = max(_quadratic_upper(H, e) for e in encl)
        e_bar = Fraction(f"{candidate.e_bar * (1 + 1e-9):.12g}")
        level = eta * e_bar**2 / 2
        inside: bool | None = v0 <= level
        if not inside:
            return None, "the initial error is not inside the V2 level set"
    else:
        e_bar = Fraction(f"{candidate.e_bar:.12g}")
        level = eta * e_bar**2 / 2
        inside = None
    # C2 and the rate.
    d_max = max(spec.robot.d1, spec.robot.d3)
    p11 = eps * (1 + l_k1)
    p12 = -eps / 2 * (u_r + a * k_hi * n_up)
    p22 = beta - eps * (d_max + a / 2 * e_bar)
    P = np.array([[float(p11), float(p12)], [float(p12), float(p22)]])
    mu_f = float(np.linalg.eigvalsh(P)[0])
    if mu_f <= 0:
        return None, "C2 fails: P is not positive definite"
    mu = rational_lower_bound(mu_f)
    shifted = [[p11 - mu, p12], [p12, p22 - mu]]
    if mu <= 0 or not prove_positive_definite(rational_matrix(shifted)).positive_definite:
        return None, "C2: λmin(P) did not pass the exact test"
    rate = mu / h_up
    if rate <= 0 or rate < spec.requirements.min_decay_rate:
        return (
            None,
            f"rate {float(rate):.6g} 1/s is below the required "
            f"{float(spec.requirements.min_decay_rate):g}",
        )
    radius = spec.requirements.min_region
    if radius is not None:
        # On e2 = 0, V2 = ½e1ᵀ(I + K1 + εK2)e1 (docs/paper-errata.md#v2).
        e1_form = [[H[i][j] / 2 for j in range(3)] for i in range(3)]
        if not ball_inside(e1_form, level, radius):
            return None, (
                f"Ω does not hold the ball ‖e1‖ ≤ {float(radius):g} m of requirements.min_region"
            )
    torque = None
    if spec.limits is not None:
        # Ω = {V2 ≤ c} = {eᵀ(H2/2)e ≤ c}: the same certified bound as the LMI's (a declared
        # limit needs a certified torque bound over Ω, docs/methods/closed-forms.md#torque).
        half = rational_matrix([[x / 2 for x in row] for row in H])
        torque = certified_torque_bound(spec, half, level, k_hi, candidate.feedforward)
        if torque > spec.limits.wheel_torque:
            return None, (
                f"the certified torque bound {float(torque):.4g} N m over Ω exceeds the limit "
                f"{float(spec.limits.wheel_torque):g} N m"
            )
    return (
        V2Certificate(test, min(factors), k_hi, eps, e_bar, level, rate, beta, inside, torque),
        "",
    )
