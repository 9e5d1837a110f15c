"""The report's texts: the claim, the speed margin's meaning, the evidence, what would make
it pass, and number formatting; checked against the records and hand arithmetic."""

from __future__ import annotations

import copy
import json
from typing import Any

import pytest

from omnicert.pipeline.output import DeclaredInput
from omnicert.report.content import (
    build_content,
    fmt,
    min_rate,
    spec_of,
    speed_meaning,
    wheel_limit,
)


@pytest.mark.parametrize(
    ("x", "sig", "text"),
    [
        (None, 4, "not run"),
        (0, 4, "0"),
        (0.10951555, 4, "0.1095"),
        (-0.5, 4, "−0.5"),
        (16000.0, 4, "16000"),
        (-44012.79, 4, "−44013"),
        (1.19e-4, 4, "1.19e−4"),
        (6.702580613e-11, 4, "6.703e−11"),
        (2.5e7, 4, "2.5e7"),
        (536.7707212767106, 6, "536.771"),
        (True, 4, "yes"),
        (float("inf"), 4, "∞"),
    ],
)
def test_fmt(x, sig, text):
    assert fmt(x, sig) == text


def test_the_claim_of_the_example_is_the_lmi_certificate(example_doc):
    c = build_content(example_doc, "DATE")
    lmi = example_doc["analyses"]["lmi"]
    assert c.verdict_label == "CERTIFIED" and c.exit_code == "0"
    # The strongest certified rate is the LMI's, on a region that holds the initial error.
    assert f"α = {lmi['decay_rate']:.4g} 1/s" in c.claim
    assert "Ω = {eᵀPe ≤ 1}" in c.claim
    assert "Ω holds the declared initial error" in c.claim
    assert "re-proved in exact rational arithmetic" in c.claim
    assert "circle of radius 0.5 m at 0.5 rad/s" in c.claim


def test_the_speed_margin_is_stated_physically(example_doc):
    c = build_content(example_doc, "DATE")
    k = example_doc["analyses"]["lmi"]["speed_margin"]
    # Hand arithmetic: ρ* = 0.5 m × 0.5 rad/s = 0.25 m/s, yaw rate 0.5 rad/s, w = 0.5 rad/s.
    assert f"×{k:.4g}" in c.margin
    assert f"planar speed ρ* ≤ {k * 0.25:.4g} m/s" in c.margin
    assert f"yaw rate ≤ {k * 0.5:.4g} rad/s" in c.margin
    assert f"circle at w ≤ {k * 0.5:.4g} rad/s" in c.margin


def test_speed_meaning_of_a_line_has_no_angular_rate():
    doc = {
        "reference": {"max_planar_speed": 0.3, "max_yaw_rate": 0.0},
        "spec": {"trajectory": {"type": "line", "velocity": ["0.3", "0"]}},
    }
    assert speed_meaning(doc, 2.0) == "planar speed ρ* ≤ 0.6 m/s"


def test_the_spec_of_a_version_1_result_is_its_json_text():
    spec = {"limits": {"wheel_torque": "20"}, "requirements": {"min_decay_rate": "0.5"}}
    for stored in (spec, json.dumps(spec)):  # schema_version 2, then 1
        doc = {"spec": stored}
        declared = DeclaredInput.from_dict(spec)
        assert spec_of(doc) == declared and wheel_limit(doc) == 20.0 and min_rate(doc) == 0.5
    empty = DeclaredInput.from_dict({})
    assert spec_of({"spec": "{not json"}) == empty and spec_of({}) == empty


def test_evidence_lists_every_analysis_with_the_paper_beside_the_corrected(example_doc):
    c = build_content(example_doc, "DATE")
    assert [r.key for r in c.evidence] == [
        "closed_form_paper",
        "closed_form_corrected",
        "lmi",
        "linearised",
        "simulation",
        "robust",  # skipped without a plant: box, and says so
    ]
    paper = c.evidence[0]
    assert (paper.sound, paper.result) == ("no", "informational")
    assert "not a bound" in paper.margin
    rows = {row[0]: row for row in c.comparison.rows}
    assert rows["Speed condition (23)"][1].endswith("n* = 0.559: fails")
    assert rows["Speed condition (23)"][2].endswith("ρ* = 0.25: holds")
    assert "γ3 = −44013: fails" in rows["Stability test"][1]
    assert rows["What it may conclude"][1].startswith("nothing: not a valid certificate")
    # The counterexample of docs/paper-errata.md#counterexample, plainly.
    assert "+19.53" in c.audit_note and "−147.2" in c.audit_note
    assert "What the paper gets wrong, § Proposition 8 certifies nothing" in c.audit_note
    assert "(−10000 here)" in c.audit_note


def test_a_certified_case_states_its_limits(example_doc):
    c = build_content(example_doc, "DATE")
    assert c.remedy_title == "Limits of the claim"
    assert any("local" in r.condition for r in c.remedies)
    assert any("0.207 1/s" in r.condition for r in c.remedies)  # the certified-vs-true gap


def test_a_torque_refutation_says_what_to_change(refuted_doc):
    c = build_content(refuted_doc, "DATE")
    assert c.verdict_label == "REFUTED" and c.exit_code == "1"
    assert c.remedy_title == "What would make it pass"
    first = c.remedies[0]
    assert first.refutes and first.condition.startswith("Simulation: wheel 3 exceeds")
    assert "at least 8.077 N m" in first.change
    assert "at t = 0" in first.change  # the peak is the gains acting on the initial error
    # A declared limit needs a certified torque bound over Ω (docs/verdicts.md#certified); the V2
    # region's bound exceeds 5 N m, so no sound analysis holds at any speed.
    assert c.margin.startswith("Speed margin: none")
    lmi_row = next(r for r in c.evidence if r.key == "lmi")
    assert lmi_row.result == "not run" and lmi_row.margin == "not run"


