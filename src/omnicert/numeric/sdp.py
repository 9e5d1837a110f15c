"""The Lyapunov LMIs, written in cvxpy and solved with Clarabel (docs/methods/common-lmi.md#scale).

Each family of problems is one function that states its matrix inequalities as the docs write
them, with the data as ``cp.Parameter``s so that the problem is DPP: it is compiled once per
structure (the number of pieces, discs and initial errors, torque or not; for the periodic
problems the grid's number of intervals), and every solve sets the parameters and calls
``problem.solve(solver=cp.CLARABEL)``, which reuses cvxpy's cached canonicalisation (only the
parameters are mapped to the solver's data again).  Every structure is compiled by
``get_problem_data`` before its first solve, so that every solve, the first included, takes the
same cached path: the floats a solve returns depend on its data alone, never on what the
process solved before.  Sets of matrices (the pieces' A, a periodic grid's intervals) are one
stacked parameter and one batched PSD constraint: cvxpy then canonicalises a few expressions,
not one per block, which is what keeps a grid's compile below a second up to 128 intervals
(docs/methods/periodic.md#search-economy).

The decrease condition must hold for V(e) = eᵀPe and every matrix A(s) of a set of *pieces*:

- a **point** s: one LMI  A(s)ᵀP + PA(s) + 2αP + mI ⪯ 0;
- a **disc** of planar velocities ‖(s1, s2) − (c1, c2)‖ ≤ r at a fixed yaw rate s3.  In the error
  dynamics s1 and s2 enter only through one column, A(s) = A(c) + BΔC with Δ = (s1 − c1, s2 − c2)ᵀ,
  B = (a/d1)[ê5, −ê4] and C = ê6ᵀ (1-based indices; :mod:`omnicert.core.error_dynamics`).  By
  Young's inequality PBΔC + CᵀΔᵀBᵀP ⪯ λ⁻¹PBBᵀP + λr²CᵀC for any λ > 0 and ‖Δ‖ ≤ r, so

      [[A(c)ᵀP + PA(c) + 2αP + mI + λr²CᵀC, PB], [BᵀP, −λI]] ⪯ 0

  (a Schur complement) implies the condition on the whole disc; for a single unstructured
  block Δ this is also necessary (Petersen's lemma), so a disc costs one 8×8 LMI instead of
  the many vertices of a polygon around it, and nothing is lost to a polygon's corners.

Three common-P problem kinds:

``rate`` (normalised; a rate α)
    minimise tr P  s.t.  I ⪯ P ⪯ κI  and every piece's condition.  The normalisation fixes the
    scale so that the explicit margin m means something; minimising the trace keeps P well
    conditioned (a pure feasibility objective drives P to κ).

``region`` (homogeneous; a rate α on a region that holds initial errors e0)
    minimise max_i e0_iᵀPe0_i  s.t.  [[P, ê6], [ê6ᵀ, b²]] ⪰ 0  and every piece's condition.
    The first constraint is (P⁻¹)₆₆ ≤ b², i.e. Ω = {eᵀPe ≤ 1} lies inside |e23| ≤ b; e0 ∈ Ω iff
    the optimum is ≤ 1.  The margin forces P ≻ 0 (a singular direction x would give
    xᵀ(AᵀP + PA)x = 0 < m|x|²).

``torque`` (homogeneous; the region of least wheel torque at a rate α)
    the ``region`` constraints with e0ᵀPe0 ≤ 1 − 10⁻⁵ imposed, minimising γ with
    S M P⁻¹ Mᵀ S ⪯ diag(μ, μ, γ − μ): the S-procedure bound of every wheel's feedback torque
    over Ω = {eᵀPe ≤ 1}, √γ (:func:`omnicert.proofs.torque_bound.circle_sup_upper`).

The periodic method's interval LMIs are :func:`reduced_periodic` and :func:`full_periodic`
(docs/methods/periodic.md), and :class:`LmiProblem` states the small one-off problems (the
robust analysis', the heading channel's) in the same terms.

Strict inequalities do not exist numerically: every one carries the explicit margin m, and no
solver status other than "optimal" is accepted by the common-P problems ("optimal_inaccurate"
is a failure).  A solver warning, exception or non-optimal status is a :class:`SolveOutcome`
with ``ok=False`` and the solver's words; nothing raises to the caller.  A solution with a NaN
or inf entry is a failure too, whatever the status.  Every solve runs inside
``warnings.catch_warnings``, so the outcome never depends on the warning filters in force.  The
fault-injection hook of :mod:`omnicert.numeric.faults` sits here, at the one solver call
(:func:`_clarabel_solve`).  Statuses are cvxpy's words (``optimal``, ``infeasible``,
``user_limit``, ...), the vocabulary of the messages.
"""

from __future__ import annotations

import re
import threading
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from omnicert.numeric import faults as testing

