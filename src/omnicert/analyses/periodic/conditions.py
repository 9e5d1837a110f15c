"""Float twins of the exact periodic conditions: the rates, e23 bounds and speeds they allow.

The conditions are those :func:`omnicert.proofs.periodic.verify_periodic` proves
(docs/methods/periodic.md#interval-condition).  Here they are evaluated in floats, interval by
interval, to steer the searches: the largest rate at which they hold with given P_k (and the
least slack Y_k they allow), whether they hold at a rate, and, from one generalised eigenvalue
per condition, the largest e23 bound b and speed factor K at which they hold
(docs/methods/periodic.md#search-economy).  A float estimate proves nothing: only the exact
proof counts.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from omnicert.analyses.periodic.seeds import a_lin_float
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.proofs.periodic import ChordData

__all__ = ["MARGIN"]


#: Margin m of every LMI of the search, in the units of P (P ⪰ I): 10⁴× the solver's
#: tolerance so that rounded solutions stay strictly feasible; it costs < 1e-5 1/s of rate.
MARGIN = 1e-5


def _chord_matrices(spec: Spec, chord: ChordData) -> np.ndarray:
    """A(ṽ_k) at the chord points k = 0..N (ṽ_N = ṽ_0) in floats, shape (N + 1, 6, 6)."""
    pts = np.array([[float(x) for x in chord.point(k)] for k in range(chord.n + 1)])
    out: np.ndarray = error_matrix(spec.robot, spec.gains, pts)
    return out


def _interval_rates(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    b: float,
    speeds: Sequence[tuple[float, ChordData]] = (),
) -> tuple[list[float], list[np.ndarray]]:
    """Per interval, the largest rate whose float decrease conditions hold, and the Y_k used.

    Y_k = (−F2_k)₊ + εI is the least Y with Y ⪰ 0 and Y + F2 ⪰ 0 (ε = 1e-9 tr P_k).  For fixed
    P and Y each condition B + 2αP_e ⪯ −m (:func:`verify_periodic`) holds exactly for α below
    the least generalised eigenvalue of (−B − mI, 2P_e).  ``speeds`` adds speed factors s with
    their chord data: Y is then scaled by s there (:func:`search_speed_margin`).  A float
    estimate: only the exact proof counts.
    """
    n = chord.n
    basis = a_lin_float(spec)[1]
    ends = [(1.0, chord, _chord_matrices(spec, chord))]
    ends += [(f, c, _chord_matrices(spec, c)) for f, c in speeds]
    A_pts = ends[0][2]
    # Every interval at once (stacked 6×6 matrices; the same arithmetic, interval by interval,
    # as a loop over k: identical floats, about 3× faster on 500 intervals).  The Cholesky
    # factors, traces and Frobenius norms stay per matrix, as numpy computes them for one.
    Ps = np.stack([np.asarray(M, dtype=float) for M in P])
    chols = np.stack([np.linalg.inv(np.linalg.cholesky(M)) for M in Ps])
    nxt = (np.arange(n) + 1) % n
    P1 = Ps[nxt]
    dP = P1 - Ps
    dA = A_pts[1 : n + 1] - A_pts[:n]
    F2 = np.swapaxes(dA, 1, 2) @ dP + dP @ dA
    w, V = np.linalg.eigh(F2)
    eps = np.array([1e-9 * float(np.trace(M)) for M in Ps])
    # Y_k = V max(−w, 0) Vᵀ + ε_k I: the least slack (docstring), ε_k = 1e-9 tr P_k.
    negative_part = (V * np.maximum(-w, 0.0)[:, None, :]) @ np.swapaxes(V, 1, 2)
    Y = negative_part + eps[:, None, None] * np.eye(6)
    dP_norm = np.array([float(np.linalg.norm(M)) for M in dP])
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    worst = np.full(n, math.inf)
    for factor, c, A_c in ends:
        d = np.array([[float(x) for x in r] for r in c.remainders])
        d[:, 2] += b
        inv_h = np.array([float(x) for x in c.inv_h])
        # The exact proof's −ε_h‖ΔP‖_F·I for the rational 1/h, and the margin.
        pad_k = np.array([float(x) for x in c.inv_h_err]) * dP_norm + MARGIN
        pad = pad_k[:, None, None] * np.eye(6)
        Ls = np.einsum("ksj,jab->ksab", signs[None, :, :] * d[:, None, :], basis)  # (n, 8, 6, 6)
        LsT = np.swapaxes(Ls, 2, 3)
        for Pe, Li, A_e in ((Ps, chols, A_c[:n]), (P1, chols[nxt], A_c[1 : n + 1])):
            base = (
                inv_h[:, None, None] * dP
                + np.swapaxes(A_e, 1, 2) @ Pe
                + Pe @ A_e
                + 0.25 * factor * Y
            )
            B = base[:, None] + LsT @ Pe[:, None] + Pe[:, None] @ Ls + pad[:, None]
            G = Li[:, None] @ (-B) @ np.swapaxes(Li, 1, 2)[:, None]
            worst = np.minimum(worst, 0.5 * np.linalg.eigvalsh(G)[..., 0].min(axis=1))
    return [float(x) for x in worst], [Y[k] for k in range(n)]


def _float_conditions_hold(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    alpha: float,
    b: float,
) -> bool:
    """Check the decrease conditions of :func:`verify_periodic` at e23 bound b, in floats.

    A fast pre-check (:func:`_conditions_rate`, with the margin); only the exact proof counts.
    """
    try:
        return _conditions_rate(spec, chord, P, Y, b, margin=1e-12) > alpha
    except np.linalg.LinAlgError:  # a P_k that is not positive definite
        return False


def _interval_data(
    chord: ChordData,
    A_pts: np.ndarray,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    k: int,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(P_{k+1} − P_k, the remainders δ of interval k) as floats, for the float pre-checks.

    None when Y_k ⪰ 0 or Y_k + F2 ⪰ 0 fails (F2 = ΔAᵀΔP + ΔPΔA, :func:`verify_periodic`).
    """
    dP = P[(k + 1) % chord.n] - P[k]
    dA = A_pts[k + 1] - A_pts[k]
    if min(np.linalg.eigvalsh(Y[k])[0], np.linalg.eigvalsh(Y[k] + dA.T @ dP + dP @ dA)[0]) <= 0:
        return None
    return dP, np.array([float(x) for x in chord.remainders[k]])


