"""The similarity e = T z under which the LMIs are solved (docs/methods/common-lmi.md#scale).

A light robot has a small inertia D, so the rows D⁻¹(…) of the error matrix A(s) are large
(entries of about 10³, a yaw-rate row much larger than the planar ones): the decrease matrices
AᵀP + PA then have entries far above the solver's tolerance times the margin, and an "optimal"
answer near the edge of feasibility fails its exact proof.  A diagonal similarity
T = diag(t_1, …, t_6) changes none of the eigenvalues but balances the rows against the
columns: T⁻¹AT has the entries A_ij·t_j/t_i.  T is the balancing of LAPACK's ``gebal`` (row
and column norms of ΣᵢT⁻¹|Aᵢ|T made nearly equal), whose entries are powers of two, divided by
the largest so that t_i ≤ 1.  So every transformation below is exact in binary floating point,
and P = T⁻ᵀP_zT⁻¹ is the dyadic rational the exact proof meets.

In z the decrease condition of V = zᵀP_z z is (T⁻¹AT)ᵀP_z + P_z(T⁻¹AT) + 2αP_z ⪯ −mI, which is
Tᵀ(AᵀP + PA + 2αP)T ⪯ −mI with P_z = TᵀPT: a congruence, so every condition proved in z holds
in e and the exact proof runs on P in the original coordinates.  The other data move with it:

- a disc's S-procedure (:mod:`omnicert.numeric.sdp`): A(c) + BΔC with C = ê6ᵀ becomes
  T⁻¹A(c)T + (T⁻¹B)Δ(t6·ê6ᵀ), so B_z = T⁻¹B and r_z² = t6²r², with the same multiplier λ (the
  8×8 matrix is congruent by diag(T, I));
- Ω ⊂ {|e23| ≤ b}: (P⁻¹)₆₆ = t6²(P_z⁻¹)₆₆, so b_z = b/t6;
- an initial error e0 is z0 = T⁻¹e0 (e0ᵀPe0 = z0ᵀP_z z0);
- the torque S-procedure's S M (3×6) becomes S M T (S M P⁻¹ Mᵀ S = S M T P_z⁻¹ Tᵀ Mᵀ S).

The margin mI in z is mT⁻ᵀT⁻¹ ⪰ mI in e (t_i ≤ 1): never less than the unscaled problem's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Similarity", "balancing"]

#: The largest ratio t_max/t_min kept: P = T⁻ᵀP_zT⁻¹ then has entries at most 2⁴⁰ times
#: P_z's (κ = 10⁶ times that is still far inside the doubles, and the rationals stay short).
_MAX_SPREAD = 2.0**20
#: The balancing is used only when it shrinks the largest off-diagonal entry of the matrices
#: by more than this factor: a problem that is balanced already is solved as it is (the margin
#: mT⁻ᵀT⁻¹ of the balanced coordinates is larger than mI in some directions, which costs a
#: little at the edge of feasibility: 2.7 % of the paper case's speed margin, whose balancing
#: only halves its largest entry).  A light robot's matrices shrink by 10 to 14 times.
_WORTH = 4.0


@dataclass(frozen=True, slots=True)
class Similarity:
    """e = T z with T = diag(t), t powers of two in (0, 1] (module docstring)."""

    t: np.ndarray

    @classmethod
    def identity(cls, n: int = 6) -> Similarity:
        """T = I."""
        return cls(np.ones(n))

    def matrices(self, A: np.ndarray) -> np.ndarray:
        """T⁻¹AT for a stack of matrices (…, n, n)."""
        out: np.ndarray = A * self.t[None, :] / self.t[:, None]
        return out

    def inputs(self, B: np.ndarray) -> np.ndarray:
        """T⁻¹B for a matrix that maps into the state (n, k)."""
        out: np.ndarray = B / self.t[:, None]
        return out

    def outputs(self, C: np.ndarray) -> np.ndarray:
        """C T for a matrix that reads the state (k, n)."""
        out: np.ndarray = C * self.t[None, :]
        return out

    def states(self, errors: Sequence[np.ndarray]) -> list[np.ndarray]:
        """The states T⁻¹e of the states e given."""
        return [np.asarray(e, dtype=float) / self.t for e in errors]

    def lyapunov_back(self, P_z: np.ndarray) -> np.ndarray:
        """P = T⁻ᵀP_zT⁻¹: the Lyapunov matrix of e (exact in floats)."""
        out: np.ndarray = P_z / self.t[:, None] / self.t[None, :]
        return out

    def lyapunov_to(self, P: np.ndarray) -> np.ndarray:
        """P_z = TᵀPT."""
        out: np.ndarray = P * self.t[:, None] * self.t[None, :]
        return out

    def condition(self, A: np.ndarray) -> float:
        """Largest 2-norm condition number of the stack T⁻¹AT (for measurements)."""
        return float(max(np.linalg.cond(M) for M in self.matrices(np.asarray(A))))


def balancing(mats: np.ndarray) -> Similarity:
    """The power-of-two balancing of a stack of matrices (…, n, n), normalised to max t = 1.

    The balancing of Σ|A_i| (LAPACK ``gebal`` without permutations, through
    :func:`scipy.linalg.matrix_balance`), a function of the matrices alone, or T = I when it
    would not shrink the largest off-diagonal entry by more than :data:`_WORTH`.  Non-finite
    data (never from a valid spec) or a failing balance give T = I too.
    """
    from scipy.linalg import matrix_balance

    mats = np.asarray(mats, dtype=float)
    n = mats.shape[-1]
    M = np.abs(mats).reshape(-1, n, n).sum(axis=0)
    if not np.all(np.isfinite(M)):
        return Similarity.identity(n)
    try:
        _, (scale, _) = matrix_balance(M, permute=False, separate=True)
    except (ValueError, np.linalg.LinAlgError):
        return Similarity.identity(n)
    scale = np.asarray(scale, dtype=float)
    if scale.shape != (n,) or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
        return Similarity.identity(n)
    # Powers of two already (gebal's radix); rounding the logarithm makes it explicit.
    logs = np.round(np.log2(scale))
    logs = np.maximum(logs - logs.max(), -np.log2(_MAX_SPREAD))
    T = Similarity(np.exp2(logs))
    off = ~np.eye(n, dtype=bool)
    before = float(np.abs(mats[..., off]).max())
    after = float(np.abs(T.matrices(mats)[..., off]).max())
    if not after * _WORTH < before:
        return Similarity.identity(n)
    return T
