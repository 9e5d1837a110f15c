"""What a stability report says, computed from a saved result document alone (no analysis runs).

The document is the JSON object of ``omnicert check --format json`` (docs/verdicts.md#json),
optionally with the ``figure_data`` of :mod:`omnicert.pipeline.figure_data`.  Everything here
is plain text: user strings (the case name, the file path, reasons) stay data, and each output
format escapes them its own way (Jinja2 autoescape for HTML; Typst reads them as JSON strings
and never parses them as markup).  Numbers are rounded for display (4 significant digits,
6 for the model constants) so that re-rendering gives the same text.
"""

from __future__ import annotations

import datetime as _dt
import enum
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

__all__ = [
    "ANALYSIS_LABELS",
    "ANALYSIS_METHODS",
    "ORIGIN_KEY",
    "EvidenceRow",
    "Formula",
    "Remedy",
    "ReportContent",
    "ReportOrigin",
    "Table",
    "analysis_label",
    "analysis_method",
    "build_content",
    "certificate_method",
    "fmt",
    "min_rate",
    "rate_phrase",
    "region_phrase",
    "report_date",
    "speed_margin_phrase",
    "speed_meaning",
    "torque_bound_phrase",
    "wheel_limit",
]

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

NOT_RUN = "not run"


class ReportOrigin(enum.StrEnum):
    """How a report was made, stored in the rendered document under :data:`ORIGIN_KEY`.

    ``CHECK``: by ``omnicert check --report`` or ``CheckResult.report``, right after the
    analyses ran; ``SAVED_RESULT``: by ``omnicert report``, from a result saved earlier, without
    solving again.  A document without the key says neither (rendering itself never solves).
    """

    CHECK = "check"
    SAVED_RESULT = "saved_result"


#: The document key that says how the report was made (a :class:`ReportOrigin` value).
ORIGIN_KEY = "rendered_from"

_ORIGIN_NOTES: Mapping[str, str] = {
    ReportOrigin.CHECK: "Made by omnicert check: the analyses ran, and this report was "
    "rendered from the result they had just computed.",
    ReportOrigin.SAVED_RESULT: "Re-rendered by omnicert report from a saved result, without "
    "solving again.",
}
_ORIGIN_UNKNOWN = "Rendered by omnicert from a result document (rendering runs no analysis)."


# ---- number formatting ---------------------------------------------------------------------


def fmt(x: Any, sig: int = 4, unit: str = "") -> str:
    """Format a number for display: ``sig`` significant digits, Unicode minus, null "not run".

    Integers print without a decimal point; very small or large magnitudes use ``e`` notation.
    """
    if x is None:
        return NOT_RUN
    if isinstance(x, bool):
        return "yes" if x else "no"
    if not isinstance(x, int | float):
        return str(x)
    v = float(x)
    if not math.isfinite(v):
        return "∞" if v > 0 else ("−∞" if v < 0 else "NaN")
    if v == 0:
        text = "0"
    elif 1e-3 <= abs(v) < 1e6:
        text = f"{v:.{sig}g}"
        if "e" in text:  # .g switched to exponent (e.g. 1e+05 at sig=1): write it out
            text = f"{v:.0f}"
    else:
        mantissa, exponent = f"{v:.{sig - 1}e}".split("e")
        text = f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    text = text.replace("-", "−")
    return f"{text} {unit}" if unit else text


def _interval(iv: Any, sig: int = 4) -> str:
    if iv is None:
        return "empty"
    lo, hi = iv
    return f"({fmt(lo, sig)}, {fmt(hi, sig)})"


def _vector(v: Sequence[Any] | None, sig: int = 4) -> str:
    if v is None:
        return NOT_RUN
    return "(" + ", ".join(fmt(x, sig) for x in v) + ")"


