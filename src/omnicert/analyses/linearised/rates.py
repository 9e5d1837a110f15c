"""The true decay rate of the linearised error dynamics: eigenvalues, Floquet multipliers.

The tracking-error dynamics of (29), linearised along the reference, are the linear
time-varying system (docs/paper-errata.md#error-dynamics, with the quadratic term C(e2)e2 dropped)

    ė = A(x2*(t)) e,   A(s) = [[0, I], [−D⁻¹(I + K1), −D⁻¹(R + K2 − a G(s))]],

from :func:`omnicert.core.error_dynamics.error_matrix`.  A is affine in s, so it is stored once as
A(s) = A₀ + s₁A₁ + s₂A₂ + s₃A₃ (:class:`AffineErrorMatrix`).  :func:`linearised_rate` computes
the true rate by the reference's kind (docs/methods/floquet.md#what):

- **Constant reference velocity** (line, standstill): −max Re λ(A(x2*)) exactly (method
  ``"eigenvalues"``, docs/methods/floquet.md#constant).
- **Periodic reference** of period T: α = −ln(max|μᵢ|)/T from the Floquet multipliers μᵢ, the
  eigenvalues of the monodromy Φ(T) (method ``"floquet"``, docs/methods/floquet.md#periodic).
  Φ(T) is integrated with ``solve_ivp`` (DOP853) at two tolerances; their difference is the
  ``error_estimate`` the verdict adds to its contradiction tolerance.
- **Circle at a constant yaw rate w, gains without x–φ or y–φ coupling**: the monodromy is
  block-triangular with constant diagonal blocks, and the rate is −max Re λ(A(0, 0, w)) with no
  integration (method ``"block_eigenvalues"``; docs/methods/floquet.md#block-triangular-circles).
- **Aperiodic reference** (a waypoint spline that holds still after its last row): the uniform
  exponential rate is set by the rest state alone, −max Re λ(A(x2*_rest)), with the transient
  gain and average rate over the spline's window (fourth-order Magnus steps) recorded beside it
  (method ``"transition_matrix"``, docs/methods/floquet.md#aperiodic).
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import numpy.typing as npt

from omnicert.core.error_dynamics import error_matrix
from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.spec import Spec
from omnicert.core.trajectory import Reference
from omnicert.errors import SolverFailure

__all__ = [
    "FLOQUET_ATOL",
    "FLOQUET_RTOL",
    "AffineErrorMatrix",
    "ComplexArray",
    "FloatArray",
    "FloquetResult",
    "LinearisedRate",
    "decay_rate",
    "eigenvalue_rate",
    "floquet",
    "linearised_rate",
    "spec_rate",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

#: Tolerances of the monodromy integration.  The rate's error is far below 1e-6 relative (the
#: verdict's tolerance) at these; the second, looser run only measures that error.
FLOQUET_RTOL = 1e-10
FLOQUET_ATOL = 1e-13
_LOOSE_RTOL = 1e-8
_LOOSE_ATOL = 1e-11
#: Largest |α|·(segment length): a segment's transition matrix then keeps its slowest entries
#: above e⁻⁵ of its identity start, far above the absolute tolerance, so the integration stays
#: relatively accurate however long the period.
_SEGMENT_EXPONENT = 5.0
_MAX_SEGMENTS = 4096
#: Stiffness ratio max|λ|·T above which the implicit Radau method replaces DOP853.
_STIFF_RATIO = 2.0e4
#: Warning categories that say nothing about the numbers (library deprecations): ignored.
_NOT_NUMERICAL = (DeprecationWarning, PendingDeprecationWarning, FutureWarning)
#: Pieces of an aperiodic window at whose ends the transient gain ‖Φ(t, t0)‖₂ is sampled.
_WINDOW_PIECES = 64
#: Largest h·‖A‖ of a Magnus step of the aperiodic window's transition matrix (the local error
#: is O((h‖A‖)⁵) times the relative change of A over the step, small on a spline); the
#: window's transient gain and rate agree with DOP853 runs at rtol 1e-10 to ~1e-9 relative.
_MAGNUS_THETA = 0.25


# -------------------------------------------------------------------------------------------
# The affine error matrix
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class AffineErrorMatrix:
    """A(s) = A₀ + Σᵢ sᵢ Aᵢ of the linearised error dynamics (docs/paper-errata.md#error-dynamics).

    Attributes
    ----------
    constant
        A₀ = A(0), shape (6, 6) [1/s², 1/s].
    slopes
        A₁, A₂, A₃, shape (3, 6, 6): ∂A/∂sᵢ [1/s per unit of sᵢ].
    inertia
        Diagonal of D [kg, kg, kg m²], for the disturbance input of the frozen-time systems.
    """

    constant: FloatArray
    slopes: FloatArray
    inertia: FloatArray

    @classmethod
    def from_spec(cls, robot: RobotParameters, gains: Gains) -> AffineErrorMatrix:
        """Tabulate A from :func:`~omnicert.core.error_dynamics.error_matrix` (affine in s)."""
        a0 = error_matrix(robot, gains, np.zeros(3))
        slopes = error_matrix(robot, gains, np.eye(3)) - a0
        return cls(constant=a0, slopes=slopes, inertia=np.diag(robot.inertia).copy())

    def at(self, s: npt.ArrayLike) -> FloatArray:
        """A(s) for s of shape (..., 3) → (..., 6, 6)."""
        sv = np.asarray(s, dtype=float)
        out: FloatArray = self.constant + np.tensordot(sv, self.slopes, axes=1)
        return out


def _velocity_function(reference: Reference) -> Callable[[float], FloatArray]:
    """x2*(t) at one time, by the reference's scalar evaluation (the integrators' form).

    :meth:`~omnicert.core.trajectory.Reference.sampler` gives :meth:`sample`'s values without its
    per-call array set-up: on a circle the monodromy integration takes about a tenth of the
    time (0.72 → 0.06 s on tests/analyses/periodic_cases/coupled-circle-start.yaml, with the
    same multipliers to the last bit there).
    """
    one = reference.sampler()

    def velocity(t: float) -> FloatArray:
        v: FloatArray = one(t)[1]
        return v

    return velocity


# -------------------------------------------------------------------------------------------
# Transition matrices and Floquet multipliers
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Transition:
    """Φ(t1, t0) = exp(log_scale)·matrix, kept scaled so that long horizons cannot underflow."""

    matrix: FloatArray
    log_scale: float
    nfev: int
    method: str


def _transition(
    affine: AffineErrorMatrix,
    reference: Reference,
    t0: float,
    t1: float,
    segments: int,
    rtol: float,
    atol: float,
    stiff: bool,
) -> _Transition:
    from scipy.integrate import solve_ivp

    velocity = _velocity_function(reference)

    def rhs(t: float, y: FloatArray) -> FloatArray:
        out: FloatArray = (affine.at(velocity(t)) @ y.reshape(6, 6)).ravel()
        if not np.all(np.isfinite(out)):
            # A NaN derivative would make the step-size control loop forever: stop here.
            raise SolverFailure(f"non-finite transition-matrix derivative at t = {t:.6g} s")
        return out

    def jac(t: float, y: FloatArray) -> FloatArray:
        # d vec(AΦ)/d vec(Φ) for row-major vec is A ⊗ I₆.
        out: FloatArray = np.kron(affine.at(velocity(t)), np.eye(6)).astype(float)
        return out

    method = "Radau" if stiff else "DOP853"
    extra: dict[str, Any] = {"jac": jac} if stiff else {}
    edges = np.linspace(t0, t1, max(1, segments) + 1)
    matrix: FloatArray = np.eye(6)
    log_scale = 0.0
    nfev = 0
    for a, b in itertools.pairwise(edges):
        if b <= a:
            continue
        with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"):
            warnings.simplefilter("always")
            sol = solve_ivp(
                rhs,
                (float(a), float(b)),
                np.eye(6).ravel(),
                method=method,
                rtol=rtol,
                atol=atol,
                **extra,
            )
        nfev += int(sol.nfev)
        if sol.status != 0:
            raise SolverFailure(
                f"transition-matrix integration stopped at t = {sol.t[-1]:.6g} s of "
                f"[{a:.6g}, {b:.6g}] s: {sol.message}"
            )
        step = sol.y[:, -1].reshape(6, 6)
        if not np.all(np.isfinite(step)):
            raise SolverFailure("transition-matrix integration produced non-finite values")
        numerical = [w for w in caught if not issubclass(w.category, _NOT_NUMERICAL)]
        if numerical:
            raise SolverFailure(f"transition-matrix integration warned: {numerical[0].message}")
        matrix = step @ matrix
        scale = float(np.abs(matrix).max())
        if scale == 0.0 or not math.isfinite(scale):
            raise SolverFailure("transition matrix underflowed or overflowed")
        matrix = matrix / scale
        log_scale += math.log(scale)
    return _Transition(matrix, log_scale, nfev, method)


@dataclass(frozen=True, slots=True)
class FloquetResult:
    """Floquet multipliers of one period.

    Attributes
    ----------
    log_multipliers
        ln μᵢ (complex logarithms of the monodromy's eigenvalues, so that multipliers far
        below the float range stay representable), shape (6,).
    period
        T [s].
    decay_rate
        α = −ln(max|μᵢ|)/T [1/s]; negative means unstable.
    segments
        Pieces the period was integrated in.
    nfev
        Right-hand-side evaluations.
    method
        The ``solve_ivp`` method used.
    """

    log_multipliers: ComplexArray
    period: float
    decay_rate: float
    segments: int
    nfev: int
    method: str

    @property
    def multipliers(self) -> ComplexArray:
        """μᵢ [-] (0 where they underflow)."""
        with np.errstate(under="ignore", over="ignore"):
            out: ComplexArray = np.exp(self.log_multipliers)
        return out

    @property
    def exponents(self) -> FloatArray:
        """Floquet exponents Re(ln μᵢ)/T [1/s], in decreasing order."""
        out: FloatArray = np.sort(self.log_multipliers.real / self.period)[::-1]
        return out


def floquet(
    robot: RobotParameters,
    gains: Gains,
    reference: Reference,
    *,
    rtol: float = FLOQUET_RTOL,
    atol: float = FLOQUET_ATOL,
) -> FloquetResult:
    """Floquet multipliers and decay rate of the linearised error dynamics over one period.

    Parameters
    ----------
    robot, gains
        The closed loop (29).
    reference
        A periodic reference (``reference.period`` not None).
    rtol, atol
        ``solve_ivp`` tolerances of the monodromy integration.

    Returns
    -------
    FloquetResult
        With α = −ln(max|μᵢ|)/T [1/s].

    Raises
    ------
    ValueError
        When the reference is not periodic.
    SolverFailure
        When the integration fails.

    Notes
    -----
    The number of segments is chosen so that |α|·T/segments ≤ 5 (first from the frozen-time
    abscissae, then checked against the computed α and redone if needed), which keeps every
    segment's slowest mode well above the absolute tolerance.  The stiff Radau method is used
    when max|λ|·T over the frozen-time matrices exceeds 2·10⁴.
    """
    period = reference.period
    if period is None:
        raise ValueError("Floquet multipliers need a periodic reference")
    affine = AffineErrorMatrix.from_spec(robot, gains)
    t0 = reference.start_time
    times = t0 + np.linspace(0.0, period, 33)
    mats = affine.at(reference.sample(times).velocity)
    eig = np.linalg.eigvals(mats)
    stiff = float(np.abs(eig).max()) * period > _STIFF_RATIO
    scale = float(np.abs(eig.real.max(axis=-1)).max())
    segments = _segments_for(scale * period)
    for _ in range(3):
        tr = _transition(affine, reference, t0, t0 + period, segments, rtol, atol, stiff)
        with np.errstate(divide="ignore"):
            logs = np.log(np.linalg.eigvals(tr.matrix).astype(complex)) + tr.log_scale
        top = float(logs.real.max())
        rate = -top / period
        needed = _segments_for(abs(rate) * period)
        if needed <= segments or segments >= _MAX_SEGMENTS:
            break
        segments = needed
    if not math.isfinite(rate):
        raise SolverFailure("the monodromy matrix is singular to working precision")
    return FloquetResult(logs, period, rate, segments, tr.nfev, tr.method)


def _segments_for(exponent: float) -> int:
    if not math.isfinite(exponent):
        return _MAX_SEGMENTS
    return int(min(_MAX_SEGMENTS, max(1, math.ceil(exponent / _SEGMENT_EXPONENT))))


def eigenvalue_rate(matrix: FloatArray) -> tuple[float, float, ComplexArray]:
    """Exact rate −max Re λ(A) of a constant system, its error estimate, and the poles.

    The error estimate is the first-order perturbation bound ε_mach·‖A‖₂·κ(λ) of the
    rightmost eigenvalues, with κ(λ) = 1/|yᴴx| from unit left and right eigenvectors.

    Parameters
    ----------
    matrix
        A, shape (6, 6) [1/s].

    Returns
    -------
    rate, error, poles
        [1/s], [1/s], and the eigenvalues [1/s] sorted by decreasing real part.
    """
    from scipy.linalg import eig

    w, vl, vr = eig(matrix, left=True, right=True)
    order = np.argsort(-w.real)
    w, vl, vr = w[order], vl[:, order], vr[:, order]
    top = w.real[0]
    rightmost = np.abs(w.real - top) <= 1e-9 * max(1.0, abs(top))
    with np.errstate(divide="ignore"):
        kappa = 1.0 / np.abs(np.sum(vl.conj() * vr, axis=0))
    cond = float(np.max(np.where(rightmost, kappa, 0.0)))
    if not math.isfinite(cond):
        cond = 1e16
    err = float(np.finfo(float).eps * np.linalg.norm(matrix, 2) * max(cond, 1.0))
    poles: ComplexArray = w.astype(complex)
    return float(-top), err, poles


# -------------------------------------------------------------------------------------------
# The rate of a reference, whatever its kind
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LinearisedRate:
    """The true linearised decay rate of one reference, with how it was found.

    Attributes
    ----------
    decay_rate
        α [1/s]; negative means unstable.
    method
        ``"floquet"``, ``"eigenvalues"`` or ``"transition_matrix"`` (module docstring).
    error_estimate
        Estimated absolute error of α [1/s], or None when not estimated.
    floquet
        The Floquet result (periodic references).
    poles
        Eigenvalues of the constant (or rest-state) matrix [1/s] (other references).
    window
        (t0, t1) of an aperiodic reference's moving part [s].
    transient_gain
        sup‖Φ(t, t0)‖₂ over the window (aperiodic references) [-].
    window_rate
        −ln‖Φ(t1, t0)‖₂/(t1 − t0), the average rate over the window [1/s].
    """

    decay_rate: float
    method: str
    error_estimate: float | None
    floquet: FloquetResult | None = None
    poles: ComplexArray | None = None
    window: tuple[float, float] | None = None
    transient_gain: float | None = None
    window_rate: float | None = None


def _aperiodic_window(reference: Reference) -> tuple[float, float]:
    """(start, end) of the part of an aperiodic reference that moves [s]."""
    t0 = reference.start_time
    end = reference.moving_end
    return t0, t0 if end is None else max(t0, end)


def linearised_rate(
    robot: RobotParameters,
    gains: Gains,
    reference: Reference,
    *,
    error_estimate: bool = True,
) -> LinearisedRate:
    """Compute the true decay rate of the linearised error dynamics along ``reference``.

    Parameters
    ----------
    robot, gains
        The closed loop (29).
    reference
        Any reference (constant-velocity, periodic or aperiodic).
    error_estimate
        For periodic references, also integrate at a looser tolerance and report the
        difference as the error estimate (doubles the cost).

    Raises
    ------
    SolverFailure
        When an integration fails, or an aperiodic reference has no constant rest state.
    """
    affine = AffineErrorMatrix.from_spec(robot, gains)
    constant = reference.constant_velocity()
    if constant is not None:
        rate, eig_err, poles = eigenvalue_rate(affine.at([float(x) for x in constant]))
        return LinearisedRate(rate, "eigenvalues", eig_err, poles=poles)
    circle = reference.planar_velocity_circle()
    if circle is not None and reference.period is not None and gains.phi_decoupled:
        # Block-triangular monodromy (module docstring): the rate is exact, no integration.
        rate, eig_err, poles = eigenvalue_rate(affine.at([0.0, 0.0, float(circle[1])]))
        return LinearisedRate(rate, "block_eigenvalues", eig_err, poles=poles)
    if reference.period is not None:
        fl = floquet(robot, gains, reference)
        err: float | None = None
        if error_estimate:
            loose = floquet(robot, gains, reference, rtol=_LOOSE_RTOL, atol=_LOOSE_ATOL)
            err = abs(loose.decay_rate - fl.decay_rate)
        return LinearisedRate(fl.decay_rate, "floquet", err, floquet=fl)
    return _aperiodic_rate(affine, reference)


def _magnus_steps(affine: AffineErrorMatrix, reference: Reference, edges: FloatArray) -> FloatArray:
    """exp(Ω_k) of fourth-order Magnus steps covering [edges[0], edges[-1]], shape (n, 6, 6).

    Each interval between consecutive ``edges`` (which hold every breakpoint of x2*, so A(t)
    is smooth inside) is cut into steps of length h with h·‖A‖ ≤ ``_MAGNUS_THETA``; on each,
    with A± = A(x2*(t + (1/2 ± √3/6) h)) at the two Gauss points,

        Ω = (h/2)(A₊ + A₋) + (√3/12) h² [A₊, A₋]

    (Blanes, Casas, Oteo & Ros, Phys. Rep. 470 (2009), the order-4 Magnus integrator:
    Φ(t + h, t) = exp(Ω) + O(h⁵)).  The exponentials are computed in one batched call.
    """
    lengths = np.diff(edges)
    counts = _magnus_counts(affine, reference, edges)
    starts = np.repeat(edges[:-1], counts)
    h = np.repeat(lengths / counts, counts)
    starts = starts + h * (np.arange(h.size) - np.repeat(np.cumsum(counts) - counts, counts))
    root = math.sqrt(3.0) / 6.0
    v = reference.sample(np.concatenate([starts + (0.5 - root) * h, starts + (0.5 + root) * h]))
    a_lo = affine.at(v.velocity[: h.size])
    a_hi = affine.at(v.velocity[h.size :])
    hh = h[:, None, None]
    omega = 0.5 * hh * (a_lo + a_hi) + (math.sqrt(3.0) / 12.0) * hh * hh * (
        a_hi @ a_lo - a_lo @ a_hi
    )
    return _expm_small(omega)


def _aperiodic_rate(affine: AffineErrorMatrix, reference: Reference) -> LinearisedRate:
    t0, t1 = _aperiodic_window(reference)
    tail = reference.sample(np.array([t1 + 1.0, t1 + 2.0, 2.0 * t1 + 10.0])).velocity
    if np.abs(tail - tail[0]).max() > 1e-12 * max(1.0, float(np.abs(tail).max())):
        raise SolverFailure(
            "an aperiodic reference without a constant rest state has no linearised rate"
        )
    rate, err, poles = eigenvalue_rate(affine.at(tail[0]))
    if t1 <= t0:
        return LinearisedRate(rate, "eigenvalues", err, poles=poles)
    # Φ(t, t0) over the moving window by Magnus steps between the reference's breakpoints,
    # kept as e^L·M with ‖M‖₂ = 1 so that long windows cannot overflow; its norm is sampled at
    # the ends of 64 equal pieces (their ends are among the steps' edges).
    pieces = np.linspace(t0, t1, _WINDOW_PIECES + 1)
    edges = np.unique(np.concatenate([pieces, reference.breakpoints(t0, t1)]))
    steps = _magnus_steps(affine, reference, edges)
    if not np.all(np.isfinite(steps)):
        raise SolverFailure("the window's transition matrix overflowed")
    ends = np.cumsum(
        _magnus_counts(affine, reference, edges)
    )  # index (exclusive) of the last step of each interval
    sample_at = set(np.searchsorted(edges, pieces[1:]).tolist())
    matrix = np.eye(6)
    log_norm = 0.0
    peak_log = 0.0
    k = 0
    for j, end in enumerate(ends.tolist(), start=1):
        for step in steps[k:end]:
            matrix = step @ matrix
        k = end
        scale = float(np.abs(matrix).max())
        if scale == 0.0 or not math.isfinite(scale):
            raise SolverFailure("the window's transition matrix underflowed or overflowed")
        matrix = matrix / scale
        log_norm += math.log(scale)
        if j in sample_at:
            peak_log = max(peak_log, log_norm + math.log(float(np.linalg.norm(matrix, 2))))
    final_log = log_norm + math.log(float(np.linalg.norm(matrix, 2)))
    return LinearisedRate(
        rate,
        "transition_matrix",
        err,
        poles=poles,
        window=(t0, t1),
        transient_gain=math.exp(min(peak_log, 700.0)),
        window_rate=-final_log / (t1 - t0),
    )


def _magnus_counts(
    affine: AffineErrorMatrix, reference: Reference, edges: FloatArray
) -> npt.NDArray[np.int64]:
    """Magnus steps per interval of ``edges``, so that h·‖A‖₂ ≤ ``_MAGNUS_THETA`` on each.

    ‖A(s)‖₂ ≤ ‖A₀‖₂ + Σᵢ|sᵢ|·‖Aᵢ‖₂, with |sᵢ| taken at the intervals' ends and midpoints
    (an accuracy setting, not a proof: the steps only have to be short enough).
    """
    mids = 0.5 * (edges[:-1] + edges[1:])
    v = np.abs(reference.sample(np.concatenate([edges[:-1], mids, edges[1:]])).velocity)
    n = edges.size - 1
    s_max = np.maximum(np.maximum(v[:n], v[n : 2 * n]), v[2 * n :])
    norms = np.array([np.linalg.norm(m, 2) for m in affine.slopes])
    bound = float(np.linalg.norm(affine.constant, 2)) + s_max @ norms
    out: npt.NDArray[np.int64] = np.maximum(
        1, np.ceil(np.diff(edges) * bound / _MAGNUS_THETA)
    ).astype(np.int64)
    return out


def _expm_small(omega: FloatArray) -> FloatArray:
    """exp(Ω) for a stack of matrices with ‖Ω‖₂ ≤ ~0.3, by its Taylor series to degree 14.

    The truncation is below 0.3¹⁵/15! ≈ 1e-20 of the identity; one batched product per degree
    (scipy's expm loops over a stack in Python, one Padé solve per matrix).
    """
    out = np.broadcast_to(np.eye(omega.shape[-1]), omega.shape).copy()
    term = out.copy()
    for k in range(1, 15):
        term = term @ omega / k
        out += term
    return out


# -------------------------------------------------------------------------------------------
# The rate of a spec
# -------------------------------------------------------------------------------------------


def spec_rate(spec: Spec) -> LinearisedRate:
    """The true linearised rate of the declared case, with its error estimate.

    The fact the pipeline shares between analyses (:class:`~omnicert.analyses.context.Context`).
    """
    return linearised_rate(spec.robot, spec.gains, spec.trajectory)


def decay_rate(spec: Spec, factor: float | Fraction = 1.0) -> float:
    """Return the true linearised rate α(k) [1/s] of the declared reference run k times faster.

    The rate that a certificate's α may never exceed (docs/verdicts.md#internal-error): the Floquet
    rate for periodic references, the exact eigenvalue rate for constant ones, the rest state's
    rate for aperiodic ones (module docstring).  Negative means unstable.  Does not import
    python-control; one tolerance only (no error estimate), for plots of α against speed.

    Parameters
    ----------
    spec
        The validated spec.
    factor
        Speed factor k > 0 (``spec.trajectory.scaled(k)``).

    Raises
    ------
    ValueError
        When k ≤ 0.
    SolverFailure
        When an integration fails.
    """
    k = factor if isinstance(factor, Fraction) else Fraction(float(factor))
    if k <= 0:
        raise ValueError(f"the speed factor must be > 0, got {float(k):g}")
    ref = spec.trajectory.scaled(k)
    return linearised_rate(spec.robot, spec.gains, ref, error_estimate=False).decay_rate
