"""Closed-form analyses: the paper's printed test (unsound) and the corrected V2 test.

``closed_form_paper`` reproduces eq. (23) and the γ's of eq. (28) exactly as printed, labelled
for what they are: with the paper's own Lyapunov function (26)
(docs/paper-errata.md#proposition-8) det P → −λM(K1)²/4 < 0 as ε → 0, so "γ3 > 0"
(Proposition 8) certifies nothing.  It never certifies.

``closed_form_corrected`` is the minimal fix, V2 = ½e2ᵀDe2 + ½e1ᵀ(I+K1)e1 + εe1ᵀDe2 +
½εe1ᵀK2e1 (docs/paper-errata.md#v2), with its conditions

- C0: H2 = [[I + K1 + εK2, εD], [εD, D]] ≻ 0 (V2 > 0);
- C1: β > 0, with β either the corrected (23), λm(K2) + λm(R) − (a/2)ρ*, or the sharper
  pointwise bound inf_t λmin(R + K2 + (a/2)F(x2*(t)));
- C2: P = [[ε(1+λm(K1)), −(ε/2)(λM(R) + a n*)], [·, β − ε(λM(D) + (a/2)ē)]] ≻ 0;

under which every error in Ω = {V2 ≤ ½λmin(H2)ē²} (so ‖e1‖ ≤ ē) decays with the norm rate
α = λmin(P)/λmax(H2) (docs/methods/closed-forms.md#corrected).  The result is local.  Before it may
say "certified", every condition is re-proved in exact rational arithmetic (LDLᵀ pivots) from
the decimal inputs, with rigorous enclosures for π and square roots.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from fractions import Fraction
from typing import Any

import numpy as np
from flint import arb, fmpq

from omnicert.analyses.context import Context
from omnicert.analyses.margins import PLANT_NOT_COVERED, margin_at, margin_tag, margin_text
from omnicert.analyses.records import SPEED_CAP, AnalysisResult, Status, finite_or_none
from omnicert.core.gains import is_diagonal
from omnicert.core.model import matrix_F
from omnicert.core.paper import AUDIT_COUNTEREXAMPLE
from omnicert.core.spec import Spec
from omnicert.core.trajectory import planar_velocity_polygon
from omnicert.docs_ref import docs_ref
from omnicert.numeric.exact import prove_positive_definite, rational_lower_bound, rational_matrix
from omnicert.numeric.numbers import Matrix3, arb_from_fraction, matrix_to_float, to_fmpq
from omnicert.proofs.requirements import ProvedClaim
from omnicert.proofs.strength import ball_inside
from omnicert.proofs.torque_bound import certified_torque_bound, feedforward_sup

__all__ = [
    "GainEigenvalues",
    "V2Certificate",
    "analyse_corrected",
    "analyse_paper",
    "corrected_speed_bound_eq23",
    "epsilon_interval",
    "epsilon_interval_arrays",
    "gamma3_speed_bound",
    "gamma3_speed_bound_arrays",
    "gamma_coefficients_printed",
    "gamma_coefficients_v26",
    "margin_from_bound",
    "paper_columns",
    "pointwise_margin",
    "speed_bound_eq23",
    "v2_epsilon_limits",
]

# Record keys of both analyses: declared once, in omnicert.analyses.registry.

#: Resolution of the speed-factor grid on which bisections end: 2⁻¹⁶ of the search span, so
#: that a result does not depend on the bracket a search started from (issue 7).
_SPEED_GRID_BITS = 16
#: Relative slack added to a region radius ē before it is proved exactly, so that float
#: rounding of V2(e0) cannot flip "inside" at the boundary.
_REGION_SLACK = 1e-7


# -------------------------------------------------------------------------------------------
# Gains' eigenvalue bounds
# -------------------------------------------------------------------------------------------


#: A float, or a float array of any shape: the paper's closed forms below are plain arithmetic
#: and take either, as pvlib's functions do, so that ``check`` (one spec) and sweeps (a whole
#: grid at once, :func:`paper_columns`) evaluate the very same functions.
Real = Any


@dataclass(frozen=True, slots=True)
class GainEigenvalues:
    """λm and λM of K1, K2, R [SI gain units]: floats, or arrays over a grid of gains."""

    k1_min: Real
    k1_max: Real
    k2_min: Real
    k2_max: Real
    r_min: Real
    r_max: Real

    @classmethod
    def of(cls, spec: Spec) -> GainEigenvalues:
        """Eigenvalue extremes of the spec's gains (floats)."""
        g = cls.of_matrices(*(m[None] for m in spec.gains.as_float()))
        return cls(*(float(getattr(g, f.name)[0]) for f in fields(cls)))

    @classmethod
    def of_matrices(cls, K1: np.ndarray, K2: np.ndarray, R: np.ndarray) -> GainEigenvalues:
        """Eigenvalue extremes of stacks of gains, each of shape (n, 3, 3) (arrays (n,))."""
        v1, v2, vr = (np.linalg.eigvalsh(m) for m in (K1, K2, R))
        return cls(v1[:, 0], v1[:, -1], v2[:, 0], v2[:, -1], vr[:, 0], vr[:, -1])


# -------------------------------------------------------------------------------------------
# The paper's formulas, as printed
# -------------------------------------------------------------------------------------------


