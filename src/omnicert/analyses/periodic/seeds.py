"""The seeds of the 6-dimensional periodic search: a P(t) to sample before the exact proof.

Two constructions of a periodic Lyapunov matrix for the linearised error dynamics
ė = A(x2*(t))e on one period (docs/methods/periodic.md#seeded), used by
:func:`omnicert.analyses.periodic.search_seeded_rate` and the region and speed-margin searches:

- :func:`floquet_seed`: P(t) = Σ d_i·Re(m_i(t)ᴴm_i(t)) from the periodic left Floquet vectors
  m_i(t), which decays at exactly the Floquet rate in its slowest mode; the weights d_i are
  chosen to make the grid the exact proof needs as small as possible;
- :func:`lyapunov_seed`: the periodic solution of the Lyapunov differential equation at a rate
  α_s below the Floquet rate, which holds the decrease condition pointwise with margin I.

A seed proves nothing: the search samples it on a grid, and only
:func:`omnicert.proofs.periodic.verify_periodic` on the rounded samples counts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec

__all__ = [
    "FLOQUET_GRID_FACTOR",
    "FloquetSeed",
    "LyapunovSeed",
    "a_lin_float",
    "floquet_seed",
    "lyapunov_seed",
]


def a_lin_float(spec: Spec) -> tuple[np.ndarray, np.ndarray]:
    """A(0) and A_lin(ê_i) = A(ê_i) − A(0) for i = 1..3 in floats.

    The float twin of the exact basis of :mod:`omnicert.proofs.periodic` (``_a_lin_basis``).
    """
    A0 = error_matrix(spec.robot, spec.gains, np.zeros(3))
    basis: np.ndarray = error_matrix(spec.robot, spec.gains, np.eye(3)) - A0
    return A0, basis


@dataclass(frozen=True, slots=True)
class LyapunovSeed:
    """The periodic solution of −Ṗ = (A + α_sI)ᵀP + P(A + α_sI) + I (docs/methods/periodic.md).

    For an exponentially stable periodic A(t) with Floquet rate λ > α_s the equation has a
    unique periodic solution P(t) = ∫_t^∞ Φ_sᵀ(τ, t)Φ_s(τ, t) dτ ≻ 0 (Φ_s the transition matrix
    of A + α_sI).  It satisfies the decrease condition pointwise with margin I at rate α_s, so
    its samples P(t_k) on a fine enough grid satisfy the interval conditions of
    :func:`verify_periodic` (the chord errors are O(h)).  Only the exact proof counts.

    Attributes
    ----------
    alpha
        α_s [1/s].
    solution
        The dense output of the backward integration over one period (phase → P).
    """

    alpha: float
    solution: Any
    t0: float
    period: float

    def at(self, theta: float) -> np.ndarray:
        """P at the phase θ ∈ [0, 1], symmetrised."""
        M = np.asarray(self.solution(self.t0 + theta * self.period), dtype=float).reshape(6, 6)
        out: np.ndarray = 0.5 * (M + M.T)
        return out


#: Sample times per period of the stiffness test of :func:`_stiff`.
_STIFF_SAMPLES = 64


def _stiff(A_s: Callable[[float], np.ndarray], t0: float, period: float) -> bool:
    """Whether the period is stiff for an explicit integrator: T·max|eig A(t)| > FLOQUET_STEPS.

    A light robot's yaw-rate mode decays at about 2·10³ 1/s while the Lyapunov seed is wanted
    at rates of 0.1 1/s: DOP853's step is then held to its stability interval (|hλ| ≲ 6) over
    the whole period, 10⁴–10⁵ steps.  Above the threshold the implicit Radau method, whose
    steps follow the slow solution, integrates the same equations (:func:`lyapunov_seed`).
    """
    rho = 0.0
    for j in range(_STIFF_SAMPLES):
        A = A_s(t0 + period * j / _STIFF_SAMPLES)
        rho = max(rho, float(np.max(np.abs(np.linalg.eigvals(A)))))
    return rho * period > FLOQUET_STEPS


def _lyapunov_jacobian(
    A_s: Callable[[float], np.ndarray],
) -> Callable[[float, np.ndarray], np.ndarray]:
    """The Jacobian −(I ⊗ Aᵀ + Aᵀ ⊗ I) of vec P ↦ vec(−(AᵀP + PA + I)) (row-major vec)."""
    eye = np.eye(6)

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        del y
        At = A_s(t).T
        out: np.ndarray = -(np.kron(At, eye) + np.kron(eye, At))
        return out

    return jac


def _stiff_monodromy(
    A_s: Callable[[float], np.ndarray],
    backward: Callable[[float, np.ndarray], np.ndarray],
    t0: float,
    period: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(M, W) of :func:`lyapunov_seed` by the implicit Radau method, for a stiff period.

    M = Φ_s(t0 + T, t0) from Φ̇ = A_sΦ (Jacobian I ⊗ A_s), and W = ∫Φ_sᵀΦ_s over the period as
    the value at t0 of the backward Lyapunov equation from P(t0 + T) = 0 (both linear, with
    exact Jacobians).  None when an integration fails.
    """
    from scipy.integrate import solve_ivp

    eye = np.eye(6)

    def forward(t: float, y: np.ndarray) -> np.ndarray:
        out: np.ndarray = (A_s(t) @ y.reshape(6, 6)).ravel()
        return out

    def forward_jac(t: float, y: np.ndarray) -> np.ndarray:
        del y
        out: np.ndarray = np.kron(A_s(t), eye)
        return out

    span = (t0, t0 + period)
    fw = solve_ivp(
        forward, span, eye.ravel(), method="Radau", jac=forward_jac, rtol=1e-10, atol=1e-12
    )
    if fw.status != 0:
        return None
    ww = solve_ivp(
        backward,
        span[::-1],
        np.zeros(36),
        method="Radau",
        jac=_lyapunov_jacobian(A_s),
        rtol=1e-10,
        atol=1e-12,
    )
    if ww.status != 0:
        return None
    return fw.y[:, -1].reshape(6, 6), ww.y[:, -1].reshape(6, 6)


