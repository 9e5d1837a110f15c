"""What every figure module uses: the document's data, "not run", axes helpers, legends.

Nothing here runs an analysis: every curve is a number the analyses recorded (docs/verdicts.md#json)
or a series of :func:`omnicert.pipeline.figure_data`.  A figure whose data is missing raises
:class:`NotRunError`, and its slot says "not run" and why.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from omnicert.pipeline.output import CheckOutput, FigureData, SimulationSeries
from omnicert.report.content import NOT_RUN, fmt
from omnicert.report.figures.style import SMALLEST_FONT_PT, Layout

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


class NotRunError(Exception):
    """The data of a figure is missing; the message says which."""


def reason(output: CheckOutput, key: str) -> str:
    """The reason of analysis ``key``, or "" when the result has none."""
    a = output.analysis(key)
    return a.reason if a is not None else ""


def figure_data(output: CheckOutput) -> FigureData:
    """The result's figure data; :class:`NotRunError` without it."""
    if output.figure_data is None:
        raise NotRunError(f"{NOT_RUN}: the result has no figure data (re-run with a report)")
    return output.figure_data


def simulation(output: CheckOutput) -> SimulationSeries:
    """The simulated series; :class:`NotRunError` (with the simulation's reason) without them."""
    sim = figure_data(output).simulation
    if sim is None or not sim.t:
        why = reason(output, "simulation") or "the simulation was not run"
        raise NotRunError(f"{NOT_RUN}: {why}")
    return sim


def column(rows: Sequence[Sequence[float | None]], j: int) -> list[float]:
    """Column ``j`` of sampled rows, null as NaN (a gap in the line)."""
    return values([r[j] for r in rows])


def values(series: Sequence[float | None] | None) -> list[float]:
    """A sampled series, null as NaN (a gap in the line)."""
    return [math.nan if v is None else float(v) for v in series or ()]


def matrix(rows: Sequence[Sequence[float | None]]) -> list[list[float]]:
    """A matrix of the figure data, row by row, null as NaN."""
    return [values(r) for r in rows]


def factor_axis(ax: Axes, lo: float, hi: float) -> None:
    """Make ``ax`` a log axis of speed factors, plain labels (0.1, 0.2, 0.5, 1, ...), no minors."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ticks = [m * 10.0**e for e in range(-3, 4) for m in (1, 2, 5) if lo <= m * 10.0**e <= hi]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: fmt(v, 3)))
    ax.xaxis.set_minor_locator(NullLocator())


def factor_label(output: CheckOutput, what: str, layout: Layout) -> str:
    """The x label of a speed-factor axis: the factor is dimensionless; k = 1 in m/s."""
    rho = output.reference.max_planar_speed
    text = f"{what} (dimensionless): the declared trajectory run k times faster" + (
        f"; k = 1 is ρ* = {fmt(rho)} m/s" if rho else ""
    )
    return wrapped(text, layout.wrap(110, 58))


def declared_speed(ax: Axes) -> None:
    """The dotted vertical line at k = 1, under every other artist."""
    ax.axvline(1.0, color="black", linewidth=0.8, linestyle=":", zorder=0.5)


def note(ax: Axes, text: str) -> None:
    """Mark a panel that has no data, saying why in it."""
    ax.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        transform=ax.transAxes,
        wrap=True,
        fontsize=7.5,
        color="#555555",
    )
    # Tick marks and labels off on this panel alone: set_xticks([]) would empty the locator an
    # axis shares with its neighbour (sharey), and take the neighbour's scale with it.
    ax.tick_params(left=False, bottom=False, labelleft=False, labelbottom=False)
    ax.grid(False)


def wrapped(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters, between words."""
    return "\n".join(textwrap.wrap(text, width, break_long_words=False))


#: The white box behind a label drawn on the data (a bar's value), so no line runs through it.
LABEL_BOX: Mapping[str, Any] = {"facecolor": "white", "edgecolor": "none", "pad": 0.8}


#: Room under an axes for its tick labels and one line of x label [in].
BELOW_AXES_IN = 0.42


def legend_below(
    ax: Axes, layout: Layout, ncols_wide: int = 2, below: float = BELOW_AXES_IN, **kw: Any
) -> None:
    """A legend under ``ax``, outside its data (below its x label): never over a line.

    ``below`` is the room left under the axes for its tick labels and x label [in].
    """
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    height = ax.get_position().height * ax.get_figure().get_size_inches()[1]  # type: ignore[union-attr]
    ax.legend(
        handles,
        labels,
        loc="upper center",
        bbox_to_anchor=(0.5, -below / height),
        ncols=1 if layout.narrow else ncols_wide,
        fontsize=SMALLEST_FONT_PT,
        borderaxespad=0.0,
        **kw,
    )


def figure_legend_below(
    fig: Figure, axes: Sequence[Axes], layout: Layout, ncols: int, below: float = BELOW_AXES_IN
) -> None:
    """One legend for the lines of ``axes`` (each label once), under every panel of ``fig``."""
    seen: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    if not seen:
        return
    bottom = min(ax.get_position().y0 for ax in fig.axes)
    fig.legend(
        list(seen.values()),
        list(seen),
        loc="upper center",
        bbox_to_anchor=(0.5, bottom - below / fig.get_size_inches()[1]),
        ncols=min(len(seen), 1 if layout.narrow else ncols),
        fontsize=SMALLEST_FONT_PT,
        borderaxespad=0.0,
    )
