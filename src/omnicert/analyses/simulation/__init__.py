"""Simulation of the robot model (4) under law (29), with the computed-torque comparison.

What is integrated is the robot itself, D q̈ + C(q̇) q̇ = B(φ) τ (paper eq. (4), with the
corrections of docs/paper-errata.md#model), with the wheel
torques τ of :class:`omnicert.core.controller.PassivityLaw` (eq. (29), item 4) recomputed from the
state at every evaluation: not the error equation, so that the simulation checks the model, the
law and the error dynamics together.  The state integrated is the robot's in error coordinates,
(e1, e2) = (q − q_d(t), q̇ − q̇_d(t)), plus two quadrature states for the ISE integrals: each
evaluation rebuilds q and q̇ from them (:func:`simulate`, Notes).  scipy's DOP853 at rtol 1e-9,
atol 1e-11 on those coordinates, restarted at the breakpoints of the reference (a waypoint
spline's knots, where they are not denser than the integrator's steps; its jumps), with the
pieces' dense outputs stitched together.

Metrics (docs/methods/simulation.md#metrics), with e = (e1, e2) = (q − q_d, q̇ − q̇_d):

- final error ‖e(T_end)‖ [SI, mixed units as in the paper];
- ISE ∫‖e1,xy‖² dt [m² s] and ∫e13² dt [rad² s];
- 2% settling time: the last time ‖e1‖ exceeds 2% of ‖e1(0)‖ [s] (null when e1(0) = 0, or
  when it never settles within the horizon);
- blow-up bound ‖e‖ > 10³·max(1, ‖e(0)‖): a terminal event, and the case is refuted
  ("diverges");
- peak |τᵢ| per wheel, the wheel and time of the largest (wheels numbered 1-3 as τ1..τ3 of
  eq. (4)); refined between samples of the dense output.

Horizon (passed in by the pipeline as ``context["linearised_decay_rate"]`` = α, so that the
sibling analyses stay independent): with an initial error, T = t0 + max(W + min(T_α, 300 s),
P, 10 s), where T_α = 2 ln(50)/α (twice the time e^(−αt) takes to fall to 2%, to cover the
transient constant and the nonlinearity) when α > 0, twice the time e^(|α|t)‖e(0)‖ takes to
reach the blow-up bound when α < 0, and 60 s when α is unknown; P is the period (one at least) and W
an aperiodic reference's moving window.  Without an initial state the robot starts on the
reference and T = t0 + max(P, W + 10 s, 10 s): the run then measures the feed-forward torques.
The 300 s cap bounds the settling allowance only, never the declared path: a waypoint file of
900 s is simulated to its end, so that a torque limit exceeded late on the path is seen.

Cost, and why a run is never stopped early: the run always reaches T (or the blow-up event), so
every metric is the one defined above at T and nothing can be missed after an early stop.  The
tolerance acts on e itself, the quantity every metric measures, and the reference's own time
dependence enters ė2 only through terms multiplied by e; so the steps are set by how fast e
changes, not by how fast the reference moves, and grow once ‖e‖ is below the absolute tolerance
(the rest of a converged run then costs a few long steps).  An early stop would need a proof
that the rest of the trajectory can neither reach the blow-up bound nor a torque limit; this
analysis is not sound and has none, so it does not stop: it may only refute or corroborate, and
stays as able to refute as a run over the whole horizon.  The work budget (right-hand-side
evaluations, never seconds) ends a run as ``failed``, with no conclusion.

Status: ``refuted`` when the integration fails, the error passes the blow-up bound, or a peak
wheel torque exceeds ``limits.wheel_torque`` (the reason names the wheel and the time);
``corroborates`` when the error falls below 2% of ‖e(0)‖ by the end (or, from zero error, stays
below 1e-6); ``informational`` when it does neither (inconclusive: not settled within the
capped horizon, or bounded but not decaying).  Never ``certified`` (docs/verdicts.md#analyses).

Computed-torque comparison (docs/methods/simulation.md#computed-torque; the paper's Section 4):
the classical law τ = B⁻¹(φ)[D(q̈* − K_p e1 − K_d e2) + C(q̇)q̇] with K_p = kp·I [1/s²],
K_d = 2√kp·I [1/s], from the same initial state over the same horizon, with kp found by
bracketed root-finding (``scipy.optimize.brentq`` on ln kp) so that its peak wheel torque
equals that of (29).  The bracket's upper end comes from the torque at t = 0, which the peak
cannot be below.  Both ISEs are reported with kp, and whether the passive law is better (the
paper's claim), whatever it shows.  Skipped without an initial state (zero error: nothing to
compare, docs/input.md#initial-state).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from omnicert.analyses.context import Context
from omnicert.analyses.records import AnalysisResult, Status, finite_or_none
from omnicert.core.controller import ComputedTorqueLaw, PassivityLaw, TorqueLaw
from omnicert.core.model import RobotParameters, input_matrix
from omnicert.core.spec import Spec
from omnicert.core.trajectory import Reference

__all__ = [
    "BLOWUP_FACTOR",
    "HORIZON_CAP",
    "SIMULATION_KEYS",
    "Run",
    "analyse",
    "compare_computed_torque",
    "run_metrics",
    "simulate",
    "simulation_horizon",
]

FloatArray = npt.NDArray[np.float64]

#: Keys of ``analyses.simulation`` in the JSON output (docs/verdicts.md#json-analyses plus this
#: module's).
SIMULATION_KEYS = (
    "converged",
    "diverged",
    "final_error",
    "initial_error",
    "blowup_bound",
    "peak_wheel_torque",
    "peak_wheel",
    "peak_time",
    "ise_position",
    "ise_heading",
    "settling_time",
    "horizon",
    "wheel_torque_limit",
    "exceeds_limit",
    "first_exceedance",
    "start_on_reference",
    "comparison",
)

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
#: Final ‖e‖ that counts as "stayed on the reference" when e(0) = 0 [SI]; far above the
#: integration error (rtol 1e-9) and far below any physical error.
_ZERO_ERROR_TOL = 1e-6
#: Integration tolerances: peak torques and ISEs are then accurate to about 1e-8 relative,
#: far below the 2% the paper's figure can be read to.
RTOL = 1e-9
ATOL = 1e-11
#: Dense-output samples on which peaks, settling and exceedances are located (then refined),
#: and samples kept in ``data`` for the report's figures.
_DENSE_POINTS = 4001
#: Samples per period of a periodic reference on that grid, and the most grid samples: the
#: steps of the error coordinates are long where the error is small, so the grid no longer
#: relies on them to resolve the reference's feed-forward torques.
_PER_PERIOD = 64
_MAX_GRID = 200_001
_SERIES_POINTS = 2001
#: Warning categories that say nothing about the numbers (library deprecations): ignored; any
#: other warning during an integration makes the run a failure (docs/verdicts.md#solver-warnings).
_NOT_NUMERICAL = (DeprecationWarning, PendingDeprecationWarning, FutureWarning)
#: Right-hand-side evaluations after which a run is abandoned.  A 300 s horizon of the paper's
#: case needs about 3·10³, the circle at 10 rad/s 1.5·10⁴, a waypoint spline 16 per knot met
#: (one restarted DOP853 step with its dense output: 10⁵ for 6 000 knots).  A limit of this
#: tool, not an integration failure: the analysis then fails with no conclusion, it does not
#: refute.
_MAX_EVALUATIONS = 1_000_000
#: Relative tolerance of the peak-torque match of the computed-torque comparison (brentq's; the
#: reported run, at the full tolerance, matches to about the search runs' accuracy, 1e-6).
_MATCH_RTOL = 1e-7
#: Tolerances of the root-finding runs of the comparison (peaks to about 1e-6 relative); the
#: run reported is repeated at RTOL, ATOL.
_SEARCH_RTOL = 1e-6
_SEARCH_ATOL = 1e-8
#: Halvings of kp in the search for the bracket's lower end (down to 1/4096 of the t = 0 kp).
_SCAN_STEPS = 12
#: Most brentq iterations of the match (each one simulation); it needs about 10 at most.
_MATCH_MAXITER = 40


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
    """Raised inside the right-hand side to stop a hopeless integration."""


class _BudgetError(_AbortError):
    """Raised inside the right-hand side when the run has spent its work budget."""


Force = Callable[[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]


def _same_wheels(model: RobotParameters, robot: RobotParameters) -> bool:
    """Whether B(φ) of the law's model and of the simulated robot are the same matrix."""
    return bool(
        model.wheel_radius == robot.wheel_radius and model.wheel_distance == robot.wheel_distance
    )


