"""The report's figures, drawn from a result document and its ``figure_data`` only.

Nothing here runs an analysis: every curve is a number the analyses recorded (docs/verdicts.md#json)
or a series of :mod:`omnicert.pipeline.figure_data`.  Figures are built with the
object-oriented matplotlib API (``matplotlib.figure.Figure``, no pyplot, so no global state)
inside an ``rc_context`` and written as SVG with a fixed ``svg.hashsalt`` and no date, so the
same document gives the same bytes.  Text is drawn as glyph paths, so that the HTML and the
Typst PDF show the same fonts whatever the viewer has installed.

A figure whose data is missing is not drawn; its slot says "not run" and why.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from omnicert.pipeline.speed_grid import largest_sound_margin
from omnicert.report.content import (
    NOT_RUN,
    analysis_label,
    certificate_method,
    fmt,
    min_rate,
    region_phrase,
    speed_margin_phrase,
    torque_bound_phrase,
    wheel_limit,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "FIGURE_KEYS",
    "OPTIONAL_FIGURE_KEYS",
    "ZOOM_RATIO",
    "RenderedFigure",
    "region_ellipse",
    "region_section",
    "region_view",
    "render_figures",
]

#: Figure keys in the report's order.
FIGURE_KEYS = ("path", "torques", "errors", "detp", "speed_margins", "decay_rate", "region")
#: Figures drawn only when their analysis ran (after those of :data:`FIGURE_KEYS`): the robust
#: envelope, for a spec with ``plant:``.
OPTIONAL_FIGURE_KEYS = ("robust",)

#: Text width of the PDF page is 6.7 in; every figure is drawn at this width.
_WIDTH = 6.6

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
_BLUE, _RED, _GREEN, _YELLOW, _CYAN, _PURPLE, _GREY = (
    TOL_BRIGHT[c] for c in ("blue", "red", "green", "yellow", "cyan", "purple", "grey")
)
_WHEELS = (_BLUE, _RED, _GREEN)
_COMPONENTS = ((_BLUE, "-"), (_RED, "--"), (_GREEN, "-."))

_RC: Mapping[str, Any] = {
    "svg.hashsalt": "omnicert-report",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.0,
    "legend.fontsize": 7.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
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
        The inline SVG (no XML prolog, ids prefixed by the key), or None when not drawn.
    missing
        Why it was not drawn ("not run: ..."), or None.
    """

    key: str
    number: int
    title: str
    caption: str
    svg: str | None
    missing: str | None


class _NotRunError(Exception):
    """The data of a figure is missing; the message says which."""


# ---- data access ---------------------------------------------------------------------------


