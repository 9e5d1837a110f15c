"""The ``lmi`` entry's merge of the common and the periodic results (analyses/lyapunov.py).

The results are built by hand: the merge's rules (docs/methods/periodic.md#when) decide from
the two statuses and rates alone, so these cases are solvable on paper.
"""

from __future__ import annotations

from omnicert.analyses.lyapunov import merge_periodic
from omnicert.analyses.records import AnalysisResult, LmiRecord, PeriodicRecord, Status
from omnicert.core.spec import Spec


def _result(name: str, status: Status, reason: str, **record: object) -> AnalysisResult:
    typed = (LmiRecord if name == "lmi" else PeriodicRecord).from_dict(record)
    return AnalysisResult(
        name=name, sound=True, status=status, reason=reason, margin="-", record=typed
    )


def test_a_failed_case_names_what_the_periodic_method_tried(paper_spec: Spec) -> None:
    common = _result("lmi", Status.NOT_CERTIFIED, "no common P", local_decay_rate=None)
    periodic = _result(
        "periodic", Status.NOT_CERTIFIED, "periodic method: nothing proved", local_decay_rate=None
    )
    merged = merge_periodic(paper_spec, common, periodic)
    assert merged.status is Status.NOT_CERTIFIED
    assert merged.reason == "no common P; periodic method: nothing proved"
    assert merged.record["periodic_local_decay_rate"] is None


def test_a_certified_common_p_keeps_its_own_reason(paper_spec: Spec) -> None:
    common = _result(
        "lmi", Status.CERTIFIED, "common P proved", local_decay_rate=0.1, decay_rate=0.1
    )
    periodic = _result(
        "periodic", Status.NOT_CERTIFIED, "periodic method: nothing proved", local_decay_rate=None
    )
    merged = merge_periodic(paper_spec, common, periodic)
    assert merged.status is Status.CERTIFIED
    assert merged.reason == "common P proved"
    assert merged.record.get("method") != "periodic"


def test_a_failed_periodic_run_is_reported_even_beside_a_certified_common_p(
    paper_spec: Spec,
) -> None:
    common = _result("lmi", Status.CERTIFIED, "common P proved", local_decay_rate=0.1)
    periodic = _result("periodic", Status.FAILED, "periodic method failed: singular matrix")
    merged = merge_periodic(paper_spec, common, periodic)
    assert merged.status is Status.CERTIFIED
    assert merged.reason == "common P proved; periodic method failed: singular matrix"
