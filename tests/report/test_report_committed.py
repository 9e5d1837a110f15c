"""The committed example reports are current.

``reports/paper-table1.{html,pdf}`` are rendered from ``reports/paper-table1.json``; the tests
re-render that JSON and compare normalised text (whitespace collapsed, date and renderer
versions blanked), not bytes.  A second test checks that the committed JSON is still what
``check`` and ``figure_data`` produce from ``certificates/paper-table1/gains.yaml`` today, and
that the committed certificate of that case claims what ``check`` certifies today: verdicts,
statuses and words exactly, numbers at the precision that has meaning for them
(``tests/compare.py``), timings and versions aside; a failure lists what changed.

When either fails after an intended change: ``python tools/regenerate.py``.
"""

from __future__ import annotations

import copy
import datetime as dt
import json
import re
from collections.abc import Iterator
from typing import Any

import pytest
from report_support import EXAMPLE, ROOT, normalise, parse_html, pdf_text, run_case

from compare import (
    ACROSS_RELEASES_IGNORED,
    RESULT_RULES,
    assert_same,
    certificate_claim,
    differences,
)
from omnicert.pipeline import ANALYSES
from omnicert.pipeline.figure_data import REPORT_SPEED_FACTORS
from omnicert.pipeline.output import analyses_of
from omnicert.pipeline.speed_grid import speed_grid
from omnicert.report import render_bytes

REGENERATE = "stale: run `python tools/regenerate.py` and commit reports/"
HTML = ROOT / "reports" / "paper-table1.html"
PDF = ROOT / "reports" / "paper-table1.pdf"


def test_committed_html_is_current(rendered):
    committed, committed_tags = parse_html(HTML.read_text(encoding="utf-8"))
    fresh, fresh_tags = parse_html(rendered("example", "html").decode("utf-8"))
    assert normalise(fresh) == normalise(committed), REGENERATE
    # Each of the 7 figures twice: the wide layout and the narrow one (a phone).
    assert fresh_tags.count("svg") == committed_tags.count("svg") == 2 * 7, REGENERATE


def test_committed_pdf_is_current(example_doc):
    committed, committed_pages = pdf_text(PDF.read_bytes())
    # Rendered with the committed PDF's own date: the font subset (and so the characters the
    # text extraction gives for a combining dot, q̇ → "qA" or "q@") depends on the page's text.
    stamp = re.search(r"date (\d{4}-\d{2}-\d{2} \d{2}:\d{2}) UTC", committed)
    assert stamp is not None, REGENERATE
    when = dt.datetime.strptime(stamp.group(1), "%Y-%m-%d %H:%M").replace(tzinfo=dt.UTC)
    fresh, fresh_pages = pdf_text(render_bytes(example_doc, "pdf", generated=when))
    assert fresh_pages == committed_pages, REGENERATE
    assert normalise(fresh) == normalise(committed), REGENERATE


# ---- the committed JSON against a fresh check ----------------------------------------------

#: The speed curves are re-computed at 5 of the base grid's 25 factors (each costs solves), and
#: at every factor figure_data adds past the base grid's end (pipeline.speed_grid).
SAMPLED_FACTORS = REPORT_SPEED_FACTORS[::6]
CERTIFICATE = ROOT / "certificates" / "paper-table1" / "certificate.json"


def _sampled(doc: dict[str, Any]) -> dict[str, Any]:
    """The document with its speed curves at :data:`SAMPLED_FACTORS` and the extension only."""
    out = copy.deepcopy(doc)
    fd = out["figure_data"]
    end = max(REPORT_SPEED_FACTORS)
    at = [fd["speed_factors"].index(k) for k in SAMPLED_FACTORS]
    at += [i for i, k in enumerate(fd["speed_factors"]) if k > end]
    fd["speed_factors"] = [fd["speed_factors"][i] for i in at]
    fd["speed_curves"] = {n: [c[i] for i in at] for n, c in fd["speed_curves"].items()}
    return out


def test_the_sampled_factors_span_the_grid():
    assert SAMPLED_FACTORS[0] == min(REPORT_SPEED_FACTORS) and 1.0 in SAMPLED_FACTORS
    assert SAMPLED_FACTORS[-1] == max(REPORT_SPEED_FACTORS)


@pytest.fixture(scope="module")
def fresh_doc(monkeypatch_module: pytest.MonkeyPatch) -> dict[str, Any]:
    monkeypatch_module.chdir(ROOT)  # the committed result names its input relative to the root
    doc = run_case(
        EXAMPLE.relative_to(ROOT),
        ANALYSES,
        SAMPLED_FACTORS,
    )
    # JSON as written and read back (tuples become lists), as the committed document was.
    return json.loads(json.dumps(doc))


@pytest.fixture(scope="module")
def monkeypatch_module() -> Iterator[pytest.MonkeyPatch]:
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@pytest.mark.slow  # a full check with report curves; test_speed_regression's paper_full is fast
def test_committed_json_is_what_check_gives_now(example_doc, fresh_doc):
    grid = speed_grid(analyses_of(example_doc["analyses"]), REPORT_SPEED_FACTORS)
    assert example_doc["figure_data"]["speed_factors"] == grid, REGENERATE
    assert_same(
        _sampled(example_doc),
        fresh_doc,
        what="reports/paper-table1.json",
        rules=RESULT_RULES,
        ignore=ACROSS_RELEASES_IGNORED,
    )


@pytest.mark.slow  # fresh_doc; tests/test_certificate.py proves the file in the default run
def test_committed_certificate_claims_what_check_certifies_now(fresh_doc):
    """The certificate's exact rationals differ between solver releases, so they are not
    compared; it must still prove (tests/test_certificate.py) and claim what ``check``
    certifies today, within tolerance."""
    claim = certificate_claim(json.loads(CERTIFICATE.read_text(encoding="utf-8")))
    lmi = fresh_doc["analyses"]["lmi"]
    now = {
        "method": lmi["method"],
        "input": fresh_doc["input"],
        "decay_rate": lmi["decay_rate"],
        "e23_bound": lmi["e23_bound"],
        "region_level": lmi["region_level"],
        "initial_error_inside": lmi["initial_error_inside"],
        # The claim's bound on |τ| holds for every wheel; the record states it per wheel.
        "torque_bound": max(lmi["certified_peak_wheel_torque"]),
    }
    assert_same({k: claim[k] for k in now}, now, what=str(CERTIFICATE.relative_to(ROOT)))


def test_the_comparison_names_what_changed(example_doc):
    """The guard's words, on a changed copy of the committed document."""
    doc = copy.deepcopy(example_doc)
    lmi = doc["analyses"]["lmi"]
    rate = lmi["decay_rate"]
    lmi["decay_rate"] = rate * 0.98  # 2 % less: beyond tolerance
    lmi["speed_margin"] *= 1.001  # 0.1 %: a solver's wobble
    lmi["status"] = "not_certified"
    doc["timings"] = {"lmi": 1e6}  # never compared
    doc["analyses"]["lmi"]["solver_seconds"] = -1.0
    assert differences(example_doc, doc) == [
        f"analyses.lmi.decay_rate: {rate:.6g} → {rate * 0.98:.6g} (rel 2 % > 1 %)",
        "analyses.lmi.status: 'certified' → 'not_certified'",
    ]
    noise = copy.deepcopy(example_doc)
    noise["figure_data"]["simulation"]["ct_torque"][-1][2] = 3.55e-15
    assert differences(example_doc, noise, rules=RESULT_RULES) == []
