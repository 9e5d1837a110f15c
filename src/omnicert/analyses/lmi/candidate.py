"""The structured candidate P tried before the solve at the required rate, without a solver.

P is block diagonal in the yaw errors (a 2×2 Lyapunov solution) and the planar errors (their
energy function with a small cross term); a few fixed weights are tried in a fixed order and
the first that passes the float test is proved exactly like a solver's solution
(docs/methods/common-lmi.md#at-the-requirement).  It depends on the spec alone.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np

from omnicert.analyses.lmi.search import _INSIDE_SLACK, _errors, _Found, _Search
from omnicert.numeric import sdp as _sdp

__all__: list[str] = []


#: The heading and yaw-rate errors (e13, e23) and the planar errors (e11, e12, e21, e22):
#: blocks of e (0-based indices); with diagonal gains the planar errors never drive the yaw
#: errors (paper eq. 29; :mod:`omnicert.core.error_dynamics`).
_YAW = (2, 5)
_PLANAR = (0, 1, 3, 4)
#: The candidates (ε, p, μ) of :func:`_lyapunov_candidate`, in the order they are tried:
#: heading weights ε, cross terms p of the planar energy function, planar scales μ.
_CANDIDATES = tuple(itertools.product((1e-2, 1e-3), (1e-2, 3e-2, 3e-3), (1e-3, 1e-4, 1e-2)))
#: What the float test of a candidate asks before its exact proof: every decrease matrix
#: below −10⁻⁹·λmax(P), every disc's whitened S-procedure value below 1 − 10⁻⁶.
_CANDIDATE_MARGIN = 1e-9
_CANDIDATE_DISC_MARGIN = 1e-6
#: The log₁₀ grid of the disc multiplier λ around its scale, and its refinement.
_LAMBDA_GRID = np.linspace(-6.0, 6.0, 49)
_LAMBDA_REFINE = np.linspace(-0.25, 0.25, 21)


def _lyap2(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The symmetric 2×2 P of AᵀP + PA = −Q (A Hurwitz): three linear equations in P's entries.

    With P = [[x, y], [y, z]] the entries (1,1), (1,2) and (2,2) of AᵀP + PA are
    2(a11x + a21y), a12x + (a11 + a22)y + a21z and 2(a12y + a22z).
    """
    (a11, a12), (a21, a22) = A
    M = np.array([[2 * a11, 2 * a21, 0.0], [a12, a11 + a22, a21], [0.0, 2 * a12, 2 * a22]])
    x, y, z = np.linalg.solve(M, -np.array([Q[0, 0], 0.5 * (Q[0, 1] + Q[1, 0]), Q[1, 1]]))
    return np.array([[x, y], [y, z]])


def _disc_multiplier(L: np.ndarray, PB: np.ndarray, r2: float) -> tuple[float, float]:
    """(λ, value) minimising the whitened S-procedure value of one disc piece.

    The disc condition T + λr²ê6ê6ᵀ + λ⁻¹PBBᵀP ≺ 0 (the Schur complement of the 8×8 LMI of
    :mod:`omnicert.numeric.sdp`) holds when, with LLᵀ ⪯ −T, u = L⁻¹ê6·r and H = L⁻¹PB,
    λuuᵀ + λ⁻¹HHᵀ ≺ I, i.e. λmax of the 3×3 Gram matrix [[λ|u|², uᵀH], [Hᵀu, λ⁻¹HᵀH]] (the
    value) is below 1.  It is convex in λ; λ is found on a log grid, then refined.
    """
    e6 = np.zeros(6)
    e6[5] = math.sqrt(r2)
    u = np.linalg.solve(L, e6)
    H = np.linalg.solve(L, PB)
    uu, uH, HH = float(u @ u), u @ H, H.T @ H
    best_log = 0.5 * math.log10(max(float(np.trace(HH)), 1e-300) / max(uu, 1e-300))
    best = math.inf
    for offsets in (_LAMBDA_GRID, _LAMBDA_REFINE):
        logs = best_log + offsets
        lam = 10.0**logs
        G = np.empty((logs.size, 3, 3))
        G[:, 0, 0] = lam * uu
        G[:, 0, 1:] = uH
        G[:, 1:, 0] = uH
        G[:, 1:, 1:] = HH[None] / lam[:, None, None]
        values = np.linalg.eigvalsh(G)[:, -1]
        k = int(np.argmin(values))
        best_log, best = float(logs[k]), float(values[k])
    return 10.0**best_log, best