__all__ = [
    "KAPPA",
    "MARGIN",
    "TORQUE_INSIDE",
    "LmiProblem",
    "LmiSolution",
    "PeriodicLmi",
    "PeriodicOutcome",
    "Pieces",
    "SolveOutcome",
    "full_periodic",
    "reduced_periodic",
    "solve_rate",
    "solve_region",
    "solve_torque",
    "solver_versions",
    "solver_words",
]

#: Upper end of the normalisation I ⪯ P ⪯ κI (docs/methods/common-lmi.md#scale).
KAPPA = 1e6
#: Margin m of the decrease conditions, in the units of P (I ⪯ P for ``rate``; Ω = {eᵀPe ≤ 1}
#: for ``region``).  About 100× the solver's feasibility tolerance on these problems, so that
#: the float solution is still strictly feasible once rounded to rationals, and small enough to
#: cost less than 1e-6 1/s of rate.
MARGIN = 1e-6
#: The torque problem's bound on e0ᵀPe0 (Ω = {eᵀPe ≤ 1} holds e0 with this relative room, so
#: that the exact test of "inside" has room for the rounding of P).
TORQUE_INSIDE = 1.0 - 1e-5
#: cvxpy's backend for the stacked (3-D) expressions: its COO tensors keep the compile of a
#: problem with thousands of parameter entries linear in their number (bench/bench_sdp.py).
_BACKEND = "COO"
#: Clarabel's iteration cap of the periodic and one-off problems (its default, stated).
MAX_ITER = 200


@dataclass(frozen=True, slots=True)
class Pieces:
    """Matrices of one LMI instance: point matrices, disc centre matrices and disc radii².

    Attributes
    ----------
    points
        A(s) for each point piece, shape (n_p, 6, 6).
    discs
        A(c) for each disc's centre, shape (n_d, 6, 6).
    radii2
        r² of each disc [(m/s)²], shape (n_d,).
    coupling
        B = (a/d1)[ê5, −ê4] of the module docstring, shape (6, 2).
    """

    points: np.ndarray
    discs: np.ndarray
    radii2: np.ndarray
    coupling: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """(number of points, number of discs): the compiled problem's structure."""
        return int(self.points.shape[0]), int(self.discs.shape[0])


@dataclass(frozen=True, slots=True)
class SolveOutcome:
    """Result of one solve.

    Attributes
    ----------
    ok
        True only for solver status "optimal" with no warning.
    status
        The solver's status, or the exception's name.
    message
        When not ok, one short sentence for a reason: ``solver status: <status>``,
        ``solver failed: <first line of the error>`` or ``solver warning: <first line>``, the
        solver's advice to its user cut off (:func:`solver_words`).
    P
        The Lyapunov matrix (float, symmetric) when ok.
    multipliers
        The discs' λ when ok, shape (n_d,).
    value
        The optimal objective (tr P for ``rate``, max e0ᵀPe0 for ``region``, γ for ``torque``).
    solve_seconds
        Clarabel's own solve time [s].
    wall_seconds
        Wall time of the call, cvxpy included [s].
    """

    ok: bool
    status: str
    message: str
    P: np.ndarray | None
    multipliers: np.ndarray | None
    value: float | None
    solve_seconds: float
    wall_seconds: float


def solver_versions() -> dict[str, str]:
    """Version of Clarabel (read from the installed metadata; imports nothing)."""
    import importlib.metadata

    return {"clarabel": importlib.metadata.version("clarabel")}


#: Sentences of a solver's text that advise a user at a terminal ("Try another solver, or solve
#: with verbose=True for more information."): they say nothing about the point and are cut from
#: every message that reaches a reason.
_ADVICE = re.compile(
    r"try another solver|verbose\s*=\s*true|for more information|adjusting the solver"
    r"|re-?solve|disable any solver|reoptimize",
    re.IGNORECASE,
)


def solver_words(text: str) -> str:
    """The informative part of a solver's text: its first line, without cvxpy's advice.

    ``"Solver 'CLARABEL' failed. Try another solver, or solve with verbose=True for more
    information."`` becomes ``"Solver 'CLARABEL' failed"``; the result is one short sentence
    without a final full stop (empty when nothing informative is left).
    """
    lines = [ln.strip() for ln in str(text).splitlines() if ln.strip()]
    if not lines:
        return ""
    kept = []
    for sentence in re.split(r"(?<=[.!?])\s+", " ".join(lines[0].split())):
        if _ADVICE.search(sentence):
            break
        kept.append(sentence)
    return " ".join(kept).rstrip(" .")[:200]


# -------------------------------------------------------------------------------------------
# The one solver call, and a compiled structure
# -------------------------------------------------------------------------------------------


