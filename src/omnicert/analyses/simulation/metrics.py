"""Metrics of one finished run: final error, ISE, settling time, peak and first excess torques.

With e = (e1, e2) = (q − q_d, q̇ − q̇_d) (docs/methods/simulation.md#metrics):

- final error ‖e(T_end)‖ [SI, mixed units as in the paper];
- ISE ∫‖e1,xy‖² dt [m² s] and ∫e13² dt [rad² s];
- 2% settling time: the last time ‖e1‖ exceeds 2% of ‖e1(0)‖ [s] (null when e1(0) = 0, or
  when it never settles within the horizon);
- peak |τᵢ| per wheel, the wheel and time of the largest (wheels numbered 1-3 as τ1..τ3 of
  eq. (4)); refined between samples of the dense output;
- the first time a wheel torque exceeds a declared limit, decided as the refined peaks are.

Each is located on a grid of the dense output (the solver's steps and their quarters, a
uniform grid, and enough samples per period of a periodic reference), then refined by scipy's
bounded scalar search or ``brentq``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from omnicert.analyses.simulation.integrate import SETTLE_FRACTION, FloatArray, Run

__all__ = ["RunMetrics", "run_metrics"]

#: Dense-output samples on which peaks, settling and exceedances are located (then refined).
_DENSE_POINTS = 4001
#: Samples per period of a periodic reference on that grid, and the most grid samples: the
#: steps of the error coordinates are long where the error is small, so the grid does not rely
#: on them to resolve the reference's feed-forward torques.
_PER_PERIOD = 64
_MAX_GRID = 200_001


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """Metrics of one finished run (module docstring; docs/methods/simulation.md#metrics).

    Attributes
    ----------
    final_error
        ‖e(T_end)‖ [SI].
    ise_position, ise_heading
        ∫‖e1,xy‖² dt [m² s], ∫e13² dt [rad² s].
    settling_time
        Last time ‖e1‖ > 2% of ‖e1(0)‖, from the start [s]; None when e1(0) = 0 or not settled.
    peak_wheel_torque
        max_t |τᵢ(t)| for each wheel [N m].
    peak_wheel
        Wheel (1-3) of the largest peak.
    peak_time
        Time of the largest peak, from the start [s].
    grid
        Dense sample times [s] (solver steps and a uniform grid).
    """

    final_error: float
    ise_position: float
    ise_heading: float
    settling_time: float | None
    peak_wheel_torque: tuple[float, float, float]
    peak_wheel: int
    peak_time: float
    grid: FloatArray


def _grid(run: Run) -> FloatArray:
    """Sample times of the metrics [s].

    The steps and their quarters, a uniform grid, and at least ``_PER_PERIOD`` samples per
    period of a periodic reference (up to ``_MAX_GRID``).
    """
    t0, t1 = float(run.t[0]), float(run.t[-1])
    quarters = (run.t[:-1, None] + np.diff(run.t)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
    n = _DENSE_POINTS
    period = run.reference.period
    if period is not None and period > 0.0:
        n = max(n, min(_MAX_GRID, math.ceil((t1 - t0) / period * _PER_PERIOD) + 1))
    out: FloatArray = np.unique(np.concatenate([run.t, quarters, np.linspace(t0, t1, n)]))
    return out


def _refine_max(
    f: Callable[[float], float], lo: float, hi: float, best: float
) -> tuple[float, float]:
    """Maximise f on [lo, hi] by a bounded scalar search; return (value, t), not below best."""
    from scipy.optimize import minimize_scalar

    if hi <= lo:
        return best, lo
    res = minimize_scalar(
        lambda t: -f(t),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-10 * max(1.0, abs(hi))},
    )
    return -float(res.fun), float(res.x)


def _crossing(f: Callable[[float], float], lo: float, hi: float) -> float:
    """Return a root of f between lo (f > 0) and hi (f ≤ 0), found by brentq."""
    from scipy.optimize import brentq

    if f(hi) > 0.0 or f(lo) <= 0.0:
        return lo
    return float(brentq(f, lo, hi, xtol=1e-12 * max(1.0, abs(hi))))


def run_metrics(run: Run) -> RunMetrics:
    """Compute the metrics of a successful run (see :class:`RunMetrics`)."""
    grid = _grid(run)
    t0 = float(run.t[0])
    e1, e2 = run.errors(grid)
    final = float(np.linalg.norm(np.concatenate([e1[-1], e2[-1]])))
    y_end = run.y[:, -1]
    # Settling: last crossing of the 2% band of ‖e1(0)‖.
    n1 = np.linalg.norm(e1, axis=1)
    settling: float | None = None
    threshold = SETTLE_FRACTION * float(n1[0])
    if n1[0] > 0.0:
        above = np.nonzero(n1 > threshold)[0]
        last = int(above[-1]) if above.size else 0
        if last < grid.size - 1:

            def excess(t: float) -> float:
                a, _ = run.errors(np.array([t]))
                return float(np.linalg.norm(a[0])) - threshold

            settling = _crossing(excess, float(grid[last]), float(grid[last + 1])) - t0
    # Peak wheel torques, each refined around its best sample.
    tau = np.abs(run.torques(grid))
    peaks: list[float] = []
    times: list[float] = []
    for i in range(3):
        j = int(np.argmax(tau[:, i]))
        lo, hi = float(grid[max(j - 1, 0)]), float(grid[min(j + 1, grid.size - 1)])

        def mag(t: float, i: int = i) -> float:
            return float(abs(run.torques(np.array([t]))[0, i]))

        value, when = _refine_max(mag, lo, hi, float(tau[j, i]))
        if value < tau[j, i]:
            value, when = float(tau[j, i]), float(grid[j])
        peaks.append(value)
        times.append(when)
    wheel = int(np.argmax(peaks))
    return RunMetrics(
        final_error=final,
        ise_position=float(y_end[6]),
        ise_heading=float(y_end[7]),
        settling_time=settling,
        peak_wheel_torque=(peaks[0], peaks[1], peaks[2]),
        peak_wheel=wheel + 1,
        peak_time=times[wheel] - t0,
        grid=grid,
    )


def _first_exceedance(
    run: Run, grid: FloatArray, limit: float, peaks: Sequence[float] | None = None
) -> tuple[int, float] | None:
    """(wheel 1-3, time from start [s]) where some |τᵢ| first exceeds ``limit``, or None.

    ``peaks`` are the refined peaks of :func:`run_metrics`: the decision is the same as the
    reported peak's (a refined peak above the limit between two grid points is an exceedance,
    even when every grid sample is within the limit).
    """
    tau = np.abs(run.torques(grid))
    over = tau > limit
    rows = np.nonzero(over.any(axis=1))[0]
    t0 = float(run.t[0])
    if rows.size == 0:
        if peaks is None or max(peaks) <= limit:
            return None
        # Every grid sample is within the limit but a refined peak is not: the first crossing
        # lies before that peak, after the grid point that precedes it.
        first: tuple[int, float] | None = None
        for i in range(3):
            if peaks[i] <= limit:
                continue
            j = int(np.argmax(tau[:, i]))
            lo, hi = float(grid[max(j - 1, 0)]), float(grid[min(j + 1, grid.size - 1)])

            def mag(t: float, i: int = i) -> float:
                return float(abs(run.torques(np.array([t]))[0, i]))

            value, when = _refine_max(mag, lo, hi, float(tau[j, i]))
            if value <= limit:
                when = float(grid[j])

            def below_i(t: float, i: int = i) -> float:
                return limit - mag(t, i)

            before = float(grid[max(int(np.searchsorted(grid, when)) - 1, 0)])
            at = _crossing(below_i, before, when) - t0 if below_i(when) <= 0.0 else when - t0
            if first is None or at < first[1]:
                first = (i + 1, at)
        return first
    j = int(rows[0])
    wheel = int(np.argmax(tau[j] - limit))
    if j == 0:
        return wheel + 1, 0.0

    def below(t: float) -> float:
        return limit - float(abs(run.torques(np.array([t]))[0, wheel]))

    return wheel + 1, _crossing(below, float(grid[j - 1]), float(grid[j])) - t0
