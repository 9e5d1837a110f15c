"""Robust analysis, the searches: the LMIs whose solutions :mod:`omnicert.proofs.robust` proves.

Every problem is over the vertex pairs (θ, s) of the box's effective-parameter polytope and the
velocity set S ⊕ [−b, b]ê3 (docs/methods/robust.md); every candidate the solver returns is
rounded to rationals and proved exactly before it is kept.

- :func:`robust_rate`: the largest grid rate with a common P (``robust_stability``);
- :func:`ultimate_bound`: stage 1 (the region holding e0), then the steady-state ellipsoid by
  two stages or, when the heading channel is decoupled, by the cascade (:func:`heading_stage`
  first) — the invariant ellipsoids of Boyd, El Ghaoui, Feron, Balakrishnan, *LMIs in System
  and Control Theory*, SIAM 1994, §6.1.3.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt
from flint import fmpq_mat

from omnicert.analyses.grid import largest_true
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import (
    dyadic_floor,
    float_matrix,
    inverse_diagonal_entry,
    prove_positive_definite,
    round_dyadic,
    round_symmetric,
)
from omnicert.numeric.numbers import sqrt_upper, to_fmpq, to_fraction
from omnicert.proofs.robust import (
    Decrease,
    HeadingCertificate,
    Piece,
    RobustProblem,
    e_columns,
    embed_heading,
    heading_decoupled,
    heading_matrices,
    lambda_max_upper,
    quad_upper,
    verify_decrease,
    verify_heading,
)
from omnicert.proofs.torque_bound import feedforward_sup, feedforward_torque, torque_scaling

__all__ = [
    "MARGIN",
    "Heading",
    "heading_stage",
    "robust_rate",
    "ultimate_bound",
]

FloatArray = npt.NDArray[np.float64]

#: Margin m of the decrease conditions (−block − m(I₆ ⊕ 0) ⪰ 0), in the units of P: as in
#: :mod:`omnicert.numeric.sdp`, far above the solver's tolerance, far below any bound read.
MARGIN = 1e-6
#: Rational rounding of solver matrices before the exact proof [bits].
_ROUND_BITS = 48
#: Multipliers μ are raised by this factor (and 1e-12) before the proof: a larger M only makes
#: [[·, PE], [EᵀP, −M]] more negative (Schur complement), so this is always safe.
_MU_BUMP = 1 + 1e-6
#: Rate grid of the robust local rate: α_ub·j/2¹⁰ as in :mod:`omnicert.analyses.lmi`.
RATE_GRID = 1 << 10
RATE_FLOOR = 1e-6
#: Fractions of the robust local rate tried for the two invariant-ellipsoid stages.
_STAGE1_RATES = (0.5, 0.25, 0.1)
_STAGE1_B = (Fraction(5, 4), Fraction(3, 2), Fraction(2))
_STAGE2_RATES = (1.0, 0.8, 0.6, 0.4)
#: Rates of the cascade's planar stage (its problems are the largest: 2 suffice on the lemniscate).
_CASCADE_RATES = (1.0, 0.7)
#: Solves per rate of the steady-state stage (e23 interval doublings, level updates).
_STAGE2_TRIES = 6

# -------------------------------------------------------------------------------------------
# LMI problems (cvxpy and Clarabel through _sdp.LmiProblem)
# -------------------------------------------------------------------------------------------


def _unit(n: int, i: int, c: float = 1.0) -> FloatArray:
    v = np.zeros((1, n))
    v[0, i] = c
    return v


def _planar_extent(prob: _sdp.LmiProblem, P: int) -> int:
    """A new scalar t that bounds the squared planar extent of {eᵀPe ≤ 1}.

    [[P, [ê1 ê2]], [[ê1 ê2]ᵀ, t·I₂]] ⪰ 0, i.e. (P⁻¹)_xy ⪯ t·I by the Schur complement; the
    caller minimises t.
    """
    t = prob.matrix(1)
    const = np.zeros((8, 8))
    const[6, 0] = const[0, 6] = const[7, 1] = const[1, 7] = 1.0
    W = np.zeros((6, 8))
    W[:, :6] = np.eye(6)
    prob.lmi(
        const,
        [(P, 0.5 * W, W), (t, _unit(8, 6, 0.5), _unit(8, 6)), (t, _unit(8, 7, 0.5), _unit(8, 7))],
    )
    return t


def _add_decrease(
    prob: _sdp.LmiProblem,
    P: int,
    mus: Sequence[int],
    pieces: Sequence[Piece],
    alpha: float,
    E: Sequence[tuple[int, Fraction, int]],
    coupling: float,
    tau: tuple[int, FloatArray] | None = None,
) -> list[int]:
    """Add every piece's decrease LMI (module docstring); returns the discs' λ variables.

    ``tau`` = (variable, L) adds +τ·LLᵀ to the negated top-left block (−τP_z of the cascade,
    P_z = LLᵀ embedded 6×6).
    """
    lams = []
    nd = len(E)
    for piece in pieces:
        extra = 0 if piece.radius is None else 2
        n = 6 + extra + nd
        U = np.zeros((6, n))
        U[:, :6] = piece.A + 0.5 * alpha * np.eye(6)
        if piece.radius is not None:
            U[4, 6] = coupling
            U[3, 7] = -coupling
        for c, (row, coef, _) in enumerate(E):
            U[row, 6 + extra + c] = float(coef)
        W = np.zeros((6, n))
        W[:, :6] = np.eye(6)
        const = np.zeros((n, n))
        const[:6, :6] = -MARGIN * np.eye(6)
        terms: list[tuple[int, FloatArray, FloatArray]] = [(P, -U, W)]
        if piece.radius is not None:
            lam = prob.matrix(1)
            lams.append(lam)
            r2 = float(piece.radius) ** 2
            terms += [
                (lam, _unit(n, 5, -0.5 * r2), _unit(n, 5)),
                (lam, _unit(n, 6, 0.5), _unit(n, 6)),
                (lam, _unit(n, 7, 0.5), _unit(n, 7)),
            ]
        for c, (_, _, group) in enumerate(E):
            col = 6 + extra + c
            terms.append((mus[group], _unit(n, col, 0.5), _unit(n, col)))
        if tau is not None:
            for k in range(tau[1].shape[1]):
                vec = np.zeros((1, n))
                vec[0, :6] = tau[1][:, k]
                terms.append((tau[0], 0.5 * vec, vec))
        prob.lmi(const, terms)
    for lam in lams:
        prob.lmi(np.zeros((1, 1)), [(lam, np.array([[0.5]]), np.array([[1.0]]))])
    return lams


def _solve(prob: _sdp.LmiProblem) -> _sdp.LmiSolution | None:
    status, x, _ = prob.solve(max_iter=300)
    return x if status == "optimal" else None


def _round_decrease(
    prob: _sdp.LmiProblem,
    x: _sdp.LmiSolution,
    P: int,
    mus: Sequence[int],
    lams: Sequence[int],
    alpha: float,
    E: tuple[tuple[int, Fraction, int], ...],
    b: Fraction,
) -> Decrease:
    Pq = round_symmetric(prob.value(x, P), _ROUND_BITS)
    mu = tuple(
        round_dyadic(max(float(prob.value(x, m)[0, 0]), 0.0) * _MU_BUMP + 1e-12, _ROUND_BITS)
        for m in mus
    )
    lam = tuple(round_dyadic(float(prob.value(x, v)[0, 0]), _ROUND_BITS) for v in lams)
    return Decrease(Pq, Fraction(alpha).limit_denominator(1 << 20), mu, lam, E, b)


# -------------------------------------------------------------------------------------------
# robust_stability: the common-P rate over the box's vertices
# -------------------------------------------------------------------------------------------


def _rate_pieces(problem: RobustProblem) -> _sdp.Pieces:
    """The b = 0 pieces in :mod:`omnicert.numeric.sdp`'s form (discs in piece order)."""
    pieces = problem.pieces(Fraction(0))
    pts = [p for p in pieces if p.radius is None]
    dsc = [p for p in pieces if p.radius is not None]
    g = float(problem.coupling)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    return _sdp.Pieces(
        points=np.array([p.A for p in pts]).reshape(-1, 6, 6),
        discs=np.array([p.A for p in dsc]).reshape(-1, 6, 6),
        radii2=np.array([float(p.radius) ** 2 for p in dsc if p.radius is not None]),
        coupling=B,
    )