def _clarabel_solve(
    problem: Any, max_iter: int | None, backend: str = _BACKEND
) -> tuple[str, float]:
    """Solve a cvxpy problem with Clarabel: (cvxpy's status, Clarabel's own solve time [s]).

    Clarabel's default settings (``max_iter`` given or its default, 200), a new solver object
    every time (no warm start).  cvxpy raises ``SolverError`` on a status that is no answer
    (numerical error, insufficient progress) and warns on an inaccurate one.
    """
    import cvxpy as cp

    options: dict[str, Any] = {} if max_iter is None else {"max_iter": max_iter}
    problem.solve(solver=cp.CLARABEL, warm_start=False, canon_backend=backend, **options)
    stats = problem.solver_stats
    seconds = stats.solve_time if stats is not None and stats.solve_time is not None else 0.0
    return str(problem.status), float(seconds)


@dataclass(frozen=True, slots=True)
class _Run:
    """What one solve said: status, failure sentence (or ""), Clarabel's time, the fault."""

    status: str
    failure: str
    solve_seconds: float
    fault: testing.SolverFault | None


def _run(problem: Any, max_iter: int | None, backend: str = _BACKEND) -> _Run:
    """One solve behind the fault hook; a warning or exception becomes the failure sentence."""
    fault = testing.active_fault()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            status, seconds = _clarabel_solve(problem, max_iter, backend)
            if fault is testing.SolverFault.EXCEPTION:
                raise testing.InjectedSolverError("injected solver exception")
    except Exception as exc:
        # Any exception of the solver (an error of the native library, a status that is no
        # answer) is this solve's failure, never the analysis's crash.
        words = solver_words(str(exc)) or type(exc).__name__
        name = type(exc).__name__
        if type(exc) is RuntimeError:
            name = "SolverError"
        return _Run(name, f"solver failed: {words}", 0.0, fault)
    if fault is testing.SolverFault.TIMEOUT:
        status = "user_limit"  # Clarabel's MaxIterations / MaxTime
    if status != "optimal":
        return _Run(status, f"solver status: {status}", seconds, fault)
    if caught:
        words = solver_words(str(caught[0].message)) or type(caught[0].message).__name__
        return _Run(status, f"solver warning: {words}", seconds, fault)
    return _Run(status, "", seconds, fault)


@dataclass(eq=False)
class _Compiled:
    """A cvxpy problem of one structure, compiled, with its parameters and variables by name.

    ``lock`` serialises set-the-parameters-then-solve: one structure is shared by every caller.
    """

    problem: Any
    params: dict[str, Any]
    variables: dict[str, Any]
    lock: threading.Lock = field(default_factory=threading.Lock)

    def solve(self, values: dict[str, Any], max_iter: int | None) -> tuple[_Run, dict[str, Any]]:
        """Set every parameter, solve, and read every variable (None where it has no value)."""
        with self.lock:
            for name, param in self.params.items():
                param.value = values[name]
            run = _run(self.problem, max_iter)
            out = {name: v.value for name, v in self.variables.items()}
        return run, out


def _compiled(problem: Any, params: dict[str, Any], variables: dict[str, Any]) -> _Compiled:
    """Compile ``problem`` for Clarabel now (placeholder parameter values), once.

    Compiling here, not in the first solve, gives every solve the same cached path.  cvxpy's
    modelling notices at this point (none is expected) say nothing about a solution; they are
    recorded and dropped.
    """
    import cvxpy as cp

    for param in params.values():
        param.value = np.ones(param.shape)
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        problem.get_problem_data(cp.CLARABEL, canon_backend=_BACKEND)
    return _Compiled(problem, params, variables)


@lru_cache(maxsize=8)
def _smat(n: int) -> np.ndarray:
    """S (n² × n(n+1)/2) with vec(X) = S·svec(X), vec row by row.

    svec in Clarabel's order: upper triangle by columns, off-diagonal entries ×√2 (an isometry).
    """
    idx = [(i, j) for j in range(n) for i in range(j + 1)]
    S = np.zeros((n * n, len(idx)))
    for k, (i, j) in enumerate(idx):
        c = 1.0 if i == j else 1.0 / np.sqrt(2.0)
        S[i * n + j, k] = S[j * n + i, k] = c
    return S


def _symmetric(n: int, count: int | None = None, name: str | None = None) -> Any:
    """A symmetric n×n matrix unknown (or a stack of ``count``) with its svec as the variable.

    Clarabel's iterates depend on the scaling of the unknowns (not on the problem alone): in
    svec coordinates they are scaled as its PSD cones are, the isometric scaling, whose
    solutions the committed robust results were computed from.
    """
    import cvxpy as cp

    S = _smat(n)
    d = S.shape[1]
    if count is None:
        return cp.reshape(S @ cp.Variable(d, name=name), (n, n), order="C")
    v = cp.Variable((d, count), name=name)  # column k = svec of matrix k, stored contiguously
    return cp.reshape((S @ v).T, (count, n, n), order="C")


