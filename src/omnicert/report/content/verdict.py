"""The verdict box of the report: the claim, the speed margin, and the limits of the claim."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omnicert.report.content.document import (
    _VERIFIED,
    _analyses,
    _factor,
    _label,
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
from omnicert.report.content.text import NOT_RUN, fmt


def _certifying(document: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    return [
        (k, r)
        for k, r in _analyses(document).items()
        if r.get("sound") and r.get("status") == "certified"
    ]


def _claim(document: Mapping[str, Any]) -> tuple[str, str]:
    """Return the claim in one sentence and the speed margin with its physical meaning."""
    verdict = document.get("verdict")
    ref = document.get("reference") or {}
    trajectory = str(ref.get("description") or "declared reference")
    at_speed = (
        f"at the declared speed (ρ* = {fmt(ref.get('max_planar_speed'))} m/s, "
        f"sup|φ̇*| = {fmt(ref.get('max_yaw_rate'))} rad/s)"
    )
    certs = _certifying(document)
    if verdict == "certified" and certs:
        key, r = max(certs, key=lambda kr: (kr[1].get("decay_rate") or 0.0, kr[0] == "lmi"))
        inside = r.get("initial_error_inside")
        omega = _omega(key, r)
        where = (
            f"; {omega} holds the declared initial error"
            if inside
            else ("; no initial state is declared, so the claim is local" if inside is None else "")
        )
        how = _VERIFIED.get(str(r.get("verified")), "not re-verified")
        claim = (
            f"Tracking the {trajectory}, {at_speed}, with controller (29), every error that "
            f"starts in {omega} stays in {omega} and decays at least as fast as e^(−αt) with "
            f"α = {fmt(r.get('decay_rate'))} 1/s, where {region_phrase(key, r)}{where}. "
            f"Proved by the {_label(key, r)} analysis, {how}."
        )
        torque = torque_bound_phrase(key, r)
        if torque is not None and wheel_limit(document) is not None:
            claim += f" Its torque bound: {torque} (limit {fmt(wheel_limit(document))} N m)."
        # The largest margin; without any, the claim's own analysis (and why it has none).
        best = max(certs, key=lambda kr: (_number(kr[1].get("speed_margin")) or -1.0, kr[0] == key))
        return claim, _certified_margin(document, *best)
    sound = [
        (k, r)
        for k, r in _analyses(document).items()
        if r.get("sound") and _ran(r) and r.get("speed_margin") is not None
    ]
    if verdict == "refuted":
        claim = (
            f"Tracking the {trajectory}, {at_speed}, with controller (29) fails the declared "
            f"case: {'; '.join(str(x) for x in document.get('reasons') or [])}"
        )
    elif verdict == "internal_error":
        claim = "The analyses contradict each other; no claim is made (a bug; please report it)."
    else:
        claim = (
            f"No sound analysis certifies tracking the {trajectory}, {at_speed}, with "
            "controller (29), and none refutes it."
        )
    certified = [(k, r) for k, r in sound if r.get("status") == "certified"]
    closest = [(k, r) for k, r in sound if r.get("status") != "certified"]
    if certified:
        key, r = max(certified, key=lambda kr: kr[1].get("speed_margin") or 0.0)
        margin = (
            f"Speed margin: none for the declared case. The {_label(key, r)} "
            f"analysis certifies stability up to {speed_margin_phrase(r)} "
            f"({speed_meaning(document, r.get('speed_margin'))}), but that does not cover what "
            "refutes the case (section 4)."
        )
    elif closest and any(r.get("speed_margin") for _, r in closest):
        key, r = max(closest, key=lambda kr: kr[1].get("speed_margin") or 0.0)
        margin = (
            f"Speed margin: none at the declared speed. Closest: the "
            f"{_label(key, r)} analysis would hold at {speed_margin_phrase(r)} "
            f"({speed_meaning(document, r.get('speed_margin'))}); see section 4."
        )
    elif sound:
        margin = "Speed margin: none; no sound analysis holds at any speed factor tried."
    else:
        margin = f"Speed margin: {NOT_RUN} (no sound analysis ran)."
    why = _margin_reasons(document)
    if why and not sound:
        margin = f"Speed margin: none computed ({why})."
    elif why:
        margin += f" No speed margin: {why}."
    return claim, margin


def _margin_reasons(document: Mapping[str, Any]) -> str:
    """Why sound analyses that ran have no speed margin (``speed_margin_reason``), or ""."""
    out = [
        f"{analysis_label(k, r)}: {r['speed_margin_reason']}"
        for k, r in _analyses(document).items()
        if r.get("sound")
        and _ran(r)
        and r.get("speed_margin") is None
        and r.get("speed_margin_reason")
    ]
    return "; ".join(out)


def _certified_margin(document: Mapping[str, Any], key: str, r: Mapping[str, Any]) -> str:
    """The verdict box's speed margin of a certified case, with what it holds at."""
    label = analysis_label(key, r)
    k = r.get("speed_margin")
    if k is None:
        why = r.get("speed_margin_reason")
        return (
            f"Speed margin ({label}): none computed: {why}."
            if why
            else f"Speed margin ({label}): n/a."
        )
    at = r.get("speed_margin_at")
    meaning = speed_meaning(document, k)
    if not isinstance(at, Mapping):  # an older result: the margin, and no more than it shows
        return (
            f"Speed margin ({label}): {_factor(r)}. The analysis also holds with the trajectory "
            f"run up to {fmt(k)} times as fast, i.e. {meaning}; at which rate, on which region "
            "and with which torque bound is not recorded in this result. The claim above, with "
            "its rate and region, is at the declared speed."
        )
    text = (
        f"Speed margin ({label}): {speed_margin_phrase(r)}. Proved at every speed factor from 1 "
        f"(the declared speed) to {fmt(k)}, i.e. up to {meaning}"
    )
    if at.get("region") == "local":
        text += "; local: for errors close enough to the reference"
    return text + ". The claim above, with its rate and region, is at the declared speed."