def robust_rate(problem: RobustProblem) -> tuple[Decrease, Fraction, int] | str:
    """Largest grid α with a proved common P at every vertex pair: (proof, min pivot, solves).

    The proof's ``alpha`` is 2α (the condition AᵀP + PA + 2αP ≺ 0).

    The search is :mod:`omnicert.analyses.lmi`'s local-rate search (grid α_ub·j/2¹⁰, α_ub the
    slowest vertex matrix's rate, bisection, a few back-off steps when the exact proof fails)
    over the box's vertices as well, so a zero-width box gives the nominal local rate.
    """
    sdp_pieces = _rate_pieces(problem)
    mats = np.concatenate([sdp_pieces.points, sdp_pieces.discs])
    ub = float(min(-np.max(np.linalg.eigvals(A).real) for A in mats))
    if ub <= RATE_FLOOR:
        return f"a vertex robot's frozen system decays at only {ub:.4g} 1/s"
    solves = 0
    cache: dict[int, _sdp.SolveOutcome] = {}

    def alpha_of(j: int) -> float:
        return max(ub * j / RATE_GRID, RATE_FLOOR)

    def out(j: int) -> _sdp.SolveOutcome:
        nonlocal solves
        if j not in cache:
            solves += 1
            cache[j] = _sdp.solve_rate(sdp_pieces, alpha_of(j))
        return cache[j]

    if not out(0).ok:
        return f"no common P over the box at any positive rate ({out(0).message})"
    lo = largest_true(lambda j: out(j).ok, 0, RATE_GRID)
    # Back off as lmi/search.py does (5 steps), then geometrically: near α_ub the solution is badly
    # conditioned (its exact proof failed for a dozen steps, 1 % of α_ub, on the lemniscate).
    for j in sorted({max(lo - d, 0) for d in (0, 1, 2, 3, 4, 5, 8, 16, 32, 64)}, reverse=True):
        o = out(j)
        if not o.ok or o.P is None or o.multipliers is None:
            continue
        # The discs' λ come in piece order, the order verify_decrease walks them in.
        lam = tuple(round_dyadic(float(m), _ROUND_BITS) for m in o.multipliers)
        # The proved rate is the 40-bit dyadic below the grid rate, as the common P's _prove claims.
        alpha = 2 * dyadic_floor(alpha_of(j))
        cert = Decrease(round_symmetric(o.P, _ROUND_BITS), alpha, (), lam, (), Fraction(0))
        ok, _, pivot = verify_decrease(problem, cert)
        if ok:
            return cert, pivot, solves
    return "exact re-verification failed at every grid rate tried"