def _t(X: Any) -> Any:
    """The transpose of every matrix of a stack (shape (k, n, m) → (k, m, n))."""
    import cvxpy as cp

    return cp.transpose(X, axes=(0, 2, 1))


def _column(v: Any, k: int) -> Any:
    """A vector of k scalars as a stack of k 1×1 matrices (for products with a stack)."""
    import cvxpy as cp

    return cp.reshape(v, (k, 1, 1), order="C")


def _times(v: Any, k: int, M: np.ndarray) -> Any:
    """The stack v_i·M (i < k) of a vector of k scalars times one constant matrix.

    The constant is given as the whole stack: cvxpy treats a stack of one 1×1 matrix as a
    scalar, and its product with a plain matrix would lose the stack's axis.
    """
    import cvxpy as cp

    return cp.multiply(_column(v, k), np.broadcast_to(M, (k, *M.shape)))


# -------------------------------------------------------------------------------------------
# The common-P problems
# -------------------------------------------------------------------------------------------

_N = 6
_E6 = np.zeros((_N, 1))
_E6[5, 0] = 1.0
_CC = _E6 @ _E6.T  # CᵀC of the disc S-procedure


def _blocks(top: Any, side: Any, corner: Any) -> Any:
    """[[top, side], [sideᵀ, corner]] for every matrix of the stacks (batched ``cp.bmat``).

    Concatenation, not embedding products (EᵀXE): cvxpy compiles it about ten times faster.
    """
    import cvxpy as cp

    return cp.concatenate(
        [cp.concatenate([top, side], axis=2), cp.concatenate([_t(side), corner], axis=2)], axis=1
    )


def _decrease(A: Any, P: Any, alpha: Any) -> Any:
    """AᵀP + PA + 2αP for every matrix A of a stack (shape (k, 6, 6))."""
    return _t(A) @ P + P @ A + 2 * alpha * P


@lru_cache(maxsize=64)
def _common(kind: str, n_points: int, n_discs: int, n_errors: int, torque: bool) -> _Compiled:
    """The ``rate``, ``region`` or ``torque`` problem of one structure (module docstring).

    ``torque`` (with ``kind == "region"``) adds the torque budget S M P⁻¹ Mᵀ S ⪯ τ²I.
    """
    import cvxpy as cp

    P = cp.Variable((_N, _N), symmetric=True, name="P")
    lam = cp.Variable(n_discs, name="lambda")
    alpha = cp.Parameter(nonneg=True, name="alpha")
    params: dict[str, Any] = {"alpha": alpha}
    variables: dict[str, Any] = {"P": P, "lambda": lam}
    eye = np.eye(_N)
    cons = [lam >= 0] if n_discs else []
    if n_points:
        # A(s)ᵀP + PA(s) + 2αP + mI ⪯ 0 at every point.
        A = params["points"] = cp.Parameter((n_points, _N, _N), name="points")
        cons.append(cp.PSD(-_decrease(A, P, alpha) - MARGIN * eye))
    if n_discs:
        # [[A(c)ᵀP + PA(c) + 2αP + mI + λr²CᵀC, PB], [BᵀP, −λI]] ⪯ 0 on every disc.
        Ac = params["discs"] = cp.Parameter((n_discs, _N, _N), name="discs")
        r2 = params["radii2"] = cp.Parameter(n_discs, nonneg=True, name="radii2")
        B = params["coupling"] = cp.Parameter((_N, 2), name="coupling")
        top = _decrease(Ac, P, alpha) + MARGIN * eye + _times(cp.multiply(r2, lam), n_discs, _CC)
        PB = cp.broadcast_to(P @ B, (n_discs, _N, 2))
        cons.append(cp.PSD(-_blocks(top, PB, -_times(lam, n_discs, np.eye(2)))))
    if kind == "rate":
        cons += [P - eye >> 0, KAPPA * eye - P >> 0]
        objective = cp.trace(P)
    else:
        # e0ᵀPe0 = ⟨e0e0ᵀ, P⟩ for every initial error: ≤ t (region), ≤ 1 − 10⁻⁵ (torque).
        inside: list[Any] = []
        if n_errors:
            E = params["errors"] = cp.Parameter((n_errors, _N, _N), name="errors")
            inside = [cp.sum(cp.multiply(E, P), axis=(1, 2))]
        # (P⁻¹)₆₆ ≤ b² by the Schur complement [[P, ê6], [ê6ᵀ, b²]] ⪰ 0: Ω ⊂ {|e23| ≤ b}.
        b2 = params["b2"] = cp.Parameter(nonneg=True, name="b2")
        cons.append(cp.bmat([[P, _E6], [_E6.T, cp.reshape(b2, (1, 1), order="C")]]) >> 0)
        if kind == "region":
            t = variables["value"] = cp.Variable(name="t")
            cons += [v <= t for v in inside]
            objective = t
        else:
            cons += [v <= TORQUE_INSIDE for v in inside]
        if torque or kind == "torque":
            # Wheel torques over Ω: [[P, (SM)ᵀ], [SM, diag(μ, μ, γ − μ)]] ⪰ 0, the S-procedure
            # of omnicert.proofs.torque_bound.circle_sup_upper; γ = τ² (region) or minimised.
            SM = params["scaling"] = cp.Parameter((3, _N), name="scaling")
            mu = cp.Variable(name="mu")
            gamma: Any
            if kind == "torque":
                gamma = variables["value"] = cp.Variable(name="gamma")
                objective = gamma
            else:
                gamma = params["tau2"] = cp.Parameter(nonneg=True, name="tau2")
            D = cp.diag(cp.hstack([mu, mu, gamma - mu]))
            cons.append(cp.bmat([[P, SM.T], [SM, D]]) >> 0)
    return _compiled(cp.Problem(cp.Minimize(objective), cons), params, variables)


