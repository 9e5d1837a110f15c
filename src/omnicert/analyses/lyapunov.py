"""The ``lmi`` analysis: a common quadratic V first, a periodic V(t) when the data ask for it.

Two sound Lyapunov methods share one JSON entry (docs/methods/common-lmi.md,
docs/methods/periodic.md):

1. the common P of :mod:`omnicert.analyses.lmi` (cheap: one P for every reference velocity);
2. the periodic P(t) of :mod:`omnicert.analyses.periodic`, which can reach the Floquet rate
   where the yaw rate varies along the path, or where no common P exists at all.

The policy that picks between them lives here, and only here: the periodic method is tried
on periodic references whenever the common P fails, misses a requirement, or proves less than
:data:`PERIODIC_TRIGGER` of the true linearised (Floquet) rate (or no local rate).  That rate
is a shared fact of the check (:meth:`omnicert.analyses.context.Context.linearised_rate`),
computed on first use whether or not the ``linearised`` analysis was requested, so the answer
never depends on which other analyses ran.  Under
:attr:`~omnicert.analyses.context.Plan.VERDICT` a common P that already certifies ends the
analysis: the periodic method could only raise the numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from omnicert.analyses import lmi, periodic
from omnicert.analyses.context import Context, Plan
from omnicert.analyses.margins import margin_at, margin_tag, margin_text
from omnicert.analyses.periodic import proved_claim as periodic_claim
from omnicert.analyses.periodic import torque as periodic_torque
from omnicert.analyses.records import (
    ANALYSIS_ERRORS,
    AnalysisResult,
    LmiPeriodic,
    LmiProofs,
    LmiRecord,
    MarginAt,
    PeriodicProofs,
    PeriodicRecord,
    Record,
    Status,
    failed_result,
)
from omnicert.core.spec import Spec

__all__ = [
    "PERIODIC_TRIGGER",
    "analyse",
    "merge_periodic",
    "periodic_wanted",
    "quick_test",
]

#: The verdict plan's cheap sufficient test of the common P (lmi.quick_test).
quick_test = lmi.quick_test

#: The periodic method runs when the common P's local rate is below this fraction of the
#: linearised truth (or fails, or misses the requirement) on a periodic reference.  0.95 is
#: the tightness the corpus asks of every lemniscate (bench/tightness.py): at 0.9, a heavy
#: anisotropic lemniscate stopped at 0.913 of Floquet where the periodic P(t) proves 0.969.
PERIODIC_TRIGGER = 0.95


def periodic_wanted(spec: Spec, common: AnalysisResult, truth: float | None) -> bool:
    """Whether the periodic P(t) is tried after the common P gave ``common``.

    It runs on periodic references whose common-P certificate fails, misses the requirement, or
    certifies less than :data:`PERIODIC_TRIGGER` of the linearised truth; never when the
    requirement exceeds the truth.  Both paths (cascade and 6-D) search regions that hold a
    declared initial error, and a declared torque limit is met by the certificate's own
    certified bound (:mod:`omnicert.analyses.periodic.torque`).
    """
    ref = spec.trajectory
    if ref.period is None or ref.constant_velocity() is not None or common.status is Status.SKIPPED:
        return False
    if truth is not None and truth < float(spec.requirements.min_decay_rate):
        return False  # no certificate can beat the true rate: the requirement is out of reach
    if common.status is not Status.CERTIFIED:
        return True
    # A common P certified without a local rate (the solve at the requirement proved it, the
    # rate search nothing) certifies no fraction of the truth at all.
    rec = common.record
    if not isinstance(rec, LmiRecord):
        return truth is not None
    local = rec.local_decay_rate or rec.decay_rate
    return truth is not None and (local is None or local < PERIODIC_TRIGGER * truth)


def _run(
    name: str,
    fn: Callable[[Spec, Context], AnalysisResult],
    record: type[Record],
    spec: Spec,
    ctx: Context,
) -> AnalysisResult:
    try:
        return fn(spec, ctx)
    except ANALYSIS_ERRORS as exc:
        return failed_result(name, True, exc, record)


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The ``lmi`` entry: common P, then the periodic P(t) when :func:`periodic_wanted`."""
    ctx = ctx or Context()
    common = _run("lmi", lmi.analyse, LmiRecord, spec, ctx)
    if ctx.plan is Plan.VERDICT and common.status is Status.CERTIFIED:
        return common
    if not periodic_wanted(spec, common, ctx.linearised_decay_rate()):
        return common
    extra = _run("periodic", periodic.analyse, PeriodicRecord, spec, ctx)
    extra = periodic_torque.with_torque_bound(spec, extra, ctx)
    return merge_periodic(spec, common, extra)


