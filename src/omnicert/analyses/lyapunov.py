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

from dataclasses import replace
from fractions import Fraction
from typing import Any

from omnicert.analyses import lmi, periodic
from omnicert.analyses.context import Context, Plan
from omnicert.analyses.margins import margin_at, margin_tag, margin_text
from omnicert.analyses.periodic import PeriodicCertificate
from omnicert.analyses.periodic import proved_claim as periodic_claim
from omnicert.analyses.periodic import torque as periodic_torque
from omnicert.analyses.records import ANALYSIS_ERRORS, AnalysisResult, Status, failed_result
from omnicert.core.spec import Spec

__all__ = [
    "CERTIFICATE_METHOD",
    "PERIODIC_TRIGGER",
    "analyse",
    "merge_periodic",
    "periodic_wanted",
    "quick_test",
]

#: The verdict plan's cheap sufficient test of the common P (lmi.quick_test).
quick_test = lmi.quick_test

#: Key of ``data`` naming the method whose certificate the verdict rests on, when it is the
#: periodic one (absent: the common one); what ``--certificate`` writes as the main proof.
CERTIFICATE_METHOD = "certificate_method"

#: The periodic method runs when the common P's local rate is below this fraction of the
#: linearised truth (or fails, or misses the requirement) on a periodic reference.
PERIODIC_TRIGGER = 0.9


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
    local = common.record.get("local_decay_rate") or common.record.get("decay_rate")
    return truth is not None and (local is None or local < PERIODIC_TRIGGER * truth)


