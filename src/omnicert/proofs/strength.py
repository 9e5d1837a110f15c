"""How strong a certificate is: the ``weak`` qualifiers and the ``min_region`` requirement.

A sound certificate may prove something too small to use: a decay rate of 10⁻⁶ 1/s (a time
constant of eleven days), or a region Ω so thin that no real initial error lies in it.  Such a
certificate stays a certificate (a qualifier informs, it never turns a proof into a refutation:
docs/verdicts.md#qualifiers), but every place that shows it says so:

- ``weak: rate α = … 1/s < 0.001 1/s`` when the certified rate is below :data:`WEAK_RATE`;
- ``weak: region |e23| ≤ … rad/s`` when Ω's yaw-rate interval is below :data:`WEAK_E23`;
- ``weak: region holds ‖e1‖ ≤ … m only`` when the largest ball of position errors (e2 = 0)
  inside Ω has a radius below :data:`WEAK_E1_RADIUS`.

A user who needs a usable region states it: ``requirements.min_region`` [m] is the radius of
the ball of position errors e1 (with e2 = 0) that Ω must hold, proved exactly by
:func:`ball_inside` (docs/input.md#requirements).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from flint import fmpq, fmpq_mat

from omnicert.numeric.exact import prove_positive_definite

__all__ = ["WEAK_E1_RADIUS", "WEAK_E23", "WEAK_RATE", "ball_inside", "qualifiers"]

#: Below this certified rate [1/s] a certificate is weak: its time constant exceeds 1000 s,
#: longer than any run of a mobile robot it is meant to cover.
WEAK_RATE = 1e-3
#: Below this yaw-rate interval [rad/s] a region is weak: 0.06 °/s is below the noise of a
#: wheel-odometry yaw rate, so no measured initial error can be shown to lie inside.
WEAK_E23 = 1e-3
#: Below this radius of position errors [m] a region is weak: 1 mm is below the tracking
#: accuracy of an omnidirectional base.
WEAK_E1_RADIUS = 1e-3


def ball_inside(quadratic: Sequence[Sequence[Any]], level: Fraction, radius: Fraction) -> bool:
    """Whether {‖e1‖ ≤ radius} ⊂ {e1ᵀ Q e1 ≤ level}, proved exactly.

    Equivalent to radius²·λmax(Q) ≤ level, i.e. level·I − radius²·Q ⪰ 0; proved as the strict
    level·I − radius²·Q ≻ 0 by exact LDLᵀ (a ball exactly on the boundary is reported as not
    inside: the conservative answer).

    Parameters
    ----------
    quadratic
        Q, the 3×3 block of Ω's quadratic form on e1 (with e2 = 0), exact rationals.
    level
        The level of Ω.
    radius
        The ball's radius [m].
    """
    r2 = fmpq(radius.numerator, radius.denominator) ** 2
    c = fmpq(level.numerator, level.denominator)
    rows = [
        [
            (c if i == j else fmpq(0))
            - r2 * fmpq(Fraction(quadratic[i][j]).numerator, Fraction(quadratic[i][j]).denominator)
            for j in range(3)
        ]
        for i in range(3)
    ]
    return prove_positive_definite(fmpq_mat(rows)).positive_definite


def qualifiers(
    *,
    decay_rate: float | None = None,
    proved_rate: float | None = None,
    e23_bound: float | None = None,
    region_e1_radius: float | None = None,
) -> tuple[str, ...]:
    """The ``weak: …`` qualifiers of a certified claim (the module docstring).

    Parameters
    ----------
    decay_rate
        The certified rate [1/s]; without it, ``proved_rate`` [1/s] (the solve at the
        requirement) is the claim's.
    e23_bound
        b of Ω ⊂ {|e23| ≤ b} [rad/s].
    region_e1_radius
        The radius of the largest ball of e1 (e2 = 0) inside Ω [m].
    """
    out = []
    rate = decay_rate if decay_rate is not None else proved_rate
    if rate is not None and rate < WEAK_RATE:
        out.append(f"weak: rate α = {rate:.2g} 1/s < {WEAK_RATE:g} 1/s")
    if e23_bound is not None and 0 < e23_bound < WEAK_E23:
        out.append(f"weak: region |e23| ≤ {e23_bound:.2g} rad/s")
    if region_e1_radius is not None and region_e1_radius < WEAK_E1_RADIUS:
        out.append(f"weak: region holds ‖e1‖ ≤ {region_e1_radius:.2g} m only")
    return tuple(out)
