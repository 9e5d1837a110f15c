"""Reading a saved result: its records, declared limits and the analyses' display names."""

from __future__ import annotations

from collections.abc import Mapping

from omnicert.analyses.records import (
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LmiRecord,
    Status,
)
from omnicert.pipeline.output import DeclaredInput, Document, as_output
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


def _ran(a: AnalysisResult | None) -> bool:
    return a is not None and a.status is not Status.SKIPPED


def _lmi(a: AnalysisResult | None) -> LmiRecord | None:
    """The LMI record of ``a``, when it is one."""
    return a.record if a is not None and isinstance(a.record, LmiRecord) else None


def _margined(a: AnalysisResult | None) -> ClosedFormCorrectedRecord | LmiRecord | None:
    """The record of ``a`` when it is a sound record with a speed margin (V2, LMI)."""
    if a is None or not isinstance(a.record, ClosedFormCorrectedRecord | LmiRecord):
        return None
    return a.record


def spec_of(document: Document) -> DeclaredInput:
    """What the report shows of the validated input stored in the document."""
    return as_output(document).spec


def wheel_limit(document: Document) -> float | None:
    """The declared wheel-torque limit [N m], or None."""
    return as_output(document).spec.wheel_limit


def min_rate(document: Document) -> float:
    """The required decay rate [1/s] (0 when none is declared)."""
    return as_output(document).spec.min_rate


def speed_meaning(document: Document, k: float | None) -> str:
    """Say what running the declared trajectory k times faster means physically.

    The speed factor multiplies x2* (docs/verdicts.md#speed-margin): the planar speed ρ* [m/s],
    the yaw rate sup|φ̇*| [rad/s] and, for a circle or a lemniscate, the angular rate w [rad/s].
    """
    if k is None:
        return NOT_RUN
    output = as_output(document)
    ref = output.reference
    parts = []
    rho = ref.max_planar_speed
    if rho is not None:
        parts.append(f"planar speed ρ* ≤ {fmt(k * rho)} m/s")
    yaw = ref.max_yaw_rate
    if yaw:
        parts.append(f"yaw rate ≤ {fmt(k * yaw)} rad/s")
    traj = output.spec.trajectory
    w = traj.angular_rate if traj is not None else None
    if traj is not None and w is not None and traj.type in ("circle", "lemniscate"):
        parts.append(f"{traj.type} at w ≤ {fmt(k * abs(float(w)))} rad/s")
    return ", ".join(parts) if parts else "no speed to scale"


def certificate_method(a: AnalysisResult) -> str | None:
    """Which LMI method an ``lmi`` result's certificate is by: ``"common"``, ``"periodic"``, None.

    The record's ``certificate_method`` (the method the verdict rests on) when it has one; else
    its ``method`` (the method of the best local rate, which results without the key certify
    by); else what its reason begins with ("periodic P(t)" or "common P").
    """
    rec = _lmi(a)
    for value in (rec.certificate_method, rec.method) if rec is not None else ():
        if value in _LMI_LABELS:
            return str(value)
    if a.reason.startswith("periodic P(t)"):
        return "periodic"
    if a.reason.startswith("common P"):
        return "common"
    return None


def analysis_label(key: str, a: AnalysisResult | None = None) -> str:
    """The display name of analysis ``key``; the LMI's names the method of its result ``a``."""
    if key == "lmi" and a is not None:
        method = certificate_method(a)
        if method is not None:
            return _LMI_LABELS[method]
    return ANALYSIS_LABELS.get(key, key.replace("_", " "))


def analysis_method(key: str, a: AnalysisResult | None = None) -> str:
    """What analysis ``key`` is, one phrase; the LMI's says which method its result ``a`` used."""
    if key == "lmi" and a is not None:
        method = certificate_method(a)
        if method is not None:
            return _LMI_METHODS[method]
    return ANALYSIS_METHODS.get(key, "")


def _label(key: str, a: AnalysisResult | None = None) -> str:
    """Return an analysis's name for use inside a sentence (lower-case first, except LMI)."""
    label = analysis_label(key, a)
    return label if label[1:2].isupper() else label[:1].lower() + label[1:]


def _factor(k: float | None, capped: bool | None = False) -> str:
    """A speed factor: "×k", "≥ ×k (search cap)" when ``capped``, or "n/a"."""
    if k is None:
        return "n/a"
    return f"≥ ×{fmt(k)} (search cap)" if capped else f"×{fmt(k)}"
