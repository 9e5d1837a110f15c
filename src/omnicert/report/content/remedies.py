"""Section 4 of the report, what would make it pass: the binding conditions and what to change."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omnicert.report.content.document import (
    _analyses,
    analysis_label,
    min_rate,
    speed_meaning,
    wheel_limit,
)
from omnicert.report.content.phrases import _margin_conditions, torque_bound_phrase
from omnicert.report.content.records import Remedy
from omnicert.report.content.text import fmt
from omnicert.report.content.verdict import _limits


def _remedies(document: Mapping[str, Any]) -> tuple[str, str, tuple[Remedy, ...]]:
    verdict = document.get("verdict")
    analyses = _analyses(document)
    if verdict == "certified":
        return (
            "Limits of the claim",
            "Certified: nothing needs to change. The claim holds only as stated:",
            tuple(Remedy(text, "") for text in _limits(document)),
        )
    out: list[Remedy] = []
    limit = wheel_limit(document)
    required = min_rate(document)
    lmi = analyses.get("lmi") or {}
    for key, r in analyses.items():
        status = r.get("status")
        reason = str(r.get("reason") or "")
        label = analysis_label(key, r)
        if status == "refuted":
            out.append(
                Remedy(
                    f"{label}: {reason}",
                    _refuted_change(key, r, limit, required, lmi),
                    refutes=True,
                )
            )
        elif r.get("sound") and status == "not_certified":
            out.append(Remedy(f"{label}: {reason}", _sound_change(document, r, limit, required)))
        elif r.get("sound") and status == "failed":
            out.append(Remedy(f"{label}: {reason}", "Fix the failure above and check again."))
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
    key: str, r: Mapping[str, Any], limit: float | None, min_rate: float, lmi: Mapping[str, Any]
) -> str:
    if key == "simulation" and r.get("exceeds_limit"):
        peak = max(r.get("peak_wheel_torque") or [0.0])
        text = (
            f"Raise the wheel torque limit to at least {fmt(peak)} N m (the simulated peak), or "
            "lower the peak: it is set by the feed-forward plus (I + K1)e1 + (R + K2)e2 of (29)"
        )
        if r.get("peak_time") is not None and float(r["peak_time"]) <= 1e-9:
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
        rate = r.get("decay_rate")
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
    document: Mapping[str, Any], r: Mapping[str, Any], limit: float | None, min_rate: float
) -> str:
    changes = []
    k = r.get("speed_margin")
    if k is not None and 0 < k < 1:
        at = r.get("speed_margin_at")
        holds = _margin_conditions(at) if isinstance(at, Mapping) else ""
        changes.append(
            f"run the trajectory at most ×{fmt(k)} as fast ({speed_meaning(document, k)})"
            + (f": there it holds{holds}" if holds else "")
        )
    if r.get("initial_error_inside") is False:
        changes.append("start closer to the reference: the initial error lies outside Ω")
    rate = r.get("decay_rate")
    if min_rate > 0 and rate is not None and rate < min_rate:
        changes.append(f"lower min_decay_rate to at most {fmt(rate)} 1/s (certified here)")
    bound = r.get("certified_peak_wheel_torque")
    if limit is not None and bound and max(bound) > limit:
        changes.append(
            f"raise the torque limit to {fmt(max(bound))} N m (the certified bound over the "
            "region, at the declared speed) or certify a smaller region (a smaller initial error)"
        )
    if r.get("local_decay_rate") and r.get("decay_rate") is None:
        changes.append(
            f"a local certificate exists (rate {fmt(r['local_decay_rate'])} 1/s) but no region "
            "holds the initial error: start closer to the reference"
        )
    if not changes:
        changes.append("raise the damping R + K2 (the conditions need R + K2 to dominate (a/2)F)")
    text = "; ".join(changes)
    return text[0].upper() + text[1:] + "."
