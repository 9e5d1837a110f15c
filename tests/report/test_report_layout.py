"""Report layout: no word split in HTML tables, a footer that says how the report was made,
no PDF page holding only the closing note, Fig. 7 zoomed to the errors it shows, and sweep maps
with values on hover and as tables."""

from __future__ import annotations

import io
import json
import math
import re
from dataclasses import replace
from importlib import resources
from typing import Any

import numpy as np
import pytest
from report_support import EXAMPLE

import omnicert
from omnicert.cli import main
from omnicert.report import ORIGIN_KEY, ReportOrigin, made_by, render_bytes
from omnicert.report.content import build_content
from omnicert.report.figures import region_view, render_figures
from omnicert.report.html import keep_together
from omnicert.report.pdf import render_pdf
from omnicert.report.sweep import render_sweep_html

CHECK_NOTE = "Made by omnicert check"
SAVED_NOTE = "Re-rendered by omnicert report from a saved result, without solving again."


# ---- words are never split -----------------------------------------------------------------


def _rules(css: str) -> str:
    return re.sub(r"/\*.*?\*/", "", css, flags=re.S)


def test_no_css_rule_lets_a_table_split_words():
    css = resources.files("omnicert.report").joinpath("templates/report.css").read_text("utf-8")
    sweep = resources.files("omnicert.report").joinpath("templates/sweep.html.j2").read_text()
    for text in (_rules(css), _rules(sweep)):
        # `anywhere` shrinks table columns to one letter; break-all splits every word.
        assert "anywhere" not in text
        assert re.findall(r"([^{}]+)\{[^}]*word-break:\s*break-all", text) == ["\n.hash "]
        assert "overflow-wrap: break-word; word-break: normal" in text


def test_the_evidence_table_keeps_its_short_columns_whole(rendered):
    html = rendered("example", "html").decode("utf-8")
    assert '<td class="sound">yes</td>' in html and '<td class="mono hash">' in html
    assert '<colgroup><col class="analysis"><col><col><col class="margin"><col></colgroup>' in html


def test_bars_of_an_absolute_value_stay_on_one_line():
    # Unicode line breaking allows a break after "|": "|μ|" could end a line as "|".
    out = str(keep_together("largest |μ| = 0.07, |e23| ≤ b <b> a | b"))
    assert out == (
        'largest <span class="nw">|μ|</span> = 0.07, <span class="nw">|e23|</span> ≤ b '
        "&lt;b&gt; a | b"
    )


# ---- the footer says how the report was made -----------------------------------------------


@pytest.mark.parametrize(
    ("origin", "note"), [(ReportOrigin.CHECK, CHECK_NOTE), (ReportOrigin.SAVED_RESULT, SAVED_NOTE)]
)
def test_the_footer_says_how_the_report_was_made(example_doc, origin, note, fast_figures):
    doc = made_by(example_doc, origin)
    assert doc[ORIGIN_KEY] == origin.value
    content = build_content(doc, "2025-01-02 03:04 UTC")
    assert content.origin.startswith(note)
    footer = " ".join(render_bytes(doc, "html").decode("utf-8").split())
    assert f"<footer> <p>{note}" in footer
    other = SAVED_NOTE if origin is ReportOrigin.CHECK else CHECK_NOTE
    assert other not in footer


def test_a_document_that_does_not_say_claims_neither(example_doc):
    doc = {k: v for k, v in example_doc.items() if k != ORIGIN_KEY}
    origin = build_content(doc, "2025-01-02 03:04 UTC").origin
    assert "omnicert check" not in origin and "saved result" not in origin


def test_check_writes_check_and_report_writes_saved(tmp_path, fast_figures, capsys):
    html, saved, again = tmp_path / "r.html", tmp_path / "r.json", tmp_path / "again.html"
    args = ["check", str(EXAMPLE), "--analyses", "closed_form", "-q"]
    assert main([*args, "--report", str(html), "--output", str(saved)]) == 0
    footer = " ".join(html.read_text(encoding="utf-8").split())
    assert CHECK_NOTE in footer and "without solving again" not in footer
    assert ORIGIN_KEY not in json.loads(saved.read_text(encoding="utf-8"))  # not in the result
    assert main(["report", str(saved), "-o", str(again)]) == 0
    assert SAVED_NOTE in " ".join(again.read_text(encoding="utf-8").split())
    capsys.readouterr()


def test_check_result_report_says_check(tmp_path, fast_figures):
    result = omnicert.check(EXAMPLE, analyses=["closed_form"])
    result.report(tmp_path / "r.html")
    assert CHECK_NOTE in " ".join((tmp_path / "r.html").read_text(encoding="utf-8").split())


# ---- the PDF's closing note is never alone on its page -------------------------------------


def test_the_closing_note_never_sits_alone_on_the_last_page(example_doc):
    """Lengthen section 4 line by line until the PDF gains a page: what moves is the section.

    Found by bisection on the number of one-line warnings added (the page count grows with
    them), so the test follows the text wherever the report's content puts the page break.
    """
    import pypdf

    content = build_content(example_doc, "2025-01-02 03:04 UTC")

    def pages(n: int) -> list[str]:
        padded = replace(content, warnings=tuple(f"padding line {k}" for k in range(n)))
        reader = pypdf.PdfReader(io.BytesIO(render_pdf(padded, [])))
        return [page.extract_text() or "" for page in reader.pages]

    base = len(pages(0))
    lo, hi = 0, 64
    assert len(pages(hi)) > base
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if len(pages(mid)) > base else (mid, hi)
    last = pages(hi)[-1]
    assert content.remedy_title in last and "padding line 0" in last, last
    assert "Sound analyses may certify" in last


