"""The robust analysis' figure: the certified error envelope over the plant box's simulations."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from omnicert.analyses.robust import RobustRecord
from omnicert.pipeline.output import CheckOutput, RobustSeries
from omnicert.report.content import NOT_RUN, fmt
from omnicert.report.figures.common import (
    NotRunError,
    figure_data,
    legend_below,
    reason,
    values,
)
from omnicert.report.figures.style import BLUE, GREY, RED, Layout

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["draw_robust"]


def _robust_series(output: CheckOutput) -> RobustSeries:
    series = figure_data(output).robust
    if series is None or not series.t:
        why = reason(output, "robust") or "the robust analysis was not run"
        raise NotRunError(f"{NOT_RUN}: {why}")
    return series


def draw_robust(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Certified ‖e1,xy‖ envelope over the simulated ones at the box's corners and samples."""
    series = _robust_series(output)
    if layout.narrow:
        fig.subplots_adjust(left=0.19, right=0.97, top=0.97, bottom=0.45)
    else:
        fig.subplots_adjust(left=0.09, right=0.98, top=0.97, bottom=0.3)
    ax = fig.subplots()
    t = values(series.t)
    floor = 1e-3 * max(series.ultimate or 0.0, series.simulated_worst or 0.0, 1e-9)

    def mm(values: Sequence[float | None]) -> list[float]:
        return [1e3 * max(float(v), floor) if v is not None else math.nan for v in values]

    for i, corner in enumerate(series.corners or ()):
        ax.plot(
            t,
            mm(corner),
            color=BLUE,
            linewidth=0.7,
            alpha=0.8,
            label="simulated, box corners" if i == 0 else None,
        )
    if series.samples_max:
        ax.plot(
            t,
            mm(series.samples_max),
            color=GREY,
            linewidth=0.7,
            label="simulated, max over samples",
        )
    if series.certified:
        ax.plot(
            values(series.t_certified) or t,
            mm(series.certified),
            color=RED,
            linewidth=1.6,
            label="certified envelope",
        )
    if series.ultimate is not None:
        ax.axhline(
            1e3 * series.ultimate,
            color=RED,
            linestyle="--",
            linewidth=0.9,
            label="certified ultimate bound",
        )
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖e1,xy‖ [mm]")
    legend_below(ax, layout)
    a = output.analysis("robust")
    rec = a.record if a is not None and isinstance(a.record, RobustRecord) else None
    cc = rec.cross_check if rec is not None else None
    caption = (
        f"Position error ‖(e11, e12)‖ of {series.robots} simulated robots of the plant: box "
        "(every corner, and seeded samples)"
    )
    if rec is not None and rec.position_error_mm is not None:
        worst = 1e3 * cc.worst_position_error if cc is not None else None
        caption += (
            f", under the certified envelope (proved invariant ellipsoids); steady state: "
            f"certified {fmt(rec.position_error_mm)} mm, worst simulated "
            f"{fmt(worst)} mm"
        )
        if rec.conservatism_ratio is not None:
            caption += f", ratio {fmt(rec.conservatism_ratio, 3)}"
    else:
        caption += "; no ultimate bound is certified"
    return caption + "."
