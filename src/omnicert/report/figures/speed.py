"""The figures against speed: each bound's speed margin, and the decay rate over speed factors.

The speed factor k runs the declared trajectory k times faster (docs/verdicts.md#speed-margin);
it is dimensionless, and each axis says what k = 1 is in m/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

from omnicert.analyses.records import (
    ClosedFormCorrectedRecord,
    ClosedFormPaperRecord,
    LmiRecord,
    Record,
    Status,
)
from omnicert.pipeline.output import CheckOutput, Document, as_output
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

R = TypeVar("R", bound=Record)


def _record(output: CheckOutput, name: str, kind: type[R]) -> R | None:
    """The record of analysis ``name`` when it is one of ``kind``."""
    a = output.analysis(name)
    return a.record if a is not None and isinstance(a.record, kind) else None


def bar_rows(document: Document) -> list[tuple[str, float | None, str, bool]]:
    """The bars of Fig. 5: (name, largest factor or None, kind, open-ended), top to bottom.

    The kind is ``"unsound"`` (the paper's printed tests), ``"sound"`` or ``"truth"`` (the
    linearisation, :func:`linearised_reach`); open-ended bars reach a search cap or the grid.
    """
    output = as_output(document)
    paper = _record(output, "closed_form_paper", ClosedFormPaperRecord)
    corr = _record(output, "closed_form_corrected", ClosedFormCorrectedRecord)
    a = output.analysis("lmi")
    lmi = _record(output, "lmi", LmiRecord)
    ran = a is not None and a.status is not Status.SKIPPED
    rows: list[tuple[str, float | None, str, bool]] = [
        ("(23) as printed", paper.eq23_speed_margin if paper else None, "unsound", False),
        ("γ3 > 0 as printed", paper.gamma3_speed_margin if paper else None, "unsound", False),
        ("(23) corrected", corr.eq23_speed_margin if corr else None, "sound", False),
        ("pointwise test", corr.pointwise_speed_margin if corr else None, "sound", False),
        (
            analysis_label("lmi", a) if ran else "LMI",
            lmi.speed_margin if lmi else None,
            "sound",
            bool(lmi.speed_margin_capped) if lmi else False,
        ),
    ]
    rows.append(linearised_reach(output))
    return rows


def linearised_reach(output: CheckOutput) -> tuple[str, float | None, str, bool]:
    """The largest grid factor up to which the linearisation stays stable (the truth)."""
    label = "linearised stable"
    try:
        fd = figure_data(output)
    except NotRunError:
        return (label, None, "truth", False)
    factors = fd.speed_factors or ()
    rates = fd.speed_curves.linearised_decay_rate if fd.speed_curves else None
    if not rates:
        return (label, None, "truth", False)
    reach: float | None = None
    for k, rate in zip(factors, rates, strict=False):
        if k is None or k < 1:
            continue
        if rate is None or rate <= 0:
            reach = reach if reach is not None else 0.0  # unstable at the declared speed
            break
        reach = k
    end = reach is not None and reach == _grid_end(output)
    return (label, reach, "truth", end)


def _grid_end(output: CheckOutput) -> float | None:
    try:
        factors = [k for k in figure_data(output).speed_factors or () if k is not None]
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


def draw_speed_margins(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 5: the largest speed factor of each bound, as bars on a log axis."""
    rows = bar_rows(output)
    if all(r[1] is None for r in rows):
        raise NotRunError(f"{NOT_RUN}: no analysis computed a speed margin")
    if layout.narrow:  # the names above the bars: no room beside them
        fig.subplots_adjust(left=0.04, right=0.97, top=0.95, bottom=0.16)
    else:
        fig.subplots_adjust(left=0.25, right=0.97, top=0.93, bottom=0.19)
    ax = fig.subplots()
    present = [(float(k), ended) for _n, k, _kind, ended in rows if k is not None and k > 0]
    lo = min([0.5] + [0.6 * k for k, _ in present])
    rho = output.reference.max_planar_speed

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
    ax.set_xlabel(factor_label(output, "largest speed factor k", layout))
    caption = (
        "Largest speed for which each bound holds, as a factor k of the declared speed, with "
        "the planar speed it means. Grey hatched bars are the paper's printed tests (unsound, "
        "shown for comparison only); blue bars are sound certificates; the green bar is the "
        "truth: the linearised error dynamics are stable at every speed of the report's grid "
        f"up to that factor (a “≥” bar reaches the grid's end, k = {fmt(_grid_end(output))}). No "
        "sound certificate can hold where the linearisation is unstable."
    )
    held = _margins_held(output)
    if held:
        caption += " What each sound margin holds at: " + "; ".join(held) + "."
    end, largest = _grid_end(output), largest_sound_margin(output.analyses)
    truth_at_end = rows[-1][3]  # the truth is stable up to the grid's end
    if end is not None and largest is not None and truth_at_end and end < largest:
        caption += (
            f" This result's grid ends at k = {fmt(end)}, below the largest sound margin "
            f"×{fmt(largest)}: the truth beyond it was not computed, so its bar stops short of "
            "what it may reach (omnicert check --report now extends the grid past every margin)."
        )
    return caption


