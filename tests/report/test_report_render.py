"""Rendering both formats: the example (from its committed result), a refuted case, a hostile
name; what opens, what it says, what is escaped, and how files are written."""

from __future__ import annotations

import io
import json
import os
import re
from pathlib import Path
from typing import Any

import pytest
from report_support import GENERATED, HOSTILE_NAME, parse_html, pdf_text

import omnicert.report
from omnicert.errors import InputError
from omnicert.report import read_result, render_bytes, render_report, render_reports
from omnicert.report.content import build_content
from omnicert.report.figures import FIGURE_KEYS, render_figures

#: Pages of the example's PDF: verdict and evidence, then figures, model and the claim's limits
#: (six or seven, as the reasons' lengths move a figure across a page break).
EXAMPLE_PAGES = (6, 7)
#: The refuted case ran no LMI and no linearised check: two figures fewer.
REFUTED_PAGES = 5


def _render(doc: dict[str, Any], tmp_path: Path, suffix: str) -> bytes:
    path = render_report(doc, tmp_path / f"report{suffix}", generated=GENERATED)
    return path.read_bytes()


def _drawn(doc: dict[str, Any]) -> int:
    return sum(f.svg is not None for f in render_figures(doc, narrow=False))


#: SVGs per drawn figure in the HTML report: the wide layout and the narrow one (a phone).
LAYOUTS = 2


# ---- the example ---------------------------------------------------------------------------


def test_example_pdf_opens_with_its_pages_verdict_and_name(rendered):
    text, pages = pdf_text(rendered("example", "pdf"))
    assert pages in EXAMPLE_PAGES
    assert "CERTIFIED" in text
    assert "paper-table1" in text
    assert "not a valid certificate" in text  # docs/paper-errata.md#proposition-8, plainly
    assert "Figure 7." in text


def test_example_pdf_has_no_metadata_date(rendered):
    import pypdf

    reader = pypdf.PdfReader(io.BytesIO(rendered("example", "pdf")))
    meta = reader.metadata or {}
    assert "/CreationDate" not in meta and "/ModDate" not in meta
    assert meta.get("/Title") == "Stability report: paper-table1"


def test_example_html_parses_with_one_svg_per_figure_and_layout(rendered):
    raw = rendered("example", "html").decode("utf-8")
    text, tags = parse_html(raw)
    assert tags.count("svg") == LAYOUTS * len(FIGURE_KEYS) == 14
    assert tags.count("figure") == len(FIGURE_KEYS)
    assert "CERTIFIED" in text and "paper-table1" in text
    assert "not a valid certificate" in text


def test_html_is_self_contained(rendered):
    raw = rendered("example", "html").decode("utf-8")
    _text, tags = parse_html(raw)
    assert "script" not in tags and "link" not in tags and "img" not in tags
    assert "@import" not in raw
    # The only URLs are XML namespaces of the inline SVGs; no resource is fetched.
    urls = set(re.findall(r'(?:src|href)="(https?:[^"]*)"', raw))
    assert urls == set()
    assert set(re.findall(r"https?://[^\"' )]+", raw)) <= {
        "http://www.w3.org/2000/svg",
        "http://www.w3.org/1999/xlink",
    }


def test_pdf_page_one_is_not_blank(rendered):
    import numpy as np
    import pypdfium2

    pdf = pypdfium2.PdfDocument(rendered("example", "pdf"))
    try:
        image = np.asarray(pdf[0].render(scale=1.0).to_pil().convert("L"), dtype=float)
    finally:
        pdf.close()
    inked = (image < 200).mean()
    assert 0.02 < inked < 0.6  # text and the verdict box, not a blank or a black page
    # The verdict box is tinted green for "certified": rows of mid-grey tint under the title.
    assert image.std() > 20


@pytest.mark.slow
def test_typst_gives_no_warnings(example_doc, refuted_doc):
    from omnicert.report.pdf import render_pdf

    for doc in (example_doc, refuted_doc):
        render_pdf(build_content(doc, "date"), render_figures(doc), strict=True)


