"""The ``linearised`` analysis: the true linearised rate, its multipliers and frozen-time poles.

The rate is the check's shared fact (:meth:`omnicert.analyses.context.Context.linearised_rate`,
computed once by :func:`~omnicert.analyses.linearised.rates.spec_rate`); the frozen-time poles
(:mod:`~omnicert.analyses.linearised.frozen`) are added under the full plan, for insight only.

Status (docs/methods/floquet.md#refutation): ``refuted`` when the rate is negative (unstable
linearisation) or below ``requirements.min_decay_rate``, each beyond its error estimate;
``failed`` when an integration fails; ``corroborates`` otherwise; never ``certified``
(docs/verdicts.md#analyses).
"""

from __future__ import annotations

import math

import numpy as np

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.linearised.frozen import FrozenTimePoles, frozen_time_poles
from omnicert.analyses.linearised.rates import ComplexArray, spec_rate
from omnicert.analyses.records import (
    AnalysisResult,
    LinearisedRecord,
    Record,
    Status,
    finite_or_none,
)
from omnicert.core.spec import Spec
from omnicert.errors import SolverFailure

__all__ = ["LINEARISED_KEYS", "analyse"]

#: Keys of ``analyses.linearised`` in the JSON output (docs/verdicts.md#json-analyses plus this
#: module's): the fields of :class:`~omnicert.analyses.records.LinearisedRecord`.
LINEARISED_KEYS = tuple(k for k in LinearisedRecord.json_keys() if k not in Record.json_keys())

#: A complex number as [re, im].
_Pair = tuple[float | None, float | None]


def _pairs(z: ComplexArray | None) -> tuple[_Pair, ...] | None:
    if z is None:
        return None
    return tuple((finite_or_none(float(c.real)), finite_or_none(float(c.imag))) for c in z)


def _compare_frozen(rate: float, tol: float, frozen: FrozenTimePoles) -> str:
    """How the frozen-time poles relate to the true rate (see LINEARISED_KEYS docs)."""
    if frozen.rate_min > rate + tol:
        return "frozen_faster"
    if frozen.rate_min < 0.0 <= rate - tol:
        return "frozen_unstable"
    if frozen.rate_min < rate - tol:
        return "frozen_slower"
    return "agree"


