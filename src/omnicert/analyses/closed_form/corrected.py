"""The corrected V2 test: the float search for ε and ē, the speed margins, the analysis.

``closed_form_corrected`` is the minimal fix of the paper's test, V2 = ½e2ᵀDe2 +
½e1ᵀ(I+K1)e1 + εe1ᵀDe2 + ½εe1ᵀK2e1 (docs/paper-errata.md#v2), with its conditions
(docs/paper-errata.md#v2-conditions)

- C0: H2 = [[I + K1 + εK2, εD], [εD, D]] ≻ 0 (V2 > 0);
- C1: β > 0, with β either the corrected (23), λm(K2) + λm(R) − (a/2)ρ*, or the sharper
  pointwise bound inf_t λmin(R + K2 + (a/2)F(x2*(t)));
- C2: P = [[ε(1+λm(K1)), −(ε/2)(λM(R) + a n*)], [·, β − ε(λM(D) + (a/2)ē)]] ≻ 0;

under which every error in Ω = {V2 ≤ ½λmin(H2)ē²} (so ‖e1‖ ≤ ē) decays with the norm rate
α = λmin(P)/λmax(H2) (docs/methods/closed-forms.md#corrected).  The result is local.  This
module chooses ε and ē in floats to maximise the rate, and the speed margins
(docs/methods/closed-forms.md#speed-margin); before it may say "certified", every choice is
re-proved in exact rational arithmetic by :func:`omnicert.proofs.closed_form.prove_v2`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq

from omnicert.analyses.closed_form.paper import GainEigenvalues, corrected_speed_bound_eq23
from omnicert.analyses.context import Context
from omnicert.analyses.grid import largest_true
from omnicert.analyses.margins import PLANT_NOT_COVERED, margin_at, margin_tag, margin_text
from omnicert.analyses.records import (
    SPEED_CAP,
    AnalysisResult,
    ClosedFormCorrectedRecord,
    MarginAt,
    Status,
    finite_or_none,
)
from omnicert.core.model import matrix_F
from omnicert.core.spec import Spec
from omnicert.core.trajectory import planar_velocity_polygon
from omnicert.numeric.numbers import to_fmpq
from omnicert.proofs.closed_form import V2Candidate, V2Certificate, prove_v2
from omnicert.proofs.requirements import ProvedClaim
from omnicert.proofs.torque_bound import feedforward_sup

__all__ = ["analyse_corrected", "pointwise_margin", "v2_epsilon_limits"]

#: Resolution of the speed-factor grid on which bisections end: 2⁻¹⁶ of the search span, so
#: that a result does not depend on the bracket a search started from.
_SPEED_GRID_BITS = 16
#: Relative slack added to a region radius ē before it is proved exactly, so that float
#: rounding of V2(e0) cannot flip "inside" at the boundary.
_REGION_SLACK = 1e-7


def v2_epsilon_limits(spec: Spec) -> float:
    """Largest ε with H2(ε) ≻ 0 (C0), for any symmetric gains (float).

    For diagonal gains this is min_i (k2i + √(k2i² + 4 d_i (1 + k1i)))/(2 d_i)
    (V2 > 0 ⇔ 1 + k1i + εk2i − ε²d_i > 0); in general it is found by bisection on λmin(H2).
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
    Sampled densely over one period (or the waypoints' span), then refined.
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

    def holds_at(i: int) -> bool:
        return holds(_speed_grid(i, below))

    # The bisection's lo holds (k = 1, or below the declared speed k = 2⁻¹⁶, tried) and its hi,
    # grid point ``steps``, does not (k = 100, tried; below the declared speed k = 1).
    if not below and holds_at(steps):
        return SPEED_CAP, True
    if below and not holds_at(1):
        return 0.0, False
    return _speed_grid(largest_true(holds_at, 1 if below else 0, steps), below), False


def _prove(
    p: _Problem, test: str, factors: tuple[Fraction, ...], choice: _Choice
) -> tuple[V2Certificate | None, str]:
    """Re-prove a float V2 choice exactly (:func:`omnicert.proofs.closed_form.prove_v2`).

    Returns (certificate, '') or (None, why not).
    """
    candidate = V2Candidate(
        epsilon=choice.epsilon,
        e_bar=choice.e_bar,
        k1_min=p.g.k1_min,
        k2_min=p.g.k2_min,
        r_min=p.g.r_min,
        r_max=p.g.r_max,
        beta=_beta_float(p, test, [float(k) for k in factors]) if test == "pointwise" else None,
        polygon=p.polygon_fmpq,
        feedforward=p.feedforward,
    )
    return prove_v2(p.spec, test, factors, candidate)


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


def _speed_summary(margin: float | None, at: MarginAt | None) -> str:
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
        interval = (0.0, hi) if hi > 0 else None
    record = ClosedFormCorrectedRecord(
        eq23_bound=bound23,
        eq23_holds=p.rho_star < bound23,
        eq23_speed_margin=tests["eq23"].margin,
        pointwise_margin=pw,
        pointwise_holds=pw > 0,
        pointwise_speed_margin=tests["pointwise"].margin,
        test=sharpest,
        epsilon=float(cert.epsilon) if cert else (choice.epsilon if choice else None),
        epsilon_interval=interval,
        epsilon_c0_limit=eps_c0,
        # det P = −γ1′ε² + γ2′ε of C2 at the chosen region (docs/paper-errata.md#v2-conditions),
        # for the report's figure of det P against ε.
        v2_gamma1=v2_gammas[0] if v2_gammas else None,
        v2_gamma2=v2_gammas[1] if v2_gammas else None,
        region_radius=float(cert.region_radius) if cert else None,
        region_level=float(cert.region_level) if cert else None,
        decay_rate=finite_or_none(float(cert.decay_rate)) if cert else None,
        initial_error_inside=cert.initial_error_inside if cert else None,
        speed_margin=best.margin,
        speed_margin_capped=best.capped,
        speed_margin_at=margin_at(spec, _claim(best.margin_cert)),
        decay_rate_at=margin_at(spec, _claim(cert)),
        speed_margin_reason=PLANT_NOT_COVERED if spec.plant is not None else None,
        verified="exact" if cert else "none",
        local=True,
        certified_peak_wheel_torque=(
            (float(cert.torque_bound),) * 3
            if cert is not None and cert.torque_bound is not None
            else None
        ),
    )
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
            reason += f"; speed margin ×{best.margin:.4g} " + margin_text(record.speed_margin_at)
        summary = f"α = {float(cert.decay_rate):.3g} 1/s" + _speed_summary(
            best.margin, record.speed_margin_at
        )
    else:
        status = Status.NOT_CERTIFIED
        reason = f"V2 conditions not met: {best.why}"
        if pw <= 0:
            reason = f"V2 pointwise test fails: inf λmin(R + K2 + (a/2)F) = {pw:.4g} ≤ 0"
        summary = f"pointwise margin {pw:.4g} N s/m" + _speed_summary(
            best.margin, record.speed_margin_at
        )
    return AnalysisResult(
        name="closed_form_corrected",
        sound=True,
        status=status,
        reason=reason,
        margin=summary,
        record=record,
    )
