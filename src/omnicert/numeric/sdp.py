"""Lyapunov LMIs assembled directly in Clarabel's conic form and solved with Clarabel.

Every problem here has a fixed structure, so it is written straight into Clarabel's form
minimise qᵀx s.t. b − Ax ∈ K (no modelling layer: cvxpy's canonicalisation cost more than the
solve itself on these small problems, and its import about 0.7 s on the first one).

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
    over Ω = {eᵀPe ≤ 1}, √γ (:func:`omnicert.proofs.torque_bound.circle_sup_upper`).

Strict inequalities do not exist numerically: every one carries the explicit margin m, and no
solver status other than "optimal" is accepted ("optimal_inaccurate" is a failure).  A solver
warning, exception or non-optimal status is a :class:`SolveOutcome` with ``ok=False`` and the
solver's words; nothing raises to the caller.  A solution with a NaN or inf entry is a
failure too, whatever the status.  The fault-injection hook of :mod:`omnicert.numeric.faults` sits
here, at the two solver calls.  Clarabel's statuses are reported in cvxpy's words
(``optimal``, ``infeasible``, ``user_limit``, ...), the vocabulary of the messages.
"""

from __future__ import annotations

import re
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
    """Version of Clarabel (read from the installed metadata; imports nothing)."""
    import importlib.metadata

    return {"clarabel": importlib.metadata.version("clarabel")}


# The ``rate`` and ``region`` problems are assembled directly in Clarabel's form
# minimise qᵀx  s.t.  s = b − A x ∈ K, as the periodic problems are (ConicLmiProblem below):
# they have a fixed structure, and cvxpy's canonicalisation cost more than Clarabel's own solve
# on them (a wall/solver ratio of 1.42, plus about 0.7 s of cvxpy import on the first solve).
# The unknowns are x = (svec P, λ_1 … λ_nd[, t]); every PSD block M(x) = C + Σ_k x_k M_k enters
# as svec(C) − A x with column k of A equal to −svec(M_k), in Clarabel's svec convention
# (upper triangle by columns, off-diagonal entries × √2: :func:`svec`).

_N = 6
_NP = _N * (_N + 1) // 2  # 21 entries of P's lower triangle


@lru_cache(maxsize=1)
def _entry_basis() -> np.ndarray:
    """E_k (shape (21, 6, 6)): P = Σ p_k E_k for the entries p of P's lower triangle by columns.

    The unknowns are P's entries themselves (not svec P), in the order cvxpy gave them: with
    this scaling and order Clarabel's iterates are those it had under cvxpy (solutions agree to
    about 1e-10), and it tells infeasible problems from hard ones as reliably.
    """
    out = np.zeros((_NP, _N, _N))
    k = 0
    for j in range(_N):
        for i in range(j, _N):
            out[k, i, j] = out[k, j, i] = 1.0
            k += 1
    return out