def _generalised_force(robot: RobotParameters, law: TorqueLaw) -> Force:
    """B(φ)τ of ``law`` as a function of (q, q̇, q_d, q̇_d, q̈_d) [N, N, N m].

    The two laws of :mod:`omnicert.core.controller` state their generalised force, of which their
    torque is τ = B⁻¹(φ)·force (eq. (4); B⁻¹ in the closed form of the paper-errata page,
    tested against B(φ) in tests/test_model.py), so B(φ)τ is that force; any other law goes
    through its torques and B(φ) of eq. (4).
    """
    if isinstance(law, PassivityLaw | ComputedTorqueLaw) and _same_wheels(law.robot, robot):
        # B(φ)τ = B(φ)B̂⁻¹(φ)·force = force only when the law's wheel geometry is the robot's:
        # a plant with other wheels (r, L) scales it (docs/methods/robust.md).
        return law.force

    def through_torques(
        q: FloatArray, qd: FloatArray, pose: FloatArray, vel: FloatArray, acc: FloatArray
    ) -> FloatArray:
        out: FloatArray = input_matrix(robot, q[2]) @ law.torque(q, qd, pose, vel, acc)
        return out

    return through_torques


class _Stitched:
    """Dense output of consecutive solver steps, possibly of several solver instances.

    ``ts`` are the step ends (increasing) and ``interpolants[i]`` is valid on
    [ts[i], ts[i + 1]]; times outside [ts[0], ts[-1]] use the first or last one.
    """

    __slots__ = ("interpolants", "ts")

    def __init__(self, ts: FloatArray, interpolants: list[Callable[[FloatArray], FloatArray]]):
        self.ts = ts
        self.interpolants = interpolants

    def __call__(self, t: FloatArray) -> FloatArray:
        t = np.asarray(t, dtype=float)
        scalar = t.ndim == 0
        tv = np.atleast_1d(t)
        seg = np.clip(np.searchsorted(self.ts, tv, side="left") - 1, 0, len(self.interpolants) - 1)
        out = np.empty((8, tv.size))
        # Group the times by segment: one vectorised interpolant call per segment met.
        order = np.argsort(seg, kind="stable")
        bounds = np.flatnonzero(np.diff(seg[order])) + 1
        for chunk in np.split(order, bounds):
            if chunk.size:
                out[:, chunk] = self.interpolants[int(seg[chunk[0]])](tv[chunk])
        return out[:, 0] if scalar else out


