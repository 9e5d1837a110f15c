"""A certified bound on the wheel torques of law (29) over a periodic region Ω(t).

A periodic certificate (:mod:`omnicert.proofs.periodic`) proves that the error stays in
Ω(t) = {eᵀP(t)e ≤ c} with P(t) piecewise linear on a grid of the period's phase.  The wheel
torques of (29) are τ = B⁻¹(φ)[ff(t) − M e] with M = [I + K1, R + K2]
(docs/paper-errata.md#controller-29), and for one row u of B⁻¹(φ)

    max over Ω(t) of |u·M e| = √c · √(uᵀ M P(t)⁻¹ Mᵀ u).

Between two grid points P(θ) = (1 − θ)P_k + θP_{k+1} with θ ∈ [0, 1].  The matrix inverse is
operator convex on positive definite matrices, (θP_{k+1} + (1 − θ)P_k)⁻¹ ⪯ θP_{k+1}⁻¹ +
(1 − θ)P_k⁻¹, so for every direction u

    uᵀ M P(θ)⁻¹ Mᵀ u ≤ (1 − θ)·uᵀ M P_k⁻¹ Mᵀ u + θ·uᵀ M P_{k+1}⁻¹ Mᵀ u ≤ max over the two ends:

the feedback torque over Ω(t), for every t, is at most its largest value over the grid points'
ellipsoids (docs/methods/periodic.md#torque-bound).  Each grid point's bound is the one of the
common certificate (:func:`omnicert.proofs.torque_bound.certified_torque_bound`: uniform in the
heading, with the rigorous feed-forward enclosure of the reference), so the periodic bound is
their maximum, every one computed exactly and by ball arithmetic.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from flint import fmpq_mat

from omnicert.core.spec import Spec
from omnicert.proofs.torque_bound import certified_torque_bound, feedforward_sup

__all__ = ["periodic_torque_bound"]


def periodic_torque_bound(
    spec: Spec,
    P: Sequence[fmpq_mat],
    level: Fraction | None,
    factor: Fraction = Fraction(1),
    feedforward: tuple[Fraction, Fraction] | None = None,
) -> Fraction:
    """Rigorous bound of every |τ_i| while the error stays in Ω(t) = {eᵀP(t)e ≤ c} [N m].

    Parameters
    ----------
    spec
        The case (robot, gains, reference).
    P
        P_k at the grid points k = 0..N−1 (P(θ_N) = P(θ_0)), exact; each must be ≻ 0 (the
        certificate's proof shows it) for the bound to mean anything.
    level
        c of Ω(t); None for a local certificate (c → 0: the torques are the feed-forward's).
    factor
        The speed factor k the reference runs at (the feed-forward scales with k²).
    feedforward
        :func:`omnicert.proofs.torque_bound.feedforward_sup` of the spec, when already computed.

    Returns
    -------
    Fraction
        The maximum over the grid points of the common bound (module docstring) [N m].
    """
    if not P:
        raise ValueError("a periodic certificate has at least one grid point")
    ff = feedforward if feedforward is not None else feedforward_sup(spec)
    c = level if level is not None else Fraction(0)
    return max(certified_torque_bound(spec, Pk, c, factor, ff) for Pk in P)
