"""What a stability report says, computed from a saved result document alone (no analysis runs).

The document is the JSON object of ``omnicert check --format json`` (docs/verdicts.md#json),
optionally with the ``figure_data`` of :func:`omnicert.pipeline.figure_data`.  Everything here
is plain text: user strings (the case name, the file path, reasons) stay data, and each output
format escapes them its own way (Jinja2 autoescape for HTML; Typst reads them as JSON strings
and never parses them as markup).  Numbers are rounded for display (4 significant digits,
6 for the model constants) so that re-rendering gives the same text.

The package has one module per part of the report: :mod:`.verdict` (the verdict box),
:mod:`.evidence` (section 1), :mod:`.model` (section 3), :mod:`.remedies` (section 4), on
:mod:`.phrases` (what each certified number holds at), :mod:`.document` (reading the result),
:mod:`.records` and :mod:`.text` (formatting); this module assembles them
(:func:`build_content`) and re-exports the public names.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from omnicert.docs_ref import cite_docs
from omnicert.pipeline.output import ORIGIN_KEY, Document, as_output
from omnicert.report.content.document import (
    _VERDICT_LABELS,
    ANALYSIS_LABELS,
    ANALYSIS_METHODS,
    analysis_label,
    analysis_method,
    certificate_method,
    min_rate,
    spec_of,
    speed_meaning,
    wheel_limit,
)
from omnicert.report.content.evidence import _audit_note, _comparison, _evidence, _qualifiers
from omnicert.report.content.model import (
    _FORMULAS,
    _case,
    _derived,
    _gains,
    _parameters,
    _reference,
    _robust,
)
from omnicert.report.content.phrases import (
    rate_phrase,
    region_phrase,
    speed_margin_phrase,
    torque_bound_phrase,
)
from omnicert.report.content.records import (
    _ORIGIN_NOTES,
    _ORIGIN_UNKNOWN,
    EvidenceRow,
    Formula,
    Remedy,
    ReportContent,
    ReportOrigin,
    Table,
)
from omnicert.report.content.remedies import _remedies
from omnicert.report.content.text import NOT_RUN, fmt, report_date
from omnicert.report.content.verdict import _claim

__all__ = [
    "ANALYSIS_LABELS",
    "ANALYSIS_METHODS",
    "NOT_RUN",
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
    "spec_of",
    "speed_margin_phrase",
    "speed_meaning",
    "torque_bound_phrase",
    "wheel_limit",
]


def build_content(document: Document, date: str, renderer: str = "") -> ReportContent:
    """Build the report's texts for ``document`` (a result of ``omnicert check``).

    Parameters
    ----------
    document
        The result (:class:`~omnicert.pipeline.output.CheckOutput`, or its JSON object),
        optionally with ``figure_data``.
    date
        The date shown in the header (see :func:`report_date`).
    renderer
        Versions of the rendering libraries, appended to the reproducibility stamp.
    """
    output = as_output(document)
    spec = output.spec
    name = str(output.name or spec.name or "unnamed")
    stamp = ", ".join(f"{k} {v}" for k, v in output.versions.items()) or NOT_RUN
    if renderer:
        stamp += f"; rendered with {renderer}"
    verdict = output.verdict
    claim, margin = _claim(output)
    remedy_title, remedy_intro, remedies = _remedies(output)
    content: ReportContent = _cited(
        ReportContent(
            title=f"Stability report: {name}",
            name=name,
            input_path=str(output.input.path or NOT_RUN),
            sha256=str(output.input.sha256 or NOT_RUN),
            date=date,
            versions=stamp,
            schema_version=str(output.schema_version),
            verdict=verdict,
            verdict_label=_VERDICT_LABELS.get(verdict, verdict.upper()),
            exit_code=str(output.exit_code),
            claim=claim,
            margin=margin,
            reasons=output.reasons,
            qualifiers=_qualifiers(output),
            evidence=_evidence(output),
            comparison=_comparison(output),
            audit_note=_audit_note(output),
            parameters=_parameters(spec),
            derived=_derived(output),
            gains=_gains(spec),
            reference=_reference(output),
            case=_case(output),
            formulas=_FORMULAS,
            remedy_title=remedy_title,
            remedy_intro=remedy_intro,
            remedies=remedies,
            warnings=output.warnings,
            origin=_ORIGIN_NOTES.get(str(output.rendered_from), _ORIGIN_UNKNOWN),
            robust=_robust(output),
        )
    )
    return content


def _cited(value: Any) -> Any:
    """``value`` with every docs/ citation of its texts in words (:func:`.docs_ref.cite_docs`).

    A reader of a report has no clone of the repository: a page is cited by its title.
    """
    if isinstance(value, str):
        return cite_docs(value)
    if isinstance(value, tuple):
        return tuple(_cited(v) for v in value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        changes = {f.name: _cited(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return dataclasses.replace(value, **changes)
    return value
