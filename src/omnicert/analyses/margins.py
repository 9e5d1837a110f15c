"""What a speed margin holds at, and the caps every margin claim must respect.

A speed margin K claims that, for every factor k in [1, K] (or [0, K] when the claim fails at
the declared speed), the analysis' claim holds **with every declared requirement**: the rate
≥ ``requirements.min_decay_rate`` (and > 0), Ω holding the initial error recomputed at k, a
certified torque bound within ``limits.wheel_torque`` at k, Ω holding ``requirements.min_region``
(docs/verdicts.md#speed-margin).  A nominal analysis covers no ``plant:`` box, so with one
declared it reports no margin.

Two of the requirements have a known dependence on k, which gives the largest factor a fixed
certificate can reach without a solve:

- the feed-forward of (29) scales with k² and the feedback over Ω does not, so every certified
  torque bound is k²·F + G with F, G ≥ 0
  (:func:`omnicert.proofs.torque_bound.torque_bound_parts`); the feed-forward alone (G = 0,
  the bound at the reference itself) caps every certificate;
- the initial error e0(k) = (q(0) − q*(0), q̇(0) − k q̇*(0)) is affine in k, so e0(k)ᵀP e0(k) is
  a convex quadratic in k and the factors whose e0(k) lies in Ω = {eᵀPe ≤ c} form an interval.

Every cap here is a float placement on the grid of :func:`omnicert.analyses.records.speed_factor`
followed by the exact test at the grid point (stepping down while it fails): only exact tests
are claims.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction

import numpy as np
from flint import fmpq_mat

from omnicert.analyses.grid import largest_true, step_down
from omnicert.analyses.records import SPEED_GRID, MarginAt, speed_factor
from omnicert.core.spec import Spec
from omnicert.proofs.common import quad_upper
from omnicert.proofs.requirements import ProvedClaim
from omnicert.proofs.torque_bound import certified_torque_bound, feedforward_sup, torque_bound_parts

__all__ = [
    "PLANT_NOT_COVERED",
    "RATE_FLOOR",
    "feedforward_cap",
    "grid_cap",
    "initial_error_cap",
    "margin_at",
    "margin_tag",
    "margin_text",
    "required_rate",
    "torque_cap",
]

#: Smallest rate counted as a rate [1/s]: α ≥ this, so that "α > 0" of docs/verdicts.md#rates is
#: strict.
RATE_FLOOR = 1e-6
#: Bits of the dyadic grid proved rates are rounded to (omnicert.numeric.exact.dyadic_floor).
_RATE_BITS = 40

#: ``speed_margin_reason`` of a nominal analysis when the spec declares a ``plant:`` box.
PLANT_NOT_COVERED = (
    "not searched: the spec declares a plant: box, and this analysis proves the nominal robot "
    "only, so no speed factor carries every requirement (the robust analysis covers the box at "
    "the declared speed)"
)


def required_rate(spec: Spec) -> float:
    """The rate every margin claim is proved at [1/s]: the requirement, rounded up to 2⁻⁴⁰.

    max(``requirements.min_decay_rate``, :data:`RATE_FLOOR`) rounded up to a multiple of 2⁻⁴⁰,
    an exact float, so that the proofs, which claim the dyadic floor of the rate they are
    given, claim a rate at or above the requirement (never a hair below a decimal one).
    """
    need = Fraction(max(spec.requirements.min_decay_rate, Fraction(RATE_FLOOR)))
    scaled = need * (1 << _RATE_BITS)
    return float(Fraction(math.ceil(scaled), 1 << _RATE_BITS))


def grid_cap(fits: Callable[[Fraction], bool], estimate: float, hi: int = SPEED_GRID) -> int:
    """The largest grid index i ≤ ``hi`` with ``fits(speed_factor(i))``, from a float estimate.

    ``estimate`` is the (float) supremum of the factors that fit; the search starts at the grid
    point below it (hi when the estimate reaches it; 0, k = 1, when it is below 1) and steps
    down while the exact ``fits`` fails (at most a few steps: the estimate and the exact test
    differ by rounding), :func:`omnicert.analyses.grid.step_down`.  -1 when even k = 1 does
    not fit.  ``fits`` must be monotone on the grid (true up to some factor, false above it).
    """
    if not estimate >= 1.0:
        i = 0
    elif estimate >= float(speed_factor(hi)):
        i = hi
    else:
        i = largest_true(lambda j: float(speed_factor(j)) < estimate, 0, hi)
    return step_down(lambda j: fits(speed_factor(j)), i, 0)


def torque_cap(spec: Spec, P: list[fmpq_mat], level: Fraction | None, hi: int = SPEED_GRID) -> int:
    """The largest grid index whose certified torque bound over Ω (every P_k) is within the limit.

    ``P`` holds one matrix (a common certificate) or the grid points' P_k (a periodic one,
    :func:`omnicert.proofs.torque.periodic_torque_bound` takes their maximum); ``level`` c of
    Ω, None for a local claim (Ω shrinks to the reference: the feed-forward alone).  ``hi``
    when the spec declares no limit.
    """
    if spec.limits is None:
        return hi
    limit = spec.limits.wheel_torque
    ff = feedforward_sup(spec)
    c = level if level is not None else Fraction(0)
    parts = [torque_bound_parts(spec, M, c, ff) for M in P]
    F = max(f for f, _ in parts)
    G = max(g for _, g in parts)
    if limit < G:
        estimate = 0.0
    elif F == 0:
        estimate = math.inf
    else:
        estimate = math.sqrt(float((limit - G) / F))

    def fits(k: Fraction) -> bool:
        return max(certified_torque_bound(spec, M, c, k, ff) for M in P) <= limit

    return grid_cap(fits, estimate, hi)


def feedforward_cap(spec: Spec, hi: int = SPEED_GRID) -> int:
    """The largest grid index whose feed-forward torque bound alone is within the limit.

    No certificate's torque bound is below the feed-forward's (the feedback part is ≥ 0), so no
    margin claim with a declared limit reaches a factor above this one.
    """
    return torque_cap(spec, [_IDENTITY], None, hi)


def initial_error_cap(spec: Spec, P0: fmpq_mat, level: Fraction, hi: int = SPEED_GRID) -> int:
    """The largest grid index k with e0(k) ∈ Ω = {eᵀP0e ≤ c}, proved by ball arithmetic.

    ``hi`` without an initial state.  e0(k) = e0(1) + (k − 1)d with d = (0, −q̇*(0)), so
    e0(k)ᵀP0e0(k) ≤ c holds between the roots of a convex quadratic in k; its upper root is the
    float estimate.
    """
    if spec.initial_state is None:
        return hi
    e1 = spec.initial_error(1.0)
    e2 = spec.initial_error(2.0)
    assert e1 is not None and e2 is not None
    d = e2 - e1
    Pf = np.array([[float(P0[i, j]) for j in range(6)] for i in range(6)])
    a, b, q1 = float(d @ Pf @ d), float(d @ Pf @ e1), float(e1 @ Pf @ e1)
    c = float(level)
    if a <= 0:
        estimate = math.inf if q1 <= c else 0.0
    else:
        disc = b * b - a * (q1 - c)
        estimate = 1.0 + (-b + math.sqrt(disc)) / a if disc >= 0 else 0.0

    def fits(k: Fraction) -> bool:
        box = spec.initial_error_enclosure(k)
        return box is not None and quad_upper(P0, box) <= level

    return grid_cap(fits, estimate, hi)


_IDENTITY = fmpq_mat([[int(i == j) for j in range(6)] for i in range(6)])


def margin_at(spec: Spec, claim: ProvedClaim | None) -> MarginAt | None:
    """The ``speed_margin_at`` record of a margin's claim (docs/verdicts.md#speed-margin).

    What the claim holds at every factor it covers: the factors, the proved rate beside the
    required one, local claim or region, the initial error, the torque bound at the top factor
    beside the limit, the ``min_region`` ball.  None when no factor is covered.
    """
    if claim is None:
        return None
    limit = spec.limits.wheel_torque if spec.limits is not None else None
    radius = spec.requirements.min_region
    return MarginAt(
        factors=(float(min(claim.factors)), float(max(claim.factors))),
        rate=float(claim.decay_rate),
        rate_required=float(spec.requirements.min_decay_rate),
        region="local" if claim.region_level is None else "region",
        initial_error_inside=True if claim.initial_error_inside else None,
        torque_bound=(
            float(claim.torque_bound)
            if limit is not None and claim.torque_bound is not None
            else None
        ),
        torque_limit=float(limit) if limit is not None else None,
        min_region=float(radius) if radius is not None and claim.min_region_held else None,
    )


def margin_text(at: MarginAt | None) -> str:
    """What a margin holds at, in words: "at α ≥ 1e-06 1/s (the requirement α > 0), local, ..."."""
    if at is None:
        return ""
    need = at.rate_required
    req = "the requirement α > 0" if need == 0 else f"required {need:g}"
    parts = [f"at α ≥ {at.rate:.4g} 1/s ({req})"]
    if at.initial_error_inside:
        parts.append("on a region holding the initial error")
    elif at.region == "local":
        parts.append("local")
    if at.torque_limit is None:
        parts.append("no torque limit declared")
    else:
        parts.append(f"torque ≤ {at.torque_bound:.4g} N m (limit {at.torque_limit:g})")
    if at.min_region is not None:
        parts.append(f"holding ‖e1‖ ≤ {at.min_region:g} m")
    return ", ".join(parts)


def margin_tag(margin: float | None, at: MarginAt | None) -> str:
    """The terminal table's margin entry: "speed ×16.92 at α > 0" (what it holds at, in short)."""
    if margin is None:
        return ""
    if at is None:
        return f"speed ×{margin:.4g}"
    need = at.rate_required
    tag = f"speed ×{margin:.4g} at α {'> 0' if need == 0 else f'≥ {need:g}'}"
    if at.torque_limit is not None and at.torque_bound is not None:
        tag += f", τ ≤ {at.torque_bound:.3g} N m"
    return tag