def _conditions_rate(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    b: float,
    margin: float = MARGIN,
) -> float:
    """The largest rate at which the float decrease conditions hold with these P_k and Y_k.

    As :func:`_interval_rates`, with Y given (−inf when Y ⪰ 0 or Y + F2 ⪰ 0 fails) and the
    given margin.  A float pre-check: only the exact proof counts.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    basis = a_lin_float(spec)[1]
    chols = [np.linalg.inv(np.linalg.cholesky(M)) for M in P]
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    worst = math.inf
    for k in range(n):
        k1 = (k + 1) % n
        data = _interval_data(chord, A_pts, P, Y, k)
        if data is None:
            return -math.inf
        dP, d = data
        d[2] += b
        pad = (float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) + margin) * np.eye(6)
        Ls = np.tensordot(signs * d, basis, axes=1)
        for end, Pe, Li in ((0, P[k], chols[k]), (1, P[k1], chols[k1])):
            Ae = A_pts[k + end]
            base = float(chord.inv_h[k]) * dP + Ae.T @ Pe + Pe @ Ae + 0.25 * Y[k] + pad
            B = base + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls
            G = Li @ (-B) @ Li.T
            worst = min(worst, 0.5 * float(np.linalg.eigvalsh(G)[:, 0].min()))
    return worst


#: The sign vertices (±1)³ of the remainder box, one row each.
_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))

#: A matrix pencil of one end of one grid interval: (k, A at the end, P at the end, P_{k+1} −
#: P_k, the interval's remainders) ↦ (N, T), batched over :data:`_SIGNS`.
_Pencil = Callable[
    [int, np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]
]


def _pencil_edge(
    spec: Spec, chord: ChordData, P: Sequence[np.ndarray], Y: Sequence[np.ndarray], pencil: _Pencil
) -> float | None:
    """The largest t ≥ 0 with N − t·T ≻ 0 at every end of every interval (inf if unbounded).

    With N = CCᵀ ≻ 0 the condition holds for t < 1/λ_max(C⁻¹TC⁻ᵀ).  None when a condition
    fails at t = 0 (Y_k ⪰ 0, Y_k + F2 ⪰ 0, or an N not ≻ 0).  A float estimate for
    :func:`_largest_b` and :func:`_largest_speed`: only the exact proof counts.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    best = math.inf
    try:
        for k in range(n):
            k1 = (k + 1) % n
            data = _interval_data(chord, A_pts, P, Y, k)
            if data is None:
                return None
            dP, d = data
            for end, Pe in ((0, P[k]), (1, P[k1])):
                N, T = pencil(k, A_pts[k + end], Pe, dP, d)
                Ci = np.linalg.inv(np.linalg.cholesky(N))  # raises when N is not ≻ 0
                top = np.linalg.eigvalsh(Ci @ T @ np.transpose(Ci, (0, 2, 1)))[:, -1].max()
                if top > 0:
                    best = min(best, 1.0 / float(top))
    except np.linalg.LinAlgError:
        return None
    return best


