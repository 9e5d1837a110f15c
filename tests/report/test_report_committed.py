"""The committed example reports are current.

``reports/paper-table1.{html,pdf}`` are rendered from ``reports/paper-table1.json``; the tests
re-render that JSON and compare normalised text (whitespace collapsed, date and renderer
versions blanked), not bytes.  A second test checks that the committed JSON is still what
``check`` and ``figure_data`` produce from ``certificates/paper-table1/gains.yaml`` today, for
its verdict and key numbers (to 3 significant digits), so that neither goes stale silently.

When either fails after an intended change: ``python tests/report/regenerate.py``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest
from report_support import EXAMPLE, ROOT, normalise, parse_html, pdf_text, run_case

from omnicert.pipeline import REPORT_SPEED_FACTORS

REGENERATE = "stale: run `python tests/report/regenerate.py` and commit reports/"
HTML = ROOT / "reports" / "paper-table1.html"
PDF = ROOT / "reports" / "paper-table1.pdf"


def test_committed_html_is_current(rendered):
    committed, committed_tags = parse_html(HTML.read_text(encoding="utf-8"))
    fresh, fresh_tags = parse_html(rendered("example", "html").decode("utf-8"))
    assert normalise(fresh) == normalise(committed), REGENERATE
    assert fresh_tags.count("svg") == committed_tags.count("svg") == 7, REGENERATE


def test_committed_pdf_is_current(rendered):
    committed, committed_pages = pdf_text(PDF.read_bytes())
    fresh, fresh_pages = pdf_text(rendered("example", "pdf"))
    assert fresh_pages == committed_pages, REGENERATE
    assert normalise(fresh) == normalise(committed), REGENERATE


# ---- the committed JSON against a fresh check ----------------------------------------------

#: Numbers of the records that the report shows, per analysis.
KEY_NUMBERS = {
    "closed_form_paper": (
        "eq23_bound",
        "gamma1",
        "gamma2",
        "gamma3",
        "eq23_speed_margin",
        "gamma3_speed_margin",
    ),
    "closed_form_corrected": (
        "eq23_bound",
        "pointwise_margin",
        "epsilon",
        "decay_rate",
        "region_level",
        "speed_margin",
        "v2_gamma1",
        "v2_gamma2",
    ),
    "lmi": (
        "local_decay_rate",
        "decay_rate",
        "speed_margin",
        "region_level",
        "e23_bound",
        "certified_peak_wheel_torque",
    ),
    "linearised": ("decay_rate",),
    "simulation": ("final_error", "peak_wheel_torque", "peak_wheel", "settling_time"),
}


def _round(x: Any, sig: int = 3) -> Any:
    if isinstance(x, list):
        return [_round(v, sig) for v in x]
    if isinstance(x, bool) or not isinstance(x, int | float) or x == 0 or not math.isfinite(x):
        return x
    return round(x, sig - 1 - math.floor(math.log10(abs(x))))


def _summary(doc: dict[str, Any]) -> Iterator[tuple[str, Any]]:
    yield "verdict", (doc["verdict"], doc["exit_code"])
    yield "input", doc["input"]
    yield "model", _round(list(doc["model"].values()), 6)
    yield "reference", _round([v for k, v in doc["reference"].items() if k != "description"])
    for key, names in KEY_NUMBERS.items():
        record = doc["analyses"][key]
        yield f"{key}.status", record["status"]
        for name in names:
            yield f"{key}.{name}", _round(record.get(name))
    fd = doc["figure_data"]
    at = [fd["speed_factors"].index(k) for k in SAMPLED_FACTORS]
    for name, curve in fd["speed_curves"].items():
        yield f"figure_data.{name}", _round([curve[i] for i in at])
    sim = fd["simulation"]
    yield "figure_data.simulation.samples", len(sim["t"])
    for name in ("t", "e1", "e2", "torque", "ct_torque"):
        yield f"figure_data.simulation.{name}[0,-1]", _round([sim[name][0], sim[name][-1]])
    yield (
        "figure_data.region",
        _round([fd["region"]["level"], fd["region"]["e23_bound"], fd["region"]["initial_error"]]),
    )


#: The speed curves are re-computed at 5 of the grid's 25 factors (each costs solves).
SAMPLED_FACTORS = REPORT_SPEED_FACTORS[::6]


def test_the_sampled_factors_span_the_grid():
    assert SAMPLED_FACTORS[0] == min(REPORT_SPEED_FACTORS) and 1.0 in SAMPLED_FACTORS
    assert SAMPLED_FACTORS[-1] == max(REPORT_SPEED_FACTORS)


@pytest.fixture(scope="module")
def fresh_doc(monkeypatch_module: pytest.MonkeyPatch) -> dict[str, Any]:
    monkeypatch_module.chdir(ROOT)  # the committed result names its input relative to the root
    doc = run_case(
        EXAMPLE.relative_to(ROOT),
        ("closed_form", "linearised", "lmi", "simulation"),
        SAMPLED_FACTORS,
    )
    # The grid itself must be the committed one.
    doc["figure_data"] = dict(doc["figure_data"], speed_factors=list(REPORT_SPEED_FACTORS))
    curves = doc["figure_data"]["speed_curves"]
    for name, curve in curves.items():
        full: list[float | None] = [None] * len(REPORT_SPEED_FACTORS)
        for k, v in zip(SAMPLED_FACTORS, curve, strict=True):
            full[REPORT_SPEED_FACTORS.index(k)] = v
        curves[name] = full
    return doc


@pytest.fixture(scope="module")
def monkeypatch_module() -> Iterator[pytest.MonkeyPatch]:
    with pytest.MonkeyPatch.context() as mp:
        yield mp


def test_committed_json_is_what_check_gives_now(example_doc, fresh_doc):
    assert example_doc["figure_data"]["speed_factors"] == list(REPORT_SPEED_FACTORS), REGENERATE
    committed, fresh = dict(_summary(example_doc)), dict(_summary(fresh_doc))
    stale = {k: (committed[k], fresh[k]) for k in committed if committed[k] != fresh[k]}
    assert stale == {}, REGENERATE
