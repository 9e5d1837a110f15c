"""Frozen-time poles of the linearised error dynamics: insight, never proof.

The eigenvalues of A(x2*(t)) at each frozen t (:mod:`~omnicert.analyses.linearised.rates`)
describe the time-invariant systems one would get by freezing the reference; for a
time-varying system they neither imply nor refute stability
(docs/methods/floquet.md#frozen-time-poles).  They can all lie far to the left while the true
system decays slowly or even grows (parametric resonance), and they can be unstable at some t
while the true system decays well.  So the rate that refutes is always the Floquet (or exact)
one; the frozen-time poles, damping ratios and natural frequencies are reported for insight
only.

python-control's ``damp`` is their definition.  It is not imported on a check: ``damp`` is
three numpy lines (:func:`frozen_time_poles`), and :func:`python_control_crosscheck` (a report,
and a test) checks them against python-control itself.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from omnicert.analyses.linearised.rates import (
    AffineErrorMatrix,
    ComplexArray,
    FloatArray,
    _aperiodic_window,
)
from omnicert.analyses.records import finite_or_none
from omnicert.analyses.records.linearised import ControlCrossCheck, FrozenSummary
from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.trajectory import Reference

__all__ = ["FROZEN_SAMPLES", "FrozenTimePoles", "frozen_time_poles", "python_control_crosscheck"]

#: Frozen-time samples over one period (or window); the slowest is then refined locally.
FROZEN_SAMPLES = 128


def _frozen_abscissae(affine: AffineErrorMatrix, velocities: FloatArray) -> FloatArray:
    """Spectral abscissa max Re λ(A(x2*)) at each frozen velocity [1/s]."""
    out: FloatArray = np.linalg.eigvals(affine.at(velocities)).real.max(axis=-1)
    return out


@dataclass(frozen=True, slots=True)
class FrozenTimePoles:
    """Poles of the frozen-time systems ė = A(x2*(t_k)) e + [0; D⁻¹] w, y = e1.

    Insight only: frozen-time poles prove nothing for a time-varying system (module docstring).

    Attributes
    ----------
    times
        Sample times t_k [s], shape (n,).
    poles
        Poles at each time [1/s], shape (n, 6).
    natural_frequencies
        ωₙ = |λ| [rad/s], shape (n, 6) (as ``control.damp``).
    damping_ratios
        ζ = −Re λ/|λ| [-], shape (n, 6).
    slowest_pole
        The pole with the largest real part over the trajectory [1/s] (refined in t).
    slowest_time
        Where it occurs [s].
    """

    times: FloatArray
    poles: ComplexArray
    natural_frequencies: FloatArray
    damping_ratios: FloatArray
    slowest_pole: complex
    slowest_time: float

    @property
    def rate_min(self) -> float:
        """Slowest frozen-time rate −max_t max Re λ(t) [1/s] (negative: some t unstable)."""
        return -self.slowest_pole.real

    @property
    def rate_max(self) -> float:
        """Fastest frozen-time rate −min_t max Re λ(t) [1/s]."""
        return float(-self.poles.real.max(axis=1).min())

    def summary(self) -> FrozenSummary:
        """The record's summary: rates, damping, frequency range, instability, sample count."""
        return FrozenSummary(
            rate_min=finite_or_none(self.rate_min),
            rate_max=finite_or_none(self.rate_max),
            min_damping_ratio=finite_or_none(float(self.damping_ratios.min())),
            natural_frequency_min=finite_or_none(float(self.natural_frequencies.min())),
            natural_frequency_max=finite_or_none(float(self.natural_frequencies.max())),
            unstable=bool(self.rate_min < 0.0),
            samples=int(self.times.size),
        )


def _frozen_times(reference: Reference, samples: int) -> FloatArray:
    t0 = reference.start_time
    if reference.constant_velocity() is not None:
        return np.array([t0])
    period = reference.period
    if period is not None:
        out: FloatArray = t0 + np.linspace(0.0, period, samples, endpoint=False)
        return out
    a, b = _aperiodic_window(reference)
    return np.linspace(a, b, samples) if b > a else np.array([a])


