"""Section 4 of the report, what would make it pass: the binding conditions and what to change."""

from __future__ import annotations

from omnicert.analyses.records import (
    AnalysisResult,
    LinearisedRecord,
    LmiRecord,
    SimulationRecord,
    Status,
)
from omnicert.pipeline.output import CheckOutput
from omnicert.report.content.document import (
    _margined,
    analysis_label,
    min_rate,
    speed_meaning,
    wheel_limit,
)
from omnicert.report.content.phrases import _margin_conditions, torque_bound_phrase
from omnicert.report.content.records import Remedy
from omnicert.report.content.text import _largest, fmt
from omnicert.report.content.verdict import _limits


def _remedies(output: CheckOutput) -> tuple[str, str, tuple[Remedy, ...]]:
    verdict = output.verdict
    if verdict == "certified":
        return (
            "Limits of the claim",
            "Certified: nothing needs to change. The claim holds only as stated:",
            tuple(Remedy(text, "") for text in _limits(output)),
        )
    out: list[Remedy] = []
    limit = wheel_limit(output)
    required = min_rate(output)
    lmi = output.analysis("lmi")
    for a in output.analyses:
        label = analysis_label(a.name, a)
        if a.status is Status.REFUTED:
            out.append(
                Remedy(
                    f"{label}: {a.reason}",
                    _refuted_change(a, limit, required, lmi),
                    refutes=True,
                )
            )
        elif a.sound and a.status is Status.NOT_CERTIFIED:
            out.append(Remedy(f"{label}: {a.reason}", _sound_change(output, a, limit, required)))
        elif a.sound and a.status is Status.FAILED:
            out.append(Remedy(f"{label}: {a.reason}", "Fix the failure above and check again."))
    out.sort(key=lambda rem: not rem.refutes)
    if not out:
        out.append(
            Remedy(
                "No sound analysis ran."
                if verdict != "internal_error"
                else "Internal contradiction.",
                "Run the closed-form and LMI analyses (omnicert check without --analyses)."
                if verdict != "internal_error"
                else "Report the input file and this report as a bug.",
            )
        )
    intro = (
        "Refuted: the declared case fails. The binding conditions, and what to change:"
        if verdict == "refuted"
        else "Not certified: nothing refutes the case, but no sound certificate covers it. The "
        "binding conditions, and what to change:"
    )
    return "What would make it pass", intro, tuple(out)


def _refuted_change(
    a: AnalysisResult, limit: float | None, min_rate: float, lmi: AnalysisResult | None
) -> str:
    key, r = a.name, a.record
    if key == "simulation" and isinstance(r, SimulationRecord) and r.exceeds_limit:
        peak = _largest(r.peak_wheel_torque or (0.0,))
        text = (
            f"Raise the wheel torque limit to at least {fmt(peak)} N m (the simulated peak), or "
            "lower the peak: it is set by the feed-forward plus (I + K1)e1 + (R + K2)e2 of (29)"
        )
        if r.peak_time is not None and float(r.peak_time) <= 1e-9:
            text += (
                "; here the peak is at t = 0, i.e. the gains acting on the initial error, so "
                "start closer to the reference or use smaller K1, K2"
            )
        bound = torque_bound_phrase("lmi", lmi)
        if bound:
            text += f". A certificate also needs its certified bound ({bound}) within the limit"
        return text + "."
    if key == "simulation":
        return (
            "The nonlinear closed loop leaves the blow-up bound from the declared initial "
            "state: start closer to the reference, slow the trajectory, or add damping (R + K2)."
        )
    if key == "linearised":
        rate = r.decay_rate if isinstance(r, LinearisedRecord) else None
        if rate is not None and rate > 0 and min_rate > 0:
            return (
                f"No certificate can be faster than the true rate {fmt(rate)} 1/s: lower "
                f"min_decay_rate to at most that (certified rates are lower still), or change "
                "the gains to make the slowest mode faster."
            )
        return (
            "The linearised error dynamics are unstable at the declared speed: slow the "
            "trajectory or change the gains."
        )
    return "Change what the reason names and check again."


def _sound_change(
    output: CheckOutput, a: AnalysisResult, limit: float | None, min_rate: float
) -> str:
    changes = []
    r = _margined(a)
    k = r.speed_margin if r is not None else None
    if r is not None and k is not None and 0 < k < 1:
        at = r.speed_margin_at
        holds = _margin_conditions(at) if at is not None else ""
        changes.append(
            f"run the trajectory at most ×{fmt(k)} as fast ({speed_meaning(output, k)})"
            + (f": there it holds{holds}" if holds else "")
        )
    if r is not None and r.initial_error_inside is False:
        changes.append("start closer to the reference: the initial error lies outside Ω")
    rate = r.decay_rate if r is not None else None
    if min_rate > 0 and rate is not None and rate < min_rate:
        changes.append(f"lower min_decay_rate to at most {fmt(rate)} 1/s (certified here)")
    bound = r.certified_peak_wheel_torque if r is not None else None
    if limit is not None and bound and max(bound) > limit:
        changes.append(
            f"raise the torque limit to {fmt(max(bound))} N m (the certified bound over the "
            "region, at the declared speed) or certify a smaller region (a smaller initial error)"
        )
    local = a.record.local_decay_rate if isinstance(a.record, LmiRecord) else None
    if local and rate is None:
        changes.append(
            f"a local certificate exists (rate {fmt(local)} 1/s) but no region "
            "holds the initial error: start closer to the reference"
        )
    if not changes:
        changes.append("raise the damping R + K2 (the conditions need R + K2 to dominate (a/2)F)")
    text = "; ".join(changes)
    return text[0].upper() + text[1:] + "."