_FROZEN_TEXT = {
    "frozen_faster": (
        "every frozen-time pole decays faster than the true system, so trusting them would "
        "over-estimate the rate"
    ),
    "frozen_unstable": (
        "some frozen-time poles are unstable while the true system decays, so trusting them "
        "would refute wrongly"
    ),
    "frozen_slower": "the slowest frozen-time pole under-estimates the true rate",
    "agree": "the slowest frozen-time pole gives the true rate",
}


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """Run the ``linearised`` analysis: true rate, Floquet multipliers, frozen-time poles.

    Parameters
    ----------
    spec
        The validated spec (its declared trajectory at the declared speed).
    ctx
        The check's context: the rate is its shared fact (computed once per check); under
        the verdict plan the frozen-time poles (insight only, python-control) are skipped.

    Returns
    -------
    AnalysisResult
        Name ``linearised``, never sound.  ``refuted`` when α + error < 0 (unstable) or
        α + error < ``min_decay_rate``; ``failed`` when an integration fails; otherwise
        ``corroborates``.  Record keys: :data:`LINEARISED_KEYS`.

    Notes
    -----
    Record keys (null where they do not apply):

    - ``decay_rate`` α [1/s] (negative: unstable), ``method`` (module docstring),
      ``error_estimate`` [1/s] (Floquet: difference of the rtol 1e-10 and 1e-8 runs;
      eigenvalues: ε‖A‖κ(λ)), ``min_decay_rate`` [1/s] (the requirement it was compared with);
    - ``period`` T [s]; ``multipliers`` μᵢ as [re, im], largest |μ| first; ``floquet_exponents``
      ln|μᵢ|/T [1/s]; ``segments`` (pieces of the monodromy integration);
    - ``poles`` [re, im] [1/s] of the constant (or rest-state) matrix;
    - ``slowest_frozen_pole`` [re, im] [1/s] and ``slowest_frozen_time`` [s]; ``frozen``:
      ``rate_min``/``rate_max`` (−max Re λ at the worst/best frozen time) [1/s],
      ``min_damping_ratio`` [-], ``natural_frequency_min``/``_max`` [rad/s], ``unstable``,
      ``samples``; ``frozen_vs_true``: ``agree``, ``frozen_faster`` (every frozen pole
      decays faster than the true system: trusting them over-estimates the rate),
      ``frozen_unstable`` (some frozen pole unstable, the system decays), ``frozen_slower``;
    - aperiodic references: ``window`` [t0, t1] [s], ``transient_gain`` sup‖Φ(t, t0)‖₂ [-]
      (sampled at 65 times), ``window_rate`` −ln‖Φ(t1, t0)‖₂/(t1 − t0) [1/s].

    ``data`` holds the frozen-time samples (times, poles, ζ, ωₙ) for plots.
    """
    ctx = ctx or Context(linearised_provider=lambda: spec_rate(spec))
    ref = spec.trajectory
    required = float(spec.requirements.min_decay_rate)
    try:
        lr = ctx.linearised_rate()
        if lr is None:
            lr = spec_rate(spec)
        if isinstance(lr, Exception):
            raise lr
        frozen = frozen_time_poles(spec.robot, spec.gains, ref) if ctx.plan is Plan.FULL else None
    except (SolverFailure, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        reason = " ".join(f"linearised check could not be computed: {exc}".split())[:300]
        return AnalysisResult(
            name="linearised",
            sound=False,
            status=Status.FAILED,
            reason=reason,
            margin="failed",
            record=LinearisedRecord.blank(min_decay_rate=required),
        )
    rate = lr.decay_rate
    err = lr.error_estimate or 0.0
    tol = max(1e-6 * abs(rate), err)
    if frozen is None:
        relation = None
    elif lr.method in ("eigenvalues", "block_eigenvalues"):
        relation = "agree"  # frozen poles are the true ones (constant diagonal blocks)
    else:
        relation = _compare_frozen(rate, tol, frozen)
    fl = lr.floquet
    multipliers: tuple[_Pair, ...] | None = None
    exponents: tuple[float | None, ...] | None = None
    if fl is not None:
        order = np.argsort(-fl.log_multipliers.real)
        multipliers = _pairs(fl.multipliers[order])
        exponents = tuple(finite_or_none(float(x)) for x in fl.exponents)
    elif lr.method == "block_eigenvalues" and lr.poles is not None and ref.period is not None:
        # The exact multipliers e^(λT) of the block-triangular monodromy (module docstring).
        poles = np.asarray(lr.poles)[np.argsort(-np.asarray(lr.poles).real)]
        multipliers = _pairs(np.exp(poles * float(ref.period)))
        exponents = tuple(finite_or_none(float(x)) for x in poles.real)
    record = LinearisedRecord(
        decay_rate=finite_or_none(rate),
        method=lr.method,
        error_estimate=finite_or_none(lr.error_estimate),
        period=finite_or_none(ref.period),
        multipliers=multipliers,
        floquet_exponents=exponents,
        poles=_pairs(lr.poles),
        segments=fl.segments if fl is not None else None,
        slowest_frozen_pole=(frozen.slowest_pole.real, frozen.slowest_pole.imag)
        if frozen is not None
        else None,
        slowest_frozen_time=finite_or_none(frozen.slowest_time) if frozen else None,
        frozen=frozen.summary() if frozen is not None else None,
        frozen_vs_true=relation,
        window=tuple(lr.window) if lr.window is not None else None,
        transient_gain=finite_or_none(lr.transient_gain),
        window_rate=finite_or_none(lr.window_rate),
        min_decay_rate=required,
    )
    data = (
        {
            "frozen_times": frozen.times,
            "frozen_poles": frozen.poles,
            "frozen_damping_ratios": frozen.damping_ratios,
            "frozen_natural_frequencies": frozen.natural_frequencies,
        }
        if frozen is not None
        else {}
    )
    how = {
        "floquet": f"Floquet multipliers over the period {ref.period or 0.0:.6g} s",
        "block_eigenvalues": "exact Floquet multipliers of the block-triangular monodromy",
        "eigenvalues": "exact eigenvalues (constant reference velocity)",
        "transition_matrix": "eigenvalues of the rest state after the moving window",
    }[lr.method]
    if fl is not None:
        how += f", largest |μ| = {math.exp(float(fl.log_multipliers.real.max())):.6g}"
    frozen_note = ""
    if (
        frozen is not None
        and relation is not None
        and lr.method
        not in (
            "eigenvalues",
            "block_eigenvalues",
        )
    ):
        frozen_note = (
            f"; frozen-time poles give {frozen.rate_min:.6g} 1/s at worst: {_FROZEN_TEXT[relation]}"
        )
    if rate + err < 0.0 or (rate + err <= 0.0 and rate < 0.0):
        status = Status.REFUTED
        reason = (
            f"the linearised error dynamics are unstable: decay rate {rate:.6g} 1/s < 0 "
            f"({how}){frozen_note}"
        )
    elif rate + err < required:
        status = Status.REFUTED
        reason = (
            f"the true linearised decay rate {rate:.6g} 1/s ({how}) is below the required "
            f"min_decay_rate {required:.6g} 1/s, so no certificate can meet it{frozen_note}"
        )
    else:
        status = Status.CORROBORATES
        reason = (
            f"the linearised error dynamics decay at {rate:.6g} 1/s ({how}, error "
            f"≤ {err:.2g} 1/s){frozen_note}"
        )
    return AnalysisResult(
        name="linearised",
        sound=False,
        status=status,
        reason=reason,
        margin=f"α = {rate:.6g} 1/s ({lr.method})",
        record=record,
        data=data,
    )
