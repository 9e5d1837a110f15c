"""The ``simulation`` analysis: model (4) under law (29), its metrics, its status and record.

One run of the robot under (29) (:func:`omnicert.analyses.simulation.integrate.simulate`) from
the declared initial state, or from the reference without one, over the horizon of the shared
linearised rate; its metrics (:mod:`~omnicert.analyses.simulation.metrics`) and, with an initial
error, the computed-torque comparison (:mod:`~omnicert.analyses.simulation.computed_torque`).

Status (docs/methods/simulation.md#status): ``refuted`` when the integration fails, the error
passes the blow-up bound, or a peak wheel torque exceeds ``limits.wheel_torque`` (the reason
names the wheel and the time); ``corroborates`` when the error falls below 2% of ‖e(0)‖ by the
end (or, from zero error, stays below 1e-6); ``informational`` when it does neither
(inconclusive: not settled within the capped horizon, or bounded but not decaying); ``failed``
when the run spends its work budget (no conclusion).  Never ``certified``
(docs/verdicts.md#analyses).  The comparison is skipped without an initial state (zero error:
nothing to compare, docs/input.md#initial-state).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from omnicert.analyses.context import Context
from omnicert.analyses.records import (
    AnalysisResult,
    ComparisonRecord,
    ComparisonRun,
    FirstExceedance,
    PassiveAndComputedTorque,
    Record,
    SimulationRecord,
    SmallestPeak,
    Status,
    finite_or_none,
)
from omnicert.analyses.simulation.computed_torque import Comparison, compare_computed_torque
from omnicert.analyses.simulation.integrate import (
    BLOWUP_FACTOR,
    SETTLE_FRACTION,
    FloatArray,
    Run,
    simulate,
    simulation_horizon,
)
from omnicert.analyses.simulation.metrics import RunMetrics, _first_exceedance, run_metrics
from omnicert.core.controller import PassivityLaw
from omnicert.core.spec import Spec

__all__ = ["SIMULATION_KEYS", "analyse"]

#: Keys of ``analyses.simulation`` in the JSON output (docs/verdicts.md#json-analyses plus this
#: module's): the fields of :class:`~omnicert.analyses.records.SimulationRecord`.
SIMULATION_KEYS = tuple(k for k in SimulationRecord.json_keys() if k not in Record.json_keys())

#: Final ‖e‖ that counts as "stayed on the reference" when e(0) = 0 [SI]; far above the
#: integration error (rtol 1e-9) and far below any physical error.
_ZERO_ERROR_TOL = 1e-6
#: Samples of each time series kept in ``data`` for the report's figures.
_SERIES_POINTS = 2001


def _series(run: Run, points: int) -> dict[str, FloatArray]:
    t = np.linspace(float(run.t[0]), float(run.t[-1]), points)
    y = run.states(t)
    ref = run.reference.sample(t)
    return {
        "t": t,
        "pose": y[:3].T.copy(),
        "velocity": y[3:6].T.copy(),
        "pose_ref": ref.pose,
        "velocity_ref": ref.velocity,
        "e1": y[:3].T - ref.pose,
        "e2": y[3:6].T - ref.velocity,
        "torque": run.torques(t),
    }


@dataclass(frozen=True, slots=True)
class _Start:
    """What every record of a run holds: its start and its bounds."""

    initial_error: float
    blowup_bound: float
    horizon: float
    wheel_torque_limit: float | None
    start_on_reference: bool


def _failed_record(start: _Start, diverged: bool) -> SimulationRecord:
    """The record of a run that ended early: its start, and null metrics."""
    return SimulationRecord.blank(
        initial_error=start.initial_error,
        blowup_bound=start.blowup_bound,
        horizon=start.horizon,
        wheel_torque_limit=start.wheel_torque_limit,
        start_on_reference=start.start_on_reference,
        converged=False,
        diverged=diverged,
    )


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """Run the ``simulation`` analysis: model (4) under (29), metrics, CT comparison.

    Parameters
    ----------
    spec
        The validated spec.
    ctx
        The check's context: its shared linearised decay rate [1/s] (None when unknown) sets
        the horizon, so the horizon never depends on which analyses were requested.

    Returns
    -------
    AnalysisResult
        Name ``simulation``, never sound.  Record keys :data:`SIMULATION_KEYS`; ``data`` holds
        the time series of both runs (``t``, ``pose``, ``velocity``, ``pose_ref``,
        ``velocity_ref``, ``e1``, ``e2``, ``torque``, and ``ct_*`` for the computed-torque
        run), 2001 samples each, for the report's figures (paper Figs. 2-6).

    Notes
    -----
    Record keys (null where they do not apply):

    - ``converged`` (‖e(T_end)‖ ≤ 2% of ‖e(0)‖, or ≤ 1e-6 from zero error), ``diverged``,
      ``final_error`` ‖e(T_end)‖ and ``initial_error`` ‖e(0)‖ [SI], ``blowup_bound`` [SI],
      ``horizon`` T − t0 [s], ``start_on_reference`` (no initial state);
    - ``peak_wheel_torque`` max_t |τᵢ| [N m] per wheel, ``peak_wheel`` (1-3), ``peak_time``
      [s from the start]; ``ise_position`` [m² s], ``ise_heading`` [rad² s],
      ``settling_time`` [s];
    - ``wheel_torque_limit`` [N m], ``exceeds_limit``, ``first_exceedance`` {wheel, time [s]};
    - ``comparison``: ``kp`` [1/s²], ``kd`` [1/s], the computed-torque run's
      ``peak_wheel_torque``/``peak_wheel``/``peak_time``, ``ise_position``, ``ise_heading``
      and ``settling_time`` as {passive, computed_torque}, ``passive_better_position``,
      ``passive_better_heading``, ``passive_better`` (both; null when no kp matches),
      ``matched_peak_wheel_torque`` [N m], ``evaluations`` (simulations spent), ``reason`` and
      ``smallest_peak`` {kp, peak_wheel_torque} when no kp matches; null without an initial
      state.
    """
    rate = (ctx or Context()).linearised_decay_rate()
    robot, ref = spec.robot, spec.trajectory
    t0 = ref.start_time
    start = ref.sample(np.array([t0]))
    on_reference = spec.initial_state is None
    if spec.initial_state is None:
        q0, qd0 = start.pose[0].copy(), start.velocity[0].copy()
    else:
        q0 = np.array([float(x) for x in spec.initial_state.pose])
        qd0 = np.array([float(x) for x in spec.initial_state.velocity])
    e0 = np.concatenate([q0 - start.pose[0], qd0 - start.velocity[0]])
    e0_norm = float(np.linalg.norm(e0))
    bound = BLOWUP_FACTOR * max(1.0, e0_norm)
    duration = simulation_horizon(ref, rate, 0.0 if on_reference else max(e0_norm, 1e-12))
    limit = float(spec.limits.wheel_torque) if spec.limits is not None else None
    law = PassivityLaw.from_gains(robot, spec.gains)
    run = simulate(robot, ref, law, q0, qd0, duration, blowup_bound=bound)
    begin = _Start(e0_norm, bound, duration, limit, on_reference)

    if not run.success and run.exhausted:
        return AnalysisResult(
            name="simulation",
            sound=False,
            status=Status.FAILED,
            reason=(
                f"the simulation of model (4) under (29) was abandoned at its work budget "
                f"({run.message} over the {duration:.6g} s horizon): no conclusion"
            ),
            margin="work budget spent",
            record=_failed_record(begin, diverged=False),
        )
    if not run.success:
        return AnalysisResult(
            name="simulation",
            sound=False,
            status=Status.REFUTED,
            reason=(
                f"the integration of model (4) under (29) failed at t = "
                f"{(float(run.t[-1]) - t0) if run.t.size else 0.0:.6g} s: {run.message}"
            ),
            margin="integration failed",
            record=_failed_record(begin, diverged=False),
        )
    if run.diverged:
        t_div = float(run.t[-1]) - t0
        return AnalysisResult(
            name="simulation",
            sound=False,
            status=Status.REFUTED,
            reason=(
                f"the tracking error diverges: ‖e‖ reached the blow-up bound {bound:.6g} "
                f"(10³·max(1, ‖e(0)‖)) at t = {t_div:.6g} s"
            ),
            margin=f"diverges at t = {t_div:.4g} s",
            record=_failed_record(begin, diverged=True),
            data=_series(run, _SERIES_POINTS),
        )

    m = run_metrics(run)
    converged = m.final_error <= (SETTLE_FRACTION * e0_norm if e0_norm > 0.0 else _ZERO_ERROR_TOL)
    exceed = (
        _first_exceedance(run, m.grid, limit, m.peak_wheel_torque) if limit is not None else None
    )
    data = _series(run, _SERIES_POINTS)

    comparison: ComparisonRecord | None = None
    if not on_reference:
        cmp = compare_computed_torque(
            robot, ref, q0, qd0, duration, max(m.peak_wheel_torque), blowup_bound=bound
        )
        comparison = _comparison_record(cmp, m)
        if cmp.run is not None:
            ct = _series(cmp.run, _SERIES_POINTS)
            data.update({f"ct_{k}": v for k, v in ct.items() if k != "t"})
            data["ct_t"] = ct["t"]

    record = SimulationRecord(
        initial_error=begin.initial_error,
        blowup_bound=begin.blowup_bound,
        horizon=begin.horizon,
        wheel_torque_limit=begin.wheel_torque_limit,
        start_on_reference=begin.start_on_reference,
        converged=converged,
        diverged=False,
        final_error=finite_or_none(m.final_error),
        peak_wheel_torque=tuple(finite_or_none(x) for x in m.peak_wheel_torque),
        peak_wheel=m.peak_wheel,
        peak_time=finite_or_none(m.peak_time),
        ise_position=finite_or_none(m.ise_position),
        ise_heading=finite_or_none(m.ise_heading),
        settling_time=finite_or_none(m.settling_time),
        exceeds_limit=(exceed is not None) if limit is not None else None,
        first_exceedance=(
            FirstExceedance(wheel=exceed[0], time=exceed[1]) if exceed is not None else None
        ),
        comparison=comparison,
    )
    peak = max(m.peak_wheel_torque)
    margin = f"peak |τ| = {peak:.4g} N m (wheel {m.peak_wheel})"
    if exceed is not None and limit is not None:
        wheel, when = exceed
        reason = (
            f"wheel {wheel} exceeds the torque limit {limit:.6g} N m at t = {when:.6g} s; the "
            f"peak is |τ{m.peak_wheel}| = {peak:.6g} N m on wheel {m.peak_wheel} at "
            f"t = {m.peak_time:.6g} s"
        )
        return AnalysisResult(
            name="simulation",
            sound=False,
            status=Status.REFUTED,
            reason=reason,
            margin=margin,
            record=record,
            data=data,
        )
    if converged:
        how = (
            f"converges: ‖e‖ falls from {e0_norm:.4g} to {m.final_error:.3g} in {duration:.4g} s"
            if e0_norm > 0.0
            else f"stays on the reference for {duration:.4g} s (‖e‖ ≤ {m.final_error:.3g})"
        )
    else:
        how = (
            f"is inconclusive: the error has not fallen below 2% of ‖e(0)‖ within the "
            f"{duration:.4g} s horizon (‖e‖ = {m.final_error:.3g} from {e0_norm:.4g}), nor "
            f"passed the blow-up bound {bound:.4g}"
        )
    reason = f"model (4) under (29) {how}; peak |τ| = {peak:.6g} N m on wheel {m.peak_wheel}"
    if limit is not None:
        reason += f", within the limit {limit:.6g} N m"
    return AnalysisResult(
        name="simulation",
        sound=False,
        status=Status.CORROBORATES if converged else Status.INFORMATIONAL,
        reason=reason,
        margin=margin,
        record=record,
        data=data,
    )


def _comparison_record(cmp: Comparison, passive: RunMetrics) -> ComparisonRecord:
    """The computed-torque comparison (docs/methods/simulation.md#computed-torque)."""
    run: ComparisonRun | None = None
    if cmp.kp is not None and cmp.metrics is not None:
        ct = cmp.metrics
        better_pos = passive.ise_position < ct.ise_position
        better_head = passive.ise_heading < ct.ise_heading
        run = ComparisonRun(
            peak_wheel_torque=tuple(finite_or_none(x) for x in ct.peak_wheel_torque),
            peak_wheel=ct.peak_wheel,
            peak_time=finite_or_none(ct.peak_time),
            ise_position=_both(passive.ise_position, ct.ise_position),
            ise_heading=_both(passive.ise_heading, ct.ise_heading),
            settling_time=_both(passive.settling_time, ct.settling_time),
            passive_better_position=better_pos,
            passive_better_heading=better_head,
        )
    return ComparisonRecord(
        law="classical computed torque, Kp = kp I, Kd = 2 sqrt(kp) I",
        matched_peak_wheel_torque=finite_or_none(max(passive.peak_wheel_torque)),
        kp=cmp.kp if run is not None else None,
        kd=2.0 * math.sqrt(cmp.kp) if run is not None and cmp.kp is not None else None,
        evaluations=cmp.evaluations,
        reason=cmp.reason,
        smallest_peak=(
            SmallestPeak(
                kp=cmp.smallest_peak[0], peak_wheel_torque=finite_or_none(cmp.smallest_peak[1])
            )
            if cmp.smallest_peak is not None
            else None
        ),
        passive_better=(
            run.passive_better_position and run.passive_better_heading
            if run is not None and run.passive_better_position is not None
            else None
        ),
        run=run,
    )


def _both(passive: float | None, computed_torque: float | None) -> PassiveAndComputedTorque:
    return PassiveAndComputedTorque(
        passive=finite_or_none(passive), computed_torque=finite_or_none(computed_torque)
    )
