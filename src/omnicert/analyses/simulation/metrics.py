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
uniform grid, and enough samples per period of a periodic reference), then refined: a peak by
zooming in on its best samples (:func:`_refine_peaks`, every wheel's candidates in one
vectorised evaluation per zoom), a crossing by ``brentq``.  Peaks tied to within the
integration's accuracy are reported at the earliest instant and on the lowest wheel
(:data:`_PEAK_TIE`), so that rounding does not choose between them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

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


#: Samples of each zoom of :func:`_refine_peaks` (an odd number: the centre is a sample), and
#: the interval, relative to max(1, |t|) [s], at which it stops: 1e-10, the tolerance of the
#: bounded scalar search it replaces, and finer than a peak's time means (values accurate to
#: 1e-9 fix the time of a smooth maximum only to about √1e-9 of its width).
_ZOOM_POINTS = 17
_ZOOM_XTOL = 1e-10
#: Most zooms: each shortens the interval eightfold, so 20 take any interval up to 10⁸ s
#: below 1e-10 s (8²⁰ ≈ 1.2e18); the work is bounded whatever the torques do.
_ZOOM_STEPS = 20


def _refine_peaks(
    run: Run, wheels: Sequence[int], lo: FloatArray, hi: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Maximise |τ_w| on [lo_k, hi_k] for each wheel w = wheels[k] at once: (values, times).

    A grid of :data:`_ZOOM_POINTS` samples of each interval, then the two grid steps around
    the best sample as the next interval (eight times shorter), until every interval is below
    :data:`_ZOOM_XTOL`·max(1, |t|) (at most :data:`_ZOOM_STEPS` zooms); the best sample seen is
    returned (never below the interval's ends, which are samples).  All wheels' samples of one
    zoom are one vectorised evaluation of the run's torques.
    """
    rows = np.asarray(wheels, dtype=int)
    lo = np.asarray(lo, dtype=float).copy()
    hi = np.asarray(hi, dtype=float).copy()
    k = rows.size
    u = np.linspace(0.0, 1.0, _ZOOM_POINTS)
    best = np.full(k, -np.inf)
    when = lo.copy()
    cols = np.arange(k)
    for _ in range(_ZOOM_STEPS):
        ts = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        ts[:, -1] = hi
        tau = np.abs(run.torques(ts.ravel())).reshape(k, _ZOOM_POINTS, 3)[cols, :, rows]
        j = np.argmax(tau, axis=1)
        value = tau[cols, j]
        better = value > best
        best = np.where(better, value, best)
        when = np.where(better, ts[cols, j], when)
        if np.all(hi - lo <= _ZOOM_XTOL * np.maximum(1.0, np.abs(hi))):
            break
        lo = ts[cols, np.maximum(j - 1, 0)]
        hi = ts[cols, np.minimum(j + 1, _ZOOM_POINTS - 1)]
    return best, when


def _crossing(f: Callable[[float], float], lo: float, hi: float) -> float:
    """Return a root of f between lo (f > 0) and hi (f ≤ 0), found by brentq."""
    from scipy.optimize import brentq

    if f(hi) > 0.0 or f(lo) <= 0.0:
        return lo
    return float(brentq(f, lo, hi, xtol=1e-12 * max(1.0, abs(hi))))


#: Peaks this close to the largest (relative) are ties: the integration places a peak to about
#: 1e-8 relative (integrate.RTOL), so which of two such peaks is the larger is decided by
#: rounding; the earliest instant and the lowest wheel among tied peaks are reported.
_PEAK_TIE = 1e-8
#: A wheel's local maxima on the grid within this fraction of its largest sample are refined,
#: the :data:`_MAX_CANDIDATES` largest of them: a sample falls short of the peak it is near by
#: the curvature over a grid step (well below 1e-3 on the grids of :func:`_grid`), so the true
#: peak, and any peak tied with it, is near one of them.
_CANDIDATE_BAND = 1e-3
_MAX_CANDIDATES = 4


def _candidates(tau: FloatArray) -> npt.NDArray[np.intp]:
    """Indices (increasing) of the local maxima of one wheel's |τ| samples worth refining."""
    left = np.concatenate([[-np.inf], tau[:-1]])
    right = np.concatenate([tau[1:], [-np.inf]])
    idx = np.flatnonzero(
        (tau >= left) & (tau >= right) & (tau >= (1.0 - _CANDIDATE_BAND) * tau.max())
    )
    if idx.size > _MAX_CANDIDATES:
        idx = np.sort(idx[np.argsort(-tau[idx], kind="stable")[:_MAX_CANDIDATES]])
    return idx


def _wheel_peaks(
    run: Run, grid: FloatArray, tau: FloatArray, wheels: Sequence[int]
) -> list[tuple[FloatArray, FloatArray]]:
    """For each wheel, its refined candidate peaks: (times, values), in time order.

    Each candidate sample (:func:`_candidates`) is refined between its neighbours on the grid
    (:func:`_refine_peaks`, all wheels' candidates at once); a refined value below its sample
    keeps the sample.
    """
    picks = [_candidates(tau[:, i]) for i in wheels]
    rows = np.concatenate([np.full(p.size, i) for p, i in zip(picks, wheels, strict=True)])
    at = np.concatenate(picks)
    lo = grid[np.maximum(at - 1, 0)]
    hi = grid[np.minimum(at + 1, grid.size - 1)]
    values, times = _refine_peaks(run, rows.tolist(), lo, hi)
    keep = values < tau[at, rows]
    values = np.where(keep, tau[at, rows], values)
    times = np.where(keep, grid[at], times)
    out = []
    start = 0
    for p in picks:
        out.append((times[start : start + p.size], values[start : start + p.size]))
        start += p.size
    return out


def _peak_wheel(peaks: Sequence[float]) -> int:
    """Index (0-2) of the largest peak; among peaks tied with it (:data:`_PEAK_TIE`), the first."""
    top = max(peaks)
    return next(i for i, p in enumerate(peaks) if p >= top * (1.0 - _PEAK_TIE))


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
    # Peak wheel torques: the largest refined candidate, at the earliest instant tied with it.
    tau = np.abs(run.torques(grid))
    peaks: list[float] = []
    times: list[float] = []
    for when, value in _wheel_peaks(run, grid, tau, [0, 1, 2]):
        top = float(value.max())
        peaks.append(top)
        times.append(float(when[np.argmax(value >= top * (1.0 - _PEAK_TIE))]))
    wheel = _peak_wheel(peaks)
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
        wheels = [i for i in range(3) if peaks[i] > limit]
        for i, (when_i, value_i) in zip(wheels, _wheel_peaks(run, grid, tau, wheels), strict=True):
            above = np.flatnonzero(value_i > limit)
            when = float(when_i[above[0]]) if above.size else float(when_i[np.argmax(value_i)])

            def below_i(t: float, i: int = i) -> float:
                return limit - float(abs(run.torques(np.array([t]))[0, i]))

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