def _largest_b(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    alpha: float,
    margin: float = 1e-12,
) -> float:
    """The supremum of the e23 bounds b at which the float conditions hold at rate α.

    The e23 interval enters only the yaw remainder, r3 = ±(δ3 + b), so each decrease condition
    of :func:`_conditions_rate` is N − b·T ≻ 0 with N its matrix at b = 0 and T = ±(A_lin(ê3)ᵀP_e
    + P_eA_lin(ê3)): it holds for b < 1/λ_max(C⁻¹TC⁻ᵀ) (N = CCᵀ, :func:`_pencil_edge`).  0 when
    a condition fails at b = 0.  A float estimate: only the exact proof counts.
    """
    basis = a_lin_float(spec)[1]

    def pencil(
        k: int, Ae: np.ndarray, Pe: np.ndarray, dP: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        pad = (float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) + margin) * np.eye(6)
        Ls = np.tensordot(_SIGNS * d, basis, axes=1)
        base = float(chord.inv_h[k]) * dP + Ae.T @ Pe + Pe @ Ae + 0.25 * Y[k] + pad
        N = -(base + 2 * alpha * Pe + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls)
        T3 = basis[2].T @ Pe + Pe @ basis[2]
        return N, _SIGNS[:, 2, None, None] * T3

    edge = _pencil_edge(spec, chord, P, Y, pencil)
    return 0.0 if edge is None else edge


def _largest_speed(
    spec: Spec,
    chord: ChordData,
    P: Sequence[np.ndarray],
    Y: Sequence[np.ndarray],
    b: float,
    alpha: float,
    margin: float = MARGIN,
) -> float:
    """The supremum of the speed factors K ≥ 1 at which the float conditions hold at rate α.

    At speed K (:func:`scale_chord`, Y scaled by K) each decrease condition of
    :func:`_conditions_rate` is Z + K·X ⪯ −(margin) (:func:`search_speed_margin`; the e23
    interval ±b and 2αP_e are in Z): with N = −(Z + X) = CCᵀ ≻ 0 at K = 1 it holds for
    K < 1 + 1/λ_max(C⁻¹XC⁻ᵀ) (:func:`_pencil_edge`).  Y ⪰ 0 and Y + F2 ⪰ 0 do not depend on K.
    1 when a condition fails at K = 1.  A float estimate: only the exact proof counts.
    """
    A0, basis = a_lin_float(spec)

    def pencil(
        k: int, Ae: np.ndarray, Pe: np.ndarray, dP: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        Ls = np.tensordot(_SIGNS * d, basis, axes=1)  # the part of L(r) that scales with K
        Lb = _SIGNS[:, 2, None, None] * (b * basis[2])  # the e23 interval's, which does not
        pad = float(chord.inv_h_err[k]) * float(np.linalg.norm(dP)) * np.eye(6)
        Av = Ae - A0  # A_lin(ṽ): scales with K
        X1 = float(chord.inv_h[k]) * dP + Av.T @ Pe + Pe @ Av + 0.25 * Y[k] + pad
        X = X1 + np.transpose(Ls, (0, 2, 1)) @ Pe + Pe @ Ls
        Z1 = A0.T @ Pe + Pe @ A0 + 2 * alpha * Pe + margin * np.eye(6)
        Z = Z1 + np.transpose(Lb, (0, 2, 1)) @ Pe + Pe @ Lb
        return -(Z + X), X

    edge = _pencil_edge(spec, chord, P, Y, pencil)
    return 1.0 if edge is None else 1.0 + edge
