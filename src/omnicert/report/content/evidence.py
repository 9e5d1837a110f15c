"""Section 1 of the report, the evidence: a row per analysis, the paper's test beside the fix."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from omnicert.report.content.document import (
    _STATUS_LABELS,
    _VERIFIED,
    ANALYSIS_LABELS,
    _analyses,
    _factor,
    _ran,
    analysis_label,
    analysis_method,
    wheel_limit,
)
from omnicert.report.content.phrases import rate_phrase, speed_margin_phrase, torque_bound_phrase
from omnicert.report.content.records import EvidenceRow, Table
from omnicert.report.content.text import NOT_RUN, _interval, fmt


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