def speed_bound_eq23(r_min: Real, k2_min: Real, a: Real) -> Real:
    """Bound on ‖x2*‖ of eq. (23) as printed: (λm(R) + λm(K2))/a [m/s, rad/s mixed].

    Notes
    -----
    docs/paper-errata.md#corrected-23 shows (23) is sufficient for Proposition 6 but at least twice
    conservative as needed (the true factor is a/2, and on ρ*, see
    :func:`corrected_speed_bound_eq23`).
    """
    return (r_min + k2_min) / a


def corrected_speed_bound_eq23(r_min: Real, k2_min: Real, a: Real) -> Real:
    """Corrected (23): ρ* < (λm(R) + λm(K2))/(a/2) [m/s] (docs/paper-errata.md#corrected-23)."""
    return 2.0 * (r_min + k2_min) / a


def gamma_coefficients_printed(
    g: GainEigenvalues, d_max: Real, a: Real, speed_norm: Real, e1_norm: Real
) -> tuple[Real, Real, Real, Real]:
    """γ1, γ2, γ3 of eq. (28) exactly as printed, and γ2 with its missing ½ restored.

    λm(R22) and λM(R22) are read as λm(R), λM(R), as in docs/paper-errata.md#reading-r22.

    γ1 = λM(D) + a‖e1‖ + ¼[λM(R) + a‖x2d‖]²
    γ2 = λm(K2) + λm(R) − a‖x2d‖ − λm(K1)[λM(D) + a‖e1‖] − λM(K1)[λM(R) + a‖x2d‖]
    γ3 = λm(K1)[λm(K2) + λm(R) − a‖x2d‖] − ¼λM(K1)²

    Returns
    -------
    gamma1, gamma2, gamma3, gamma2_half_restored
    """
    n = speed_norm
    gamma1 = d_max + a * e1_norm + 0.25 * (g.r_max + a * n) ** 2
    head = g.k2_min + g.r_min - a * n - g.k1_min * (d_max + a * e1_norm)
    tail = g.k1_max * (g.r_max + a * n)
    gamma3 = g.k1_min * (g.k2_min + g.r_min - a * n) - 0.25 * g.k1_max**2
    return gamma1, head - tail, gamma3, head - 0.5 * tail


def gamma_coefficients_v26(
    g: GainEigenvalues,
    d_max: Real,
    a: Real,
    speed_norm: Real,
    planar_speed: Real,
    e1_norm: Real,
) -> tuple[Real, Real, Real]:
    """γ1c, γ2c, γ3c of det P for the paper's V (26) with the algebra corrected.

    See docs/paper-errata.md#proposition-8.

    γ1c = (1 + λm(K1))(λM(D) + (a/2)‖e1‖) + ¼(λM(R) + a n*)²
    γ2c = (1 + λm(K1))(λm(K2) + λm(R) − (a/2)ρ*) − ½λM(K1)(λM(R) + a n*)
    γ3c = −¼λM(K1)² ≤ 0 always, so ε → 0 never helps.
    """
    one = 1.0 + g.k1_min
    g1 = one * (d_max + 0.5 * a * e1_norm) + 0.25 * (g.r_max + a * speed_norm) ** 2
    g2 = one * (g.k2_min + g.r_min - 0.5 * a * planar_speed) - 0.5 * g.k1_max * (
        g.r_max + a * speed_norm
    )
    return g1, g2, -0.25 * g.k1_max**2


def epsilon_interval_arrays(g1: Real, g2: Real, g3: Real) -> tuple[np.ndarray, np.ndarray]:
    """{ε > 0 : −γ1ε² + γ2ε + γ3 > 0} = (lo, hi) elementwise; NaN where it is empty."""
    g1, g2, g3 = (np.asarray(x, dtype=float) for x in (g1, g2, g3))
    disc = g2 * g2 + 4.0 * g1 * g3
    ok = (g1 > 0) & (disc > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.where(ok, disc, np.nan))
        lo = np.maximum((g2 - root) / (2.0 * g1), 0.0)
        hi = (g2 + root) / (2.0 * g1)
    ok &= hi > lo
    return np.where(ok, lo, np.nan), np.where(ok, hi, np.nan)


def epsilon_interval(g1: float, g2: float, g3: float) -> tuple[float, float] | None:
    """{ε > 0 : −γ1ε² + γ2ε + γ3 > 0} as an open interval (lo, hi), or None when empty."""
    lo, hi = epsilon_interval_arrays(g1, g2, g3)
    return None if math.isnan(float(lo)) else (float(lo), float(hi))


