"""The report's figures, drawn from a result document and its ``figure_data`` only.

Nothing here runs an analysis: every curve is a number the analyses recorded (docs/verdicts.md#json)
or a series of :func:`omnicert.pipeline.figure_data`.  Figures are built with the
object-oriented matplotlib API (``matplotlib.figure.Figure``, no pyplot, so no global state)
inside an ``rc_context`` and written as SVG with a fixed ``svg.hashsalt`` and no date, so the
same document gives the same bytes.  Text is drawn as glyph paths, so that the HTML and the
Typst PDF show the same fonts whatever the viewer has installed.  Each SVG is cropped to what
it draws, so no title, label or legend is cut at its edge, and legends sit outside the data.

Every figure is drawn in the wide layout (:data:`.style.WIDE`); for the HTML report, also in
the narrow one (:data:`.style.NARROW`, panels stacked for a phone).  One module per family:
:mod:`.simulation` (path, torques, errors), :mod:`.closed_form` (det P), :mod:`.speed` (speed
margins, decay rate), :mod:`.region` (Ω), :mod:`.robust` (the plant box); :mod:`.common` and
:mod:`.style` are what they share, :mod:`.svg` the output.

A figure whose data is missing is not drawn; its slot says "not run" and why.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from omnicert.analyses.records import Status
from omnicert.docs_ref import cite_docs
from omnicert.pipeline.output import CheckOutput, Document, as_output
from omnicert.report.figures.closed_form import DETP_UNIT, draw_detp
from omnicert.report.figures.common import NotRunError
from omnicert.report.figures.region import (
    ZOOM_RATIO,
    draw_region,
    region_ellipse,
    region_section,
    region_view,
)
from omnicert.report.figures.robust import draw_robust
from omnicert.report.figures.simulation import draw_errors, draw_path, draw_torques
from omnicert.report.figures.speed import bar_rows, draw_decay_rate, draw_speed_margins
from omnicert.report.figures.style import NARROW, RC, SMALLEST_FONT_PT, TOL_BRIGHT, WIDE, Layout
from omnicert.report.figures.svg import svg_of

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DETP_UNIT",
    "FIGURE_KEYS",
    "NARROW",
    "OPTIONAL_FIGURE_KEYS",
    "RC",
    "SMALLEST_FONT_PT",
    "TOL_BRIGHT",
    "WIDE",
    "ZOOM_RATIO",
    "Layout",
    "NotRunError",
    "RenderedFigure",
    "bar_rows",
    "build_figure",
    "region_ellipse",
    "region_section",
    "region_view",
    "render_figures",
    "svg_of",
]

#: Figure keys in the report's order.
FIGURE_KEYS = ("path", "torques", "errors", "detp", "speed_margins", "decay_rate", "region")
#: Figures drawn only when their analysis ran (after those of :data:`FIGURE_KEYS`): the robust
#: envelope, for a spec with ``plant:``.
OPTIONAL_FIGURE_KEYS = ("robust",)


@dataclass(frozen=True, slots=True)
class RenderedFigure:
    """One figure slot of the report.

    Attributes
    ----------
    key
        One of :data:`FIGURE_KEYS`.
    number
        Its number in the report (1-based).
    title, caption
        Plain text (the caption is empty for a figure not drawn).
    svg
        The inline SVG in the wide layout (no XML prolog, ids prefixed by the figure's
        number), or None when not drawn.
    missing
        Why it was not drawn ("not run: ..."), or None.
    svg_narrow
        The same figure in the narrow layout (a phone), or None when not drawn or not asked.
    """

    key: str
    number: int
    title: str
    caption: str
    svg: str | None
    missing: str | None
    svg_narrow: str | None = None


_Builder = Callable[[CheckOutput, "Figure", Layout], str]

#: Title, height in the wide and in the narrow layout [in], and the function that draws it.
_BUILDERS: Mapping[str, tuple[str, tuple[float, float], _Builder]] = {
    "path": ("Path in the plane", (3.0, 4.6), draw_path),
    "torques": ("Wheel torques", (2.7, 4.6), draw_torques),
    "errors": ("Position, heading, velocity and yaw-rate errors", (3.6, 6.4), draw_errors),
    "detp": ("det P in ε: printed (28) and corrected V2", (3.3, 6.2), draw_detp),
    "speed_margins": ("Speed margin of each bound", (2.7, 4.4), draw_speed_margins),
    "decay_rate": ("Decay rate against speed", (3.6, 4.8), draw_decay_rate),
    "region": ("Region Ω and the initial error", (3.4, 6.4), draw_region),
    "robust": (
        "Certified and simulated tracking error over the plant: box",
        (3.2, 4.2),
        draw_robust,
    ),
}


def build_figure(document: Document, key: str, layout: Layout) -> tuple[str, Figure]:
    """(caption, matplotlib figure) of figure ``key`` in ``layout``, not yet saved.

    Call it inside ``matplotlib.rc_context(RC)`` for the report's look (:func:`render_figures`
    does).

    Raises
    ------
    NotRunError
        When the document lacks the figure's data (the message says why).
    """
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure

    _title, heights, build = _BUILDERS[key]
    fig = Figure(figsize=(layout.width, heights[1] if layout.narrow else heights[0]))
    FigureCanvasSVG(fig)  # the SVG backend, explicitly; pyplot is never imported
    return build(as_output(document), fig, layout), fig


def _draw(document: CheckOutput, key: str, number: int, layout: Layout) -> tuple[str, str]:
    """(caption, SVG) of one figure in one layout; :class:`NotRunError` without its data."""
    caption, fig = build_figure(document, key, layout)
    prefix = f"f{number}" + ("n" if layout.narrow else "")
    return cite_docs(caption), svg_of(fig, prefix, crop=True)


def render_figures(document: Document, *, narrow: bool = True) -> tuple[RenderedFigure, ...]:
    """Draw every figure of the report that the document has data for.

    Returns one :class:`RenderedFigure` per key of :data:`FIGURE_KEYS`, in order, then one per
    key of :data:`OPTIONAL_FIGURE_KEYS` whose analysis ran; a figure whose data is missing has
    ``svg=None`` and says why in ``missing``.  With ``narrow`` (the HTML report) each figure
    is drawn in the narrow layout too (``svg_narrow``); the PDF needs the wide one only.
    """
    import matplotlib

    output = as_output(document)
    out = []
    # rc_context's stub types the keys as a Literal of every rcParam: pass the dict as Any.
    with matplotlib.rc_context(cast(Any, dict(RC))):
        optional = tuple(
            k
            for k in OPTIONAL_FIGURE_KEYS
            if (a := output.analysis(k)) is not None and a.status is not Status.SKIPPED
        )
        for number, key in enumerate(FIGURE_KEYS + optional, start=1):
            title = _BUILDERS[key][0]
            try:
                caption, svg = _draw(output, key, number, WIDE)
            except NotRunError as exc:
                out.append(RenderedFigure(key, number, title, "", None, str(exc)))
                continue
            small = _draw(output, key, number, NARROW)[1] if narrow else None
            out.append(RenderedFigure(key, number, title, caption, svg, None, small))
    return tuple(out)
