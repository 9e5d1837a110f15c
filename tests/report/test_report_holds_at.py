"""What the reports say beside each certified number: the weak qualifiers, the method that proved
the LMI claim, what a speed margin holds at (``speed_margin_at``), and a truth bar drawn as far
as the certificates beside it.  Hand-made records and documents, edited from the committed
example; nothing here solves, except one closed-form check for the figure data's grid."""

from __future__ import annotations

import copy
import re
from typing import Any

import pytest
from report_support import GENERATED, parse_html, pdf_text, variant_file

from omnicert.analyses.records import LmiRecord
from omnicert.input.load import load_spec
from omnicert.pipeline import check
from omnicert.pipeline.figure_data import REPORT_SPEED_FACTORS, figure_data
from omnicert.pipeline.output import analyses_of
from omnicert.pipeline.speed_grid import CAP, REACH, largest_sound_margin, speed_grid
from omnicert.report import render_bytes
from omnicert.report.content import (
    analysis_label,
    build_content,
    certificate_method,
    speed_margin_phrase,
)
from omnicert.report.figures import bar_rows, render_figures

# ---- the speed margin's phrase -------------------------------------------------------------


def _at(**changes: Any) -> dict[str, Any]:
    at: dict[str, Any] = {
        "factors": [1.0, 16.77],
        "rate": 1e-6,
        "rate_required": 0.0,
        "region": "local",
        "initial_error_inside": None,
        "torque_bound": None,
        "torque_limit": None,
        "min_region": None,
    }
    return at | changes


def _margin(k: float, at: dict[str, Any] | None, **record: Any) -> dict[str, Any]:
    return {"sound": True, "status": "certified", "speed_margin": k, "speed_margin_at": at} | record


@pytest.mark.parametrize(
    ("record", "phrase"),
    [
        (  # requirement 0, local, no torque limit (the user's first example)
            _margin(16.77, _at()),
            "×16.77 at α ≥ 1e−6 1/s (the requirement: α > 0), local, no torque limit declared",
        ),
        (  # requirement 0.1, a region holding the initial error, a torque limit
            _margin(
                2.56,
                _at(
                    factors=[1.0, 2.56],
                    rate=0.1,
                    rate_required=0.1,
                    region="region",
                    initial_error_inside=True,
                    torque_bound=19.87,
                    torque_limit=20.0,
                ),
            ),
            "×2.56 at α ≥ 0.1 1/s on a region holding the initial error, torque ≤ 19.87 N m "
            "(limit 20 N m)",
        ),
        (  # requirement 0.1 proved above it, local, a torque limit
            _margin(
                3.0,
                _at(
                    factors=[1, 3], rate=0.25, rate_required=0.1, torque_bound=12.5, torque_limit=20
                ),
            ),
            "×3 at α ≥ 0.25 1/s (the requirement: α ≥ 0.1 1/s), local, torque ≤ 12.5 N m "
            "(limit 20 N m)",
        ),
        (  # requirement 0, a region of min_region, no initial state, no limit
            _margin(5.0, _at(factors=[1, 5], rate=0.02, region="region", min_region=0.01)),
            "×5 at α ≥ 0.02 1/s (the requirement: α > 0) on a region holding every "
            "‖e1‖ ≤ 0.01 m (e2 = 0), no torque limit declared",
        ),
        (  # a region of positive size, no initial error, no min_region
            _margin(4.0, _at(factors=[1, 4], rate=0.02, region="region")),
            "×4 at α ≥ 0.02 1/s (the requirement: α > 0) on a region of positive size, "
            "no torque limit declared",
        ),
        (  # the claim fails at the declared speed: [0, K]
            _margin(
                0.4,
                _at(
                    factors=[0, 0.4],
                    rate=0.1,
                    rate_required=0.1,
                    torque_bound=18.0,
                    torque_limit=20.0,
                ),
                status="not_certified",
            ),
            "×0.4 (fails at the declared speed; holds at every factor from 0 to 0.4) at "
            "α ≥ 0.1 1/s, local, torque ≤ 18 N m (limit 20 N m)",
        ),
        (  # the search's cap
            _margin(100.0, _at(factors=[1, 100]), speed_margin_capped=True),
            "≥ ×100 (search cap) at α ≥ 1e−6 1/s (the requirement: α > 0), local, "
            "no torque limit declared",
        ),
        (  # a null margin with its reason
            {
                "sound": True,
                "status": "certified",
                "speed_margin": None,
                "speed_margin_at": None,
                "speed_margin_reason": "a plant: box is declared, which nominal analyses do not "
                "cover",
            },
            "none: a plant: box is declared, which nominal analyses do not cover",
        ),
        (  # a null margin without a reason
            {"sound": True, "status": "certified", "speed_margin": None},
            "n/a",
        ),
        (  # a margin of 0: nothing is covered
            _margin(0.0, None, status="not_certified"),
            "×0: holds at no speed factor tried",
        ),
        (  # a legacy record: no speed_margin_at at all
            {"sound": True, "status": "certified", "speed_margin": 16.77},
            "×16.77 (its rate, region and torque bound are not recorded in this result)",
        ),
        (  # a legacy record at the cap
            {
                "sound": True,
                "status": "certified",
                "speed_margin": 100.0,
                "speed_margin_capped": True,
            },
            "≥ ×100 (search cap; its rate, region and torque bound are not recorded in this "
            "result)",
        ),
    ],
)
def test_the_speed_margin_says_what_it_holds_at(record, phrase):
    assert speed_margin_phrase(LmiRecord.from_dict(record)) == phrase