# -------------------------------------------------------------------------------------------
# ultimate_bound: two invariant-ellipsoid stages
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Ultimate:
    position: Fraction  # bound on ‖(e11, e12)‖ [m]
    heading: Fraction  # bound on |e13| [rad]
    b1: Fraction | None
    b2: Fraction
    level1: Fraction | None
    level2: Fraction
    Q: fmpq_mat | None  # Ω1 = {eᵀQe ≤ 1} in physical units
    P: fmpq_mat  # Ω∞ = {(e/σ)ᵀP(e/σ) ≤ 1}
    scale: Fraction  # σ
    min_pivot: Fraction
    region: Decrease | None = None  # stage 1's certificate (Q = region.P)
    steady: Decrease | None = None  # the steady-state certificate (P = steady.P)
    heading_set: HeadingCertificate | None = None  # the cascade's heading set


def _torque_budget(spec: Spec) -> tuple[FloatArray, float] | None:
    """(S M, τ²) with τ = (limit − feed-forward)/√2 less 0.1 %, or None without a limit.

    The law's torque does not depend on the real robot (it is computed from the nominal model
    and the measured state), so the nominal budget of :mod:`omnicert.proofs.torque_bound` applies.
    """
    if spec.limits is None:
        return None
    room = float(spec.limits.wheel_torque) - feedforward_torque(
        spec, Fraction(1), feedforward_sup(spec)
    )
    tau = max(room, 0.0) * 0.999 / math.sqrt(2.0)
    return torque_scaling(spec), tau * tau


