"""DOP853 for the simulation's error coordinates: scipy's method, stages fused with the field.

The method, its coefficients and its step-size control are those of scipy's
``scipy.integrate.DOP853`` (Hairer, Nørsett & Wanner, *Solving ODEs I*, Sec. II.10: the explicit
Runge-Kutta pair 8(5,3) of Dormand & Prince with its 7th-order dense output), step for step:
the same stages, the same error norm (the 5th- and 3rd-order estimates combined), the same
step-size factors (safety 0.9, within [0.2, 10], exponent −1/8) and the same initial-step rule;
the steps agree with scipy's to the rounding of the error estimate (~1e-7 relative).  What
differs is where the time goes (docs/methods/simulation.md#model):

- each stage evaluates the fused right-hand side (:mod:`~omnicert.analyses.simulation.field`)
  on plain floats, and the reference is sampled once per attempted step at all its stage
  times (one vectorised :meth:`Reference.sample` instead of eleven scalar ones);
- the dense output's three extra stages, which depend only on the step they belong to, are
  computed for all steps at once after the run (:meth:`Steps.dense`), with the field on
  arrays, instead of inside every step.

The coefficients are scipy's own table (``scipy.integrate._ivp.dop853_coefficients``, a private
module of the locked scipy); tests/analyses/test_simulation_fast.py checks that this driver
takes scipy's steps and gives scipy's dense output.  Evaluations are counted as scipy counts
them (12 per attempted step, 3 per accepted step for the dense output, 1 at each start and 1
for the initial step); the caller's work budget is checked after every attempt.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.integrate._ivp import dop853_coefficients as _coefficients

from omnicert.analyses.simulation.field import Field
from omnicert.core.trajectory import Reference

__all__ = ["Dense", "StageError", "Stepper", "Steps", "TooSmallStepError"]

FloatArray = npt.NDArray[np.float64]

_N_STAGES = _coefficients.N_STAGES  # 12
_A = np.asarray(_coefficients.A, dtype=float)
_B = np.asarray(_coefficients.B, dtype=float)
_C = np.asarray(_coefficients.C, dtype=float)
_E3 = np.asarray(_coefficients.E3, dtype=float)
_E5 = np.asarray(_coefficients.E5, dtype=float)
_D = np.asarray(_coefficients.D, dtype=float)
#: Rows of A for stages 1..11, each with a leading 1 for the state (see :meth:`Stepper._attempt`).
_A_AUG = [np.concatenate([[1.0], _A[s, :s]]) for s in range(_N_STAGES)]
_B_AUG = np.concatenate([[1.0], _B])
#: Stage times within a step: c_s for stages 1..11 (c_11 = 1, the step's end).
_C_STAGES = _C[1:_N_STAGES]
#: scipy's step-size control (scipy/integrate/_ivp/rk.py).
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EXPONENT = -1.0 / 8.0  # −1/(error estimator order + 1)
#: Evaluations per attempted step (stages 1..11 and the end, FSAL) and per dense output.
STEP_EVALUATIONS = _N_STAGES
DENSE_EVALUATIONS = 3


class TooSmallStepError(Exception):
    """The step size fell below ten units in the last place of t (scipy's TOO_SMALL_STEP)."""


class StageError(ArithmeticError):
    """A stage of a step is not finite: a NaN derivative would shrink the step for ever."""


@dataclass(slots=True)
class Steps:
    """The accepted steps of one run (any number of pieces): what the dense output needs.

    Attributes
    ----------
    t_old, h
        Start [s] and length [s] of each step.
    y_old, y_new
        State at its start and end, each shape (8,).
    stages
        Its 13 stages (12 and the end's derivative), shape (13, 8).
    """

    t_old: list[float] = field(default_factory=list)
    h: list[float] = field(default_factory=list)
    y_old: list[FloatArray] = field(default_factory=list)
    y_new: list[FloatArray] = field(default_factory=list)
    stages: list[FloatArray] = field(default_factory=list)

    def append(self, t: float, h: float, y: FloatArray, y_new: FloatArray, k: FloatArray) -> None:
        """Record one accepted step."""
        self.t_old.append(t)
        self.h.append(h)
        self.y_old.append(y)
        self.y_new.append(y_new)
        self.stages.append(k)

    def dense(self, field: Field, reference: Reference, first: int = 0) -> Dense:
        """The dense output of steps ``first`` onwards (scipy's Dop853DenseOutput, batched)."""
        t_old = np.asarray(self.t_old[first:], dtype=float)
        h = np.asarray(self.h[first:], dtype=float)
        y_old = np.asarray(self.y_old[first:], dtype=float)
        y_new = np.asarray(self.y_new[first:], dtype=float)
        n = t_old.size
        k = np.empty((n, _A.shape[0], y_old.shape[1]))
        k[:, : _N_STAGES + 1] = np.asarray(self.stages[first:], dtype=float)
        for s in range(_N_STAGES + 1, _A.shape[0]):
            ys = y_old + h[:, None] * np.einsum("j,njk->nk", _A[s, :s], k[:, :s])
            ref = reference.sample(t_old + _C[s] * h)
            k[:, s] = np.stack(
                np.broadcast_arrays(*field(ys.T, ref.pose.T, ref.velocity.T, ref.acceleration.T)),
                axis=1,
            )
        delta = y_new - y_old
        f_old, f_new = k[:, 0], k[:, _N_STAGES]
        coef = np.empty((n, 3 + _D.shape[0], y_old.shape[1]))
        coef[:, 0] = delta
        coef[:, 1] = h[:, None] * f_old - delta
        coef[:, 2] = 2.0 * delta - h[:, None] * (f_new + f_old)
        coef[:, 3:] = h[:, None, None] * np.einsum("ij,njk->nik", _D, k)
        return Dense(t_old, h, y_old, coef)


class Dense:
    """Dense output of consecutive DOP853 steps, vectorised over the times asked for.

    Step i is valid on [t_old[i], t_old[i] + h[i]]; a time between two steps uses the earlier
    one (as scipy's ``OdeSolution``), times outside use the first or last.  Returns shape
    (8, n) for times of shape (n,), (8,) for a scalar.
    """

    __slots__ = ("coef", "h", "t_old", "y_old")

    def __init__(self, t_old: FloatArray, h: FloatArray, y_old: FloatArray, coef: FloatArray):
        self.t_old = t_old
        self.h = h
        self.y_old = y_old
        self.coef = coef

    def __call__(self, t: npt.ArrayLike) -> FloatArray:
        """The state at ``t`` [s]: shape (8, n) for n times, (8,) for one."""
        tv = np.asarray(t, dtype=float)
        scalar = tv.ndim == 0
        tv = tv.reshape(-1)
        i = np.searchsorted(self.t_old, tv, side="left") - 1
        i = np.minimum(np.maximum(i, 0), self.t_old.size - 1)
        x = ((tv - self.t_old[i]) / self.h[i])[:, None]
        top = self.coef.shape[1] - 1
        # Scipy's Dop853DenseOutput: y = y_old + x(F0 + (1 − x)(F1 + x(F2 + (1 − x)(...)))).
        y = self.coef[i, top] * x
        for j in range(top - 1, -1, -1):
            y += self.coef[i, j]
            y *= x if (top - j) % 2 == 0 else 1.0 - x
        y += self.y_old[i]
        out: FloatArray = y[0] if scalar else y.T
        return out


class Stepper:
    """DOP853 steps of ẏ = field(y, reference(t)) (module docstring), on one piece at a time.

    Parameters
    ----------
    field
        The right-hand side (:data:`~omnicert.analyses.simulation.field.Field`).
    reference
        The reference the field is evaluated with.
    rtol, atol
        Tolerances: each step's error estimate ≤ atol + rtol·max(|y|, |y_new|).
    over_budget
        Called with the evaluations spent after every attempt; raises to stop the run.
    """

    def __init__(
        self,
        field: Field,
        reference: Reference,
        rtol: float,
        atol: float,
        over_budget: Callable[[int], None],
    ):
        self.field = field
        self.reference = reference
        self.rtol = rtol
        self.atol = atol
        self.over_budget = over_budget
        self.evaluations = 0
        self.t = 0.0
        self.t_bound = 0.0
        self.y = np.zeros(8)
        self.f = np.zeros(8)
        self.h_abs = 0.0
        self.step_size: float | None = None
        self._k = np.empty((_N_STAGES + 1, 8))
        self._m = np.empty((_N_STAGES + 1, 8))

    def _f(self, t: float, y: FloatArray) -> FloatArray:
        ref = self.reference.sample(np.array([t]))
        self.evaluations += 1
        out = self.field(
            y.tolist(), ref.pose[0].tolist(), ref.velocity[0].tolist(), ref.acceleration[0].tolist()
        )
        return np.array(out, dtype=float)

    def start(self, t: float, y: FloatArray, t_bound: float, first_step: float | None) -> None:
        """Start a piece at (t, y) towards t_bound, with a first step (None: choose one)."""
        self.t, self.t_bound = float(t), float(t_bound)
        self.y = np.array(y, dtype=float)
        self.f = self._f(self.t, self.y)
        self.step_size = None
        if first_step is None:
            self.h_abs = self._initial_step()
        else:
            self.h_abs = float(first_step)
        self.over_budget(self.evaluations)

    def _initial_step(self) -> float:
        """Scipy's select_initial_step (Hairer, Nørsett & Wanner, Sec. II.4), order 7."""
        length = abs(self.t_bound - self.t)
        if length == 0.0:
            return 0.0
        y0, f0 = self.y, self.f
        scale = self.atol + np.abs(y0) * self.rtol
        d0 = float(np.linalg.norm(y0 / scale)) / math.sqrt(y0.size)
        d1 = float(np.linalg.norm(f0 / scale)) / math.sqrt(y0.size)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, length)
        f1 = self._f(self.t + h0, y0 + h0 * f0)
        d2 = float(np.linalg.norm((f1 - f0) / scale)) / math.sqrt(y0.size) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        return min(100.0 * h0, h1, length)

    def _attempt(self, h: float) -> tuple[FloatArray, FloatArray, float]:
        """One DOP853 step of length h from (t, y): (y_new, stages, error norm)."""
        t, y, k = self.t, self.y, self._k
        ref = self.reference.sample(t + _C_STAGES * h)
        poses = ref.pose.tolist()
        vels = ref.velocity.tolist()
        accs = ref.acceleration.tolist()
        field = self.field
        # Rows of m: y, then h·k_s; stage s is y + Σ a_sj h k_j = [1, a_s] · m[: s + 1].
        m = self._m
        m[0] = y
        m[1] = h * self.f
        for s in range(1, _N_STAGES):
            ys = _A_AUG[s] @ m[: s + 1]
            m[s + 1] = field(ys.tolist(), poses[s - 1], vels[s - 1], accs[s - 1])
            m[s + 1] *= h
        y_new = _B_AUG @ m[: _N_STAGES + 1]
        k[:_N_STAGES] = m[1 : _N_STAGES + 1]
        k[:_N_STAGES] /= h
        k[_N_STAGES] = field(y_new.tolist(), poses[-1], vels[-1], accs[-1])
        self.evaluations += STEP_EVALUATIONS
        kk = k[: _N_STAGES + 1]
        scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
        err5 = (_E5 @ kk) / scale
        err3 = (_E3 @ kk) / scale
        e5 = float(err5 @ err5)
        e3 = float(err3 @ err3)
        if e5 == 0.0 and e3 == 0.0:
            norm = 0.0
        else:
            norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * y.size)
        return y_new, kk.copy(), norm

    def step(self, steps: Steps) -> None:
        """One accepted step (scipy's ``RungeKutta._step_impl``), recorded in ``steps``.

        Raises
        ------
        TooSmallStepError
            When the step size falls below ten units in the last place of t.
        StageError
            When a stage is not finite.
        """
        t = self.t
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        h_abs = max(self.h_abs, min_step)
        rejected = False
        while True:
            if h_abs < min_step:
                raise TooSmallStepError("Required step size is less than spacing between numbers.")
            t_new = t + h_abs
            if t_new > self.t_bound:
                t_new = self.t_bound
            h = t_new - t
            h_abs = abs(h)
            y_new, k, norm = self._attempt(h)
            self.over_budget(self.evaluations + DENSE_EVALUATIONS)
            if not math.isfinite(norm) or not np.isfinite(y_new).all():
                raise StageError(f"non-finite state derivative at t = {t:.6g} s")
            if norm < 1.0:
                factor = _MAX_FACTOR if norm == 0.0 else min(_MAX_FACTOR, _SAFETY * norm**_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * norm**_EXPONENT)
            rejected = True
        self.evaluations += DENSE_EVALUATIONS
        steps.append(t, h, self.y, y_new, k)
        self.step_size = h
        self.t = t_new
        self.y = y_new
        self.f = k[_N_STAGES].copy()
        self.h_abs = h_abs

    @property
    def finished(self) -> bool:
        """Whether the piece has reached its end."""
        return self.t >= self.t_bound