def merge_periodic(spec: Spec, common: AnalysisResult, periodic: AnalysisResult) -> AnalysisResult:
    """The ``lmi`` entry with the best sound method that succeeds.

    Both methods' local rates are reported, with the periodic grid size.  The periodic
    certificate replaces the common one when it certifies what the spec asks (a rate ≥ the
    requirement on a region holding the declared initial error, with its certified torque
    bound within a declared limit) at a better rate than the common one's.  A common P that
    certifies stays certified: the periodic method can only add.
    """
    c, p = _lmi_record(common.record), _periodic_record(periodic.record)
    c_proofs = common.data if isinstance(common.data, LmiProofs) else LmiProofs()
    p_proofs = periodic.data if isinstance(periodic.data, PeriodicProofs) else PeriodicProofs()
    c_rate, p_rate = c.local_decay_rate, p.local_decay_rate
    better_local = p_rate is not None and (c_rate is None or p_rate > c_rate)
    # The further proofs a certificate file holds (omnicert.certificate): the local rate's and
    # the speed margin's certificates, and the exact torque bound over the periodic Ω(t).
    proofs = replace(
        c_proofs,
        periodic_certificate=p_proofs.certificate,
        periodic_local_certificate=p_proofs.local_certificate,
        periodic_speed_certificate=p_proofs.speed_certificate,
        periodic_torque_bound=p_proofs.torque_bound,
    )
    tried = _Merge(
        c,
        method="periodic" if better_local else c.method,
        local_decay_rate=p_rate if better_local else c_rate,
        solves=(c.solves or 0) + (p.solves or 0),
        periodic=LmiPeriodic(
            common_local_decay_rate=c_rate,
            periodic_local_decay_rate=p_rate,
            grid_intervals=p.grid_intervals,
            periodic_stages=p.stages,
            periodic_solves=p.solves,
            periodic_verify_seconds=p.verify_seconds,
            periodic_decay_rate=p.decay_rate,
        ),
    )
    status, reason, margin = common.status, common.reason, common.margin
    if periodic.status is not Status.CERTIFIED or p_rate is None:
        # What the periodic method tried is part of a failure's reason (a certified common P's
        # reason stays its own: the periodic method only could not improve it).
        if periodic.status is Status.FAILED or (
            status is not Status.CERTIFIED and periodic.status is Status.NOT_CERTIFIED
        ):
            reason = f"{reason}; {periodic.reason}"
        return _lmi_result(tried.record(), proofs, status, reason, margin, common, periodic)
    # The rate the periodic certificate proves on its region (local without an initial state).
    proved = p.decay_rate if spec.initial_state is not None else p_rate
    # What the periodic certificate did not prove, each named with its requirement.
    needs = []
    required = float(spec.requirements.min_decay_rate)
    at = f" at a rate ≥ {required:g} 1/s" if required > 0 else ""
    if spec.initial_state is not None and not p.initial_error_inside:
        why = p.region_failure
        needs.append(
            f"no region holding the declared initial error found{at}" + (f" ({why})" if why else "")
        )
    if spec.limits is not None:
        bound = p_proofs.torque_bound
        if bound is None or bound > spec.limits.wheel_torque:
            needs.append(
                f"no certified torque bound ≤ {float(spec.limits.wheel_torque):g} N m found"
            )
    if spec.requirements.min_region is not None:
        needs.append("no proved requirements.min_region ball")
    if proved is not None and proved < required:
        needs.append(f"the region's rate {proved:.4g} 1/s is below the required {required:g} 1/s")
    common_rate = c.decay_rate if common.status is Status.CERTIFIED else None
    if needs or proved is None or (common_rate is not None and proved <= common_rate):
        what = f"; {'; '.join(needs)}" if needs else ""
        reason = (
            f"{common.reason}; the periodic method: local rate {p_rate:.4g} 1/s proved "
            f"(N = {p.grid_intervals}){what}"
        )
        margin = f"{common.margin}; periodic local α = {p_rate:.4g}"
        return _lmi_result(tried.record(), proofs, status, reason, margin, common, periodic)
    decay_rate_at = _periodic_at(spec, p_proofs)
    # The speed margin of the best method: each proves the claim on its own range of factors,
    # so the larger one holds.  Without its own margin search (an initial state is declared)
    # the periodic certificate proves exactly the declared speed.
    p_margin, p_at = p.speed_margin, p.speed_margin_at
    c_margin = c.speed_margin if common.status is Status.CERTIFIED else None
    if p_margin is None and c.speed_margin is not None:
        p_margin = 1.0
    if p_margin == 1.0 and p_at is None and c.speed_margin is not None:
        # Nothing proved beyond the declared speed: the margin holds at the main claim.
        p_at = decay_rate_at
    periodic_margin = p_margin is not None and (c_margin is None or p_margin > c_margin)
    adopted = replace(
        tried,
        method="periodic",
        decay_rate=proved,
        initial_error_inside=p.initial_error_inside,
        region_level=p.region_level,
        e23_bound=p.e23_bound,
        min_pivot=p.min_pivot,
        lyapunov_matrix=p.lyapunov_matrix,
        certified_peak_wheel_torque=p.certified_peak_wheel_torque,
        decay_rate_at=decay_rate_at,
        speed_margin=p_margin if periodic_margin else c.speed_margin,
        speed_margin_capped=bool(p.speed_margin_capped)
        if periodic_margin
        else c.speed_margin_capped,
        speed_margin_at=p_at if periodic_margin else c.speed_margin_at,
        speed_margin_method="periodic" if periodic_margin else c.speed_margin_method,
        adopting=True,
    )
    rec = adopted.record()
    tail = f"; the common P certifies {c_rate:.4g} 1/s locally" if c_rate is not None else ""
    if rec.speed_margin is not None:
        tail += f"; speed margin ×{rec.speed_margin:.4g} " + margin_text(rec.speed_margin_at)
    summary = periodic.margin
    if rec.speed_margin is not None:
        summary += "; " + margin_tag(rec.speed_margin, rec.speed_margin_at)
    # The certificate the verdict rests on (``method`` names the best local rate's method even
    # when the common certificate is the one that meets the case): the file's main proof.
    proofs = replace(proofs, certificate_method="periodic")
    return _lmi_result(
        rec, proofs, Status.CERTIFIED, periodic.reason + tail, summary, common, periodic
    )


