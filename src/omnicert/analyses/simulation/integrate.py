"""One run of the robot model (4) under a control law: the integrator and its horizon.

What is integrated is the robot itself, D q̈ + C(q̇) q̇ = B(φ) τ (paper eq. (4), with the
corrections of docs/paper-errata.md#model), with the wheel torques τ of a law of
:mod:`omnicert.core.controller` recomputed from the state at every evaluation: not the error
equation, so that the simulation checks the model, the law and the error dynamics together
(docs/methods/simulation.md#model).  The state integrated is the robot's in error coordinates,
(e1, e2) = (q − q_d(t), q̇ − q̇_d(t)), plus two quadrature states for the ISE integrals: each
evaluation rebuilds q and q̇ from them (:func:`simulate`, Notes; the right-hand side is
:mod:`~omnicert.analyses.simulation.field`).  DOP853 at rtol 1e-9, atol 1e-11 on those
coordinates (scipy's method and step-size control, its stages fused with the right-hand side:
:mod:`~omnicert.analyses.simulation.dop853`), restarted at the breakpoints of the reference (a
waypoint spline's knots, where they are not denser than the integrator's steps; its jumps),
with one dense output over the steps of all pieces.

The horizon (:func:`simulation_horizon`, docs/methods/simulation.md#horizon) comes from the
linearised decay rate α, passed in by the pipeline so that the sibling analyses stay
independent: with an initial error, T = t0 + max(W + min(T_α, 300 s), P, 10 s), where
T_α = 2 ln(50)/α when α > 0, twice the time e^(|α|t)‖e(0)‖ takes to reach the blow-up bound
when α < 0, and 60 s when α is unknown; P is the period (one at least) and W an aperiodic
reference's moving window.  Without an initial state the robot starts on the reference and
T = t0 + max(P, W + 10 s, 10 s).  The 300 s cap bounds the settling allowance only, never the
declared path.

Cost, and why a run is never stopped early: the run always reaches T (or the blow-up event), so
every metric is the one defined at T and nothing can be missed after an early stop.  The
tolerance acts on e itself, the quantity every metric measures, and the reference's own time
dependence enters ė2 only through terms multiplied by e; so the steps are set by how fast e
changes, not by how fast the reference moves, and grow once ‖e‖ is below the absolute tolerance
(the rest of a converged run then costs a few long steps).  An early stop would need a proof
that the rest of the trajectory can neither reach the blow-up bound nor a torque limit; this
analysis is not sound and has none, so it does not stop.  The work budget (right-hand-side
evaluations, never seconds) ends a run as exhausted (:attr:`Run.exhausted`), with no conclusion.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from omnicert.analyses.simulation.dop853 import StageError, Stepper, Steps, TooSmallStepError
from omnicert.analyses.simulation.field import field_for
from omnicert.core.controller import TorqueLaw
from omnicert.core.model import RobotParameters
from omnicert.core.trajectory import Reference

__all__ = [
    "ATOL",
    "BLOWUP_FACTOR",
    "HORIZON_CAP",
    "HORIZON_MIN",
    "HORIZON_UNKNOWN_RATE",
    "RTOL",
    "SETTLE_FRACTION",
    "FloatArray",
    "Run",
    "simulate",
    "simulation_horizon",
]

FloatArray = npt.NDArray[np.float64]

#: Longest settling allowance [s] beyond the reference's moving window (docs/methods/simulation.md
#: #horizon: the allowance is capped, the declared path never is).
HORIZON_CAP = 300.0
#: Shortest simulated time [s].
HORIZON_MIN = 10.0
#: Time allowed to settle when the linearised rate is unknown [s] (one minute: the paper's
#: Section 4 case settles well within it).
HORIZON_UNKNOWN_RATE = 60.0
#: ‖e‖ > BLOWUP_FACTOR·max(1, ‖e(0)‖) means divergence (docs/methods/simulation.md#metrics).
BLOWUP_FACTOR = 1.0e3
#: Settling band: 2% of ‖e1(0)‖.
SETTLE_FRACTION = 0.02
#: Integration tolerances: peak torques and ISEs are then accurate to about 1e-8 relative,
#: far below the 2% the paper's figure can be read to.
RTOL = 1e-9
ATOL = 1e-11
#: Warning categories that say nothing about the numbers (library deprecations): ignored; any
#: other warning during an integration makes the run a failure (docs/verdicts.md#solver-warnings).
_NOT_NUMERICAL = (DeprecationWarning, PendingDeprecationWarning, FutureWarning)
#: Right-hand-side evaluations after which a run is abandoned.  A 300 s horizon of the paper's
#: case needs about 3·10³, the circle at 10 rad/s 1.5·10⁴, a waypoint spline 16 per knot met
#: (one restarted DOP853 step with its dense output: 10⁵ for 6 000 knots).  A limit of this
#: tool, not an integration failure: the analysis then fails with no conclusion, it does not
#: refute.
_MAX_EVALUATIONS = 1_000_000


# -------------------------------------------------------------------------------------------
# Horizon
# -------------------------------------------------------------------------------------------


def _moving_window(reference: Reference) -> float:
    """Length of an aperiodic reference's moving part [s] (0 for periodic or constant ones)."""
    end = reference.moving_end
    return 0.0 if end is None else max(0.0, end - reference.start_time)