#: Knots of the reference closer together than this many of the integrator's natural steps
#: (its last step not cut short by a piece's end) are straddled rather than restarted at
#: (:func:`_next_piece`).
_KNOT_STEPS = 8


def _reference_jumps(
    sample: Callable[[float], tuple[FloatArray, FloatArray, FloatArray]], t: float
) -> bool:
    """Whether the reference's pose or velocity jumps at t (beyond rounding), see _rebase."""
    pose_l, vel_l, _ = sample(t)
    pose_r, vel_r, _ = sample(math.nextafter(t, math.inf))
    scale = 1.0 + max(float(np.max(np.abs(pose_l))), float(np.max(np.abs(vel_l))))
    gap = max(float(np.max(np.abs(pose_l - pose_r))), float(np.max(np.abs(vel_l - vel_r))))
    return gap > 1e-12 * scale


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
    each of 2 000 knots 0.05 s apart cost one full DOP853 step per knot.  Sparse knots are
    restarted at, as every knot was before.
    """
    reach = a + (_KNOT_STEPS * h_natural if h_natural is not None else 0.0)
    j = nxt
    while j < len(breaks) and (breaks[j] <= a or (breaks[j] < reach and not jumps[j])):
        j += 1
    if j < len(breaks) and breaks[j] < t_end:
        return a, float(breaks[j]), j + 1
    return a, t_end, len(breaks)


def _rebase(
    y: FloatArray, sample: Callable[[float], tuple[FloatArray, FloatArray, FloatArray]], t: float
) -> FloatArray:
    """Error coordinates just after a breakpoint t, from those just before it.

    The robot's q and q̇ are continuous; where the reference jumps (an aperiodic spline
    stopping dead at its last row: x2* jumps to 0), e = (q − q_d, q̇ − q̇_d) jumps by the
    reference's jump: e(t⁺) = e(t⁻) + (q_d, q̇_d)(t⁻) − (q_d, q̇_d)(t⁺).  At a knot (a C²
    spline) the two sides agree and e is unchanged to rounding.
    """
    pose_l, vel_l, _ = sample(t)
    pose_r, vel_r, _ = sample(math.nextafter(t, math.inf))
    out = y.copy()
    out[:3] += pose_l - pose_r
    out[3:6] += vel_l - vel_r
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
    to 3000 rad in 300 s, so rtol·|q| was an absolute error of 3e-6 rad); and the reference's
    own time dependence cancels from ė2 except through terms multiplied by e, so the
    integrator does not have to resolve the reference where the error is small.

    The horizon is integrated piece by piece between the reference's breakpoints
    (:meth:`Reference.breakpoints`: a waypoint spline's knots, where its third derivative
    jumps), restarting DOP853 at each with the last step size, so that no step straddles a
    kink of ẋ2* or a jump of the reference; knots closer together than a few natural steps
    are straddled instead (:func:`_next_piece`).  The pieces' dense outputs are stitched into
    one.  The blow-up event is
    detected at step ends and located by ``brentq`` on the step's dense output, as
    ``solve_ivp`` does.
    """
    from scipy.integrate import DOP853
    from scipy.optimize import brentq

    inertia = np.diag(robot.inertia).copy()
    a = float(robot.a)
    t0 = reference.start_time
    t_end = t0 + duration
    sample = reference.sampler()
    force = _generalised_force(robot, law)
    finite = np.isfinite

    evaluations = 0

    def rhs(t: float, y: FloatArray) -> FloatArray:
        nonlocal evaluations
        evaluations += 1
        if evaluations > _MAX_EVALUATIONS:
            raise _BudgetError(f"more than {_MAX_EVALUATIONS} right-hand-side evaluations")
        pose, vel, acc = sample(t)
        e1 = y[:3]
        e2 = y[3:6]
        q = pose + e1
        qd = vel + e2
        f = force(q, qd, pose, vel, acc)
        out = np.empty(8)
        out[:3] = e2
        # Model (4): q̈ = D⁻¹ (B(φ) τ − C(q̇) q̇), with C(q̇)q̇ = a φ̇ (ẏ, −ẋ, 0); ė2 = q̈ − q̈_d.
        spin = a * qd[2]
        out[3] = (f[0] - spin * qd[1]) / inertia[0] - acc[0]
        out[4] = (f[1] + spin * qd[0]) / inertia[1] - acc[1]
        out[5] = f[2] / inertia[2] - acc[2]
        out[6] = e1[0] * e1[0] + e1[1] * e1[1]
        out[7] = e1[2] * e1[2]
        if not finite(out).all():
            # A NaN derivative would make the step-size control loop forever: stop here.
            raise _AbortError(f"non-finite state derivative at t = {t:.6g} s")
        return out

    bound = None if blowup_bound is None else float(blowup_bound)

    def excess(y: FloatArray) -> float:
        return float(np.sqrt(y[0:6] @ y[0:6])) - (bound or 0.0)

    start = sample(t0)
    y = np.concatenate(
        [np.asarray(q0, float) - start[0], np.asarray(qdot0, float) - start[1], [0.0, 0.0]]
    )
    breaks = reference.breakpoints(t0, t_end)
    jumps = [bool(_reference_jumps(sample, float(t))) for t in breaks]
    ts: list[float] = [t0]
    ys: list[FloatArray] = [y.copy()]
    interpolants: list[Callable[[FloatArray], FloatArray]] = []
    diverged = False
    message = "The solver successfully reached the end of the integration interval."
    failed = False
    h_natural: float | None = None
    g_old = excess(y) if bound is not None else -1.0
    pieces = 0

    def abandoned(exc: Exception) -> Run:
        budget = isinstance(exc, _BudgetError)
        return Run(
            np.zeros(0),
            np.zeros((8, 0)),
            None,
            False,
            str(exc) if budget else f"{type(exc).__name__}: {exc}",
            False,
            t_end,
            reference,
            law,
            budget,
            evaluations,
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
                solver = DOP853(
                    rhs,
                    float(a_piece),
                    y,
                    float(b_piece),
                    rtol=rtol,
                    atol=atol,
                    first_step=first,
                )
                while solver.status == "running":
                    t_before = solver.t
                    solver.step()
                    if solver.status == "failed":
                        failed = True
                        message = f"at t = {t_before:.6g} s: {solver.status}"
                        break
                    interp = solver.dense_output()
                    if solver.t < b_piece:
                        h_natural = float(solver.h_abs)
                    elif h_natural is None:
                        h_natural = float(solver.step_size or (b_piece - a_piece))
                    if bound is not None:
                        g_new = excess(solver.y)
                        if g_old <= 0.0 <= g_new:
                            t_hit = float(
                                brentq(
                                    lambda s, f=interp: excess(f(s)),
                                    t_before,
                                    solver.t,
                                    xtol=4 * np.finfo(float).eps,
                                )
                            )
                            ts.append(t_hit)
                            ys.append(np.asarray(interp(t_hit), float))
                            interpolants.append(interp)
                            diverged = True
                            message = "A termination event occurred."
                            break
                        g_old = g_new
                    ts.append(float(solver.t))
                    ys.append(solver.y.copy())
                    interpolants.append(interp)
                if failed or diverged:
                    break
                y = _rebase(solver.y, sample, float(b_piece))
                a_piece = b_piece
                if bound is not None:
                    g_old = excess(y)
                    if g_old >= 0.0:  # the reference's jump alone puts ‖e‖ past the bound
                        diverged = True
                        message = "A termination event occurred."
                        break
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
        _Stitched(t_arr, interpolants) if interpolants else None,
        success,
        message,
        diverged,
        t_end,
        reference,
        law,
        False,
        evaluations,
        pieces,
    )


