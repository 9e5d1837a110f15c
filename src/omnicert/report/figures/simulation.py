"""The figures of the simulation: the path in the plane, the wheel torques, the tracking errors.

The paper's Figs. 2-6, from the simulated series of the figure data.  Every axis has its
unit; the errors are split by unit (position [m], heading [rad], velocity [m/s], yaw rate
[rad/s]) so that no axis mixes two.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from omnicert.analyses.records import ComparisonRecord, SimulationRecord
from omnicert.pipeline.output import CheckOutput
from omnicert.report.content import NOT_RUN, analysis_label, fmt, torque_bound_phrase, wheel_limit
from omnicert.report.content.text import _largest
from omnicert.report.figures.common import (
    column,
    figure_legend_below,
    legend_below,
    note,
    simulation,
    values,
)
from omnicert.report.figures.style import BLUE, COMPONENTS, GREY, RED, WHEELS, Layout

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["draw_errors", "draw_path", "draw_torques"]


def _record(output: CheckOutput) -> SimulationRecord | None:
    a = output.analysis("simulation")
    return a.record if a is not None and isinstance(a.record, SimulationRecord) else None


def _comparison(output: CheckOutput) -> ComparisonRecord | None:
    rec = _record(output)
    return rec.comparison if rec is not None else None


def draw_path(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 1: the robot's path in the plane beside the reference (paper Fig. 2)."""
    sim = simulation(output)
    if layout.narrow:
        fig.subplots_adjust(left=0.17, right=0.97, top=0.98, bottom=0.42)
    else:
        fig.subplots_adjust(left=0.09, right=0.62, top=0.97, bottom=0.15)
    ax = fig.subplots()
    ref = sim.pose_ref or ()
    pose = sim.pose or ()
    ax.plot(
        column(ref, 0),
        column(ref, 1),
        color=GREY,
        linewidth=4.0,
        alpha=0.8,
        solid_capstyle="butt",
        label="reference q*",
        zorder=1,
    )
    ax.plot(column(pose, 0), column(pose, 1), color=BLUE, label="passive law (29)")
    comp = _comparison(output)
    ct_drawn = bool(sim.ct_pose)
    if ct_drawn and sim.ct_pose:
        ax.plot(
            column(sim.ct_pose, 0),
            column(sim.ct_pose, 1),
            color=RED,
            linestyle="-.",
            label=f"computed torque, kp = {fmt(comp.kp if comp else None)}",
        )
    ax.plot(
        column(pose[:1], 0),
        column(pose[:1], 1),
        marker="o",
        color=BLUE,
        linestyle="none",
        label="robot at t = 0",
    )
    ax.plot(
        column(ref[:1], 0),
        column(ref[:1], 1),
        marker="s",
        color="black",
        linestyle="none",
        label="reference at t = 0",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if layout.narrow:
        legend_below(ax, layout)
    else:
        ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5))
    horizon = (sim.t or (None,))[-1]
    start = (
        "the declared initial state"
        if output.spec.initial_state is not None
        else "the reference (no initial state declared)"
    )
    caption = (
        f"The robot's path in the plane over {fmt(horizon)} s from {start} "
        "(paper Fig. 2): model (4) under the passive law (29)"
    )
    if ct_drawn:
        caption += (
            " and under classical computed torque tuned to the same peak wheel torque "
            f"({fmt(comp.matched_peak_wheel_torque if comp else None)} N m)"
        )
    elif comp is not None and comp.reason:
        caption += f"; computed-torque comparison {NOT_RUN}: {comp.reason}"
    return caption + "."


def _torque_panel(
    ax: Axes,
    t: Sequence[float],
    tau: Sequence[Sequence[float | None]],
    limit: float | None,
    title: str,
) -> None:
    for j in range(3):
        ax.plot(t, column(tau, j), color=WHEELS[j], linestyle=COMPONENTS[j][1], label=f"τ{j + 1}")
    if limit is not None:
        for sign in (1, -1):
            ax.axhline(
                sign * limit,
                color="black",
                linewidth=0.9,
                linestyle=(0, (4, 2)),
                label="limit ±" + fmt(limit) + " N m" if sign > 0 else None,
            )
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("wheel torque [N m]")