def simulation_horizon(
    reference: Reference, decay_rate: float | None, initial_error_norm: float = 1.0
) -> float:
    """Return the simulated duration T − t0 [s] (module docstring, "Horizon").

    Parameters
    ----------
    reference
        The declared reference.
    decay_rate
        The linearised decay rate α [1/s] from the pipeline, or None.
    initial_error_norm
        ‖e(0)‖ [SI]; 0 means the run starts on the reference (feed-forward only).
    """
    period = reference.period or 0.0
    window = _moving_window(reference)
    if initial_error_norm <= 0.0:
        return max(period, window + HORIZON_MIN, HORIZON_MIN)
    if decay_rate is None or not math.isfinite(decay_rate) or decay_rate == 0.0:
        settle = HORIZON_UNKNOWN_RATE
    elif decay_rate > 0.0:
        settle = 2.0 * math.log(1.0 / SETTLE_FRACTION) / decay_rate
    else:
        # Twice the time e^(|α|t)‖e(0)‖ takes to reach the blow-up bound.
        growth = BLOWUP_FACTOR * max(1.0, initial_error_norm) / initial_error_norm
        settle = 2.0 * math.log(growth) / abs(decay_rate)
    return max(window + min(settle, HORIZON_CAP), period, HORIZON_MIN)


