"""The one module that imports cvxpy: parametrised Lyapunov LMIs solved with Clarabel.

Problems are compiled once per structure (kind and numbers of pieces) with cvxpy Parameters
(DPP), so that bisections re-solve them without rebuilding; a rebuild was measured at
4.4× the cost of a re-solve.

The decrease condition must hold for V(e) = eᵀPe and every matrix A(s) of a set of *pieces*:

- a **point** s: one LMI  A(s)ᵀP + PA(s) + 2αP + mI ⪯ 0;
- a **disc** of planar velocities ‖(s1, s2) − (c1, c2)‖ ≤ r at a fixed yaw rate s3.  In the error
  dynamics s1 and s2 enter only through one column, A(s) = A(c) + BΔC with Δ = (s1 − c1, s2 − c2)ᵀ,
  B = (a/d1)[ê5, −ê4] and C = ê6ᵀ (1-based indices; :mod:`omnicert.error_dynamics`).  By
  Young's inequality PBΔC + CᵀΔᵀBᵀP ⪯ λ⁻¹PBBᵀP + λr²CᵀC for any λ > 0 and ‖Δ‖ ≤ r, so

      [[A(c)ᵀP + PA(c) + 2αP + mI + λr²CᵀC, PB], [BᵀP, −λI]] ⪯ 0

  (a Schur complement) implies the condition on the whole disc; for a single unstructured
  block Δ this is also necessary (Petersen's lemma), so a disc costs one 8×8 LMI instead of
  the many vertices of a polygon around it, and nothing is lost to a polygon's corners.

Three problem kinds:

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
    over Ω = {eᵀPe ≤ 1}, √γ (:func:`omnicert.torque_bound.circle_sup_upper`).

Strict inequalities do not exist numerically: every one carries the explicit margin m, and no
solver status other than "optimal" is accepted ("optimal_inaccurate" is a failure).  A solver
warning, exception or non-optimal status is a :class:`SolveOutcome` with ``ok=False`` and the
solver's words; nothing raises to the caller.  A solution with a NaN or inf entry is a
failure too, whatever the status.  The fault-injection hook of :mod:`omnicert.testing` sits
here, at the two solver calls.
"""

from __future__ import annotations

import re
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from omnicert import testing

__all__ = [
    "KAPPA",
    "MARGIN",
    "ConicLmiProblem",
    "Pieces",
    "SolveOutcome",
    "smat",
    "solve_rate",
    "solve_region",
    "solve_torque",
    "solver_versions",
    "solver_words",
    "svec",
]

#: Upper end of the normalisation I ⪯ P ⪯ κI (docs/methods/common-lmi.md#scale).
KAPPA = 1e6
#: Margin m of the decrease conditions, in the units of P (I ⪯ P for ``rate``; Ω = {eᵀPe ≤ 1}
#: for ``region``).  About 100× the solver's feasibility tolerance on these problems, so that
#: the float solution is still strictly feasible once rounded to rationals, and small enough to
#: cost less than 1e-6 1/s of rate.
MARGIN = 1e-6

_E6 = np.zeros((6, 1))
_E6[5, 0] = 1.0
_C_TC = _E6 @ _E6.T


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
        The optimal objective (tr P for ``rate``, max e0ᵀPe0 for ``region``).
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
    """Versions of cvxpy and Clarabel (imports cvxpy)."""
    import importlib.metadata

    import cvxpy as cp

    return {"cvxpy": cp.__version__, "clarabel": importlib.metadata.version("clarabel")}


def _piece_constraints(
    P: Any, alpha: Any, n_points: int, n_discs: int
) -> tuple[list[Any], list[Any], list[Any], list[Any], Any, Any]:
    import cvxpy as cp

    eye = np.eye(6)
    A_pts = [cp.Parameter((6, 6)) for _ in range(n_points)]
    A_dsc = [cp.Parameter((6, 6)) for _ in range(n_discs)]
    r2 = [cp.Parameter(nonneg=True) for _ in range(n_discs)]
    B = cp.Parameter((6, 2))
    lam = cp.Variable(n_discs, nonneg=True) if n_discs else None
    cons = []
    # Point pieces: A(s)ᵀP + PA(s) + 2αP ⪯ −mI.
    for A in A_pts:
        cons.append(-(A.T @ P + P @ A + 2 * alpha * P) - MARGIN * eye >> 0)
    # Disc pieces (module docstring): the Schur complement of the S-procedure bound.
    for j, A in enumerate(A_dsc):
        assert lam is not None
        top = A.T @ P + P @ A + 2 * alpha * P + MARGIN * eye + (lam[j] * r2[j]) * _C_TC
        PB = P @ B
        block = cp.bmat([[top, PB], [PB.T, -lam[j] * np.eye(2)]])
        cons.append(-block >> 0)
    return cons, A_pts, A_dsc, r2, B, lam