# -------------------------------------------------------------------------------------------
# Metrics
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """Metrics of one finished run (module docstring; docs/methods/simulation.md#metrics).

    Attributes
    ----------
    final_error
        ‖e(T_end)‖ [SI].
    ise_position, ise_heading
        ∫‖e1,xy‖² dt [m² s], ∫e13² dt [rad² s].
    settling_time
        Last time ‖e1‖ > 2% of ‖e1(0)‖, from the start [s]; None when e1(0) = 0 or not settled.
    peak_wheel_torque
        max_t |τᵢ(t)| for each wheel [N m].
    peak_wheel
        Wheel (1-3) of the largest peak.
    peak_time
        Time of the largest peak, from the start [s].
    grid
        Dense sample times [s] (solver steps and a uniform grid).
    """

    final_error: float
    ise_position: float
    ise_heading: float
    settling_time: float | None
    peak_wheel_torque: tuple[float, float, float]
    peak_wheel: int
    peak_time: float
    grid: FloatArray


def _grid(run: Run) -> FloatArray:
    """Sample times of the metrics [s].

    The steps and their quarters, a uniform grid, and at least ``_PER_PERIOD`` samples per
    period of a periodic reference (up to ``_MAX_GRID``).
    """
    t0, t1 = float(run.t[0]), float(run.t[-1])
    quarters = (run.t[:-1, None] + np.diff(run.t)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
    n = _DENSE_POINTS
    period = run.reference.period
    if period is not None and period > 0.0:
        n = max(n, min(_MAX_GRID, math.ceil((t1 - t0) / period * _PER_PERIOD) + 1))
    out: FloatArray = np.unique(np.concatenate([run.t, quarters, np.linspace(t0, t1, n)]))
    return out


def _refine_max(
    f: Callable[[float], float], lo: float, hi: float, best: float
) -> tuple[float, float]:
    """Maximise f on [lo, hi] by a bounded scalar search; return (value, t), not below best."""
    from scipy.optimize import minimize_scalar

    if hi <= lo:
        return best, lo
    res = minimize_scalar(
        lambda t: -f(t),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-10 * max(1.0, abs(hi))},
    )
    return -float(res.fun), float(res.x)