def _record(document: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    analyses = document.get("analyses") or {}
    record = analyses.get(key) or {}
    return record if isinstance(record, Mapping) else {}


def _figure_data(document: Mapping[str, Any]) -> Mapping[str, Any]:
    fd = document.get("figure_data")
    if not isinstance(fd, Mapping):
        raise _NotRunError(f"{NOT_RUN}: the result has no figure data (re-run with a report)")
    return fd


def _simulation(document: Mapping[str, Any]) -> Mapping[str, Any]:
    sim = _figure_data(document).get("simulation")
    if not isinstance(sim, Mapping) or not sim.get("t"):
        why = _record(document, "simulation").get("reason") or "the simulation was not run"
        raise _NotRunError(f"{NOT_RUN}: {why}")
    return sim


def _column(rows: Sequence[Sequence[float | None]], j: int) -> list[float]:
    return [math.nan if r[j] is None else float(r[j]) for r in rows]  # type: ignore[arg-type]


def _factor_axis(ax: Axes, lo: float, hi: float) -> None:
    """Make ``ax`` a log axis of speed factors, plain labels (0.1, 0.2, 0.5, 1, ...), no minors."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ticks = [m * 10.0**e for e in range(-3, 4) for m in (1, 2, 5) if lo <= m * 10.0**e <= hi]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: fmt(v, 3)))
    ax.xaxis.set_minor_locator(NullLocator())


def _speed_note(document: Mapping[str, Any]) -> str:
    """Say what k = 1 is, physically, for axis labels."""
    rho = (document.get("reference") or {}).get("max_planar_speed")
    return f"; k = 1 is ρ* = {fmt(rho)} m/s" if rho else ""


def _declared_speed(ax: Axes) -> None:
    ax.axvline(1.0, color="black", linewidth=0.8, linestyle=":", zorder=1)


def _note(ax: Axes, text: str) -> None:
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
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)


# ---- the figures ---------------------------------------------------------------------------


def _fig_path(document: Mapping[str, Any], fig: Figure) -> str:
    sim = _simulation(document)
    ax = fig.subplots()
    ref = sim["pose_ref"]
    ax.plot(
        _column(ref, 0),
        _column(ref, 1),
        color=_GREY,
        linewidth=4.0,
        alpha=0.8,
        solid_capstyle="butt",
        label="reference q*",
        zorder=1,
    )
    ax.plot(_column(sim["pose"], 0), _column(sim["pose"], 1), color=_BLUE, label="passive law (29)")
    comp = _record(document, "simulation").get("comparison") or {}
    ct_drawn = bool(sim.get("ct_pose"))
    if ct_drawn:
        ax.plot(
            _column(sim["ct_pose"], 0),
            _column(sim["ct_pose"], 1),
            color=_RED,
            linestyle="-.",
            label=f"computed torque, kp = {fmt(comp.get('kp'))}",
        )
    ax.plot(
        [sim["pose"][0][0]],
        [sim["pose"][0][1]],
        marker="o",
        color=_BLUE,
        linestyle="none",
        label="robot at t = 0",
    )
    ax.plot(
        [ref[0][0]],
        [ref[0][1]],
        marker="s",
        color="black",
        linestyle="none",
        label="reference at t = 0",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5))
    horizon = sim["t"][-1]
    caption = (
        f"The robot's path in the plane over {fmt(horizon)} s from the declared initial state "
        "(paper Fig. 2): model (4) under the passive law (29)"
    )
    if ct_drawn:
        caption += (
            " and under classical computed torque tuned to the same peak wheel torque "
            f"({fmt(comp.get('matched_peak_wheel_torque'))} N m)"
        )
    elif comp.get("reason"):
        caption += f"; computed-torque comparison {NOT_RUN}: {comp['reason']}"
    return caption + "."


def _torque_panel(
    ax: Axes, t: Sequence[float], tau: Sequence[Sequence[float]], limit: float | None, title: str
) -> None:
    for j in range(3):
        ax.plot(
            t, _column(tau, j), color=_WHEELS[j], linestyle=_COMPONENTS[j][1], label=f"τ{j + 1}"
        )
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


def _fig_torques(document: Mapping[str, Any], fig: Figure) -> str:
    sim = _simulation(document)
    limit = wheel_limit(document)
    left, right = fig.subplots(1, 2, sharey=True)
    _torque_panel(left, sim["t"], sim["torque"], limit, "passive law (29) (paper Fig. 3)")
    left.set_ylabel("wheel torque [N m]")
    comp = _record(document, "simulation").get("comparison") or {}
    if sim.get("ct_torque"):
        _torque_panel(right, sim["ct_t"], sim["ct_torque"], limit, "computed torque (paper Fig. 4)")
        right.tick_params(labelleft=True)
    else:
        _note(right, f"computed torque {NOT_RUN}:\n{comp.get('reason') or 'no initial state'}")
    left.legend(loc="upper right", ncols=2)
    peak = _record(document, "simulation").get("peak_wheel_torque") or []
    caption = "Wheel torques over time"
    if peak:
        caption += f"; peak |τ| = {fmt(max(peak))} N m under (29)"
    caption += (
        f", limit ±{fmt(limit)} N m drawn" if limit is not None else ", no torque limit declared"
    )
    lmi = _record(document, "lmi")
    lmi_bound = torque_bound_phrase("lmi", lmi)
    if lmi_bound:
        caption += f"; the {analysis_label('lmi', lmi)} certifies {lmi_bound}"
    return caption + "."


def _fig_errors(document: Mapping[str, Any], fig: Figure) -> str:
    sim = _simulation(document)
    left, right = fig.subplots(1, 2)
    for ax, key, names, title in (
        (left, "e1", ("x [m]", "y [m]", "φ [rad]"), "position error e1 (paper Fig. 5)"),
        (right, "e2", ("ẋ [m/s]", "ẏ [m/s]", "φ̇ [rad/s]"), "velocity error e2 (paper Fig. 6)"),
    ):
        for j in range(3):
            colour, style = _COMPONENTS[j]
            ax.plot(sim["t"], _column(sim[key], j), color=colour, linestyle=style, label=names[j])
        ax.axhline(0.0, color="black", linewidth=0.5)
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.legend(loc="lower right" if key == "e1" else "upper right")
    rec = _record(document, "simulation")
    caption = "Tracking errors under (29)"
    if rec.get("final_error") is not None:
        caption += (
            f": ‖e‖ falls from {fmt(rec.get('initial_error'))} to {fmt(rec['final_error'])} "
            f"in {fmt(sim['t'][-1])} s"
        )
    if rec.get("settling_time") is not None:
        caption += f"; 2 % settling time of ‖e1‖ {fmt(rec['settling_time'])} s"
    return caption + "."


def _quadratic(ax: Axes, eps: Sequence[float], g1: float, g2: float, g3: float, **kw: Any) -> None:
    ax.plot(eps, [-g1 * e * e + g2 * e + g3 for e in eps], **kw)


def _shade(ax: Axes, interval: Sequence[float] | None, colour: str, label: str) -> None:
    if interval is not None:
        ax.axvspan(interval[0], interval[1], color=colour, alpha=0.25, linewidth=0, label=label)


def _fig_detp(document: Mapping[str, Any], fig: Figure) -> str:
    paper = _record(document, "closed_form_paper")
    corr = _record(document, "closed_form_corrected")
    if paper.get("gamma1") is None and corr.get("v2_gamma1") is None:
        raise _NotRunError(f"{NOT_RUN}: the closed-form analyses were not run")
    v26 = paper.get("v26_corrected") or {}
    ends = [0.12]
    for iv in (
        paper.get("epsilon_interval"),
        corr.get("epsilon_interval"),
        v26.get("epsilon_interval"),
    ):
        if iv is not None:
            ends.append(1.4 * float(iv[1]))
    if corr.get("epsilon") is not None:
        ends.append(1.4 * float(corr["epsilon"]))
    top = max(ends)
    eps = [top * i / 200 for i in range(201)]
    left, right = fig.subplots(1, 2)
    if paper.get("gamma1") is not None:
        _quadratic(
            left,
            eps,
            paper["gamma1"],
            paper["gamma2"],
            paper["gamma3"],
            color=_RED,
            label="printed (28): −γ1ε² + γ2ε + γ3",
        )
        if paper.get("gamma2_half_restored") is not None:
            _quadratic(
                left,
                eps,
                paper["gamma1"],
                paper["gamma2_half_restored"],
                paper["gamma3"],
                color=_RED,
                linestyle=":",
                label="printed, γ2 with its ½ restored",
            )
        if v26.get("gamma1") is not None:
            _quadratic(
                left,
                eps,
                v26["gamma1"],
                v26["gamma2"],
                v26["gamma3"],
                color=_PURPLE,
                linestyle="--",
                label="V(26) derived correctly",
            )
        _shade(left, paper.get("epsilon_interval"), _RED, "admissible ε, printed")
        _shade(left, v26.get("epsilon_interval"), _PURPLE, "admissible ε, V(26)")
        left.axhline(0.0, color="black", linewidth=0.6)
        left.set_title("paper's V (26): not a certificate")
        left.legend(loc="lower left")
    else:
        _note(left, f"paper's closed form {NOT_RUN}")
    if corr.get("v2_gamma1") is not None:
        _quadratic(
            right,
            eps,
            corr["v2_gamma1"],
            corr["v2_gamma2"],
            0.0,
            color=_BLUE,
            label="corrected V2: −γ1′ε² + γ2′ε",
        )
        _shade(right, corr.get("epsilon_interval"), _BLUE, "admissible ε (det P > 0)")
        if corr.get("epsilon") is not None:
            right.axvline(
                corr["epsilon"],
                color=_BLUE,
                linestyle=":",
                linewidth=0.9,
                label=f"chosen ε = {fmt(corr['epsilon'])}",
            )
        right.axhline(0.0, color="black", linewidth=0.6)
        right.set_title("corrected V2 (docs/paper-errata.md#v2)")
        right.legend(loc="lower left")
    else:
        _note(right, f"corrected V2 coefficients {NOT_RUN}:\n{corr.get('reason') or ''}")
    for ax in (left, right):
        ax.set_xlabel("ε")
        ax.set_xlim(0.0, top)
    left.set_ylabel("det P (SI)")
    return (
        "det P of the Lyapunov bound as a quadratic in ε, at the declared speed: the paper's "
        "printed (28) and the same V (26) derived correctly (left), and the corrected V2 "
        "(right). Shaded: the ε interval where det P > 0; a panel with no shading has no "
        "admissible ε, so its bound proves nothing at this speed."
    )


def _bar_rows(document: Mapping[str, Any]) -> list[tuple[str, float | None, str, bool]]:
    paper = _record(document, "closed_form_paper")
    corr = _record(document, "closed_form_corrected")
    lmi = _record(document, "lmi")
    rows: list[tuple[str, float | None, str, bool]] = [
        ("(23) as printed", paper.get("eq23_speed_margin"), "unsound", False),
        ("γ3 > 0 as printed", paper.get("gamma3_speed_margin"), "unsound", False),
        ("(23) corrected", corr.get("eq23_speed_margin"), "sound", False),
        ("pointwise test", corr.get("pointwise_speed_margin"), "sound", False),
        (
            analysis_label("lmi", lmi) if lmi.get("status") not in (None, "skipped") else "LMI",
            lmi.get("speed_margin"),
            "sound",
            bool(lmi.get("speed_margin_capped")),
        ),
    ]
    rows.append(_linearised_reach(document))
    return rows


def _linearised_reach(document: Mapping[str, Any]) -> tuple[str, float | None, str, bool]:
    """Return the largest grid factor up to which the linearisation stays stable (the truth)."""
    label = "linearised stable"
    try:
        fd = _figure_data(document)
    except _NotRunError:
        return (label, None, "truth", False)
    factors = fd.get("speed_factors") or []
    rates = (fd.get("speed_curves") or {}).get("linearised_decay_rate")
    if not rates:
        return (label, None, "truth", False)
    reach: float | None = None
    for k, rate in zip(factors, rates, strict=False):
        if k < 1:
            continue
        if rate is None or rate <= 0:
            reach = reach if reach is not None else 0.0  # unstable at the declared speed
            break
        reach = k
    end = reach is not None and reach == max(factors)
    return (label, reach, "truth", end)


def _grid_end(document: Mapping[str, Any]) -> float | None:
    try:
        factors = _figure_data(document).get("speed_factors") or []
    except _NotRunError:
        return None
    return max(factors) if factors else None


#: Width of a character of the bar labels (7 pt DejaVu Sans, digits and spaces) [in]: a little
#: more than the average, so that a label always fits.
_LABEL_CHAR_WIDTH = 0.06


def _room_for_labels(lo: float, labels: Sequence[tuple[float, str]], fig: Figure) -> float:
    """The right end of a log axis from ``lo`` that shows every label starting at its x.

    A label of n characters at x needs log10(hi/x) ≥ f·log10(hi/lo), f its share of the axis
    width: log10(hi) ≥ (log10 x − f·log10 lo)/(1 − f).  At least 3, and 4 times every x, as
    before labels were measured.
    """
    pos = _MARGINS["speed_margins"]
    width = fig.get_size_inches()[0] * (pos["right"] - pos["left"])
    top = math.log10(3.0)
    for x, text in labels:
        f = min(0.6, len(text) * _LABEL_CHAR_WIDTH / width)
        top = max(top, math.log10(4.0 * x / 1.06), (math.log10(x) - f * math.log10(lo)) / (1 - f))
    return float(10.0**top)


def _fig_speed_margins(document: Mapping[str, Any], fig: Figure) -> str:
    rows = _bar_rows(document)
    if all(r[1] is None for r in rows):
        raise _NotRunError(f"{NOT_RUN}: no analysis computed a speed margin")
    ax = fig.subplots()
    present = [(float(k), ended) for _n, k, _kind, ended in rows if k is not None and k > 0]
    lo = min([0.5] + [0.6 * k for k, _ in present])
    rho = (document.get("reference") or {}).get("max_planar_speed")

    def label(k: float, open_ended: bool) -> str:
        text = ("≥ " if open_ended else "") + f"×{fmt(k)}"
        return text + (f"  ({fmt(k * rho)} m/s)" if rho else "")

    hi = _room_for_labels(lo, [(1.06 * k, label(k, ended)) for k, ended in present], fig)
    colours = {"unsound": _GREY, "sound": _BLUE, "truth": _GREEN}
    for i, (_name, k, kind, open_ended) in enumerate(rows):
        y = len(rows) - 1 - i
        if k is None:
            ax.text(lo * 1.05, y, NOT_RUN, va="center", fontsize=7, color="#555555")
            continue
        if k <= 0:
            text = (
                "unstable at the declared speed"
                if kind == "truth"
                else "0: fails at the declared speed and every slower one tried"
            )
            ax.text(lo * 1.05, y, text, va="center", fontsize=7, color="#555555")
            continue
        ax.barh(
            y,
            k - lo,
            left=lo,
            height=0.6,
            color=colours[kind],
            hatch="///" if kind == "unsound" else None,
            edgecolor="white",
            linewidth=0,
        )
        ax.text(k * 1.06, y, label(k, open_ended), va="center", fontsize=7)
    ax.set_yticks(range(len(rows)), [f"{r[0]} ({r[2]})" for r in reversed(rows)])
    _factor_axis(ax, lo, hi)
    ax.grid(axis="y", visible=False)
    _declared_speed(ax)
    ax.text(1.0, len(rows) - 0.5, " declared speed (k = 1)", fontsize=7, va="bottom")
    ax.set_ylim(-0.6, len(rows) - 0.1)
    ax.set_xlabel(
        f"largest speed factor k (the declared trajectory run k times faster"
        f"{_speed_note(document)})"
    )
    caption = (
        "Largest speed for which each bound holds, as a factor k of the declared speed, with "
        "the planar speed it means. Grey hatched bars are the paper's printed tests (unsound, "
        "shown for comparison only); blue bars are sound certificates; the green bar is the "
        "truth: the linearised error dynamics are stable at every speed of the report's grid "
        f"up to that factor (a “≥” bar reaches the grid's end, k = {fmt(_grid_end(document))}). No "
        "sound certificate can hold where the linearisation is unstable."
    )
    held = _margins_held(document)
    if held:
        caption += " What each sound margin holds at: " + "; ".join(held) + "."
    end, largest = _grid_end(document), largest_sound_margin(document.get("analyses") or {})
    truth_at_end = rows[-1][3]  # the truth is stable up to the grid's end
    if end is not None and largest is not None and truth_at_end and end < largest:
        caption += (
            f" This result's grid ends at k = {fmt(end)}, below the largest sound margin "
            f"×{fmt(largest)}: the truth beyond it was not computed, so its bar stops short of "
            "what it may reach (omnicert check --report now extends the grid past every margin)."
        )
    return caption


def _margins_held(document: Mapping[str, Any]) -> list[str]:
    """Each sound analysis's speed margin with what it holds at (the caption's last sentence)."""
    out = []
    for key in ("closed_form_corrected", "lmi"):
        r = _record(document, key)
        if r.get("status") in (None, "skipped", "failed"):
            continue
        if r.get("speed_margin") is None and not r.get("speed_margin_reason"):
            continue
        which = f" ({r['test']} test)" if key == "closed_form_corrected" and r.get("test") else ""
        out.append(f"{analysis_label(key, r)}{which} {speed_margin_phrase(r)}")
    return out


def _fig_decay_rate(document: Mapping[str, Any], fig: Figure) -> str:
    fd = _figure_data(document)
    factors = list(fd.get("speed_factors") or [])
    curves = fd.get("speed_curves") or {}
    lin, lmi = curves.get("linearised_decay_rate"), curves.get("lmi_local_decay_rate")
    if not factors or (lin is None and lmi is None):
        raise _NotRunError(f"{NOT_RUN}: the linearised and LMI analyses were not run")
    ax = fig.subplots()

    def series(values: Sequence[float | None]) -> list[float]:
        return [math.nan if v is None else float(v) for v in values]

    if lin is not None:
        ax.plot(
            factors,
            series(lin),
            color=_GREEN,
            linewidth=3.0,
            alpha=0.55,
            label="linearised truth (Floquet / eigenvalues)",
        )
    if lmi is not None:
        ax.plot(
            factors,
            series(lmi),
            color=_BLUE,
            linestyle="--",
            marker=".",
            markersize=4,
            label="common-P LMI, certified local rate at each k (proved)",
        )
    lmi_rec = _record(document, "lmi")
    corr = _record(document, "closed_form_corrected")
    if lmi_rec.get("decay_rate") is not None:
        ax.plot(
            [1.0],
            [lmi_rec["decay_rate"]],
            marker="D",
            color=_BLUE,
            linestyle="none",
            label=(
                f"{analysis_label('lmi', lmi_rec)} on "
                f"{'Ω(t)' if certificate_method(lmi_rec) == 'periodic' else 'Ω'} at the declared "
                f"speed: {fmt(lmi_rec['decay_rate'])} 1/s"
            ),
        )
    if corr.get("decay_rate") is not None:
        ax.plot(
            [1.0],
            [corr["decay_rate"]],
            marker="^",
            color=_PURPLE,
            linestyle="none",
            label=f"V2 on Ω at the declared speed: {fmt(corr['decay_rate'])} 1/s",
        )
    # Issue 6: the certified rate of each LMI method beside the Floquet truth, when the periodic
    # P(t) ran.
    periodic_rate = lmi_rec.get("periodic_local_decay_rate")
    if periodic_rate is not None:
        ax.plot(
            [1.0],
            [periodic_rate],
            marker="s",
            color=_CYAN,
            linestyle="none",
            label=(
                f"periodic P(t), local (N = {lmi_rec.get('grid_intervals')}): "
                f"{fmt(periodic_rate)} 1/s"
            ),
        )
        common_rate = lmi_rec.get("common_local_decay_rate")
        if common_rate is not None:
            ax.plot(
                [1.0],
                [common_rate],
                marker="v",
                color=_YELLOW,
                linestyle="none",
                label=f"common P, local: {fmt(common_rate)} 1/s",
            )
    req = min_rate(document)
    if req > 0:
        ax.axhline(
            req,
            color=_RED,
            linestyle=(0, (4, 2)),
            linewidth=0.9,
            label=f"required min_decay_rate {fmt(float(req))} 1/s",
        )
    ax.axhline(0.0, color="black", linewidth=0.5)
    _declared_speed(ax)
    _factor_axis(ax, min(factors) / 1.15, max(factors) * 1.15)
    ax.set_xlabel(
        f"speed factor k (the declared trajectory run k times faster{_speed_note(document)})"
    )
    ax.set_ylabel("decay rate α [1/s]")
    ax.legend(loc="upper right")
    caption = (
        f"Exponential decay rate of the error against speed, on {len(factors)} speed factors "
        f"from {fmt(min(factors))} to {fmt(max(factors))}: the true rate of the linearised "
        "error dynamics beside the rate the common-P LMI proves for small errors at each speed "
        "(local, at that speed only); the markers at k = 1 are the rates proved at the declared "
        "speed, on the regions Ω that hold the initial error when one is declared."
    )
    gap = _worst_gap(lin, lmi)
    if gap is not None:
        caption += (
            f" Where both exist, the proved local rate is within {fmt(100 * gap, 2)} % of the "
            "truth (the curves overlap)."
            if gap < 0.02
            else f" The proved local rate falls up to {fmt(100 * gap, 2)} % below the truth."
        )
    if lmi is not None and any(v is None for v in lmi):
        caption += " Gaps in the LMI curve: no certificate found at that speed."
    return caption


def _worst_gap(
    lin: Sequence[float | None] | None, lmi: Sequence[float | None] | None
) -> float | None:
    """Largest relative shortfall of the proved rate below the true rate over the grid."""
    if lin is None or lmi is None:
        return None
    gaps = [
        (t - p) / t
        for t, p in zip(lin, lmi, strict=False)
        if t is not None and p is not None and t > 0
    ]
    return max(gaps) if gaps else None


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
    ax: Axes, shadow: tuple[Sequence[float], Sequence[float]], names: Sequence[tuple[str, str]]
) -> str:
    """Say above a zoomed panel that Ω's boundary lies outside it; return the shadow's extent."""
    extent = ", ".join(
        f"|{name}| ≤ {fmt(max(abs(v) for v in shadow[k]), 3)} {unit}"
        for k, (name, unit) in enumerate(names)
    )
    ax.set_title(
        f"zoomed: Ω's boundary lies outside this view\n(its shadow reaches {extent})",
        fontsize=6.5,
        color="#333333",
    )
    return extent


def _fig_region(document: Mapping[str, Any], fig: Figure) -> str:
    region = _figure_data(document).get("region")
    lmi = _record(document, "lmi")
    if not isinstance(region, Mapping) or region.get("P") is None or region.get("level") is None:
        why = lmi.get("reason") if lmi.get("status") not in (None, "skipped") else "LMI not run"
        raise _NotRunError(f"{NOT_RUN}: no LMI region to draw ({why})")
    P, level = region["P"], float(region["level"])
    e0 = region.get("initial_error")
    try:
        sim: Mapping[str, Any] | None = _simulation(document)
    except _NotRunError:
        sim = None
    panels = fig.subplots(1, 2)
    b = region.get("e23_bound")
    traj = (
        [list(a) + list(b_) for a, b_ in zip(sim["e1"], sim["e2"], strict=False)]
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
        ax.fill(*shadow, color=_BLUE, alpha=0.15, linewidth=0)
        ax.plot(*shadow, color=_BLUE, label="projection (shadow) of Ω")
        xs, ys = region_section(P, level, i, j)
        ax.plot(
            xs,
            ys,
            color=_BLUE,
            linestyle="--",
            linewidth=0.9,
            label="section of Ω (other errors 0)",
        )
        shown: list[tuple[Sequence[float], Sequence[float]]] = [([0.0], [0.0])]
        if traj:
            shown.append((_column(traj, i), _column(traj, j)))
            ax.plot(*shown[-1], color=_RED, linewidth=0.8, label="simulated e(t)")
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
                    color=_PURPLE,
                    linestyle=":",
                    linewidth=0.9,
                    label=f"|e23| ≤ b = {fmt(float(b))}" if sign > 0 else None,
                )
        ax.set_xlabel(f"{names[0][0]} [{names[0][1]}]")
        ax.set_ylabel(f"{names[1][0]} [{names[1][1]}]")
        ax.ticklabel_format(style="sci", scilimits=(-3, 4))
        view = region_view(shown, shadow) if len(shown) > 1 else None
        views.append(view)
        if view is not None:
            extent = _outside_note(ax, shadow, names)
            zoomed.append(f"({names[0][0]}, {names[1][0]}): the shadow reaches {extent}")
    if zoomed:
        fig.subplots_adjust(top=0.86)  # room for the two-line note above a zoomed panel
    for n, (ax, view) in enumerate(zip(panels, views, strict=True)):
        if view is not None:
            # (e1x, e1y) keeps equal scales: widen the view to the panel's shape, since fixed
            # limits and an equal aspect on "datalim" would conflict.
            ax.set_xlim(*(_fit_box(ax, fig, view)[0] if n == 0 else view[0]))
            ax.set_ylim(*(_fit_box(ax, fig, view)[1] if n == 0 else view[1]))
    if views[0] is None:
        panels[0].set_aspect("equal", adjustable="datalim")
    handles, labels = panels[1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncols=3, bbox_to_anchor=(0.5, 0.0))
    caption = (
        f"The certified region of the {analysis_label('lmi', lmi)}, {region_phrase('lmi', lmi)}, "
        "projected on (e1x, e1y) and on (e1φ, e2φ)"
    )
    if certificate_method(lmi) == "periodic":
        caption += " and drawn at t = 0, with P(0)"
    if e0 is not None:
        inside = lmi.get("initial_error_inside")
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


#: Fixed margins (fractions of the figure): constrained layout cost a second per report.
def _robust_series(document: Mapping[str, Any]) -> Mapping[str, Any]:
    series = _figure_data(document).get("robust")
    if not isinstance(series, Mapping) or not series.get("t"):
        why = _record(document, "robust").get("reason") or "the robust analysis was not run"
        raise _NotRunError(f"{NOT_RUN}: {why}")
    return series


def _fig_robust(document: Mapping[str, Any], fig: Figure) -> str:
    """Certified ‖e1,xy‖ envelope over the simulated ones at the box's corners and samples."""
    series = _robust_series(document)
    ax = fig.subplots()
    t = series["t"]
    floor = 1e-3 * max(series.get("ultimate") or 0.0, series.get("simulated_worst") or 0.0, 1e-9)

    def mm(values: Sequence[float | None]) -> list[float]:
        return [1e3 * max(float(v), floor) if v is not None else math.nan for v in values]

    for i, corner in enumerate(series["corners"]):
        ax.plot(
            t,
            mm(corner),
            color=_BLUE,
            linewidth=0.7,
            alpha=0.8,
            label="simulated, box corners" if i == 0 else None,
        )
    if series.get("samples_max"):
        ax.plot(
            t,
            mm(series["samples_max"]),
            color=_GREY,
            linewidth=0.7,
            label="simulated, max over samples",
        )
    if series.get("certified"):
        ax.plot(
            series.get("t_certified") or t,
            mm(series["certified"]),
            color=_RED,
            linewidth=1.6,
            label="certified envelope",
        )
    if series.get("ultimate") is not None:
        ax.axhline(
            1e3 * series["ultimate"],
            color=_RED,
            linestyle="--",
            linewidth=0.9,
            label="certified ultimate bound",
        )
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖e1,xy‖ [mm]")
    ax.legend(loc="lower left", ncol=2)
    rec = _record(document, "robust")
    cc = rec.get("cross_check") or {}
    ub = rec.get("ultimate_bound") or {}
    caption = (
        f"Position error ‖(e11, e12)‖ of {series.get('robots')} simulated robots of the plant: box "
        "(every corner, and seeded samples)"
    )
    if ub.get("position_error_mm") is not None:
        caption += (
            f", under the certified envelope (proved invariant ellipsoids); steady state: "
            f"certified {fmt(ub['position_error_mm'])} mm, worst simulated "
            f"{fmt(cc.get('worst_simulated_position_error_mm'))} mm"
        )
        if cc.get("conservatism_ratio") is not None:
            caption += f", ratio {fmt(cc['conservatism_ratio'], 3)}"
    else:
        caption += "; no ultimate bound is certified"
    return caption + "."