@lru_cache(maxsize=64)
def _rate_problem(n_points: int, n_discs: int) -> tuple[Any, ...]:
    import cvxpy as cp

    P = cp.Variable((6, 6), symmetric=True)
    alpha = cp.Parameter(nonneg=True)
    cons, A_pts, A_dsc, r2, B, lam = _piece_constraints(P, alpha, n_points, n_discs)
    eye = np.eye(6)
    cons += [P >> eye, P << KAPPA * eye]
    return cp.Problem(cp.Minimize(cp.trace(P)), cons), P, lam, alpha, A_pts, A_dsc, r2, B


@lru_cache(maxsize=64)
def _region_problem(n_points: int, n_discs: int, n_errors: int, torque: bool) -> tuple[Any, ...]:
    import cvxpy as cp

    P = cp.Variable((6, 6), symmetric=True)
    t = cp.Variable()
    alpha = cp.Parameter(nonneg=True)
    b2 = cp.Parameter((1, 1), nonneg=True)
    cons, A_pts, A_dsc, r2, B, lam = _piece_constraints(P, alpha, n_points, n_discs)
    # e0 e0ᵀ as a matrix parameter: e0ᵀPe0 = tr(E P) is parameter × variable (DPP).
    E = [cp.Parameter((6, 6)) for _ in range(n_errors)]
    # (P⁻¹)₆₆ ≤ b² by the Schur complement: Ω = {eᵀPe ≤ 1} ⊂ {|e23| ≤ b}.
    cons.append(cp.bmat([[P, _E6], [_E6.T, b2]]) >> 0)
    cons += [cp.trace(Ei @ P) <= t for Ei in E]
    SM = cp.Parameter((3, 6))
    tau2 = cp.Parameter(nonneg=True)
    if torque:
        # Wheel torques over Ω: S M P⁻¹ Mᵀ S ⪯ diag(μ, μ, τ² − μ) by the Schur complement
        # (omnicert.torque_bound.circle_sup_upper): the torque feedback stays within the budget.
        cons.append(_torque_block(P, SM, tau2) >> 0)
    problem = cp.Problem(cp.Minimize(t), cons)
    return problem, P, lam, alpha, A_pts, A_dsc, r2, B, b2, E, SM, tau2


def _torque_block(P: Any, SM: Any, gamma: Any) -> Any:
    """[[P, (SM)ᵀ], [SM, diag(μ, μ, γ − μ)]] with a new variable μ (the S-procedure's)."""
    import cvxpy as cp

    mu = cp.Variable()
    D = cp.diag(cp.hstack([mu, mu, gamma - mu]))
    return cp.bmat([[P, SM.T], [SM, D]])


#: The torque problem's bound on e0ᵀPe0 (Ω = {eᵀPe ≤ 1} holds e0 with this relative room, so
#: that the exact test of "inside" has room for the rounding of P).
TORQUE_INSIDE = 1.0 - 1e-5


@lru_cache(maxsize=64)
def _torque_problem(n_points: int, n_discs: int, n_errors: int) -> tuple[Any, ...]:
    import cvxpy as cp

    P = cp.Variable((6, 6), symmetric=True)
    gamma = cp.Variable()
    alpha = cp.Parameter(nonneg=True)
    b2 = cp.Parameter((1, 1), nonneg=True)
    cons, A_pts, A_dsc, r2, B, lam = _piece_constraints(P, alpha, n_points, n_discs)
    E = [cp.Parameter((6, 6)) for _ in range(n_errors)]
    cons.append(cp.bmat([[P, _E6], [_E6.T, b2]]) >> 0)
    cons += [cp.trace(Ei @ P) <= TORQUE_INSIDE for Ei in E]
    SM = cp.Parameter((3, 6))
    cons.append(_torque_block(P, SM, gamma) >> 0)
    problem = cp.Problem(cp.Minimize(gamma), cons)
    return problem, P, lam, alpha, A_pts, A_dsc, r2, B, b2, E, SM