def _crossing(f: Callable[[float], float], lo: float, hi: float) -> float:
    """Return a root of f between lo (f > 0) and hi (f ≤ 0), found by brentq."""
    from scipy.optimize import brentq

    if f(hi) > 0.0 or f(lo) <= 0.0:
        return lo
    return float(brentq(f, lo, hi, xtol=1e-12 * max(1.0, abs(hi))))


def run_metrics(run: Run) -> RunMetrics:
    """Compute the metrics of a successful run (see :class:`RunMetrics`)."""
    grid = _grid(run)
    t0 = float(run.t[0])
    e1, e2 = run.errors(grid)
    final = float(np.linalg.norm(np.concatenate([e1[-1], e2[-1]])))
    y_end = run.y[:, -1]
    # Settling: last crossing of the 2% band of ‖e1(0)‖.
    n1 = np.linalg.norm(e1, axis=1)
    settling: float | None = None
    threshold = SETTLE_FRACTION * float(n1[0])
    if n1[0] > 0.0:
        above = np.nonzero(n1 > threshold)[0]
        last = int(above[-1]) if above.size else 0
        if last < grid.size - 1:

            def excess(t: float) -> float:
                a, _ = run.errors(np.array([t]))
                return float(np.linalg.norm(a[0])) - threshold

            settling = _crossing(excess, float(grid[last]), float(grid[last + 1])) - t0
    # Peak wheel torques, each refined around its best sample.
    tau = np.abs(run.torques(grid))
    peaks: list[float] = []
    times: list[float] = []
    for i in range(3):
        j = int(np.argmax(tau[:, i]))
        lo, hi = float(grid[max(j - 1, 0)]), float(grid[min(j + 1, grid.size - 1)])

        def mag(t: float, i: int = i) -> float:
            return float(abs(run.torques(np.array([t]))[0, i]))

        value, when = _refine_max(mag, lo, hi, float(tau[j, i]))
        if value < tau[j, i]:
            value, when = float(tau[j, i]), float(grid[j])
        peaks.append(value)
        times.append(when)
    wheel = int(np.argmax(peaks))
    return RunMetrics(
        final_error=final,
        ise_position=float(y_end[6]),
        ise_heading=float(y_end[7]),
        settling_time=settling,
        peak_wheel_torque=(peaks[0], peaks[1], peaks[2]),
        peak_wheel=wheel + 1,
        peak_time=times[wheel] - t0,
        grid=grid,
    )