def lyapunov_seed(spec: Spec, alpha: float) -> LyapunovSeed | None:
    """The periodic Lyapunov solution at rate α (:class:`LyapunovSeed`), or None.

    P(t0) solves the discrete Lyapunov equation X = MᵀXM + W with M = Φ_s(t0 + T, t0) and
    W = ∫ Φ_sᵀΦ_s over one period (both integrated forward at rtol 1e-10); P(t) is then
    integrated backward from P(t0 + T) = P(t0).  On a stiff period (:func:`_stiff`) the same
    equations are integrated by the implicit Radau method (:func:`_stiff_monodromy`).  None when
    α is not below the Floquet rate (P(t0) is not positive definite) or an integration fails.
    """
    from scipy.integrate import solve_ivp
    from scipy.linalg import solve_discrete_lyapunov

    ref = spec.trajectory
    T = ref.period
    if T is None:
        return None
    t0 = float(ref.start_time)
    A0, basis = a_lin_float(spec)
    A0_shift = A0 + alpha * np.eye(6)
    sample = ref.sampler()  # the integrators' scalar evaluation of x2*(t)

    def A_s(t: float) -> np.ndarray:
        v = sample(t)[1]
        out: np.ndarray = A0_shift + v[0] * basis[0] + v[1] * basis[1] + v[2] * basis[2]
        return out

    def backward(t: float, y: np.ndarray) -> np.ndarray:
        P = y.reshape(6, 6)
        A = A_s(t)
        out: np.ndarray = (-(A.T @ P + P @ A + np.eye(6))).ravel()
        return out

    if _stiff(A_s, t0, float(T)):
        got = _stiff_monodromy(A_s, backward, t0, float(T))
        if got is None:
            return None
        M, W = got
        method: dict[str, Any] = {"method": "Radau", "jac": _lyapunov_jacobian(A_s)}
    else:

        def forward(t: float, y: np.ndarray) -> np.ndarray:
            Phi = y[:36].reshape(6, 6)
            return np.concatenate([(A_s(t) @ Phi).ravel(), (Phi.T @ Phi).ravel()])

        y0 = np.concatenate([np.eye(6).ravel(), np.zeros(36)])
        fw = solve_ivp(forward, (t0, t0 + T), y0, method="DOP853", rtol=1e-10, atol=1e-12)
        if fw.status != 0 or not np.all(np.isfinite(fw.y[:, -1])):
            return None
        M = fw.y[:36, -1].reshape(6, 6)
        W = fw.y[36:, -1].reshape(6, 6)
        method = {"method": "DOP853"}
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(W))):
        return None
    if float(np.max(np.abs(np.linalg.eigvals(M)))) >= 1.0:
        return None
    P0 = np.asarray(solve_discrete_lyapunov(M.T, 0.5 * (W + W.T)), dtype=float)
    P0 = 0.5 * (P0 + P0.T)
    if not np.all(np.isfinite(P0)) or np.linalg.eigvalsh(P0)[0] <= 0:
        return None
    bw = solve_ivp(
        backward,
        (t0 + T, t0),
        P0.ravel(),
        rtol=1e-10,
        atol=1e-12 * float(np.abs(P0).max()),
        dense_output=True,
        **method,
    )
    if bw.status != 0:
        return None
    return LyapunovSeed(alpha, bw.sol, t0, float(T))