# ---- the verdict box and the evidence of hand-made documents ------------------------------


#: The example's LMI numbers the texts below are checked against, set explicitly so that the
#: tests do not follow the committed result when it is regenerated.
EXAMPLE_LMI = {
    "method": "common",
    "speed_margin": 16.77,
    "speed_margin_capped": False,
    "decay_rate": 0.1084,
    "local_decay_rate": 0.2068,
    "certified_peak_wheel_torque": [304.9, 304.9, 304.9],
    "initial_error_inside": True,
    "qualifiers": [],
}


def _legacy(example_doc: dict[str, Any]) -> dict[str, Any]:
    """The example as an older result: no speed_margin_at, certificate_method or reason keys."""
    doc = copy.deepcopy(example_doc)
    doc["qualifiers"] = []
    for key in ("closed_form_corrected", "lmi"):
        for name in ("speed_margin_at", "speed_margin_reason", "certificate_method"):
            doc["analyses"][key].pop(name, None)
    doc["analyses"]["closed_form_corrected"].update(speed_margin=3.397, qualifiers=[])
    doc["analyses"]["lmi"].update(EXAMPLE_LMI)
    return doc


def _doc(example_doc: dict[str, Any], **lmi: Any) -> dict[str, Any]:
    doc = _legacy(example_doc)
    doc["analyses"]["lmi"].update(lmi)
    return doc


def test_the_verdict_box_states_what_the_margin_holds_at(example_doc):
    doc = _doc(example_doc, speed_margin_at=_at())
    c = build_content(doc, "DATE")
    phrase = "×16.77 at α ≥ 1e−6 1/s (the requirement: α > 0), local, no torque limit declared"
    assert c.margin.startswith(f"Speed margin (LMI (common P)): {phrase}. Proved at every speed ")
    assert f"planar speed ρ* ≤ {16.77 * 0.25:.4g} m/s" in c.margin
    assert "local: for errors close enough to the reference" in c.margin
    assert "the claim also holds" not in c.margin  # the old wording claimed the rate and Ω
    lmi_row = next(r for r in c.evidence if r.key == "lmi")
    assert lmi_row.margin.startswith(f"speed {phrase}; α = 0.1084 1/s on Ω, which holds the")
    assert "local α = 0.2068 1/s" in lmi_row.margin and "at the declared speed" in lmi_row.margin
    assert "every |τ_i| ≤ 304.9 N m over Ω, at the declared speed" in lmi_row.margin
    assert any(f"holds up to {phrase}" in r.condition for r in c.remedies)


def test_a_legacy_result_claims_only_the_margin(example_doc):
    c = build_content(_legacy(example_doc), "DATE")
    assert c.margin.startswith(
        "Speed margin (LMI (common P)): ×16.77. The analysis also holds with the trajectory run "
        "up to 16.77 times as fast"
    )
    assert "at which rate, on which region and with which torque bound is not recorded" in (
        c.margin
    )
    assert "the claim also holds" not in c.margin


