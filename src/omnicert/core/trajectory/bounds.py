"""Rigorous bounds over a reference's times: the branch-and-bound supremum, the velocity polygon.

:func:`rigorous_sup` bounds sup_t f(t) from a ball extension of f: a reference's sup norms
and support functions (the velocity set S of docs/methods/common-lmi.md#velocity-set), and the
suprema of the torque and robust proofs.  :func:`planar_velocity_polygon` intersects such
support bounds into a polygon that holds every planar velocity, where the corrected closed
form checks its pointwise test (docs/methods/closed-forms.md#corrected).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import TYPE_CHECKING

from flint import arb

from omnicert.numeric.numbers import Interval

if TYPE_CHECKING:
    from omnicert.core.trajectory.base import Reference

__all__ = ["planar_velocity_polygon", "rigorous_sup"]

_TWO_PI = 2.0 * math.pi

#: The default relative gap at which a rigorous supremum search stops is 1e-7: the returned
#: bound is rigorous in any case, the gap only limits how much it may overestimate, and 1e-7
#: is far below every tolerance of the analyses that use it.
_SUP_MAX_BOXES = 100_000


def _ball(lo: float, hi: float) -> arb:
    """Ball containing the float interval [lo, hi] (floats are exact dyadics)."""
    return arb(lo).union(arb(hi))


def rigorous_sup(
    ball_fn: Callable[[arb], arb],
    slope: Callable[[arb], arb] | None = None,
    *,
    cover: Sequence[Interval],
    rtol: float = 1e-7,
    max_boxes: int = _SUP_MAX_BOXES,
) -> Fraction:
    """Return a rational upper bound of sup f over the union of ``cover``.

    ``ball_fn`` is an interval extension of f; ``slope`` optionally one of f′ (mean-value form).
    Boxes are split at their midpoint, largest upper bound first, until that bound is within
    ``rtol`` of the best value seen at a box centre (a lower bound of the sup).  Box ends
    are floats, hence exact dyadic rationals, so that splitting stays cheap; the cover's ends
    are widened outwards to floats first.  After ``max_boxes`` splits the largest upper bound
    left is returned: still rigorous, only less tight.
    """

    def bound(lo: float, hi: float) -> tuple[float, float]:
        box = _ball(lo, hi)
        up = ball_fn(box).upper()
        mid = 0.5 * (lo + hi)
        centre = ball_fn(arb(mid))
        if slope is not None and hi > lo:
            mv = centre + (box - mid) * slope(box)
            up = min(up, mv.upper())
        return float(up.mid()) if up.is_exact() else math.inf, float(centre.lower().mid())

    heap: list[tuple[float, float, float]] = []
    best_below = -math.inf
    for lo_q, hi_q in cover:
        lo = math.nextafter(float(lo_q), -math.inf) if Fraction(float(lo_q)) > lo_q else float(lo_q)
        hi = math.nextafter(float(hi_q), math.inf) if Fraction(float(hi_q)) < hi_q else float(hi_q)
        up, below = bound(lo, hi)
        best_below = max(best_below, below)
        heapq.heappush(heap, (-up, lo, hi))
    for _ in range(max_boxes):
        neg_up, lo, hi = heap[0]
        up = -neg_up
        if up - best_below <= rtol * max(abs(best_below), 1e-12):
            break
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:  # cannot split further in floats: keep the bound as it is
            break
        heapq.heappop(heap)
        for a, b in ((lo, mid), (mid, hi)):
            u, below = bound(a, b)
            best_below = max(best_below, below)
            heapq.heappush(heap, (-u, a, b))
    top = -heap[0][0]
    if not math.isfinite(top):
        raise ValueError("supremum enclosure diverged")
    # Round the float bound up to be safe against the float conversion of the arb endpoint.
    return Fraction(math.nextafter(top, math.inf))


def _rational_direction(theta: float) -> tuple[Fraction, Fraction]:
    """A short rational vector close to (cos θ, sin θ); any nonzero vector would do."""
    return (
        Fraction(math.cos(theta)).limit_denominator(4096),
        Fraction(math.sin(theta)).limit_denominator(4096),
    )


def planar_velocity_polygon(
    reference: Reference, directions: int = 128
) -> list[tuple[Fraction, Fraction]]:
    """Vertices of a polygon that provably contains every planar velocity (x21*, x22*).

    The polygon is the intersection of the half-planes n_jᵀv ≤ c_j with c_j a rigorous upper
    bound of sup_t n_jᵀx2*(t) (:meth:`Reference.support_upper`), for ``directions`` rational
    directions n_j around the circle; each half-plane contains the whole velocity curve, hence
    so does their intersection.  Its vertices are the exact intersections of consecutive lines.
    For a circle of planar speed ρ the polygon's vertices lie within ρ/cos(π/directions).
    """
    normals = [_rational_direction(_TWO_PI * j / directions) for j in range(directions)]
    offsets = [reference.support_upper((n[0], n[1], Fraction(0))) for n in normals]
    vertices: list[tuple[Fraction, Fraction]] = []
    for j in range(directions):
        (a1, b1), c1 = normals[j], offsets[j]
        (a2, b2), c2 = normals[(j + 1) % directions], offsets[(j + 1) % directions]
        det = a1 * b2 - a2 * b1
        x = (c1 * b2 - c2 * b1) / det
        y = (a1 * c2 - a2 * c1) / det
        if not vertices or vertices[-1] != (x, y):
            vertices.append((x, y))
    return vertices