def _stage1(
    problem: RobustProblem,
    delta: tuple[Fraction, Fraction],
    e0: FloatArray,
    box0: list[tuple[Fraction, Fraction]],
    alpha: float,
    b: Fraction,
) -> tuple[Decrease, Fraction, Fraction] | None:
    """Ω1 = {eᵀQe ≤ 1} ∋ e0, ⊂ {|e23| ≤ b}, min ρ1 (physical units); proved, or None."""
    E = e_columns(delta, Fraction(1))
    prob = _sdp.LmiProblem.empty()
    Q = prob.matrix(6)
    groups = sorted({g for _, _, g in E})
    mus = [prob.matrix(1) for _ in groups]
    pieces = problem.pieces(b)
    lams = _add_decrease(prob, Q, mus, pieces, alpha, E, float(problem.coupling))
    for m in mus:
        prob.minimise_trace(m, 1.0)
        prob.lmi(np.zeros((1, 1)), [(m, np.array([[0.5]]), np.array([[1.0]]))])
    if not mus:
        prob.minimise_trace(Q, 1e-6)
    # e0ᵀQe0 ≤ 1 − 10⁻⁶ (room for rounding) and (Q⁻¹)₆₆ ≤ b².
    v = e0.reshape(6, 1)
    prob.lmi(np.array([[1.0 - 1e-6]]), [(Q, -v / np.sqrt(2.0), v / np.sqrt(2.0))])
    const = np.zeros((7, 7))
    const[5, 6] = const[6, 5] = 1.0
    const[6, 6] = float(b) ** 2
    W = np.zeros((6, 7))
    W[:, :6] = np.eye(6)
    prob.lmi(const, [(Q, 0.5 * W, W)])
    budget = _torque_budget(problem.spec)
    if budget is not None:
        # Wheel torques over Ω1: S M Q⁻¹ Mᵀ S ⪯ τ²I (the budget of omnicert.proofs.torque_bound);
        # the bound itself is proved afterwards by certified_torque_bound.
        SM, tau2 = budget
        const = np.zeros((9, 9))
        const[6:, :6] = SM
        const[:6, 6:] = SM.T
        const[6:, 6:] = tau2 * np.eye(3)
        W9 = np.zeros((6, 9))
        W9[:, :6] = np.eye(6)
        prob.lmi(const, [(Q, 0.5 * W9, W9)])
    x = _solve(prob)
    if x is None:
        return None
    cert = _round_decrease(prob, x, Q, mus, lams, alpha, E, b)
    ok, _, pivot = verify_decrease(problem, cert)
    if not ok:
        return None
    Qinv66 = inverse_diagonal_entry(cert.P, 5)
    if Qinv66 > b * b or quad_upper(cert.P, box0, Fraction(1)) > 1:
        return None
    # E's columns carry δ, so each group's ‖d̃‖ ≤ 1 and ρ1 = Σμ/α.
    rho = sum(cert.mu, Fraction(0)) / cert.alpha
    if rho >= 1:
        return None
    return cert, rho, pivot


