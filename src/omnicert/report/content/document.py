"""Reading a result document: its records, declared limits and the analyses' display names."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from omnicert.report.content.text import NOT_RUN, fmt

#: Display names of the analyses of docs/verdicts.md#analyses, in the report's order.  The LMI's
#: name says which method proved it (:func:`analysis_label`): "LMI (common P)" or
#: "LMI (periodic P(t))"; "LMI" is for a record that names neither.
ANALYSIS_LABELS: Mapping[str, str] = {
    "closed_form_paper": "Paper's test, as printed",
    "closed_form_corrected": "Corrected closed form (V2)",
    "lmi": "LMI",
    "linearised": "Linearised (Floquet)",
    "simulation": "Simulation",
    "robust": "Robust (plant: box)",
}


#: What each analysis is, one phrase (shown under its name in the evidence table).
ANALYSIS_METHODS: Mapping[str, str] = {
    "closed_form_paper": "eq. (23), γ1–γ3 of (28), Prop. 8",
    "closed_form_corrected": "corrected (23), pointwise test; docs/paper-errata.md#v2",
    "lmi": "V = eᵀPe over all reference velocities, re-proved exactly",
    "linearised": "error dynamics linearised along the reference",
    "simulation": "model (4) under (29), and computed torque",
    "robust": "invariant ellipsoids over the box's vertices, re-proved exactly",
}


#: The LMI's name and method phrase by the method of its certificate (:func:`certificate_method`).
_LMI_LABELS: Mapping[str, str] = {"common": "LMI (common P)", "periodic": "LMI (periodic P(t))"}


_LMI_METHODS: Mapping[str, str] = {
    "common": ANALYSIS_METHODS["lmi"],
    "periodic": "V = eᵀP(t)e, P(t) periodic along the reference, re-proved exactly",
}


_VERIFIED: Mapping[str, str] = {
    "exact": "re-proved in exact rational arithmetic",
    "interval": "re-proved in interval arithmetic",
}


_STATUS_LABELS: Mapping[str, str] = {
    "certified": "certified",
    "not_certified": "not certified",
    "refuted": "REFUTES",
    "corroborates": "corroborates",
    "informational": "informational",
    "failed": "failed",
    "skipped": "not run",
}


_VERDICT_LABELS: Mapping[str, str] = {
    "certified": "CERTIFIED",
    "not_certified": "NOT CERTIFIED",
    "refuted": "REFUTED",
    "internal_error": "INTERNAL ERROR",
}


def _analyses(document: Mapping[str, Any]) -> Mapping[str, Mapping[str, Any]]:
    analyses = document.get("analyses")
    return analyses if isinstance(analyses, Mapping) else {}


def _ran(record: Mapping[str, Any] | None) -> bool:
    return record is not None and record.get("status") not in (None, "skipped")


def spec_of(document: Mapping[str, Any]) -> dict[str, Any]:
    """Return the validated input (exact decimal strings) stored in the document, or {}."""
    text = document.get("spec")
    if isinstance(text, str):
        try:
            data = json.loads(text)
        except json.JSONDecodeError:
            return {}
        return data if isinstance(data, dict) else {}
    return dict(text) if isinstance(text, Mapping) else {}


def wheel_limit(document: Mapping[str, Any]) -> float | None:
    """The declared wheel-torque limit [N m], or None."""
    limits = spec_of(document).get("limits") or {}
    value = limits.get("wheel_torque") if isinstance(limits, Mapping) else None
    return float(value) if value is not None else None


def min_rate(document: Mapping[str, Any]) -> float:
    """The required decay rate [1/s] (0 when none is declared)."""
    req = spec_of(document).get("requirements") or {}
    value = req.get("min_decay_rate") if isinstance(req, Mapping) else None
    return float(value) if value is not None else 0.0


def speed_meaning(document: Mapping[str, Any], k: float | None) -> str:
    """Say what running the declared trajectory k times faster means physically.

    The speed factor multiplies x2* (docs/verdicts.md#speed-margin): the planar speed ρ* [m/s],
    the yaw rate sup|φ̇*| [rad/s] and, for a circle or a lemniscate, the angular rate w [rad/s].
    """
    if k is None:
        return NOT_RUN
    ref = document.get("reference") or {}
    parts = []
    rho = ref.get("max_planar_speed")
    if rho is not None:
        parts.append(f"planar speed ρ* ≤ {fmt(k * rho)} m/s")
    yaw = ref.get("max_yaw_rate")
    if yaw:
        parts.append(f"yaw rate ≤ {fmt(k * yaw)} rad/s")
    traj = spec_of(document).get("trajectory") or {}
    w = traj.get("angular_rate") if isinstance(traj, Mapping) else None
    if w is not None and traj.get("type") in ("circle", "lemniscate"):
        parts.append(f"{traj['type']} at w ≤ {fmt(k * abs(float(w)))} rad/s")
    return ", ".join(parts) if parts else "no speed to scale"


def certificate_method(record: Mapping[str, Any]) -> str | None:
    """Which LMI method an ``lmi`` record's certificate is by: ``"common"``, ``"periodic"``, None.

    The record's ``certificate_method`` (the method the verdict rests on) when it has one; else
    its ``method`` (the method of the best local rate, which results without the key certify
    by); else what its reason begins with ("periodic P(t)" or "common P").
    """
    for key in ("certificate_method", "method"):
        value = record.get(key)
        if value in _LMI_LABELS:
            return str(value)
    reason = str(record.get("reason") or "")
    if reason.startswith("periodic P(t)"):
        return "periodic"
    if reason.startswith("common P"):
        return "common"
    return None


def analysis_label(key: str, record: Mapping[str, Any] | None = None) -> str:
    """The display name of analysis ``key``; the LMI's names the method of ``record``."""
    if key == "lmi" and record is not None:
        method = certificate_method(record)
        if method is not None:
            return _LMI_LABELS[method]
    return ANALYSIS_LABELS.get(key, key.replace("_", " "))


def analysis_method(key: str, record: Mapping[str, Any] | None = None) -> str:
    """What analysis ``key`` is, one phrase; the LMI's says which method ``record`` used."""
    if key == "lmi" and record is not None:
        method = certificate_method(record)
        if method is not None:
            return _LMI_METHODS[method]
    return ANALYSIS_METHODS.get(key, "")


def _label(key: str, record: Mapping[str, Any] | None = None) -> str:
    """Return an analysis's name for use inside a sentence (lower-case first, except LMI)."""
    label = analysis_label(key, record)
    return label if label[1:2].isupper() else label[:1].lower() + label[1:]


def _factor(record: Mapping[str, Any], key: str = "speed_margin") -> str:
    k = record.get(key)
    if k is None:
        return "n/a"
    capped = record.get("speed_margin_capped") and key == "speed_margin"
    return f"≥ ×{fmt(k)} (search cap)" if capped else f"×{fmt(k)}"