def _run(name: str, fn: Any, spec: Spec, ctx: Context) -> AnalysisResult:
    try:
        result: AnalysisResult = fn(spec, ctx)
    except ANALYSIS_ERRORS as exc:
        return failed_result(name, True, exc)
    return result


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The ``lmi`` entry: common P, then the periodic P(t) when :func:`periodic_wanted`."""
    ctx = ctx or Context()
    common = _run("lmi", lmi.analyse, spec, ctx)
    if ctx.plan is Plan.VERDICT and common.status is Status.CERTIFIED:
        return common
    if not periodic_wanted(spec, common, ctx.linearised_decay_rate()):
        return common
    extra = _run("periodic", periodic.analyse, spec, ctx)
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
    rec = dict(common.record)
    c_rate = rec.get("local_decay_rate")
    p_rate = periodic.record.get("local_decay_rate")
    rec.update(
        common_local_decay_rate=c_rate,
        periodic_local_decay_rate=p_rate,
        grid_intervals=periodic.record.get("grid_intervals"),
        periodic_stages=periodic.record.get("stages"),
        periodic_solves=periodic.record.get("solves"),
        periodic_verify_seconds=periodic.record.get("verify_seconds"),
        periodic_decay_rate=periodic.record.get("decay_rate"),
    )
    rec["solves"] = (rec.get("solves") or 0) + (periodic.record.get("solves") or 0)
    data = dict(common.data)
    data["periodic_certificate"] = periodic.data.get("certificate")
    # The further proofs a certificate file holds (omnicert.certificate): the local rate's and
    # the speed margin's certificates, and the exact torque bound over the periodic Ω(t).
    for key in ("local_certificate", "speed_certificate", periodic_torque.TORQUE_KEY):
        data[f"periodic_{key}"] = periodic.data.get(key)
    if p_rate is not None and (c_rate is None or p_rate > c_rate):
        rec["method"] = "periodic"
        rec["local_decay_rate"] = p_rate
    status, reason, margin = common.status, common.reason, common.margin
    if periodic.status is not Status.CERTIFIED or p_rate is None:
        # What the periodic method tried is part of a failure's reason (a certified common P's
        # reason stays its own: the periodic method only could not improve it).
        if periodic.status is Status.FAILED or (
            status is not Status.CERTIFIED and periodic.status is Status.NOT_CERTIFIED
        ):
            reason = f"{reason}; {periodic.reason}"
        return _lmi_result(rec, data, status, reason, margin, common, periodic)
    # The rate the periodic certificate proves on its region (local without an initial state).
    proved = periodic.record.get("decay_rate") if spec.initial_state is not None else p_rate
    # What the periodic certificate did not prove, each named with its requirement.
    needs = []
    required = float(spec.requirements.min_decay_rate)
    at = f" at a rate ≥ {required:g} 1/s" if required > 0 else ""
    if spec.initial_state is not None and not periodic.record.get("initial_error_inside"):
        why = periodic.record.get("region_failure")
        needs.append(
            f"no region holding the declared initial error found{at}" + (f" ({why})" if why else "")
        )
    if spec.limits is not None:
        bound = periodic.data.get(periodic_torque.TORQUE_KEY)
        if bound is None or bound > spec.limits.wheel_torque:
            needs.append(
                f"no certified torque bound ≤ {float(spec.limits.wheel_torque):g} N m found"
            )
    if spec.requirements.min_region is not None:
        needs.append("no proved requirements.min_region ball")
    if proved is not None and proved < required:
        needs.append(f"the region's rate {proved:.4g} 1/s is below the required {required:g} 1/s")
    common_rate = rec.get("decay_rate") if common.status is Status.CERTIFIED else None
    if needs or proved is None or (common_rate is not None and proved <= common_rate):
        what = f"; {'; '.join(needs)}" if needs else ""
        reason = (
            f"{common.reason}; the periodic method: local rate {p_rate:.4g} 1/s proved "
            f"(N = {rec['grid_intervals']}){what}"
        )
        margin = f"{common.margin}; periodic local α = {p_rate:.4g}"
        return _lmi_result(rec, data, status, reason, margin, common, periodic)
    rec.update(
        method="periodic",
        decay_rate=proved,
        initial_error_inside=periodic.record.get("initial_error_inside"),
        region_level=periodic.record.get("region_level"),
        e23_bound=periodic.record.get("e23_bound"),
        verified="exact",
        min_pivot=periodic.record.get("min_pivot"),
        lyapunov_matrix=periodic.record.get("lyapunov_matrix"),
        certified_peak_wheel_torque=periodic.record.get("certified_peak_wheel_torque"),
        decay_rate_at=_periodic_at(spec, periodic),
    )
    # The speed margin of the best method: each proves the claim on its own range of factors,
    # so the larger one holds.  Without its own margin search (an initial state is declared)
    # the periodic certificate proves exactly the declared speed.
    p_margin = periodic.record.get("speed_margin")
    p_at = periodic.record.get("speed_margin_at")
    c_margin = rec.get("speed_margin") if common.status is Status.CERTIFIED else None
    if p_margin is None and rec.get("speed_margin") is not None:
        p_margin = 1.0
    if p_margin == 1.0 and p_at is None and rec.get("speed_margin") is not None:
        # Nothing proved beyond the declared speed: the margin holds at the main claim.
        p_at = rec["decay_rate_at"]
    if p_margin is not None and (c_margin is None or p_margin > c_margin):
        rec.update(
            speed_margin=p_margin,
            speed_margin_capped=bool(periodic.record.get("speed_margin_capped")),
            speed_margin_at=p_at,
            speed_margin_method="periodic",
        )
    tail = f"; the common P certifies {c_rate:.4g} 1/s locally" if c_rate is not None else ""
    if rec.get("speed_margin") is not None:
        tail += f"; speed margin ×{rec['speed_margin']:.4g} " + margin_text(
            rec.get("speed_margin_at")
        )
    # The certificate the verdict rests on (``method`` names the best local rate's method even
    # when the common certificate is the one that meets the case): the file's main proof.
    data[CERTIFICATE_METHOD] = "periodic"
    summary = periodic.margin
    if rec.get("speed_margin") is not None:
        summary += "; " + margin_tag(rec["speed_margin"], rec.get("speed_margin_at"))
    return _lmi_result(
        rec, data, Status.CERTIFIED, periodic.reason + tail, summary, common, periodic
    )


def _periodic_at(spec: Spec, periodic: AnalysisResult) -> dict[str, Any] | None:
    """What the periodic main claim holds at (``decay_rate_at``), its torque bound included."""
    main = periodic.data.get("certificate")
    if not isinstance(main, PeriodicCertificate):
        return None
    bound = periodic.data.get(periodic_torque.TORQUE_KEY)
    main = replace(main, torque_bound=bound if isinstance(bound, Fraction) else None)
    return margin_at(spec, periodic_claim(spec, main))


def _lmi_result(
    rec: dict[str, Any],
    data: dict[str, Any],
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
        data=data,
        seconds=common.seconds + periodic.seconds,
    )
