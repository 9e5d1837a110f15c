"""Section 1 of the report, the evidence: a row per analysis, the paper's test beside the fix."""

from __future__ import annotations

from omnicert.analyses.records import (
    AnalysisResult,
    ClosedFormCorrectedRecord,
    ClosedFormPaperRecord,
    LinearisedRecord,
    LmiRecord,
    SimulationRecord,
    Status,
)
from omnicert.pipeline.output import CheckOutput
from omnicert.report.content.document import (
    _STATUS_LABELS,
    _VERIFIED,
    ANALYSIS_LABELS,
    _factor,
    _margined,
    _ran,
    analysis_label,
    analysis_method,
    wheel_limit,
)
from omnicert.report.content.phrases import rate_phrase, speed_margin_phrase, torque_bound_phrase
from omnicert.report.content.records import EvidenceRow, Table
from omnicert.report.content.text import NOT_RUN, _interval, _largest, fmt


def _margin_text(key: str, a: AnalysisResult | None, output: CheckOutput) -> str:
    if a is None or not _ran(a):
        return NOT_RUN
    if a.status is Status.FAILED:
        return "failed"
    rec = a.record
    if key == "closed_form_paper" and isinstance(rec, ClosedFormPaperRecord):
        return f"speed {_factor(rec.speed_margin, rec.speed_margin_capped)} (not a bound: unsound)"
    if key == "closed_form_corrected" and isinstance(rec, ClosedFormCorrectedRecord):
        text = _speed_cell(a)
        if rec.decay_rate is not None:
            text += f"; {rate_phrase(key, a)}"
        if rec.pointwise_margin is not None:
            text += f"; inf λmin = {fmt(rec.pointwise_margin)}"
        return text
    if key == "lmi" and isinstance(rec, LmiRecord):
        text = _speed_cell(a)
        if rec.decay_rate is not None:
            text += f"; {rate_phrase(key, a)}"
        if rec.local_decay_rate is not None:
            text += f"; {rate_phrase(key, a, local=True)}"
        torque = torque_bound_phrase(key, a)
        if torque is not None:
            text += f"; {torque}"
        return text
    if key == "linearised" and isinstance(rec, LinearisedRecord):
        rate = rec.decay_rate
        text = f"true rate {fmt(rate)} 1/s" if rate is not None else "no rate"
        fd = output.figure_data
        pc = fd.python_control if fd is not None else None
        if pc:
            word = "agree" if pc.agrees else "DISAGREE"
            text += (
                f"; frozen-time poles at {pc.samples} times: python-control's damp and "
                f"the check's {word} (deviation {fmt(pc.max_relative_deviation, 2)})"
            )
        return text
    if key == "simulation" and isinstance(rec, SimulationRecord):
        peak = rec.peak_wheel_torque
        if not peak:
            return "no peak"
        wheel = rec.peak_wheel if rec.peak_wheel is not None else "?"
        text = f"peak |τ| {fmt(_largest(peak))} N m (wheel {wheel})"
        limit = wheel_limit(output)
        if limit is not None:
            text += f"; limit {fmt(limit)} N m"
        return text
    if a.sound:
        return _speed_cell(a)
    return "n/a"


def _speed_cell(a: AnalysisResult) -> str:
    """The evidence table's speed margin of a sound record, with what it holds at."""
    phrase = speed_margin_phrase(a.record)
    margined = _margined(a)
    has = margined is not None and margined.speed_margin is not None
    return f"speed {phrase}" if has else f"speed margin {phrase}"


def _record_qualifiers(a: AnalysisResult | None) -> tuple[str, ...]:
    quals = a.record.qualifiers if a is not None else None
    return tuple(str(q) for q in quals) if quals is not None else ()


def _qualifiers(output: CheckOutput) -> tuple[str, ...]:
    """The result's qualifiers, each named by its analysis's display name.

    The top-level ``qualifiers`` ("lmi: weak: …"), else (a document without the key) those of
    every analysis record; the analysis key before the colon becomes its name (LMI (periodic
    P(t)): weak: …), anything else is shown as written.
    """
    names = {a.name for a in output.analyses}
    if output.qualifiers is not None:
        pairs = []
        for q in output.qualifiers:
            key, sep, rest = q.partition(": ")
            pairs.append((key, rest) if sep and key in names else ("", q))
    else:
        pairs = [(a.name, q) for a in output.analyses for q in _record_qualifiers(a)]
    return tuple(f"{analysis_label(k, output.analysis(k))}: {q}" if k else q for k, q in pairs)