def report_date(generated: _dt.datetime) -> str:
    """Format the report's date for its header (UTC, to the minute)."""
    return generated.astimezone(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")


# ---- records -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Table:
    """A table of plain-text cells: a header row and body rows."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True, slots=True)
class EvidenceRow:
    """One analysis in the evidence table."""

    key: str
    analysis: str
    method: str
    sound: str
    status: str
    result: str
    margin: str
    reason: str
    #: The record's ``weak: …`` qualifiers (docs/verdicts.md#qualifiers), shown in the row.
    qualifiers: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Formula:
    """A formula the analyses use, in Unicode text, with where it comes from."""

    title: str
    text: str
    source: str


@dataclass(frozen=True, slots=True)
class Remedy:
    """A binding condition and what would change it."""

    condition: str
    change: str
    refutes: bool = False


@dataclass(frozen=True, slots=True)
class ReportContent:
    """Every text of a report, in the order the report shows it."""

    title: str
    name: str
    input_path: str
    sha256: str
    date: str
    versions: str
    schema_version: str
    verdict: str
    verdict_label: str
    exit_code: str
    claim: str
    margin: str
    reasons: tuple[str, ...]
    #: The result's ``weak: …`` qualifiers, each named by its analysis (shown in the verdict box).
    qualifiers: tuple[str, ...]
    evidence: tuple[EvidenceRow, ...]
    comparison: Table
    audit_note: str
    parameters: Table
    derived: Table
    gains: Table
    reference: Table
    case: Table
    formulas: tuple[Formula, ...]
    remedy_title: str
    remedy_intro: str
    remedies: tuple[Remedy, ...]
    warnings: tuple[str, ...]
    origin: str
    robust: Table | None = None

    def to_data(self) -> dict[str, Any]:
        """Plain JSON-ready data (for the Typst template)."""
        return asdict(self)


# ---- helpers on the document ---------------------------------------------------------------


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


# ---- what each certified number holds at ---------------------------------------------------
#
# A certified number is a claim about one region at one speed: the speed margin about the
# covered speed factors (at the rate, on the region and with the torque bound of
# ``speed_margin_at``), the decay rate, the region and the torque bound about the declared
# speed.  Every place that prints one prints it with what it holds at, by these helpers.

#: Said of a speed margin whose record does not say what it holds at (a result saved before
#: ``speed_margin_at``): the report cannot show which rate, region or torque bound.
_MARGIN_UNRECORDED = "its rate, region and torque bound are not recorded in this result"


def _number(x: Any) -> float | None:
    if isinstance(x, bool) or not isinstance(x, int | float):
        return None
    return float(x)


def _margin_conditions(at: Mapping[str, Any]) -> str:
    """The conditions of a ``speed_margin_at`` object: " at α ≥ … 1/s …, torque …"."""
    text = ""
    rate, required = _number(at.get("rate")), _number(at.get("rate_required"))
    if rate is not None:
        text += f" at α ≥ {fmt(rate)} 1/s"
        if required is not None and required <= 0:
            text += " (the requirement: α > 0)"
        elif required is not None and fmt(required) != fmt(rate):
            text += f" (the requirement: α ≥ {fmt(required)} 1/s)"
    elif required is not None:
        text += " at α > 0" if required <= 0 else f" at α ≥ {fmt(required)} 1/s"
    region = at.get("region")
    if region == "local":
        text += ", local"
    elif region == "region":
        held = []
        if at.get("initial_error_inside"):
            held.append("the initial error")
        min_region = _number(at.get("min_region"))
        if min_region is not None:
            held.append(f"every ‖e1‖ ≤ {fmt(min_region)} m (e2 = 0)")
        if held:
            text += " on a region holding " + " and ".join(held)
        else:
            text += " on a region of positive size"
    bound, limit = _number(at.get("torque_bound")), _number(at.get("torque_limit"))
    if limit is None:
        text += (
            ", no torque limit declared"
            if bound is None
            else f", torque ≤ {fmt(bound)} N m (no limit declared)"
        )
    elif bound is None:
        text += f", torque not bounded (limit {fmt(limit)} N m)"
    else:
        text += f", torque ≤ {fmt(bound)} N m (limit {fmt(limit)} N m)"
    return text


def speed_margin_phrase(record: Mapping[str, Any]) -> str:
    """A sound record's speed margin with what it holds at, for every place that prints it.

    From ``speed_margin`` and ``speed_margin_at`` (docs/verdicts.md#speed-margin), e.g.
    "×16.77 at α ≥ 1e−6 1/s (the requirement: α > 0), local, no torque limit declared" or
    "×2.56 at α ≥ 0.1 1/s on a region holding the initial error, torque ≤ 19.87 N m (limit
    20 N m)".  "×K" covers every speed factor from the declared one (1) to K; a claim that fails
    at the declared speed covers [0, K], and says so.  A null margin gives its
    ``speed_margin_reason``, or "n/a"; a record without ``speed_margin_at`` (an older result)
    gives the margin and says that what it holds at is not recorded.
    """
    k = _number(record.get("speed_margin"))
    if k is None:
        why = record.get("speed_margin_reason")
        return f"none: {why}" if why else "n/a"
    head = _factor(record)
    if k <= 0:
        return f"{head}: holds at no speed factor tried"
    at = record.get("speed_margin_at")
    if not isinstance(at, Mapping):  # an older result, or a margin without the object
        if record.get("speed_margin_capped"):
            return f"≥ ×{fmt(k)} (search cap; {_MARGIN_UNRECORDED})"
        return f"{head} ({_MARGIN_UNRECORDED})"
    factors = at.get("factors")
    if isinstance(factors, Sequence) and len(factors) == 2 and _number(factors[0]) == 0:
        head += f" (fails at the declared speed; holds at every factor from 0 to {fmt(k)})"
    return head + _margin_conditions(at)


def _omega(key: str, record: Mapping[str, Any]) -> str:
    """The name of an analysis's region: Ω(t) for a periodic P(t), else Ω."""
    return "Ω(t)" if key == "lmi" and certificate_method(record) == "periodic" else "Ω"


def rate_phrase(key: str, record: Mapping[str, Any], local: bool = False) -> str:
    """A certified rate with where and at which speed it holds.

    ``decay_rate`` holds on the analysis's region Ω (which holds the declared initial error,
    when one is declared); ``local_decay_rate`` (``local=True``) for errors small enough, as Ω
    shrinks to the reference.  Both are at the declared speed (k = 1).
    """
    omega = _omega(key, record)
    if local:
        return (
            f"local α = {fmt(record.get('local_decay_rate'))} 1/s (errors near the reference, "
            f"{omega} shrunk to it), at the declared speed"
        )
    inside = record.get("initial_error_inside")
    where = (
        f"on {omega}, which holds the initial error"
        if inside
        else f"on {omega} (no initial state declared)"
        if inside is None
        else f"on {omega}, which does not hold the initial error"
    )
    return f"α = {fmt(record.get('decay_rate'))} 1/s {where}, at the declared speed"


def region_phrase(key: str, record: Mapping[str, Any]) -> str:
    """A certified region (``region_level``, ``e23_bound``, ``region_e1_radius``) and its speed."""
    level = fmt(record.get("region_level"))
    if key == "lmi":
        periodic = certificate_method(record) == "periodic"
        text = f"Ω(t) = {{eᵀP(t)e ≤ {level}}}" if periodic else f"Ω = {{eᵀPe ≤ {level}}}"
        omega = _omega(key, record)
        extras = []
        if record.get("e23_bound") is not None:
            extras.append(f"|e23| ≤ {fmt(record['e23_bound'])} rad/s on {omega}")
        if record.get("region_e1_radius") is not None:
            extras.append(
                f"every e1 with ‖e1‖ ≤ {fmt(record['region_e1_radius'])} m and e2 = 0 lies "
                f"in {omega}"
            )
        text += " at the declared speed"
        return text + (f" ({'; '.join(extras)})" if extras else "")
    if key == "closed_form_corrected":
        text = f"Ω = {{V2 ≤ {level}}} at the declared speed"
        if record.get("region_radius") is not None:
            text += f" (inside ‖e‖ ≤ {fmt(record['region_radius'])})"
        return text
    return "its region, at the declared speed"


def torque_bound_phrase(key: str, record: Mapping[str, Any]) -> str | None:
    """The certified bound on every wheel torque, over the region at the declared speed, or None.

    ``certified_peak_wheel_torque`` bounds |τ_i| for every error in Ω along the declared
    trajectory (k = 1); the speed margin's own bound, at its top factor, is in
    :func:`speed_margin_phrase`.
    """
    bound = record.get("certified_peak_wheel_torque")
    if not bound:
        return None
    return f"every |τ_i| ≤ {fmt(max(bound))} N m over {_omega(key, record)}, at the declared speed"


# ---- evidence ------------------------------------------------------------------------------


def _margin_text(key: str, r: Mapping[str, Any], document: Mapping[str, Any]) -> str:
    if not _ran(r):
        return NOT_RUN
    if r.get("status") == "failed":
        return "failed"
    if key == "closed_form_paper":
        return f"speed {_factor(r)} (not a bound: unsound)"
    if key == "closed_form_corrected":
        text = _speed_cell(r)
        if r.get("decay_rate") is not None:
            text += f"; {rate_phrase(key, r)}"
        if r.get("pointwise_margin") is not None:
            text += f"; inf λmin = {fmt(r['pointwise_margin'])}"
        return text
    if key == "lmi":
        text = _speed_cell(r)
        if r.get("decay_rate") is not None:
            text += f"; {rate_phrase(key, r)}"
        if r.get("local_decay_rate") is not None:
            text += f"; {rate_phrase(key, r, local=True)}"
        torque = torque_bound_phrase(key, r)
        if torque is not None:
            text += f"; {torque}"
        return text
    if key == "linearised":
        rate = r.get("decay_rate")
        text = f"true rate {fmt(rate)} 1/s" if rate is not None else "no rate"
        pc = (document.get("figure_data") or {}).get("python_control")
        if pc:
            word = "agree" if pc.get("agrees") else "DISAGREE"
            text += (
                f"; frozen-time poles at {pc.get('samples')} times: python-control's damp and "
                f"the check's {word} (deviation {fmt(pc.get('max_relative_deviation'), 2)})"
            )
        return text
    if key == "simulation":
        peak = r.get("peak_wheel_torque")
        if not peak:
            return "no peak"
        text = f"peak |τ| {fmt(max(peak))} N m (wheel {r.get('peak_wheel', '?')})"
        limit = wheel_limit(document)
        if limit is not None:
            text += f"; limit {fmt(limit)} N m"
        return text
    if r.get("sound"):
        return _speed_cell(r)
    k = r.get("speed_margin")
    return f"speed {_factor(r)}" if k is not None else "n/a"


def _speed_cell(r: Mapping[str, Any]) -> str:
    """The evidence table's speed margin of a sound record, with what it holds at."""
    phrase = speed_margin_phrase(r)
    return f"speed {phrase}" if r.get("speed_margin") is not None else f"speed margin {phrase}"


def _record_qualifiers(r: Mapping[str, Any]) -> tuple[str, ...]:
    quals = r.get("qualifiers")
    if not isinstance(quals, Sequence) or isinstance(quals, str):
        return ()
    return tuple(str(q) for q in quals)


def _qualifiers(document: Mapping[str, Any]) -> tuple[str, ...]:
    """The result's qualifiers, each named by its analysis's display name.

    The top-level ``qualifiers`` ("lmi: weak: …"), else (a document without the key) those of
    every analysis record; the analysis key before the colon becomes its name (LMI (periodic
    P(t)): weak: …), anything else is shown as written.
    """
    analyses = _analyses(document)
    top = document.get("qualifiers")
    if isinstance(top, Sequence) and not isinstance(top, str):
        pairs = []
        for q in top:
            key, sep, rest = str(q).partition(": ")
            pairs.append((key, rest) if sep and key in analyses else ("", str(q)))
    else:
        pairs = [(k, q) for k, r in analyses.items() for q in _record_qualifiers(r)]
    return tuple(f"{analysis_label(k, analyses.get(k) or {})}: {q}" if k else q for k, q in pairs)


def _evidence(document: Mapping[str, Any]) -> tuple[EvidenceRow, ...]:
    analyses = _analyses(document)
    keys = [k for k in ANALYSIS_LABELS if k in analyses] + [
        k for k in analyses if k not in ANALYSIS_LABELS
    ]
    rows = []
    for key in keys:
        r = analyses.get(key) or {}
        status = str(r.get("status") or "skipped")
        reason = str(r.get("reason") or "")
        if status == "skipped":
            reason = f"{NOT_RUN}: {reason}" if reason else NOT_RUN
        rows.append(
            EvidenceRow(
                key=key,
                analysis=analysis_label(key, r),
                method=analysis_method(key, r),
                sound="yes" if r.get("sound") else "no",
                status=status,
                result=_STATUS_LABELS.get(status, status),
                margin=_margin_text(key, r, document),
                reason=reason,
                qualifiers=_record_qualifiers(r),
            )
        )
    return tuple(rows)


def _comparison(document: Mapping[str, Any]) -> Table:
    """Set the paper's own test beside the corrected one, quantity by quantity."""
    analyses = _analyses(document)
    p = analyses.get("closed_form_paper") or {}
    c = analyses.get("closed_form_corrected") or {}
    ref = document.get("reference") or {}
    n_star, rho = ref.get("max_speed_norm"), ref.get("max_planar_speed")
    header = ("", "Paper, as printed", "Corrected (docs/paper-errata.md)")
    if not _ran(p) and not _ran(c):
        return Table(header, (("closed-form analyses", NOT_RUN, NOT_RUN),))

    def holds(flag: Any) -> str:
        return NOT_RUN if flag is None else ("holds" if flag else "fails")

    paper_ran, corr_ran = _ran(p), _ran(c)
    rows: list[tuple[str, ...]] = []
    rows.append(
        (
            "Speed condition (23)",
            f"‖x2*‖ < (λm(K2) + λm(R))/a = {fmt(p.get('eq23_bound'))} m/s; n* = {fmt(n_star)}: "
            f"{holds(p.get('eq23_holds'))}"
            if paper_ran
            else NOT_RUN,
            f"ρ* < 2(λm(K2) + λm(R))/a = {fmt(c.get('eq23_bound'))} m/s; ρ* = {fmt(rho)}: "
            f"{holds(c.get('eq23_holds'))}"
            if corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "Stability test",
            f"γ3 > 0 (Prop. 8): γ3 = {fmt(p.get('gamma3'))}: {holds(p.get('gamma3_holds'))}"
            if paper_ran
            else NOT_RUN,
            "inf_t λmin(R + K2 + (a/2)F(x2*(t))) = "
            f"{fmt(c.get('pointwise_margin'))} > 0: {holds(c.get('pointwise_holds'))}"
            if corr_ran
            else NOT_RUN,
        )
    )
    v26 = p.get("v26_corrected") or {}
    rows.append(
        (
            "Admissible ε",
            f"printed (28): {_interval(p.get('epsilon_interval'))}; V(26) derived correctly: "
            f"{_interval(v26.get('epsilon_interval'))} (γ3c = {fmt(v26.get('gamma3'))})"
            if paper_ran
            else NOT_RUN,
            f"V2: {_interval(c.get('epsilon_interval'))}"
            + (f"; chosen ε = {fmt(c['epsilon'])}" if c.get("epsilon") is not None else "")
            if corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "Largest speed factor",
            f"(23): {_factor(p, 'eq23_speed_margin')}; γ3 > 0: {_factor(p, 'gamma3_speed_margin')}"
            if paper_ran
            else NOT_RUN,
            f"(23): {_factor(c, 'eq23_speed_margin')}; pointwise: "
            f"{_factor(c, 'pointwise_speed_margin')}"
            if corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "What it may conclude",
            "nothing: not a valid certificate (docs/paper-errata.md#proposition-8)",
            f"a local certificate ({_VERIFIED.get(str(c.get('verified')), 'not re-verified')}): "
            f"{_STATUS_LABELS.get(str(c.get('status')), NOT_RUN)}"
            if corr_ran
            else NOT_RUN,
        )
    )
    return Table(header, tuple(rows))


def _audit_note(document: Mapping[str, Any]) -> str:
    p = _analyses(document).get("closed_form_paper") or {}
    v26 = p.get("v26_corrected") or {}
    gamma3c = v26.get("gamma3")
    text = (
        "The paper's Proposition 8 test, γ3 > 0 with ε small, is not a valid certificate "
        "(docs/paper-errata.md#proposition-8). The printed bound after (27) is wrong (ε multiplies "
        "the K1 cross term, the ‖e1‖² coefficient should be ε(1 + λm(K1)), γ2 lacks a factor ½), "
        "and it fails on an explicit counterexample: at ε = 0.05, x2* = 0, e1 = (1, 0, 0), "
        "e2 = (−0.28, 0, 0) the true V̇ of (26) is +19.53 while the printed bound claims "
        "V̇ ≤ −147.2 with γ3 = 16000 > 0. Derived correctly, det P of V(26) tends to "
        "−λM(K1)²/4 as ε → 0"
    )
    if gamma3c is not None:
        text += f" ({fmt(gamma3c)} here)"
    text += (
        ", so the test can never pass for K1 ≠ 0. This report shows the paper's numbers for "
        "comparison only; they never count toward the verdict."
    )
    return text


# ---- verdict box ---------------------------------------------------------------------------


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


# ---- model and gains -----------------------------------------------------------------------

_ROBOT_ROWS = (
    ("mass", "M_p", "platform mass", "kg"),
    ("yaw_inertia", "I_p", "platform yaw inertia (not given in the paper)", "kg m²"),
    ("wheel_inertia", "Iφ", "wheel inertia (the paper's I_r)", "kg m²"),
    ("wheel_radius", "r", "wheel radius", "m"),
    ("wheel_distance", "L", "centre to wheel", "m"),
    ("wheel_angle_deg", "δ", "wheel angle (D is constant only at 30°)", "deg"),
)


def _decimal(text: Any) -> str:
    return NOT_RUN if text is None else str(text).replace("-", "−")


def _parameters(spec: Mapping[str, Any]) -> Table:
    robot = spec.get("robot") or {}
    rows = tuple(
        (symbol, what, _decimal(robot.get(key)), unit) for key, symbol, what, unit in _ROBOT_ROWS
    )
    return Table(("symbol", "parameter", "value (as written)", "unit"), rows)


def _derived(document: Mapping[str, Any]) -> Table:
    model = document.get("model") or {}
    rows = (
        (
            "a",
            fmt(model.get("a"), 6),
            "kg",
            "3Iφ/(2r²)",
            "eq. (4); docs/paper-errata.md#model",
        ),
        ("d1", fmt(model.get("d1"), 6), "kg", "M_p + a", "paper, after eq. (4)"),
        (
            "d3",
            fmt(model.get("d3"), 6),
            "kg m²",
            "I_p + 3IφL²/r² = I_p + 2aL²",
            "eq. (4); docs/paper-errata.md#model",
        ),
    )
    return Table(("symbol", "value", "unit", "formula", "source"), rows)


def _matrix(m: Any) -> str:
    if not isinstance(m, list) or len(m) != 3:
        return NOT_RUN
    rows = [[_decimal(x) for x in row] for row in m]
    off = any(rows[i][j] not in ("0", "0.0") for i in range(3) for j in range(3) if i != j)
    if not off:
        return "diag(" + ", ".join(rows[i][i] for i in range(3)) + ")"
    return "[" + "; ".join(", ".join(row) for row in rows) + "]"


def _gains(spec: Mapping[str, Any]) -> Table:
    g = spec.get("gains") or {}
    rows = (
        ("K1", _matrix(g.get("K1")), "N/m (x, y), N m/rad (φ)", "position gain; I + K1 ≻ 0"),
        ("K2", _matrix(g.get("K2")), "N s/m (x, y), N m s/rad (φ)", "velocity gain; R + K2 ≻ 0"),
        ("R", _matrix(g.get("R")), "N s/m (x, y), N m s/rad (φ)", "damping of (19)"),
    )
    return Table(("gain", "value", "unit", "role"), rows)


def _reference(document: Mapping[str, Any]) -> Table:
    ref = document.get("reference") or {}
    rows = [
        ("trajectory", str(ref.get("description") or NOT_RUN), ""),
        ("n* = sup‖x2*‖", fmt(ref.get("max_speed_norm")), "SI (m/s and rad/s mixed)"),
        ("ρ* = sup planar speed", fmt(ref.get("max_planar_speed")), "m/s"),
        ("sup|φ̇*|", fmt(ref.get("max_yaw_rate")), "rad/s"),
    ]
    if ref.get("period") is not None:
        rows.append(("period", fmt(ref.get("period")), "s"))
    return Table(("quantity", "value", "unit"), tuple(rows))


def _case(document: Mapping[str, Any]) -> Table:
    spec = spec_of(document)
    init = spec.get("initial_state")
    rows: list[tuple[str, str, str]] = []
    if isinstance(init, Mapping):
        pose = init.get("pose") or []
        vel = init.get("velocity") or []
        rows.append(("initial pose q(0)", "(" + ", ".join(map(_decimal, pose)) + ")", "m, m, rad"))
        rows.append(
            ("initial velocity q̇(0)", "(" + ", ".join(map(_decimal, vel)) + ")", "m/s, m/s, rad/s")
        )
        e0 = _initial_error(document)
        if e0 is not None:
            rows.append(("initial error e(0) = (e1, e2)", _vector(e0), "SI"))
    else:
        rows.append(("initial state", "not declared (region claims are local)", ""))
    limit = wheel_limit(document)
    rows.append(
        (
            "wheel torque limit",
            fmt(limit) if limit is not None else "none declared",
            "N m" if limit is not None else "",
        )
    )
    rows.append(("required decay rate", fmt(min_rate(document)), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _robust(document: Mapping[str, Any]) -> Table | None:
    """The robust analysis' numbers (docs/methods/robust.md), or None when it did not run."""
    r = _analyses(document).get("robust") or {}
    if not _ran(r) or not r.get("box"):
        return None
    rows: list[tuple[str, str, str]] = []
    for item in r["box"]:
        rows.append(
            (
                f"plant: {item.get('parameter')}",
                f"[{fmt(item.get('lo'), 6)}, {fmt(item.get('hi'), 6)}]",
                "SI",
            )
        )
    rows.append(("effective-parameter vertices", str(r.get("vertices")), ""))
    dxy, dz = [*(r.get("disturbance_bound") or []), None, None][:2]
    rows.append(
        ("disturbance bound ‖D′⁻¹w‖ (xy, heading)", f"{fmt(dxy)}, {fmt(dz)}", "m/s², rad/s²")
    )
    rs = r.get("robust_stability") or {}
    rows.append(
        (
            "robust rate (every robot of the box)",
            fmt(rs.get("decay_rate")) if rs.get("certified") else "not certified",
            "1/s" if rs.get("certified") else "",
        )
    )
    ub = r.get("ultimate_bound") or {}
    if ub.get("certified"):
        rows.append(("certified steady-state ‖(e11, e12)‖", fmt(ub.get("position_error_mm")), "mm"))
        rows.append(("certified steady-state |e13|", fmt(ub.get("heading_error_deg")), "deg"))
        inside = ub.get("initial_error_inside")
        rows.append(
            (
                "initial error inside the region",
                "proved" if inside else "no initial state declared" if inside is None else "no",
                "",
            )
        )
        torque = ub.get("certified_peak_wheel_torque")
        rows.append(
            (
                "certified wheel torque over the region, at the declared speed",
                fmt(max(torque)) if torque else "not asked (no limit declared)",
                "N m" if torque else "",
            )
        )
    else:
        rows.append(("certified ultimate bound", "not certified", ""))
    cc = r.get("cross_check") or {}
    if cc:
        rows.append(
            (
                f"worst simulated steady-state ‖(e11, e12)‖ ({cc.get('robots')} robots)",
                fmt(cc.get("worst_simulated_position_error_mm")),
                "mm",
            )
        )
        rows.append(
            (
                "ratio certified / simulated (conservatism)",
                fmt(cc.get("conservatism_ratio"), 3),
                "",
            )
        )
        rows.append(("smallest Floquet rate of the robots", fmt(cc.get("min_floquet_rate")), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _initial_error(document: Mapping[str, Any]) -> list[float] | None:
    fd = document.get("figure_data") or {}
    region = fd.get("region") or {}
    if region.get("initial_error") is not None:
        return list(region["initial_error"])
    sim = fd.get("simulation") or {}
    if sim.get("e1") and sim.get("e2"):
        return list(sim["e1"][0]) + list(sim["e2"][0])
    return None


_FORMULAS = (
    Formula(
        "Model",
        "D q̈ + C(q̇) q̇ = B(φ) τ,  D = diag(d1, d1, d3),  C(q̇) = a [[0, φ̇, 0], [−φ̇, 0, 0], "
        "[0, 0, 0]]",
        "paper eq. (4); docs/paper-errata.md#model (C takes φ̇, not φ; D constant only at δ = 30°)",
    ),
    Formula(
        "Controller",
        "τ = B⁻¹(φ) [D q̈* + C(q̇*) q̇* − (I + K1) e1 − (R + K2) e2],  e1 = q − q*, e2 = q̇ − q̇*",
        "paper eq. (29), simplified as in docs/paper-errata.md#controller-29",
    ),
    Formula(
        "Error dynamics",
        "ė1 = e2,  D ė2 = −(I + K1) e1 − (R + K2 − a G(x2*)) e2 − C(e2) e2",
        "paper eq. (25) with the corrected J22*, R22* "
        "(docs/paper-errata.md#section-3-1: factor a/2, sign)",
    ),
    Formula(
        "Printed speed condition",
        "λm(K2) + λm(R) − a ‖x2*‖ > 0",
        "paper eq. (23); sufficient but twice too conservative (docs/paper-errata.md#corrected-23)",
    ),
    Formula(
        "Corrected speed condition",
        "β = λm(K2) + λm(R) − (a/2) ρ* > 0",
        "docs/paper-errata.md#corrected-23 (‖F(x2*)‖ = ρ*)",
    ),
    Formula(
        "Printed Proposition 8 test",
        "det P = −γ1 ε² + γ2 ε + γ3 > 0, claimed to reduce to γ3 > 0 as ε → 0",
        "paper eq. (28); not a valid certificate (docs/paper-errata.md#proposition-8); "
        "γ2 printed without its ½",
    ),
    Formula(
        "Corrected Lyapunov function",
        "V2 = ½ e2ᵀDe2 + ½ e1ᵀ(I + K1)e1 + ε e1ᵀDe2 + ½ ε e1ᵀK2e1;  det P = −γ1′ε² + γ2′ε, "
        "γ1′ = (1 + λm(K1))(λM(D) + (a/2)ē) + ¼(λM(R) + a n*)²,  γ2′ = (1 + λm(K1)) β",
        "docs/paper-errata.md#v2-conditions (conditions C0–C2)",
    ),
    Formula(
        "Pointwise test",
        "inf over t of λmin(R + K2 + (a/2) F(x2*(t))) > 0",
        "docs/paper-errata.md#pointwise-test (not in the paper); replaces β in C1 when sharper",
    ),
    Formula(
        "LMI certificate",
        "V = eᵀPe,  A(s)ᵀP + P A(s) + 2αP ⪯ −mI for every vertex s of S ⊕ [−b, b]ê3, "
        "Ω = {eᵀPe ≤ c} ⊂ {|e23| ≤ b}; re-proved in exact rationals",
        "docs/methods/common-lmi.md#nonlinear-term",
    ),
)


# ---- what would make it pass ---------------------------------------------------------------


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


# ---- everything ----------------------------------------------------------------------------


def build_content(document: Mapping[str, Any], date: str, renderer: str = "") -> ReportContent:
    """Build the report's texts for ``document`` (a result of ``omnicert check``).

    Parameters
    ----------
    document
        The result object, optionally with ``figure_data``.
    date
        The date shown in the header (see :func:`report_date`).
    renderer
        Versions of the rendering libraries, appended to the reproducibility stamp.
    """
    spec = spec_of(document)
    name = str(document.get("name") or spec.get("name") or "unnamed")
    versions = document.get("versions") or {}
    stamp = ", ".join(f"{k} {v}" for k, v in versions.items()) or NOT_RUN
    if renderer:
        stamp += f"; rendered with {renderer}"
    verdict = str(document.get("verdict") or "internal_error")
    claim, margin = _claim(document)
    remedy_title, remedy_intro, remedies = _remedies(document)
    inp = document.get("input") or {}
    return ReportContent(
        title=f"Stability report: {name}",
        name=name,
        input_path=str(inp.get("path") or NOT_RUN),
        sha256=str(inp.get("sha256") or NOT_RUN),
        date=date,
        versions=stamp,
        schema_version=str(document.get("schema_version")),
        verdict=verdict,
        verdict_label=_VERDICT_LABELS.get(verdict, verdict.upper()),
        exit_code=str(document.get("exit_code")),
        claim=claim,
        margin=margin,
        reasons=tuple(str(x) for x in document.get("reasons") or ()),
        qualifiers=_qualifiers(document),
        evidence=_evidence(document),
        comparison=_comparison(document),
        audit_note=_audit_note(document),
        parameters=_parameters(spec),
        derived=_derived(document),
        gains=_gains(spec),
        reference=_reference(document),
        case=_case(document),
        formulas=_FORMULAS,
        remedy_title=remedy_title,
        remedy_intro=remedy_intro,
        remedies=remedies,
        warnings=tuple(str(w) for w in document.get("warnings") or ()),
        origin=_ORIGIN_NOTES.get(str(document.get(ORIGIN_KEY)), _ORIGIN_UNKNOWN),
        robust=_robust(document),
    )
