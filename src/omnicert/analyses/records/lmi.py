"""The records and proofs of the ``lmi`` entry: the common P, and the periodic P(t) merged into it.

The entry is :mod:`omnicert.analyses.lyapunov` (docs/methods/common-lmi.md,
docs/methods/periodic.md): the common-P analysis (:mod:`omnicert.analyses.lmi`) makes an
:class:`LmiRecord`, the periodic method (:mod:`omnicert.analyses.periodic`) a
:class:`PeriodicRecord`, and the entry merges the two (``merge_periodic``).  The proofs
(:class:`LmiProofs`, :class:`PeriodicProofs`) are what ``--certificate`` writes
(:mod:`omnicert.certificate.build`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any, ClassVar

from omnicert.analyses.records.base import Part, Record, key
from omnicert.analyses.records.margin import MarginAt

if TYPE_CHECKING:
    from omnicert.proofs.common import CommonCertificate
    from omnicert.proofs.periodic import PeriodicCertificate

__all__ = [
    "LmiPeriodic",
    "LmiProofs",
    "LmiRecord",
    "PeriodicProofs",
    "PeriodicRecord",
    "PeriodicStage",
]

#: A symmetric 6×6 matrix, row by row [SI].
Matrix = tuple[tuple[float, ...], ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class PeriodicStage(Part):
    """One stage of the periodic method's adaptive grid search (docs/methods/periodic.md).

    Attributes
    ----------
    intervals
        The grid's number of intervals.
    rate
        The best rate its float solves found [1/s] (negative: none).
    solves
        The solves spent up to the end of the stage.
    """

    intervals: int | None
    rate: float | None
    solves: int | None


@dataclass(frozen=True, slots=True, kw_only=True)
class LmiPeriodic(Part):
    """The periodic method's numbers in the ``lmi`` record (written when it ran).

    Attributes
    ----------
    common_local_decay_rate, periodic_local_decay_rate
        Each method's certified local rate [1/s], or None.
    grid_intervals
        The periodic certificate's number of grid intervals N.
    periodic_stages
        The stages of its grid search.
    periodic_solves
        The solves it spent.
    periodic_verify_seconds
        The wall time of its exact proofs [s].
    periodic_decay_rate
        Its certified rate on its region [1/s], or None.
    """

    common_local_decay_rate: float | None
    periodic_local_decay_rate: float | None
    grid_intervals: int | None
    periodic_stages: tuple[PeriodicStage, ...] | None = field(metadata=key(part=PeriodicStage))
    periodic_solves: int | None
    periodic_verify_seconds: float | None
    periodic_decay_rate: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class LmiRecord(Record):
    """``analyses.lmi`` (docs/methods/common-lmi.md#rate-and-region, docs/methods/periodic.md).

    Attributes
    ----------
    method
        The method of the best local rate: ``common`` or ``periodic``.
    local_decay_rate
        The best certified local rate (Ω shrunk to the reference), at the declared speed [1/s].
    decay_rate
        The certified rate on the region Ω at the declared speed [1/s] (full plan), or None.
    speed_margin
        The speed margin [-] (docs/verdicts.md#speed-margin), or None.
    speed_margin_capped
        Whether it reached the search cap (100).
    region_level
        c of Ω = {eᵀPe ≤ c} [SI], or None (local).
    e23_bound
        b of Ω ⊂ {|e23| ≤ b} [rad/s].
    region_e1_radius
        The radius of the largest ball of e1 (e2 = 0) inside Ω [m].
    initial_error_inside
        Whether Ω holds the initial error (None: no initial state declared).
    certified_peak_wheel_torque
        The certified bound of every wheel torque over Ω, per wheel [N m], or None.
    verified
        ``exact`` or ``none``.
    min_pivot
        The smallest exact LDLᵀ pivot of the proof [-].
    certificate
        The path of the certificate file written with ``--certificate``, or None.
    velocity_set
        The set S of reference velocities the common P covers, in words.
    kappa, margin
        The SDP's condition bound and strictness margin (:mod:`omnicert.numeric.sdp`) [-].
    lyapunov_matrix
        P (for a periodic certificate P(t0)) [SI]; left out without a certificate.
    proved_rate
        The rate the solve at the required rate proved [1/s]; left out when not used.
    decay_rate_at, speed_margin_at
        What the certified rate, and the speed margin, hold at (None: nothing covered).
    speed_margin_reason
        Why ``speed_margin`` is None, when it is.
    solves
        The SDP solves spent (both methods).
    solver_seconds, cvxpy_seconds, seconds
        The common P's wall times in the solver, in cvxpy, and in all [s]; left out under the
        verdict plan's solve at the requirement.
    periodic
        The periodic method's numbers, when it ran (its keys are this object's).
    speed_margin_method
        ``periodic`` when the speed margin is the periodic certificate's; left out otherwise.
    certificate_method
        The method whose certificate the verdict rests on, as a saved result may record it
        (this version keeps it in :class:`LmiProofs` and leaves the key out).
    adopted
        Keys the periodic certificate gave a common record that had none: written after the
        periodic method's keys, where the merge adds them (not a key).
    """

    #: The sweep columns in the order of the sweeps.
    COLUMN_ORDER: ClassVar[tuple[str, ...] | None] = (
        "method",
        "decay_rate",
        "proved_rate",
        "local_decay_rate",
        "speed_margin",
        "speed_margin_capped",
        "region_level",
        "e23_bound",
        "solves",
    )

    method: str | None = field(metadata=key(contract=True, column="str"))
    local_decay_rate: float | None = field(metadata=key(contract=True, column="float"))
    decay_rate: float | None = field(metadata=key(contract=True, column="float"))
    speed_margin: float | None = field(metadata=key(contract=True, column="float"))
    speed_margin_capped: bool | None = field(metadata=key(contract=True, column="bool"))
    region_level: float | None = field(metadata=key(contract=True, column="float"))
    e23_bound: float | None = field(metadata=key(column="float"))
    region_e1_radius: float | None
    initial_error_inside: bool | None = field(metadata=key(contract=True))
    certified_peak_wheel_torque: tuple[float, ...] | None = field(metadata=key(contract=True))
    verified: str | None = field(metadata=key(contract=True))
    min_pivot: float | None = field(metadata=key(contract=True))
    certificate: str | None = field(metadata=key(contract=True))
    velocity_set: str | None
    kappa: float | None
    margin: float | None
    lyapunov_matrix: Matrix | None = field(default=None, metadata=key(omit_none=True))
    proved_rate: float | None = field(default=None, metadata=key(omit_none=True, column="float"))
    decay_rate_at: MarginAt | None = field(metadata=key(part=MarginAt))
    speed_margin_at: MarginAt | None = field(metadata=key(part=MarginAt))
    speed_margin_reason: str | None
    solves: int | None = field(metadata=key(column="int"))
    solver_seconds: float | None = field(default=None, metadata=key(omit_none=True))
    cvxpy_seconds: float | None = field(default=None, metadata=key(omit_none=True))
    seconds: float | None = field(default=None, metadata=key(omit_none=True))
    periodic: LmiPeriodic | None = field(default=None, metadata=key(part=LmiPeriodic, merged=True))
    speed_margin_method: str | None = field(default=None, metadata=key(omit_none=True))
    certificate_method: str | None = field(default=None, metadata=key(omit_none=True))
    adopted: frozenset[str] = field(default=frozenset(), repr=False, metadata=key(in_object=False))

    def to_dict(self) -> dict[str, Any]:
        """The JSON object; the ``adopted`` keys after the periodic method's."""
        out = Record.to_dict(self)
        if not self.adopted:
            return out
        block = set(LmiPeriodic.json_keys())
        names = list(out)
        end = max((i + 1 for i, k in enumerate(names) if k in block), default=len(names))
        head = [k for k in names[:end] if k not in self.adopted]
        late = [k for k in names if k in self.adopted]
        tail = [k for k in names[end:] if k not in self.adopted]
        return {k: out[k] for k in head + late + tail}


@dataclass(frozen=True, slots=True, kw_only=True)
class PeriodicRecord(Record):
    """The periodic method's record (merged into :class:`LmiRecord` by the ``lmi`` entry).

    Attributes
    ----------
    method
        Always ``periodic``.
    local_decay_rate
        The certified local rate [1/s], or None.
    grid_intervals
        The local certificate's number of grid intervals.
    stages
        The stages of the grid search.
    solves, work
        The solves and the work (grid intervals solved) spent.
    solver_seconds, verify_seconds
        The wall times of the solves and of the exact proofs [s].
    verified
        ``exact`` or ``none``.
    min_pivot
        The smallest exact pivot of the local proof [-].
    speed_margin, speed_margin_capped, speed_margin_at, speed_margin_reason
        The speed margin of the reported certificate [-], as :class:`LmiRecord`'s; left out
        where it was not searched.
    speed_certificate_factors
        The speed factors the margin's certificate covers [-]; left out without one.
    region_failure
        Why no region holding the declared initial error was found; left out without an
        initial state.
    region_level
        c of Ω(t) = {eᵀP(t)e ≤ c} [SI], or None.
    e23_bound
        b of Ω(t) ⊂ {|e23| ≤ b} [rad/s], or None.
    decay_rate
        The rate proved on Ω(t) [1/s], or None.
    initial_error_inside
        Whether Ω(t0) holds the initial error (None: no initial state declared).
    lyapunov_matrix
        P(t0) of the reported certificate [SI].
    certified_peak_wheel_torque
        The certified bound of every wheel torque over Ω(t), per wheel [N m]; left out when
        not computed.
    """

    method: str | None = field(metadata=key(contract=True))
    local_decay_rate: float | None = field(metadata=key(contract=True))
    grid_intervals: int | None
    stages: tuple[PeriodicStage, ...] | None = field(metadata=key(part=PeriodicStage))
    solves: int | None
    work: int | None
    solver_seconds: float | None
    verify_seconds: float | None
    verified: str | None
    min_pivot: float | None
    speed_margin: float | None = field(default=None, metadata=key(omit_none=True))
    speed_margin_capped: bool | None = field(default=None, metadata=key(omit_none=True))
    speed_margin_at: MarginAt | None = field(
        default=None, metadata=key(part=MarginAt, omit_none=True)
    )
    speed_margin_reason: str | None = field(default=None, metadata=key(omit_none=True))
    speed_certificate_factors: tuple[float, ...] | None = field(
        default=None, metadata=key(omit_none=True)
    )
    region_failure: str | None = field(default=None, metadata=key(omit_none=True))
    region_level: float | None
    e23_bound: float | None
    decay_rate: float | None
    initial_error_inside: bool | None
    lyapunov_matrix: Matrix | None
    certified_peak_wheel_torque: tuple[float, ...] | None = field(
        default=None, metadata=key(omit_none=True)
    )


@dataclass(frozen=True, slots=True)
class PeriodicProofs:
    """The proofs of the periodic method (its ``AnalysisResult.data``).

    Attributes
    ----------
    certificate
        The certificate the result reports: the region's, else the local one.
    local_certificate
        The local rate's certificate.
    speed_certificate
        The speed margin's certificate, or None.
    torque_bound
        The exact certified wheel-torque bound over ``certificate``'s Ω(t) [N m], or None
        (:mod:`omnicert.analyses.periodic.torque`).
    """

    certificate: PeriodicCertificate | None = None
    local_certificate: PeriodicCertificate | None = None
    speed_certificate: PeriodicCertificate | None = None
    torque_bound: Fraction | None = None


@dataclass(frozen=True, slots=True)
class LmiProofs:
    """The proofs of the ``lmi`` entry (its ``AnalysisResult.data``).

    What ``--certificate`` writes (docs/threat-model.md#format).

    Attributes
    ----------
    certificate
        The common P's certificate the record reports, or None.
    speed_certificate
        The common P's speed-margin certificate, or None.
    local_certificate
        The common P's local-rate certificate, or None.
    periodic_certificate, periodic_local_certificate, periodic_speed_certificate
        The periodic method's (:class:`PeriodicProofs`), when it ran.
    periodic_torque_bound
        The exact wheel-torque bound over the periodic certificate's Ω(t) [N m], or None.
    certificate_method
        The method whose certificate the verdict rests on: the file's main proof.
    """

    certificate: CommonCertificate | None = None
    speed_certificate: CommonCertificate | None = None
    local_certificate: CommonCertificate | None = None
    periodic_certificate: PeriodicCertificate | None = None
    periodic_local_certificate: PeriodicCertificate | None = None
    periodic_speed_certificate: PeriodicCertificate | None = None
    periodic_torque_bound: Fraction | None = None
    certificate_method: str = "common"
