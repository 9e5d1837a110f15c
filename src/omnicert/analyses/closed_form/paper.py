"""The paper's closed-form test as printed: eq. (23), the γ's of eq. (28), the ε interval.

``closed_form_paper`` reproduces eq. (23) and the γ's of eq. (28) exactly as printed, labelled
for what they are: with the paper's own Lyapunov function (26)
(docs/paper-errata.md#proposition-8) det P → −λM(K1)²/4 < 0 as ε → 0, so "γ3 > 0"
(Proposition 8) certifies nothing.  It never certifies (docs/methods/closed-forms.md#paper).

The formulas are plain arithmetic on floats or float arrays, so that ``check`` (one spec,
:func:`analyse_paper`) and sweeps (a whole grid at once, :func:`paper_columns`) evaluate the very
same functions.  The gains' eigenvalue extremes (:class:`GainEigenvalues`) and the corrected
(23) bound are shared with the corrected test (:mod:`omnicert.analyses.closed_form.corrected`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from omnicert.analyses.context import Context
from omnicert.analyses.records import (
    SPEED_CAP,
    AnalysisResult,
    ClosedFormPaperRecord,
    Status,
    V26Corrected,
)
from omnicert.core.paper import AUDIT_COUNTEREXAMPLE
from omnicert.core.spec import Spec
from omnicert.docs_ref import docs_ref

__all__ = [
    "GainEigenvalues",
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
    "speed_bound_eq23",
]

# The records of both analyses: omnicert.analyses.records.closed_form.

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
    claim = "holds" if g3 > 0 and interval is not None else "fails"
    reason = (
        f"printed test of Proposition 8 {claim} (γ3 = {g3:.6g}), but it is not a valid "
        f"certificate ({docs_ref('paper-errata.md#proposition-8')})"
    )
    record = ClosedFormPaperRecord(
        eq23_bound=bound23,
        eq23_holds=n < bound23,
        gamma1=g1,
        gamma2=g2,
        gamma2_half_restored=g2h,
        gamma3=g3,
        gamma3_holds=g3 > 0,
        gamma3_bound=g3_bound,
        epsilon_interval=interval,
        epsilon_interval_half_restored=epsilon_interval(g1, g2h, g3),
        eq23_speed_margin=m23,
        gamma3_speed_margin=mg3,
        speed_margin=min(m23, mg3),
        speed_margin_capped=cap23 and capg3,
        e1_norm=e1,
        v26_corrected=V26Corrected(
            gamma1=c1,
            gamma2=c2,
            gamma3=c3,
            epsilon_interval=v26_interval,
            feasible=v26_interval is not None,
        ),
        why_unsound=AUDIT_COUNTEREXAMPLE,
    )
    summary = f"(23): ‖x2*‖ {n:.4g} vs {bound23:.4g}; γ3 = {g3:.4g}"
    return AnalysisResult(
        name="closed_form_paper",
        sound=False,
        status=Status.INFORMATIONAL,
        reason=reason,
        margin=summary,
        record=record,
    )
