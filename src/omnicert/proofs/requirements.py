"""What a proved claim must also show to meet a spec: every requirement the spec declares.

A certificate's exact proof establishes a claim (a rate on a region, at some speed factors,
perhaps with a torque bound).  The claim meets the spec only when it covers everything the spec
declares (``docs/verdicts.md``): the declared trajectory itself (speed factor 1), a rate α > 0
and ≥ ``requirements.min_decay_rate``, a region Ω holding the initial error when
``initial_state`` is declared, and a proved torque bound within ``limits.wheel_torque`` when a
limit is declared.  A requirement the claim does not prove is unmet, not assumed.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from omnicert.spec import Spec

__all__ = ["ProvedClaim", "missing_torque_bound", "unmet_requirements"]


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
        Whether e0 ∈ Ω was proved (False without an initial state or a region).
    torque_bound
        A proved bound on every |τ_i| over Ω [N m], or None when none was proved.
    """

    decay_rate: Fraction
    factors: tuple[Fraction, ...]
    region_level: Fraction | None
    initial_error_inside: bool
    torque_bound: Fraction | None


def unmet_requirements(spec: Spec, claim: ProvedClaim) -> list[str]:
    """Every requirement of the spec that the proved claim does not meet (empty: all met)."""
    out: list[str] = []
    if not claim.factors or not min(claim.factors) <= 1 <= max(claim.factors):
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
            "initial error"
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
    return out


def missing_torque_bound(spec: Spec) -> str:
    """The reason for a claim without a torque bound against a spec that declares a limit."""
    assert spec.limits is not None
    return (
        f"the spec declares limits.wheel_torque = {float(spec.limits.wheel_torque):g} N m; the "
        "certificate proves no torque bound"
    )
