"""Result records shared by every analysis (frozen, built whole).

:class:`AnalysisResult` is what an analysis returns: its status and reason, and its typed
record (:mod:`.base`; one class per analysis: :mod:`.closed_form`, :mod:`.linearised`,
:mod:`.lmi`, :mod:`.simulation`, and ``RobustRecord`` of :mod:`omnicert.analyses.robust`), whose
:meth:`~.base.Part.to_dict` is the analysis' JSON object of docs/verdicts.md#json-analyses.
"""

from __future__ import annotations

import enum
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType
from typing import Any

from omnicert.analyses.records.base import Part, Record, finite_or_none, key
from omnicert.analyses.records.closed_form import (
    ClosedFormCorrectedRecord,
    ClosedFormPaperRecord,
    V26Corrected,
)
from omnicert.analyses.records.linearised import FrozenSummary, LinearisedRecord
from omnicert.analyses.records.lmi import (
    LmiPeriodic,
    LmiProofs,
    LmiRecord,
    PeriodicProofs,
    PeriodicRecord,
    PeriodicStage,
)
from omnicert.analyses.records.margin import MarginAt
from omnicert.analyses.records.simulation import (
    ComparisonRecord,
    ComparisonRun,
    FirstExceedance,
    PassiveAndComputedTorque,
    SimulationRecord,
    SmallestPeak,
)
from omnicert.errors import OmnicertError, exception_summary
from omnicert.numeric.display import decimal, html_table, shorten

__all__ = [
    "ANALYSIS_ERRORS",
    "NUMERIC_ERRORS",
    "SPEED_CAP",
    "SPEED_GRID",
    "AnalysisResult",
    "ClosedFormCorrectedRecord",
    "ClosedFormPaperRecord",
    "ComparisonRecord",
    "ComparisonRun",
    "FirstExceedance",
    "FrozenSummary",
    "LinearisedRecord",
    "LmiPeriodic",
    "LmiProofs",
    "LmiRecord",
    "MarginAt",
    "Part",
    "PassiveAndComputedTorque",
    "PeriodicProofs",
    "PeriodicRecord",
    "PeriodicStage",
    "Record",
    "SimulationRecord",
    "SmallestPeak",
    "Status",
    "V26Corrected",
    "failed_result",
    "finite_or_none",
    "key",
    "numeric_failure",
    "skipped",
    "speed_factor",
]

#: Exceptions an analysis may raise on bad numbers (a NaN from a solver, a singular matrix):
#: they end that analysis as ``failed`` with the reason, and the others still run.  Anything
#: else is a bug, and ends the check as an internal error (docs/verdicts.md#internal-error).
ANALYSIS_ERRORS: tuple[type[Exception], ...] = (OmnicertError, ArithmeticError, ValueError)
#: What floating-point numerics raise on bad numbers: numpy's LinAlgError (a Cholesky factor of
#: a matrix that is not positive definite, an eigen-decomposition of an array with NaN or inf)
#: and omnicert's NonFiniteValue are ValueErrors, overflow and division by zero
#: ArithmeticErrors.  A search catches them where it probes, as a failed probe with its reason
#: (docs/methods/periodic.md#budgets), so that none reaches an analysis' result.
NUMERIC_ERRORS: tuple[type[Exception], ...] = (ArithmeticError, ValueError)


def numeric_failure(exc: Exception) -> str:
    """One short sentence for a failed probe: ``numerical failure (Name: first line)``."""
    words = " ".join(str(exc).split())[:160]
    return f"numerical failure ({type(exc).__name__}{': ' + words if words else ''})"


#: Largest speed factor any analysis searches (docs/verdicts.md#speed-margin): a margin that
#: reaches it is reported as 100 with ``speed_margin_capped``.
SPEED_CAP = 100.0
#: The LMI methods search speed factors k ≥ 1 on the log grid 100^(i/2¹⁰) (steps of 0.45 %),
#: so that a result depends on the problem, never on the bracket a bisection started from.
SPEED_GRID = 1 << 10


def speed_factor(i: int) -> Fraction:
    """Grid point i ≥ 0 of the LMI speed-factor search, SPEED_CAP^(i/SPEED_GRID), short."""
    if i >= SPEED_GRID:
        return Fraction(int(SPEED_CAP))
    return Fraction(SPEED_CAP ** (i / SPEED_GRID)).limit_denominator(1 << 20)


