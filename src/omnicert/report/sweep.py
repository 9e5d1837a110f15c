"""The HTML report of a sweep: maps of verdict, speed margin and rates over pairs of axes.

Rendered from a sweep's ``sweep.json`` content and its rows alone (never from an analysis), as
one self-contained file: inline CSS and SVG, no script, no network.  Jinja2 renders
``templates/sweep.html.j2`` with autoescape on, so every user string (the case name, paths,
reasons) is escaped; only the SVG figures, drawn here from numbers and fixed labels, are
inserted as markup.

Maps are drawn for every pair of axes (each pair in its own ``<details>`` section, the first
one open, so that a reader picks a pair without a server or a script); the remaining axes are
shown as small multiples, one panel per combination of their values (at most
:data:`MAX_PANELS`, evenly chosen, when there are more).  A sweep with one axis gets curves
instead of maps.  Matplotlib and Jinja2 are imported inside the functions.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from omnicert.files import write_atomic
from omnicert.report.figures import TOL_BRIGHT, svg_of
from omnicert.report.html import jinja_environment

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "MAX_HOVER_CELLS",
    "MAX_PANELS",
    "QUANTITIES",
    "SweepFigure",
    "ValueTable",
    "map_figure",
    "render_sweep_figures",
    "render_sweep_html",
    "write_sweep_report",
]

#: Largest number of small-multiple panels in one map.
MAX_PANELS = 16
#: Largest number of axis pairs drawn (each pair is one section of maps).
MAX_PAIRS = 6
#: Largest number of cells of one map that show their value on hover (an SVG ``<title>`` each,
#: a few hundred bytes per cell); the table of values under every map holds them all.
MAX_HOVER_CELLS = 1600

#: The check report's colours (Paul Tol's "bright" scheme); points not computed yet are drawn
#: in a lighter grey than Tol's, so that they recede behind the computed ones.
_GREEN, _YELLOW, _RED, _PURPLE, _BLUE, _CYAN = (
    TOL_BRIGHT[c] for c in ("green", "yellow", "red", "purple", "blue", "cyan")
)
_GREY = "#DDDDDD"
#: Verdicts in map order, with colour and label; "missing" marks points not computed yet.
VERDICT_STYLE: tuple[tuple[str, str, str], ...] = (
    ("certified", _GREEN, "certified"),
    ("not_certified", _YELLOW, "not certified"),
    ("refuted", _RED, "refuted"),
    ("internal_error", _PURPLE, "internal error / failed"),
    ("missing", _GREY, "not computed"),
)


@dataclass(frozen=True, slots=True)
class Quantity:
    """A mapped column of the sweep table.

    Attributes
    ----------
    column
        The table's column.
    title, label
        The map's title and its colour-bar label (with the unit).
    full_only
        Whether the column is only meaningful with ``--metric full``.
    log
        Whether the colour scale is logarithmic.
    """

    column: str
    title: str
    label: str
    full_only: bool
    log: bool = False


#: The maps, in the report's order.
QUANTITIES: tuple[Quantity, ...] = (
    Quantity("verdict", "Verdict", "", False),
    Quantity("speed_margin", "Certified speed margin", "speed factor k [-]", True, log=True),
    Quantity("certified_decay_rate", "Certified decay rate", "α [1/s]", True),
    Quantity("rate_ratio", "Certified / linearised rate", "α / α linearised [-]", True),
    Quantity("linearised_decay_rate", "Linearised (true) decay rate", "α, linearised [1/s]", False),
)

#: Boundaries drawn on the verdict maps: (column, label, line style).
_BOUNDARIES = (
    ("paper_eq23_holds", "paper's printed (23) holds (unsound)", (0, (4, 2))),
    ("corrected_eq23_holds", "corrected (23) holds", (0, (1, 1.5))),
    ("pointwise_holds", "exact pointwise test holds", (0, (6, 2, 1, 2))),
)

_UNITS = {
    "mass": "kg",
    "yaw_inertia": "kg m²",
    "wheel_inertia": "kg m²",
    "wheel_radius": "m",
    "wheel_distance": "m",
    "radius": "m",
    "size": "m",
    "angular_rate": "rad/s",
    "phase": "rad",
    "heading": "rad",
    "min_decay_rate": "1/s",
    "wheel_torque": "N m",
    "center": "m",
    "start": "m",
    "velocity": "m/s",
    "pose": "m, rad",
    "K1": "N/m or N m/rad",
    "K2": "N s/m or N m s/rad",
    "R": "N s/m or N m s/rad",
}

_RC: Mapping[str, Any] = {
    "svg.hashsalt": "omnicert-sweep",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 7.5,
    "axes.titlesize": 7.5,
    "axes.labelsize": 7.5,
    "legend.fontsize": 7.0,
    "xtick.labelsize": 6.5,
    "ytick.labelsize": 6.5,
    "axes.linewidth": 0.6,
    "legend.frameon": False,
}


@dataclass(frozen=True, slots=True)
class ValueTable:
    """The values of one map panel as a table (the report's text view of the map).

    Attributes
    ----------
    caption
        The other axes' fixed values of the panel ("" for a map of two axes).
    corner
        The header of the row labels: the vertical axis, then the horizontal one.
    columns
        The horizontal axis' values, as text.
    rows
        (value of the vertical axis, cells left to right), top to bottom as in the map (the
        largest value of the vertical axis first).
    """

    caption: str
    corner: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, tuple[str, ...]], ...]


@dataclass(frozen=True, slots=True)
class SweepFigure:
    """One drawn figure of the sweep report.

    Attributes
    ----------
    key
        Unique id in the page, e.g. ``map-0-1-verdict``.
    title, caption
        Plain text.
    svg
        Inline SVG (no prolog; ids prefixed by the key; a ``<title>`` per map cell, shown on
        hover), or None when not drawn.
    missing
        Why it was not drawn, or None.
    tables
        The drawn values as tables, one per panel.
    """

    key: str
    title: str
    caption: str
    svg: str | None
    missing: str | None
    tables: tuple[ValueTable, ...] = ()


@dataclass(frozen=True, slots=True)
class _Grid:
    """The sweep's axes as floats, and every row's position in the grid."""

    paths: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    log: tuple[bool, ...]
    index: Mapping[tuple[int, ...], Mapping[str, Any]]

    @classmethod
    def of(cls, meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> _Grid:
        axes = meta["axes"]
        paths = tuple(str(a["path"]) for a in axes)
        exact = [list(a["values"]) for a in axes]
        where = [{v: i for i, v in enumerate(vals)} for vals in exact]
        index: dict[tuple[int, ...], Mapping[str, Any]] = {}
        for r in rows:
            try:
                key = tuple(where[k][r[f"{p}_exact"]] for k, p in enumerate(paths))
            except KeyError:
                continue
            index[key] = r
        values = tuple(tuple(float(Fraction(v)) for v in vals) for vals in exact)
        return cls(paths, values, tuple(bool(a.get("log")) for a in axes), index)

    def array(self, column: str, x: int, y: int, fixed: Mapping[int, int]) -> list[list[Any]]:
        """Values of ``column`` on the (y, x) grid of axes x, y with the others fixed."""
        out = []
        for j in range(len(self.values[y])):
            line = []
            for i in range(len(self.values[x])):
                key = [0] * len(self.paths)
                key[x], key[y] = i, j
                for k, v in fixed.items():
                    key[k] = v
                row = self.index.get(tuple(key))
                line.append(None if row is None else row.get(column))
            out.append(line)
        return out


def _axis_label(path: str) -> str:
    if path.endswith("*"):
        return f"{path} (scale factor) [-]"
    leaf = re.sub(r"\[\d+\]", "", path).split(".")[-1]
    unit = _UNITS.get(leaf)
    return f"{path} [{unit}]" if unit else path


def _edges(values: Sequence[float], log: bool) -> list[float]:
    """Cell edges around sorted centres (midpoints; geometric ones on a log axis)."""
    v = list(values)
    if len(v) == 1:
        return [v[0] / 1.5, v[0] * 1.5] if log and v[0] > 0 else [v[0] - 0.5, v[0] + 0.5]
    if log and v[0] > 0:
        mids = [math.sqrt(a * b) for a, b in itertools.pairwise(v)]
        return [v[0] ** 2 / mids[0], *mids, v[-1] ** 2 / mids[-1]]
    mids = [(a + b) / 2 for a, b in itertools.pairwise(v)]
    return [2 * v[0] - mids[0], *mids, 2 * v[-1] - mids[-1]]


def _panels(grid: _Grid, x: int, y: int) -> tuple[list[dict[int, int]], int]:
    """The panels of a map: the other axes' fixed values, and how many combinations exist.

    When there are more than :data:`MAX_PANELS` combinations, evenly spaced ones are drawn.
    """
    others = [k for k in range(len(grid.paths)) if k not in (x, y)]
    combos = list(itertools.product(*(range(len(grid.values[k])) for k in others)))
    total = len(combos)
    if total > MAX_PANELS:
        picks = sorted({round(i * (total - 1) / (MAX_PANELS - 1)) for i in range(MAX_PANELS)})
        combos = [combos[i] for i in picks]
    return [dict(zip(others, c, strict=True)) for c in combos], total


def _short(path: str) -> str:
    """The last segment of a path (``requirements.min_decay_rate`` → ``min_decay_rate``)."""
    return path.rsplit(".", 1)[-1]


def _panel_title(grid: _Grid, fixed: Mapping[int, int]) -> str:
    return ", ".join(
        f"{_short(grid.paths[k])} = {grid.values[k][v]:.4g}" for k, v in sorted(fixed.items())
    )


def _finite(values: Sequence[Sequence[Any]]) -> list[float]:
    return [
        float(v) for line in values for v in line if isinstance(v, int | float) and math.isfinite(v)
    ]


def map_figure(
    meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]], x: int, y: int, column: str
) -> Figure:
    """Draw the map of ``column`` over axes x (horizontal) and y (vertical) as a Figure.

    One panel per combination of the other axes' values (:func:`_panels`); a shared colour
    scale; on verdict maps, the boundaries where the closed-form tests stop holding.  Call
    within :func:`_rc` for the report's style.
    """
    return _map_figure(_Grid.of(meta, rows), x, y, column)[0]


def _unit(quantity: Quantity) -> str:
    """The unit of a quantity's label (``α [1/s]`` → ``1/s``; none for ``[-]``)."""
    found = re.search(r"\[([^\]]+)\]$", quantity.label)
    return "" if found is None or found.group(1) == "-" else found.group(1)


def _cell_text(quantity: Quantity, value: Any) -> str:
    """A map cell's value as text: the verdict's label, or the number to 4 digits."""
    if quantity.column == "verdict":
        labels = {name: label for name, _, label in VERDICT_STYLE}
        return labels["missing"] if value is None else labels.get(str(value), str(value))
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "–" if value is None else str(value)
    return f"{value:.4g}" if math.isfinite(value) else str(value)


def _value(v: float) -> str:
    return f"{v:.4g}"


def _cell_title(
    grid: _Grid, x: int, y: int, i: int, j: int, fixed: Mapping[int, int], text: str, q: Quantity
) -> str:
    """What hovering a cell shows: its coordinates and its value."""
    where = [f"{grid.paths[x]} = {_value(grid.values[x][i])}"]
    where.append(f"{grid.paths[y]} = {_value(grid.values[y][j])}")
    where += [f"{grid.paths[k]} = {_value(grid.values[k][v])}" for k, v in sorted(fixed.items())]
    unit = _unit(q) if text not in ("–", "") else ""
    return f"{', '.join(where)}: {q.title.lower()} {text}{' ' + unit if unit else ''}"


def _value_table(
    grid: _Grid,
    x: int,
    y: int,
    fixed: Mapping[int, int],
    values: Sequence[Sequence[Any]],
    q: Quantity,
) -> ValueTable:
    return ValueTable(
        caption=_panel_title(grid, fixed) if fixed else "",
        corner=f"{grid.paths[y]} ↓ {grid.paths[x]} →",
        columns=tuple(_value(v) for v in grid.values[x]),
        rows=tuple(
            (_value(grid.values[y][j]), tuple(_cell_text(q, v) for v in values[j]))
            for j in reversed(range(len(values)))
        ),
    )


_CELL_GROUP = re.compile(r'<g id="([^"]*?-cell(\d+))">')


def _with_titles(svg: str, titles: Sequence[str]) -> str:
    """Give each cell group of a map's SVG its ``<title>`` (a tooltip) and make it hoverable.

    The cells are transparent rectangles over the colour mesh (:func:`_map_figure`), drawn
    with ``fill: none``; ``pointer-events="all"`` makes them respond to the pointer anyway.
    """
    import html

    def title(m: re.Match[str]) -> str:
        text = html.escape(titles[int(m.group(2))], quote=False)
        return f'<g id="{m.group(1)}" pointer-events="all"><title>{text}</title>'

    return _CELL_GROUP.sub(title, svg)


def _map_figure(
    grid: _Grid, x: int, y: int, column: str
) -> tuple[Figure, list[str], list[ValueTable]]:
    """:func:`map_figure` on a grid already built (the report builds it once for every map).

    Returns the figure, the hover text of each cell drawn as a ``-cell<n>`` group (none when
    the map has more than :data:`MAX_HOVER_CELLS` cells) and the values as tables.
    """
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    quantity = next(q for q in QUANTITIES if q.column == column)
    panels, total = _panels(grid, x, y)
    ncols = min(4, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    width = 6.4 if ncols > 1 else 5.2
    panel_h = (width / ncols) * 0.78 if ncols > 1 else 3.3
    fig = Figure(figsize=(width, panel_h * nrows + 0.9))
    axs = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    xe, ye = _edges(grid.values[x], grid.log[x]), _edges(grid.values[y], grid.log[y])
    verdict = column == "verdict"
    arrays = [grid.array(column, x, y, f) for f in panels]
    if verdict:
        codes = {name: float(i) for i, (name, _, _) in enumerate(VERDICT_STYLE)}
        cmap = ListedColormap([c for _, c, _ in VERDICT_STYLE])
        norm: Any = BoundaryNorm(np.arange(len(VERDICT_STYLE) + 1) - 0.5, cmap.N)
    else:
        cmap = _colormap()
        finite = [v for values in arrays for v in _finite(values)]
        positive = [v for v in finite if v > 0]
        if quantity.log and positive:
            norm = LogNorm(vmin=min(positive), vmax=max(max(positive), min(positive) * 1.0001))
        else:
            lo, hi = (min(finite), max(finite)) if finite else (0.0, 1.0)
            norm = Normalize(vmin=lo, vmax=hi if hi > lo else lo + 1.0)
    mesh = None
    drawn_boundaries: set[str] = set()
    titles: list[str] = []
    tables = [_value_table(grid, x, y, f, v, quantity) for f, v in zip(panels, arrays, strict=True)]
    hover = len(panels) * (len(xe) - 1) * (len(ye) - 1) <= MAX_HOVER_CELLS
    # White cell edges only where cells are large enough to read them (> 8 pt).
    cell_pt = 72.0 * 0.8 * min(width / ncols / len(xe), panel_h / len(ye))
    edge = 0.3 if cell_pt > 8.0 else 0.0
    for n, (fixed, values) in enumerate(zip(panels, arrays, strict=True)):
        ax = axs[n // ncols][n % ncols]
        if verdict:
            z = np.array(
                [
                    [
                        codes.get(str(v) if v is not None else "missing", codes["internal_error"])
                        for v in line
                    ]
                    for line in values
                ]
            )
            data = np.ma.masked_invalid(z)
        else:
            z = np.array(
                [
                    [
                        float(v) if isinstance(v, int | float) and v is not None else np.nan
                        for v in line
                    ]
                    for line in values
                ]
            )
            if quantity.log:
                z = np.where(z > 0, z, np.nan)
            data = np.ma.masked_invalid(z)
        ax.set_facecolor(_GREY)
        mesh = ax.pcolormesh(
            xe,
            ye,
            data,
            cmap=cmap,
            norm=norm,
            shading="flat",
            edgecolors="white",
            linewidth=edge,
        )
        if verdict:
            for col, _label, style in _BOUNDARIES:
                segments = _boundary_segments(grid.array(col, x, y, fixed), xe, ye)
                if segments:
                    ax.add_collection(
                        LineCollection(segments, colors="black", linewidths=1.0, linestyles=[style])
                    )
                    drawn_boundaries.add(col)
        if hover:
            for j, line in enumerate(values):
                for i, v in enumerate(line):
                    ax.add_patch(
                        Rectangle(
                            (xe[i], ye[j]),
                            xe[i + 1] - xe[i],
                            ye[j + 1] - ye[j],
                            facecolor="none",
                            edgecolor="none",
                            linewidth=0,
                            zorder=3,
                            gid=f"cell{len(titles)}",
                        )
                    )
                    text = _cell_text(quantity, v)
                    titles.append(_cell_title(grid, x, y, i, j, fixed, text, quantity))
        if grid.log[x]:
            ax.set_xscale("log")
        if grid.log[y]:
            ax.set_yscale("log")
        _value_ticks(ax, grid.values[x], grid.values[y])
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        if fixed:
            ax.set_title(_panel_title(grid, fixed), fontsize=6.5, pad=2.5)
        if len(panels) == 1:
            ax.set_xlabel(_axis_label(grid.paths[x]))
            ax.set_ylabel(_axis_label(grid.paths[y]))
    for n in range(len(panels), nrows * ncols):
        axs[n // ncols][n % ncols].set_visible(False)
        # The panel above an empty slot is the lowest of its column: it shows the x ticks.
        axs[n // ncols - 1][n % ncols].xaxis.set_tick_params(labelbottom=True)
    height = fig.get_figheight()
    bottom = 0.55 / height
    if len(panels) > 1:
        # One label per figure: the panels share their axes.
        fig.supxlabel(_axis_label(grid.paths[x]), y=0.12 / height, fontsize=7.5)
        fig.supylabel(_axis_label(grid.paths[y]), x=0.01, fontsize=7.5)
    if verdict:
        handles: list[Any] = [
            Patch(facecolor=c, edgecolor="none", label=label) for _, c, label in VERDICT_STYLE
        ]
        handles += [
            Line2D([], [], color="black", linewidth=1.0, linestyle=style, label=label)
            for col, label, style in _BOUNDARIES
            if col in drawn_boundaries
        ]
        ncol = 3
        legend_rows = math.ceil(len(handles) / ncol)
        fig.set_figheight(height + 0.17 * legend_rows)
        height = fig.get_figheight()
        bottom = 0.55 / height
        top = 1.0 - (0.17 * legend_rows + 0.3) / height
        fig.legend(
            handles=handles,
            loc="upper center",
            ncol=ncol,
            bbox_to_anchor=(0.5, 1.0),
            handlelength=2.6,
        )
        fig.subplots_adjust(left=0.1, right=0.98, bottom=bottom, top=top, hspace=0.45, wspace=0.12)
    else:
        top = 1.0 - 0.3 / height
        fig.subplots_adjust(left=0.1, right=0.86, bottom=bottom, top=top, hspace=0.45, wspace=0.12)
        cax = fig.add_axes((0.89, bottom, 0.02, top - bottom))
        if mesh is not None:
            fig.colorbar(mesh, cax=cax, label=quantity.label)
    if total > len(panels):
        fig.text(
            0.99,
            0.005,
            f"{len(panels)} of {total} combinations of the other axes shown",
            ha="right",
            fontsize=6.5,
        )
    return fig, titles, tables


def _boundary_segments(
    values: Sequence[Sequence[Any]], xe: Sequence[float], ye: Sequence[float]
) -> list[list[tuple[float, float]]]:
    """The boundary of a closed-form test, as a staircase of cell edges.

    An edge is drawn between neighbouring cells whose boolean values differ (True/False only:
    unknown cells draw nothing).
    """
    out: list[list[tuple[float, float]]] = []
    ny, nx = len(values), len(values[0]) if values else 0
    for j in range(ny):
        for i in range(nx):
            v = values[j][i]
            if not isinstance(v, bool):
                continue
            if i + 1 < nx and isinstance(values[j][i + 1], bool) and values[j][i + 1] != v:
                out.append([(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])])
            if j + 1 < ny and isinstance(values[j + 1][i], bool) and values[j + 1][i] != v:
                out.append([(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])])
    return out


#: Axes with at most this many values get a tick at each value.
_VALUE_TICKS = 8


def _value_ticks(ax: Axes, xs: Sequence[float], ys: Sequence[float]) -> None:
    """Ticks at the grid's own values when there are few of them (cells are then wide)."""
    if len(xs) <= _VALUE_TICKS:
        ax.set_xticks(list(xs), [f"{v:.4g}" for v in xs])
        ax.minorticks_off()
    if len(ys) <= _VALUE_TICKS:
        ax.set_yticks(list(ys), [f"{v:.4g}" for v in ys])
        ax.minorticks_off()


def _colormap() -> Any:
    from matplotlib import colormaps

    return colormaps["viridis"]


def _line_figure(grid: _Grid, column: str) -> Figure:
    """One axis: the quantity against the axis (verdicts as coloured markers)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    quantity = next(q for q in QUANTITIES if q.column == column)
    xs = grid.values[0]
    ys = [grid.index.get((i,), {}).get(column) for i in range(len(xs))]
    fig = Figure(figsize=(5.2, 2.4))
    ax = fig.subplots()
    colours = {name: c for name, c, _ in VERDICT_STYLE}
    if column == "verdict":
        ax.scatter(
            xs,
            [0] * len(xs),
            c=[colours.get(str(v), colours["missing"]) for v in ys],
            s=30,
            marker="s",
        )
        ax.set_yticks([])
        ax.legend(
            handles=[Patch(facecolor=c, label=label) for _, c, label in VERDICT_STYLE],
            loc="upper center",
            ncol=5,
            bbox_to_anchor=(0.5, 1.25),
        )
    else:
        pts = [
            (x, float(v))
            for x, v in zip(xs, ys, strict=True)
            if isinstance(v, int | float) and math.isfinite(v)
        ]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3, color=_BLUE)
        ax.set_ylabel(quantity.label)
        if quantity.log:
            ax.set_yscale("log")
        ax.grid(True, color="#DDDDDD", linewidth=0.5)
    if grid.log[0]:
        ax.set_xscale("log")
    ax.set_xlabel(_axis_label(grid.paths[0]))
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.2, top=0.82)
    return fig


def _line_table(grid: _Grid, q: Quantity) -> ValueTable:
    """The values along the one axis of a line sweep, as a one-row table."""
    cells = tuple(
        _cell_text(q, grid.index.get((i,), {}).get(q.column)) for i in range(len(grid.values[0]))
    )
    return ValueTable(
        "", grid.paths[0], tuple(_value(v) for v in grid.values[0]), ((q.title, cells),)
    )


def _caption(quantity: Quantity) -> str:
    if quantity.column == "verdict":
        return (
            "Each cell is one point of the grid.  Lines mark where the closed-form tests stop "
            "holding: the paper's printed (23), which is not a valid certificate "
            "(docs/paper-errata.md#proposition-8), "
            "the corrected (23) and the exact pointwise test of the V2 analysis."
        )
    if quantity.column == "linearised_decay_rate":
        return (
            "The true decay rate of the linearised error dynamics (Floquet or exact "
            "eigenvalues); no certificate can exceed it."
        )
    if quantity.column == "speed_margin":
        return (
            "The largest factor k ≤ 100 by which the declared trajectory may be run faster "
            "with the claim still proved (below 1: how much slower would pass)."
        )
    if quantity.column == "rate_ratio":
        return "How much of the true (linearised) rate the certificate proves: 1 would be no loss."
    return "The best exponential rate of the error norm that a sound analysis proved at the point."


@dataclass(frozen=True, slots=True)
class _Section:
    title: str
    open: bool
    figures: tuple[SweepFigure, ...]


def render_sweep_figures(
    meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]
) -> list[_Section]:
    """Every figure of the report, grouped by axis pair (one section per pair)."""
    import matplotlib

    axes = meta["axes"]
    full = meta.get("metric") == "full"
    # Every map reads the same grid: index the rows (and parse the axis values) once.
    grid = _Grid.of(meta, rows)
    sections = []
    with matplotlib.rc_context(cast(Any, dict(_RC))):
        if len(axes) == 1:
            pairs: list[tuple[int, int]] = []
        else:
            pairs = list(itertools.combinations(range(len(axes)), 2))[:MAX_PAIRS]
        if not pairs:
            figs = []
            for q in QUANTITIES:
                key = f"line-{q.column}"
                if q.full_only and not full:
                    figs.append(SweepFigure(key, q.title, "", None, _full_only_note()))
                    continue
                figs.append(
                    SweepFigure(
                        key,
                        q.title,
                        _caption(q),
                        svg_of(_line_figure(grid, q.column), key),
                        None,
                        (_line_table(grid, q),),
                    )
                )
            sections.append(_Section(f"Along {axes[0]['path']}", True, tuple(figs)))
        for n, (a, b) in enumerate(pairs):
            # The longer axis horizontally reads best.
            x, y = (a, b) if len(axes[a]["values"]) >= len(axes[b]["values"]) else (b, a)
            figs = []
            for q in QUANTITIES:
                key = f"map-{x}-{y}-{q.column}"
                if q.full_only and not full:
                    figs.append(SweepFigure(key, q.title, "", None, _full_only_note()))
                    continue
                fig, titles, tables = _map_figure(grid, x, y, q.column)
                svg = _with_titles(svg_of(fig, key), titles)
                figs.append(SweepFigure(key, q.title, _caption(q), svg, None, tuple(tables)))
            title = f"{axes[x]['path']} × {axes[y]['path']}"
            sections.append(_Section(title, n == 0, tuple(figs)))
    return sections


def _full_only_note() -> str:
    return (
        "not drawn: --metric verdict proves each point only at the required rate "
        "(one LMI solve); run the sweep with --metric full for certified rates and speed margins"
    )


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def render_sweep_html(meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> str:
    """Render the sweep report as one HTML document.

    Parameters
    ----------
    meta
        The content of ``sweep.json`` (inputs, axes, metric, versions, runs, summary).
    rows
        The table's rows as mappings (column name → value); points not computed yet are simply
        absent (drawn grey).
    """
    import markupsafe

    sections = render_sweep_figures(meta, rows)
    summary = meta.get("summary") or {}
    counts = summary.get("counts") or {}
    problems = [
        r
        for r in sorted(rows, key=lambda r: int(r["point"]))
        if r.get("verdict") == "internal_error" or r.get("failure")
    ]
    coords = [str(a["path"]) for a in meta["axes"]]
    runs = []
    for r in meta.get("runs") or []:
        pps = r.get("points_per_second")
        runs.append(
            {
                "started": r.get("started", ""),
                "backend": f"{r.get('backend', '?')} × {r.get('workers', '?')}",
                "computed": r.get("computed", 0),
                "resumed_with": r.get("resumed_with", 0),
                "seconds": _fmt(r.get("seconds")),
                "rate": _fmt(pps, 3) if pps else "–",
                "machine": r.get("machine", ""),
            }
        )
    context = {
        "name": meta.get("name", ""),
        "input": meta.get("input", {}),
        "metric": meta.get("metric", ""),
        "analyses": ", ".join(meta.get("analyses") or []),
        "axes": [
            {
                "path": a["path"],
                "text": a.get("values_text", ""),
                "n": len(a["values"]),
                "log": a.get("log"),
            }
            for a in meta["axes"]
        ],
        "points": meta.get("points", len(rows)),
        "done": len(rows),
        "state": meta.get("state", ""),
        "exit_code": summary.get("exit_code"),
        "counts": [
            {"label": label, "n": counts.get(name, 0), "colour": colour}
            for name, colour, label in VERDICT_STYLE
            if name != "missing"
        ],
        "solves": _fmt(summary.get("solves_per_point"), 3),
        "mean_seconds": _fmt(summary.get("mean_point_seconds"), 3),
        "runs": runs,
        "versions": ", ".join(f"{k} {v}" for k, v in (meta.get("versions") or {}).items()),
        "sections": [
            {
                "title": s.title,
                "open": s.open,
                "figures": [
                    {
                        "key": f.key,
                        "title": f.title,
                        "caption": f.caption,
                        "missing": f.missing,
                        "svg": markupsafe.Markup(f.svg) if f.svg else None,
                        "tables": f.tables,
                    }
                    for f in s.figures
                ],
            }
            for s in sections
        ],
        "problems": [
            {
                "point": r["point"],
                "coords": ", ".join(f"{p}={r.get(f'{p}_exact')}" for p in coords),
                "verdict": r.get("verdict"),
                "reason": r.get("failure") or r.get("reason") or "",
            }
            for r in problems[:100]
        ],
        "problems_total": len(problems),
    }
    return jinja_environment().get_template("sweep.html.j2").render(context)


def write_sweep_report(
    path: str | Path, meta: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]
) -> None:
    """Render the report and write it atomically to ``path``."""
    write_atomic(path, render_sweep_html(meta, rows))
