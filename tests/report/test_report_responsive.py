"""The HTML report on a phone and on a desktop, checked without a browser.

What a browser shows (``tools/screenshot_reports.py`` takes the screenshots) rests on the
markup: every table in a scroll container of its own, every figure an SVG sized by its viewBox
alone, in a narrow layout for phones whose text stays readable at 390 px; and on the figures:
a unit on every axis, no legend over a panel's data.
"""

from __future__ import annotations

import html.parser
import re
from importlib import resources
from typing import Any

import matplotlib
import pytest

from omnicert.report.figures import (
    FIGURE_KEYS,
    NARROW,
    RC,
    SMALLEST_FONT_PT,
    WIDE,
    NotRunError,
    build_figure,
)

#: The figure column at a 390 px phone (the body's padding is 0.75 rem each side) and in a
#: 700 px window, the narrowest that shows the wide layout (1.25 rem each side) [CSS px].
PHONE_COLUMN = 390 - 2 * 12
NARROWEST_WIDE_COLUMN = 700 - 2 * 20
#: The smallest text a figure may show on screen [CSS px].
READABLE_PX = 9.0


class _Structure(html.parser.HTMLParser):
    """Each table with whether a scroll container holds it; each figure's SVG root tags."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, dict[str, str | None]]] = []
        self.tables: list[bool] = []
        self.svgs: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "table":
            self.tables.append(any("scroll" in (x.get("class") or "") for _t, x in self.stack))
        if tag == "svg" and not any(t == "svg" for t, _x in self.stack):
            layout = next((x.get("data-layout") for _t, x in reversed(self.stack)), None)
            self.svgs.append((str(layout), a))
        if tag not in ("br", "col", "meta", "path", "use", "stop", "rect", "circle"):
            self.stack.append((tag, a))

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "svg":
            self.handle_starttag(tag, attrs)
            self.handle_endtag(tag)

    def handle_endtag(self, tag: str) -> None:
        for i in range(len(self.stack) - 1, -1, -1):
            if self.stack[i][0] == tag:
                del self.stack[i:]
                return


def _structure(raw: str) -> _Structure:
    parser = _Structure()
    parser.feed(raw)
    parser.close()
    return parser


@pytest.fixture(scope="module")
def example_html(rendered: Any) -> str:
    return str(rendered("example", "html").decode("utf-8"))


def test_every_table_scrolls_inside_its_own_container(example_html):
    tables = _structure(example_html).tables
    assert len(tables) >= 8
    assert all(tables)
    css = resources.files("omnicert.report").joinpath("templates/report.css").read_text("utf-8")
    assert re.search(r"\.scroll\s*\{[^}]*overflow-x:\s*auto", css)


def test_every_figure_is_an_svg_sized_by_its_viewbox_in_both_layouts(example_html):
    svgs = _structure(example_html).svgs
    assert [layout for layout, _a in svgs] == ["wide", "narrow"] * len(FIGURE_KEYS)
    for _layout, attrs in svgs:
        assert re.fullmatch(r"0 0 [\d.]+ [\d.]+", attrs.get("viewbox") or "")  # parser: lower case
        assert "width" not in attrs and "height" not in attrs  # no fixed size, in px or pt


def test_the_css_switches_to_the_narrow_layout_below_700_px():
    css = resources.files("omnicert.report").joinpath("templates/report.css").read_text("utf-8")
    assert re.search(r"figure \.svg svg \{[^}]*width: 100%", css)
    phone = re.search(r"@media \(max-width: 699\.98px\) \{(.*?)\n\}", css, re.S)
    assert phone is not None
    assert 'two-layouts .svg[data-layout="wide"] { display: none; }' in phone.group(1)


def _widths(raw: str) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {"wide": [], "narrow": []}
    for layout, attrs in _structure(raw).svgs:
        out[layout].append(float((attrs["viewbox"] or "").split()[2]))
    return out


def test_figure_text_is_readable_on_a_phone_and_in_a_narrow_window(example_html):
    widths = _widths(example_html)
    for width in widths["narrow"]:  # 1 viewBox unit is 1 pt
        assert SMALLEST_FONT_PT * PHONE_COLUMN / width >= READABLE_PX, width
    for width in widths["wide"]:
        assert SMALLEST_FONT_PT * NARROWEST_WIDE_COLUMN / width >= READABLE_PX, width


def _figures(doc: dict[str, Any]) -> list[tuple[str, str, Any]]:
    out = []
    with matplotlib.rc_context(dict(RC)):
        for key in FIGURE_KEYS:
            for layout in (WIDE, NARROW):
                try:
                    out.append((key, layout.name, build_figure(doc, key, layout)[1]))
                except NotRunError:
                    continue
    return out


@pytest.fixture(scope="module")
def example_axes(example_doc: dict[str, Any]) -> list[tuple[str, str, Any]]:
    return _figures(example_doc)


def test_every_axis_has_a_unit(example_axes):
    for key, layout, fig in example_axes:
        for ax in fig.axes:
            if not ax.get_lines() and not ax.patches:
                continue  # a panel that says "not run"
            # A panel under another with the same time axis shows the label under the lowest.
            shared = ax.get_shared_x_axes().get_siblings(ax)
            xlabel = next((a.get_xlabel() for a in shared if a.get_xlabel()), "")
            labels = [xlabel] + ([] if key == "speed_margins" else [ax.get_ylabel()])
            for label in labels:  # the bars' rows are names, not a quantity
                assert re.search(r"\[.+\]|dimensionless", label), (key, layout, label)


def test_no_axis_mixes_metres_and_radians(example_axes):
    for key, layout, fig in example_axes:
        for ax in fig.axes:
            label = ax.get_ylabel()
            assert not ("[m" in label and "rad" in label), (key, layout, label)


def test_no_legend_sits_on_a_panel(example_axes):
    from matplotlib.backends.backend_agg import RendererAgg

    for key, layout, fig in example_axes:
        width, height = fig.get_size_inches()
        renderer = RendererAgg(int(width * fig.dpi), int(height * fig.dpi), fig.dpi)
        legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
        assert legends or key == "speed_margins", (key, layout)  # the bars carry their labels
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for ax in fig.axes:
                assert not box.overlaps(ax.get_window_extent(renderer)), (key, layout)


def test_the_det_p_axis_names_its_unit(example_axes):
    labels = {ax.get_ylabel() for key, _l, fig in example_axes if key == "detp" for ax in fig.axes}
    assert labels == {"det P [kg²/s⁴]"}