def _assign(pieces: Pieces, A_pts: list[Any], A_dsc: list[Any], r2: list[Any], B: Any) -> None:
    for param, value in zip(A_pts, pieces.points, strict=True):
        param.value = value
    for param, value in zip(A_dsc, pieces.discs, strict=True):
        param.value = value
    for param, value in zip(r2, pieces.radii2, strict=True):
        param.value = float(value)
    B.value = pieces.coupling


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


def _solve(problem: Any, P: Any, lam: Any) -> SolveOutcome:
    import cvxpy as cp

    t0 = time.perf_counter()
    caught: list[warnings.WarningMessage] = []
    fault = testing.active_fault()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            # No warm start: cvxpy would reuse the previous solve's Clarabel object and the
            # last digits of a solution would depend on what the process solved before.
            problem.solve(solver=cp.CLARABEL, warm_start=False)
            if fault is testing.SolverFault.EXCEPTION:
                raise testing.InjectedSolverError("injected solver exception")
    except Exception as exc:
        # Any exception of the solver (cvxpy's SolverError, a ValueError of the canonicaliser,
        # an error of the native library) is this solve's failure, never the analysis's crash.
        words = solver_words(str(exc)) or type(exc).__name__
        return SolveOutcome(
            False,
            type(exc).__name__,
            f"solver failed: {words}",
            None,
            None,
            None,
            0.0,
            time.perf_counter() - t0,
        )
    wall = time.perf_counter() - t0
    stats = problem.solver_stats
    solve_time = float(stats.solve_time) if stats is not None and stats.solve_time else 0.0
    status = str(problem.status)
    if fault is testing.SolverFault.TIMEOUT:
        status = cp.USER_LIMIT  # what cvxpy reports for Clarabel's MaxIterations / MaxTime
    # A non-optimal status says more than the warning cvxpy gives with it ("Solution may be
    # inaccurate" for optimal_inaccurate), so it is the message when there is one.
    if status != cp.OPTIMAL or P.value is None:
        return SolveOutcome(
            False, status, f"solver status: {status}", None, None, None, solve_time, wall
        )
    if caught:
        words = solver_words(str(caught[0].message)) or type(caught[0].message).__name__
        return SolveOutcome(
            False, status, f"solver warning: {words}", None, None, None, solve_time, wall
        )
    Pv = np.asarray(P.value, dtype=float)
    mult = np.asarray(lam.value, dtype=float) if lam is not None else np.zeros(0)
    if fault is not None:
        Pv = testing.lie_matrix(Pv, fault)
        if fault is not testing.SolverFault.PERTURBED:
            mult = testing.lie_vector(mult, fault)
    value = float(problem.value)
    if not (np.all(np.isfinite(Pv)) and np.all(np.isfinite(mult)) and np.isfinite(value)):
        # "optimal" with NaN or inf entries is no solution: nothing non-finite reaches the
        # rounding to rationals (exact.round_symmetric).
        return SolveOutcome(
            False,
            status,
            f"solver status {status} but non-finite values in the solution",
            None,
            None,
            None,
            solve_time,
            wall,
        )
    return SolveOutcome(True, status, "", 0.5 * (Pv + Pv.T), mult, value, solve_time, wall)


def solve_rate(pieces: Pieces, alpha: float) -> SolveOutcome:
    """Solve the ``rate`` problem (module docstring) for the pieces and α [1/s]."""
    problem, P, lam, alpha_p, A_pts, A_dsc, r2, B = _rate_problem(*pieces.shape)
    _assign(pieces, A_pts, A_dsc, r2, B)
    alpha_p.value = float(alpha)
    return _solve(problem, P, lam)