def _edited(doc: dict[str, Any], **records: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    for key, changes in records.items():
        out["analyses"][key].update(changes)
    return out


def test_a_slow_rate_refutation_bounds_the_requirement(example_doc):
    doc = _edited(
        example_doc,
        linearised={"status": "refuted", "reason": "rate 0.207 below the required 0.5"},
        lmi={
            "status": "not_certified",
            "reason": "certified rate 0.1094 below 0.5",
            "speed_margin": 0.0,
        },
    )
    doc["verdict"], doc["exit_code"] = "refuted", 1
    doc["spec"] = {**doc["spec"], "requirements": {"min_decay_rate": "0.5"}}
    c = build_content(doc, "DATE")
    lin = next(r for r in c.remedies if r.condition.startswith("Linearised"))
    assert lin.refutes and "true rate 0.207 1/s" in lin.change
    lmi = next(r for r in c.remedies if r.condition.startswith("LMI"))
    certified = example_doc["analyses"]["lmi"]["decay_rate"]
    assert lmi.change == f"Lower min_decay_rate to at most {certified:.4g} 1/s (certified here)."


def test_not_certified_names_the_closest_speed(example_doc):
    doc = _edited(
        example_doc,
        closed_form_corrected={
            "status": "not_certified",
            "speed_margin": 0.17,
            "reason": "pointwise test fails",
        },
        lmi={
            "status": "not_certified",
            "speed_margin": 0.0645,
            "decay_rate": None,
            "local_decay_rate": 0.0027,
            "reason": "no region holds the initial error",
        },
    )
    doc["verdict"], doc["exit_code"] = "not_certified", 3
    c = build_content(doc, "DATE")
    assert c.verdict_label == "NOT CERTIFIED"
    assert "Closest: the corrected closed form (V2) analysis would hold at ×0.17" in c.margin
    corrected = next(r for r in c.remedies if r.condition.startswith("Corrected"))
    assert "Run the trajectory at most ×0.17 as fast (planar speed ρ* ≤ 0.0425 m/s" in (
        corrected.change
    )
    lmi = next(r for r in c.remedies if r.condition.startswith("LMI"))
    assert "a local certificate exists (rate 0.0027 1/s)" in lmi.change


def test_header_is_a_reproducibility_stamp(example_doc):
    c = build_content(example_doc, "2025-01-02 03:04 UTC", "matplotlib 9")
    assert c.name == "paper-table1"
    assert c.input_path == "certificates/paper-table1/gains.yaml"
    assert c.sha256 == example_doc["input"]["sha256"] and len(c.sha256) == 64
    for name, version in example_doc["versions"].items():
        assert f"{name} {version}" in c.versions
    assert c.versions.endswith("; rendered with matplotlib 9")


def test_model_section_uses_the_exact_decimals_and_derived_constants(example_doc):
    c = build_content(example_doc, "DATE")
    values = {row[0]: row[2] for row in c.parameters.rows}
    assert values == {
        "M_p": "9.58",
        "I_p": "0.17",
        "Iφ": "0.52",
        "r": "0.03812",
        "L": "0.1877",
        "δ": "30",
    }
    derived = {row[0]: row[1] for row in c.derived.rows}
    # docs/paper-errata.md#table-1: a = 536.771 kg, d1 = 546.351 kg, d3 = 37.992 kg m².
    assert derived == {"a": "536.771", "d1": "546.351", "d3": "37.9922"}
    gains = {row[0]: row[1] for row in c.gains.rows}
    assert gains == {
        "K1": "diag(200, 200, 200)",
        "K2": "diag(200, 200, 100)",
        "R": "diag(200, 200, 30)",
    }
    case = {row[0]: row[1] for row in c.case.rows}
    assert case["initial error e(0) = (e1, e2)"] == "(−0.5, 0, −0.0708, 0, −0.25, −0.5)"
    assert case["wheel torque limit"] == "none declared"
    assert all(f.source for f in c.formulas)


def test_every_character_is_in_the_report_font(example_doc, refuted_doc, hostile_doc):
    # The PDF uses DejaVu Sans; a character it lacks would print as a missing glyph.
    import matplotlib
    from matplotlib.ft2font import FT2Font

    cmap = FT2Font(f"{matplotlib.get_data_path()}/fonts/ttf/DejaVuSans.ttf").get_charmap()
    for doc in (example_doc, refuted_doc, hostile_doc):
        text = json.dumps(build_content(doc, "DATE").to_data(), ensure_ascii=False)
        assert {ch for ch in text if ord(ch) not in cmap} == set()


def _with_limit(doc: dict[str, Any], limit: str) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    out["spec"]["limits"] = {"wheel_torque": limit}
    return out


def test_limits_say_whether_a_torque_limit_is_certified(example_doc):
    bound = max(example_doc["analyses"]["lmi"]["certified_peak_wheel_torque"])
    peak = max(example_doc["analyses"]["simulation"]["peak_wheel_torque"])
    roomy = build_content(_with_limit(example_doc, str(round(2 * bound))), "DATE")
    assert any(
        f"the LMI (common P) analysis bounds every |τ_i| over Ω by {bound:.4g} N m" in r.condition
        for r in roomy.remedies
    )
    # Between the simulated peak and the certified bound: nothing certifies the limit.
    tight = build_content(_with_limit(example_doc, str(round((peak + bound) / 2))), "DATE")
    line = next(r.condition for r in tight.remedies if "Wheel torque limit" in r.condition)
    assert "no certifying analysis bounds the torque within it" in line
    assert f"peak {peak:.4g} N m" in line and "cannot certify" in line