def gamma3_speed_bound_arrays(g: GainEigenvalues, a: Real) -> np.ndarray:
    """Largest ‖x2d‖ with printed γ3 > 0: (λm(K2) + λm(R) − λM(K1)²/(4λm(K1)))/a; NaN if none.

    There is none when no speed gives γ3 > 0 (λm(K1) = 0, or the bound is not positive).
    """
    k1_min = np.asarray(g.k1_min, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        bound = (g.k2_min + g.r_min - g.k1_max**2 / (4.0 * k1_min)) / a
    return np.where((k1_min > 0) & (bound > 0), bound, np.nan)


def gamma3_speed_bound(g: GainEigenvalues, a: float) -> float | None:
    """:func:`gamma3_speed_bound_arrays` of one gain set: a float, or None when there is none."""
    bound = float(gamma3_speed_bound_arrays(g, a))
    return None if math.isnan(bound) else bound


def margin_from_bound(limit: Real, value: Real) -> tuple[np.ndarray, np.ndarray]:
    """Speed margin of a test 'value·k < limit' (value scales with k), elementwise.

    limit/value, capped at 100 (reported as capped), and 0 where there is no positive limit
    (a NaN limit is none).  Returns the margins and whether each is capped.
    """
    limit, value = np.asarray(limit, dtype=float), np.asarray(value, dtype=float)
    no_limit = ~(limit > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = limit / value
    capped = ~no_limit & ((value <= 0) | (ratio >= SPEED_CAP))
    return np.where(no_limit, 0.0, np.where(capped, SPEED_CAP, ratio)), capped


def _margin_from_bound(limit: float | None, value: float) -> tuple[float, bool]:
    """:func:`margin_from_bound` of one test; a None limit is none."""
    margin, capped = margin_from_bound(math.nan if limit is None else limit, value)
    return float(margin), bool(capped)


def paper_columns(
    g: GainEigenvalues, a: Real, d_max: Real, speed_norm: Real, e1_norm: Real
) -> dict[str, np.ndarray]:
    """The paper's printed quantities of a whole grid at once (sweep columns).

    The same functions as :func:`analyse_paper` (eq. 23, γ1–γ3 of eq. 28, the ε interval and
    the two speed margins), applied to arrays, so each point's numbers are ``check``'s to the
    last bit.  Informational: the printed test is unsound (docs/paper-errata.md#proposition-8).
    """
    n = np.asarray(speed_norm, dtype=float)
    bound23 = speed_bound_eq23(g.r_min, g.k2_min, a)
    g1, g2, g3, g2h = gamma_coefficients_printed(g, d_max, a, n, e1_norm)
    lo, hi = epsilon_interval_arrays(g1, g2, g3)
    m23, _ = margin_from_bound(bound23, n)
    mg3, _ = margin_from_bound(gamma3_speed_bound_arrays(g, a), n)
    return {
        "paper_eq23_bound": bound23,
        "paper_eq23_holds": (n < bound23).astype(float),
        "paper_gamma1": g1,
        "paper_gamma2": g2,
        "paper_gamma2_half_restored": g2h,
        "paper_gamma3": g3,
        "paper_epsilon_lo": lo,
        "paper_epsilon_hi": hi,
        "paper_eq23_speed_margin": m23,
        "paper_gamma3_speed_margin": mg3,
        "paper_speed_margin": np.minimum(m23, mg3),
    }


def analyse_paper(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The paper's eq. (23) and eq. (28), as printed: informational, never a certificate."""
    del ctx  # closed forms need no shared facts, and every plan computes them whole
    a = float(spec.robot.a)
    d_max = max(float(spec.robot.d1), float(spec.robot.d3))
    g = GainEigenvalues.of(spec)
    ref = spec.trajectory
    n, rho = ref.sup_speed_norm, ref.sup_planar_speed
    e1 = spec.initial_position_error_norm
    bound23 = speed_bound_eq23(g.r_min, g.k2_min, a)
    g1, g2, g3, g2h = gamma_coefficients_printed(g, d_max, a, n, e1)
    interval = epsilon_interval(g1, g2, g3)
    m23, cap23 = _margin_from_bound(bound23, n)
    g3_bound = gamma3_speed_bound(g, a)
    mg3, capg3 = _margin_from_bound(g3_bound, n)
    c1, c2, c3 = gamma_coefficients_v26(g, d_max, a, n, rho, e1)
    v26_interval = epsilon_interval(c1, c2, c3)
    record = {
        "eq23_bound": bound23,
        "eq23_holds": n < bound23,
        "gamma1": g1,
        "gamma2": g2,
        "gamma2_half_restored": g2h,
        "gamma3": g3,
        "gamma3_holds": g3 > 0,
        "gamma3_bound": g3_bound,
        "epsilon_interval": list(interval) if interval else None,
        "epsilon_interval_half_restored": _as_list(epsilon_interval(g1, g2h, g3)),
        "eq23_speed_margin": m23,
        "gamma3_speed_margin": mg3,
        "speed_margin": min(m23, mg3),
        "speed_margin_capped": cap23 and capg3,
        "e1_norm": e1,
        "v26_corrected": {
            "gamma1": c1,
            "gamma2": c2,
            "gamma3": c3,
            "epsilon_interval": _as_list(v26_interval),
            "feasible": v26_interval is not None,
        },
    }
    claim = "holds" if g3 > 0 and interval is not None else "fails"
    reason = (
        f"printed test of Proposition 8 {claim} (γ3 = {g3:.6g}), but it is not a valid "
        f"certificate ({docs_ref('paper-errata.md#proposition-8')})"
    )
    record["why_unsound"] = AUDIT_COUNTEREXAMPLE
    summary = f"(23): ‖x2*‖ {n:.4g} vs {bound23:.4g}; γ3 = {g3:.4g}"
    return AnalysisResult(
        name="closed_form_paper",
        sound=False,
        status=Status.INFORMATIONAL,
        reason=reason,
        margin=summary,
        record=record,
    )


def _as_list(x: tuple[float, float] | None) -> list[float] | None:
    return list(x) if x is not None else None


# -------------------------------------------------------------------------------------------
# The corrected V2 certificate
# -------------------------------------------------------------------------------------------


def v2_epsilon_limits(spec: Spec) -> float:
    """Largest ε with H2(ε) ≻ 0 (C0), for any symmetric gains (float).

    For diagonal gains this is min_i (k2i + √(k2i² + 4 d_i (1 + k1i)))/(2 d_i)
    "V2 > 0 ⇔ 1 + k1i + εk2i − ε²d_i > 0"); in general it is found by bisection on λmin(H2).
    """
    K1, K2, _ = spec.gains.as_float()
    D = spec.robot.inertia
    if spec.gains.diagonal:
        d = np.diag(D)
        k1, k2 = np.diag(K1), np.diag(K2)
        return float(np.min((k2 + np.sqrt(k2 * k2 + 4.0 * d * (1.0 + k1))) / (2.0 * d)))
    lo, hi = 0.0, 1.0
    while float(np.linalg.eigvalsh(_h2(K1, K2, D, np.array([hi])))[0, 0]) > 0:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ok = float(np.linalg.eigvalsh(_h2(K1, K2, D, np.array([mid])))[0, 0]) > 0
        lo, hi = (mid, hi) if ok else (lo, mid)
    return lo


def _h2(K1: np.ndarray, K2: np.ndarray, D: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """H2(ε) = [[I + K1 + εK2, εD], [εD, D]] for a vector of ε (shape (n, 6, 6))."""
    n = eps.size
    H = np.zeros((n, 6, 6))
    e = eps[:, None, None]
    H[:, :3, :3] = np.eye(3) + K1 + e * K2
    H[:, :3, 3:] = e * D
    H[:, 3:, :3] = e * D
    H[:, 3:, 3:] = D
    return H


def pointwise_margin(spec: Spec, factor: float = 1.0, samples: int = 4096) -> float:
    """inf_t λmin(R + K2 + (a/2)F(k·x2*(t))) over the trajectory [N s/m] (float).

    The exact pointwise test (docs/paper-errata.md#pointwise-test) is that this is positive.
    is positive.  Sampled densely over one period (or the waypoints' span), then refined.
    """
    ref = spec.trajectory
    _, K2, R = spec.gains.as_float()
    M = R + K2
    a2 = 0.5 * float(spec.robot.a)
    period = ref.period
    if ref.constant_velocity() is not None:
        v = np.array([[float(x) for x in ref.constant_velocity()]])  # type: ignore[union-attr]
        return float(np.linalg.eigvalsh(M + a2 * factor * matrix_F(v))[0, 0])
    if period is None:
        span = getattr(ref, "end_time", ref.start_time + 1.0) - ref.start_time
        t = ref.start_time + np.linspace(0.0, span, samples)
    else:
        t = np.linspace(0.0, period, samples, endpoint=False)
    v = factor * ref.sample(t).velocity
    lam = np.linalg.eigvalsh(M + a2 * matrix_F(v))[:, 0]
    j = int(np.argmin(lam))
    h = t[1] - t[0]
    fine = np.linspace(t[j] - h, t[j] + h, 257)
    vf = factor * ref.sample(fine).velocity
    lam_f = np.linalg.eigvalsh(M + a2 * matrix_F(vf))[:, 0]
    best = min(float(lam.min()), float(lam_f.min()))
    if period is None and not getattr(ref, "periodic", True):
        best = min(best, float(np.linalg.eigvalsh(M)[0]))  # the rest state after the last row
    return best


@dataclass(frozen=True, slots=True)
class V2Certificate:
    """A V2 certificate proved in exact arithmetic (all numbers are the proved rationals).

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


@dataclass(frozen=True, slots=True)
class _Problem:
    """Everything the V2 test needs, in floats and exact rationals, computed once per spec."""

    spec: Spec
    a: float
    d_max: float
    g: GainEigenvalues
    n_star: float
    rho_star: float
    K1: np.ndarray
    K2: np.ndarray
    R: np.ndarray
    D: np.ndarray
    polygon: tuple[tuple[Fraction, Fraction], ...]
    polygon_float: np.ndarray
    eps_grid: np.ndarray
    h2_min: np.ndarray
    h2_max: np.ndarray
    h2_grid: np.ndarray
    #: feedforward_sup of the spec when a torque limit is declared (a rigorous branch and
    #: bound: computed once here, not in every proof of the margin searches).
    feedforward: tuple[Fraction, Fraction] | None
    #: The C0 limit of ε (:func:`v2_epsilon_limits`).
    eps_max: float
    #: The refinement grids of :func:`_best_choice` by the grid index they refine around:
    #: (ε, H2(ε), its eigenvalues), computed on first use (they depend on the gains alone).
    refinements: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=dict, compare=False, repr=False
    )
    #: :func:`_best_choice` by its arguments (test, factors, fixed ē): the margin searches and
    #: the proofs after them ask for the same factors again.
    choices: dict[tuple[str, tuple[float, ...], float | None], Any] = field(
        default_factory=dict, compare=False, repr=False
    )
    #: The polygon's vertices as FLINT rationals, for the exact C1 test.
    polygon_fmpq: tuple[tuple[fmpq, fmpq], ...] = ()
    #: min over the polygon of λmin(R + K2 + (a/2)F(k·v)) by the factor k (:func:`_beta_float`).
    pointwise_beta: dict[float, float] = field(default_factory=dict, compare=False, repr=False)
    #: The initial errors e(0) by speed factor (:func:`_initial_error`).
    initial_errors: dict[float, np.ndarray | None] = field(
        default_factory=dict, compare=False, repr=False
    )


@functools.lru_cache(maxsize=32)
def _cached_polygon(ref: Any, directions: int) -> tuple[tuple[Fraction, Fraction], ...]:
    return tuple(planar_velocity_polygon(ref, directions))


def _velocity_polygon(ref: Any, directions: int) -> tuple[tuple[Fraction, Fraction], ...]:
    """:func:`planar_velocity_polygon` of a reference, cached per process by its value.

    The polygon depends on the reference alone (a frozen value), so a sweep over the gains at
    one trajectory computes it once; an unhashable reference is computed every time.
    """
    try:
        hash(ref)
    except TypeError:
        return tuple(planar_velocity_polygon(ref, directions))
    return _cached_polygon(ref, directions)


def _problem(spec: Spec) -> _Problem:
    K1, K2, R = spec.gains.as_float()
    D = spec.robot.inertia
    eps_max = v2_epsilon_limits(spec)
    # A log grid of ε up to the C0 limit; the best ε is refined around its grid point later.
    eps_grid = np.geomspace(eps_max * 1e-9, eps_max * (1.0 - 1e-9), 481)
    H = _h2(K1, K2, D, eps_grid)
    lam = np.linalg.eigvalsh(H)
    ref = spec.trajectory
    polygon = _velocity_polygon(ref, 128 if ref.planar_velocity_circle() else 64)
    return _Problem(
        spec=spec,
        a=float(spec.robot.a),
        d_max=max(float(spec.robot.d1), float(spec.robot.d3)),
        g=GainEigenvalues.of(spec),
        n_star=ref.sup_speed_norm,
        rho_star=ref.sup_planar_speed,
        K1=K1,
        K2=K2,
        R=R,
        D=D,
        polygon=polygon,
        polygon_float=np.array([[float(x), float(y), 0.0] for x, y in polygon]),
        eps_grid=eps_grid,
        h2_min=lam[:, 0],
        h2_max=lam[:, -1],
        h2_grid=H,
        feedforward=feedforward_sup(spec) if spec.limits is not None else None,
        eps_max=eps_max,
        polygon_fmpq=tuple((to_fmpq(x), to_fmpq(y)) for x, y in polygon),
    )


def _beta_float(p: _Problem, test: str, factors: Sequence[float]) -> float:
    """β of C1 over the given speed factors (the worst of them), float."""
    k_max = max(factors)
    if test == "eq23":
        return float(p.g.k2_min + p.g.r_min - 0.5 * p.a * k_max * p.rho_star)
    worst = math.inf
    for k in factors:
        if k not in p.pointwise_beta:
            # λmin over the polygon at one factor: the margin searches ask for (1, k) at every
            # k, so the factor 1 is computed once per problem.
            M = p.R + p.K2
            if k == 0:
                p.pointwise_beta[k] = float(np.linalg.eigvalsh(M)[0])
            else:
                lam = np.linalg.eigvalsh(M + 0.5 * p.a * k * matrix_F(p.polygon_float))[:, 0]
                p.pointwise_beta[k] = float(lam.min())
        worst = min(worst, p.pointwise_beta[k])
    return worst


def _rates(
    p: _Problem,
    eps: np.ndarray,
    lam_min_h2: np.ndarray,
    lam_max_h2: np.ndarray,
    beta: float,
    n_bar: float,
    e_bar: np.ndarray,
) -> np.ndarray:
    """α(ε) = λmin(P)/λmax(H2) with P of C2 (vectorised); −inf where P is not ≻ 0."""
    p11 = eps * (1.0 + p.g.k1_min)
    p12 = -0.5 * eps * (p.g.r_max + p.a * n_bar)
    p22 = beta - eps * (p.d_max + 0.5 * p.a * e_bar)
    half_tr = 0.5 * (p11 + p22)
    lam_p = half_tr - np.sqrt((0.5 * (p11 - p22)) ** 2 + p12 * p12)
    ok = (lam_p > 0) & (lam_min_h2 > 0)
    return np.where(ok, lam_p / lam_max_h2, -np.inf)


def _v2_values(p: _Problem, errors: Sequence[np.ndarray], H: np.ndarray) -> np.ndarray:
    """Max over the given initial errors of V2(e0) = ½e0ᵀH2e0, per ε of the stack H."""
    vals = [0.5 * np.einsum("i,nij,j->n", e, H, e) for e in errors]
    out: np.ndarray = np.max(np.stack(vals), axis=0)
    return out


@dataclass(frozen=True, slots=True)
class _Choice:
    epsilon: float
    e_bar: float
    rate: float


def _best_choice(
    p: _Problem, test: str, factors: tuple[float, ...], e_bar_fixed: float | None
) -> _Choice | None:
    """Maximise the certified rate over ε (float), for the speed factors ``factors``.

    With an initial state the region radius is the smallest that holds every initial error of
    the factors (V2(e0) ≤ ½λmin(H2)ē²); without one it is ``e_bar_fixed``.  Computed once
    per problem and arguments (a pure function of them).
    """
    key = (test, tuple(factors), e_bar_fixed)
    if key not in p.choices:
        p.choices[key] = _best_choice_of(p, test, factors, e_bar_fixed)
    out: _Choice | None = p.choices[key]
    return out


def _initial_error(p: _Problem, k: float) -> np.ndarray | None:
    """``spec.initial_error(k)``, once per problem and factor (read-only; a pure function)."""
    if k not in p.initial_errors:
        e = p.spec.initial_error(k)
        if e is not None:
            e.flags.writeable = False
        p.initial_errors[k] = e
    return p.initial_errors[k]


def _best_choice_of(
    p: _Problem, test: str, factors: tuple[float, ...], e_bar_fixed: float | None
) -> _Choice | None:
    beta = _beta_float(p, test, factors)
    if beta <= 0:
        return None
    n_bar = max(factors) * p.n_star
    errors = [e for k in factors if (e := _initial_error(p, k)) is not None]

    def evaluate(
        eps: np.ndarray, H: np.ndarray, lmin: np.ndarray, lmax: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        if errors:
            v0 = _v2_values(p, errors, H)
            with np.errstate(invalid="ignore", divide="ignore"):
                e_bar = np.sqrt(np.maximum(2.0 * v0, 0.0) / lmin) * (1.0 + _REGION_SLACK) + 1e-12
        else:
            e_bar = np.full(eps.shape, e_bar_fixed if e_bar_fixed is not None else 0.0)
        return _rates(p, eps, lmin, lmax, beta, n_bar, e_bar), e_bar

    rates, e_bars = evaluate(p.eps_grid, p.h2_grid, p.h2_min, p.h2_max)
    j = int(np.argmax(rates))
    if not np.isfinite(rates[j]) or rates[j] <= 0:
        return None
    # Refine between the neighbours of the best grid point.
    if j not in p.refinements:
        lo = p.eps_grid[max(j - 1, 0)]
        hi = p.eps_grid[min(j + 1, p.eps_grid.size - 1)]
        fine = np.linspace(lo, hi, 161)
        H = _h2(p.K1, p.K2, p.D, fine)
        p.refinements[j] = (fine, H, np.linalg.eigvalsh(H))
    fine, H, lam = p.refinements[j]
    r_f, e_f = evaluate(fine, H, lam[:, 0], lam[:, -1])
    i = int(np.argmax(r_f))
    if r_f[i] > rates[j]:
        return _Choice(float(fine[i]), float(e_f[i]), float(r_f[i]))
    return _Choice(float(p.eps_grid[j]), float(e_bars[j]), float(rates[j]))


def _default_region(p: _Problem, test: str, factors: tuple[float, ...]) -> _Choice | None:
    """Without an initial state: the region omnicert reports by default.

    The largest ē whose rate is ≥ max(half the local rate, the required rate), searched on a
    log scale.
    """
    local = _best_choice(p, test, factors, 0.0)
    if local is None:
        return None
    need = max(0.5 * local.rate, float(p.spec.requirements.min_decay_rate))
    if local.rate < need:
        return local
    lo, hi = -8.0, 4.0  # log10 ē range [SI]
    best = local
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        c = _best_choice(p, test, factors, 10.0**mid)
        if c is not None and c.rate >= need:
            lo, best = mid, c
        else:
            hi = mid
    return best


def _meets(p: _Problem, choice: _Choice | None) -> bool:
    if choice is None or choice.rate <= 0:
        return False
    return choice.rate >= float(p.spec.requirements.min_decay_rate)


def _factors(k: float) -> tuple[float, ...]:
    """The speed factors whose worst case covers [1, k] (k ≥ 1) or [0, k] (k < 1)."""
    return (1.0, k) if k >= 1.0 else (0.0, k)


def _speed_grid(k_index: int, below: bool) -> float:
    """Speed factor of grid point k_index: [1, 100] (or [0, 1]) in 2¹⁶ equal steps."""
    steps = 1 << _SPEED_GRID_BITS
    if below:
        return k_index / steps
    return 1.0 + (SPEED_CAP - 1.0) * k_index / steps


def _speed_grid_below(k: float) -> float:
    """The grid factor just below k (see :func:`_speed_grid`)."""
    steps = 1 << _SPEED_GRID_BITS
    if k <= 1.0:
        return max(round(k * steps) - 1, 0) / steps
    return _speed_grid(max(round((k - 1.0) / (SPEED_CAP - 1.0) * steps) - 1, 0), False)


def _speed_margin(holds: Callable[[float], bool], holds_at_one: bool) -> tuple[float, bool]:
    """Largest grid factor where ``holds`` (monotone on the grid), docs/verdicts.md#speed-margin."""
    steps = 1 << _SPEED_GRID_BITS
    below = not holds_at_one
    lo, hi = 0, steps  # invariant: holds(lo) (or lo is the trivial end), not holds(hi)
    if not below and holds(_speed_grid(steps, False)):
        return SPEED_CAP, True
    if below:
        if not holds(_speed_grid(1, True)):
            return 0.0, False
        lo = 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if holds(_speed_grid(mid, below)):
            lo = mid
        else:
            hi = mid
    return _speed_grid(lo, below), False


# ---- exact verification --------------------------------------------------------------------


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


def _prove(
    p: _Problem, test: str, factors: tuple[Fraction, ...], choice: _Choice
) -> tuple[V2Certificate | None, str]:
    """Re-prove a float V2 choice exactly; returns (certificate, '') or (None, why not)."""
    spec = p.spec
    eps = Fraction(f"{choice.epsilon:.9g}")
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
    l_k1 = _lower_eigen_bound(K1, p.g.k1_min)
    u_r = _upper_eigen_bound(R, p.g.r_max)
    if l_k1 is None or u_r is None:
        return None, "eigenvalue bounds of K1 or R did not pass the exact test"
    n_up, rho_up, _ = spec.trajectory.sup_bounds()
    k_hi = max(factors)
    a = spec.robot.a
    # β of C1, proved.
    if test == "eq23":
        l_k2 = _lower_eigen_bound(K2, p.g.k2_min)
        l_r = _lower_eigen_bound(R, p.g.r_min)
        if l_k2 is None or l_r is None:
            return None, "eigenvalue bounds of K2 or R did not pass the exact test"
        beta = l_k2 + l_r - a / 2 * k_hi * rho_up
    else:
        beta_f = _beta_float(p, test, [float(k) for k in factors])
        beta = rational_lower_bound(beta_f)
        # R + K2 + (a/2)F(v) − βI ≻ 0 at every vertex v of k·polygon, in exact rationals
        # (FLINT's fmpq: this loop over 128 vertices per factor dominated the check's time
        # with Fraction matrices).  F(v) only changes the (0, 2) and (1, 2) entries.
        base = [
            [to_fmpq(R[i][j] + K2[i][j] - (beta if i == j else 0)) for j in range(3)]
            for i in range(3)
        ]
        half_a = to_fmpq(a / 2)
        if not _pointwise_c1_exact(base, half_a, factors, p.polygon_fmpq):
            return None, "C1: the pointwise bound did not pass the exact test at a polygon vertex"
    if beta <= 0:
        return None, f"C1 fails: β = {float(beta):.6g} ≤ 0"
    # Initial errors and region.
    encl = [e for k in factors if (e := spec.initial_error_enclosure(k)) is not None]
    if encl:
        v0 = max(_quadratic_upper(H, e) for e in encl)
        e_bar = Fraction(f"{choice.e_bar * (1 + 1e-9):.12g}")
        level = eta * e_bar**2 / 2
        inside: bool | None = v0 <= level
        if not inside:
            return None, "the initial error is not inside the V2 level set"
    else:
        e_bar = Fraction(f"{choice.e_bar:.12g}")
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
        # Ω = {V2 ≤ c} = {eᵀ(H2/2)e ≤ c}: the same certified bound as the LMI's
        # "Verdict": a declared limit needs a certified torque bound over Ω).
        half = rational_matrix([[x / 2 for x in row] for row in H])
        torque = certified_torque_bound(spec, half, level, k_hi, p.feedforward)
        if torque > spec.limits.wheel_torque:
            return None, (
                f"the certified torque bound {float(torque):.4g} N m over Ω exceeds the limit "
                f"{float(spec.limits.wheel_torque):g} N m"
            )
    return (
        V2Certificate(test, min(factors), k_hi, eps, e_bar, level, rate, beta, inside, torque),
        "",
    )


def _certify_at(
    p: _Problem, test: str, k: float
) -> tuple[_Choice | None, V2Certificate | None, str]:
    factors = _factors(k)
    if p.spec.initial_state is not None:
        choice = _best_choice(p, test, factors, None)
    else:
        choice = _default_region(p, test, factors)
    if not _meets(p, choice):
        return choice, None, "no ε meets the conditions and requirements"
    assert choice is not None
    fq = tuple(Fraction(f"{f:.12g}") for f in factors)
    cert, why = _prove(p, test, fq, choice)
    return choice, cert, why


#: Grid steps the exact proof of a speed margin may back off from the float search's margin
#: before the claim falls back to the declared speed (the two rarely disagree by more than one).
_MARGIN_BACKOFF_STEPS = 8


def _proved_margin(
    p: _Problem, test: str, margin: float, capped: bool, at_one: V2Certificate | None
) -> tuple[float, bool, V2Certificate | None]:
    """The float search's speed margin as a claim: the largest factor proved exactly.

    Steps down the grid while the exact proof disagrees with the float search; the factor
    reported is the proved one (its rational, never the float above it), with its certificate
    (every requirement proved at [1, k] or [0, k]: :func:`_prove`).  When no step is proved,
    the claim is k = 1 if the declared speed is certified (``at_one``), else none.
    """
    for _ in range(_MARGIN_BACKOFF_STEPS):
        if margin == 0.0:
            return 0.0, False, None
        if margin == 1.0 and at_one is not None:
            return float(at_one.factor_hi), False, at_one
        proved = _certify_at(p, test, margin)[1]
        if proved is not None:
            return float(proved.factor_hi), capped, proved
        margin, capped = _speed_grid_below(margin), False
    return (1.0, False, at_one) if at_one is not None else (0.0, False, None)


@dataclass(frozen=True, slots=True)
class _TestOutcome:
    """One C1 variant's outcome: its float choice, proof, failure and speed margin."""

    choice: _Choice | None
    cert: V2Certificate | None
    why: str
    margin: float | None
    capped: bool
    margin_cert: V2Certificate | None = None


def _claim(cert: V2Certificate | None) -> ProvedClaim | None:
    """What a V2 certificate proves (:mod:`omnicert.proofs.requirements`): its Ω = {V2 ≤ c}.

    :func:`_prove` has checked every requirement the spec declares (the ``min_region`` ball
    included), so a certificate of a spec that declares one holds it.
    """
    if cert is None:
        return None
    return ProvedClaim(
        cert.decay_rate,
        (cert.factor_lo, cert.factor_hi),
        cert.region_level,
        bool(cert.initial_error_inside),
        cert.torque_bound,
        True,
    )


def _speed_summary(margin: float | None, at: dict[str, Any] | None) -> str:
    return "" if margin is None else "; " + margin_tag(margin, at)


def analyse_corrected(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The corrected V2 certificate (sound, local), with both C1 variants and speed margins."""
    del ctx  # cheap (no SDP): every plan computes it whole
    p = _problem(spec)
    a = p.a
    bound23 = corrected_speed_bound_eq23(p.g.r_min, p.g.k2_min, a)
    pw = pointwise_margin(spec)
    tests: dict[str, _TestOutcome] = {}
    for test in ("eq23", "pointwise"):
        choice, cert, why = _certify_at(p, test, 1.0)

        def holds(k: float, test: str = test) -> bool:
            if spec.limits is not None or spec.requirements.min_region is not None:
                # The torque bound and the ball are part of the claim: only the exact proof
                # decides them.
                return _certify_at(p, test, k)[1] is not None
            return _meets(
                p, _best_choice(p, test, _factors(k), None if spec.initial_state else 0.0)
            )

        if spec.plant is not None:
            # No nominal claim covers the plant: box (omnicert.analyses.margins).
            tests[test] = _TestOutcome(choice, cert, why, None, False)
            continue
        margin, capped, margin_cert = _proved_margin(
            p, test, *_speed_margin(holds, cert is not None), cert
        )
        tests[test] = _TestOutcome(choice, cert, why, margin, capped, margin_cert)
    sharpest = (
        "pointwise" if tests["pointwise"].cert is not None or tests["eq23"].cert is None else "eq23"
    )
    best = tests[sharpest]
    cert, choice = best.cert, best.choice
    eps_c0 = p.eps_max
    interval = None
    v2_gammas = None
    if choice is not None:
        # det P = −γ1′ε² + γ2′ε of C2 at the chosen region (k = 1); C0-C2 hold for ε in
        # (0, min(C0 limit, γ2′/γ1′)).
        one = 1.0 + p.g.k1_min
        v2_gammas = (
            one * (p.d_max + 0.5 * a * choice.e_bar) + 0.25 * (p.g.r_max + a * p.n_star) ** 2,
            one * _beta_float(p, sharpest, (1.0,)),
        )
        hi = min(eps_c0, v2_gammas[1] / v2_gammas[0])
        interval = [0.0, hi] if hi > 0 else None
    record = {
        "eq23_bound": bound23,
        "eq23_holds": p.rho_star < bound23,
        "eq23_speed_margin": tests["eq23"].margin,
        "pointwise_margin": pw,
        "pointwise_holds": pw > 0,
        "pointwise_speed_margin": tests["pointwise"].margin,
        "test": sharpest,
        "epsilon": float(cert.epsilon) if cert else (choice.epsilon if choice else None),
        "epsilon_interval": interval,
        "epsilon_c0_limit": eps_c0,
        # det P = −γ1′ε² + γ2′ε of C2 at the chosen region (docs/paper-errata.md#v2-conditions), for
        # certificate with V2"), for the report's figure of det P against ε.
        "v2_gamma1": v2_gammas[0] if v2_gammas else None,
        "v2_gamma2": v2_gammas[1] if v2_gammas else None,
        "region_radius": float(cert.region_radius) if cert else None,
        "region_level": float(cert.region_level) if cert else None,
        "decay_rate": finite_or_none(float(cert.decay_rate)) if cert else None,
        "initial_error_inside": cert.initial_error_inside if cert else None,
        "speed_margin": best.margin,
        "speed_margin_capped": best.capped,
        "speed_margin_at": margin_at(spec, _claim(best.margin_cert)),
        "decay_rate_at": margin_at(spec, _claim(cert)),
        "speed_margin_reason": PLANT_NOT_COVERED if spec.plant is not None else None,
        "verified": "exact" if cert else "none",
        "local": True,
        "certified_peak_wheel_torque": (
            [float(cert.torque_bound)] * 3
            if cert is not None and cert.torque_bound is not None
            else None
        ),
    }
    if cert is not None:
        status = Status.CERTIFIED
        region = (
            "holding the initial error"
            if cert.initial_error_inside
            else f"‖e‖ ≤ {float(cert.region_radius):.3g}"
        )
        reason = (
            f"V2 certificate ({'pointwise C1' if sharpest == 'pointwise' else 'corrected (23)'}), "
            f"proved exactly: local exponential stability at rate {float(cert.decay_rate):.3g} 1/s "
            f"on Ω = {{V2 ≤ {float(cert.region_level):.4g}}} ({region})"
        )
        if best.margin is not None:
            reason += f"; speed margin ×{best.margin:.4g} " + margin_text(record["speed_margin_at"])
        summary = f"α = {float(cert.decay_rate):.3g} 1/s" + _speed_summary(
            best.margin, record["speed_margin_at"]
        )
    else:
        status = Status.NOT_CERTIFIED
        reason = f"V2 conditions not met: {best.why}"
        if pw <= 0:
            reason = f"V2 pointwise test fails: inf λmin(R + K2 + (a/2)F) = {pw:.4g} ≤ 0"
        summary = f"pointwise margin {pw:.4g} N s/m" + _speed_summary(
            best.margin, record["speed_margin_at"]
        )
    return AnalysisResult(
        name="closed_form_corrected",
        sound=True,
        status=status,
        reason=reason,
        margin=summary,
        record=record,
    )