def _first_exceedance(
    run: Run, grid: FloatArray, limit: float, peaks: Sequence[float] | None = None
) -> tuple[int, float] | None:
    """(wheel 1-3, time from start [s]) where some |τᵢ| first exceeds ``limit``, or None.

    ``peaks`` are the refined peaks of :func:`run_metrics`: the decision is the same as the
    reported peak's (a refined peak above the limit between two grid points is an exceedance;
    deciding on the grid alone printed "peak 16.8989 N m, within the limit 16.882 N m").
    """
    tau = np.abs(run.torques(grid))
    over = tau > limit
    rows = np.nonzero(over.any(axis=1))[0]
    t0 = float(run.t[0])
    if rows.size == 0:
        if peaks is None or max(peaks) <= limit:
            return None
        # Every grid sample is within the limit but a refined peak is not: the first crossing
        # lies before that peak, after the grid point that precedes it.
        first: tuple[int, float] | None = None
        for i in range(3):
            if peaks[i] <= limit:
                continue
            j = int(np.argmax(tau[:, i]))
            lo, hi = float(grid[max(j - 1, 0)]), float(grid[min(j + 1, grid.size - 1)])

            def mag(t: float, i: int = i) -> float:
                return float(abs(run.torques(np.array([t]))[0, i]))

            value, when = _refine_max(mag, lo, hi, float(tau[j, i]))
            if value <= limit:
                when = float(grid[j])

            def below_i(t: float, i: int = i) -> float:
                return limit - mag(t, i)

            before = float(grid[max(int(np.searchsorted(grid, when)) - 1, 0)])
            at = _crossing(below_i, before, when) - t0 if below_i(when) <= 0.0 else when - t0
            if first is None or at < first[1]:
                first = (i + 1, at)
        return first
    j = int(rows[0])
    wheel = int(np.argmax(tau[j] - limit))
    if j == 0:
        return wheel + 1, 0.0

    def below(t: float) -> float:
        return limit - float(abs(run.torques(np.array([t]))[0, wheel]))

    return wheel + 1, _crossing(below, float(grid[j - 1]), float(grid[j])) - t0


# -------------------------------------------------------------------------------------------
# Computed-torque comparison
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Comparison:
    """The classical computed-torque run whose peak wheel torque matches (29)'s.

    Attributes
    ----------
    kp
        K_p = kp·I [1/s²] (K_d = 2√kp·I [1/s]); None when no kp matches.
    run
        The matching run (None when none matches).
    metrics
        Its metrics.
    evaluations
        Simulations spent by the root-finding.
    reason
        Why no kp matches (None when one does).
    smallest_peak
        When the computed-torque peak stays above the target: (kp [1/s²], peak [N m]) of the
        smallest peak the scan found; None otherwise.
    """

    kp: float | None
    run: Run | None
    metrics: RunMetrics | None
    evaluations: int
    reason: str | None
    smallest_peak: tuple[float, float] | None = None