def test_a_null_margin_shows_its_reason(example_doc):
    why = "a plant: box is declared, which nominal analyses do not cover"
    doc = _doc(example_doc, speed_margin=None, speed_margin_at=None, speed_margin_reason=why)
    doc["analyses"]["closed_form_corrected"].update(
        speed_margin=None, speed_margin_at=None, speed_margin_reason=why
    )
    c = build_content(doc, "DATE")
    assert c.margin == f"Speed margin (LMI (common P)): none computed: {why}."
    rows = {r.key: r for r in c.evidence}
    assert rows["lmi"].margin.startswith(f"speed margin none: {why}; α = 0.1084 1/s")
    assert rows["closed_form_corrected"].margin.startswith(f"speed margin none: {why}")
    # Not certified either: the box says why no margin was computed.
    doc["verdict"], doc["exit_code"] = "not_certified", 3
    for key in ("lmi", "closed_form_corrected"):
        doc["analyses"][key]["status"] = "not_certified"
    c = build_content(doc, "DATE")
    assert c.margin == (
        f"Speed margin: none computed (Corrected closed form (V2): {why}; LMI (common P): {why})."
    )


def test_a_torque_limited_certificate_says_its_bound_and_where(example_doc):
    doc = _doc(
        example_doc,
        certified_peak_wheel_torque=[19.87, 19.87, 19.87],
        speed_margin=2.56,
        speed_margin_at=_at(
            factors=[1, 2.56],
            rate=0.1,
            rate_required=0.1,
            region="region",
            initial_error_inside=True,
            torque_bound=19.87,
            torque_limit=20.0,
        ),
    )
    doc["analyses"]["closed_form_corrected"]["speed_margin"] = 1.2  # below the LMI's
    doc["spec"] = {**doc["spec"], "limits": {"wheel_torque": "20"}}
    c = build_content(doc, "DATE")
    assert (
        "Its torque bound: every |τ_i| ≤ 19.87 N m over Ω, at the declared speed (limit 20 N m)"
        in (c.claim)
    )
    assert "×2.56 at α ≥ 0.1 1/s on a region holding the initial error, torque ≤ 19.87 N m " in (
        c.margin
    )
    assert any(
        "bounds every |τ_i| over Ω by 19.87 N m, at the declared speed" in r.condition
        for r in c.remedies
    )


# ---- the method that proved it -------------------------------------------------------------


def _periodic(example_doc: dict[str, Any], **lmi: Any) -> dict[str, Any]:
    reason = "periodic P(t) on 128 intervals proved exactly: local rate 0.1459 1/s"
    return _doc(example_doc, method="periodic", reason=reason, **lmi)


def test_a_periodic_certificate_is_named_periodic(example_doc):
    c = build_content(_periodic(example_doc), "DATE")
    assert "Proved by the LMI (periodic P(t)) analysis" in c.claim
    assert "(common P)" not in c.claim and "(common P)" not in c.margin
    assert "Ω(t) = {eᵀP(t)e ≤ 1} at the declared speed" in c.claim
    assert c.margin.startswith("Speed margin (LMI (periodic P(t))): ")
    row = next(r for r in c.evidence if r.key == "lmi")
    assert row.analysis == "LMI (periodic P(t))" and "P(t)" in row.method


@pytest.mark.parametrize(
    ("record", "method"),
    [
        # certificate_method (the verdict's method) wins over method (the best local rate's)
        ({"certificate_method": "periodic", "method": "common"}, "periodic"),
        ({"certificate_method": "common", "method": "periodic"}, "common"),
        ({"method": "periodic"}, "periodic"),
        ({"reason": "periodic P(t) on 64 intervals proved exactly"}, "periodic"),
        ({"reason": "common P proved exactly: rate 0.1 1/s"}, "common"),
        ({}, None),
    ],
)
def test_certificate_method_prefers_the_certificate_key(record, method):
    (lmi,) = analyses_of({"lmi": record})
    assert certificate_method(lmi) == method
    label = {"periodic": "LMI (periodic P(t))", "common": "LMI (common P)", None: "LMI"}[method]
    assert analysis_label("lmi", lmi) == label


def test_the_certificate_key_names_the_method_in_the_report(example_doc):
    doc = _doc(example_doc, method="periodic", certificate_method="common")
    assert "Proved by the LMI (common P) analysis" in build_content(doc, "DATE").claim


# ---- qualifiers ----------------------------------------------------------------------------