_MARGINS: Mapping[str, Mapping[str, float]] = {
    "path": {"left": 0.09, "right": 0.62, "bottom": 0.15, "top": 0.97},
    "torques": {"left": 0.08, "right": 0.99, "bottom": 0.16, "top": 0.91, "wspace": 0.12},
    "errors": {"left": 0.08, "right": 0.99, "bottom": 0.16, "top": 0.91, "wspace": 0.2},
    "detp": {"left": 0.1, "right": 0.99, "bottom": 0.15, "top": 0.92, "wspace": 0.25},
    "speed_margins": {"left": 0.25, "right": 0.97, "bottom": 0.17, "top": 0.97},
    "decay_rate": {"left": 0.08, "right": 0.98, "bottom": 0.15, "top": 0.97},
    "region": {"left": 0.09, "right": 0.99, "bottom": 0.3, "top": 0.93, "wspace": 0.25},
    "robust": {"left": 0.09, "right": 0.98, "bottom": 0.15, "top": 0.97},
}

_Builder = Callable[[Mapping[str, Any], "Figure"], str]

_BUILDERS: Mapping[str, tuple[str, tuple[float, float], _Builder]] = {
    "path": ("Path in the plane", (_WIDTH, 3.0), _fig_path),
    "torques": ("Wheel torques", (_WIDTH, 2.5), _fig_torques),
    "errors": ("Position and velocity errors", (_WIDTH, 2.5), _fig_errors),
    "detp": ("det P in ε: printed (28) and corrected V2", (_WIDTH, 2.7), _fig_detp),
    "speed_margins": ("Speed margin of each bound", (_WIDTH, 2.6), _fig_speed_margins),
    "decay_rate": ("Decay rate against speed", (_WIDTH, 2.8), _fig_decay_rate),
    "region": ("Region Ω and the initial error", (_WIDTH, 3.3), _fig_region),
    "robust": (
        "Certified and simulated tracking error over the plant: box",
        (_WIDTH, 2.8),
        _fig_robust,
    ),
}


