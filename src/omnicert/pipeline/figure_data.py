"""The data only report figures need, computed when a report is asked for (never by check).

Speed curves on a grid that reaches past every sound speed margin (docs/verdicts.md#speed-margin),
python-control's frozen-time poles (docs/methods/floquet.md#frozen-time-poles), the simulation's
time series, the region's projections and the robust envelope (docs/methods/robust.md#report).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping, Sequence
from typing import Any

from omnicert.analyses.records import LmiRecord, Status, finite_or_none
from omnicert.errors import OmnicertError
from omnicert.pipeline.result import CheckResult
from omnicert.pipeline.run import Progress

__all__ = ["REPORT_SPEED_FACTORS", "figure_data"]


#: Speed factors of the report's curves: 0.1 to 10 on a log grid of 25 points, plus 1;
#: :func:`figure_data` extends them past every sound speed margin (pipeline.speed_grid).
REPORT_SPEED_FACTORS = tuple(sorted({round(0.1 * 100.0 ** (i / 24), 6) for i in range(25)} | {1.0}))


def _plain(x: Any) -> Any:
    """JSON-ready copy of figure data: arrays to lists, floats to 7 significant digits.

    Reports show at most 4; fewer digits keep files small and renders reproducible.
    """
    import numpy as np

    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(f"{float(x):.7g}") if np.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def figure_data(
    result: CheckResult,
    factors: Sequence[float] = REPORT_SPEED_FACTORS,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """The data only report figures need, computed when a report is asked for.

    - ``speed_factors``: ``factors`` extended on the same log step to 1.25 times the largest
      speed margin of a sound analysis, at most 100
      (:func:`omnicert.pipeline.speed_grid.speed_grid`, a function of the records alone), so
      that the truth the speed-margin figure draws beside each certified margin is never cut
      short by the grid;
    - ``speed_curves``: on those speed factors k, the true linearised decay rate and the proved
      local LMI rate of the declared trajectory run k times faster;
    - ``simulation``: the time series of the simulation (pose, reference, errors, torques of the
      passive law and of the computed-torque comparison), downsampled;
    - ``region``: P, the level c, b and the initial error, to draw projections of Ω.

    Missing analyses give missing entries (the report says "not run").
    """
    from fractions import Fraction

    from omnicert.pipeline.speed_grid import speed_grid

    spec = result.spec
    say = progress or (lambda _m: None)
    factors = speed_grid(result.analyses, factors)
    out: dict[str, Any] = {"speed_factors": list(factors)}
    lin_rates: list[float | None] = []
    lmi_rates: list[float | None] = []

    def ran(name: str) -> bool:
        r = result.analysis(name)
        return r is not None and r.status is not Status.SKIPPED

    want_lin, want_lmi = ran("linearised"), ran("lmi")
    lin_mod = importlib.import_module("omnicert.analyses.linearised") if want_lin else None
    lmi_mod = importlib.import_module("omnicert.analyses.lmi") if want_lmi else None
    for i, k in enumerate(factors):
        say(f"report curves: speed factor {k:g} ({i + 1}/{len(factors)})")
        kq = Fraction(k).limit_denominator(10**6)
        try:
            lin_rates.append(finite_or_none(lin_mod.decay_rate(spec, kq)) if lin_mod else None)
        except OmnicertError:
            lin_rates.append(None)
        lmi_rates.append(lmi_mod.local_decay_rate(spec, kq) if lmi_mod else None)
    out["speed_curves"] = {
        "linearised_decay_rate": lin_rates if want_lin else None,
        "lmi_local_decay_rate": lmi_rates if want_lmi else None,
    }
    # python-control's own damp on the frozen-time systems, against the check's numpy values
    # (docs/methods/floquet.md#frozen-time-poles): a report can afford its import.
    out["python_control"] = None
    if lin_mod is not None:
        from numpy.linalg import LinAlgError

        say("report: frozen-time poles cross-checked with python-control")
        try:
            out["python_control"] = lin_mod.python_control_crosscheck(
                spec.robot, spec.gains, spec.trajectory
            ).to_dict()
        except (ImportError, ArithmeticError, ValueError, LinAlgError):
            out["python_control"] = None
    sim = result.analysis("simulation")
    series = sim.data if sim is not None else None
    out["simulation"] = _plain(dict(series)) if isinstance(series, Mapping) and series else None
    lmi = result.analysis("lmi")
    rec = lmi.record if lmi is not None else None
    if isinstance(rec, LmiRecord) and rec.lyapunov_matrix is not None:
        e0 = spec.initial_error()
        out["region"] = _plain(
            {
                "P": rec.lyapunov_matrix,
                "level": rec.region_level,
                "e23_bound": rec.e23_bound,
                "initial_error": e0,
            }
        )
    else:
        out["region"] = None
    rob = result.analysis("robust")
    if rob is not None:
        from omnicert.analyses.robust import RobustProofs, RobustRecord

        if isinstance(rob.record, RobustRecord) and rob.record.box is not None:
            envelope = importlib.import_module("omnicert.analyses.robust.envelope")
            proofs = rob.data if isinstance(rob.data, RobustProofs) else RobustProofs()
            out["robust"] = _plain(envelope.figure_series(spec, rob.record, proofs))
    return out
