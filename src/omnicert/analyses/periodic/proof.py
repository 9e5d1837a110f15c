"""The step every periodic search ends with: float P_k, Y_k rounded and proved exactly.

The searches steer in floats and prove only the certificate they return
(docs/methods/periodic.md#search-economy): :func:`_prove_assembled` rounds P_k, Y_k and the
rate to dyadic rationals and proves them with :func:`omnicert.proofs.periodic.verify_periodic`;
:func:`_prove_local` proves a local claim through the region of its own P(t), which implies it;
:func:`region_of_local` is that region for a proved local certificate.  Here too is what the
searches share on the way: their log (:class:`SearchLog`) and the refinement of a phase grid.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import fmpq_mat

from omnicert.analyses.grid import step_down
from omnicert.analyses.periodic.conditions import _float_conditions_hold, _largest_b
from omnicert.analyses.records import PeriodicStage
from omnicert.core.spec import Spec
from omnicert.numeric.exact import (
    dyadic_floor,
    float_matrix,
    inverse_diagonal_entry,
    round_symmetric,
)
from omnicert.proofs.periodic import ChordData, PeriodicCertificate, verify_periodic

__all__ = ["SearchLog", "region_of_local"]


#: Rounding of solver floats to dyadic rationals before the exact proof.
_ROUND_BITS = 48


def _prove_assembled(
    spec: Spec,
    chord: ChordData,
    P: list[np.ndarray],
    Y: list[np.ndarray],
    alpha: float,
    b: Fraction,
    level: Fraction | None,
) -> PeriodicCertificate | str:
    Pq = tuple(round_symmetric(M, _ROUND_BITS) for M in P)
    Yq = tuple(round_symmetric(M, _ROUND_BITS) for M in Y)
    aq = dyadic_floor(alpha)
    check = verify_periodic(spec, chord, Pq, Yq, aq, b, level)
    if not check.ok:
        return check.reason
    assert check.min_pivot is not None
    inside = None if level is None or spec.initial_state is None else True
    return PeriodicCertificate(chord, Pq, Yq, aq, b, level, check.min_pivot, inside)


@dataclass
class SearchLog:
    """What the adaptive search did: grid sizes, rates and times per stage (for reports)."""

    stages: list[PeriodicStage]
    solves: int = 0
    work: int = 0
    solver_seconds: float = 0.0
    verify_seconds: float = 0.0
    #: The region Ω(t) proved with the local certificate (``with_region``): its proof implies
    #: the local one (:func:`_prove_local`).
    region: PeriodicCertificate | None = None
    #: The 6-D grid is the Floquet seed's (:func:`search_seeded_rate`).
    floquet: bool = False


def _prove_local(
    spec: Spec,
    chord: ChordData,
    P: list[np.ndarray],
    Y: list[np.ndarray],
    alpha: float,
    log: SearchLog,
    with_region: bool,
) -> PeriodicCertificate | str:
    """The local certificate of P_k, Y_k at rate α, proved exactly; or why not.

    With ``with_region`` the region of :func:`region_of_local` (the largest e23 bound b whose
    float conditions hold, c = b²/max_k (P_k⁻¹)₆₆) is proved instead, into ``log.region``, and
    the local claim follows from it without a proof of its own: the conditions differ only in
    the yaw remainder, ±δ3 locally against ±(δ3 + b), and each local vertex matrix is a convex
    combination of two region vertex matrices (affine in r), so it is positive definite when
    they are.  Its least LDLᵀ pivot is at least theirs too: each pivot is a Schur complement,
    concave on positive definite matrices.  When the region fails, the local claim is proved
    alone.
    """
    if with_region:
        Pq = tuple(round_symmetric(M, _ROUND_BITS) for M in P)
        Yq = tuple(round_symmetric(M, _ROUND_BITS) for M in Y)
        aq = dyadic_floor(alpha)
        b = _region_bound(spec, chord, Pq, Yq, aq)
        if b is not None:
            level = b * b / max(inverse_diagonal_entry(M, 5) for M in Pq)
            t0 = time.process_time()  # reported only (CPU seconds): no decision depends on it
            check = verify_periodic(spec, chord, Pq, Yq, aq, b, level)
            log.verify_seconds += time.process_time() - t0
            if check.ok:
                assert check.min_pivot is not None
                log.region = PeriodicCertificate(chord, Pq, Yq, aq, b, level, check.min_pivot, None)
                return PeriodicCertificate(
                    chord, Pq, Yq, aq, Fraction(0), None, check.min_pivot, None
                )
    t0 = time.process_time()
    cert = _prove_assembled(spec, chord, P, Y, alpha, Fraction(0), None)
    log.verify_seconds += time.process_time() - t0
    return cert


def _refine(phases: Sequence[Fraction], tight: Sequence[bool]) -> tuple[Fraction, ...]:
    out = [phases[0]]
    for k in range(len(phases) - 1):
        if tight[k]:
            out.append((phases[k] + phases[k + 1]) / 2)
        out.append(phases[k + 1])
    return tuple(out)


def _refined_mask(tight: Sequence[bool]) -> list[bool]:
    """The mask of :func:`_refine`'s output grid that refines the same intervals again."""
    out: list[bool] = []
    for t in tight:
        out.extend([t, t] if t else [False])
    return out


