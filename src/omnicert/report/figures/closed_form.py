"""The figure of the closed forms: det P of the Lyapunov bound as a quadratic in ε.

The bound is V̇ ≤ −(‖e1‖, ‖e2‖) P (‖e1‖, ‖e2‖)ᵀ: with e1 in m, e2 in m/s and V in J, ε is
in 1/s and the entries of the 2×2 matrix P in kg/s³, kg/s² and kg/s, so det P is in
kg²/s⁴ (SI throughout; the norms add the heading's rad to the position's m, as the paper does).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from omnicert.analyses.records import ClosedFormCorrectedRecord, ClosedFormPaperRecord
from omnicert.pipeline.output import CheckOutput
from omnicert.report.content import NOT_RUN, fmt
from omnicert.report.figures.common import NotRunError, legend_below, note, reason
from omnicert.report.figures.style import BLUE, PURPLE, RED, Layout

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["DETP_UNIT", "draw_detp"]

#: The unit of det P (module docstring).
DETP_UNIT = "kg²/s⁴"


def _quadratic(ax: Axes, eps: Sequence[float], g1: float, g2: float, g3: float, **kw: Any) -> None:
    ax.plot(eps, [-g1 * e * e + g2 * e + g3 for e in eps], **kw)


def _shade(ax: Axes, interval: Sequence[float] | None, colour: str, label: str) -> None:
    if interval is not None:
        ax.axvspan(interval[0], interval[1], color=colour, alpha=0.25, linewidth=0, label=label)


def _paper_panel(ax: Axes, paper: ClosedFormPaperRecord, eps: Sequence[float]) -> None:
    v26 = paper.v26_corrected
    g1, g2, g3 = paper.gamma1 or 0.0, paper.gamma2 or 0.0, paper.gamma3 or 0.0
    _quadratic(ax, eps, g1, g2, g3, color=RED, label="printed (28): −γ1ε² + γ2ε + γ3")
    if paper.gamma2_half_restored is not None:
        _quadratic(
            ax,
            eps,
            g1,
            paper.gamma2_half_restored,
            g3,
            color=RED,
            linestyle=":",
            label="printed, γ2 with its ½ restored",
        )
    if v26 is not None and v26.gamma1 is not None:
        _quadratic(
            ax,
            eps,
            v26.gamma1,
            v26.gamma2 or 0.0,
            v26.gamma3 or 0.0,
            color=PURPLE,
            linestyle="--",
            label="V(26) derived correctly",
        )
    _shade(ax, paper.epsilon_interval, RED, "admissible ε, printed")
    _shade(ax, v26.epsilon_interval if v26 else None, PURPLE, "admissible ε, V(26)")
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_title("paper's V (26): not a certificate")


def _corrected_panel(ax: Axes, corr: ClosedFormCorrectedRecord, eps: Sequence[float]) -> None:
    _quadratic(
        ax,
        eps,
        corr.v2_gamma1 or 0.0,
        corr.v2_gamma2 or 0.0,
        0.0,
        color=BLUE,
        label="corrected V2: −γ1′ε² + γ2′ε",
    )
    _shade(ax, corr.epsilon_interval, BLUE, "admissible ε (det P > 0)")
    if corr.epsilon is not None:
        ax.axvline(
            corr.epsilon,
            color=BLUE,
            linestyle=":",
            linewidth=0.9,
            label=f"chosen ε = {fmt(corr.epsilon)} 1/s",
        )
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_title("corrected V2: a certificate where det P > 0")


def draw_detp(output: CheckOutput, fig: Figure, layout: Layout) -> str:
    """Fig. 4: det P against ε, printed (28) and the corrected V2."""
    pa, ca = output.analysis("closed_form_paper"), output.analysis("closed_form_corrected")
    paper = pa.record if pa is not None else None
    corr = ca.record if ca is not None else None
    has_paper = isinstance(paper, ClosedFormPaperRecord) and paper.gamma1 is not None
    has_corr = isinstance(corr, ClosedFormCorrectedRecord) and corr.v2_gamma1 is not None
    if not has_paper and not has_corr:
        raise NotRunError(f"{NOT_RUN}: the closed-form analyses were not run")
    v26 = paper.v26_corrected if isinstance(paper, ClosedFormPaperRecord) else None
    ends = [0.12]
    for iv in (
        paper.epsilon_interval if isinstance(paper, ClosedFormPaperRecord) else None,
        corr.epsilon_interval if isinstance(corr, ClosedFormCorrectedRecord) else None,
        v26.epsilon_interval if v26 is not None else None,
    ):
        if iv is not None:
            ends.append(1.4 * float(iv[1]))
    if isinstance(corr, ClosedFormCorrectedRecord) and corr.epsilon is not None:
        ends.append(1.4 * float(corr.epsilon))
    top = max(ends)
    eps = [top * i / 200 for i in range(201)]
    if layout.narrow:
        fig.subplots_adjust(left=0.2, right=0.97, top=0.96, bottom=0.25, hspace=1.25)
        left, right = fig.subplots(2, 1)
    else:
        fig.subplots_adjust(left=0.1, right=0.98, top=0.92, bottom=0.42, wspace=0.3)
        left, right = fig.subplots(1, 2)
    if isinstance(paper, ClosedFormPaperRecord) and has_paper:
        _paper_panel(left, paper, eps)
    else:
        note(left, f"paper's closed form {NOT_RUN}")
    if isinstance(corr, ClosedFormCorrectedRecord) and has_corr:
        _corrected_panel(right, corr, eps)
    else:
        note(
            right,
            f"corrected V2 coefficients {NOT_RUN}:\n{reason(output, 'closed_form_corrected')}",
        )
    for ax in (left, right):
        ax.set_xlabel("ε [1/s]")
        ax.set_xlim(0.0, top)
        ax.set_ylabel(f"det P [{DETP_UNIT}]")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        legend_below(ax, layout, ncols_wide=1)
    return (
        f"det P of the Lyapunov bound as a quadratic in ε [1/s], in {DETP_UNIT} (SI; the bound's "
        "norms add the heading's rad to the position's m, as the paper does), at the declared "
        "speed: the paper's printed (28) and the same V (26) derived correctly (first panel), "
        "and the corrected V2 (second). Shaded: the ε interval where det P > 0; a panel with no "
        "shading has no admissible ε, so its bound proves nothing at this speed."
    )