@pytest.mark.slow
def test_renders_are_reproducible(example_doc, rendered):
    # A fresh render (figures drawn again) gives the same bytes as the session's.
    for kind in ("html", "pdf"):
        assert render_bytes(example_doc, kind, generated=GENERATED) == rendered("example", kind)


def test_source_date_epoch_sets_the_date(example_doc, monkeypatch, fast_figures):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "86400")
    text, _tags = parse_html(render_bytes(example_doc, "html").decode("utf-8"))
    assert "1970-01-02 00:00 UTC" in text


# ---- a refuted case ------------------------------------------------------------------------


@pytest.mark.slow
def test_refuted_pdf_and_html(refuted_doc, rendered):
    text, pages = pdf_text(rendered("refuted", "pdf"))
    assert pages == REFUTED_PAGES
    assert "REFUTED" in text and "torque-limit-5" in text
    assert "What would make it pass" in text
    raw = rendered("refuted", "html").decode("utf-8")
    html_text, tags = parse_html(raw)
    assert "REFUTED" in html_text and "torque-limit-5" in html_text
    # No LMI and no linearised check ran: no region and no decay-rate figure; every drawn
    # figure is one SVG per layout, the others say "not run".
    drawn = _drawn(refuted_doc)
    assert drawn == len(FIGURE_KEYS) - 2
    assert tags.count("svg") == LAYOUTS * drawn
    assert "not run" in html_text
    assert "limit ±5 N m drawn" in html_text


# ---- escaping ------------------------------------------------------------------------------


def test_hostile_name_is_escaped_in_html(rendered):
    raw = rendered("hostile", "html").decode("utf-8")
    assert "<script" not in raw
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in raw
    assert "&amp;amp;" in raw  # an entity in the name is text, not an entity
    text, tags = parse_html(raw)
    assert "script" not in tags
    assert HOSTILE_NAME in text  # shown exactly as written, in the title and the header


def test_hostile_name_is_text_in_pdf(rendered):
    import pypdf

    data = rendered("hostile", "pdf")  # a spliced `#panic` would not compile
    text, _pages = pdf_text(data)
    assert HOSTILE_NAME in " ".join(text.split())
    title = pypdf.PdfReader(io.BytesIO(data)).metadata["/Title"]
    assert title == f"Stability report: {HOSTILE_NAME}"


def test_closed_forms_only_says_not_run(hostile_doc, rendered):
    text, tags = parse_html(rendered("hostile", "html").decode("utf-8"))
    # From the closed forms alone only det P and the speed margins can be drawn.
    assert tags.count("svg") == LAYOUTS * _drawn(hostile_doc) == LAYOUTS * 2  # det P, margins
    assert text.count("not run") >= 5


def test_without_figure_data_every_figure_says_not_run(example_doc, tmp_path):
    doc = {k: v for k, v in example_doc.items() if k != "figure_data"}
    text, tags = parse_html(_render(doc, tmp_path, ".html").decode("utf-8"))
    figures = render_figures(doc)
    # det P and the speed margins come from the records; the rest need figure data.
    assert [f.key for f in figures if f.svg] == ["detp", "speed_margins"]
    assert tags.count("svg") == LAYOUTS * 2
    assert "the result has no figure data" in text


# ---- files ---------------------------------------------------------------------------------


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_failed_render_leaves_no_file(example_doc, tmp_path, monkeypatch, fast_figures):
    def broken(*_args: Any, **_kwargs: Any) -> bytes:
        raise RuntimeError("typesetting failed")

    monkeypatch.setattr("omnicert.report.pdf.render_pdf", broken)
    target = tmp_path / "report.pdf"
    with pytest.raises(RuntimeError, match="typesetting failed"):
        render_report(example_doc, target)
    assert _leftovers(tmp_path) == []
    # An existing report is not touched by a failed render.
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        render_report(example_doc, target)
    assert target.read_bytes() == b"old"
    assert _leftovers(tmp_path) == ["report.pdf"]