# ---- Fig. 7 shows the errors it draws ------------------------------------------------------


def test_a_far_larger_region_is_clipped_to_the_data_with_a_margin():
    theta = np.linspace(0, 2 * math.pi, 9)
    big = (list(100 * np.cos(theta)), list(100 * np.sin(theta)))
    data = [([0.0], [0.0]), ([-1.0, 1.0], [-0.5, 0.5])]
    assert region_view(data, big) == ((-1.3, 1.3), (-0.8, 0.8))  # 15 % of the span of 2
    small = (list(5 * np.cos(theta)), list(5 * np.sin(theta)))  # 10 wide: under 10 x 2
    assert region_view(data, small) is None
    assert region_view([([0.0], [0.0])], big) is None  # nothing to zoom to


def test_fig7_zooms_the_e1_panel_of_the_example_and_names_the_region_extent(
    example_doc, example_figures
):
    region = example_doc["figure_data"]["region"]
    P, c = np.array(region["P"]), float(region["level"])
    # The projection of {eᵀPe ≤ c} on coordinate i reaches sqrt(c (P⁻¹)ii) (Cauchy-Schwarz).
    reach = [math.sqrt(c * np.linalg.inv(P)[i, i]) for i in (0, 1)]
    e1 = np.array(example_doc["figure_data"]["simulation"]["e1"])
    assert min(reach) > 10 * np.ptp(e1[:, :2], axis=0).max()  # the case the zoom is for
    caption = {f.key: f for f in example_figures}["region"].caption
    assert f"|e1x| ≤ {reach[0]:.3g} m, |e1y| ≤ {reach[1]:.3g} m" in caption
    assert "(e1φ, e2φ): the shadow" not in caption  # that panel shows Ω whole


def test_without_a_simulation_fig7_zooms_to_the_initial_error(example_doc):
    doc = dict(example_doc)
    doc["figure_data"] = dict(doc["figure_data"], simulation=None)
    caption = {f.key: f for f in render_figures(doc)}["region"].caption
    assert "Zoomed to the initial error" in caption and "simulated" not in caption


# ---- sweep maps: values on hover and as tables ---------------------------------------------


def _sweep() -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """A 3 x 2 grid with hand-set verdicts and rates."""
    xs, ys = ["0.5", "1", "1.5"], ["1", "2"]
    meta = {
        "name": "grid",
        "metric": "verdict",
        "input": {"path": "g.yaml", "sha256": "0"},
        "axes": [
            {"path": "gains.K2*", "values": xs, "values_text": "0.5:1.5:3"},
            {"path": "trajectory.angular_rate", "values": ys, "values_text": "1,2"},
        ],
        "points": 6,
    }
    verdicts = {("0.5", "2"): "refuted", ("1", "2"): "not_certified"}
    rows = []
    for n, (x, y) in enumerate((x, y) for x in xs for y in ys):
        rows.append(
            {
                "point": n,
                "gains.K2*_exact": x,
                "trajectory.angular_rate_exact": y,
                "verdict": verdicts.get((x, y), "certified"),
                "linearised_decay_rate": float(x) / float(y),
            }
        )
    return meta, rows


def test_every_map_cell_has_its_value_on_hover():
    meta, rows = _sweep()
    html = render_sweep_html(meta, rows)
    titles = re.findall(r'<g id="[^"]*-cell\d+" pointer-events="all"><title>([^<]*)</title>', html)
    assert len(titles) == 2 * 6  # the verdict map and the linearised-rate map, 6 cells each
    assert "gains.K2* = 0.5, trajectory.angular_rate = 2: verdict refuted" in titles
    assert "gains.K2* = 1, trajectory.angular_rate = 2: verdict not certified" in titles
    assert (
        "gains.K2* = 1.5, trajectory.angular_rate = 1: linearised (true) decay rate 1.5 1/s"
        in titles
    )


def test_every_map_has_a_table_of_its_values():
    meta, rows = _sweep()
    html = render_sweep_html(meta, rows)
    tables = re.findall(r'<details class="values">.*?</details>', html, flags=re.S)
    assert len(tables) == 2
    verdict_rows = re.findall(r"<tr><th scope=\"row\">(.*?)</th>(.*?)</tr>", tables[0])
    cells = [(y, re.findall(r"<td>(.*?)</td>", tds)) for y, tds in verdict_rows]
    # Top to bottom as in the map: the largest angular rate first.
    assert cells == [
        ("2", ["refuted", "not certified", "certified"]),
        ("1", ["certified", "certified", "certified"]),
    ]
    rate_rows = re.findall(r"<tr><th scope=\"row\">(.*?)</th>(.*?)</tr>", tables[1])
    assert re.findall(r"<td>(.*?)</td>", rate_rows[0][1]) == ["0.25", "0.5", "0.75"]


def test_a_sweep_in_progress_marks_the_points_not_computed():
    meta, rows = _sweep()
    html = render_sweep_html(meta, rows[:3])  # half the grid computed so far
    tables = re.findall(r'<details class="values">.*?</details>', html, flags=re.S)
    assert re.findall(r"<td>(.*?)</td>", tables[0]).count("not computed") == 3