def solve_region(
    pieces: Pieces,
    alpha: float,
    e23_bound: float,
    errors: Sequence[np.ndarray],
    torque: tuple[np.ndarray, float] | None = None,
) -> SolveOutcome:
    """Solve the ``region`` problem (module docstring).

    The pieces are built with the e23 interval ±b; Ω must hold every initial error given.
    With ``torque = (S M, τ²)`` Ω must also keep S M P⁻¹ Mᵀ S ⪯ τ²I (a torque budget).
    """
    problem, P, lam, alpha_p, A_pts, A_dsc, r2, B, b2, E, SM, tau2 = _region_problem(
        *pieces.shape, len(errors), torque is not None
    )
    if torque is not None:
        SM.value = np.asarray(torque[0], dtype=float)
        tau2.value = float(torque[1])
    _assign(pieces, A_pts, A_dsc, r2, B)
    alpha_p.value = float(alpha)
    b2.value = np.array([[float(e23_bound) ** 2]])
    for param, e in zip(E, errors, strict=True):
        v = np.asarray(e, dtype=float)
        param.value = np.outer(v, v)
    return _solve(problem, P, lam)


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
    problem, P, lam, alpha_p, A_pts, A_dsc, r2, B, b2, E, SM = _torque_problem(
        *pieces.shape, len(errors)
    )
    SM.value = np.asarray(scaling, dtype=float)
    _assign(pieces, A_pts, A_dsc, r2, B)
    alpha_p.value = float(alpha)
    b2.value = np.array([[float(e23_bound) ** 2]])
    for param, e in zip(E, errors, strict=True):
        v = np.asarray(e, dtype=float)
        param.value = np.outer(v, v)
    return _solve(problem, P, lam)


# -------------------------------------------------------------------------------------------
# Direct conic assembly for large structured LMIs (periodic certificates)
# -------------------------------------------------------------------------------------------
#
# cvxpy's compile time grows steeply with the number of LMI blocks (about 8 s for 1,000 4×4
# blocks here), while the problems of the periodic method have a fixed, simple structure.  They
# are assembled here directly in Clarabel's form A x + s = b, s ∈ K, with each symmetric matrix
# variable X stored as svec(X): its upper triangle column by column, off-diagonal entries
# scaled by √2 (Clarabel's PSDTriangleConeT convention), so that svec is an isometry.


def _svec_index(n: int) -> list[tuple[int, int]]:
    return [(i, j) for j in range(n) for i in range(j + 1)]


def svec(M: np.ndarray) -> np.ndarray:
    """Svec of a symmetric matrix in Clarabel's convention (upper triangle, columns, √2)."""
    n = M.shape[0]
    return np.array([M[i, j] * (1.0 if i == j else np.sqrt(2.0)) for i, j in _svec_index(n)])


def smat(v: np.ndarray, n: int) -> np.ndarray:
    """Inverse of :func:`svec`."""
    M = np.zeros((n, n))
    for k, (i, j) in enumerate(_svec_index(n)):
        if i == j:
            M[i, i] = v[k]
        else:
            M[i, j] = M[j, i] = v[k] / np.sqrt(2.0)
    return M


@lru_cache(maxsize=16)
def _basis(n: int) -> np.ndarray:
    """The svec basis B_k (shape (n(n+1)/2, n, n)): X = Σ x_k B_k for x = svec(X)."""
    out = []
    for i, j in _svec_index(n):
        B = np.zeros((n, n))
        if i == j:
            B[i, i] = 1.0
        else:
            B[i, j] = B[j, i] = 1.0 / np.sqrt(2.0)
        out.append(B)
    return np.array(out)


