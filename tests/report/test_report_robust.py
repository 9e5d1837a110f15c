"""The robust section of a report (``plant:``): the committed example reports/paper-payload.

The committed HTML is what its committed JSON renders to today, it holds the robust figure (the
certified envelope over the simulated ones) and the "Plant box" table, and the envelope lies
above every simulated ‖e1,xy‖ and decays to the invariant ellipsoids' bound (the claimed bound,
the tube's, is below it: the tube holds in steady state).  A report of a spec without
``plant:`` has no robust figure (the seven figures of every report).
"""

from __future__ import annotations

import itertools
import json

import pytest
from report_support import ROOT, normalise, parse_html

from omnicert.report import ReportOrigin, made_by, read_result, render_bytes
from omnicert.report.figures import FIGURE_KEYS

JSON = ROOT / "reports" / "paper-payload.json"
HTML = ROOT / "reports" / "paper-payload.html"
GENERATED_NOTE = "stale: run `python tools/regenerate.py` and commit reports/"


def _doc() -> dict:
    return made_by(read_result(JSON), ReportOrigin.SAVED_RESULT)


def test_the_committed_payload_report_is_current_and_has_the_robust_section() -> None:
    committed, tags = parse_html(HTML.read_text(encoding="utf-8"))
    fresh, fresh_tags = parse_html(render_bytes(_doc(), "html").decode("utf-8"))
    assert normalise(fresh) == normalise(committed), GENERATED_NOTE
    # Each figure (the robust envelope included) twice: the wide and the narrow layout.
    assert tags.count("svg") == fresh_tags.count("svg") == 2 * (len(FIGURE_KEYS) + 1)
    assert "Certified and simulated tracking error over the plant: box" in committed
    assert "Plant box (robust analysis" in committed
    assert "[9.58, 14.58]" in committed


def test_the_certified_envelope_lies_above_every_simulated_error() -> None:
    result = json.loads(JSON.read_text(encoding="utf-8"))
    series = result["figure_data"]["robust"]
    t_sim, t_cert, cert = series["t"], series["t_certified"], series["certified"]
    ultimate = series["ultimate"]
    bound = result["analyses"]["robust"]["ultimate_bound"]
    assert ultimate == pytest.approx(bound["position_error"], rel=1e-6)  # figure data: 7 digits
    # The certified envelope is the invariant ellipsoids' transient (the tube's bound holds in
    # steady state, entered at a time no proof gives): non-increasing, ending within 5 % of the
    # ellipsoids' own ultimate bound, which is above the claimed (tube) bound.
    ellipsoids = bound["ellipsoid_position_error"]
    assert all(b <= a * (1 + 1e-6) for a, b in itertools.pairwise(cert))
    assert ultimate <= ellipsoids
    assert ellipsoids * (1 - 1e-6) <= cert[-1] <= 1.05 * ellipsoids  # 7 digits of figure data
    # Above every simulated robot at every simulated time: the envelope is non-increasing, so
    # its value at the last grid time ≤ t is at least its value at t.
    for corner in [*series["corners"], series["samples_max"]]:
        for t, e in zip(t_sim, corner, strict=True):
            j = max(i for i, s in enumerate(t_cert) if s <= t + 1e-9) if t >= t_cert[0] else 0
            upper = cert[j]
            assert e <= upper * (1 + 1e-6), (t, e, upper)


def test_a_report_without_plant_has_no_robust_figure(example_figures: tuple) -> None:
    keys = [f.key for f in example_figures]
    assert keys == list(FIGURE_KEYS)
    assert "robust" not in keys