def _limits(document: Mapping[str, Any]) -> tuple[str, ...]:
    """List what the claim does not say."""
    out = [
        "The claim is about model (4) with exactly the parameters of section 3; it is local: "
        "errors that start outside Ω are not covered.",
        "The linearised check and the simulation can refute or corroborate, never certify; "
        "the paper's test is shown but never counts.",
    ]
    if _robust(document) is not None:
        out[0] = (
            "The nominal claims are about model (4) with exactly the parameters of section 3; "
            "the robust claims (table 'Plant box') cover every robot of the plant: box, "
            "driven by the controller built from those parameters. Both are local: errors "
            "that start outside their regions are not covered."
        )
    limit = wheel_limit(document)
    certs = _certifying(document)
    if limit is not None and certs:
        bounds = [
            (k, r, max(r["certified_peak_wheel_torque"]))
            for k, r in certs
            if r.get("certified_peak_wheel_torque")
        ]
        within = [(k, r, b) for k, r, b in bounds if b <= limit]
        if within:
            key, rec, bound = min(within, key=lambda krb: krb[2])
            out.append(
                f"Wheel torque limit {fmt(limit)} N m: the {_label(key, rec)} analysis bounds "
                f"every |τ_i| over {_omega(key, rec)} by {fmt(bound)} N m, at the declared "
                "speed."
            )
        else:
            sim = _analyses(document).get("simulation") or {}
            peak = sim.get("peak_wheel_torque")
            out.append(
                f"Wheel torque limit {fmt(limit)} N m: no certifying analysis bounds the torque "
                "within it over its region at the declared speed; only the simulation checks it"
                + (f" (peak {fmt(max(peak))} N m from the declared initial state)" if peak else "")
                + ", and a simulation cannot certify."
            )
    lin = _analyses(document).get("linearised") or {}
    lmi = _analyses(document).get("lmi") or {}
    if lin.get("decay_rate") is not None and lmi.get("decay_rate") is not None:
        out.append(
            f"Certified rate {rate_phrase('lmi', lmi)}, against the true linearised "
            f"rate {fmt(lin['decay_rate'])} 1/s there: the gap is what the certificate gives up."
        )
    for key, r in certs:
        if r.get("speed_margin") is not None:
            out.append(
                f"Faster than declared, the {_label(key, r)} analysis holds up to "
                f"{speed_margin_phrase(r)}."
            )
        elif r.get("speed_margin_reason"):
            out.append(
                f"The {_label(key, r)} analysis has no speed margin: {r['speed_margin_reason']}."
            )
    quals = _qualifiers(document)
    if quals:
        out.append(
            "The certificate is weak (docs/verdicts.md#qualifiers): " + "; ".join(quals) + "."
        )
    return tuple(out)
