"""A sound certificate that an analysis refutes is an internal contradiction (issue 10).

The verdict plan skips the simulation of a certified point; that is only sound if a refutation
of a certified case can never be a verdict of its own.  docs/verdicts.md#one-answer-per-input.
"""

from __future__ import annotations

from omnicert.analyses.records import AnalysisResult, Status
from omnicert.analyses.registry import entry
from omnicert.pipeline.verdict import VerdictKind, decide


def _r(name: str, sound: bool, status: Status, **record: float) -> AnalysisResult:
    typed = entry(name).record_class.from_dict(record)
    return AnalysisResult(name, sound, status, f"{name} says {status.value}", "", typed)


def test_a_refuted_certificate_is_an_internal_contradiction() -> None:
    results = [
        _r("lmi", True, Status.CERTIFIED, decay_rate=0.1),
        _r("simulation", False, Status.REFUTED),
    ]
    verdict = decide(results)
    assert verdict.kind is VerdictKind.INTERNAL_ERROR and verdict.exit_code == 4
    assert "internal_contradiction" in verdict.reasons[0] and "simulation" in verdict.reasons[0]


def test_a_refutation_without_a_certificate_refutes() -> None:
    results = [
        _r("lmi", True, Status.NOT_CERTIFIED),
        _r("simulation", False, Status.REFUTED),
    ]
    assert decide(results).kind is VerdictKind.REFUTED


def test_an_unmet_precondition_is_not_a_contradiction() -> None:
    # A velocity jump: the certificate does not cover the run, so the refutation stands.
    results = [
        _r("lmi", True, Status.CERTIFIED, decay_rate=0.1),
        _r("simulation", False, Status.REFUTED),
    ]
    assert decide(results, ["the reference velocity jumps"]).kind is VerdictKind.REFUTED


def test_a_certified_rate_above_the_floquet_rate_is_a_contradiction() -> None:
    results = [
        _r("lmi", True, Status.CERTIFIED, decay_rate=0.3),
        _r("linearised", False, Status.CORROBORATES, decay_rate=0.2, error_estimate=1e-9),
    ]
    assert decide(results).kind is VerdictKind.INTERNAL_ERROR