# -------------------------------------------------------------------------------------------
# The Floquet seed: a periodic P(t) built from the Floquet modes (docs/methods/floquet.md)
# -------------------------------------------------------------------------------------------

#: Steps per period of the Floquet seed's transition matrices (classical RK4 on each step).
FLOQUET_STEPS = 4096
#: Segments of the period in the Floquet seed's block-cyclic eigenproblem (:func:`_floquet_rows`).
FLOQUET_SEGMENTS = 8
#: Work of the weight search: Nelder–Mead evaluations of the predicted grid size, each on every
#: FLOQUET_WEIGHT_STRIDE-th step of the base grid.
FLOQUET_WEIGHT_EVALUATIONS = 60
FLOQUET_WEIGHT_STRIDE = 16
#: First grid of the Floquet seed: this many times its predicted size [intervals] (measured on
#: full symmetric gains on a lemniscate: 657 predicted, 874 needed after one refinement).
FLOQUET_GRID_FACTOR = 1.3


@dataclass(frozen=True, slots=True, eq=False)
class FloquetSeed:
    """P(t) = Σ_i d_i Re(m_i(t)ᴴm_i(t)) from the periodic left Floquet vectors m_i (6 rows).

    With M = Φ(t0 + T, t0) the monodromy, μ_i its multipliers and ν_i = log(μ_i)/T, the rows
    m_i(t) = e^{ν_i (t − t0)}·w_iΦ(t, t0)⁻¹ (w_i the left eigenvectors of M) are T-periodic and
    m_i(t)e(t) = e^{ν_i (t − t0)}·w_ie(t0) along every solution, so each term d_i|m_i e|² of
    V = eᵀP(t)e decays at exactly 2·Re ν_i, and V at the Floquet rate λ = −max Re ν_i
    (Floquet–Lyapunov, docs/methods/floquet.md): the seed has the most slack a periodic P can
    have in the slowest mode, where the Lyapunov seed (:class:`LyapunovSeed`) at a rate close
    to λ has almost none.  The weights d_i > 0 (equal within a complex pair) are free: they are
    chosen to minimise the grid size the interval conditions need (:func:`floquet_seed`).
    Only the exact proof counts.

    Attributes
    ----------
    rows, slopes
        m_i and ṁ_i = m_i(ν_iI − A(t)) at the FLOQUET_STEPS + 1 base times t0 + jT/FLOQUET_STEPS,
        shape (steps + 1, 6, 6) complex (row i of each 6×6 is mode i) [1, 1/s].
    weights
        d_i, shape (6,).
    period
        T [s].
    density
        The estimated least interval density ρ(t) at the base times [1/s]: the grid must have
        h(t) ≲ 1/ρ(t) (:func:`_grid_density`).
    predicted
        ∫ρ dt over a period: the predicted grid size [intervals].
    """

    rows: np.ndarray
    slopes: np.ndarray
    weights: np.ndarray
    period: float
    density: np.ndarray
    predicted: float

    def at(self, theta: float) -> np.ndarray:
        """P at the phase θ ∈ [0, 1], from the cubic Hermite interpolant of the rows m_i."""
        steps = self.rows.shape[0] - 1
        x = theta * steps
        j = min(math.floor(x), steps - 1)
        s = x - j
        h = self.period / steps
        m = (
            (2 * s**3 - 3 * s**2 + 1) * self.rows[j]
            + (s**3 - 2 * s**2 + s) * h * self.slopes[j]
            + (-2 * s**3 + 3 * s**2) * self.rows[j + 1]
            + (s**3 - s**2) * h * self.slopes[j + 1]
        )
        # Re(mᴴDm) of the Hermitian mᴴDm is symmetric.
        out: np.ndarray = np.real(np.einsum("i,ia,ib->ab", self.weights, m.conj(), m))
        return out

    def phases(self, n: int) -> tuple[Fraction, ...]:
        """About ``n`` intervals equidistributing the density, on the base grid's phases j/steps."""
        steps = self.rows.shape[0] - 1
        rho = self.density
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]))])
        cum /= cum[-1]
        cuts = np.searchsorted(cum, np.arange(1, n) / n)
        inner = sorted({int(j) for j in cuts if 0 < j < steps})
        return (Fraction(0), *(Fraction(j, steps) for j in inner), Fraction(1))