QUALIFIERS = ["weak: region |e23| ≤ 1.4e-05 rad/s", "weak: region holds ‖e1‖ ≤ 1.8e-06 m only"]


def _weak(example_doc: dict[str, Any]) -> dict[str, Any]:
    doc = _periodic(example_doc, qualifiers=list(QUALIFIERS))
    doc["qualifiers"] = [f"lmi: {q}" for q in QUALIFIERS]
    return doc


def test_qualifiers_are_in_the_content_beside_the_verdict_and_in_their_row(example_doc):
    c = build_content(_weak(example_doc), "DATE")
    assert c.qualifiers == tuple(f"LMI (periodic P(t)): {q}" for q in QUALIFIERS)
    rows = {r.key: r for r in c.evidence}
    assert rows["lmi"].qualifiers == tuple(QUALIFIERS)
    assert rows["closed_form_corrected"].qualifiers == ()
    # A document without the top-level key: the records' qualifiers, named by their analysis.
    doc = _weak(example_doc)
    del doc["qualifiers"]
    assert build_content(doc, "DATE").qualifiers == c.qualifiers


def _verdict_box(html: str) -> str:
    match = re.search(
        r'<section class="verdict[^"]*" aria-label="verdict">(.*?)</section>', html, re.S
    )
    assert match is not None
    return parse_html(match.group(1))[0]


def _evidence_row(html: str, name: str) -> str:
    for row in re.findall(r"<tr class=\"status-[^\"]+\">(.*?)</tr>", html, re.S):
        text = parse_html(row)[0]
        if name in text:
            return text
    raise AssertionError(f"no evidence row {name!r}")


def test_qualifiers_are_shown_in_the_html_verdict_box_and_evidence_row(example_doc, fast_figures):
    html = render_bytes(_weak(example_doc), "html", generated=GENERATED).decode("utf-8")
    box = " ".join(_verdict_box(html).split())
    assert "Weak certificate" in box
    for q in QUALIFIERS:
        assert f"LMI (periodic P(t)): {q}" in box
        assert q in " ".join(_evidence_row(html, "LMI (periodic P(t))").split())
    # Without qualifiers, nothing is added.
    plain = render_bytes(_legacy(example_doc), "html", generated=GENERATED).decode("utf-8")
    assert "Weak certificate" not in _verdict_box(plain)


def test_qualifiers_are_in_the_pdf_text_beside_the_verdict(example_doc, fast_figures):
    text, _pages = pdf_text(render_bytes(_weak(example_doc), "pdf", generated=GENERATED))
    flat = " ".join(text.split())
    first = flat.index("Weak certificate")
    assert first < flat.index("1. Evidence")  # in the verdict box, before the evidence
    for q in QUALIFIERS:
        assert f"LMI (periodic P(t)): {q}" in flat
        assert flat.count(q) >= 2  # the box and the LMI's evidence row


def test_the_qualifier_box_typesets_without_warnings(example_doc, example_figures):
    from omnicert.report.pdf import render_pdf

    render_pdf(build_content(_weak(example_doc), "date"), example_figures, strict=True)


# ---- the truth bar reaches as far as the certificates --------------------------------------


def test_the_grid_extends_past_the_largest_sound_margin():
    base = list(REPORT_SPEED_FACTORS)
    records = {
        "closed_form_paper": {"sound": False, "status": "informational", "speed_margin": 90.0},
        "closed_form_corrected": {
            "sound": True,
            "status": "certified",
            "speed_margin": 3.4,
            "pointwise_speed_margin": 3.4,
            "eq23_speed_margin": 1.9,
        },
        "lmi": {"sound": True, "status": "certified", "speed_margin": 16.77},
        "robust": {"sound": True, "status": "skipped", "speed_margin": 80.0},
    }
    # The unsound and the skipped do not count.
    assert largest_sound_margin(analyses_of(records)) == 16.77
    grid = speed_grid(analyses_of(records), base)
    assert grid[: len(base)] == base and grid == sorted(grid)
    assert grid[-1] >= REACH * 16.77 and grid[-2] < REACH * 16.77  # just past it, on the step
    assert grid[len(base) :] == [12.115277, 14.677993, 17.782794, 21.544347]
    assert speed_grid(analyses_of(copy.deepcopy(records)), base) == grid  # of the records alone
    # A margin at the search's cap: the grid ends at the cap, exactly.
    capped = speed_grid(
        analyses_of({"lmi": {"sound": True, "status": "certified", "speed_margin": 100.0}}), base
    )
    assert capped[-1] == CAP and max(capped) == CAP and len(capped) == len(base) + 12
    # Margins inside the base grid, or none: the base unchanged.
    inside = analyses_of({"lmi": {"sound": True, "status": "certified", "speed_margin": 5}})
    assert speed_grid(inside, base) == base
    assert speed_grid((), base) == base