def _evidence(output: CheckOutput) -> tuple[EvidenceRow, ...]:
    names = [a.name for a in output.analyses]
    keys = [k for k in ANALYSIS_LABELS if k in names] + [
        k for k in names if k not in ANALYSIS_LABELS
    ]
    rows = []
    for key in keys:
        a = output.analysis(key)
        status = a.status.value if a is not None else "skipped"
        reason = a.reason if a is not None else ""
        if status == "skipped":
            reason = f"{NOT_RUN}: {reason}" if reason else NOT_RUN
        rows.append(
            EvidenceRow(
                key=key,
                analysis=analysis_label(key, a),
                method=analysis_method(key, a),
                sound="yes" if a is not None and a.sound else "no",
                status=status,
                result=_STATUS_LABELS.get(status, status),
                margin=_margin_text(key, a, output),
                reason=reason,
                qualifiers=_record_qualifiers(a),
            )
        )
    return tuple(rows)


def _comparison(output: CheckOutput) -> Table:
    """Set the paper's own test beside the corrected one, quantity by quantity."""
    pa, ca = output.analysis("closed_form_paper"), output.analysis("closed_form_corrected")
    p = pa.record if pa is not None and isinstance(pa.record, ClosedFormPaperRecord) else None
    c = ca.record if ca is not None and isinstance(ca.record, ClosedFormCorrectedRecord) else None
    ref = output.reference
    n_star, rho = ref.max_speed_norm, ref.max_planar_speed
    header = ("", "Paper, as printed", "Corrected (docs/paper-errata.md)")
    paper_ran, corr_ran = _ran(pa) and p is not None, _ran(ca) and c is not None
    if not paper_ran and not corr_ran:
        return Table(header, (("closed-form analyses", NOT_RUN, NOT_RUN),))

    def holds(flag: bool | None) -> str:
        return NOT_RUN if flag is None else ("holds" if flag else "fails")

    rows: list[tuple[str, ...]] = []
    rows.append(
        (
            "Speed condition (23)",
            f"‖x2*‖ < (λm(K2) + λm(R))/a = {fmt(p.eq23_bound)} m/s; n* = {fmt(n_star)}: "
            f"{holds(p.eq23_holds)}"
            if p is not None and paper_ran
            else NOT_RUN,
            f"ρ* < 2(λm(K2) + λm(R))/a = {fmt(c.eq23_bound)} m/s; ρ* = {fmt(rho)}: "
            f"{holds(c.eq23_holds)}"
            if c is not None and corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "Stability test",
            f"γ3 > 0 (Prop. 8): γ3 = {fmt(p.gamma3)}: {holds(p.gamma3_holds)}"
            if p is not None and paper_ran
            else NOT_RUN,
            "inf_t λmin(R + K2 + (a/2)F(x2*(t))) = "
            f"{fmt(c.pointwise_margin)} > 0: {holds(c.pointwise_holds)}"
            if c is not None and corr_ran
            else NOT_RUN,
        )
    )
    v26 = p.v26_corrected if p is not None else None
    rows.append(
        (
            "Admissible ε",
            f"printed (28): {_interval(p.epsilon_interval)}; V(26) derived correctly: "
            f"{_interval(v26.epsilon_interval if v26 else None)} "
            f"(γ3c = {fmt(v26.gamma3 if v26 else None)})"
            if p is not None and paper_ran
            else NOT_RUN,
            f"V2: {_interval(c.epsilon_interval)}"
            + (f"; chosen ε = {fmt(c.epsilon)}" if c.epsilon is not None else "")
            if c is not None and corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "Largest speed factor",
            f"(23): {_factor(p.eq23_speed_margin)}; γ3 > 0: {_factor(p.gamma3_speed_margin)}"
            if p is not None and paper_ran
            else NOT_RUN,
            f"(23): {_factor(c.eq23_speed_margin)}; pointwise: {_factor(c.pointwise_speed_margin)}"
            if c is not None and corr_ran
            else NOT_RUN,
        )
    )
    rows.append(
        (
            "What it may conclude",
            "nothing: not a valid certificate (docs/paper-errata.md#proposition-8)",
            f"a local certificate ({_VERIFIED.get(str(c.verified), 'not re-verified')}): "
            f"{_STATUS_LABELS.get(ca.status.value if ca else '', NOT_RUN)}"
            if c is not None and corr_ran
            else NOT_RUN,
        )
    )
    return Table(header, tuple(rows))


def _audit_note(output: CheckOutput) -> str:
    pa = output.analysis("closed_form_paper")
    rec = pa.record if pa is not None else None
    v26 = rec.v26_corrected if isinstance(rec, ClosedFormPaperRecord) else None
    gamma3c = v26.gamma3 if v26 is not None else None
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