def _common_values(
    pieces: Pieces, alpha: float, region: tuple[float, Sequence[np.ndarray]] | None
) -> dict[str, Any]:
    n_p, n_d = pieces.shape
    values: dict[str, Any] = {"alpha": float(alpha)}
    if n_p:
        values["points"] = pieces.points
    if n_d:
        values["discs"] = pieces.discs
        values["radii2"] = pieces.radii2
        values["coupling"] = pieces.coupling
    if region is not None:
        b, errors = region
        values["b2"] = float(b) ** 2
        vs = [np.asarray(e, dtype=float) for e in errors]
        if vs:
            values["errors"] = np.array([np.outer(v, v) for v in vs])
    return values


def _outcome(compiled: _Compiled, values: dict[str, Any], n_d: int, t0: float) -> SolveOutcome:
    """Solve a common-P problem; every failure is a :class:`SolveOutcome` with ok=False.

    The value is the objective evaluated at the solution: tr P (``rate``), t or γ.  ``t0``
    is the call's start (:func:`time.perf_counter`), before any compile it needed.
    """
    run, out = compiled.solve(values, None)
    wall = time.perf_counter() - t0
    if run.failure:
        return SolveOutcome(
            False, run.status, run.failure, None, None, None, run.solve_seconds, wall
        )
    Pv = out["P"]
    mult = out["lambda"] if n_d else np.zeros(0)
    if Pv is None or mult is None:
        words = "solver status optimal but no solution"
        return SolveOutcome(False, run.status, words, None, None, None, run.solve_seconds, wall)
    Pv, mult = np.array(Pv, dtype=float), np.array(mult, dtype=float).reshape(n_d)
    fault = run.fault
    if fault is not None:
        Pv = testing.lie_matrix(Pv, fault)
        if fault is not testing.SolverFault.PERTURBED:
            mult = testing.lie_vector(mult, fault)
    value = float(np.trace(Pv)) if "value" not in out else float(out["value"])
    if not (np.all(np.isfinite(Pv)) and np.all(np.isfinite(mult)) and np.isfinite(value)):
        # "optimal" with NaN or inf entries is no solution: nothing non-finite reaches the
        # rounding to rationals (exact.round_symmetric).
        words = f"solver status {run.status} but non-finite values in the solution"
        return SolveOutcome(False, run.status, words, None, None, None, run.solve_seconds, wall)
    P = 0.5 * (Pv + Pv.T)
    return SolveOutcome(True, run.status, "", P, mult, value, run.solve_seconds, wall)


def solve_rate(pieces: Pieces, alpha: float) -> SolveOutcome:
    """Solve the ``rate`` problem (module docstring) for the pieces and α [1/s]."""
    t0 = time.perf_counter()
    compiled = _common("rate", *pieces.shape, 0, False)
    return _outcome(compiled, _common_values(pieces, alpha, None), pieces.shape[1], t0)


def solve_region(
    pieces: Pieces,
    alpha: float,
    e23_bound: float,
    errors: Sequence[np.ndarray],
    torque: tuple[np.ndarray, float] | None = None,
) -> SolveOutcome:
    """Solve the ``region`` problem (module docstring).

    The pieces are built with the e23 interval ±b [rad/s]; Ω must hold every initial error
    given.  With ``torque = (S M, τ²)`` Ω must also keep S M P⁻¹ Mᵀ S ⪯ τ²I (a torque budget).
    """
    t0 = time.perf_counter()
    compiled = _common("region", *pieces.shape, len(errors), torque is not None)
    values = _common_values(pieces, alpha, (e23_bound, errors))
    if torque is not None:
        values["scaling"] = np.asarray(torque[0], dtype=float)
        values["tau2"] = float(torque[1])
    return _outcome(compiled, values, pieces.shape[1], t0)


