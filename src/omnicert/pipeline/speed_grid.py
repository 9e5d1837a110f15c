"""The report's grid of speed factors, reaching past every sound speed margin it is drawn beside.

The speed-margin figure draws the truth (the largest factor of the grid up to which the
linearised error dynamics stay stable) beside each sound bound's margin.  A grid that ended at
k = 10 drew the truth as "≥ ×10" beside a certified ×16.77, so that the certificate looked
better than the truth.  :func:`speed_grid` extends a base grid on the same logarithmic step
until it reaches :data:`REACH` times the largest margin any sound analysis recorded (capped at
:data:`CAP`, the speed-margin search's own cap, docs/verdicts.md#speed-margin).  It reads the
analysis records alone, so the grid is a pure function of the result: a saved result and a
fresh check give the same factors.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import fields

from omnicert.analyses.records import AnalysisResult, Status

__all__ = ["CAP", "REACH", "STEP", "largest_sound_margin", "speed_grid"]

#: The grid reaches at least this many times the largest sound speed margin.
REACH = 1.25
#: The grid never goes past this factor (the speed-margin search stops at 100).
CAP = 100.0
#: The step of the extension, that of the report's base grid (0.1 to 10 on 25 points): 100^(1/24).
STEP = 100.0 ** (1 / 24)


def largest_sound_margin(analyses: Iterable[AnalysisResult]) -> float | None:
    """The largest speed margin a sound analysis that ran recorded, or None.

    Every margin a sound record holds counts (``speed_margin`` and each ``*_speed_margin``,
    such as the corrected closed form's (23) and pointwise margins): the figure draws them all
    beside the truth.
    """
    best: float | None = None
    for a in analyses:
        if not a.sound or a.status in (Status.SKIPPED, Status.FAILED):
            continue
        for f in fields(a.record):
            if f.name != "speed_margin" and not f.name.endswith("_speed_margin"):
                continue
            value = getattr(a.record, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                continue
            if math.isfinite(value) and (best is None or value > best):
                best = float(value)
    return best


def speed_grid(analyses: Iterable[AnalysisResult], base: Sequence[float]) -> list[float]:
    """``base`` (sorted), extended past :data:`REACH` × the largest sound margin, ≤ :data:`CAP`.

    The extension continues from the base's largest factor by :data:`STEP`, each factor
    rounded to 6 decimals as the base grid is, until a factor reaches the target; the last one
    is :data:`CAP` when the step would pass it.  Without a sound margin beyond the base's end,
    the base is returned unchanged.

    Parameters
    ----------
    analyses
        The result's analyses (a check's, or the views of a saved result,
        :class:`omnicert.pipeline.output.CheckOutput`).
    base
        The grid to extend (:data:`omnicert.pipeline.figure_data.REPORT_SPEED_FACTORS`).
    """
    grid = sorted(float(k) for k in base)
    margin = largest_sound_margin(analyses)
    if not grid or grid[-1] <= 0 or margin is None:
        return grid
    target = min(CAP, REACH * margin)
    end, i = grid[-1], 0
    while grid[-1] < target:
        i += 1
        # From the base's end each time (not step by step), so that no rounding accumulates.
        grid.append(min(CAP, round(end * 100.0 ** (i / 24), 6)))
    return grid