@dataclass(frozen=True, slots=True)
class _Merge:
    """The merged ``lmi`` record: the common record, and what the periodic method changes."""

    common: LmiRecord
    method: str | None
    local_decay_rate: float | None
    solves: int
    periodic: LmiPeriodic
    decay_rate: float | None = None
    initial_error_inside: bool | None = None
    region_level: float | None = None
    e23_bound: float | None = None
    min_pivot: float | None = None
    lyapunov_matrix: tuple[tuple[float, ...], ...] | None = None
    certified_peak_wheel_torque: tuple[float, ...] | None = None
    decay_rate_at: MarginAt | None = None
    speed_margin: float | None = None
    speed_margin_capped: bool | None = None
    speed_margin_at: MarginAt | None = None
    speed_margin_method: str | None = None
    #: The periodic certificate replaces the common one's numbers (else only the first five
    #: fields change).
    adopting: bool = False

    def record(self) -> LmiRecord:
        """The merged record, built whole from the common one."""
        c = self.common
        if not self.adopting:
            return replace(
                c,
                method=self.method,
                local_decay_rate=self.local_decay_rate,
                solves=self.solves,
                periodic=self.periodic,
                omitted=c.omitted - _SET_BY_MERGE,
            )
        merged = replace(
            c,
            method=self.method,
            local_decay_rate=self.local_decay_rate,
            decay_rate=self.decay_rate,
            initial_error_inside=self.initial_error_inside,
            region_level=self.region_level,
            e23_bound=self.e23_bound,
            verified="exact",
            min_pivot=self.min_pivot,
            lyapunov_matrix=self.lyapunov_matrix,
            certified_peak_wheel_torque=self.certified_peak_wheel_torque,
            decay_rate_at=self.decay_rate_at,
            speed_margin=self.speed_margin,
            speed_margin_capped=self.speed_margin_capped,
            speed_margin_at=self.speed_margin_at,
            solves=self.solves,
            periodic=self.periodic,
            speed_margin_method=self.speed_margin_method,
            omitted=c.omitted
            - _SET_BY_MERGE
            - _SET_BY_ADOPTION
            - (_SET_BY_MARGIN if self.speed_margin_method is not None else frozenset()),
        )
        # The keys the common record lacked follow the periodic method's, as the merge adds them.
        had = set(c.to_dict())
        added = frozenset(merged.to_dict()) - had - _PLACED_BY_FIELDS
        return replace(merged, adopted=added)


#: Keys the merge sets in every merged record.
_SET_BY_MERGE = frozenset({"method", "local_decay_rate", "solves"})
#: Keys the periodic certificate sets when it replaces the common one's.
_SET_BY_ADOPTION = frozenset(
    {
        "decay_rate",
        "initial_error_inside",
        "region_level",
        "e23_bound",
        "verified",
        "min_pivot",
        "lyapunov_matrix",
        "certified_peak_wheel_torque",
        "decay_rate_at",
    }
)
#: Keys the periodic speed margin sets when it is the larger one.
_SET_BY_MARGIN = frozenset({"speed_margin", "speed_margin_capped", "speed_margin_at"})
#: Keys the merged record writes at their own place whatever the common record had.
_PLACED_BY_FIELDS = frozenset(LmiPeriodic.json_keys()) | {"speed_margin_method"}


def _lmi_record(record: Record) -> LmiRecord:
    return record if isinstance(record, LmiRecord) else LmiRecord.null()


def _periodic_record(record: Record) -> PeriodicRecord:
    return record if isinstance(record, PeriodicRecord) else PeriodicRecord.null()


def _periodic_at(spec: Spec, proofs: PeriodicProofs) -> MarginAt | None:
    """What the periodic main claim holds at (``decay_rate_at``), its torque bound included."""
    main = proofs.certificate
    if main is None:
        return None
    main = replace(main, torque_bound=proofs.torque_bound)
    return margin_at(spec, periodic_claim(spec, main))


def _lmi_result(
    rec: LmiRecord,
    proofs: LmiProofs,
    status: Status,
    reason: str,
    margin: str,
    common: AnalysisResult,
    periodic: AnalysisResult,
) -> AnalysisResult:
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=status,
        reason=reason,
        margin=margin,
        record=rec,
        data=proofs,
        seconds=common.seconds + periodic.seconds,
    )
