"""Fig. 7: the certified region Ω, projected on two planes, with the initial and simulated error.

The projection (shadow) of an ellipsoid {eᵀPe ≤ c} onto a coordinate plane is an ellipse; so
is its section with the other coordinates zero.  A panel whose data are far smaller than Ω is
zoomed to the data, and says so above it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.pipeline.output import CheckOutput, SimulationSeries
from omnicert.report.content import NOT_RUN, analysis_label, certificate_method, fmt, region_phrase
from omnicert.report.figures.common import (
    NotRunError,
    column,
    figure_data,
    figure_legend_below,
    matrix,
    simulation,
    values,
    wrapped,
)
from omnicert.report.figures.style import BLUE, PURPLE, RED, SMALLEST_FONT_PT, Layout

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["ZOOM_RATIO", "draw_region", "region_ellipse", "region_section", "region_view"]


def region_ellipse(
    P: Sequence[Sequence[float]], level: float, i: int, j: int, points: int = 181
) -> tuple[list[float], list[float]]:
    """Boundary of the projection of Ω = {eᵀPe ≤ c} onto the coordinates (e_i, e_j).

    The projection of an ellipsoid {eᵀPe ≤ c} onto a coordinate plane is the ellipse
    {zᵀ M⁻¹ z ≤ c} where M is the 2×2 block (i, j) of P⁻¹ (equivalently, M⁻¹ is the Schur
    complement of the other coordinates in P).  With M = LLᵀ its boundary is √c·L(cos θ, sin θ).
    """
    import numpy as np

    M = np.linalg.inv(np.asarray(P, dtype=float))[np.ix_([i, j], [i, j])]
    return _ellipse_from_shape(M, level, points)


def region_section(
    P: Sequence[Sequence[float]], level: float, i: int, j: int, points: int = 181
) -> tuple[list[float], list[float]]:
    """Boundary of the section of Ω with every coordinate but (e_i, e_j) zero: zᵀP_ij z = c."""
    import numpy as np

    M = np.linalg.inv(np.asarray(P, dtype=float)[np.ix_([i, j], [i, j])])
    return _ellipse_from_shape(M, level, points)


def _ellipse_from_shape(M: Any, level: float, points: int) -> tuple[list[float], list[float]]:
    """Boundary of {z : zᵀM⁻¹z ≤ c} for a 2×2 positive definite M: √c·L(cos θ, sin θ), M = LLᵀ."""
    import numpy as np

    L = np.linalg.cholesky(0.5 * (M + M.T))
    theta = np.linspace(0.0, 2.0 * math.pi, points)
    pts = math.sqrt(level) * (L @ np.vstack([np.cos(theta), np.sin(theta)]))
    return pts[0].tolist(), pts[1].tolist()


#: A panel of Fig. 7 is zoomed to the errors it shows when Ω's shadow is more than this many
#: times wider (in either coordinate) than the simulated error and e(0): the whole ellipse would
#: shrink the path to a dot.
ZOOM_RATIO = 10.0


def region_view(
    data: Sequence[tuple[Sequence[float], Sequence[float]]],
    shadow: tuple[Sequence[float], Sequence[float]],
    ratio: float = ZOOM_RATIO,
    margin: float = 0.15,
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The axis limits of a region panel zoomed to its data, or None to show all of Ω.

    Parameters
    ----------
    data
        (x, y) series that must stay visible: the simulated error, e(0), the origin.
    shadow
        The boundary of Ω's projection (:func:`region_ellipse`).
    ratio
        Zoom when the shadow's larger extent (x or y) exceeds ``ratio`` times the data's.
    margin
        The margin around the data, as a fraction of its extent on each side.

    Returns
    -------
    ((x0, x1), (y0, y1)) or None
        Limits around the data (each side padded by ``margin`` of the data's larger extent), or
        None when the whole shadow can be shown without hiding the data.
    """
    xs = [float(v) for series in data for v in series[0] if math.isfinite(float(v))]
    ys = [float(v) for series in data for v in series[1] if math.isfinite(float(v))]
    if not xs or not ys:
        return None
    span = max(max(xs) - min(xs), max(ys) - min(ys))
    extent = max(max(shadow[0]) - min(shadow[0]), max(shadow[1]) - min(shadow[1]))
    if span <= 0.0 or extent <= ratio * span:
        return None
    pad = margin * span
    return (min(xs) - pad, max(xs) + pad), (min(ys) - pad, max(ys) + pad)


