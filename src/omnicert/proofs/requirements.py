"""What a proved claim must also show to meet a spec: every requirement the spec declares.

A certificate's exact proof establishes a claim (a rate on a region, at some speed factors,
perhaps with a torque bound).  The claim meets the spec only when it covers everything the spec
declares (docs/verdicts.md#certified): a rate α > 0 and ≥ ``requirements.min_decay_rate``, a
region Ω holding the initial error when ``initial_state`` is declared, a proved torque bound
within ``limits.wheel_torque`` when a limit is declared, and Ω holding the ball of
``requirements.min_region`` when one is declared.  The main claim must also cover the declared
trajectory itself (speed factor 1).  A speed margin's claim must meet the same requirements at
every factor it covers (docs/verdicts.md#speed-margin), and, with a ``plant:`` box, cover the
box, which no nominal proof does.  A requirement the claim does not prove is unmet, not assumed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol

from flint import fmpq_mat

from omnicert.core.spec import Spec
from omnicert.numeric.numbers import to_fraction
from omnicert.proofs.strength import ball_inside

__all__ = [
    "ProvedCertificate",
    "ProvedClaim",
    "claim_of",
    "min_region_held",
    "missing_torque_bound",
    "unmet_requirements",
]


@dataclass(frozen=True, slots=True)
class ProvedClaim:
    """The facts an exact proof has established (nothing here is taken from a file unproved).

    Attributes
    ----------
    decay_rate
        α [1/s]: V decreases at least at 2α.
    factors
        The speed factors covered: every factor in [min, max].
    region_level
        c of Ω (None: a local claim).
    initial_error_inside
        Whether e0 ∈ Ω was proved at every covered factor (False without an initial state or
        a region).
    torque_bound
        A proved bound on every |τ_i| over Ω at every covered factor [N m], or None when none
        was proved.
    min_region_held
        Whether Ω was proved to hold the ball ‖e1‖ ≤ ``requirements.min_region`` (e2 = 0)
        (False when the spec declares none, or nothing was proved).
    """

    decay_rate: Fraction
    factors: tuple[Fraction, ...]
    region_level: Fraction | None
    initial_error_inside: bool
    torque_bound: Fraction | None
    min_region_held: bool = False


class ProvedCertificate(Protocol):
    """What :func:`claim_of` reads of a proved certificate (common P or periodic P(t))."""

    @property
    def alpha(self) -> Fraction:
        """α [1/s]."""
        ...

    @property
    def factors(self) -> tuple[Fraction, ...]:
        """The speed factors covered."""
        ...

    @property
    def level(self) -> Fraction | None:
        """The level c of Ω (None: local)."""
        ...

    @property
    def initial_error_inside(self) -> bool | None:
        """Whether e0 ∈ Ω was proved."""
        ...

    @property
    def torque_bound(self) -> Fraction | None:
        """The proved torque bound [N m]."""
        ...


def claim_of(spec: Spec, cert: ProvedCertificate, P: Sequence[fmpq_mat]) -> ProvedClaim:
    """What a proved certificate establishes, its region given by the matrices ``P`` of Ω."""
    return ProvedClaim(
        cert.alpha,
        cert.factors,
        cert.level,
        bool(cert.initial_error_inside),
        cert.torque_bound,
        min_region_held(spec, P, cert.level),
    )


def unmet_requirements(spec: Spec, claim: ProvedClaim, *, speed_margin: bool = False) -> list[str]:
    """Every requirement of the spec that the proved claim does not meet (empty: all met).

    ``speed_margin``: the claim is a speed margin's, [1, K] or [0, K]
    (docs/verdicts.md#speed-margin): it need not cover the declared speed when K < 1, and it
    must cover a declared ``plant:`` box.
    """
    out: list[str] = []
    if not claim.factors:
        out.append("claim.speed_factors: no speed factor is covered")
    elif not speed_margin and not min(claim.factors) <= 1 <= max(claim.factors):
        out.append(
            "claim.speed_factors: the covered speed factors do not include 1, the declared "
            "trajectory itself"
        )
    alpha = claim.decay_rate
    if alpha <= 0:
        out.append(f"claim.decay_rate: the rate {float(alpha):.6g} 1/s is not positive")
    elif alpha < spec.requirements.min_decay_rate:
        out.append(
            f"claim.decay_rate: the rate {float(alpha):.6g} 1/s is below "
            f"requirements.min_decay_rate = {float(spec.requirements.min_decay_rate):g} 1/s"
        )
    if spec.initial_state is not None and not claim.initial_error_inside:
        out.append(
            "the spec declares initial_state; the certificate proves no region Ω holding the "
            "initial error" + (" at every covered speed factor" if speed_margin else "")
        )
    if spec.limits is not None:
        limit = spec.limits.wheel_torque
        if claim.torque_bound is None:
            out.append(missing_torque_bound(spec))
        elif claim.torque_bound > limit:
            out.append(
                f"claim.torque_bound: the proved bound {float(claim.torque_bound):.6g} N m "
                f"exceeds limits.wheel_torque = {float(limit):g} N m"
            )
    radius = spec.requirements.min_region
    if radius is not None and not claim.min_region_held:
        out.append(
            f"the spec declares requirements.min_region = {float(radius):g} m; the certificate "
            "proves no region Ω holding that ball of position errors"
        )
    if speed_margin and spec.plant is not None:
        out.append(
            "the spec declares a plant: box; a nominal proof covers the model's robot only, "
            "not every robot of the box"
        )
    return out


def missing_torque_bound(spec: Spec) -> str:
    """The reason for a claim without a torque bound against a spec that declares a limit."""
    assert spec.limits is not None
    return (
        f"the spec declares limits.wheel_torque = {float(spec.limits.wheel_torque):g} N m; the "
        "certificate proves no torque bound"
    )


def min_region_held(spec: Spec, P: Sequence[fmpq_mat], level: Fraction | None) -> bool:
    """Whether every Ω = {eᵀP_k e ≤ c} holds the ball of ``requirements.min_region``, exactly.

    False when the spec declares none or the claim is local.  For a periodic P(t), piecewise
    linear between the P_k, the grid points suffice: the ball lies in Ω(t) iff
    r²·λmax(P(t)₁₁) ≤ c, and λmax is convex, so its largest value on an interval is at an end.
    """
    radius = spec.requirements.min_region
    if radius is None or level is None:
        return False
    return all(
        ball_inside([[to_fraction(M[i, j]) for j in range(3)] for i in range(3)], level, radius)
        for M in P
    )
