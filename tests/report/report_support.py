"""Helpers of the report tests: paths, variant cases, HTML and PDF text extraction."""

from __future__ import annotations

import datetime as dt
import html.parser
import io
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from omnicert.input.load import load_spec
from omnicert.pipeline import check
from omnicert.pipeline.figure_data import figure_data

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"
COMMITTED = ROOT / "reports" / "paper-table1.json"

#: A fixed report date, so that two renders can be compared byte for byte.
GENERATED = dt.datetime(2025, 1, 2, 3, 4, tzinfo=dt.UTC)

#: The name field allows 80 printable characters: HTML and Typst markup in one of them.
HOSTILE_NAME = '<script>alert(1)</script> #panic("x") *b* $m$ _u_ @r [l] \\ <lbl> &amp;'


def variant_file(directory: Path, name: str, extra: str = "") -> Path:
    """A copy of the example file with another name and extra top-level YAML."""
    text = EXAMPLE.read_text(encoding="utf-8")
    text = text.replace("name: paper-table1", f"name: {name}", 1)
    path = directory / "gains.yaml"
    path.write_text(text + extra, encoding="utf-8")
    return path


def run_case(
    path: Path, analyses: Sequence[str], factors: Sequence[float] | None = None
) -> dict[str, Any]:
    """The document a report renders: ``check(...).to_dict()`` plus its figure data."""
    result = check(load_spec(path), analyses)
    data = figure_data(result) if factors is None else figure_data(result, factors)
    return result.to_dict() | {"figure_data": data}


class _Text(html.parser.HTMLParser):
    """Visible text of an HTML document, and the tags it opens."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.parts: list[str] = []
        self.tags: list[str] = []
        self._skip = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        if tag in ("style", "svg", "script"):
            self._skip += 1

    def handle_endtag(self, tag: str) -> None:
        if tag in ("style", "svg", "script"):
            self._skip -= 1

    def handle_data(self, data: str) -> None:
        if not self._skip:
            self.parts.append(data)


def parse_html(text: str) -> tuple[str, list[str]]:
    """(visible text, opened tags) of an HTML document, via the standard library parser."""
    parser = _Text()
    parser.feed(text)
    parser.close()
    return " ".join(parser.parts), parser.tags


def pdf_text(data: bytes) -> tuple[str, int]:
    """(text of every page, number of pages) of a PDF, via pypdf."""
    import pypdf

    reader = pypdf.PdfReader(io.BytesIO(data))
    return "\n".join(page.extract_text() or "" for page in reader.pages), len(reader.pages)


_DATE = re.compile(r"\d{4}-\d{2}-\d{2} \d{2}:\d{2} UTC")
_RENDERER = re.compile(r"rendered with [^\n]*?(?=result schema|$)", re.S)


def normalise(text: str) -> str:
    """Text with whitespace collapsed, the date and the renderer versions blanked."""
    text = " ".join(text.split())
    text = _DATE.sub("<DATE>", text)
    return _RENDERER.sub("rendered with <RENDERER> ", text)
