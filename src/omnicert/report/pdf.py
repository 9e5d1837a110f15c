"""The PDF report, typeset by Typst (the ``typst`` package: bundled compiler, no system libraries).

The Typst source ``templates/report.typ`` is fixed; the report's texts and figures reach it
only as one JSON string in ``sys.inputs`` that it decodes with ``json(...)``, so a user string
such as the case name is a Typst *string value*, shown as text and never parsed as markup
(no splicing into the source).  Fonts are DejaVu Sans (the one matplotlib ships, which the
figures use too) and Typst's embedded fonts; system fonts are ignored, so the PDF is the same on
every machine.  The document date is not written to the metadata.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Sequence
from dataclasses import asdict
from importlib import resources
from typing import Any

from omnicert.report.content import ReportContent
from omnicert.report.figures import RenderedFigure

__all__ = ["TypstWarningError", "render_pdf"]


@functools.cache
def _fonts() -> Any:
    import matplotlib
    import typst

    ttf = f"{matplotlib.get_data_path()}/fonts/ttf"
    return typst.Fonts(include_system_fonts=False, include_embedded_fonts=True, font_paths=[ttf])


def _source() -> bytes:
    return resources.files("omnicert.report").joinpath("templates/report.typ").read_bytes()


class TypstWarningError(RuntimeError):
    """Typst warned while typesetting (with ``strict=True``): a defect of the template."""


def render_pdf(
    content: ReportContent,
    figures: Sequence[RenderedFigure],
    timestamp: int = 0,
    *,
    strict: bool = False,
) -> bytes:
    """Typeset the report as PDF bytes.

    Parameters
    ----------
    content
        The report's texts.
    figures
        The figures, in order.
    timestamp
        Unix time given to Typst as its "now" (SOURCE_DATE_EPOCH) [s]; the document date in
        the metadata is none, so this does not change the bytes of the shipped template.
    strict
        Raise :class:`TypstWarningError` if Typst warns (tests use it; reports render anyway).
    """
    import typst

    # The narrow layout is the HTML report's (a phone); the page has the wide one.
    data = {
        "content": content.to_data(),
        "figures": [asdict(f) | {"svg_narrow": None} for f in figures],
    }
    payload = json.dumps(data, ensure_ascii=False, allow_nan=False)
    pdf, diagnostics = typst.compile_with_warnings(
        _source(),
        format="pdf",
        font_paths=_fonts(),
        ignore_system_fonts=True,
        sys_inputs={"data": payload},
        timestamp=timestamp,
    )
    if strict and diagnostics:
        raise TypstWarningError("; ".join(str(getattr(w, "message", w)) for w in diagnostics))
    if not isinstance(pdf, bytes):  # a list of pages comes only from png/svg output
        raise TypeError("typst did not return PDF bytes")
    return pdf