def _fit_box(
    ax: Axes, fig: Figure, view: tuple[tuple[float, float], tuple[float, float]]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Widen ``view`` about its centre to the panel's shape: 1 m is as long on both axes."""
    pos = ax.get_position()
    width, height = fig.get_size_inches()
    shape = (pos.height * height) / (pos.width * width)
    (x0, x1), (y0, y1) = view
    sx, sy = x1 - x0, y1 - y0
    sx, sy = max(sx, sy / shape), max(sy, sx * shape)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return (cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2)


def _outside_note(
    ax: Axes,
    shadow: tuple[Sequence[float], Sequence[float]],
    names: Sequence[tuple[str, str]],
    layout: Layout,
) -> str:
    """Say above a zoomed panel that Ω's boundary lies outside it; return the shadow's extent."""
    extent = ", ".join(
        f"|{name}| ≤ {fmt(max(abs(v) for v in shadow[k]), 3)} {unit}"
        for k, (name, unit) in enumerate(names)
    )
    ax.set_title(
        "zoomed: Ω's boundary lies outside this view\n"
        + wrapped(f"(its shadow reaches {extent})", layout.wrap(60, 48)),
        fontsize=SMALLEST_FONT_PT,
        color="#333333",
    )
    return extent


#: The LMI's view when a result has region data but no LMI record.
_NOT_RUN_LMI = AnalysisResult("lmi", True, Status.SKIPPED, "", "", LmiRecord.null())


def draw_region(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 7: the certified region, on (e1x, e1y) and on (e1φ, e2φ)."""
    region = figure_data(output).region
    lmi = output.analysis("lmi")
    if region is None or region.P is None or region.level is None:
        ran = lmi is not None and lmi.status is not Status.SKIPPED
        why = lmi.reason if lmi is not None and ran else "LMI not run"
        raise NotRunError(f"{NOT_RUN}: no LMI region to draw ({why})")
    lmi_view = lmi if lmi is not None else _NOT_RUN_LMI
    P, level = matrix(region.P), float(region.level)
    e0 = values(region.initial_error) if region.initial_error is not None else None
    try:
        sim: SimulationSeries | None = simulation(output)
    except NotRunError:
        sim = None
    if layout.narrow:
        fig.subplots_adjust(left=0.2, right=0.95, top=0.9, bottom=0.26, hspace=0.75)
        panels = fig.subplots(2, 1)
    else:
        fig.subplots_adjust(left=0.09, right=0.99, top=0.84, bottom=0.3, wspace=0.3)
        panels = fig.subplots(1, 2)
    b = region.e23_bound
    traj = (
        [list(a) + list(b_) for a, b_ in zip(sim.e1 or (), sim.e2 or (), strict=False)]
        if sim is not None
        else []
    )
    zoomed: list[str] = []
    views: list[tuple[tuple[float, float], tuple[float, float]] | None] = []
    for ax, (i, j), names in zip(
        panels,
        ((0, 1), (2, 5)),
        ((("e1x", "m"), ("e1y", "m")), (("e1φ", "rad"), ("e2φ", "rad/s"))),
        strict=True,
    ):
        shadow = region_ellipse(P, level, i, j)
        ax.fill(*shadow, color=BLUE, alpha=0.15, linewidth=0)
        ax.plot(*shadow, color=BLUE, label="projection (shadow) of Ω")
        xs, ys = region_section(P, level, i, j)
        ax.plot(
            xs,
            ys,
            color=BLUE,
            linestyle="--",
            linewidth=0.9,
            label="section of Ω (other errors 0)",
        )
        shown: list[tuple[Sequence[float], Sequence[float]]] = [([0.0], [0.0])]
        if traj:
            shown.append((column(traj, i), column(traj, j)))
            ax.plot(*shown[-1], color=RED, linewidth=0.8, label="simulated e(t)")
        if e0 is not None:
            shown.append(([e0[i]], [e0[j]]))
            ax.plot(
                [e0[i]],
                [e0[j]],
                marker="*",
                markersize=9,
                color="black",
                linestyle="none",
                label="initial error e(0)",
            )
        if (i, j) == (2, 5) and b is not None:
            for sign in (1, -1):
                ax.axhline(
                    sign * float(b),
                    color=PURPLE,
                    linestyle=":",
                    linewidth=0.9,
                    label=f"|e23| ≤ b = {fmt(float(b))} rad/s" if sign > 0 else None,
                )
        ax.set_xlabel(f"{names[0][0]} [{names[0][1]}]")
        ax.set_ylabel(f"{names[1][0]} [{names[1][1]}]")
        ax.ticklabel_format(style="sci", scilimits=(-3, 4))
        view = region_view(shown, shadow) if len(shown) > 1 else None
        views.append(view)
        if view is not None:
            extent = _outside_note(ax, shadow, names, layout)
            zoomed.append(f"({names[0][0]}, {names[1][0]}): the shadow reaches {extent}")
    for n, (ax, view) in enumerate(zip(panels, views, strict=True)):
        if view is not None:
            # (e1x, e1y) keeps equal scales: widen the view to the panel's shape, since fixed
            # limits and an equal aspect on "datalim" would conflict.
            ax.set_xlim(*(_fit_box(ax, fig, view)[0] if n == 0 else view[0]))
            ax.set_ylim(*(_fit_box(ax, fig, view)[1] if n == 0 else view[1]))
    if views[0] is None:
        panels[0].set_aspect("equal", adjustable="datalim")
    figure_legend_below(fig, [panels[1]], layout, ncols=3)
    caption = (
        f"The certified region of the {analysis_label('lmi', lmi_view)}, "
        f"{region_phrase('lmi', lmi_view)}, "
        "projected on (e1x, e1y) and on (e1φ, e2φ)"
    )
    if certificate_method(lmi_view) == "periodic":
        caption += " and drawn at t = 0, with P(0)"
    if e0 is not None:
        rec = lmi_view.record
        inside = rec.initial_error_inside if isinstance(rec, LmiRecord) else None
        caption += ", with the initial error" + (" (inside Ω)" if inside else "")
    if sim is not None:
        caption += " and the simulated error, which stays inside (Ω is invariant)"
    caption += (
        ". The shaded shadow holds every point of Ω; the dashed section is Ω with the other "
        "four errors zero, so a point inside the shadow but outside the section need not be in Ω."
    )
    if zoomed:
        what = "the simulated error" if traj else "the initial error"
        caption += (
            f" Zoomed to {what} where Ω is far larger, so that it can be seen; Ω's boundary "
            "then lies outside the view (" + "; ".join(zoomed) + ")."
        )
    return caption