def compare_computed_torque(
    robot: RobotParameters,
    reference: Reference,
    q0: npt.ArrayLike,
    qdot0: npt.ArrayLike,
    duration: float,
    target_peak: float,
    *,
    blowup_bound: float | None = None,
) -> Comparison:
    """Find kp so that the classical computed torque's peak wheel torque equals ``target_peak``.

    Parameters
    ----------
    robot, reference
        As in :func:`simulate`.
    q0, qdot0
        The initial state of the passive run [m, m, rad], [m/s, m/s, rad/s].
    duration
        The passive run's horizon [s].
    target_peak
        Peak wheel torque of (29) on that run [N m].
    blowup_bound
        As in :func:`simulate`.

    Notes
    -----
    peak(kp) ≥ max_i |τᵢ(0; kp)|, and τ(0; kp) is known without simulating (the law at the
    initial state), so the smallest kp with max_i |τᵢ(0; kp)| = target bounds a root from above;
    it is the root when the computed-torque peak is at t = 0.  Otherwise kp is halved until the
    peak falls below the target, and ``brentq`` on ln kp finds a root in the last bracket, with
    runs at rtol 1e-6; the matching run is then repeated at the full tolerance.  The peak is not
    monotone in kp: when it rises again before reaching the target (or after 12 halvings), no
    kp matches, and the smallest peak found is reported instead.
    """
    from scipy.optimize import brentq

    t0 = reference.start_time
    ref0 = reference.sample(np.array([t0]))
    q0a = np.asarray(q0, float)
    qd0a = np.asarray(qdot0, float)
    count = 0
    cache: dict[float, tuple[Run, RunMetrics | None, bool]] = {}

    def torque0(kp: float) -> float:
        law = ComputedTorqueLaw.critically_damped(robot, kp)
        tau = law.torque(q0a, qd0a, ref0.pose[0], ref0.velocity[0], ref0.acceleration[0])
        return float(np.abs(tau).max())

    def peak(kp: float, *, full: bool = False) -> float:
        """Peak wheel torque of the run at kp [N m] (inf when it fails); cached by kp."""
        nonlocal count
        if kp not in cache or (full and not cache[kp][2]):
            count += 1
            law = ComputedTorqueLaw.critically_damped(robot, kp)
            tol = (RTOL, ATOL) if full else (_SEARCH_RTOL, _SEARCH_ATOL)
            run = simulate(
                robot,
                reference,
                law,
                q0a,
                qd0a,
                duration,
                blowup_bound=blowup_bound,
                rtol=tol[0],
                atol=tol[1],
            )
            ok = run.success and not run.diverged
            cache[kp] = (run, run_metrics(run) if ok else None, full)
        metrics = cache[kp][1]
        return math.inf if metrics is None else max(metrics.peak_wheel_torque)

    def done(
        kp: float | None, reason: str | None = None, best: tuple[float, float] | None = None
    ) -> Comparison:
        if kp is None:
            return Comparison(None, None, None, count, reason, best)
        peak(kp, full=True)
        run, metrics, _ = cache[kp]
        return Comparison(kp, run, metrics, count, None, None)

    # Upper end: the first kp at which the t = 0 torque rises through the target, on a grid
    # of the closed form (cheap, no simulation); the peak of a run is never below it.
    grid = np.logspace(-8, 8, 321)
    t0_peaks = np.array([torque0(float(k)) for k in grid])
    below = t0_peaks < target_peak
    if not below.any():
        k = int(np.argmin(t0_peaks))
        return done(
            None,
            f"no kp gives the passive peak {target_peak:.6g} N m: at t = 0 alone the computed-"
            f"torque law needs at least {t0_peaks[k]:.6g} N m for every kp in [1e-8, 1e8] 1/s²",
            best=(float(grid[k]), float(t0_peaks[k])),
        )
    first_below = int(np.argmax(below))
    ups = np.nonzero(~below[first_below:])[0]
    if ups.size == 0:
        return done(
            None,
            f"the computed-torque torque at t = 0 stays below the passive peak "
            f"{target_peak:.6g} N m for every kp up to 1e8 1/s²: that peak comes from the "
            f"feed-forward later in the run, not from the initial error",
        )
    j = first_below + int(ups[0])
    hi = math.exp(
        brentq(
            lambda u: torque0(math.exp(u)) - target_peak,
            math.log(grid[j - 1]),
            math.log(grid[j]),
            xtol=1e-12,
        )
    )
    # Full accuracy at once: when the computed-torque peak is at t = 0 this is the answer.
    f_hi = peak(hi, full=True) - target_peak
    if abs(f_hi) <= _MATCH_RTOL * target_peak:
        return done(hi)
    if not math.isfinite(f_hi):
        return done(None, f"the computed-torque run at kp = {hi:.6g} 1/s² failed or diverged")
    # Lower end: scan down by factors of 2.  The peak is not monotone in kp (small gains leave
    # large errors, and a large torque to correct them late), so the scan also stops once the
    # peak has risen twice in a row: past its minimum, no smaller kp can match either.
    upper = hi
    best_kp, best_peak = hi, f_hi + target_peak
    lo: float | None = None
    previous = f_hi
    rising = 0
    kp = hi
    for _ in range(_SCAN_STEPS):
        kp /= 2.0
        f_kp = peak(kp) - target_peak
        if f_kp + target_peak < best_peak:
            best_kp, best_peak = kp, f_kp + target_peak
        if f_kp < 0.0:
            lo = kp
            break
        rising = rising + 1 if f_kp > previous else 0
        if rising >= 2:
            break
        previous = f_kp
        upper = kp
    if lo is None:
        return done(
            None,
            f"no kp gives the passive peak {target_peak:.6g} N m: the smallest computed-torque "
            f"peak found (kp halved from {hi:.4g} 1/s²) is {best_peak:.6g} N m at "
            f"kp = {best_kp:.4g} 1/s²",
            best=(best_kp, best_peak),
        )
    try:
        u = brentq(
            lambda u: peak(math.exp(u)) - target_peak,
            math.log(lo),
            math.log(upper),
            xtol=1e-8,
            rtol=_MATCH_RTOL,
            maxiter=_MATCH_MAXITER,
        )
    except (RuntimeError, ValueError) as exc:
        return done(None, f"the peak-torque match did not converge ({exc})")
    return done(math.exp(u))


