"""The verdict box of the report: the claim, the speed margin, and the limits of the claim."""

from __future__ import annotations

from omnicert.analyses.records import (
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LinearisedRecord,
    LmiRecord,
    SimulationRecord,
    Status,
)
from omnicert.pipeline.output import CheckOutput
from omnicert.report.content.document import (
    _VERIFIED,
    _factor,
    _label,
    _margined,
    _ran,
    analysis_label,
    speed_meaning,
    wheel_limit,
)
from omnicert.report.content.evidence import _qualifiers
from omnicert.report.content.model import _robust
from omnicert.report.content.phrases import (
    _number,
    _omega,
    rate_phrase,
    region_phrase,
    speed_margin_phrase,
    torque_bound_phrase,
)
from omnicert.report.content.text import NOT_RUN, _largest, fmt


def _certifying(output: CheckOutput) -> list[AnalysisResult]:
    return [a for a in output.analyses if a.sound and a.status is Status.CERTIFIED]


def _decay_rate(a: AnalysisResult) -> float | None:
    """The record's ``decay_rate``, for the analyses that have one."""
    rec = a.record
    if isinstance(rec, ClosedFormCorrectedRecord | LmiRecord | LinearisedRecord):
        return rec.decay_rate
    return None


def _speed_margin(a: AnalysisResult) -> float | None:
    rec = _margined(a)
    return rec.speed_margin if rec is not None else None


def _margin_reason(a: AnalysisResult) -> str | None:
    rec = _margined(a)
    return rec.speed_margin_reason if rec is not None else None


def _claim(output: CheckOutput) -> tuple[str, str]:
    """Return the claim in one sentence and the speed margin with its physical meaning."""
    verdict = output.verdict
    ref = output.reference
    trajectory = str(ref.description or "declared reference")
    at_speed = (
        f"at the declared speed (ρ* = {fmt(ref.max_planar_speed)} m/s, "
        f"sup|φ̇*| = {fmt(ref.max_yaw_rate)} rad/s)"
    )
    certs = _certifying(output)
    if verdict == "certified" and certs:
        r = max(certs, key=lambda a: (_decay_rate(a) or 0.0, a.name == "lmi"))
        key = r.name
        rec = _margined(r)
        inside = rec.initial_error_inside if rec is not None else None
        omega = _omega(key, r)
        where = (
            f"; {omega} holds the declared initial error"
            if inside
            else ("; no initial state is declared, so the claim is local" if inside is None else "")
        )
        how = _VERIFIED.get(str(rec.verified if rec is not None else None), "not re-verified")
        claim = (
            f"Tracking the {trajectory}, {at_speed}, with controller (29), every error that "
            f"starts in {omega} stays in {omega} and decays at least as fast as e^(−αt) with "
            f"α = {fmt(_decay_rate(r))} 1/s, where {region_phrase(key, r)}{where}. "
            f"Proved by the {_label(key, r)} analysis, {how}."
        )
        torque = torque_bound_phrase(key, r)
        if torque is not None and wheel_limit(output) is not None:
            claim += f" Its torque bound: {torque} (limit {fmt(wheel_limit(output))} N m)."
        # The largest margin; without any, the claim's own analysis (and why it has none).
        best = max(certs, key=lambda a: (_number(_speed_margin(a)) or -1.0, a.name == key))
        return claim, _certified_margin(output, best)
    sound = [a for a in output.analyses if a.sound and _ran(a) and _speed_margin(a) is not None]
    if verdict == "refuted":
        claim = (
            f"Tracking the {trajectory}, {at_speed}, with controller (29) fails the declared "
            f"case: {'; '.join(output.reasons)}"
        )
    elif verdict == "internal_error":
        claim = "The analyses contradict each other; no claim is made (a bug; please report it)."
    else:
        claim = (
            f"No sound analysis certifies tracking the {trajectory}, {at_speed}, with "
            "controller (29), and none refutes it."
        )
    certified = [a for a in sound if a.status is Status.CERTIFIED]
    closest = [a for a in sound if a.status is not Status.CERTIFIED]
    if certified:
        r = max(certified, key=lambda a: _speed_margin(a) or 0.0)
        margin = (
            f"Speed margin: none for the declared case. The {_label(r.name, r)} "
            f"analysis certifies stability up to {speed_margin_phrase(r.record)} "
            f"({speed_meaning(output, _speed_margin(r))}), but that does not cover what "
            "refutes the case (section 4)."
        )
    elif closest and any(_speed_margin(a) for a in closest):
        r = max(closest, key=lambda a: _speed_margin(a) or 0.0)
        margin = (
            f"Speed margin: none at the declared speed. Closest: the "
            f"{_label(r.name, r)} analysis would hold at {speed_margin_phrase(r.record)} "
            f"({speed_meaning(output, _speed_margin(r))}); see section 4."
        )
    elif sound:
        margin = "Speed margin: none; no sound analysis holds at any speed factor tried."
    else:
        margin = f"Speed margin: {NOT_RUN} (no sound analysis ran)."
    why = _margin_reasons(output)
    if why and not sound:
        margin = f"Speed margin: none computed ({why})."
    elif why:
        margin += f" No speed margin: {why}."
    return claim, margin