def _rk4_steps(Ak: np.ndarray, Am: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of Φ̇ = A(t)Φ from each time (A at the ends Ak, midpoints Am)."""
    eye = np.eye(Ak.shape[-1])
    k1 = Ak[:-1]
    k2 = Am @ (eye + 0.5 * h * k1)
    k3 = Am @ (eye + 0.5 * h * k2)
    k4 = Ak[1:] @ (eye + h * k3)
    out: np.ndarray = eye + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return out


def _substeps(A: np.ndarray, h: float) -> int:
    """RK4 substeps per base step: the least power of two with (h/n)·max|eig A(t)| ≤ 1.

    A light robot's yaw-rate mode is fast (about 2·10³ 1/s on a wheel inertia of 10⁻³ kg m²):
    one RK4 step of 1/4096 of a 10 s period is then outside RK4's stability interval (about
    2.8 on the negative real axis) and the transition matrices overflow.  h·|λ| ≤ 1 keeps every
    step stable and accurate (RK4's error per step is about (h|λ|)⁵/120).
    """
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    if not math.isfinite(rho) or h * rho <= 1.0:
        return 1
    return 1 << max(0, math.ceil(math.log2(h * rho)))


def _floquet_rows(
    A: np.ndarray, period: float, sub: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(multipliers μ_i, rates ν_i, rows m_i at the base times) of A at the base times, or None.

    ``A`` has shape (steps + 1, 6, 6) at t0 + jh, h = T/steps, plus the midpoints A(t0 + (j + ½)h)
    stacked after them (shape (2·steps + 1, 6, 6) in all).  Each step's transition matrix Φ_j is
    one classical RK4 step.  The monodromy itself is never formed: its multipliers can span more
    decades than double precision holds (eighteen on the coupled circle at 0.3 rad/s).  Instead,
    with the period cut into S = FLOQUET_SEGMENTS segments of transition matrices F_s, the
    left eigenvectors y = (y_0, …, y_{S−1}) of the block-cyclic matrix C (block (s + 1, s) is
    F_s, cyclically), y_{s+1}F_s = ζy_s, are the rows m(t_s) at the segment ends, with ζ^S = μ:
    the eigenvalues of C are the S-th roots of the multipliers, whose span is the S-th root of
    theirs.  Any root gives the same term |m e|² (the roots differ by the periodic phase
    e^{2πik(t − t0)/T}); one per distinct multiplier is kept, ν = S·log(ζ)/T.  Inside a segment
    the rows are propagated backward from its end, m(t) = e^{−νh}m(t + h)Φ, over T/S only.  None
    when a multiplier is not inside the unit circle or six distinct ones are not found.

    ``sub``, when given, is A at the ends and midpoints of n substeps of every base step
    (shape (2·n·steps + 1, 6, 6), as ``A`` for n·steps steps): each Φ_j is then the product of
    its n substeps' RK4 steps (:func:`_substeps`).
    """
    steps = (A.shape[0] - 1) // 2
    h = period / steps
    eye = np.eye(6)
    if sub is None:
        Phi = _rk4_steps(A[: steps + 1], A[steps + 1 :], h)
    else:
        fine = (sub.shape[0] - 1) // 2
        n = fine // steps
        small = _rk4_steps(sub[: fine + 1], sub[fine + 1 :], h / n).reshape(steps, n, 6, 6)
        Phi = small[:, 0]
        for i in range(1, n):
            Phi = small[:, i] @ Phi
    if not np.all(np.isfinite(Phi)):
        return None
    S = FLOQUET_SEGMENTS
    per = steps // S
    C = np.zeros((6 * S, 6 * S))
    for seg in range(S):
        F = eye
        for j in range(seg * per, (seg + 1) * per):
            F = Phi[j] @ F
        r = (seg + 1) % S
        C[6 * r : 6 * r + 6, 6 * seg : 6 * seg + 6] = F
    try:
        zeta, Y = np.linalg.eig(C.T)  # columns: yC = ζy, as yᵀ = Cᵀyᵀ
    except np.linalg.LinAlgError:  # no eigenvectors found: no seed
        return None
    if not np.all(np.isfinite(zeta)) or np.abs(zeta).max() >= 1.0:
        return None
    picked: list[int] = []
    mus: list[complex] = []
    for i in np.argsort(-np.abs(zeta), kind="stable"):
        mu_i = complex(zeta[i]) ** S
        if all(abs(mu_i - m) > 1e-6 * abs(m) for m in mus):
            picked.append(int(i))
            mus.append(mu_i)
        if len(picked) == 6:
            break
    if len(picked) < 6:
        return None
    mu = np.array(mus)
    nu = S * np.log(zeta[picked].astype(complex)) / period
    ends = Y[:, picked].T.reshape(6, S, 6)  # ends[i, s] = m_i(t_s)
    rows = np.zeros((steps + 1, 6, 6), dtype=complex)
    down = np.exp(-nu * h)[:, None]
    for seg in range(S):
        j_end = (seg + 1) * per
        rows[j_end] = ends[:, (seg + 1) % S]
        for j in range(j_end - 1, seg * per - 1, -1):
            rows[j] = down * (rows[j + 1] @ Phi[j])
    rows /= np.sqrt(np.mean(np.sum(np.abs(rows) ** 2, axis=2), axis=0))[None, :, None]
    return mu, nu, rows


def _grid_density(
    P: np.ndarray, Pd: np.ndarray, Pdd: np.ndarray, A: np.ndarray, h: float, alpha: float
) -> tuple[float, np.ndarray] | None:
    """(∫ρ dt, ρ) of a seed's P, Ṗ, P̈ at times h [s] apart, for the rate α [1/s], or None.

    On an interval of length h the chord slope ΔP/h differs from Ṗ at its ends by about
    ±(h/2)P̈, and the decrease conditions have the slack S = −(Ṗ + AᵀP + PA + 2αP) there: they
    hold while (h/2)·|P̈| ⪯ S, so the grid needs h(t) ≲ 1/ρ(t) with
    ρ = ½·max|eig(S^{−½}P̈S^{−½})|.  None when S is not positive definite somewhere (the seed
    does not reach α).  An estimate that orders the work.
    """
    S = -(Pd + np.transpose(A, (0, 2, 1)) @ P + P @ A + 2.0 * alpha * P)
    try:
        L = np.linalg.inv(np.linalg.cholesky(S))
    except np.linalg.LinAlgError:
        return None
    R = L @ Pdd @ np.transpose(L, (0, 2, 1))
    rho = 0.5 * np.abs(np.linalg.eigvalsh(R)).max(axis=1)
    return float(np.sum(0.5 * (rho[1:] + rho[:-1])) * h), rho


def floquet_seed(spec: Spec, target: float) -> FloquetSeed | None:
    """The Floquet seed (:class:`FloquetSeed`) for the rate ``target`` [1/s], or None.

    The weights: one per real mode or complex pair, the slowest fixed at 1 (V's scale is free),
    the others by a Nelder–Mead search of FLOQUET_WEIGHT_EVALUATIONS evaluations (work, never
    seconds) over their logarithms, minimising the predicted grid size ∫ρ dt
    (:func:`_grid_density`) on every FLOQUET_WEIGHT_STRIDE-th base time, with Ṗ and P̈ from
    ṁ = m(νI − A) and m̈ = ṁ(νI − A) − mȦ.  None when six distinct modes are not found
    (:func:`_floquet_rows`) or the seed does not reach ``target``.
    """
    from scipy.optimize import minimize

    ref = spec.trajectory
    T = ref.period
    if T is None:
        return None
    steps = FLOQUET_STEPS
    h = T / steps
    t = float(ref.start_time) + h * np.arange(steps + 1)
    times = np.concatenate([t, t[:-1] + 0.5 * h])
    A0, basis = a_lin_float(spec)
    sample = ref.sample(times)
    A = A0 + np.einsum("ni,ijk->njk", sample.velocity, basis)
    n_sub = _substeps(A, h)
    sub = None
    if n_sub > 1:
        tf = float(ref.start_time) + (h / n_sub) * np.arange(steps * n_sub + 1)
        fine = ref.sample(np.concatenate([tf, tf[:-1] + 0.5 * h / n_sub])).velocity
        sub = A0 + np.einsum("ni,ijk->njk", fine, basis)
    modes = _floquet_rows(A, T, sub)
    if modes is None:
        return None
    mu, nu, rows = modes
    A_base = A[: steps + 1]
    # ṁ = m(νI − A) and m̈ = ṁ(νI − A) − mȦ (Ȧ = A_lin(ẋ2*): A is affine in x2*).
    A_dot = np.einsum("ni,ijk->njk", sample.acceleration[: steps + 1], basis)
    slopes = nu[None, :, None] * rows - rows @ A_base
    curves = nu[None, :, None] * slopes - slopes @ A_base - rows @ A_dot
    groups: list[list[int]] = []
    for i in range(6):
        if any(i in g for g in groups):
            continue
        pair = [
            j
            for j in range(i + 1, 6)
            if mu[i].imag != 0 and abs(mu[j] - np.conj(mu[i])) <= 1e-9 * abs(mu[i])
        ]
        groups.append([i, *pair[:1]])

    def weights(x: np.ndarray) -> np.ndarray:
        d = np.ones(6)
        for g, xi in zip(groups[1:], x, strict=True):
            d[g] = math.exp(min(max(float(xi), -30.0), 30.0))
        return d

    def gram(d: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Re Σ_i d_i a_iᴴb_i at every time (a, b: rows i of each 6×6)."""
        out: np.ndarray = np.real(np.transpose(a.conj() * d[None, :, None], (0, 2, 1)) @ b)
        return out

    def density(d: np.ndarray, stride: int) -> tuple[float, np.ndarray] | None:
        m, dm, ddm = rows[::stride], slopes[::stride], curves[::stride]
        X, Z = gram(d, m, dm), gram(d, m, ddm)
        P = gram(d, m, m)
        Pd = X + np.transpose(X, (0, 2, 1))
        Pdd = Z + np.transpose(Z, (0, 2, 1)) + 2.0 * gram(d, dm, dm)
        return _grid_density(P, Pd, Pdd, A_base[::stride], h * stride, target)

    def predicted(x: np.ndarray) -> float:
        got = density(weights(x), FLOQUET_WEIGHT_STRIDE)
        return math.inf if got is None else got[0]

    x = np.zeros(len(groups) - 1)
    if x.size:
        if not math.isfinite(predicted(x)):
            return None
        found = minimize(
            predicted,
            x,
            method="Nelder-Mead",
            options={
                "maxfev": FLOQUET_WEIGHT_EVALUATIONS,
                "xatol": 1e-2,
                "fatol": 1e-3,
                # Steps of e (a factor 2.7 in each weight): the default simplex about 0 is 1e-4.
                "initial_simplex": np.vstack([x, x + np.eye(x.size)]),
            },
        )
        if math.isfinite(float(found.fun)):
            x = np.asarray(found.x, dtype=float)
    d = weights(x)
    full = density(d, 1)
    if full is None:
        return None
    # The scale of P is free: P(t) ⪰ I at the base times, the units of the search's absolute
    # margins (MARGIN, and Y's εI).
    d = d / float(np.linalg.eigvalsh(gram(d, rows, rows))[:, 0].min())
    return FloquetSeed(rows, slopes, d, float(T), full[1], full[0])