def _entries_to_matrix(p: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.einsum("k,kij->ij", p, _entry_basis())
    return out


@lru_cache(maxsize=16)
def _svec_rows(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row and column indices and √2 scales that take an m×m matrix to its svec."""
    idx = _svec_index(m)
    i = np.array([a for a, _ in idx])
    j = np.array([b for _, b in idx])
    return i, j, np.where(i == j, 1.0, np.sqrt(2.0))


def _svec_many(M: np.ndarray) -> np.ndarray:
    """Svec over the last two axes of a stack of symmetric matrices."""
    i, j, scale = _svec_rows(M.shape[-1])
    out: np.ndarray = M[..., i, j] * scale
    return out


def _embed(M: np.ndarray, m: int) -> np.ndarray:
    """Stack of n×n matrices placed in the top-left corner of m×m zeros."""
    n = M.shape[-1]
    out = np.zeros((*M.shape[:-2], m, m))
    out[..., :n, :n] = M
    return out


@dataclass
class _Conic:
    """Blocks of a conic problem being assembled: one list entry per cone."""

    n_x: int
    rows: list[np.ndarray] = field(default_factory=list)  # −A rows, shape (dim, n_x)
    b: list[np.ndarray] = field(default_factory=list)
    nonneg: int = 0
    psd: list[int] = field(default_factory=list)

    def add_nonneg(self, minus_a: np.ndarray, b: np.ndarray) -> None:
        """Rows of s = b + minus_a·x ≥ 0 (added before every PSD block)."""
        assert not self.psd
        self.rows.append(minus_a)
        self.b.append(b)
        self.nonneg += minus_a.shape[0]

    def add_psd(self, const: np.ndarray, terms: Sequence[tuple[slice | int, np.ndarray]]) -> None:
        """C + Σ x_k M_k ⪰ 0 with ``terms`` (columns of x, stack of M_k) for the unknowns."""
        self.add_psd_svec(const, [(cols, _svec_many(mats)) for cols, mats in terms])

    def add_psd_svec(
        self, const: np.ndarray, terms: Sequence[tuple[slice | int, np.ndarray]]
    ) -> None:
        """As :meth:`add_psd` with the M_k given as their svecs (shape (k, m(m+1)/2))."""
        m = const.shape[0]
        minus_a = np.zeros((m * (m + 1) // 2, self.n_x))
        for cols, vecs in terms:
            minus_a[:, cols] = vecs.T
        self.rows.append(minus_a)
        self.b.append(svec(const))
        self.psd.append(m)


def _piece_blocks(conic: _Conic, pieces: Pieces, alpha: float) -> None:
    """The decrease conditions of every piece (module docstring), as PSD blocks.

    Each coefficient is summed from its terms after their svec scaling, svec(−AᵀE_k) +
    svec(−E_kA) + svec(−2αE_k), in that order: the rounding cvxpy's canonicalisation gave the
    same numbers, so that Clarabel meets the data it met under cvxpy bit for bit and its
    answers at the edge of feasibility (optimal or inaccurate) stay what they were.
    """
    Bk = _entry_basis()
    eye = np.eye(_N)
    n_p, n_d = pieces.shape
    alpha_term = _svec_many(-(2.0 * alpha) * Bk)
    if n_p:
        # AᵀE_k for every point and basis matrix: shape (n_p, 21, 6, 6).
        AtB = np.einsum("pji,kjl->pkil", pieces.points, Bk)
        vecs = _svec_many(-AtB) + _svec_many(-np.swapaxes(AtB, -1, -2)) + alpha_term
        for v in vecs:
            conic.add_psd_svec(-MARGIN * eye, [(slice(0, _NP), v)])
    if n_d:
        AtB = np.einsum("pji,kjl->pkil", pieces.discs, Bk)
        BkB = Bk @ pieces.coupling  # (21, 6, 2)
        const = np.zeros((_N + 2, _N + 2))
        const[:_N, :_N] = -MARGIN * eye
        coupling = np.zeros((_NP, _N + 2, _N + 2))
        coupling[:, :_N, _N:] = -BkB
        coupling[:, _N:, :_N] = -np.swapaxes(BkB, -1, -2)
        coupling_vec = _svec_many(coupling)
        for j in range(n_d):
            terms = [-AtB[j], -np.swapaxes(AtB[j], -1, -2)]
            vec = sum((_svec_many(_embed(t, _N + 2)) for t in terms), np.zeros_like(coupling_vec))
            vec = vec + _svec_many(_embed(-(2.0 * alpha) * Bk, _N + 2)) + coupling_vec
            lam = np.zeros((1, _N + 2, _N + 2))
            lam[0, :_N, :_N] = -float(pieces.radii2[j]) * _C_TC
            lam[0, _N:, _N:] = np.eye(2)
            conic.add_psd_svec(
                const, [(slice(0, _NP), vec), (slice(_NP + j, _NP + j + 1), _svec_many(lam))]
            )


def _lam_nonneg(conic: _Conic, n_d: int) -> None:
    minus_a = np.zeros((n_d, conic.n_x))
    minus_a[:, _NP : _NP + n_d] = np.eye(n_d)
    conic.add_nonneg(minus_a, np.zeros(n_d))


def _clarabel_solve(
    q: np.ndarray, A: Any, b: np.ndarray, cones: list[Any]
) -> tuple[str, np.ndarray | None, float]:
    """One Clarabel solve with default settings: (status text, x, Clarabel's solve time [s]).

    A new solver object every time (no warm start), so that the last digits of a solution never
    depend on what the process solved before.
    """
    import clarabel
    from scipy import sparse

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    n_x = q.shape[0]
    solver = clarabel.DefaultSolver(sparse.csc_matrix((n_x, n_x)), q, A, b, cones, settings)
    sol = solver.solve()
    x = np.array(sol.x, dtype=float) if sol.x is not None else None
    return str(sol.status), x, float(sol.solve_time)


#: Clarabel's statuses in cvxpy's words (cvxpy's Clarabel interface), which the messages and
#: the search's "infeasible is final" rule use; any other status is a solver failure.
_STATUS = {
    "Solved": "optimal",
    "PrimalInfeasible": "infeasible",
    "DualInfeasible": "unbounded",
    "AlmostSolved": "optimal_inaccurate",
    "AlmostPrimalInfeasible": "infeasible_inaccurate",
    "AlmostDualInfeasible": "unbounded_inaccurate",
    "MaxIterations": "user_limit",
    "MaxTime": "user_limit",
}
_OPTIMAL = "optimal"


def _csc(minus_a: np.ndarray, pattern: np.ndarray) -> Any:
    """A = −minus_a as a CSC matrix that stores every entry of ``pattern``, zeros included.

    The pattern is the structure for generic data (every entry that a piece's numbers can
    make non-zero), the same for every solve of one structure: Clarabel orders its
    factorisation by the stored pattern, so a value that happens to be zero must not change it.
    """
    from scipy import sparse

    assert not np.any(minus_a[~pattern]), "an entry outside the structure"
    cols, rows = np.nonzero(pattern.T)  # column-major order, rows sorted within a column
    indptr = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=pattern.shape[1]))])
    return sparse.csc_matrix((-minus_a[rows, cols], rows, indptr), shape=pattern.shape)


def _solve(
    conic: _Conic,
    pattern: np.ndarray,
    q: np.ndarray,
    n_d: int,
    order: np.ndarray | None = None,
    t_col: int | None = None,
) -> SolveOutcome:
    """Solve an assembled problem; every failure is a :class:`SolveOutcome` with ok=False.

    ``order`` lists the unknowns (columns of this module's layout, the entries of P, then λ,
    then t) in the order Clarabel receives them (default: that layout).  The value is the
    objective evaluated at the solution as cvxpy evaluated it, tr P (``t_col`` None) or t:
    the searches compare values, and a recomputed qᵀx or Clarabel's own objective differ from
    it in the last bits.
    """
    import clarabel

    t0 = time.perf_counter()
    caught: list[warnings.WarningMessage] = []
    fault = testing.active_fault()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            cols = np.arange(conic.n_x) if order is None else order
            A = _csc(np.concatenate(conic.rows)[:, cols], pattern[:, cols])
            b = np.concatenate(conic.b)
            cones: list[Any] = []
            if conic.nonneg:
                cones.append(clarabel.NonnegativeConeT(conic.nonneg))
            cones += [clarabel.PSDTriangleConeT(m) for m in conic.psd]
            raw, x_solver, solve_time = _clarabel_solve(q[cols], A, b, cones)
            x = None
            if x_solver is not None:
                x = np.empty(conic.n_x)
                x[cols] = x_solver
            if fault is testing.SolverFault.EXCEPTION:
                raise testing.InjectedSolverError("injected solver exception")
            if raw not in _STATUS:
                raise RuntimeError(f"Solver 'CLARABEL' failed with status {raw}")
    except Exception as exc:
        # Any exception of the solver (an error of the native library, a status that is no
        # answer) is this solve's failure, never the analysis's crash.
        words = solver_words(str(exc)) or type(exc).__name__
        name = "SolverError" if isinstance(exc, RuntimeError) else type(exc).__name__
        if isinstance(exc, testing.InjectedSolverError):
            name = type(exc).__name__
        return SolveOutcome(
            False, name, f"solver failed: {words}", None, None, None, 0.0, time.perf_counter() - t0
        )
    wall = time.perf_counter() - t0
    status = _STATUS[raw]
    if fault is testing.SolverFault.TIMEOUT:
        status = "user_limit"  # Clarabel's MaxIterations / MaxTime
    if status != _OPTIMAL or x is None:
        return SolveOutcome(
            False, status, f"solver status: {status}", None, None, None, solve_time, wall
        )
    if caught:
        words = solver_words(str(caught[0].message)) or type(caught[0].message).__name__
        return SolveOutcome(
            False, status, f"solver warning: {words}", None, None, None, solve_time, wall
        )
    Pv = _entries_to_matrix(x[:_NP])
    mult = x[_NP : _NP + n_d].copy()
    if fault is not None:
        Pv = testing.lie_matrix(Pv, fault)
        if fault is not testing.SolverFault.PERTURBED:
            mult = testing.lie_vector(mult, fault)
    value = float(np.trace(Pv)) if t_col is None else float(x[t_col])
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


def _rate_conic(pieces: Pieces, alpha: float) -> tuple[_Conic, np.ndarray]:
    n_d = pieces.shape[1]
    conic = _Conic(_NP + n_d)
    _lam_nonneg(conic, n_d)
    Bk = _entry_basis()
    eye = np.eye(_N)
    _piece_blocks(conic, pieces, float(alpha))
    conic.add_psd(-eye, [(slice(0, _NP), Bk)])  # P − I ⪰ 0
    conic.add_psd(KAPPA * eye, [(slice(0, _NP), -Bk)])  # κI − P ⪰ 0
    q = np.zeros(conic.n_x)
    q[:_NP] = np.einsum("kii->k", Bk)  # tr P
    return conic, q


def solve_rate(pieces: Pieces, alpha: float) -> SolveOutcome:
    """Solve the ``rate`` problem (module docstring) for the pieces and α [1/s]."""
    conic, q = _rate_conic(pieces, alpha)
    pattern = _pattern("rate", *pieces.shape, 0, False)
    return _solve(conic, pattern, q, pieces.shape[1])


def _region_conic(
    pieces: Pieces,
    alpha: float,
    e23_bound: float,
    errors: Sequence[np.ndarray],
    torque: tuple[np.ndarray, float] | None,
) -> tuple[_Conic, np.ndarray]:
    n_d = pieces.shape[1]
    conic = _Conic(_NP + n_d + (2 if torque is not None else 1))
    t_col = _NP + n_d
    mu_col = t_col + 1
    Bk = _entry_basis()
    # λ ≥ 0, and e0ᵀPe0 = tr(e0e0ᵀP) ≤ t for every initial error: s = t − Σ_k p_k e0ᵀB_ke0.
    minus_a = np.zeros((n_d + len(errors), conic.n_x))
    minus_a[:n_d, _NP:t_col] = np.eye(n_d)
    for i, e in enumerate(errors):
        v = np.asarray(e, dtype=float)
        minus_a[n_d + i, :_NP] = -np.einsum("i,kij,j->k", v, Bk, v)
        minus_a[n_d + i, t_col] = 1.0
    conic.add_nonneg(minus_a, np.zeros(n_d + len(errors)))
    _piece_blocks(conic, pieces, float(alpha))
    # (P⁻¹)₆₆ ≤ b² by the Schur complement [[P, ê6], [ê6ᵀ, b²]] ⪰ 0: Ω ⊂ {|e23| ≤ b}.
    const = np.zeros((_N + 1, _N + 1))
    const[:_N, _N] = const[_N, :_N] = _E6[:, 0]
    const[_N, _N] = float(e23_bound) ** 2
    conic.add_psd(const, [(slice(0, _NP), _embed(Bk, _N + 1))])
    if torque is not None:
        # Wheel torques over Ω: S M P⁻¹ Mᵀ S ⪯ diag(μ, μ, τ² − μ) by the Schur complement
        # (omnicert.proofs.torque_bound.circle_sup_upper): the torque feedback stays within the
        # budget.
        _torque_block(conic, np.asarray(torque[0], dtype=float), float(torque[1]), None, mu_col)
    q = np.zeros(conic.n_x)
    q[t_col] = 1.0
    return conic, q


def _torque_block(
    conic: _Conic, SM: np.ndarray, gamma: float, gamma_col: int | None, mu_col: int
) -> None:
    """[[P, (SM)ᵀ], [SM, diag(μ, μ, γ − μ)]] ⪰ 0, μ a column of its own (the S-procedure's).

    γ is the constant ``gamma`` when ``gamma_col`` is None, else the unknown in that column
    (then ``gamma`` is ignored).
    """
    Bk = _entry_basis()
    const = np.zeros((_N + 3, _N + 3))
    const[:_N, _N:] = SM.T
    const[_N:, :_N] = SM
    if gamma_col is None:
        const[_N + 2, _N + 2] = gamma
    mu = np.zeros((1, _N + 3, _N + 3))
    mu[0, _N, _N] = mu[0, _N + 1, _N + 1] = 1.0
    mu[0, _N + 2, _N + 2] = -1.0
    terms: list[tuple[slice | int, np.ndarray]] = [
        (slice(0, _NP), _embed(Bk, _N + 3)),
        (slice(mu_col, mu_col + 1), mu),
    ]
    if gamma_col is not None:
        g = np.zeros((1, _N + 3, _N + 3))
        g[0, _N + 2, _N + 2] = 1.0
        terms.append((slice(gamma_col, gamma_col + 1), g))
    conic.add_psd(const, terms)


#: The torque problem's bound on e0ᵀPe0 (Ω = {eᵀPe ≤ 1} holds e0 with this relative room, so
#: that the exact test of "inside" has room for the rounding of P).
TORQUE_INSIDE = 1.0 - 1e-5


def _torque_conic(
    pieces: Pieces,
    alpha: float,
    e23_bound: float,
    errors: Sequence[np.ndarray],
    scaling: np.ndarray,
) -> tuple[_Conic, np.ndarray]:
    """The ``torque`` problem: unknowns (P's entries, λ, γ, μ); minimise γ."""
    n_d = pieces.shape[1]
    conic = _Conic(_NP + n_d + 2)
    g_col, mu_col = _NP + n_d, _NP + n_d + 1
    Bk = _entry_basis()
    # λ ≥ 0, and 1 − 10⁻⁵ − e0ᵀPe0 ≥ 0 for every initial error.
    minus_a = np.zeros((n_d + len(errors), conic.n_x))
    minus_a[:n_d, _NP:g_col] = np.eye(n_d)
    b = np.zeros(n_d + len(errors))
    for i, e in enumerate(errors):
        v = np.asarray(e, dtype=float)
        minus_a[n_d + i, :_NP] = -np.einsum("i,kij,j->k", v, Bk, v)
        b[n_d + i] = TORQUE_INSIDE
    conic.add_nonneg(minus_a, b)
    _piece_blocks(conic, pieces, float(alpha))
    const = np.zeros((_N + 1, _N + 1))
    const[:_N, _N] = const[_N, :_N] = _E6[:, 0]
    const[_N, _N] = float(e23_bound) ** 2
    conic.add_psd(const, [(slice(0, _NP), _embed(Bk, _N + 1))])
    _torque_block(conic, np.asarray(scaling, dtype=float), 0.0, g_col, mu_col)
    q = np.zeros(conic.n_x)
    q[g_col] = 1.0
    return conic, q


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
    conic, q = _torque_conic(pieces, alpha, e23_bound, errors, scaling)
    pattern = _pattern("torque", *pieces.shape, len(errors), True)
    n_d = pieces.shape[1]
    return _solve(conic, pattern, q, n_d, None, _NP + n_d)  # the value is γ


@lru_cache(maxsize=64)
def _pattern(kind: str, n_points: int, n_discs: int, n_errors: int, torque: bool) -> np.ndarray:
    """The stored pattern of A for one structure: the non-zeros for generic (random) data."""
    rng = np.random.default_rng(0)
    pieces = Pieces(
        points=rng.uniform(1.0, 2.0, (n_points, _N, _N)),
        discs=rng.uniform(1.0, 2.0, (n_discs, _N, _N)),
        radii2=rng.uniform(1.0, 2.0, n_discs),
        coupling=rng.uniform(1.0, 2.0, (_N, 2)),
    )
    alpha = float(rng.uniform(1.0, 2.0))
    if kind == "rate":
        conic, _ = _rate_conic(pieces, alpha)
    elif kind == "torque":
        errors = list(rng.uniform(1.0, 2.0, (n_errors, _N)))
        conic, _ = _torque_conic(pieces, alpha, 1.0, errors, rng.uniform(1.0, 2.0, (3, _N)))
    else:
        errors = list(rng.uniform(1.0, 2.0, (n_errors, _N)))
        tq = (rng.uniform(1.0, 2.0, (3, _N)), 1.0) if torque else None
        conic, _ = _region_conic(pieces, alpha, 1.0, errors, tq)
    mask: np.ndarray = np.concatenate(conic.rows) != 0
    return mask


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
    conic, q = _region_conic(pieces, alpha, e23_bound, errors, torque)
    pattern = _pattern("region", *pieces.shape, len(errors), torque is not None)
    n_p, n_d = pieces.shape
    # The order cvxpy gave the unknowns: the objective's t, then by first appearance in the
    # constraints (the points' LMIs hold P alone; a disc's LMI lists λ before P).
    P_cols, lam_cols, t_col = np.arange(_NP), _NP + np.arange(n_d), np.array([_NP + n_d])
    parts: tuple[np.ndarray, ...] = (t_col, P_cols, lam_cols) if n_p else (t_col, lam_cols, P_cols)
    if torque is not None:
        parts += (np.array([_NP + n_d + 1]),)  # the torque block's μ, last to appear
    order = np.concatenate(parts)
    assert sorted(order.tolist()) == list(range(conic.n_x)), "every unknown once"
    return _solve(conic, pattern, q, n_d, order, _NP + n_d)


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
