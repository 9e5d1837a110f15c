"""The records a report's content is made of: tables, evidence rows, formulas, remedies."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any


class ReportOrigin(enum.StrEnum):
    """How a report was made, stored in the rendered document under ``rendered_from``.

    The key is :data:`omnicert.pipeline.output.ORIGIN_KEY`.

    ``CHECK``: by ``omnicert check --report`` or ``CheckResult.report``, right after the
    analyses ran; ``SAVED_RESULT``: by ``omnicert report``, from a result saved earlier, without
    solving again.  A document without the key says neither (rendering itself never solves).
    """

    CHECK = "check"
    SAVED_RESULT = "saved_result"


_ORIGIN_NOTES: Mapping[str, str] = {
    ReportOrigin.CHECK: "Made by omnicert check: the analyses ran, and this report was "
    "rendered from the result they had just computed.",
    ReportOrigin.SAVED_RESULT: "Re-rendered by omnicert report from a saved result, without "
    "solving again.",
}


_ORIGIN_UNKNOWN = "Rendered by omnicert from a result document (rendering runs no analysis)."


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
