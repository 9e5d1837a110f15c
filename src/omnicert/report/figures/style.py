"""The look shared by every report figure: colours, matplotlib settings, the two layouts.

A figure is drawn in the *wide* layout (the PDF page and a desktop browser: panels side by
side, 6.6 in wide) and, for the HTML report, also in the *narrow* layout (a phone: panels
stacked, 3.5 in wide, legends under the panels).  An SVG is scaled to the width it is shown
at, and its text with it: at 390 CSS px a phone shows about 350 px of figure, so the narrow
layout's smallest text, :data:`SMALLEST_FONT_PT`, is about 9.6 px there, and the wide layout's
is about 10 px from a 700 px window up (the report's CSS switches layouts at 700 px).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "NARROW",
    "SMALLEST_FONT_PT",
    "TOL_BRIGHT",
    "WIDE",
    "Layout",
]

#: Colour-blind-safe colours (Paul Tol's "bright" scheme), shared with the sweep maps.
TOL_BRIGHT: Mapping[str, str] = {
    "blue": "#4477AA",
    "red": "#EE6677",
    "green": "#228833",
    "yellow": "#CCBB44",
    "cyan": "#66CCEE",
    "purple": "#AA3377",
    "grey": "#BBBBBB",
}
BLUE, RED, GREEN, YELLOW, CYAN, PURPLE, GREY = (
    TOL_BRIGHT[c] for c in ("blue", "red", "green", "yellow", "cyan", "purple", "grey")
)
#: Wheel colours, and (colour, line style) of the three components of a vector.
WHEELS = (BLUE, RED, GREEN)
COMPONENTS = ((BLUE, "-"), (RED, "--"), (GREEN, "-."))

#: The smallest font size of any text in a figure [pt] (tick labels, legends, notes).
SMALLEST_FONT_PT = 7.0

RC: Mapping[str, Any] = {
    "svg.hashsalt": "omnicert-report",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.0,
    "legend.fontsize": SMALLEST_FONT_PT,
    "xtick.labelsize": SMALLEST_FONT_PT,
    "ytick.labelsize": SMALLEST_FONT_PT,
    "axes.grid": True,
    "grid.color": "#DDDDDD",
    "grid.linewidth": 0.5,
    "axes.linewidth": 0.6,
    "lines.linewidth": 1.1,
    "legend.frameon": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "path.simplify": True,
    "path.simplify_threshold": 0.2,
}


@dataclass(frozen=True, slots=True)
class Layout:
    """How a figure is laid out: side by side and wide, or stacked and narrow.

    Attributes
    ----------
    name
        ``"wide"`` or ``"narrow"`` (the HTML report's ``data-layout``).
    width
        The figure's width [in]; the saved SVG is cropped to its drawn content, so its
        ``viewBox`` may be a little narrower.
    """

    name: str
    width: float

    @property
    def narrow(self) -> bool:
        """Whether panels are stacked (a phone)."""
        return self.name == "narrow"

    def wrap(self, wide: int, narrow: int) -> int:
        """A number of characters per line of a long label, by layout."""
        return narrow if self.narrow else wide


#: Text width of the PDF page is 6.7 in; the wide layout is drawn at 6.6 in.
WIDE = Layout("wide", 6.6)
NARROW = Layout("narrow", 3.5)
