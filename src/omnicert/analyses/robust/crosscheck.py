"""Robust analysis, the cross-checks (never certify): Floquet screens and simulations of the box.

The linearised Floquet rate of every corner of the physical box and of seeded random samples (a
fixed-step RK4 screen of the monodromy for all robots at once, an unstable one confirmed by
:func:`omnicert.analyses.linearised.floquet` at full tolerance) refutes ``robust_stability``; a
fixed-step RK4 integration of the exact mismatch error dynamics (docs/methods/robust.md;
validated against :func:`omnicert.analyses.simulation.simulate` of model (4) in the tests) at
the same robots gives the worst steady-state error observed, a lower bound of the truth beside
the certified upper bound, and their ratio (the conservatism).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from omnicert.analyses.records import finite_or_none
from omnicert.core.model import RobotParameters, matrix_G
from omnicert.core.plant import ParameterBox, effective_parameters
from omnicert.core.spec import Spec

__all__ = [
    "SAMPLES",
    "SEED",
    "CrossCheck",
    "Envelope",
    "cross_check",
    "floquet_screen",
    "simulate_mismatch",
]

FloatArray = npt.NDArray[np.float64]

#: Random robots drawn for the cross-checks inside ``check`` (the bench draws 50).
SAMPLES = 8
#: Seed of the sampled robots (deterministic).
SEED = 14
#: A Floquet rate below −this [1/s] on the RK4 screen is confirmed at full tolerance.
_SCREEN_TOL = 1e-3
#: Simulated steady state: the last period (or 10 s) of a horizon that lets the slowest
#: linearised mode fall by 10⁻⁶ (that allowance capped at 400 s; an aperiodic reference's moving
#: part is always simulated whole, as in docs/methods/simulation.md#horizon).
_SETTLE_DECADES = 12.0
_HORIZON_CAP = 400.0
#: Points of the stored ‖e1,xy‖ envelopes (the report's figure).
_ENVELOPE_POINTS = 400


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
    envelope
        The simulated ‖(e11, e12)‖ over time (the report's figure), or None.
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
    envelope: Envelope | None = None


@dataclass(frozen=True, slots=True)
class Envelope:
    """Simulated ‖(e11, e12)‖ over time, binned (each point the maximum over its bin) [s], [m].

    Attributes
    ----------
    times
        Bin start times [s].
    corners
        One series per corner robot of the box [m].
    samples_max
        The maximum over the sampled robots, per bin [m] (empty without samples).
    """

    times: tuple[float, ...]
    corners: tuple[tuple[float, ...], ...]
    samples_max: tuple[float, ...]


def _envelope(times: FloatArray, errors: FloatArray, corners: int) -> Envelope:
    """Bin-maximum envelopes of ‖e1,xy‖ (shape (m, n, 6) errors, the first ``corners`` robots)."""
    norms = np.linalg.norm(errors[:, :, :2], axis=2)
    m = len(times)
    edges = np.linspace(0, m, min(_ENVELOPE_POINTS, m) + 1).astype(int)
    edges = np.unique(edges)
    binned = np.maximum.reduceat(norms, edges[:-1], axis=0)
    t = times[edges[:-1]]
    corner_series = tuple(tuple(float(x) for x in binned[:, i]) for i in range(corners))
    rest = binned[:, corners:]
    samples = tuple(float(x) for x in rest.max(axis=1)) if rest.shape[1] else ()
    return Envelope(tuple(float(x) for x in t), corner_series, samples)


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
    horizon = min(_HORIZON_CAP, max(settle + window, 3 * window)) + extra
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
        envelope=_envelope(times, errors, len(box.corners())),
    )