def _margins_held(output: CheckOutput) -> list[str]:
    """Each sound analysis's speed margin with what it holds at (the caption's last sentence)."""
    out = []
    for key in ("closed_form_corrected", "lmi"):
        a = output.analysis(key)
        if a is None or a.status in (Status.SKIPPED, Status.FAILED):
            continue
        r = a.record
        if not isinstance(r, ClosedFormCorrectedRecord | LmiRecord):
            continue
        if r.speed_margin is None and not r.speed_margin_reason:
            continue
        test = r.test if isinstance(r, ClosedFormCorrectedRecord) else None
        which = f" ({test} test)" if test else ""
        out.append(f"{analysis_label(key, a)}{which} {speed_margin_phrase(r)}")
    return out


def _point(ax: Axes, y: float, marker: str, colour: str, label: str) -> None:
    ax.plot([1.0], [y], marker=marker, color=colour, linestyle="none", label=label, zorder=3)


def draw_decay_rate(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 6: the decay rate against the speed factor, the truth beside what is proved."""
    fd = figure_data(output)
    factors = [float(k) for k in fd.speed_factors or () if k is not None]
    curves = fd.speed_curves
    lin = curves.linearised_decay_rate if curves else None
    lmi = curves.lmi_local_decay_rate if curves else None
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
    lmi_a = output.analysis("lmi")
    lmi_rec = _record(output, "lmi", LmiRecord)
    corr = _record(output, "closed_form_corrected", ClosedFormCorrectedRecord)
    if lmi_a is not None and lmi_rec is not None and lmi_rec.decay_rate is not None:
        omega = "Ω(t)" if certificate_method(lmi_a) == "periodic" else "Ω"
        _point(
            ax,
            lmi_rec.decay_rate,
            "D",
            BLUE,
            f"{analysis_label('lmi', lmi_a)} on {omega} at the declared speed: "
            f"{fmt(lmi_rec.decay_rate)} 1/s",
        )
    if corr is not None and corr.decay_rate is not None:
        _point(
            ax,
            corr.decay_rate,
            "^",
            PURPLE,
            f"V2 on Ω at the declared speed: {fmt(corr.decay_rate)} 1/s",
        )
    periodic = lmi_rec.periodic if lmi_rec is not None else None
    periodic_rate = periodic.periodic_local_decay_rate if periodic is not None else None
    if periodic is not None and periodic_rate is not None:  # each method's rate beside the truth
        _point(
            ax,
            periodic_rate,
            "s",
            CYAN,
            f"periodic P(t), local (N = {periodic.grid_intervals}): {fmt(periodic_rate)} 1/s",
        )
        common_rate = periodic.common_local_decay_rate
        if common_rate is not None:
            _point(ax, common_rate, "v", YELLOW, f"common P, local: {fmt(common_rate)} 1/s")
    req = min_rate(output)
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
    ax.set_xlabel(factor_label(output, "speed factor k", layout))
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
