"""The figures against speed: each bound's speed margin, and the decay rate over speed factors.

The speed factor k runs the declared trajectory k times faster (docs/verdicts.md#speed-margin);
it is dimensionless, and each axis says what k = 1 is in m/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from omnicert.pipeline.speed_grid import largest_sound_margin
from omnicert.report.content import (
    NOT_RUN,
    analysis_label,
    certificate_method,
    fmt,
    min_rate,
    speed_margin_phrase,
)
from omnicert.report.figures.common import (
    LABEL_BOX,
    NotRunError,
    declared_speed,
    factor_axis,
    factor_label,
    figure_data,
    legend_below,
    record,
)
from omnicert.report.figures.style import (
    BLUE,
    CYAN,
    GREEN,
    GREY,
    PURPLE,
    RED,
    SMALLEST_FONT_PT,
    YELLOW,
    Layout,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["bar_rows", "draw_decay_rate", "draw_speed_margins"]


def bar_rows(document: Mapping[str, Any]) -> list[tuple[str, float | None, str, bool]]:
    """The bars of Fig. 5: (name, largest factor or None, kind, open-ended), top to bottom.

    The kind is ``"unsound"`` (the paper's printed tests), ``"sound"`` or ``"truth"`` (the
    linearisation, :func:`linearised_reach`); open-ended bars reach a search cap or the grid.
    """
    paper = record(document, "closed_form_paper")
    corr = record(document, "closed_form_corrected")
    lmi = record(document, "lmi")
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
    rows.append(linearised_reach(document))
    return rows


def linearised_reach(document: Mapping[str, Any]) -> tuple[str, float | None, str, bool]:
    """The largest grid factor up to which the linearisation stays stable (the truth)."""
    label = "linearised stable"
    try:
        fd = figure_data(document)
    except NotRunError:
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
        factors = figure_data(document).get("speed_factors") or []
    except NotRunError:
        return None
    return max(factors) if factors else None


#: Width of a character of the bar labels (7 pt DejaVu Sans, digits and spaces) [in]: a little
#: more than the average, so that a label always fits.
_LABEL_CHAR_WIDTH = 0.06


def _room_for_labels(lo: float, labels: Sequence[tuple[float, str]], ax: Axes) -> float:
    """The right end of a log axis from ``lo`` that shows every label starting at its x.

    A label of n characters at x needs log10(hi/x) ≥ f·log10(hi/lo), f its share of the axis
    width: log10(hi) ≥ (log10 x − f·log10 lo)/(1 − f).  At least 3, and 4 times every x.
    """
    fig = ax.get_figure()
    width = ax.get_position().width * fig.get_size_inches()[0]  # type: ignore[union-attr]
    top = math.log10(3.0)
    for x, text in labels:
        f = min(0.75, len(text) * _LABEL_CHAR_WIDTH / width)
        top = max(top, math.log10(4.0 * x / 1.06), (math.log10(x) - f * math.log10(lo)) / (1 - f))
    return float(10.0**top)


#: A label on the bars' axes: centred on its row, on a white box that no grid or k = 1 line
#: crosses.
_BOXED: Mapping[str, Any] = {"va": "center", "bbox": LABEL_BOX}


def draw_speed_margins(document: Mapping[str, Any], fig: Figure, layout: Layout) -> str:
    """Fig. 5: the largest speed factor of each bound, as bars on a log axis."""
    rows = bar_rows(document)
    if all(r[1] is None for r in rows):
        raise NotRunError(f"{NOT_RUN}: no analysis computed a speed margin")
    if layout.narrow:  # the names above the bars: no room beside them
        fig.subplots_adjust(left=0.04, right=0.97, top=0.95, bottom=0.16)
    else:
        fig.subplots_adjust(left=0.25, right=0.97, top=0.93, bottom=0.19)
    ax = fig.subplots()
    present = [(float(k), ended) for _n, k, _kind, ended in rows if k is not None and k > 0]
    lo = min([0.5] + [0.6 * k for k, _ in present])
    rho = (document.get("reference") or {}).get("max_planar_speed")

    def label(k: float, open_ended: bool) -> str:
        text = ("≥ " if open_ended else "") + f"×{fmt(k)}"
        return text + (f"  ({fmt(k * rho)} m/s)" if rho else "")

    hi = _room_for_labels(lo, [(1.06 * k, label(k, ended)) for k, ended in present], ax)
    colours = {"unsound": GREY, "sound": BLUE, "truth": GREEN}
    step = 1.6 if layout.narrow else 1.0  # a row and the name above its bar
    text: dict[str, Any] = {"fontsize": SMALLEST_FONT_PT, **_BOXED}
    for i, (name, k, kind, open_ended) in enumerate(rows):
        y = step * (len(rows) - 1 - i)
        if layout.narrow:
            ax.text(lo * 1.02, y + 0.62, f"{name} ({kind})", fontsize=7.5, zorder=3, **_BOXED)
        if k is None:
            ax.text(lo * 1.05, y, NOT_RUN, color="#555555", zorder=3, **text)
            continue
        if k <= 0:
            words = (
                "unstable at the declared speed"
                if kind == "truth"
                else "0: fails at the declared speed and every slower one tried"
            )
            ax.text(lo * 1.05, y, words, color="#555555", zorder=3, **text)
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
            zorder=2,
        )
        ax.text(k * 1.06, y, label(k, open_ended), zorder=3, **text)
    if layout.narrow:
        ax.set_yticks([])
    else:
        ax.set_yticks(range(len(rows)), [f"{r[0]} ({r[2]})" for r in reversed(rows)])
    factor_axis(ax, lo, hi)
    ax.grid(axis="y", visible=False)
    declared_speed(ax)
    top = step * (len(rows) - 1) + (1.0 if layout.narrow else 0.4)
    ax.text(1.0, top, " declared speed (k = 1)", fontsize=SMALLEST_FONT_PT, va="bottom")
    ax.set_ylim(-0.6, top + 0.45)
    ax.set_xlabel(factor_label(document, "largest speed factor k", layout))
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
        r = record(document, key)
        if r.get("status") in (None, "skipped", "failed"):
            continue
        if r.get("speed_margin") is None and not r.get("speed_margin_reason"):
            continue
        which = f" ({r['test']} test)" if key == "closed_form_corrected" and r.get("test") else ""
        out.append(f"{analysis_label(key, r)}{which} {speed_margin_phrase(r)}")
    return out


def _point(ax: Axes, y: float, marker: str, colour: str, label: str) -> None:
    ax.plot([1.0], [y], marker=marker, color=colour, linestyle="none", label=label, zorder=3)


def draw_decay_rate(document: Mapping[str, Any], fig: Figure, layout: Layout) -> str:
    """Fig. 6: the decay rate against the speed factor, the truth beside what is proved."""
    fd = figure_data(document)
    factors = list(fd.get("speed_factors") or [])
    curves = fd.get("speed_curves") or {}
    lin, lmi = curves.get("linearised_decay_rate"), curves.get("lmi_local_decay_rate")
    if not factors or (lin is None and lmi is None):
        raise NotRunError(f"{NOT_RUN}: the linearised and LMI analyses were not run")
    if layout.narrow:
        fig.subplots_adjust(left=0.19, right=0.97, top=0.97, bottom=0.52)
    else:
        fig.subplots_adjust(left=0.08, right=0.98, top=0.97, bottom=0.42)
    ax = fig.subplots()

    def series(values: Sequence[float | None]) -> list[float]:
        return [math.nan if v is None else float(v) for v in values]

    if lin is not None:
        ax.plot(
            factors,
            series(lin),
            color=GREEN,
            linewidth=3.0,
            alpha=0.55,
            label="linearised truth (Floquet / eigenvalues)",
        )
    if lmi is not None:
        ax.plot(
            factors,
            series(lmi),
            color=BLUE,
            linestyle="--",
            marker=".",
            markersize=4,
            label="common-P LMI, certified local rate at each k (proved)",
        )
    lmi_rec = record(document, "lmi")
    corr = record(document, "closed_form_corrected")
    if lmi_rec.get("decay_rate") is not None:
        omega = "Ω(t)" if certificate_method(lmi_rec) == "periodic" else "Ω"
        _point(
            ax,
            lmi_rec["decay_rate"],
            "D",
            BLUE,
            f"{analysis_label('lmi', lmi_rec)} on {omega} at the declared speed: "
            f"{fmt(lmi_rec['decay_rate'])} 1/s",
        )
    if corr.get("decay_rate") is not None:
        _point(
            ax,
            corr["decay_rate"],
            "^",
            PURPLE,
            f"V2 on Ω at the declared speed: {fmt(corr['decay_rate'])} 1/s",
        )
    periodic_rate = lmi_rec.get("periodic_local_decay_rate")
    if periodic_rate is not None:  # each LMI method's rate beside the truth
        _point(
            ax,
            periodic_rate,
            "s",
            CYAN,
            f"periodic P(t), local (N = {lmi_rec.get('grid_intervals')}): {fmt(periodic_rate)} 1/s",
        )
        common_rate = lmi_rec.get("common_local_decay_rate")
        if common_rate is not None:
            _point(ax, common_rate, "v", YELLOW, f"common P, local: {fmt(common_rate)} 1/s")
    req = min_rate(document)
    if req > 0:
        ax.axhline(
            req,
            color=RED,
            linestyle=(0, (4, 2)),
            linewidth=0.9,
            label=f"required min_decay_rate {fmt(float(req))} 1/s",
        )
    ax.axhline(0.0, color="black", linewidth=0.5)
    declared_speed(ax)
    factor_axis(ax, min(factors) / 1.15, max(factors) * 1.15)
    ax.set_xlabel(factor_label(document, "speed factor k", layout))
    ax.set_ylabel("decay rate α [1/s]")
    legend_below(ax, layout, below=0.55 if layout.narrow else 0.42)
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