def solve_torque(
    pieces: Pieces,
    alpha: float,
    e23_bound: float,
    errors: Sequence[np.ndarray],
    scaling: np.ndarray,
) -> SolveOutcome:
    """The ``torque`` problem: the region of least torque at a rate α (docs/methods/common-lmi.md).

    minimise γ  s.t.  every piece's condition at α, (P⁻¹)₆₆ ≤ b², e0ᵀPe0 ≤ 1 − 10⁻⁵ for every
    initial error and S M P⁻¹ Mᵀ S ⪯ diag(μ, μ, γ − μ) (``scaling`` = S M, 3×6): over
    Ω = {eᵀPe ≤ 1} every wheel's feedback torque is then at most √γ.  ``value`` is γ.
    """
    t0 = time.perf_counter()
    compiled = _common("torque", *pieces.shape, len(errors), True)
    values = _common_values(pieces, alpha, (e23_bound, errors))
    values["scaling"] = np.asarray(scaling, dtype=float)
    return _outcome(compiled, values, pieces.shape[1], t0)


# -------------------------------------------------------------------------------------------
# The periodic problems (docs/methods/periodic.md)
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class PeriodicOutcome:
    """Result of one periodic solve: the grid's P_k and Y_k when the solver gave a solution.

    Attributes
    ----------
    status
        cvxpy's status (``optimal``, ``optimal_inaccurate``, ``infeasible``, ...), or
        ``error: <words>`` when the solver failed, or ``<status> but non-finite values in the
        solution``.
    P, Y
        Shape (N, n, n), for status ``optimal`` and ``optimal_inaccurate`` (the exact proof
        decides whether they certify anything); else None.
    solve_seconds
        Clarabel's own solve time [s].
    """

    status: str
    P: np.ndarray | None
    Y: np.ndarray | None
    solve_seconds: float


#: Statuses whose solution is handed on: the exact proof, not the status, decides.
_HAS_SOLUTION = ("optimal", "optimal_inaccurate")


def _lied(run: _Run, values: Sequence[Any]) -> tuple[str, list[np.ndarray] | None]:
    """The status and the variables' values a caller sees (the fault hook's lies applied)."""
    if run.failure.startswith("solver failed: "):
        return "error: " + run.failure.removeprefix("solver failed: "), None
    if run.status not in _HAS_SOLUTION:
        return run.status, None
    if any(v is None for v in values):
        return f"{run.status} but no solution", None
    out = [np.array(v, dtype=float) for v in values]
    if run.fault is not None:
        out = [testing.lie_vector(v, run.fault) for v in out]
    if not all(np.all(np.isfinite(v)) for v in out):
        return f"{run.status} but non-finite values in the solution", None
    return run.status, out


