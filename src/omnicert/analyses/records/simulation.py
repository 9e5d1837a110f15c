"""The record of the ``simulation`` analysis: model (4) under law (29), and computed torque.

The analysis is :mod:`omnicert.analyses.simulation` (docs/methods/simulation.md#metrics).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from omnicert.analyses.records.base import Part, Record, key

__all__ = [
    "ComparisonRecord",
    "ComparisonRun",
    "FirstExceedance",
    "PassiveAndComputedTorque",
    "SimulationRecord",
    "SmallestPeak",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class FirstExceedance(Part):
    """Where a wheel torque first exceeds the limit.

    Attributes
    ----------
    wheel
        The wheel (1-3).
    time
        The time from the start [s].
    """

    wheel: int | None
    time: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class SmallestPeak(Part):
    """The computed-torque gain with the smallest peak, when none matches the passive law's.

    Attributes
    ----------
    kp
        The gain [1/s²].
    peak_wheel_torque
        Its peak wheel torque [N m].
    """

    kp: float | None
    peak_wheel_torque: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class PassiveAndComputedTorque(Part):
    """One metric of both runs, in the metric's unit.

    Attributes
    ----------
    passive
        The passive law's (29).
    computed_torque
        Classical computed torque's.
    """

    passive: float | None
    computed_torque: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ComparisonRun(Part):
    """The computed-torque run of the matched gain, beside the passive one.

    Attributes
    ----------
    peak_wheel_torque
        max_t |τᵢ| per wheel [N m].
    peak_wheel
        The wheel of the peak (1-3).
    peak_time
        Its time from the start [s].
    ise_position, ise_heading, settling_time
        ∫‖e1,xy‖² dt [m² s], ∫e13² dt [rad² s] and the 2 % settling time of ‖e1‖ [s].
    passive_better_position, passive_better_heading
        Whether the passive law's ISE is the smaller one.
    """

    peak_wheel_torque: tuple[float | None, ...] | None
    peak_wheel: int | None
    peak_time: float | None
    ise_position: PassiveAndComputedTorque | None = field(
        metadata=key(part=PassiveAndComputedTorque)
    )
    ise_heading: PassiveAndComputedTorque | None = field(
        metadata=key(part=PassiveAndComputedTorque)
    )
    settling_time: PassiveAndComputedTorque | None = field(
        metadata=key(part=PassiveAndComputedTorque)
    )
    passive_better_position: bool | None
    passive_better_heading: bool | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ComparisonRecord(Part):
    """The computed-torque comparison (docs/methods/simulation.md#computed-torque).

    Attributes
    ----------
    law
        The compared law, in words.
    matched_peak_wheel_torque
        The passive law's peak wheel torque the comparison matches [N m].
    kp, kd
        The matched gains [1/s², 1/s], or None when no gain matches.
    evaluations
        The simulations spent.
    reason
        Why no gain matches, or None.
    smallest_peak
        The gain with the smallest peak when none matches, or None.
    passive_better
        Whether the passive law's ISE is the smaller in position and heading (None: no match).
    run
        The matched run's numbers (its keys are this object's), or None.
    """

    law: str | None
    matched_peak_wheel_torque: float | None
    kp: float | None
    kd: float | None
    evaluations: int | None
    reason: str | None
    smallest_peak: SmallestPeak | None = field(metadata=key(part=SmallestPeak))
    passive_better: bool | None
    run: ComparisonRun | None = field(default=None, metadata=key(part=ComparisonRun, merged=True))


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationRecord(Record):
    """``analyses.simulation`` (null where a key does not apply).

    Attributes
    ----------
    initial_error
        ‖e(0)‖ [SI].
    blowup_bound
        The error norm that counts as divergence [SI].
    horizon
        T − t0 [s].
    wheel_torque_limit
        ``limits.wheel_torque`` [N m], or None.
    start_on_reference
        Whether the run starts on the reference (no initial state declared).
    converged
        ‖e(T)‖ ≤ 2 % of ‖e(0)‖ (from zero error: ≤ 1e-6).
    diverged
        Whether the error passed the blow-up bound.
    final_error
        ‖e(T)‖ [SI].
    peak_wheel_torque
        max_t |τᵢ| per wheel [N m].
    peak_wheel
        The wheel of the peak (1-3).
    peak_time
        Its time from the start [s].
    ise_position, ise_heading
        ∫‖e1,xy‖² dt [m² s] and ∫e13² dt [rad² s].
    settling_time
        The 2 % settling time of ‖e1‖ [s].
    exceeds_limit
        Whether a wheel torque exceeds the limit (None: no limit declared).
    first_exceedance
        Where it first does, or None.
    comparison
        The computed-torque comparison; None without an initial state.
    """

    initial_error: float | None
    blowup_bound: float | None
    horizon: float | None
    wheel_torque_limit: float | None
    start_on_reference: bool | None
    converged: bool | None = field(metadata=key(contract=True))
    diverged: bool | None
    final_error: float | None = field(metadata=key(contract=True, column="float"))
    peak_wheel_torque: tuple[float | None, ...] | None = field(
        metadata=key(contract=True, column="max")
    )
    peak_wheel: int | None = field(metadata=key(contract=True))
    peak_time: float | None = field(metadata=key(contract=True))
    ise_position: float | None
    ise_heading: float | None
    settling_time: float | None
    exceeds_limit: bool | None
    first_exceedance: FirstExceedance | None = field(metadata=key(part=FirstExceedance))
    comparison: ComparisonRecord | None = field(metadata=key(contract=True, part=ComparisonRecord))
