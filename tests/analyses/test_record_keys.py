"""The typed records keep the key order of output schema 2 and of the sweeps.

The contract keys (the record of an analysis that did not run) and the sweep columns were lists
in the registry before the records were typed; these are those lists, so that a skipped
record's JSON and a sweep's columns stay what they were (docs/verdicts.md#json-analyses).
"""

from __future__ import annotations

from omnicert.analyses.registry import REGISTRY, entry
from omnicert.analyses.robust import RobustRecord, analyse
from omnicert.core.spec import Spec

CONTRACT = {
    "closed_form_paper": (
        "eq23_bound",
        "eq23_holds",
        "gamma1",
        "gamma2",
        "gamma2_half_restored",
        "gamma3",
        "epsilon_interval",
        "eq23_speed_margin",
        "gamma3_speed_margin",
        "speed_margin",
    ),
    "closed_form_corrected": (
        "eq23_bound",
        "pointwise_margin",
        "epsilon",
        "epsilon_interval",
        "decay_rate",
        "region_level",
        "initial_error_inside",
        "speed_margin",
        "speed_margin_capped",
        "verified",
    ),
    "linearised": ("decay_rate", "method"),
    "lmi": (
        "method",
        "local_decay_rate",
        "decay_rate",
        "speed_margin",
        "speed_margin_capped",
        "region_level",
        "initial_error_inside",
        "certified_peak_wheel_torque",
        "verified",
        "min_pivot",
        "certificate",
    ),
    "robust": ("robust_stability", "ultimate_bound"),
    "simulation": (
        "converged",
        "final_error",
        "peak_wheel_torque",
        "peak_wheel",
        "peak_time",
        "comparison",
    ),
}

COLUMNS = {
    "closed_form_paper": (),
    "closed_form_corrected": (
        ("decay_rate", "float"),
        ("speed_margin", "float"),
        ("pointwise_margin", "float"),
    ),
    "linearised": (("decay_rate", "float"), ("method", "str"), ("error_estimate", "float")),
    "lmi": (
        ("method", "str"),
        ("decay_rate", "float"),
        ("proved_rate", "float"),
        ("local_decay_rate", "float"),
        ("speed_margin", "float"),
        ("speed_margin_capped", "bool"),
        ("region_level", "float"),
        ("e23_bound", "float"),
        ("solves", "int"),
    ),
    "robust": (
        ("robust_stability.decay_rate", "float"),
        ("ultimate_bound.position_error_mm", "float"),
        ("ultimate_bound.heading_error_deg", "float"),
        ("cross_check.conservatism_ratio", "float"),
    ),
    "simulation": (("final_error", "float"), ("peak_wheel_torque", "max")),
}


def test_contract_keys_and_sweep_columns_keep_their_order() -> None:
    assert [e.name for e in REGISTRY] == list(CONTRACT)
    for e in REGISTRY:
        assert e.keys == CONTRACT[e.name], e.name
        assert e.sweep_columns == COLUMNS[e.name], e.name
        null = e.record_class.null()
        assert tuple(null.to_dict()) == CONTRACT[e.name], e.name
        assert e.record_class.from_dict(null.to_dict()).to_dict() == null.to_dict(), e.name


def test_a_spec_without_a_plant_has_the_robust_keys_of_a_box(paper_spec: Spec) -> None:
    skipped = analyse(paper_spec)
    keys = ("box", "vertices", "robust_stability", "ultimate_bound", "cross_check")
    assert skipped.to_dict() == dict.fromkeys(keys) | {
        "sound": True,
        "status": "skipped",
        "reason": "the spec has no plant: section (the robot is the model)",
    }
    assert tuple(RobustRecord.from_dict(skipped.to_dict()).to_dict()) == keys
    assert tuple(entry("robust").record_class.null().to_dict()) == CONTRACT["robust"]