def _stage2(
    problem: RobustProblem,
    delta: tuple[Fraction, Fraction],
    alpha: float,
    b: Fraction,
    scale: Fraction,
    outer: tuple[fmpq_mat, Fraction] | None,
    c2_guess: float = 1.0,
) -> tuple[Decrease, Fraction, Fraction, Fraction, Fraction] | str:
    """Ω∞ = {ẽᵀPẽ ≤ ρ2}, ẽ = e/σ, min position bound; (cert, c2, t_xy, t_z, pivot) or why not.

    t_xy and t_z bound ‖ẽ_xy‖² and ẽ13² over Ω∞; Ω2 = {ẽᵀPẽ ≤ c2}, c2 ≥ ρ2.

    ``outer`` = (Q, ρ1) of stage 1: then c2 is the least level with c2σ²·Q − ρ1·P ≻ 0.
    """
    E = e_columns(delta, scale)
    prob = _sdp.LmiProblem.empty()
    P = prob.matrix(6)
    mus = [prob.matrix(1) for _ in sorted({g for _, _, g in E})]
    pieces = problem.pieces(b)
    lams = _add_decrease(prob, P, mus, pieces, alpha, E, float(problem.coupling))
    # ρ2 = Σμ ≤ α (each group's ‖d̃‖ ≤ 1): Ω∞ = {ẽᵀPẽ ≤ 1}.
    prob.lmi(
        np.array([[alpha * (1 - 1e-6)]]),
        [(m, np.array([[-0.5]]), np.array([[1.0]])) for m in mus],
    )
    t = _planar_extent(prob, P)
    # Ω2 ⊂ {|e23| ≤ b} for the expected level c2: c2·σ²(P⁻¹)₆₆ ≤ b² (Schur complement).
    const = np.zeros((7, 7))
    const[5, 6] = const[6, 5] = 1.0
    const[6, 6] = float(b / scale) ** 2 / c2_guess
    W7 = np.zeros((6, 7))
    W7[:, :6] = np.eye(6)
    prob.lmi(const, [(P, 0.5 * W7, W7)])
    prob.minimise_trace(t, 1.0)
    x = _solve(prob)
    if x is None:
        return "the steady-state LMI has no solution"
    cert = _round_decrease(prob, x, P, mus, lams, alpha, E, b)
    # ρ2 = Σμ/α (≈ 1 by the constraint; exact after rounding): Ω∞ = {ẽᵀPẽ ≤ ρ2}.
    rho2 = sum(cert.mu, Fraction(0)) / cert.alpha
    ok, why, pivot = verify_decrease(problem, cert)
    if not ok:
        return f"exact re-verification failed: {why}"
    Pinv = cert.P.inv()
    # Ω2 = {ẽᵀPẽ ≤ c2} = {eᵀ(P/σ²)e ≤ c2} must hold {eᵀQe ≤ ρ1(1+ε)}: ρ1·P ≺ c2σ²·Q.
    c2 = rho2
    if outer is not None:
        Q, rho1 = outer
        s2 = scale * scale
        Qf, Pf = float_matrix(Q), float_matrix(cert.P)
        lam = float(np.max(np.linalg.eigvals(np.linalg.solve(Qf, Pf)).real))
        c2 = max(rho2, Fraction(float(rho1 / s2) * lam * (1 + 1e-6)).limit_denominator(1 << 40))
        M = to_fmpq(c2 * s2) * Q - to_fmpq(rho1) * cert.P
        pr = prove_positive_definite(M)
        if not pr.positive_definite:
            return "Ω2 does not hold the end of stage 1"
    # Ω2 ⊂ {|e23| ≤ b}: c2·σ²(P⁻¹)₆₆ ≤ b².
    if c2 * scale * scale * to_fraction(Pinv[5, 5]) > b * b:
        return f"needs c2 ≥ {float(c2):.17g}"
    sub = fmpq_mat(2, 2, [Pinv[0, 0], Pinv[0, 1], Pinv[1, 0], Pinv[1, 1]])
    t_xy = lambda_max_upper(sub)
    if t_xy is None:
        return "the position bound could not be proved"
    return cert, c2, rho2 * t_xy, rho2 * to_fraction(Pinv[2, 2]), pivot