@dataclass
class ConicLmiProblem:
    """An SDP  minimise qᵀx  s.t.  M_c(x) = C_c + Σ_t (U_tᵀ X_t W_t + W_tᵀ X_t U_t) ⪰ 0.

    Built incrementally (:meth:`matrix`, :meth:`lmi`, :meth:`minimise_trace`), solved with
    Clarabel directly.  X_t are symmetric matrix variables; U_t, W_t map an n×n variable into an
    m×m constraint (n×m matrices), which covers c·X (U = W = (c/2)·I), AᵀX + XA (U = A, W = I),
    and embeddings into larger blocks.
    """

    sizes: list[int]
    offsets: list[int]
    q: list[float]
    rows: list[np.ndarray]
    cols: list[np.ndarray]
    vals: list[np.ndarray]
    b: list[np.ndarray]
    cones: list[int]
    n_rows: int = 0

    @classmethod
    def empty(cls) -> ConicLmiProblem:
        """A problem with no variables."""
        return cls([], [], [], [], [], [], [], [])

    def matrix(self, n: int) -> int:
        """Add an n×n symmetric matrix variable; returns its handle."""
        self.offsets.append(sum(s * (s + 1) // 2 for s in self.sizes))
        self.sizes.append(n)
        self.q.extend([0.0] * (n * (n + 1) // 2))
        return len(self.sizes) - 1

    def minimise_trace(self, var: int, weight: float) -> None:
        """Add weight·tr(X_var) to the objective."""
        n = self.sizes[var]
        for k, (i, j) in enumerate(_svec_index(n)):
            if i == j:
                self.q[self.offsets[var] + k] += weight

    def minimise_inner(self, var: int, C: np.ndarray) -> None:
        """Add ⟨C, X_var⟩ = tr(C X_var) to the objective (C symmetric)."""
        n = self.sizes[var]
        for k, B in enumerate(_basis(n)):
            self.q[self.offsets[var] + k] += float(np.sum(C * B))

    def lmi(self, const: np.ndarray, terms: Sequence[tuple[int, np.ndarray, np.ndarray]]) -> None:
        """Add  const + Σ (UᵀXW + WᵀXU) ⪰ 0  (const symmetric m×m; U, W of shape n×m)."""
        m = const.shape[0]
        dim = m * (m + 1) // 2
        # s = b − A x with s = svec(M(x)): b = svec(const), column k of A = −svec(L(B_k)).
        self.b.append(svec(const))
        for var, U, W in terms:
            n = self.sizes[var]
            Bk = _basis(n)
            images = np.einsum("ni,knl,lj->kij", U, Bk, W)
            images = images + np.transpose(images, (0, 2, 1))
            idx = _svec_index(m)
            scale = np.array([1.0 if i == j else np.sqrt(2.0) for i, j in idx])
            cols = np.stack([images[:, i, j] for i, j in idx], axis=1) * scale  # (k, dim)
            k_idx, r_idx = np.nonzero(np.abs(cols) > 0)
            self.rows.append(self.n_rows + r_idx)
            self.cols.append(self.offsets[var] + k_idx)
            self.vals.append(-cols[k_idx, r_idx])
        self.cones.append(m)
        self.n_rows += dim

    def solve(self, max_iter: int = 200) -> tuple[str, np.ndarray | None, float]:
        """Solve; returns (Clarabel status text, x or None, solve seconds)."""
        import clarabel
        from scipy import sparse

        n_x = len(self.q)
        A = sparse.csc_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(self.n_rows, n_x),
        )
        b = np.concatenate(self.b)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = max_iter
        cones = [clarabel.PSDTriangleConeT(m) for m in self.cones]
        P = sparse.csc_matrix((n_x, n_x))
        t0 = time.perf_counter()
        fault = testing.active_fault()
        try:
            solver = clarabel.DefaultSolver(P, np.array(self.q), A, b, cones, settings)
            sol = solver.solve()
            if fault is testing.SolverFault.EXCEPTION:
                raise testing.InjectedSolverError("injected solver exception")
        except Exception as exc:
            return f"error: {' '.join(str(exc).split())[:200]}", None, time.perf_counter() - t0
        status = str(sol.status)
        if fault is testing.SolverFault.TIMEOUT:
            status = "MaxIterations"
        x = np.array(sol.x) if status in ("Solved", "AlmostSolved") else None
        if x is not None and fault is not None:
            x = testing.lie_vector(x, fault)
        if x is not None and not np.all(np.isfinite(x)):
            status, x = f"{status} but non-finite values in the solution", None
        return status, x, float(getattr(sol, "solve_time", time.perf_counter() - t0))

    def value(self, x: np.ndarray, var: int) -> np.ndarray:
        """X_var from a solution vector."""
        n = self.sizes[var]
        o = self.offsets[var]
        return smat(x[o : o + n * (n + 1) // 2], n)
