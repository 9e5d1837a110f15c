"""Periodic regions Ω(t) = {eᵀP(t)e ≤ c} holding a declared initial error, proved exactly.

On the cascade path the φ system's best ellipse through e0 bounds e23 and the assembly keeps
Ω(t) inside that bound (:func:`search_region_rate`); on the 6-dimensional path seeds sampled on
the local certificate's grid give the level and the e23 bound directly
(:func:`search_seeded_region`).  The conditions are those of
docs/methods/periodic.md#interval-condition with the e23 interval ±b.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from fractions import Fraction

import numpy as np

from omnicert.analyses.periodic.cascade import (
    PHI,
    XY,
    _assemble,
    _embed,
    _ReducedSolution,
    _solve_reduced,
)
from omnicert.analyses.periodic.conditions import MARGIN, _interval_rates
from omnicert.analyses.periodic.proof import _ROUND_BITS, _prove_assembled
from omnicert.analyses.periodic.seeded import SEED_FRACTION
from omnicert.analyses.periodic.seeds import FloquetSeed, LyapunovSeed, floquet_seed, lyapunov_seed
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import float_matrix, round_symmetric
from omnicert.proofs.periodic import ChordData, PeriodicCertificate, chord_data

__all__ = ["search_region_rate", "search_seeded_region"]


def _phi_region(spec: Spec, alpha: float, e0_phi: np.ndarray) -> tuple[np.ndarray, float] | None:
    """P_φ at rate α whose ellipse through e0_φ reaches least far in e23, and that reach b_φ.

    The φ error (e13, e23) is autonomous on the cascade path, so |e23(t)| ≤ b_φ =
    √(e0_φᵀP_φe0_φ · (P_φ⁻¹)₂₂) for all t: minimise e0_φᵀP e0_φ subject to (P⁻¹)₂₂ ≤ 1 (a Schur
    complement) and A_φᵀP + PA_φ + 2αP ⪯ −mI, a 2×2 SDP.
    """
    A = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
    pr = _sdp.LmiProblem.empty()
    X = pr.matrix(2)
    I2 = np.eye(2)
    E3 = np.hstack([I2, np.zeros((2, 1))])  # embeds X in the top-left of a 3×3 block
    corner = np.zeros((3, 3))
    corner[2, 2] = 1.0
    corner[1, 2] = corner[2, 1] = 1.0  # [[P, ê2], [ê2ᵀ, 1]] ⪰ 0
    pr.lmi(corner, [(X, 0.5 * E3, E3)])
    pr.lmi(-MARGIN * I2, [(X, -(A + alpha * I2), I2)])
    e = np.asarray(e0_phi, dtype=float)
    if float(np.linalg.norm(e)) > 0:
        pr.minimise_inner(X, np.outer(e, e))
    else:
        pr.minimise_trace(X, 1.0)
    _, x, _ = pr.solve()
    if x is None:
        return None
    P = pr.value(x, X)
    reach = float(np.sqrt(max(e @ P @ e, 0.0) * np.linalg.inv(P)[1, 1]))
    return P, reach


def _assemble_region(
    spec: Spec,
    chord: ChordData,
    sol: _ReducedSolution,
    P_phi: np.ndarray,
    b: float,
    e0: np.ndarray,
) -> tuple[list[np.ndarray], list[np.ndarray], float] | None:
    """The cascade assembly (:func:`_assemble`) with a region.

    p is also made large enough that Ω(t) stays in |e23| ≤ b; returns (P_k, Y_k, c) with
    c = e0ᵀP(t0)e0.
    """
    asm = _assemble(spec, chord, sol, P_phi, b)
    if asm is None:
        return None
    P_full, Y_full = asm
    Ephi = _embed(PHI)
    Pphi6 = Ephi.T @ P_phi @ Ephi
    e_xy, e_phi = e0[list(XY)], e0[list(PHI)]
    xy_part = float(e_xy @ sol.P[0] @ e_xy)
    phi_part = float(e_phi @ P_phi @ e_phi)
    inv22 = float(np.linalg.inv(P_phi)[1, 1])
    # c·(P(t)⁻¹)₆₆ = (xy/p + φ)·(P_φ⁻¹)₂₂ ≤ b²  ⇐  p ≥ xy·(P_φ⁻¹)₂₂ / (b² − φ·(P_φ⁻¹)₂₂).
    room = b * b - phi_part * inv22
    if room <= 0:
        return None
    p_old = float(np.max(np.diag(P_full[0])[list(PHI)] / np.diag(P_phi)))
    p_need = 1.5 * xy_part * inv22 / room
    if p_need > p_old:
        P_full = [M + (p_need - p_old) * Pphi6 for M in P_full]
    p = max(p_old, p_need)
    c = (xy_part + p * phi_part) * (1.0 + 1e-9)
    return P_full, Y_full, c


def search_region_rate(
    spec: Spec, phases: Sequence[Fraction], upper: float
) -> tuple[PeriodicCertificate | None, str]:
    """The largest rate (≤ ``upper``) of a periodic certificate whose Ω(t0) holds e0.

    Cascade path: for a rate α, b is the reach in e23 of the φ system's best ellipse through
    e0 (:func:`_phi_region`) plus 1 %, the (x, y) problem is solved with the yaw-rate interval
    widened by ±b, and the assembly makes Ω(t) lie in |e23| ≤ b.  α is bisected on the local
    grid's phases; the best is proved exactly (backing off when the proof fails).  Its work is
    fixed: 8 bisection steps and at most 3 back-offs.
    """
    e0 = spec.initial_error()
    if e0 is None or not spec.gains.phi_decoupled:
        return None, "regions are searched on the cascade path with a declared initial state"
    chord = chord_data(spec.trajectory, phases)
    e_phi = e0[list(PHI)]

    def attempt(alpha: float) -> tuple[list[np.ndarray], list[np.ndarray], float, float] | None:
        phi = _phi_region(spec, alpha, e_phi)
        if phi is None:
            return None
        P_phi, reach = phi
        b = max(reach * 1.01, 1e-6)
        sol, _, _ = _solve_reduced(spec, chord, alpha, b)
        if sol is None:
            return None
        asm = _assemble_region(spec, chord, sol, P_phi, b, e0)
        return None if asm is None else (asm[0], asm[1], asm[2], b)

    lo, hi = 0.0, upper
    best: tuple[float, tuple[list[np.ndarray], list[np.ndarray], float, float]] | None = None
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        got = attempt(mid)
        if got is not None:
            lo, best = mid, (mid, got)
        else:
            hi = mid
    if best is None:
        return None, "no periodic region holds the initial error"
    failure = ""
    for scale in (1.0, 0.95, 0.9, 0.8):
        alpha = best[0] * scale
        got = best[1] if scale == 1.0 else attempt(alpha)
        if got is None:
            continue
        P_full, Y_full, c, b = got
        level = Fraction(c).limit_denominator(1 << 40) * Fraction(1 + 10**-9)
        cert = _prove_assembled(
            spec, chord, P_full, Y_full, alpha, Fraction(b).limit_denominator(1 << 30), level
        )
        if isinstance(cert, PeriodicCertificate):
            return cert, ""
        failure = cert
    return None, f"exact verification of the periodic region failed: {failure}"


def search_seeded_region(
    spec: Spec, local: PeriodicCertificate, upper: float, *, floquet: bool = False
) -> tuple[PeriodicCertificate | None, str]:
    """A periodic region Ω(t) holding the declared initial error on the 6-D path, proved.

    For a seed P(t) (:func:`lyapunov_seed`) sampled on the local certificate's grid, the level
    is c = e0ᵀP(t0)e0 (the initial error on Ω(t0)'s boundary) and the e23 bound the least b with
    c·(P_k⁻¹)₆₆ ≤ b² at every grid point (Ω(t) ⊂ |e23| ≤ b); the rate is the one the float
    conditions give with the e23 interval ±b.  The Lyapunov seeds at 0.96, 0.8, 0.6, 0.4 and
    0.2 of the Floquet rate ``upper`` are tried (a lower seed rate gives a better conditioned
    P(t), hence a smaller b); on a grid of the Floquet seed (``floquet``: the grid equidistributes
    that seed's needs, not theirs) the Floquet seeds with the weights for 0.7, 0.5, 0.3 and 0.1 of
    ``upper`` instead (the e23 interval, not the grid, bounds the region's rate, and the lower
    targets weight the fast modes less: measured on full symmetric gains on a lemniscate from a
    start 1 mm and 0.001 rad off, 0.49, 0.55, 0.58 and 0.57 λ, where the Lyapunov seeds reach
    0.28 λ on that grid).  The best is proved exactly.  Its work is fixed: four or five seeds on
    one grid.
    """
    e0 = spec.initial_error()
    if e0 is None:
        return None, "no initial state is declared"
    chord = local.chord
    best: tuple[float, list[np.ndarray], list[np.ndarray], Fraction, Fraction] | None = None

    def seeds() -> Iterator[LyapunovSeed | FloquetSeed | None]:
        if floquet:
            for frac in (0.7, 0.5, 0.3, 0.1):
                yield floquet_seed(spec, frac * upper)
        else:
            for frac in (SEED_FRACTION, 0.8, 0.6, 0.4, 0.2):
                yield lyapunov_seed(spec, frac * upper)

    for seed in seeds():
        if seed is None:
            continue
        P = [seed.at(float(th)) for th in chord.phases[:-1]]
        # The rounded P(t0) the proof will see, so that the level holds e0 exactly.
        P0q = float_matrix(round_symmetric(P[0], _ROUND_BITS))
        level = Fraction(float(e0 @ P0q @ e0) * (1 + 1e-6) + 1e-300)
        worst = max(float(np.linalg.inv(M)[5, 5]) for M in P)
        b = Fraction(math.sqrt(float(level) * worst) * (1 + 1e-6)).limit_denominator(1 << 40)
        if b * b < level * Fraction(worst):
            b = b * Fraction(1 + 10**-6)
        rates, Y = _interval_rates(spec, chord, P, float(b))
        alpha = min(rates)
        if alpha > 0 and (best is None or alpha > best[0]):
            best = (alpha, P, Y, b, level)
    if best is None:
        return None, "no seeded region holding the initial error decays"
    alpha, P, Y, b, level = best
    failure = ""
    for back in (1e-6, 1e-3, 1e-2):
        cert = _prove_assembled(spec, chord, P, Y, alpha * (1 - back), b, level)
        if isinstance(cert, PeriodicCertificate):
            return cert, ""
        failure = cert
    return None, f"exact verification of the seeded region failed: {failure}"