def _lyapunov_candidate(
    search: _Search, factors: tuple[Fraction, ...], b: Fraction, alpha: float
) -> _Found | None:
    """A region certificate at rate α and interval b from a structured P, without a solve.

    None when no candidate passes the float test (the caller then solves).

    P is block diagonal in the yaw errors (e13, e23) and the planar errors (paper eq. 29;
    :mod:`omnicert.core.error_dynamics`; with diagonal gains the planar errors do not drive the yaw
    errors, and the yaw errors drive the planar ones only through s and e23):

    - the yaw block solves the 2×2 Lyapunov equation (A_y + αI)ᵀP_y + P_y(A_y + αI) = −Q,
      Q = diag(ε, 1), A_y the yaw block of A at the centre of S: weighting e23 keeps the
      region thin in e23 (the region must hold e0 within |e23| ≤ b);
    - the planar block is μ·(P_y)₂₂·[[K̃ + pC̃, pI], [pI, I]] with K̃ = D⁻¹(I + K1) and
      C̃ = D⁻¹(R + K2) on (x, y): the energy function of the planar errors plus a small cross
      term p; the yaw-rate term of A is skew in the planar velocities, so the energy
      function's derivative does not depend on s3 and holds over the whole interval s3 ± b;
      μ small makes the coupling of e23 into the planar accelerations a small perturbation of
      the yaw block's decrease.

    The candidates (:data:`_CANDIDATES`) are tried in a fixed order; the first that holds every
    initial error inside Ω ⊂ {|e23| ≤ b} and passes the float test of every piece (decrease
    matrices; the discs' S-procedure with λ from :func:`_disc_multiplier`) is returned, scaled
    to max e0ᵀPe0 = 1 − 2·slack.  It is only a candidate: :func:`_prove` proves it exactly like
    a solver's solution.  Everything here depends on the spec alone
    (docs/methods/common-lmi.md#at-the-requirement).
    """
    errors = _errors(search.spec, factors)
    if not errors:
        return None
    centre = search.pieces(factors, Fraction(0))
    A_c = np.concatenate([centre.points, centre.discs]).mean(axis=0)
    if np.any(A_c[np.ix_(_YAW, _PLANAR)]):
        return None  # gains that couple the planar errors into the yaw errors
    yaw, planar = np.ix_(_YAW, _YAW), np.ix_(_PLANAR, _PLANAR)
    A_y = A_c[yaw] + alpha * np.eye(2)
    if np.max(np.linalg.eigvals(A_y).real) >= 0:
        return None
    K = -A_c[3:5, 0:2]
    C = -A_c[3:5, 3:5]
    K, C = 0.5 * (K + K.T), 0.5 * (C + C.T)
    pieces = search.pieces(factors, b)
    limit = float(b) ** 2 * (1.0 - 4.0 * _INSIDE_SLACK)
    E = np.array(errors)
    E_y, E_z = E[:, list(_YAW)], E[:, list(_PLANAR)]
    eye2 = np.eye(2)
    yaw_blocks: dict[float, tuple[np.ndarray, np.ndarray, float] | None] = {}
    planar_blocks: dict[float, tuple[np.ndarray, np.ndarray] | None] = {}
    for eps, p, mu in _CANDIDATES:
        if eps not in yaw_blocks:
            P_y = _lyap2(A_y, np.diag([eps, 1.0]))
            det = P_y[0, 0] * P_y[1, 1] - P_y[0, 1] ** 2
            # (P⁻¹)₆₆ of the block diagonal P is the yaw block's own, P_y,11/det.
            ok_y = P_y[0, 0] > 0 and det > 0
            yaw_blocks[eps] = (
                (P_y, np.einsum("ni,ij,nj->n", E_y, P_y, E_y), P_y[0, 0] / det) if ok_y else None
            )
        if p not in planar_blocks:
            P_z = np.block([[K + p * C, p * eye2], [p * eye2, eye2]])
            ok_z = np.linalg.eigvalsh(P_z)[0] > 0
            planar_blocks[p] = (P_z, np.einsum("ni,ij,nj->n", E_z, P_z, E_z)) if ok_z else None
        yb, zb = yaw_blocks[eps], planar_blocks[p]
        if yb is None or zb is None:
            continue
        P_y, q_y, pinv66 = yb
        scale_z = mu * P_y[1, 1]
        value = float(np.max(q_y + scale_z * zb[1]))
        if value * pinv66 >= limit:
            continue
        P = np.zeros((6, 6))
        P[yaw] = P_y
        P[planar] = scale_z * zb[0]
        P *= (1.0 - 2.0 * _INSIDE_SLACK) / value
        lams = _candidate_test(pieces, P, alpha)
        if lams is not None:
            return _Found(alpha, b, P, lams, 1.0)
    return None


def _candidate_test(pieces: _sdp.Pieces, P: np.ndarray, alpha: float) -> np.ndarray | None:
    """The float test of a candidate P on every piece: the discs' multipliers, or None."""
    margin = _CANDIDATE_MARGIN * float(np.linalg.eigvalsh(P)[-1])
    if pieces.points.shape[0]:
        T = np.swapaxes(pieces.points, -1, -2) @ P + P @ pieces.points + 2.0 * alpha * P
        if np.max(np.linalg.eigvalsh(T)[:, -1]) >= -margin:
            return None
    lams = []
    shift = margin * np.eye(6)
    PB = P @ pieces.coupling
    for A, r2 in zip(pieces.discs, pieces.radii2, strict=True):
        T = A.T @ P + P @ A + 2.0 * alpha * P
        try:
            L = np.linalg.cholesky(-T - shift)  # −T ⪰ margin·I, and LLᵀ ⪯ −T
        except np.linalg.LinAlgError:
            return None
        lam, value = _disc_multiplier(L, PB, float(r2))
        if not value < 1.0 - _CANDIDATE_DISC_MARGIN:
            return None
        lams.append(lam)
    return np.array(lams)