def test_failed_typst_source_leaves_no_file(example_doc, tmp_path, monkeypatch, fast_figures):
    import typst

    monkeypatch.setattr("omnicert.report.pdf._source", lambda: b"#let x = (\n")
    with pytest.raises(typst.TypstError):
        render_report(example_doc, tmp_path / "report.pdf")
    assert _leftovers(tmp_path) == []


def test_failed_write_leaves_no_partial_file(example_doc, tmp_path, monkeypatch, fast_figures):
    real_replace = os.replace

    def failing_replace(src: Any, dst: Any) -> None:
        assert Path(src).stat().st_size > 0  # the whole report was in the temporary file
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        render_report(example_doc, tmp_path / "report.html")
    monkeypatch.setattr(os, "replace", real_replace)
    assert _leftovers(tmp_path) == []


def test_render_reports_writes_nothing_if_one_format_fails(
    example_doc, tmp_path, monkeypatch, fast_figures
):
    monkeypatch.setattr("omnicert.report.pdf._source", lambda: b'#panic("no")\n')
    with pytest.raises(Exception, match="no"):
        render_reports(example_doc, [tmp_path / "r.html", tmp_path / "r.pdf"])
    assert _leftovers(tmp_path) == []


def test_render_reports_draws_both_formats(example_doc, tmp_path, fast_figures):
    paths = render_reports(
        example_doc, [tmp_path / "r.html", tmp_path / "r.PDF"], generated=GENERATED
    )
    assert [p.name for p in paths] == ["r.html", "r.PDF"]
    assert paths[1].read_bytes().startswith(b"%PDF-")
    assert paths[0].read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def test_unknown_suffix_is_an_input_error(example_doc, tmp_path):
    allowed = r"unknown report format '\.docx' \(allowed: \.html, \.pdf\)"
    with pytest.raises(InputError, match=allowed):
        render_report(example_doc, tmp_path / "report.docx")
    with pytest.raises(InputError, match="no suffix"):
        render_report(example_doc, tmp_path / "report")
    assert _leftovers(tmp_path) == []


# ---- reading saved results -----------------------------------------------------------------


def test_read_result_round_trips_dump_result(example_doc, tmp_path):
    path = tmp_path / "r.json"
    path.write_text(omnicert.report.dump_result(example_doc), encoding="utf-8")
    assert read_result(path) == example_doc
    # The figure data is one line; the rest is indented as the CLI writes it.
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "{" and lines[1].startswith('  "schema_version": 2')
    assert sum(line.startswith('  "figure_data": ') for line in lines) == 1
    assert len(lines) < 2000  # indenting the 2001-sample series would take ~10⁵ lines


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", r"r\.json:1:2: not JSON"),
        ("[1, 2]", "a result must be a JSON object"),
        ('{"schema_version": 99}', r"schema_version: unsupported value 99 \(allowed: 2\)"),
        ('{"schema_version": 2, "verdict": "maybe"}', "verdict: unknown value 'maybe'"),
        ('{"schema_version": 2, "verdict": "certified"}', "analyses: missing or not an object"),
    ],
)
def test_read_result_rejects_what_is_not_a_result(tmp_path, text, message):
    path = tmp_path / "r.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=message):
        read_result(path)


def test_read_result_of_a_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read the result"):
        read_result(tmp_path / "absent.json")


def test_a_saved_result_without_figure_data_still_renders(example_doc, tmp_path):
    doc = json.loads(json.dumps({k: v for k, v in example_doc.items() if k != "figure_data"}))
    text, _pages = pdf_text(_render(doc, tmp_path, ".pdf"))
    assert "CERTIFIED" in text and "no figure data" in text


def test_report_format_from_the_suffix():
    assert omnicert.report.report_format("a/b.PDF") == "pdf"
    assert omnicert.report.report_format("b.htm") == "html"
    with pytest.raises(InputError, match=r"out\.txt: unknown report format"):
        omnicert.report.report_format("out.txt")


def test_importing_the_report_package_is_light():
    # matplotlib, Jinja2 and Typst are imported only when a report is drawn.
    import subprocess
    import sys

    code = (
        "import sys, omnicert.report; "
        "print(sorted(m for m in ('matplotlib', 'jinja2', 'typst') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "[]"