# ---- SVG output ----------------------------------------------------------------------------

_ID = re.compile(r'\bid="([^"]+)"')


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


def svg_of(fig: Figure, prefix: str) -> str:
    """Inline-ready SVG of a figure, its ids prefixed with ``prefix`` (:func:`_clean_svg`)."""
    buf = io.StringIO()
    fig.savefig(
        buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None, "Type": None}
    )
    return _clean_svg(buf.getvalue(), prefix)


def render_figures(document: Mapping[str, Any]) -> tuple[RenderedFigure, ...]:
    """Draw every figure of the report that the document has data for.

    Returns one :class:`RenderedFigure` per key of :data:`FIGURE_KEYS`, in order, then one per
    key of :data:`OPTIONAL_FIGURE_KEYS` whose analysis ran; a figure whose data is missing has
    ``svg=None`` and says why in ``missing``.
    """
    import matplotlib
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure

    out = []
    # rc_context's stub types the keys as a Literal of every rcParam: pass the dict as Any.
    with matplotlib.rc_context(cast(Any, dict(_RC))):
        optional = tuple(
            k
            for k in OPTIONAL_FIGURE_KEYS
            if _record(document, k).get("status") not in (None, "skipped")
        )
        for number, key in enumerate(FIGURE_KEYS + optional, start=1):
            title, size, build = _BUILDERS[key]
            fig = Figure(figsize=size)
            FigureCanvasSVG(fig)  # the SVG backend, explicitly; pyplot is never imported
            fig.subplots_adjust(**_MARGINS[key])
            try:
                caption = build(document, fig)
            except _NotRunError as exc:
                out.append(RenderedFigure(key, number, title, "", None, str(exc)))
                continue
            out.append(RenderedFigure(key, number, title, caption, svg_of(fig, f"f{number}"), None))
    return tuple(out)