def draw_torques(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 2: the wheel torques under (29) and under computed torque (paper Figs. 3 and 4)."""
    sim = simulation(output)
    limit = wheel_limit(output)
    if layout.narrow:
        fig.subplots_adjust(left=0.17, right=0.97, top=0.95, bottom=0.17, hspace=0.55)
        first, second = fig.subplots(2, 1, sharey=True)
    else:
        fig.subplots_adjust(left=0.08, right=0.99, top=0.91, bottom=0.3, wspace=0.12)
        first, second = fig.subplots(1, 2, sharey=True)
    _torque_panel(first, values(sim.t), sim.torque or (), limit, "passive law (29) (paper Fig. 3)")
    comp = _comparison(output)
    if sim.ct_torque:
        _torque_panel(
            second, values(sim.ct_t), sim.ct_torque, limit, "computed torque (paper Fig. 4)"
        )
        second.tick_params(labelleft=True)
    else:
        why = (comp.reason if comp is not None else None) or "no initial state"
        note(second, f"computed torque {NOT_RUN}:\n{why}")
    figure_legend_below(fig, [first], layout, ncols=4)
    rec = _record(output)
    peak = (rec.peak_wheel_torque if rec is not None else None) or ()
    caption = "Wheel torques over time"
    if peak:
        caption += f"; peak |τ| = {fmt(_largest(peak))} N m under (29)"
    caption += (
        f", limit ±{fmt(limit)} N m drawn" if limit is not None else ", no torque limit declared"
    )
    lmi = output.analysis("lmi")
    lmi_bound = torque_bound_phrase("lmi", lmi)
    if lmi_bound:
        caption += f"; the {analysis_label('lmi', lmi)} certifies {lmi_bound}"
    return caption + "."


#: The four error panels: (series, component indices, y label, title); one unit each.
_ERROR_PANELS = (
    ("e1", (0, 1), "position error [m]", "position error e1 (paper Fig. 5)"),
    ("e1", (2,), "heading error [rad]", ""),
    ("e2", (0, 1), "velocity error [m/s]", "velocity error e2 (paper Fig. 6)"),
    ("e2", (2,), "yaw-rate error [rad/s]", ""),
)
_COMPONENT_NAMES = {"e1": ("e1x", "e1y", "e1φ"), "e2": ("e2x", "e2y", "e2φ")}


def draw_errors(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 3: the tracking errors, one panel per unit (paper Figs. 5 and 6)."""
    sim = simulation(output)
    series = {"e1": sim.e1 or (), "e2": sim.e2 or ()}
    if layout.narrow:
        fig.subplots_adjust(left=0.2, right=0.8, top=0.96, bottom=0.07, hspace=0.5)
        grid = fig.subplots(4, 1, sharex=True)
        panels = list(grid)
    else:
        fig.subplots_adjust(left=0.09, right=0.9, top=0.93, bottom=0.12, hspace=0.3, wspace=0.5)
        grid = fig.subplots(2, 2, sharex=True)
        panels = [grid[0][0], grid[1][0], grid[0][1], grid[1][1]]
    for ax, (key, comps, ylabel, title) in zip(panels, _ERROR_PANELS, strict=True):
        for j in comps:
            colour, style = COMPONENTS[j]
            ax.plot(
                values(sim.t),
                column(series[key], j),
                color=colour,
                linestyle=style,
                label=_COMPONENT_NAMES[key][j],
            )
        ax.axhline(0.0, color="black", linewidth=0.5)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        if title:
            ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.2)
    for ax in (panels[-1],) if layout.narrow else (panels[-1], panels[1]):
        ax.set_xlabel("t [s]")
        ax.tick_params(labelbottom=True)
    rec = _record(output)
    caption = (
        "Tracking errors under (29), one panel per unit: position [m] and heading [rad] "
        "errors e1, velocity [m/s] and yaw-rate [rad/s] errors e2"
    )
    if rec is not None and rec.final_error is not None:
        caption += (
            f"; ‖e‖ falls from {fmt(rec.initial_error)} to {fmt(rec.final_error)} "
            f"in {fmt((sim.t or (None,))[-1])} s"
        )
    if rec is not None and rec.settling_time is not None:
        caption += f"; 2 % settling time of ‖e1‖ {fmt(rec.settling_time)} s"
    return caption + "."