def frozen_time_poles(
    robot: RobotParameters,
    gains: Gains,
    reference: Reference,
    *,
    samples: int = FROZEN_SAMPLES,
) -> FrozenTimePoles:
    """Frozen-time systems along the reference: poles, ωₙ, ζ, slowest pole (``control.damp``).

    Parameters
    ----------
    robot, gains
        The closed loop (29).
    reference
        The reference; sampled over one period, over an aperiodic reference's moving window,
        or once for a constant velocity.
    samples
        Number of equally spaced frozen times.

    Notes
    -----
    Each system has the error dynamics' A(x2*(t_k)), a force disturbance input B = [0; D⁻¹] and
    the position error as output C = [I 0]; only A matters for the poles.  The time of the
    slowest pole is refined between the neighbours of the worst sample by a bounded scalar
    search on the spectral abscissa.
    """
    from scipy.optimize import minimize_scalar

    affine = AffineErrorMatrix.from_spec(robot, gains)
    times = _frozen_times(reference, samples)
    mats = affine.at(reference.sample(times).velocity)

    def damp(a_mat: FloatArray) -> tuple[FloatArray, FloatArray, ComplexArray]:
        # python-control's damp of ss(A, B, C, D), written out: its poles are
        # numpy.linalg.eigvals(A), ωₙ = |λ| and ζ = −Re λ/ωₙ (tests/analyses/test_linearised.py
        # checks the three against control.damp, which costs 1.5 s of import here).
        poles = np.linalg.eigvals(a_mat).astype(complex)
        wn = np.abs(poles)
        return wn, -poles.real / wn, poles

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows = [damp(m) for m in mats]
        wn = np.array([r[0] for r in rows])
        zeta = np.array([r[1] for r in rows])
        poles = np.array([r[2] for r in rows])
        k = int(np.argmax(poles.real.max(axis=1)))
        t_best, pole_best = float(times[k]), complex(poles[k][np.argmax(poles[k].real)])
        if times.size > 1:
            dt = float(times[1] - times[0])

            def minus_abscissa(t: float) -> float:
                v = reference.sample(np.array([t])).velocity
                return -float(_frozen_abscissae(affine, v)[0])

            res = minimize_scalar(
                minus_abscissa,
                bounds=(t_best - dt, t_best + dt),
                method="bounded",
                options={"xatol": 1e-9 * max(1.0, abs(t_best))},
            )
            if -float(res.fun) > pole_best.real:
                t_best = float(res.x)
                p = damp(affine.at(reference.sample(np.array([t_best])).velocity[0]))[2]
                pole_best = complex(p[np.argmax(p.real)])
    return FrozenTimePoles(times, poles, wn, zeta, pole_best, t_best)


def python_control_crosscheck(
    robot: RobotParameters,
    gains: Gains,
    reference: Reference,
    *,
    samples: int = FROZEN_SAMPLES,
) -> ControlCrossCheck:
    """The frozen-time poles recomputed by python-control, against :func:`frozen_time_poles`.

    The check computes the poles, ωₙ and ζ of each frozen system with numpy (python-control's
    ``damp`` written out, without its import cost); a report, which can afford the import, asks
    python-control itself: ``control.damp(control.ss(A, B, C, 0))`` for the same A(x2*(t_k)),
    B = [0; D⁻¹], C = [I 0] (docs/methods/floquet.md#frozen-time-poles).

    Returns
    -------
    ControlCrossCheck
        ``samples``; ``max_relative_deviation`` of the poles, ωₙ and ζ (each set sorted, the
        pole deviation relative to max(1, |λ|max)); ``agrees`` (deviation ≤ 1e-9);
        ``version`` of python-control.
    """
    import control

    frozen = frozen_time_poles(robot, gains, reference, samples=samples)
    affine = AffineErrorMatrix.from_spec(robot, gains)
    mats = affine.at(reference.sample(frozen.times).velocity)
    b_in = np.vstack([np.zeros((3, 3)), np.diag(1.0 / affine.inertia)])
    c_out = np.hstack([np.eye(3), np.zeros((3, 3))])
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, a_mat in enumerate(mats):
            wn, zeta, poles = control.damp(
                control.ss(a_mat, b_in, c_out, np.zeros((3, 3))), doprint=False
            )
            ours = np.sort_complex(frozen.poles[k])
            theirs = np.sort_complex(np.asarray(poles, dtype=complex))
            scale = max(1.0, float(np.max(np.abs(theirs))))
            worst = max(
                worst,
                float(np.max(np.abs(ours - theirs))) / scale,
                float(np.max(np.abs(np.sort(frozen.natural_frequencies[k]) - np.sort(wn)))) / scale,
                float(np.nanmax(np.abs(np.sort(frozen.damping_ratios[k]) - np.sort(zeta)))),
            )
    return ControlCrossCheck(
        samples=len(mats),
        max_relative_deviation=worst,
        agrees=bool(worst <= 1e-9),
        version=str(control.__version__),
    )
