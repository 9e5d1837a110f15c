"""The cascade fast path of the periodic search: the reduced (x, y) problem and the assembly.

When no gain couples the (x, y) rows to the φ row, the search solves the periodic LMI of the
4-dimensional (x, y) system, takes a constant Lyapunov matrix P_φ of the φ system and assembles
P(t) = diag(P_xy(t), p·P_φ) with scalars large enough to dominate the cross terms
(docs/methods/periodic.md#cascade).  The assembled certificate is proved with the general
conditions: the fast path only makes the search cheap.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from omnicert.analyses.periodic.conditions import MARGIN, _chord_matrices
from omnicert.analyses.periodic.seeds import a_lin_float
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.proofs.periodic import ChordData

__all__ = ["PHI", "XY"]

#: The planar errors (e11, e12, e21, e22) and the heading errors (e13, e23): indices of e.
XY = (0, 1, 3, 4)
PHI = (2, 5)


def _embed(indices: Sequence[int]) -> np.ndarray:
    """E (len(indices)×6) with Eᵀ X E placing X at the given indices of a 6×6 matrix."""
    E = np.zeros((len(indices), 6))
    for a, i in enumerate(indices):
        E[a, i] = 1.0
    return E


@dataclass(frozen=True, slots=True)
class _ReducedSolution:
    alpha: float
    P: np.ndarray  # (N, 4, 4)
    Y: np.ndarray  # (N, 4, 4)
    solve_seconds: float


@dataclass(frozen=True, slots=True)
class _ReducedProblem:
    """The periodic LMI of the (x, y) subsystem on one grid, with its data, for every rate α.

    Its structure is compiled once per grid size (:func:`omnicert.numeric.sdp.reduced_periodic`);
    α is a parameter of it, so a bisection on one grid sets α and solves again.
    """

    problem: _sdp.PeriodicLmi

    def solve(self, alpha: float) -> tuple[_ReducedSolution | None, str, float]:
        """Solve at rate α [1/s]; (solution or None, solver status, solver seconds)."""
        out = self.problem.solve(alpha)
        if out.P is None or out.Y is None:
            return None, out.status, out.solve_seconds
        return (
            _ReducedSolution(alpha, out.P, out.Y, out.solve_seconds),
            out.status,
            out.solve_seconds,
        )


def _reduced_problem(
    spec: Spec,
    chord: ChordData,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
    trace_weight: float = 1.0,
) -> _ReducedProblem:
    """The periodic LMI of the (x, y) subsystem (cascade path), for Clarabel.

    ``speeds`` adds the decrease conditions at other speed factors s (chord data of the
    reference run s times faster), with the same P_k and Y scaled by s: see
    :func:`search_speed_margin` for why both ends of a speed interval cover it.  The objective
    is ``trace_weight``·(mean of tr P_k): a small weight leaves a feasibility problem that
    interior-point iterations settle quickly, where the conditions barely hold (the speed
    margin's at large factors), while P ⪰ I keeps the scale.  Per interval, speed, end and
    sign of the yaw remainder (±(δ3 + b)) one vertex matrix A_r.
    """
    n = chord.n
    ix = np.ix_(XY, XY)
    A3 = a_lin_float(spec)[1][2][ix]
    ends = [
        (factor, c, _chord_matrices(spec, c)[:, ix[0], ix[1]])
        for factor, c in ((1.0, chord), *speeds)
    ]
    A_pts = ends[0][2]
    Ar, inv_h, y_weight = [], [], []
    for factor, c, A_c in ends:
        for k in range(n):
            r3 = float(c.remainders[k][2]) + b
            for end in (0, 1):
                for sign in (-1.0, 1.0):
                    Ar.append(A_c[k + end] + sign * r3 * A3)
                    inv_h.append(float(c.inv_h[k]))
                    y_weight.append(0.25 * factor)
    dA = A_pts[1:] - A_pts[:-1]
    problem = _sdp.reduced_periodic(
        dA, np.array(Ar), np.array(inv_h), np.array(y_weight), trace_weight, MARGIN
    )
    return _ReducedProblem(problem)


def _solve_reduced(
    spec: Spec,
    chord: ChordData,
    alpha: float,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
    trace_weight: float = 1.0,
) -> tuple[_ReducedSolution | None, str, float]:
    """The periodic LMI of the (x, y) subsystem at one rate α (:func:`_reduced_problem`)."""
    return _reduced_problem(spec, chord, b, speeds, trace_weight).solve(alpha)


def _phi_lyapunov(spec: Spec, alpha: float) -> np.ndarray | None:
    """A constant P_φ ≻ 0 with A_φᵀP_φ + P_φA_φ + 2αP_φ ≺ 0 (Lyapunov equation), or None."""
    from scipy.linalg import solve_continuous_lyapunov

    A = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
    shifted = A + alpha * np.eye(2)
    if np.max(np.linalg.eigvals(shifted).real) >= 0:
        return None
    P: np.ndarray = np.asarray(solve_continuous_lyapunov(shifted.T, -np.eye(2)), dtype=float)
    out: np.ndarray = 0.5 * (P + P.T)
    return out


def _assemble(
    spec: Spec,
    chord: ChordData,
    sol: _ReducedSolution,
    P_phi: np.ndarray,
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
) -> tuple[list[np.ndarray], list[np.ndarray]] | None:
    """Full P_k = diag(P_xy, p·P_φ), Y_k = diag(Y_xy, q·I) with p, q from Schur complements.

    ``speeds`` adds speed factors s with their chord data (of the reference run s times
    faster): at speed s the same P_k certify with Y scaled by s (:func:`search_speed_margin`),
    and p must dominate the cross terms there too.  q needs no such care: at speed s both Y and
    F2 scale by s.
    """
    n = chord.n
    Exy, Ephi = _embed(XY), _embed(PHI)
    A0, basis = a_lin_float(spec)
    P_xy = [Exy.T @ sol.P[k] @ Exy for k in range(n)]
    Y_xy = [Exy.T @ sol.Y[k] @ Exy for k in range(n)]
    Pphi6 = Ephi.T @ P_phi @ Ephi
    Iphi6 = Ephi.T @ Ephi
    xy, ph = list(XY), list(PHI)
    A_pts = _chord_matrices(spec, chord)
    # q: Y + F2 ≻ 0 with the φ block qI dominating the cross terms of F2.
    q = 0.0
    for k in range(n):
        dP = P_xy[(k + 1) % n] - P_xy[k]
        dA = A_pts[k + 1] - A_pts[k]
        F2 = dA.T @ dP + dP @ dA
        Z = (Y_xy[k] + F2)[np.ix_(xy, xy)]
        S = F2[np.ix_(xy, ph)]
        try:
            need = np.linalg.eigvalsh(S.T @ np.linalg.solve(Z, S) - F2[np.ix_(ph, ph)])[-1]
        except np.linalg.LinAlgError:
            return None
        q = max(q, float(need))
    q = 4.0 * q + 1e-6
    Y_full = [Y_xy[k] + q * Iphi6 for k in range(n)]
    W = -(A0[np.ix_(ph, ph)].T @ P_phi + P_phi @ A0[np.ix_(ph, ph)] + 2 * sol.alpha * P_phi)
    if np.linalg.eigvalsh(W)[0] <= 0:
        return None
    W_isqrt = np.linalg.inv(np.linalg.cholesky(W))
    p = 0.0
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    for factor, c in ((1.0, chord), *speeds):
        A_c = A_pts if c is chord else _chord_matrices(spec, c)
        for k in range(n):
            dP = P_xy[(k + 1) % n] - P_xy[k]
            delta = [float(x) for x in c.remainders[k]]
            r3 = delta[2] + b
            inv_h = float(c.inv_h[k])
            # The 8 vertices of the remainder box at once, shape (8, 6, 6).
            Ls = np.tensordot(signs * np.array([delta[0], delta[1], r3]), basis, axes=1)
            for end, Pe in ((0, P_xy[k]), (1, P_xy[(k + 1) % n])):
                Ar = A_c[k + end] + Ls
                # M = M0 + p·M1 must be ≻ 0; M1 = embed(W), its xy block is zero.
                M0 = -(
                    inv_h * dP
                    + np.transpose(Ar, (0, 2, 1)) @ Pe
                    + Pe @ Ar
                    + 2 * sol.alpha * Pe
                    + 0.25 * factor * Y_full[k]
                )
                Mxy = M0[:, xy][:, :, xy]
                H = M0[:, xy][:, :, ph]
                if np.linalg.eigvalsh(Mxy)[:, 0].min() <= 0:
                    return None
                need_mat = np.transpose(H, (0, 2, 1)) @ np.linalg.solve(Mxy, H)
                need_mat = need_mat - M0[:, ph][:, :, ph]
                need = np.linalg.eigvalsh(W_isqrt @ need_mat @ W_isqrt.T)[:, -1].max()
                p = max(p, float(need))
    p = 4.0 * p + 1.0
    return [P_xy[k] + p * Pphi6 for k in range(n)], Y_full


def _tightness(
    spec: Spec, chord: ChordData, sol: _ReducedSolution, target: float, b: float
) -> list[bool]:
    """Intervals whose reduced conditions, with this solution, fail at the rate ``target``."""
    n = chord.n
    ix = np.ix_(XY, XY)
    A_pts = _chord_matrices(spec, chord)[:, ix[0], ix[1]]
    A3 = a_lin_float(spec)[1][2][ix]
    out = []
    for k in range(n):
        k1 = (k + 1) % n
        dP = sol.P[k1] - sol.P[k]
        inv_h = float(chord.inv_h[k])
        r3 = float(chord.remainders[k][2]) + b
        worst = -math.inf
        for end, Pe in ((0, sol.P[k]), (1, sol.P[k1])):
            for sign in (-1.0, 1.0):
                Ar = A_pts[k + end] + sign * r3 * A3
                G = inv_h * dP + Ar.T @ Pe + Pe @ Ar + 2 * target * Pe + 0.25 * sol.Y[k]
                worst = max(worst, float(np.linalg.eigvalsh(G)[-1]))
        out.append(worst > -MARGIN)
    return out