# -------------------------------------------------------------------------------------------
# The analysis
# -------------------------------------------------------------------------------------------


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


def _failed_record(base: dict[str, Any]) -> dict[str, Any]:
    record: dict[str, Any] = {k: None for k in SIMULATION_KEYS}
    record.update(base)
    return record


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
    base = {
        "initial_error": e0_norm,
        "blowup_bound": bound,
        "horizon": duration,
        "wheel_torque_limit": limit,
        "start_on_reference": on_reference,
    }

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
            record=_failed_record({**base, "converged": False, "diverged": False}),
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
            record=_failed_record({**base, "converged": False, "diverged": False}),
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
            record=_failed_record({**base, "converged": False, "diverged": True}),
            data=_series(run, _SERIES_POINTS),
        )

    m = run_metrics(run)
    converged = m.final_error <= (SETTLE_FRACTION * e0_norm if e0_norm > 0.0 else _ZERO_ERROR_TOL)
    exceed = (
        _first_exceedance(run, m.grid, limit, m.peak_wheel_torque) if limit is not None else None
    )
    data: dict[str, Any] = dict(_series(run, _SERIES_POINTS))

    comparison: dict[str, Any] | None = None
    if not on_reference:
        cmp = compare_computed_torque(
            robot, ref, q0, qd0, duration, max(m.peak_wheel_torque), blowup_bound=bound
        )
        comparison = _comparison_record(cmp, m)
        if cmp.run is not None:
            ct = _series(cmp.run, _SERIES_POINTS)
            data.update({f"ct_{k}": v for k, v in ct.items() if k != "t"})
            data["ct_t"] = ct["t"]

    record = {
        **base,
        "converged": converged,
        "diverged": False,
        "final_error": finite_or_none(m.final_error),
        "peak_wheel_torque": [finite_or_none(x) for x in m.peak_wheel_torque],
        "peak_wheel": m.peak_wheel,
        "peak_time": finite_or_none(m.peak_time),
        "ise_position": finite_or_none(m.ise_position),
        "ise_heading": finite_or_none(m.ise_heading),
        "settling_time": finite_or_none(m.settling_time),
        "exceeds_limit": (exceed is not None) if limit is not None else None,
        "first_exceedance": (
            {"wheel": exceed[0], "time": exceed[1]} if exceed is not None else None
        ),
        "comparison": comparison,
    }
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


def _comparison_record(cmp: Comparison, passive: RunMetrics) -> dict[str, Any]:
    """JSON of the computed-torque comparison (docs/methods/simulation.md#computed-torque)."""
    out: dict[str, Any] = {
        "law": "classical computed torque, Kp = kp I, Kd = 2 sqrt(kp) I",
        "matched_peak_wheel_torque": finite_or_none(max(passive.peak_wheel_torque)),
        "kp": None,
        "kd": None,
        "evaluations": cmp.evaluations,
        "reason": cmp.reason,
        "smallest_peak": (
            {"kp": cmp.smallest_peak[0], "peak_wheel_torque": finite_or_none(cmp.smallest_peak[1])}
            if cmp.smallest_peak is not None
            else None
        ),
        "passive_better": None,
    }
    if cmp.kp is None or cmp.metrics is None:
        return out
    ct = cmp.metrics
    better_pos = passive.ise_position < ct.ise_position
    better_head = passive.ise_heading < ct.ise_heading
    out.update(
        {
            "kp": cmp.kp,
            "kd": 2.0 * math.sqrt(cmp.kp),
            "peak_wheel_torque": [finite_or_none(x) for x in ct.peak_wheel_torque],
            "peak_wheel": ct.peak_wheel,
            "peak_time": finite_or_none(ct.peak_time),
            "ise_position": {
                "passive": finite_or_none(passive.ise_position),
                "computed_torque": finite_or_none(ct.ise_position),
            },
            "ise_heading": {
                "passive": finite_or_none(passive.ise_heading),
                "computed_torque": finite_or_none(ct.ise_heading),
            },
            "settling_time": {
                "passive": finite_or_none(passive.settling_time),
                "computed_torque": finite_or_none(ct.settling_time),
            },
            "passive_better_position": better_pos,
            "passive_better_heading": better_head,
            "passive_better": better_pos and better_head,
        }
    )
    return out