def _margin_reasons(output: CheckOutput) -> str:
    """Why sound analyses that ran have no speed margin (``speed_margin_reason``), or ""."""
    out = [
        f"{analysis_label(a.name, a)}: {_margin_reason(a)}"
        for a in output.analyses
        if a.sound and _ran(a) and _speed_margin(a) is None and _margin_reason(a)
    ]
    return "; ".join(out)


def _certified_margin(output: CheckOutput, r: AnalysisResult) -> str:
    """The verdict box's speed margin of a certified case, with what it holds at."""
    label = analysis_label(r.name, r)
    rec = _margined(r)
    k = rec.speed_margin if rec is not None else None
    if rec is None or k is None:
        why = _margin_reason(r)
        return (
            f"Speed margin ({label}): none computed: {why}."
            if why
            else f"Speed margin ({label}): n/a."
        )
    at = rec.speed_margin_at
    meaning = speed_meaning(output, k)
    if at is None:  # an older result: the margin, and no more than it shows
        return (
            f"Speed margin ({label}): {_factor(k, rec.speed_margin_capped)}. The analysis also "
            f"holds with the trajectory run up to {fmt(k)} times as fast, i.e. {meaning}; at "
            "which rate, on which region and with which torque bound is not recorded in this "
            "result. The claim above, with its rate and region, is at the declared speed."
        )
    text = (
        f"Speed margin ({label}): {speed_margin_phrase(rec)}. Proved at every speed factor from 1 "
        f"(the declared speed) to {fmt(k)}, i.e. up to {meaning}"
    )
    if at.region == "local":
        text += "; local: for errors close enough to the reference"
    return text + ". The claim above, with its rate and region, is at the declared speed."


def _limits(output: CheckOutput) -> tuple[str, ...]:
    """List what the claim does not say."""
    out = [
        "The claim is about model (4) with exactly the parameters of section 3; it is local: "
        "errors that start outside Ω are not covered.",
        "The linearised check and the simulation can refute or corroborate, never certify; "
        "the paper's test is shown but never counts.",
    ]
    if _robust(output) is not None:
        out[0] = (
            "The nominal claims are about model (4) with exactly the parameters of section 3; "
            "the robust claims (table 'Plant box') cover every robot of the plant: box, "
            "driven by the controller built from those parameters. Both are local: errors "
            "that start outside their regions are not covered."
        )
    limit = wheel_limit(output)
    certs = _certifying(output)
    if limit is not None and certs:
        bounds = [
            (a, max(rec.certified_peak_wheel_torque))
            for a in certs
            if (rec := _margined(a)) is not None and rec.certified_peak_wheel_torque
        ]
        within = [(a, b) for a, b in bounds if b <= limit]
        if within:
            best, bound = min(within, key=lambda ab: ab[1])
            out.append(
                f"Wheel torque limit {fmt(limit)} N m: the {_label(best.name, best)} analysis "
                f"bounds every |τ_i| over {_omega(best.name, best)} by {fmt(bound)} N m, at the "
                "declared speed."
            )
        else:
            sim = output.analysis("simulation")
            srec = sim.record if sim is not None else None
            peak = srec.peak_wheel_torque if isinstance(srec, SimulationRecord) else None
            out.append(
                f"Wheel torque limit {fmt(limit)} N m: no certifying analysis bounds the torque "
                "within it over its region at the declared speed; only the simulation checks it"
                + (
                    f" (peak {fmt(_largest(peak))} N m from the declared initial state)"
                    if peak
                    else ""
                )
                + ", and a simulation cannot certify."
            )
    lin, lmi = output.analysis("linearised"), output.analysis("lmi")
    truth = _decay_rate(lin) if lin is not None else None
    if truth is not None and lmi is not None and _decay_rate(lmi) is not None:
        out.append(
            f"Certified rate {rate_phrase('lmi', lmi)}, against the true linearised "
            f"rate {fmt(truth)} 1/s there: the gap is what the certificate gives up."
        )
    for a in certs:
        if _speed_margin(a) is not None:
            out.append(
                f"Faster than declared, the {_label(a.name, a)} analysis holds up to "
                f"{speed_margin_phrase(a.record)}."
            )
        elif _margin_reason(a):
            out.append(
                f"The {_label(a.name, a)} analysis has no speed margin: {_margin_reason(a)}."
            )
    quals = _qualifiers(output)
    if quals:
        out.append(
            "The certificate is weak (docs/verdicts.md#qualifiers): " + "; ".join(quals) + "."
        )
    return tuple(out)
