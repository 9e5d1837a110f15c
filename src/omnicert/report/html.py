"""The HTML report: one self-contained file (inline CSS and SVG, no script, no network).

Jinja2 renders ``templates/report.html.j2`` with autoescape on, so every user string (the case
name, file path, reasons) is escaped; only the SVG figures, which :mod:`.figures` draws from
numbers and fixed labels, are inserted as markup.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from importlib import resources
from typing import TYPE_CHECKING, Any

from omnicert.report.content import ReportContent
from omnicert.report.figures import RenderedFigure

if TYPE_CHECKING:
    import jinja2
    import markupsafe

__all__ = ["jinja_environment", "keep_together", "render_html", "scalable_svg"]


#: An absolute value or norm written with bars, ``|e23|`` or ``|τ|``: a line may break after
#: a ``|`` (Unicode line breaking, class BA), which would split ``|μ|`` as "|" / "μ|".
_BARS = re.compile(r"\|[^|\s]{1,24}\|")


def keep_together(text: Any) -> markupsafe.Markup:
    """The ``keep`` filter: escape ``text``, and keep every ``|x|`` on one line."""
    import markupsafe

    escaped = str(markupsafe.escape(text))
    return markupsafe.Markup(_BARS.sub(lambda m: f'<span class="nw">{m.group(0)}</span>', escaped))


@functools.cache
def jinja_environment() -> jinja2.Environment:
    """The report package's Jinja2 environment: package templates, autoescape on.

    Its filter ``keep`` (:func:`keep_together`) escapes a text and keeps ``|x|`` unbroken.
    """
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("omnicert.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["keep"] = keep_together
    return env


#: The width and height attributes of an SVG's root element (matplotlib writes them in pt).
_ROOT_SIZE = re.compile(r'\s(?:width|height)="[^"]*"')


def scalable_svg(svg: str) -> str:
    """``svg`` without the fixed width and height of its root: its ``viewBox`` sizes it.

    The page's CSS then gives it the width of its column (``width: 100%``), at any screen width.
    """
    end = svg.index(">", svg.index("<svg"))
    return _ROOT_SIZE.sub("", svg[:end]) + svg[end:]


def _css() -> str:
    return resources.files("omnicert.report").joinpath("templates/report.css").read_text("utf-8")


def render_html(content: ReportContent, figures: Sequence[RenderedFigure]) -> str:
    """Render the report as one HTML document.

    Parameters
    ----------
    content
        The report's texts (:func:`omnicert.report.content.build_content`).
    figures
        The figures (:func:`omnicert.report.figures.render_figures`), in order.
    """
    import markupsafe

    template = jinja_environment().get_template("report.html.j2")
    context: dict[str, Any] = {
        "c": content,
        "css": markupsafe.Markup(_css()),
        "figures": [
            {
                "key": f.key,
                "number": f.number,
                "title": f.title,
                "caption": f.caption,
                "svg": markupsafe.Markup(scalable_svg(f.svg)) if f.svg else None,
                "svg_narrow": markupsafe.Markup(scalable_svg(f.svg_narrow))
                if f.svg_narrow
                else None,
                "missing": f.missing,
            }
            for f in figures
        ],
    }
    return template.render(context)