def _truth_doc(example_doc: dict[str, Any], factors: list[float]) -> dict[str, Any]:
    """The example (as :func:`_legacy`) with speed curves on ``factors``: stable everywhere."""
    doc = _legacy(example_doc)
    fd = doc["figure_data"]
    fd["speed_factors"] = factors
    fd["speed_curves"] = {
        "linearised_decay_rate": [0.2 / (1 + k) for k in factors],
        "lmi_local_decay_rate": [0.19 / (1 + k) for k in factors],
    }
    return doc


def test_the_truth_bar_is_never_shorter_than_a_certificate_it_outreaches(example_doc):
    lmi = EXAMPLE_LMI["speed_margin"]  # ×16.77
    grid = speed_grid(analyses_of(_legacy(example_doc)["analyses"]), REPORT_SPEED_FACTORS)
    doc = _truth_doc(example_doc, grid)
    rows = bar_rows(doc)
    _name, truth, kind, open_ended = rows[-1]
    assert kind == "truth" and truth is not None
    sound = [k for _n, k, kind_, _o in rows if kind_ == "sound" and k is not None]
    assert max(sound) == lmi and truth >= max(sound)
    assert truth >= REACH * lmi and open_ended  # stable to the grid's end, past the margin
    figure = next(f for f in render_figures(doc) if f.key == "speed_margins")
    assert "grid ends at" not in figure.caption
    assert f"k = {truth:.4g}" in figure.caption


def test_the_truth_bar_shorter_than_the_certificate_only_when_the_truth_is(example_doc):
    # Unstable from k = 12.1 on: the truth really is shorter than the grid, and is drawn so.
    factors = speed_grid(analyses_of(_legacy(example_doc)["analyses"]), REPORT_SPEED_FACTORS)
    doc = _truth_doc(example_doc, factors)
    rates = doc["figure_data"]["speed_curves"]["linearised_decay_rate"]
    doc["figure_data"]["speed_curves"]["linearised_decay_rate"] = [
        r if k < 12 else -0.01 for k, r in zip(factors, rates, strict=True)
    ]
    _name, truth, _kind, open_ended = bar_rows(doc)[-1]
    assert truth == 10.0 and not open_ended


def test_an_old_short_grid_says_the_truth_was_cut_short(example_doc):
    # A result saved before the grid was extended: 0.1 to 10, the truth stable to its end.
    doc = _truth_doc(example_doc, list(REPORT_SPEED_FACTORS))
    figure = next(f for f in render_figures(doc) if f.key == "speed_margins")
    assert "This result's grid ends at k = 10, below the largest sound margin ×16.77" in (
        figure.caption
    )
    assert "LMI (common P) ×16.77" in figure.caption


def test_figure_data_extends_the_grid_of_a_fast_certificate(tmp_path):
    # The closed forms alone (no curves to solve): at w = 0.1 rad/s the corrected pointwise
    # test holds to about ×17, so the grid must reach 1.25 times that.
    path = variant_file(tmp_path, "slow-circle")
    path.write_text(
        path.read_text(encoding="utf-8").replace("angular_rate: 0.5", "angular_rate: 0.1", 1),
        encoding="utf-8",
    )
    result = check(load_spec(path), ("closed_form",))
    margin = result.to_dict()["analyses"]["closed_form_corrected"]["speed_margin"]
    assert margin > 10
    data = figure_data(result)
    assert data["speed_factors"][: len(REPORT_SPEED_FACTORS)] == list(REPORT_SPEED_FACTORS)
    assert data["speed_factors"][-1] >= min(CAP, REACH * margin)
    assert data["speed_curves"]["linearised_decay_rate"] is None  # not run
    assert data["speed_factors"] == speed_grid(result.analyses, REPORT_SPEED_FACTORS)