def _region_bound(
    spec: Spec,
    chord: ChordData,
    P: Sequence[fmpq_mat],
    Y: Sequence[fmpq_mat],
    alpha: Fraction,
) -> Fraction | None:
    """The largest e23 bound b on a log grid whose float conditions hold with P_k, Y_k at α.

    b = 10⁻²·2^(i/4) for an integer i in [−96, 39]; None when even the least fails.  A float
    estimate: only the exact proof counts.
    """
    Pf = [float_matrix(M) for M in P]
    Yf = [float_matrix(M) for M in Y]
    a = float(alpha)

    def holds(i: int) -> bool:
        return _float_conditions_hold(spec, chord, Pf, Yf, a, _region_b(i))

    # The grid point below the supremum (:func:`_largest_b`), confirmed by the pre-check and
    # moved down while it fails (float rounding at the edge).
    sup = _largest_b(spec, chord, Pf, Yf, a)
    if not sup > _region_b(-96):
        return None
    i = min(39, math.floor(4 * math.log2(sup / 1e-2)))
    i = step_down(holds, i, -96)
    return Fraction(_region_b(i)).limit_denominator(1 << 30) if i >= -96 else None


def _region_b(i: int) -> float:
    """The log grid of e23 bounds of :func:`_region_bound` [rad/s]."""
    return float(1e-2 * 2.0 ** (i / 4))


def region_of_local(spec: Spec, local: PeriodicCertificate) -> PeriodicCertificate | None:
    """The region the local certificate's own P(t) proves (no initial state declared).

    As for the common method: the local P(t) satisfies every condition strictly at b = 0, so
    also for small b > 0; the largest b on a log grid whose float pre-check passes is then
    proved exactly, with c = b² / max_k (P_k⁻¹)₆₆ so that Ω(t) lies in |e23| ≤ b at every grid
    point (hence, by affinity, at every t); down the grid, 8 steps at most, when it fails.
    """
    first = _region_bound(spec, local.chord, local.P, local.Y, local.alpha)
    if first is None:
        return None
    start = round(4 * math.log2(float(first) / 1e-2))
    worst = max(inverse_diagonal_entry(M, 5) for M in local.P)
    for i in range(start, start - 8, -1):
        b = Fraction(_region_b(i)).limit_denominator(1 << 30)
        level = b * b / worst
        check = verify_periodic(spec, local.chord, local.P, local.Y, local.alpha, b, level)
        if check.ok:
            assert check.min_pivot is not None
            return PeriodicCertificate(
                local.chord, local.P, local.Y, local.alpha, b, level, check.min_pivot, None
            )
    return None
