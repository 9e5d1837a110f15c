"""The exact proof of a common-P certificate: V = eᵀPe decreases on every piece of S ⊕ [−b, b]ê3.

The error dynamics of (29) are ė = A(x2*(t) + e23·ê3)e with A affine in its argument
(:mod:`omnicert.core.error_dynamics`; the factorisation of the nonlinear term is in
``docs/methods/common-lmi.md``).  Let S be a bounded set that provably holds every x2*(t)
(:mod:`omnicert.proofs.velocity_set`) and let |e23| ≤ b on the region.  For a polytope S with
vertices {v_i}, the argument lies in the polytope S ⊕ [−b, b]ê3 whose vertices are v_i ± b ê3,
and A(x2* + e23 ê3) is a convex combination of the vertex matrices; the decrease condition is
affine in A, so

    A(s)ᵀP + PA(s) + 2αP ≺ 0   at every vertex s

implies it along every trajectory that stays in |e23| ≤ b.  For a disc S (planar speed ≤ r at a
fixed yaw rate) the condition on the whole disc follows from one 8×8 S-procedure matrix with a
multiplier λ > 0 (:mod:`omnicert.numeric.sdp`).  On Ω = {eᵀPe ≤ c} with c·(P⁻¹)₆₆ ≤ b²,
|e23| ≤ b holds, so V decreases on Ω, Ω is invariant and ‖e(t)‖ ≤ √(λmax/λmin)·e^(−αt)‖e(0)‖.
Running the trajectory k times faster multiplies x2* by k; the pieces of kS for the end factors
cover every factor between them, since every condition is affine in s.

Every matrix is rebuilt here from the spec's exact decimals (never from solver floats) and every
inequality is proved by exact LDLᵀ (:func:`omnicert.numeric.exact.prove_positive_definite`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import arb, fmpq, fmpq_mat

from omnicert.core.error_dynamics import error_matrix_exact, per_robot_and_gains
from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.spec import Spec
from omnicert.numeric.display import Summarised, decimal, numbers, quantity
from omnicert.numeric.exact import (
    float_matrix,
    inverse_diagonal_entry,
    prove_positive_definite,
    rational_matrix,
)
from omnicert.numeric.numbers import arb_bounds, arb_from_fraction, to_fmpq
from omnicert.proofs.velocity_set import VelocitySet

__all__ = [
    "CommonCertificate",
    "Verification",
    "exact_error_matrix",
    "quad_upper",
    "verify_common",
]


@dataclass(frozen=True, slots=True, repr=False)
class CommonCertificate(Summarised):
    """A common-P certificate, every number exact.

    Its repr is one line of decimals (rate, region, factors, torque bound), never P's entries.

    Attributes
    ----------
    P
        The Lyapunov matrix (exact rationals).
    multipliers
        λ of each disc piece, in the order of :meth:`VelocitySet.pieces` (exact, > 0).
    alpha
        The certified rate [1/s].
    e23_bound
        b: Ω lies in |e23| ≤ b [rad/s] (0 for the local certificate).
    level
        c: Ω = {eᵀPe ≤ c} (None for the local certificate).
    factors
        Speed factors the pieces cover, e.g. (1,), (1, k) or (0, k).
    velocities
        S.
    min_pivot
        The smallest exact LDLᵀ pivot over P and every piece's condition.
    initial_error_inside
        Proved e0ᵀPe0 ≤ c for every initial error of the factors; None without one.
    torque_bound
        Certified bound on each |τ_i| over Ω [N m], or None.
    """

    P: fmpq_mat
    multipliers: tuple[Fraction, ...]
    alpha: Fraction
    e23_bound: Fraction
    level: Fraction | None
    factors: tuple[Fraction, ...]
    velocities: VelocitySet
    min_pivot: Fraction
    initial_error_inside: bool | None
    torque_bound: Fraction | None = None

    _repr_keys = ("alpha", "level", "factors", "torque_bound")

    def P_float(self) -> np.ndarray:
        """P as floats."""
        return float_matrix(self.P)

    def _summary(self) -> list[tuple[str, str]]:
        return [
            ("alpha", quantity(self.alpha, "1/s")),
            ("level", "local" if self.level is None else decimal(self.level)),
            ("e23_bound", quantity(self.e23_bound, "rad/s")),
            ("factors", numbers(self.factors)),
            ("velocities", self.velocities.describe()),
            ("P", f"{self.P.nrows()}×{self.P.ncols()} exact rationals"),
            ("multipliers", f"{len(self.multipliers)}"),
            ("min_pivot", decimal(self.min_pivot)),
            ("initial_error_inside", str(self.initial_error_inside)),
            ("torque_bound", quantity(self.torque_bound, "N m")),
        ]


@dataclass(frozen=True, slots=True)
class Verification:
    """Outcome of :func:`verify_common`: ok, or the first failing condition."""

    ok: bool
    reason: str
    min_pivot: Fraction | None = None


def quad_upper(P: fmpq_mat, box: Sequence[tuple[Fraction, Fraction]]) -> Fraction:
    """Rigorous upper bound of eᵀPe over a box of rational intervals (ball arithmetic)."""
    balls = [arb_from_fraction(lo).union(arb_from_fraction(hi)) for lo, hi in box]
    total = arb(0)
    n = P.nrows()
    for i in range(n):
        for j in range(n):
            total += arb(P[i, j]) * balls[i] * balls[j]
    return arb_bounds(total)[1]


def _coupling_exact(spec: Spec) -> fmpq_mat:
    """B = (a/d1)[ê5, −ê4] of the disc S-procedure (:mod:`omnicert.numeric.sdp`), exact."""
    g = spec.robot.a / spec.robot.d1
    B = fmpq_mat(6, 2)
    B[4, 0] = to_fmpq(g)
    B[3, 1] = to_fmpq(-g)
    return B


@per_robot_and_gains
def _exact_parts(robot: RobotParameters, gains: Gains) -> tuple[fmpq_mat, fmpq]:
    """(A(0), a/d1) of the error dynamics, exact, once per robot and gains (pure values)."""
    A0 = rational_matrix(error_matrix_exact(robot, gains, (Fraction(0),) * 3))
    return A0, to_fmpq(robot.a / robot.d1)


def exact_error_matrix(robot: RobotParameters, gains: Gains, s: Sequence[Fraction]) -> fmpq_mat:
    """A(s) exactly, equal to :func:`~omnicert.core.error_dynamics.error_matrix_exact` entrywise.

    A is affine in s and s enters only through G(s) (paper eq. 29, docs/methods/common-lmi.md):
    A(s) = A(0) + (a/d1)·(−s3 at (4, 5), s3 at (5, 4), −s2 at (4, 6), s1 at (5, 6)) in 1-based
    indices, so the spec's rationals are converted once per robot and gains, not per piece.
    """
    A0, g = _exact_parts(robot, gains)
    s1, s2, s3 = (to_fmpq(Fraction(x)) for x in s)
    A = fmpq_mat(A0)
    A[3, 4] = A0[3, 4] - g * s3
    A[4, 3] = A0[4, 3] + g * s3
    A[3, 5] = A0[3, 5] - g * s2
    A[4, 5] = A0[4, 5] + g * s1
    return A


def _fmt(s: Sequence[Fraction]) -> str:
    return "(" + ", ".join(f"{float(x):.6g}" for x in s) + ")"


def verify_common(
    spec: Spec,
    P: fmpq_mat,
    multipliers: Sequence[Fraction],
    alpha: Fraction,
    velocities: VelocitySet,
    factors: Sequence[Fraction],
    e23_bound: Fraction,
    level: Fraction | None,
) -> Verification:
    """Prove a common-P certificate in exact arithmetic, from the spec's decimals.

    Checks that P is symmetric and P ≻ 0; that −(A(s)ᵀP + PA(s) + 2αP) ≻ 0 at every point
    piece and that the disc pieces' 8×8 S-procedure matrices are negative definite with λ > 0
    (:mod:`omnicert.numeric.sdp`), every A rebuilt exactly (never from solver floats); if a
    level c is given, that c·(P⁻¹)₆₆ ≤ b² (Ω inside the e23 interval) and, when the spec declares
    an initial state, that e0ᵀPe0 ≤ c for the initial error at every factor (π and the
    reference's trigonometric values by rigorous enclosures).  That S is bounded and holds the
    reference is proved by :func:`omnicert.proofs.velocity_set.verify_velocity_set`.
    """
    if P.nrows() != 6 or P.ncols() != 6:
        return Verification(False, "P: not a 6×6 matrix")
    for i in range(6):
        for j in range(i + 1, 6):
            if P[i, j] != P[j, i]:
                return Verification(False, "P: not symmetric")
    proof = prove_positive_definite(P)
    if not proof.positive_definite:
        return Verification(False, f"P: not positive definite (pivot {proof.failing_index})")
    min_pivot = proof.min_pivot
    a2 = to_fmpq(2 * alpha)
    points, discs = velocities.pieces(factors, e23_bound)
    if len(multipliers) != len(discs):
        return Verification(
            False, f"multipliers: {len(multipliers)} given for {len(discs)} disc pieces"
        )
    for s in points:
        A = exact_error_matrix(spec.robot, spec.gains, s)
        pr = prove_positive_definite(-(A.transpose() * P + P * A + a2 * P))
        if not pr.positive_definite:
            return Verification(
                False,
                f"P, claim.decay_rate: the decrease condition at rate {float(alpha):.6g} 1/s "
                f"fails at the vertex piece s = {_fmt(s)}",
            )
        min_pivot = min(min_pivot, pr.min_pivot)
    if discs:
        B = _coupling_exact(spec)
        PB = P * B
    for j, ((centre, radius), lam) in enumerate(zip(discs, multipliers, strict=True)):
        if lam <= 0:
            return Verification(False, f"multipliers[{j}]: the disc multiplier λ is not positive")
        A = exact_error_matrix(spec.robot, spec.gains, centre)
        top = A.transpose() * P + P * A + a2 * P
        top[5, 5] += to_fmpq(lam * radius * radius)
        block = fmpq_mat(8, 8)
        for i in range(6):
            for k in range(6):
                block[i, k] = -top[i, k]
            for k in range(2):
                block[i, 6 + k] = -PB[i, k]
                block[6 + k, i] = -PB[i, k]
        block[6, 6] = block[7, 7] = to_fmpq(lam)
        pr = prove_positive_definite(block)
        if not pr.positive_definite:
            return Verification(
                False,
                f"P, multipliers[{j}], claim.decay_rate: the S-procedure decrease condition "
                f"fails on the disc piece of radius {float(radius):.6g} at s = {_fmt(centre)}",
            )
        min_pivot = min(min_pivot, pr.min_pivot)
    if level is not None:
        pinv66 = inverse_diagonal_entry(P, 5)
        if level * pinv66 > e23_bound**2:
            return Verification(
                False,
                "claim.region_level, claim.e23_bound: Ω = {eᵀPe ≤ c} is not inside the e23 "
                "interval |e23| ≤ b (c·(P⁻¹)₆₆ > b²)",
            )
        for factor in factors:
            box = spec.initial_error_enclosure(factor)
            if box is not None and quad_upper(P, box) > level:
                return Verification(
                    False,
                    f"claim.initial_error_inside: the initial error at speed factor "
                    f"{float(factor):g} "
                    "is not inside Ω",
                )
    return Verification(True, "", min_pivot)