# -------------------------------------------------------------------------------------------
# One run of model (4)
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Run:
    """One simulation of model (4) under a control law.

    Attributes
    ----------
    t
        Solver step times [s].
    y
        States at the steps, shape (8, n): q [m, m, rad], q̇ [m/s, m/s, rad/s], then the ISE
        integrals ∫‖e1,xy‖² dt [m² s] and ∫e13² dt [rad² s].
    dense
        Dense output of the integrated state (e1, e2, ISEs) for t within [t[0], t[-1]]
        (vectorised), shape (8, n): the error coordinates, from which :meth:`states` adds
        the reference back.
    success
        Whether the integrator reached the requested end or the blow-up event.
    message
        The integrator's message, or the exception's text.
    diverged
        Whether the blow-up event ended the run.
    t_end
        Requested end time [s].
    reference
        The reference of the run.
    law
        The control law of the run.
    exhausted
        Whether the run was abandoned at its work budget (``_MAX_EVALUATIONS``): a limit of
        this tool, not a failure of the integration, so it proves nothing either way.
    evaluations
        Right-hand-side evaluations spent [-].
    pieces
        Pieces the horizon was integrated in (restarts at the reference's breakpoints, dense
        knots straddled: :func:`_next_piece`).
    """

    t: FloatArray
    y: FloatArray
    dense: Callable[[FloatArray], FloatArray] | None
    success: bool
    message: str
    diverged: bool
    t_end: float
    reference: Reference
    law: TorqueLaw
    exhausted: bool = False
    evaluations: int = 0
    pieces: int = 0

    def error_states(self, times: FloatArray) -> FloatArray:
        """(e1, e2, ISEs) at ``times`` (within the run) from the dense output, shape (8, n)."""
        if self.dense is None:
            raise ValueError("the run has no dense output")
        return self.dense(np.asarray(times, dtype=float))

    def states(self, times: FloatArray) -> FloatArray:
        """State (q, q̇, ISEs) at ``times`` (within the run), shape (8, n)."""
        times = np.asarray(times, dtype=float)
        y = self.error_states(times).copy()
        ref = self.reference.sample(times)
        y[:3] += ref.pose.T
        y[3:6] += ref.velocity.T
        return y

    def errors(self, times: FloatArray) -> tuple[FloatArray, FloatArray]:
        """e1, e2 at ``times``, each shape (n, 3)."""
        y = self.error_states(times)
        return y[:3].T.copy(), y[3:6].T.copy()

    def torques(self, times: FloatArray) -> FloatArray:
        """Wheel torques of the law at ``times`` [N m], shape (n, 3)."""
        times = np.asarray(times, dtype=float)
        y = self.error_states(times)
        ref = self.reference.sample(times)
        q, qdot = y[:3].T + ref.pose, y[3:6].T + ref.velocity
        return self.law.torque(q, qdot, ref.pose, ref.velocity, ref.acceleration)


class _AbortError(Exception):
    """Stops a hopeless integration (a stage that is not finite)."""


class _BudgetError(_AbortError):
    """Stops a run that has spent its work budget (checked after every step attempted)."""


#: Knots of the reference closer together than this many of the integrator's natural steps
#: (its last step not cut short by a piece's end) are straddled rather than restarted at
#: (:func:`_next_piece`).
_KNOT_STEPS = 8


def _reference_jumps(reference: Reference, breaks: FloatArray) -> list[bool]:
    """Whether the reference's pose or velocity jumps at each breakpoint (beyond rounding).

    The two sides of each breakpoint t, at t and at the next float, in one vectorised sample;
    see :func:`_rebase`.
    """
    if breaks.size == 0:
        return []
    left = reference.sample(breaks)
    right = reference.sample(np.nextafter(breaks, np.inf))
    scale = 1.0 + np.maximum(np.abs(left.pose).max(axis=1), np.abs(left.velocity).max(axis=1))
    gap = np.maximum(
        np.abs(left.pose - right.pose).max(axis=1),
        np.abs(left.velocity - right.velocity).max(axis=1),
    )
    return [bool(j) for j in gap > 1e-12 * scale]


def _next_piece(
    a: float,
    t_end: float,
    breaks: FloatArray,
    jumps: Sequence[bool],
    nxt: int,
    h_natural: float | None,
) -> tuple[float, float, int]:
    """The next piece (a, b) of :func:`simulate`'s horizon and the index of the breakpoint after b.

    A piece ends at the reference's next jump (where e must be rebased, :func:`_rebase`), at
    the end of the horizon, or at the first knot at least :data:`_KNOT_STEPS` natural steps
    past its start: knots closer together are straddled.  A knot of a waypoint spline is a
    kink of ẋ2*, which enters ė2 only multiplied by e (:func:`simulate`, Notes), so a step
    across it is one the step-size control accepts or shrinks like any other; restarting at
    each of 2 000 knots 0.05 s apart costs one full DOP853 step per knot.  Sparse knots are
    restarted at.
    """
    reach = a + (_KNOT_STEPS * h_natural if h_natural is not None else 0.0)
    j = nxt
    while j < len(breaks) and (breaks[j] <= a or (breaks[j] < reach and not jumps[j])):
        j += 1
    if j < len(breaks) and breaks[j] < t_end:
        return a, float(breaks[j]), j + 1
    return a, t_end, len(breaks)