class Status(enum.StrEnum):
    """What an analysis concluded (docs/verdicts.md#status)."""

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not_certified"
    REFUTED = "refuted"
    CORROBORATES = "corroborates"
    INFORMATIONAL = "informational"
    FAILED = "failed"
    SKIPPED = "skipped"


@dataclass(frozen=True, slots=True, repr=False)
class AnalysisResult:
    """The outcome of one analysis.

    Its repr is one line (name, soundness, status, margin, time); a notebook shows a table of
    the reason and the record's numbers.

    Attributes
    ----------
    name
        The JSON key (``closed_form_paper``, ``lmi``, ...).
    sound
        Whether the analysis may certify (docs/verdicts.md#analyses).
    status
        Its conclusion.
    reason
        One sentence: why this status.
    margin
        A short human summary of its margin, for the text table.
    record
        Its typed record (one class per analysis), whose :meth:`~.base.Part.to_dict` is the
        JSON object of the contract (docs/verdicts.md#json-analyses) without ``sound``,
        ``status`` and ``reason``; a record of nulls (:meth:`~.base.Record.null`) when the
        analysis did not run or failed before it had one.
    data
        What only certificate files and reports need, never part of the JSON contract: the
        proofs (:class:`LmiProofs`, :class:`PeriodicProofs`, the robust analysis'
        ``RobustProofs``) or the time series of a simulation and of the frozen-time poles
        (arrays by name, read-only).
    seconds
        Wall time of the analysis [s].
    """

    name: str
    sound: bool
    status: Status
    reason: str
    margin: str
    record: Record
    data: object = field(default_factory=lambda: MappingProxyType({}))
    seconds: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.data, Mapping):
            object.__setattr__(self, "data", MappingProxyType(dict(self.data)))

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object for ``analyses.<name>``, as plain data."""
        out = self.record.to_dict()
        out["sound"] = self.sound
        out["status"] = self.status.value
        out["reason"] = self.reason
        return out

    def __repr__(self) -> str:
        sound = "sound" if self.sound else "not sound"
        return (
            f"AnalysisResult({self.name!r}, {sound}, {self.status.value}, "
            f"margin {shorten(self.margin, 40)!r}, {self.seconds:.3g} s)"
        )

    def _repr_html_(self) -> str:
        """The status, reason and margin, then one row per key of the record."""
        rows = [
            ("status", f"{self.status.value} ({'sound' if self.sound else 'not sound'})"),
            ("reason", self.reason),
            ("margin", self.margin),
            ("time", f"{self.seconds:.3g} s"),
        ]
        rows += [(k, _cell(v)) for k, v in self.record.to_dict().items()]
        return html_table(rows, title=f"Analysis {self.name}")


def _cell(value: Any) -> str:
    """A record's value in a table cell: numbers as decimals, containers shortened."""
    if value is None or isinstance(value, bool | str):
        return shorten(str(value), 100)
    if isinstance(value, int | float | Fraction):
        return decimal(value)
    if isinstance(value, list | tuple) and all(
        isinstance(v, int | float | Fraction) and not isinstance(v, bool) for v in value
    ):
        return shorten("[" + ", ".join(decimal(v) for v in value) + "]", 100)
    if isinstance(value, Mapping):
        return shorten(", ".join(f"{k}: {_cell(v)}" for k, v in value.items()), 100)
    if isinstance(value, list | tuple):
        return shorten("[" + ", ".join(_cell(v) for v in value) + "]", 100)
    return shorten(str(value), 100)


def skipped(name: str, sound: bool, reason: str, record: type[Record]) -> AnalysisResult:
    """A result for an analysis that did not run: its record of nulls (the contract keys)."""
    return AnalysisResult(
        name=name,
        sound=sound,
        status=Status.SKIPPED,
        reason=reason,
        margin="not run",
        record=record.null(),
    )


def failed_result(
    name: str, sound: bool, exc: BaseException, record: type[Record]
) -> AnalysisResult:
    """An analysis that raised: ``failed``, its record of nulls, the exception as reason.

    The reason is the exception's one-line summary.
    """
    summary = exception_summary(exc)
    return AnalysisResult(
        name=name,
        sound=sound,
        status=Status.FAILED,
        reason=f"analysis failed ({summary})",
        margin="failed",
        record=record.null(),
    )
