"""The computed-torque comparison: the classical law at the passive law's peak wheel torque.

The paper's Section 4 compares (29) with a computed-torque law
(docs/methods/simulation.md#computed-torque).  This module runs the classical law
τ = B⁻¹(φ)[D(q̈* − K_p e1 − K_d e2) + C(q̇)q̇] with K_p = kp·I [1/s²], K_d = 2√kp·I [1/s]
(:meth:`omnicert.core.controller.ComputedTorqueLaw.critically_damped`), from the same initial
state over the same horizon, with kp found by bracketed root-finding (``scipy.optimize.brentq``
on ln kp) so that its peak wheel torque equals that of (29): a comparison at equal effort.  The
bracket's upper end comes from the torque at t = 0, which the peak cannot be below
(:func:`compare_computed_torque`, Notes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from omnicert.analyses.simulation.integrate import ATOL, RTOL, FloatArray, Run, simulate
from omnicert.analyses.simulation.metrics import RunMetrics, run_metrics
from omnicert.core.controller import ComputedTorqueLaw
from omnicert.core.model import RobotParameters
from omnicert.core.trajectory import Reference

__all__ = ["Comparison", "compare_computed_torque"]

#: Relative tolerance of the peak-torque match of the computed-torque comparison (brentq's; the
#: reported run, at the full tolerance, matches to about the search runs' accuracy, 1e-6).
_MATCH_RTOL = 1e-7
#: Tolerances of the root-finding runs of the comparison (peaks to about 1e-6 relative); the
#: run reported is repeated at RTOL, ATOL.
_SEARCH_RTOL = 1e-6
_SEARCH_ATOL = 1e-8
#: Halvings of kp in the search for the bracket's lower end (down to 1/4096 of the t = 0 kp).
_SCAN_STEPS = 12
#: Most brentq iterations of the match (each one simulation); it needs about 10 at most.
_MATCH_MAXITER = 40


@dataclass(frozen=True, slots=True)
class Comparison:
    """The classical computed-torque run whose peak wheel torque matches (29)'s.

    Attributes
    ----------
    kp
        K_p = kp·I [1/s²] (K_d = 2√kp·I [1/s]); None when no kp matches.
    run
        The matching run (None when none matches).
    metrics
        Its metrics.
    evaluations
        Simulations spent by the root-finding.
    reason
        Why no kp matches (None when one does).
    smallest_peak
        When the computed-torque peak stays above the target: (kp [1/s²], peak [N m]) of the
        smallest peak the scan found; None otherwise.
    """

    kp: float | None
    run: Run | None
    metrics: RunMetrics | None
    evaluations: int
    reason: str | None
    smallest_peak: tuple[float, float] | None = None


def compare_computed_torque(
    robot: RobotParameters,
    reference: Reference,
    q0: npt.ArrayLike,
    qdot0: npt.ArrayLike,
    duration: float,
    target_peak: float,
    *,
    blowup_bound: float | None = None,
) -> Comparison:
    """Find kp so that the classical computed torque's peak wheel torque equals ``target_peak``.

    Parameters
    ----------
    robot, reference
        As in :func:`simulate`.
    q0, qdot0
        The initial state of the passive run [m, m, rad], [m/s, m/s, rad/s].
    duration
        The passive run's horizon [s].
    target_peak
        Peak wheel torque of (29) on that run [N m].
    blowup_bound
        As in :func:`simulate`.

    Notes
    -----
    peak(kp) ≥ max_i |τᵢ(0; kp)|, and τ(0; kp) is known without simulating (the law at the
    initial state), so the smallest kp with max_i |τᵢ(0; kp)| = target bounds a root from above;
    it is the root when the computed-torque peak is at t = 0.  Otherwise kp is halved until the
    peak falls below the target, and ``brentq`` on ln kp finds a root in the last bracket, with
    runs at rtol 1e-6; the matching run is then repeated at the full tolerance.  The peak is not
    monotone in kp: when it rises again before reaching the target (or after 12 halvings), no
    kp matches, and the smallest peak found is reported instead.
    """
    from scipy.optimize import brentq

    t0 = reference.start_time
    ref0 = reference.sample(np.array([t0]))
    q0a = np.asarray(q0, float)
    qd0a = np.asarray(qdot0, float)
    count = 0
    cache: dict[float, tuple[Run, RunMetrics | None, bool]] = {}
    unit = ComputedTorqueLaw.critically_damped(robot, 1.0)
    eye = np.eye(3)

    def law_at(kp: float) -> ComputedTorqueLaw:
        """The critically damped law at kp: K_p = kp·I, K_d = 2√kp·I (the robot's floats once)."""
        return replace(unit, kp=kp * eye, kd=2.0 * math.sqrt(kp) * eye)

    # τ(0; kp) = τ_0 + kp·τ_p + 2√kp·τ_d: the law at the initial state is linear in (K_p, K_d).
    def tau_start(kp: float, kd: float) -> FloatArray:
        law = replace(unit, kp=kp * eye, kd=kd * eye)
        out: FloatArray = law.torque(
            q0a, qd0a, ref0.pose[0], ref0.velocity[0], ref0.acceleration[0]
        )
        return out

    tau_0 = tau_start(0.0, 0.0)
    tau_p = tau_start(1.0, 0.0) - tau_0
    tau_d = tau_start(0.0, 1.0) - tau_0

    def torque0(kp: npt.ArrayLike) -> FloatArray:
        """max_i |τᵢ(0; kp)| [N m] for each kp (no simulation)."""
        k = np.asarray(kp, dtype=float)[..., None]
        out: FloatArray = np.abs(tau_0 + k * tau_p + 2.0 * np.sqrt(k) * tau_d).max(axis=-1)
        return out

    def peak(kp: float, *, full: bool = False) -> float:
        """Peak wheel torque of the run at kp [N m] (inf when it fails); cached by kp."""
        nonlocal count
        if kp not in cache or (full and not cache[kp][2]):
            count += 1
            tol = (RTOL, ATOL) if full else (_SEARCH_RTOL, _SEARCH_ATOL)
            run = simulate(
                robot,
                reference,
                law_at(kp),
                q0a,
                qd0a,
                duration,
                blowup_bound=blowup_bound,
                rtol=tol[0],
                atol=tol[1],
            )
            ok = run.success and not run.diverged
            cache[kp] = (run, run_metrics(run) if ok else None, full)
        metrics = cache[kp][1]
        return math.inf if metrics is None else max(metrics.peak_wheel_torque)

    def done(
        kp: float | None, reason: str | None = None, best: tuple[float, float] | None = None
    ) -> Comparison:
        if kp is None:
            return Comparison(None, None, None, count, reason, best)
        peak(kp, full=True)
        run, metrics, _ = cache[kp]
        return Comparison(kp, run, metrics, count, None, None)

    # Upper end: the first kp at which the t = 0 torque rises through the target, on a grid
    # of the closed form (cheap, no simulation); the peak of a run is never below it.
    grid = np.logspace(-8, 8, 321)
    t0_peaks = torque0(grid)
    below = t0_peaks < target_peak
    if not below.any():
        k = int(np.argmin(t0_peaks))
        return done(
            None,
            f"no kp gives the passive peak {target_peak:.6g} N m: at t = 0 alone the computed-"
            f"torque law needs at least {t0_peaks[k]:.6g} N m for every kp in [1e-8, 1e8] 1/s²",
            best=(float(grid[k]), float(t0_peaks[k])),
        )
    first_below = int(np.argmax(below))
    ups = np.nonzero(~below[first_below:])[0]
    if ups.size == 0:
        return done(
            None,
            f"the computed-torque torque at t = 0 stays below the passive peak "
            f"{target_peak:.6g} N m for every kp up to 1e8 1/s²: that peak comes from the "
            f"feed-forward later in the run, not from the initial error",
        )
    j = first_below + int(ups[0])
    hi = math.exp(
        brentq(
            lambda u: float(torque0(math.exp(u))) - target_peak,
            math.log(grid[j - 1]),
            math.log(grid[j]),
            xtol=1e-12,
        )
    )
    # Full accuracy at once: when the computed-torque peak is at t = 0 this is the answer.
    f_hi = peak(hi, full=True) - target_peak
    if abs(f_hi) <= _MATCH_RTOL * target_peak:
        return done(hi)
    if not math.isfinite(f_hi):
        return done(None, f"the computed-torque run at kp = {hi:.6g} 1/s² failed or diverged")
    # Lower end: scan down by factors of 2.  The peak is not monotone in kp (small gains leave
    # large errors, and a large torque to correct them late), so the scan also stops once the
    # peak has risen twice in a row: past its minimum, no smaller kp can match either.
    upper = hi
    best_kp, best_peak = hi, f_hi + target_peak
    lo: float | None = None
    previous = f_hi
    rising = 0
    kp = hi
    for _ in range(_SCAN_STEPS):
        kp /= 2.0
        f_kp = peak(kp) - target_peak
        if f_kp + target_peak < best_peak:
            best_kp, best_peak = kp, f_kp + target_peak
        if f_kp < 0.0:
            lo = kp
            break
        rising = rising + 1 if f_kp > previous else 0
        if rising >= 2:
            break
        previous = f_kp
        upper = kp
    if lo is None:
        return done(
            None,
            f"no kp gives the passive peak {target_peak:.6g} N m: the smallest computed-torque "
            f"peak found (kp halved from {hi:.4g} 1/s²) is {best_peak:.6g} N m at "
            f"kp = {best_kp:.4g} 1/s²",
            best=(best_kp, best_peak),
        )
    try:
        u = brentq(
            lambda u: peak(math.exp(u)) - target_peak,
            math.log(lo),
            math.log(upper),
            xtol=1e-8,
            rtol=_MATCH_RTOL,
            maxiter=_MATCH_MAXITER,
        )
    except (RuntimeError, ValueError) as exc:
        return done(None, f"the peak-torque match did not converge ({exc})")
    return done(math.exp(u))
