"""The record of the ``linearised`` analysis: the true linearised rate and its frozen-time poles.

The analysis is :mod:`omnicert.analyses.linearised` (docs/methods/floquet.md).  Complex numbers
are pairs [re, im].
"""

from __future__ import annotations

from dataclasses import dataclass, field

from omnicert.analyses.records.base import Part, Record, key

__all__ = ["ControlCrossCheck", "FrozenSummary", "LinearisedRecord"]

#: A complex number as [re, im] (null parts where they are not finite).
Pair = tuple[float | None, float | None]


@dataclass(frozen=True, slots=True, kw_only=True)
class FrozenSummary(Part):
    """The frozen-time poles in short (docs/methods/floquet.md#frozen-time-poles).

    Attributes
    ----------
    rate_min, rate_max
        −max Re λ at the worst and at the best frozen time [1/s].
    min_damping_ratio
        The smallest damping ratio ζ [-].
    natural_frequency_min, natural_frequency_max
        The range of the natural frequencies ωₙ [rad/s].
    unstable
        Whether some frozen-time pole is unstable.
    samples
        The number of frozen times.
    """

    rate_min: float | None
    rate_max: float | None
    min_damping_ratio: float | None
    natural_frequency_min: float | None
    natural_frequency_max: float | None
    unstable: bool | None
    samples: int | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ControlCrossCheck(Part):
    """python-control's ``damp`` of the frozen-time systems against the check's numpy values.

    Attributes
    ----------
    samples
        The number of frozen times compared.
    max_relative_deviation
        The largest deviation of the poles, ωₙ and ζ (the poles' relative to max(1, |λ|max)) [-].
    agrees
        Whether that deviation is ≤ 1e-9.
    version
        python-control's version.
    """

    samples: int | None
    max_relative_deviation: float | None
    agrees: bool | None
    version: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class LinearisedRecord(Record):
    """``analyses.linearised`` (null where a key does not apply).

    Attributes
    ----------
    decay_rate
        α, the true rate of the linearised error dynamics [1/s] (negative: unstable).
    method
        ``floquet``, ``block_eigenvalues``, ``eigenvalues`` or ``transition_matrix``.
    error_estimate
        Floquet: the difference of the rtol 1e-10 and 1e-8 runs; eigenvalues: ε‖A‖κ(λ) [1/s].
    period
        T [s].
    multipliers
        The Floquet multipliers μᵢ, largest |μ| first [-].
    floquet_exponents
        ln|μᵢ|/T [1/s].
    poles
        The eigenvalues of the constant (or rest-state) matrix [1/s].
    segments
        The pieces of the monodromy integration.
    slowest_frozen_pole
        The slowest frozen-time pole [1/s].
    slowest_frozen_time
        The time of the slowest frozen-time pole [s].
    frozen
        The frozen-time poles in short.
    frozen_vs_true
        How they relate to the true rate: ``agree``, ``frozen_faster``, ``frozen_unstable``,
        ``frozen_slower``.
    window
        The moving window (t0, t1) of an aperiodic reference [s].
    transient_gain
        sup‖Φ(t, t0)‖₂ over the window, sampled at 65 times [-].
    window_rate
        −ln‖Φ(t1, t0)‖₂/(t1 − t0) [1/s].
    min_decay_rate
        The requirement the rate was compared with [1/s].
    """

    decay_rate: float | None = field(metadata=key(contract=True, column="float"))
    method: str | None = field(metadata=key(contract=True, column="str"))
    error_estimate: float | None = field(metadata=key(column="float"))
    period: float | None
    multipliers: tuple[Pair, ...] | None
    floquet_exponents: tuple[float | None, ...] | None
    poles: tuple[Pair, ...] | None
    segments: int | None
    slowest_frozen_pole: tuple[float, float] | None
    slowest_frozen_time: float | None
    frozen: FrozenSummary | None = field(metadata=key(part=FrozenSummary))
    frozen_vs_true: str | None
    window: tuple[float, float] | None
    transient_gain: float | None
    window_rate: float | None
    min_decay_rate: float | None