def _rebase(y: FloatArray, reference: Reference, t: float) -> FloatArray:
    """Error coordinates just after a breakpoint t, from those just before it.

    The robot's q and q̇ are continuous; where the reference jumps (an aperiodic spline
    stopping dead at its last row: x2* jumps to 0), e = (q − q_d, q̇ − q̇_d) jumps by the
    reference's jump: e(t⁺) = e(t⁻) + (q_d, q̇_d)(t⁻) − (q_d, q̇_d)(t⁺).  At a knot (a C²
    spline) the two sides agree and e is unchanged to rounding.
    """
    sides = reference.sample(np.array([t, math.nextafter(t, math.inf)]))
    out = y.copy()
    out[:3] += sides.pose[0] - sides.pose[1]
    out[3:6] += sides.velocity[0] - sides.velocity[1]
    return out


def simulate(
    robot: RobotParameters,
    reference: Reference,
    law: TorqueLaw,
    q0: npt.ArrayLike,
    qdot0: npt.ArrayLike,
    duration: float,
    *,
    blowup_bound: float | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> Run:
    """Integrate model (4), D q̈ + C(q̇) q̇ = B(φ) τ, under ``law`` from (q0, q̇0).

    Parameters
    ----------
    robot
        Robot parameters (D, a, B(φ) of eq. (4)).
    reference
        The reference q_d(t) the law tracks; the run starts at ``reference.start_time``.
    law
        τ(q, q̇, q_d, q̇_d, q̈_d) [N m].
    q0, qdot0
        Initial pose [m, m, rad] and world-frame rate [m/s, m/s, rad/s].
    duration
        Simulated time [s].
    blowup_bound
        Terminal event when ‖e‖ reaches it [SI]; None: no event.
    rtol, atol
        DOP853 tolerances, on the error coordinates (e1, e2) and the ISE integrals.

    Returns
    -------
    Run
        Never raises for numerical trouble: a failure is ``success=False`` with the message.

    Notes
    -----
    The state integrated is y = (e1, e2, ∫‖e1,xy‖², ∫e13²) with e1 = q − q_d(t),
    e2 = q̇ − q̇_d(t): at each evaluation the robot's state q = q_d + e1, q̇ = q̇_d + e2 is
    rebuilt, the law gives B(φ)τ, model (4) gives q̈ = D⁻¹(B(φ)τ − C(q̇)q̇), and
    ė2 = q̈ − q̈_d.  This is model (4) under the law in other coordinates (the error dynamics
    of the paper-errata page are not used), with two gains: the tolerances bound the error of
    e itself, what every metric measures, instead of rtol·|q| (at 10 rad/s the heading grows
    to 3000 rad in 300 s, so rtol·|q| would be an absolute error of 3e-6 rad); and the reference's
    own time dependence cancels from ė2 except through terms multiplied by e, so the
    integrator does not have to resolve the reference where the error is small.

    The horizon is integrated piece by piece between the reference's breakpoints
    (:meth:`Reference.breakpoints`: a waypoint spline's knots, where its third derivative
    jumps), restarting DOP853 at each with the last step size, so that no step straddles a
    kink of ẋ2* or a jump of the reference; knots closer together than a few natural steps
    are straddled instead (:func:`_next_piece`).  One dense output covers the steps of every
    piece (:class:`~omnicert.analyses.simulation.dop853.Dense`).  The blow-up event is detected
    at step ends and located by ``brentq`` on the step's dense output, as ``solve_ivp`` does.
    """
    from scipy.optimize import brentq

    t0 = reference.start_time
    t_end = t0 + duration
    field = field_for(robot, law)
    budget = _MAX_EVALUATIONS

    def over_budget(spent: int) -> None:
        if spent > budget:
            raise _BudgetError(f"more than {budget} right-hand-side evaluations")

    stepper = Stepper(field, reference, rtol, atol, over_budget)
    bound = None if blowup_bound is None else float(blowup_bound)

    def excess(y: FloatArray) -> float:
        return float(np.sqrt(y[0:6] @ y[0:6])) - (bound or 0.0)

    start = reference.sample(np.array([t0]))
    y = np.concatenate(
        [
            np.asarray(q0, float) - start.pose[0],
            np.asarray(qdot0, float) - start.velocity[0],
            [0.0, 0.0],
        ]
    )
    breaks = reference.breakpoints(t0, t_end)
    jumps = _reference_jumps(reference, breaks)
    steps = Steps()
    ts: list[float] = [t0]
    ys: list[FloatArray] = [y.copy()]
    diverged = False
    message = "The solver successfully reached the end of the integration interval."
    failed = False
    h_natural: float | None = None
    g_old = excess(y) if bound is not None else -1.0
    pieces = 0

    def abandoned(exc: Exception) -> Run:
        budget_spent = isinstance(exc, _BudgetError)
        return Run(
            np.zeros(0),
            np.zeros((8, 0)),
            None,
            False,
            str(exc) if budget_spent else f"{type(exc).__name__}: {exc}",
            False,
            t_end,
            reference,
            law,
            budget_spent,
            stepper.evaluations,
            pieces,
        )

    try:
        with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"):
            warnings.simplefilter("always")
            a_piece, nxt = t0, 0
            while a_piece < t_end:
                a_piece, b_piece, nxt = _next_piece(a_piece, t_end, breaks, jumps, nxt, h_natural)
                if not b_piece > a_piece:
                    a_piece = b_piece
                    continue
                pieces += 1
                first = None if h_natural is None else min(h_natural, b_piece - a_piece)
                stepper.start(a_piece, y, b_piece, first)
                while not stepper.finished:
                    t_before = stepper.t
                    try:
                        stepper.step(steps)
                    except TooSmallStepError:
                        failed = True
                        message = f"at t = {t_before:.6g} s: failed"
                        break
                    if stepper.t < b_piece:
                        h_natural = stepper.h_abs
                    elif h_natural is None:
                        h_natural = stepper.step_size or (b_piece - a_piece)
                    if bound is not None:
                        g_new = excess(stepper.y)
                        if g_old <= 0.0 <= g_new:
                            last = steps.dense(field, reference, len(steps.h) - 1)
                            t_hit = float(
                                brentq(
                                    lambda s, f=last: excess(f(s)),
                                    t_before,
                                    stepper.t,
                                    xtol=4 * np.finfo(float).eps,
                                )
                            )
                            ts.append(t_hit)
                            ys.append(np.asarray(last(t_hit), float))
                            diverged = True
                            message = "A termination event occurred."
                            break
                        g_old = g_new
                    ts.append(stepper.t)
                    ys.append(stepper.y)
                if failed or diverged:
                    break
                y = _rebase(stepper.y, reference, float(b_piece))
                a_piece = b_piece
                if bound is not None:
                    g_old = excess(y)
                    if g_old >= 0.0:  # the reference's jump alone puts ‖e‖ past the bound
                        diverged = True
                        message = "A termination event occurred."
                        break
            dense = steps.dense(field, reference) if steps.h else None
    except StageError as exc:
        return abandoned(_AbortError(str(exc)))
    except (_AbortError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return abandoned(exc)
    t_arr = np.asarray(ts, float)
    y_err = np.stack(ys, axis=1)
    ok_values = bool(np.all(np.isfinite(y_err)))
    numerical = [w for w in caught if not issubclass(w.category, _NOT_NUMERICAL)]
    if numerical and not failed and not diverged:
        message = f"{message} (warning: {numerical[0].message})"
    success = not failed and ok_values and not (numerical and not diverged)
    if not ok_values:
        message = "the state became non-finite"
    ref = reference.sample(t_arr)
    y_q = y_err.copy()
    y_q[:3] += ref.pose.T
    y_q[3:6] += ref.velocity.T
    return Run(
        t_arr,
        y_q,
        dense,
        success,
        message,
        diverged,
        t_end,
        reference,
        law,
        False,
        stepper.evaluations,
        pieces,
    )