@dataclass(frozen=True, slots=True)
class Heading:
    """Z∞ = {zᵀP_z z ≤ ρ_z′}, z = (e13, e23): entered in finite time, invariant afterwards."""

    Pz: fmpq_mat
    level: Fraction  # ρ_z′ > ρ_z
    e13: Fraction  # bound of |e13| on Z∞ [rad]
    e23: Fraction  # bound of |e23| on Z∞ [rad/s]
    alpha: Fraction
    min_pivot: Fraction
    mu: Fraction

    def certificate(self) -> HeadingCertificate:
        """The elements a certificate file holds (the bounds are re-derived from them)."""
        return HeadingCertificate(self.Pz, self.alpha, self.mu, self.level)


def heading_stage(problem: RobustProblem, delta_z: Fraction) -> Heading | None:
    """Invariant ellipsoid of the decoupled heading channel at every p3 vertex, proved exactly.

    ż = A_z(p3)z + (0, d_z), A_z = [[0, 1], [−p3(1 + k1,3), −p3(r3 + k2,3)]], |d_z| ≤ δ_z:
    −[[A_zᵀP_z + P_zA_z + αP_z, P_z e2 δ_z], [·, −μ]] ≻ 0 at each vertex and ρ_z = μ/α; V_z then
    decays to [0, ρ_z] from any start (the channel is linear).  α and the shape are chosen to
    minimise the e23 extent √(ρ_z (P_z⁻¹)₂₂), which is what the planar stage needs.
    """
    mats = heading_matrices(problem)
    rate = min(-float(np.max(np.linalg.eigvals(np.array(m, dtype=float)).real)) for m in mats)
    best: Heading | None = None
    for fa in (1.8, 1.4, 1.0, 0.6):
        alpha = fa * rate
        prob = _sdp.LmiProblem.empty()
        Pz = prob.matrix(2)
        mu = prob.matrix(1)
        t = prob.matrix(1)
        for m in mats:
            Af = np.array(m, dtype=float)
            U = np.zeros((2, 3))
            U[:, :2] = Af + 0.5 * alpha * np.eye(2)
            U[1, 2] = float(delta_z)
            W = np.zeros((2, 3))
            W[:, :2] = np.eye(2)
            const = np.zeros((3, 3))
            const[:2, :2] = -MARGIN * np.eye(2)
            prob.lmi(const, [(Pz, -U, W), (mu, _unit(3, 2, 0.5), _unit(3, 2))])
        prob.lmi(np.array([[alpha * (1 - 1e-6)]]), [(mu, np.array([[-0.5]]), np.array([[1.0]]))])
        const = np.zeros((3, 3))
        const[1, 2] = const[2, 1] = 1.0
        W = np.zeros((2, 3))
        W[:, :2] = np.eye(2)
        prob.lmi(const, [(Pz, 0.5 * W, W), (t, _unit(3, 2, 0.5), _unit(3, 2))])
        prob.minimise_trace(t, 1.0)
        x = _solve(prob)
        if x is None:
            continue
        P = round_symmetric(prob.value(x, Pz), _ROUND_BITS)
        muq = round_dyadic(float(prob.value(x, mu)[0, 0]) * _MU_BUMP + 1e-12, _ROUND_BITS)
        aq = dyadic_floor(alpha)
        ok, pivot = verify_heading(problem, delta_z, P, aq, muq)
        if ok:
            level = (muq / aq) * (1 + Fraction(1, 10**6))
            inv = P.inv()
            e13 = sqrt_upper(level * to_fraction(inv[0, 0]))
            e23 = sqrt_upper(level * to_fraction(inv[1, 1]))
            if best is None or e23 < best.e23:
                best = Heading(P, level, e13, e23, aq, pivot, muq)
    return best