def _periodic_rows(n: int, n_speeds: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per decrease condition, in the order (speed, interval k, end, sign): k, k + 1, P_end.

    Row r of a stacked parameter belongs to interval ``k[r]``; its P at the interval's end is
    ``P[e[r]]`` (k or k + 1 mod N).
    """
    k = np.tile(np.repeat(np.arange(n), 4), n_speeds)
    k1 = (k + 1) % n
    end = np.tile(np.array([0, 0, 1, 1]), n * n_speeds)
    return k, k1, np.where(end == 0, k, k1)


@lru_cache(maxsize=8)
def _reduced(n: int, n_speeds: int, margin: float) -> _Compiled:
    """The cascade path's periodic LMI of the (x, y) subsystem on N = ``n`` intervals.

    Unknowns P_k, Y_k (4×4, k = 0..N−1, P_N = P_0); m is ``margin``.  Per interval: P_k ⪰ I,
    Y_k ⪰ mI, Y_k + ΔAᵀΔP + ΔPΔA ⪰ mI (ΔP = P_{k+1} − P_k, ΔA from the chord points), and at
    each speed factor s, end and remainder vertex (one row of the stacked parameters)
    ΔP/h + A_rᵀP_e + P_eA_r + 2αP_e + ¼sY_k ⪯ −mI; minimise w·mean tr P_k.
    """
    import cvxpy as cp

    k, k1, e = _periodic_rows(n, n_speeds)
    rows = k.size
    P = _symmetric(4, n, "P")
    Y = _symmetric(4, n, "Y")
    alpha = cp.Parameter(nonneg=True, name="alpha")
    weight = cp.Parameter(nonneg=True, name="weight")
    dA = cp.Parameter((n, 4, 4), name="dA")
    Ar = cp.Parameter((rows, 4, 4), name="Ar")
    inv_h = cp.Parameter((rows, 1, 1), name="inv_h")
    y_weight = cp.Parameter((rows, 1, 1), nonneg=True, name="y_weight")
    eye = np.eye(4)
    dP = P[(np.arange(n) + 1) % n] - P
    Pe = P[e]
    G = cp.multiply(inv_h, P[k1] - P[k]) + _decrease(Ar, Pe, alpha) + cp.multiply(y_weight, Y[k])
    cons = [
        cp.PSD(P - eye),
        cp.PSD(Y - margin * eye),
        cp.PSD(Y + _t(dA) @ dP + dP @ dA - margin * eye),
        cp.PSD(-G - margin * eye),
    ]
    objective = weight * cp.sum(cp.trace(P)) / n
    params = {"alpha": alpha, "weight": weight, "dA": dA, "Ar": Ar, "inv_h": inv_h}
    params["y_weight"] = y_weight
    return _compiled(cp.Problem(cp.Minimize(objective), cons), params, {"P": P, "Y": Y})


@dataclass(frozen=True, slots=True)
class PeriodicLmi:
    """One periodic LMI's data on its compiled structure; solved at any rate α."""

    compiled: _Compiled
    values: dict[str, Any]

    def solve(self, alpha: float, max_iter: int = MAX_ITER) -> PeriodicOutcome:
        """Solve at the rate α [1/s]."""
        run, out = self.compiled.solve({**self.values, "alpha": float(alpha)}, max_iter)
        status, got = _lied(run, [out["P"], out["Y"]])
        if got is None:
            return PeriodicOutcome(status, None, None, run.solve_seconds)
        return PeriodicOutcome(status, got[0], got[1], run.solve_seconds)


def reduced_periodic(
    dA: np.ndarray,
    Ar: np.ndarray,
    inv_h: np.ndarray,
    y_weight: np.ndarray,
    trace_weight: float,
    margin: float,
) -> PeriodicLmi:
    """The cascade path's periodic LMI (:func:`_reduced`) with its data, to solve at any α.

    Parameters
    ----------
    dA
        A_{k+1} − A_k of the (x, y) block at the chord points, shape (N, 4, 4) [1/s].
    Ar
        The vertex matrices A_r, shape (4·N·S, 4, 4) [1/s], rows in the order (speed factor,
        interval, end, remainder sign).
    inv_h
        1/h of each row's interval, shape (4·N·S,) [1/s].
    y_weight
        The coefficient ¼·s of Y_k in each row's condition (s its speed factor), shape
        (4·N·S,) [1].
    trace_weight
        w of the objective w·mean tr P_k [1].
    margin
        m of every condition, in the units of P (P ⪰ I).
    """
    n = dA.shape[0]
    rows = Ar.shape[0]
    compiled = _reduced(n, rows // (4 * n), float(margin))
    values = {
        "weight": float(trace_weight),
        "dA": dA,
        "Ar": Ar,
        "inv_h": np.asarray(inv_h, dtype=float).reshape(rows, 1, 1),
        "y_weight": np.asarray(y_weight, dtype=float).reshape(rows, 1, 1),
    }
    return PeriodicLmi(compiled, values)


@lru_cache(maxsize=4)
def _full(n: int, margin: float) -> _Compiled:
    """The general path's periodic LMI of the whole 6-dimensional error system, N = ``n``.

    As :func:`_reduced` with 6×6 blocks, one speed, and the planar remainder as a disc of
    radius ρ through the S-procedure (a multiplier μ per row):
    [[ΔP/h + A_rᵀP_e + P_eA_r + 2αP_e + ¼Y_k + μê6ê6ᵀ + mI, ρP_eB], [ρBᵀP_e, −μI]] ⪯ 0.
    """
    import cvxpy as cp

    k, k1, e = _periodic_rows(n, 1)
    rows = k.size
    P = _symmetric(_N, n, "P")
    Y = _symmetric(_N, n, "Y")
    mu = cp.Variable(rows, name="mu")
    alpha = cp.Parameter(nonneg=True, name="alpha")
    dA = cp.Parameter((n, _N, _N), name="dA")
    Ar = cp.Parameter((rows, _N, _N), name="Ar")
    inv_h = cp.Parameter((rows, 1, 1), name="inv_h")
    rho_B = cp.Parameter((rows, _N, 2), name="rho_B")
    eye = np.eye(_N)
    dP = P[(np.arange(n) + 1) % n] - P
    Pe = P[e]
    G = cp.multiply(inv_h, P[k1] - P[k]) + _decrease(Ar, Pe, alpha) + 0.25 * Y[k]
    top = G + margin * eye + _times(mu, rows, _CC)
    block = _blocks(top, Pe @ rho_B, -_times(mu, rows, np.eye(2)))
    cons = [
        cp.PSD(P - eye),
        cp.PSD(Y - margin * eye),
        cp.PSD(Y + _t(dA) @ dP + dP @ dA - margin * eye),
        cp.PSD(-block),
    ]
    objective = cp.sum(cp.trace(P)) / n
    params = {"alpha": alpha, "dA": dA, "Ar": Ar, "inv_h": inv_h, "rho_B": rho_B}
    return _compiled(cp.Problem(cp.Minimize(objective), cons), params, {"P": P, "Y": Y})


def full_periodic(
    dA: np.ndarray, Ar: np.ndarray, inv_h: np.ndarray, rho_B: np.ndarray, margin: float
) -> PeriodicLmi:
    """The general path's periodic LMI (:func:`_full`) with its data, to solve at any α.

    Parameters
    ----------
    dA
        A_{k+1} − A_k at the chord points, shape (N, 6, 6) [1/s].
    Ar
        The vertex matrices A_r, shape (4·N, 6, 6) [1/s], rows in the order (interval, end,
        yaw-remainder sign).
    inv_h
        1/h of each row's interval, shape (4·N,) [1/s].
    rho_B
        ρ·B of each row (ρ its interval's planar remainder radius [m/s], B the coupling of the
        module docstring), shape (4·N, 6, 2).
    margin
        m of every condition, in the units of P (P ⪰ I).
    """
    n = dA.shape[0]
    rows = Ar.shape[0]
    values = {
        "dA": dA,
        "Ar": Ar,
        "inv_h": np.asarray(inv_h, dtype=float).reshape(rows, 1, 1),
        "rho_B": rho_B,
    }
    return PeriodicLmi(_full(n, float(margin)), values)


# -------------------------------------------------------------------------------------------
# One-off problems
# -------------------------------------------------------------------------------------------


#: The values of an :class:`LmiProblem`'s matrix unknowns, in the order they were added.
LmiSolution = list[np.ndarray]


@dataclass
class LmiProblem:
    """An SDP  minimise Σ ⟨C_v, X_v⟩  s.t.  M_c = C_c + Σ_t (U_tᵀ X_t W_t + W_tᵀ X_t U_t) ⪰ 0.

    Written term by term (:meth:`matrix`, :meth:`lmi`, :meth:`minimise_trace`) and compiled by
    cvxpy at its one solve: for the small problems built once each (the robust analysis', the
    heading channel's).  X_t are symmetric matrix variables; U_t, W_t (n×m) map an n×n variable
    into an m×m constraint, which covers c·X (U = W = (c/2)·I), AᵀX + XA (U = A, W = I) and
    embeddings into larger blocks.
    """

    sizes: list[int] = field(default_factory=list)
    blocks: list[tuple[np.ndarray, list[tuple[int, np.ndarray, np.ndarray]]]] = field(
        default_factory=list
    )
    costs: list[tuple[int, np.ndarray]] = field(default_factory=list)

    @classmethod
    def empty(cls) -> LmiProblem:
        """A problem with no variables."""
        return cls()

    def matrix(self, n: int) -> int:
        """Add an n×n symmetric matrix variable; returns its handle."""
        self.sizes.append(n)
        return len(self.sizes) - 1

    def minimise_trace(self, var: int, weight: float) -> None:
        """Add weight·tr(X_var) to the objective."""
        self.costs.append((var, weight * np.eye(self.sizes[var])))

    def minimise_inner(self, var: int, C: np.ndarray) -> None:
        """Add ⟨C, X_var⟩ = tr(C X_var) to the objective (C symmetric)."""
        self.costs.append((var, np.asarray(C, dtype=float)))

    def lmi(self, const: np.ndarray, terms: Sequence[tuple[int, np.ndarray, np.ndarray]]) -> None:
        """Add  const + Σ (UᵀXW + WᵀXU) ⪰ 0  (const symmetric m×m; U, W of shape n×m)."""
        self.blocks.append((np.asarray(const, dtype=float), list(terms)))

    def _problem(self) -> tuple[Any, list[Any]]:
        import cvxpy as cp

        X = [_symmetric(n) for n in self.sizes]
        cons = []
        for const, terms in self.blocks:
            M: Any = const
            for var, U, W in terms:
                M = M + U.T @ X[var] @ W + W.T @ X[var] @ U
            cons.append(M >> 0)
        objective = sum((cp.sum(cp.multiply(C, X[v])) for v, C in self.costs), cp.Constant(0.0))
        return cp.Problem(cp.Minimize(objective), cons), X

    def solve(self, max_iter: int = MAX_ITER) -> tuple[str, LmiSolution | None, float]:
        """Solve: (cvxpy's status or ``error: <words>``, the X values or None, solve seconds).

        Values are given for ``optimal`` and ``optimal_inaccurate``.
        """
        problem, X = self._problem()
        run = _run(problem, max_iter, "CPP")
        status, got = _lied(run, [x.value for x in X])
        if got is not None:
            got = [0.5 * (v + v.T) for v in got]
        return status, got, run.solve_seconds

    def value(self, x: LmiSolution, var: int) -> np.ndarray:
        """X_var from a solution."""
        return x[var]
