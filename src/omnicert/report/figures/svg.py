"""SVG output of the figures: inline-ready markup, ids unique on the page, cropped to the ink."""

from __future__ import annotations

import io
import re
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["svg_of"]

_ID = re.compile(r'\bid="([^"]+)"')
#: Space around the drawn content of a cropped figure [in].
_PAD = 0.04


def _clean_svg(svg: str, prefix: str) -> str:
    """Inline-ready SVG: no prolog, doctype or metadata; ids unique across the page."""
    start = svg.find("<svg")
    svg = svg[start:]
    svg = re.sub(r"<metadata>.*?</metadata>\s*", "", svg, flags=re.S)
    ids = set(_ID.findall(svg))
    if ids:
        names = "|".join(re.escape(i) for i in sorted(ids, key=len, reverse=True))
        pattern = re.compile(r'(\bid="|href="#|url\(#)(' + names + r')(["\)])')
        svg = pattern.sub(lambda m: f"{m.group(1)}{prefix}-{m.group(2)}{m.group(3)}", svg)
    return svg.strip() + "\n"


def svg_of(fig: Figure, prefix: str, *, crop: bool = False) -> str:
    """Inline-ready SVG of a figure, its ids prefixed with ``prefix`` (:func:`_clean_svg`).

    With ``crop``, the SVG is cropped to what is drawn (titles, labels and legends outside the
    axes included, so none is cut at the figure's edge), with a small margin.  The box is
    measured with text metrics alone, not by drawing the figure a second time (matplotlib's
    ``bbox_inches="tight"`` would), so cropping costs little.
    """
    from matplotlib.backends.backend_agg import RendererAgg

    bbox = None
    if crop:
        width, height = fig.get_size_inches()
        renderer = RendererAgg(int(width * fig.dpi), int(height * fig.dpi), fig.dpi)
        bbox = fig.get_tightbbox(renderer).padded(_PAD)
    buf = io.StringIO()
    fig.savefig(
        buf,
        format="svg",
        bbox_inches=bbox,
        metadata={"Date": None, "Creator": None, "Format": None, "Type": None},
    )
    return _clean_svg(buf.getvalue(), prefix)