def _stage2_cascade(
    problem: RobustProblem,
    delta: tuple[Fraction, Fraction],
    alpha: float,
    heading: Heading,
    scale: Fraction,
) -> tuple[Decrease, Fraction, Fraction, Fraction] | str:
    """The planar steady state given z ∈ Z∞ (S-procedure term τ(ρ_z′ − V_z), module docstring).

    V̇ + α(V − ρ2) + τ(ρ_z′ − V_z) + Σμ(1 − ‖d̃‖²) ≤ 0 for all e, d, with ρ2 = (Σμ + τρ_z′)/α:
    once z ∈ Z∞ (|e23| ≤ b2 = the heading bound, which is what the pieces assume), V̇ ≤ −α(V − ρ2)
    for every e, so V → [0, ρ2] from anywhere.  Returns (cert, ρ2, t_xy, pivot) or why not.
    """
    # d_z drives ė23, a state of this V too: its column stays (only Z∞ bounds e23 here).
    E = e_columns(delta, scale)
    prob = _sdp.LmiProblem.empty()
    P = prob.matrix(6)
    mus = [prob.matrix(1) for _ in sorted({g for _, _, g in E})]
    tau = prob.matrix(1)
    # P_z in ẽ = e/σ coordinates: σ²·P_z on (e13, e23), embedded.
    s2 = float(scale) ** 2
    Pz = float_matrix(heading.Pz) * s2
    try:
        L2 = np.linalg.cholesky(Pz)
    except np.linalg.LinAlgError:
        # σ²P_z can underflow in floats when σ is tiny (its exact matrix is positive definite).
        return "the heading set's matrix is not positive definite in floats"
    L6 = np.zeros((6, 2))
    L6[2, :] = L2[0, :]
    L6[5, :] = L2[1, :]
    pieces = problem.pieces(heading.e23)
    lams = _add_decrease(prob, P, mus, pieces, alpha, E, float(problem.coupling), (tau, L6))
    prob.lmi(np.zeros((1, 1)), [(tau, np.array([[0.5]]), np.array([[1.0]]))])
    rho_z = float(heading.level)
    prob.lmi(
        np.array([[alpha * (1 - 1e-6)]]),
        [(m, np.array([[-0.5]]), np.array([[1.0]])) for m in mus]
        + [(tau, np.array([[-0.5 * rho_z]]), np.array([[1.0]]))],
    )
    t = _planar_extent(prob, P)
    prob.minimise_trace(t, 1.0)
    x = _solve(prob)
    if x is None:
        return "the planar steady-state LMI has no solution"
    base = _round_decrease(prob, x, P, mus, lams, alpha, E, heading.e23)
    tau_q = round_dyadic(max(float(prob.value(x, tau)[0, 0]), 0.0), _ROUND_BITS)
    emb = embed_heading(heading.Pz, scale)
    cert = Decrease(base.P, base.alpha, base.mu, base.lam, base.E, base.b, tau_q, emb)
    ok, why, pivot = verify_decrease(problem, cert)
    if not ok:
        return f"exact re-verification failed: {why}"
    rho2 = (sum(cert.mu, Fraction(0)) + tau_q * heading.level) / cert.alpha
    Pinv = cert.P.inv()
    sub = fmpq_mat(2, 2, [Pinv[0, 0], Pinv[0, 1], Pinv[1, 0], Pinv[1, 1]])
    t_xy = lambda_max_upper(sub)
    if t_xy is None:
        return "the position bound could not be proved"
    return cert, rho2, rho2 * t_xy, pivot


