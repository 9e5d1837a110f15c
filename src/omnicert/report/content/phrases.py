"""What each certified number holds at, one phrase each: speed margin, rate, region, torque.

A certified number is a claim about one region at one speed: the speed margin about the
covered speed factors (at the rate, on the region and with the torque bound of
``speed_margin_at``), the decay rate, the region and the torque bound about the declared
speed.  Every place that prints one prints it with what it holds at, by these functions.
"""

from __future__ import annotations

from omnicert.analyses.records import (
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LmiRecord,
    MarginAt,
    Record,
)
from omnicert.report.content.document import _factor, certificate_method
from omnicert.report.content.text import fmt

#: Said of a speed margin whose record does not say what it holds at (a result saved before
#: ``speed_margin_at``): the report cannot show which rate, region or torque bound.
_MARGIN_UNRECORDED = "its rate, region and torque bound are not recorded in this result"


def _number(x: object) -> float | None:
    if isinstance(x, bool) or not isinstance(x, int | float):
        return None
    return float(x)


def _margin_conditions(at: MarginAt) -> str:
    """The conditions of a ``speed_margin_at`` object: " at α ≥ … 1/s …, torque …"."""
    text = ""
    rate, required = _number(at.rate), _number(at.rate_required)
    if rate is not None:
        text += f" at α ≥ {fmt(rate)} 1/s"
        if required is not None and required <= 0:
            text += " (the requirement: α > 0)"
        elif required is not None and fmt(required) != fmt(rate):
            text += f" (the requirement: α ≥ {fmt(required)} 1/s)"
    elif required is not None:
        text += " at α > 0" if required <= 0 else f" at α ≥ {fmt(required)} 1/s"
    if at.region == "local":
        text += ", local"
    elif at.region == "region":
        held = []
        if at.initial_error_inside:
            held.append("the initial error")
        min_region = _number(at.min_region)
        if min_region is not None:
            held.append(f"every ‖e1‖ ≤ {fmt(min_region)} m (e2 = 0)")
        if held:
            text += " on a region holding " + " and ".join(held)
        else:
            text += " on a region of positive size"
    bound, limit = _number(at.torque_bound), _number(at.torque_limit)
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


def speed_margin_phrase(record: Record) -> str:
    """A sound record's speed margin with what it holds at, for every place that prints it.

    From ``speed_margin`` and ``speed_margin_at`` (docs/verdicts.md#speed-margin), e.g.
    "×16.77 at α ≥ 1e−6 1/s (the requirement: α > 0), local, no torque limit declared" or
    "×2.56 at α ≥ 0.1 1/s on a region holding the initial error, torque ≤ 19.87 N m (limit
    20 N m)".  "×K" covers every speed factor from the declared one (1) to K; a claim that fails
    at the declared speed covers [0, K], and says so.  A null margin gives its
    ``speed_margin_reason``, or "n/a"; a record without ``speed_margin_at`` (an older result)
    gives the margin and says that what it holds at is not recorded.  A record without speed
    margins (the robust analysis') gives "n/a".
    """
    if not isinstance(record, ClosedFormCorrectedRecord | LmiRecord):
        return "n/a"
    k = _number(record.speed_margin)
    if k is None:
        why = record.speed_margin_reason
        return f"none: {why}" if why else "n/a"
    head = _factor(record.speed_margin, record.speed_margin_capped)
    if k <= 0:
        return f"{head}: holds at no speed factor tried"
    at = record.speed_margin_at
    if at is None:  # an older result, or a margin without the object
        if record.speed_margin_capped:
            return f"≥ ×{fmt(k)} (search cap; {_MARGIN_UNRECORDED})"
        return f"{head} ({_MARGIN_UNRECORDED})"
    factors = at.factors
    if factors is not None and len(factors) == 2 and _number(factors[0]) == 0:
        head += f" (fails at the declared speed; holds at every factor from 0 to {fmt(k)})"
    return head + _margin_conditions(at)


def _omega(key: str, a: AnalysisResult) -> str:
    """The name of an analysis's region: Ω(t) for a periodic P(t), else Ω."""
    return "Ω(t)" if key == "lmi" and certificate_method(a) == "periodic" else "Ω"


def rate_phrase(key: str, a: AnalysisResult, local: bool = False) -> str:
    """A certified rate with where and at which speed it holds.

    ``decay_rate`` holds on the analysis's region Ω (which holds the declared initial error,
    when one is declared); ``local_decay_rate`` (``local=True``) for errors small enough, as Ω
    shrinks to the reference.  Both are at the declared speed (k = 1).
    """
    omega = _omega(key, a)
    rec = a.record
    if local:
        rate = rec.local_decay_rate if isinstance(rec, LmiRecord) else None
        return (
            f"local α = {fmt(rate)} 1/s (errors near the reference, "
            f"{omega} shrunk to it), at the declared speed"
        )
    margined = rec if isinstance(rec, ClosedFormCorrectedRecord | LmiRecord) else None
    inside = margined.initial_error_inside if margined is not None else None
    where = (
        f"on {omega}, which holds the initial error"
        if inside
        else f"on {omega} (no initial state declared)"
        if inside is None
        else f"on {omega}, which does not hold the initial error"
    )
    rate = margined.decay_rate if margined is not None else None
    return f"α = {fmt(rate)} 1/s {where}, at the declared speed"


def region_phrase(key: str, a: AnalysisResult) -> str:
    """A certified region (``region_level``, ``e23_bound``, ``region_e1_radius``) and its speed."""
    rec = a.record
    if key == "lmi" and isinstance(rec, LmiRecord):
        level = fmt(rec.region_level)
        periodic = certificate_method(a) == "periodic"
        text = f"Ω(t) = {{eᵀP(t)e ≤ {level}}}" if periodic else f"Ω = {{eᵀPe ≤ {level}}}"
        omega = _omega(key, a)
        extras = []
        if rec.e23_bound is not None:
            extras.append(f"|e23| ≤ {fmt(rec.e23_bound)} rad/s on {omega}")
        if rec.region_e1_radius is not None:
            extras.append(
                f"every e1 with ‖e1‖ ≤ {fmt(rec.region_e1_radius)} m and e2 = 0 lies in {omega}"
            )
        text += " at the declared speed"
        return text + (f" ({'; '.join(extras)})" if extras else "")
    if key == "closed_form_corrected" and isinstance(rec, ClosedFormCorrectedRecord):
        text = f"Ω = {{V2 ≤ {fmt(rec.region_level)}}} at the declared speed"
        if rec.region_radius is not None:
            text += f" (inside ‖e‖ ≤ {fmt(rec.region_radius)})"
        return text
    return "its region, at the declared speed"


def torque_bound_phrase(key: str, a: AnalysisResult | None) -> str | None:
    """The certified bound on every wheel torque, over the region at the declared speed, or None.

    ``certified_peak_wheel_torque`` bounds |τ_i| for every error in Ω along the declared
    trajectory (k = 1); the speed margin's own bound, at its top factor, is in
    :func:`speed_margin_phrase`.
    """
    rec = a.record if a is not None else None
    if not isinstance(rec, ClosedFormCorrectedRecord | LmiRecord):
        return None
    bound = rec.certified_peak_wheel_torque
    if not bound or a is None:
        return None
    return f"every |τ_i| ≤ {fmt(max(bound))} N m over {_omega(key, a)}, at the declared speed"
