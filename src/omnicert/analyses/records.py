"""Result records shared by every analysis (frozen, built whole)."""

from __future__ import annotations

import enum
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType
from typing import Any

from omnicert.errors import OmnicertError, exception_summary
from omnicert.numeric.display import decimal, html_table, shorten

__all__ = [
    "ANALYSIS_ERRORS",
    "NUMERIC_ERRORS",
    "SPEED_CAP",
    "SPEED_GRID",
    "AnalysisResult",
    "Status",
    "failed_result",
    "finite_or_none",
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


def finite_or_none(x: float | None) -> float | None:
    """JSON has no inf or NaN: a missing or non-finite result is null (docs/verdicts.md#rates)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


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
        The JSON object of the contract (docs/verdicts.md#json-analyses) for this analysis
        (``sound`` and ``status`` included), read-only.
    data
        Bulky data only reports need (time series); not part of the JSON contract.
    seconds
        Wall time of the analysis [s].
    """

    name: str
    sound: bool
    status: Status
    reason: str
    margin: str
    record: Mapping[str, Any]
    data: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    seconds: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "record", MappingProxyType(dict(self.record)))
        object.__setattr__(self, "data", MappingProxyType(dict(self.data)))

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object for ``analyses.<name>``, as plain data."""
        out = dict(self.record)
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
        rows += [(k, _cell(v)) for k, v in self.record.items() if k not in ("sound", "status")]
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


def skipped(name: str, sound: bool, reason: str, keys: tuple[str, ...]) -> AnalysisResult:
    """A result for an analysis that did not run: every contract key present and null."""
    return AnalysisResult(
        name=name,
        sound=sound,
        status=Status.SKIPPED,
        reason=reason,
        margin="not run",
        record={k: None for k in keys},
    )


def failed_result(name: str, sound: bool, exc: BaseException) -> AnalysisResult:
    """An analysis that raised: ``failed``, with the exception's one-line summary as reason."""
    summary = exception_summary(exc)
    return AnalysisResult(
        name=name,
        sound=sound,
        status=Status.FAILED,
        reason=f"analysis failed ({summary})",
        margin="failed",
        record={},
    )