def ultimate_bound(
    problem: RobustProblem, delta: tuple[Fraction, Fraction], rate: float
) -> tuple[_Ultimate | None, str, int]:
    """The two stages (module docstring): the best proved bound, or the reason; and solves."""
    spec = problem.spec
    solves = 0
    e0 = spec.initial_error()
    outer: tuple[fmpq_mat, Fraction] | None = None
    region_cert: Decrease | None = None
    b1: Fraction | None = None
    min_pivot: Fraction | None = None
    if e0 is not None and float(np.linalg.norm(e0)) > 0:
        box0 = spec.initial_error_enclosure()
        assert box0 is not None
        found = None
        for fb in _STAGE1_B:
            b = Fraction(fb * Fraction(abs(float(e0[5]))) + Fraction(1, 100)).limit_denominator(
                1 << 30
            )
            for fa in _STAGE1_RATES:
                solves += 1
                found = _stage1(problem, delta, e0, box0, fa * rate, b)
                if found is not None:
                    b1 = b
                    break
            if found is not None:
                break
        if found is None:
            return None, "no invariant region holds the initial error (stage 1)", solves
        outer = (found[0].P, found[1])
        region_cert = found[0]
        min_pivot = found[2]
    if delta[0] == 0 and delta[1] == 0:
        # No disturbance: every trajectory from Ω1 converges to 0 (stage 1 with ρ1 = 0).
        if outer is None:
            return None, "no disturbance and no initial state: the nominal analyses apply", solves
        return (
            _Ultimate(
                Fraction(0),
                Fraction(0),
                b1,
                Fraction(0),
                Fraction(0),
                Fraction(0),
                outer[0],
                outer[0],
                Fraction(1),
                min_pivot or Fraction(0),
                region_cert,
            ),
            "",
            solves,
        )
    scale = max(delta)
    best: _Ultimate | None = None
    why = "no steady-state certificate"
    if delta[1] > 0 and heading_decoupled(spec):
        # The cascade (heading channel first) needs no region: it is global (module docstring).
        heading = heading_stage(problem, delta[1])
        solves += 4
        if heading is None:
            return None, "no invariant ellipsoid of the heading channel", solves
        for fa in _CASCADE_RATES:
            solves += 1
            cres = _stage2_cascade(problem, delta, fa * rate, heading, scale)
            if isinstance(cres, str):
                why = cres
                continue
            cert, rho2, t_xy, pivot = cres
            pos = scale * sqrt_upper(t_xy)
            if best is None or pos < best.position:
                mp = min(pivot, heading.min_pivot)
                if min_pivot is not None:
                    mp = min(mp, min_pivot)
                best = _Ultimate(
                    pos,
                    heading.e13,
                    b1,
                    heading.e23,
                    outer[1] if outer else None,
                    rho2,
                    outer[0] if outer else None,
                    cert.P,
                    scale,
                    mp,
                    region_cert,
                    cert,
                    heading.certificate(),
                )
        return (best, "", solves) if best is not None else (None, why, solves)
    b_start = Fraction(1, 1000)
    if outer is not None:
        # The e23 extent of {V1 ≤ ρ1} is √(ρ1 (Q⁻¹)₆₆): Ω2 must reach past it.
        Q, rho1 = outer
        ext = math.sqrt(float(rho1) * float(inverse_diagonal_entry(Q, 5)))
        b_start = max(b_start, Fraction(2 * ext).limit_denominator(1 << 30))
    for fa in _STAGE2_RATES:
        b, c2_guess = b_start, 1.0
        for _ in range(_STAGE2_TRIES):
            solves += 1
            res = _stage2(problem, delta, fa * rate, b, scale, outer, c2_guess)
            if isinstance(res, str):
                why = res
                if res.startswith("needs c2 ≥ "):
                    c2_guess = 1.01 * float(res.split("≥ ")[1])
                else:
                    # Infeasible or unproved: a wider e23 interval makes the region easier to
                    # fit, the vertex conditions harder; double it.
                    b = 2 * b
                continue
            cert, c2, t_xy, t_z, pivot = res
            pos = scale * sqrt_upper(t_xy)
            head = scale * sqrt_upper(t_z)
            if best is None or pos < best.position:
                mp = pivot if min_pivot is None else min(min_pivot, pivot)
                best = _Ultimate(
                    pos,
                    head,
                    b1,
                    b,
                    outer[1] if outer else None,
                    c2,
                    outer[0] if outer else None,
                    cert.P,
                    scale,
                    mp,
                    region_cert,
                    cert,
                )
            break
    if best is None:
        return None, why, solves
    return best, "", solves
