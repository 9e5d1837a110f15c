"""Combine analysis results into a verdict with reasons (docs/verdicts.md#check).

- **certified** (exit 0): a sound analysis certifies the declared case (it has checked the
  requirements, the region, any torque limit and its exact re-verification itself), and no
  analysis refutes it.
- **refuted** (exit 1): an analysis shows the declared case fails.
- **not certified** (exit 3): nothing refutes, nothing certifies.
- **internal error** (exit 4): a sound certificate contradicted by the linearised check (a
  certified rate above the true one) or refuted by any analysis, a bug.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

from omnicert.analyses.records import (
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LinearisedRecord,
    LmiRecord,
    Status,
)
from omnicert.numeric.display import html_table, shorten

__all__ = ["CONTRADICTION_RTOL", "Verdict", "VerdictKind", "decide"]

#: Relative tolerance on "certified α above the linearised rate" before it counts as a
#: contradiction (docs/verdicts.md#internal-error: 1e-6 relative plus the Floquet error estimate).
CONTRADICTION_RTOL = 1e-6


class VerdictKind(enum.StrEnum):
    """The verdict of ``omnicert check`` and its exit code."""

    CERTIFIED = "certified"
    REFUTED = "refuted"
    NOT_CERTIFIED = "not_certified"
    INTERNAL_ERROR = "internal_error"

    @property
    def exit_code(self) -> int:
        """Exit code of the table in docs/verdicts.md#exit-codes."""
        return {"certified": 0, "refuted": 1, "not_certified": 3, "internal_error": 4}[self.value]


@dataclass(frozen=True, slots=True, repr=False)
class Verdict:
    """A verdict with its reasons, one sentence each.

    Its repr is one line (the verdict, its exit code and the first reason); a notebook shows
    the reasons as a table.
    """

    kind: VerdictKind
    reasons: tuple[str, ...]

    @property
    def exit_code(self) -> int:
        """Exit code of the verdict."""
        return self.kind.exit_code

    def __repr__(self) -> str:
        head = f"{self.kind.value.upper()} (exit {self.exit_code})"
        if not self.reasons:
            return f"Verdict({head})"
        more = f" (+{len(self.reasons) - 1} more)" if len(self.reasons) > 1 else ""
        return f"Verdict({head}: {shorten(self.reasons[0], 60)}{more})"

    def _repr_html_(self) -> str:
        """The verdict and one row per reason."""
        title = f"Verdict: {self.kind.value.replace('_', ' ')} (exit {self.exit_code})"
        return html_table([(r,) for r in self.reasons], title=title)


def _contradictions(results: Sequence[AnalysisResult]) -> list[str]:
    lin = next((r for r in results if r.name == "linearised"), None)
    if lin is None or lin.status in (Status.SKIPPED, Status.FAILED):
        return []
    rec = lin.record
    truth = rec.decay_rate if isinstance(rec, LinearisedRecord) else None
    if truth is None or not isinstance(rec, LinearisedRecord):
        return []
    tol = CONTRADICTION_RTOL * abs(truth) + float(rec.error_estimate or 0.0)
    out = []
    for r in results:
        if not r.sound or r.status is not Status.CERTIFIED:
            continue
        for key, alpha in _certified_rates(r):
            if alpha is not None and alpha > truth + tol:
                out.append(
                    f"internal_contradiction: {r.name} certifies {key} = {alpha:.9g} 1/s above "
                    f"the linearised truth {truth:.9g} 1/s (a bug; please report it)"
                )
    return out


def _certified_rates(result: AnalysisResult) -> tuple[tuple[str, float | None], ...]:
    """The rates a sound record certifies at the declared speed, by their key."""
    rec = result.record
    if isinstance(rec, LmiRecord):
        return (("decay_rate", rec.decay_rate), ("local_decay_rate", rec.local_decay_rate))
    if isinstance(rec, ClosedFormCorrectedRecord):
        return (("decay_rate", rec.decay_rate),)
    return ()


def decide(results: Sequence[AnalysisResult], unmet: Sequence[str] = ()) -> Verdict:
    """The verdict of a check from its analyses' results.

    ``unmet`` lists preconditions every certificate relies on that the case does not meet (for
    example a jump of the reference velocity): then nothing certifies, whatever the analyses
    proved about the error dynamics themselves.
    """
    contradictions = _contradictions(results)
    if contradictions:
        return Verdict(VerdictKind.INTERNAL_ERROR, tuple(contradictions))
    refuting = [r for r in results if r.status is Status.REFUTED]
    certifying = [r for r in results if r.sound and r.status is Status.CERTIFIED]
    if refuting and certifying and not unmet:
        # A sound certificate covers the declared run (its Ω holds the initial error, its
        # torque bound the limit): a refutation of that run means one of them is wrong.
        return Verdict(
            VerdictKind.INTERNAL_ERROR,
            tuple(
                f"internal_contradiction: {c.name} certifies the case but {r.name} refutes it "
                f"({r.reason}); a bug, please report it"
                for c in certifying
                for r in refuting
            ),
        )
    if refuting:
        return Verdict(VerdictKind.REFUTED, tuple(f"{r.name}: {r.reason}" for r in refuting))
    if certifying and unmet:
        return Verdict(VerdictKind.NOT_CERTIFIED, tuple(unmet))
    if certifying:
        reasons = [f"{r.name}: {r.reason}" for r in certifying]
        return Verdict(VerdictKind.CERTIFIED, tuple(reasons))
    reasons = [
        f"{r.name}: {r.reason}"
        for r in results
        if r.sound and r.status in (Status.NOT_CERTIFIED, Status.FAILED)
    ]
    if not reasons:
        reasons = ["no sound analysis ran (see --analyses)"]
    return Verdict(VerdictKind.NOT_CERTIFIED, tuple(reasons))
