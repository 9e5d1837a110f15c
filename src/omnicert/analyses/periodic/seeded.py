"""The 6-dimensional periodic path: seeded grids first, the SDP of the 6-D LMI when they fail.

When a gain couples x or y to φ there is no cascade.  A seed P(t) (:mod:`.seeds`: the Floquet
seed, then periodic Lyapunov solutions) is sampled on an adaptive grid, with the least slack
Y_k the float conditions allow, and the best grid is proved exactly; no SDP is solved
(docs/methods/periodic.md#seeded).  When the seeded grids prove nothing, the adaptive search
(:mod:`.search`) solves the whole 6-dimensional periodic LMI (:func:`_solve_full`) instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import TypeVar

import numpy as np

from omnicert.analyses.periodic.conditions import MARGIN, _chord_matrices, _interval_rates
from omnicert.analyses.periodic.proof import SearchLog, _prove_local, _refine
from omnicert.analyses.periodic.seeds import (
    FLOQUET_GRID_FACTOR,
    FloquetSeed,
    LyapunovSeed,
    a_lin_float,
    floquet_seed,
    lyapunov_seed,
)
from omnicert.analyses.records import NUMERIC_ERRORS, PeriodicStage, numeric_failure
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.proofs.periodic import ChordCache, ChordData, PeriodicCertificate, chord_data

__all__ = [
    "SEED_FRACTION",
    "SEED_LADDER",
    "SEED_MAX_INTERVALS",
    "SEED_START",
    "SEED_WORK_BUDGET",
    "TARGET_FRACTION",
    "search_seeded_rate",
]


#: Rate of the periodic Lyapunov equation that seeds the 6-D search, as a fraction of the
#: Floquet rate, and the rate every interval must reach before the search stops refining it.
#: Measured on the coupled-gain cases (bench/bench_periodic.py): 0.97 / 0.955 reach 0.955 of the
#: Floquet rate on about 500 intervals; a seed closer to the Floquet rate needs more intervals
#: (P(t) grows ill-conditioned), a lower one caps the rate.
SEED_FRACTION = 0.96
TARGET_FRACTION = 0.951
#: (seed, target) fractions of the Floquet rate tried in turn while the previous ones fall short
#: of their target: a lower seed is better conditioned, so it needs fewer intervals for a lower
#: rate (full symmetric gains on a lemniscate: 0.96 proves nothing on 1024 intervals, 0.8 proves
#: 0.70 of the Floquet rate on about 1100; the Floquet seed, tried first, proves 0.95 on 788).
SEED_LADDER = ((SEED_FRACTION, TARGET_FRACTION), (0.8, 0.7), (0.5, 0.45))
#: Work budget of the seeded 6-D search, in interval evaluations (each costs one set of float
#: conditions; the exact proof of the final grid is not counted).
SEED_WORK_BUDGET = 8192
#: Seeded search: first grid [intervals] and largest grid [intervals].
SEED_START = 128
SEED_MAX_INTERVALS = 1536


@dataclass(frozen=True, slots=True)
class _SeededGrid:
    chord: ChordData
    P: list[np.ndarray]
    Y: list[np.ndarray]
    rates: list[float]

    @property
    def alpha(self) -> float:
        return min(self.rates)


def _seeded_grid(
    spec: Spec,
    seed: LyapunovSeed | FloquetSeed,
    target: float,
    log: SearchLog,
    budget: int,
    start: tuple[Fraction, ...] | None = None,
) -> _SeededGrid | None:
    """Refine a grid where the seed's intervals miss ``target`` [1/s], within ``budget``.

    The first grid is ``start``, or uniform with :data:`SEED_START` intervals.  The refinement
    stops early when the grid proves no positive rate yet and the seed cannot reach the target
    on any grid the search allows (:func:`_seed_out_of_reach`).
    """
    n0 = SEED_START
    phases: tuple[Fraction, ...] = start or tuple(Fraction(k, n0) for k in range(n0 + 1))
    best: _SeededGrid | None = None
    cache = ChordCache.empty()
    previous: tuple[int, float] | None = None
    while True:
        chord = chord_data(spec.trajectory, phases, cache)
        try:
            P = [seed.at(float(th)) for th in phases[:-1]]
            rates, Y = _interval_rates(spec, chord, P, 0.0)
        except NUMERIC_ERRORS:  # a sample that is not positive definite, or not finite
            return best
        log.work += chord.n
        grid = _SeededGrid(chord, P, Y, rates)
        log.stages.append(PeriodicStage(intervals=chord.n, rate=grid.alpha, solves=log.solves))
        if best is None or grid.alpha > best.alpha:
            best = grid
        bad = [r < target for r in rates]
        grown = chord.n + sum(bad)
        if not any(bad) or grown > SEED_MAX_INTERVALS or log.work + grown > budget:
            return best
        # Only a seed whose grid proves nothing yet is given up (a near miss refines on).
        shortfall = target - grid.alpha
        if (
            previous is not None
            and grid.alpha < 0
            and _seed_out_of_reach(previous, (chord.n, shortfall))
        ):
            return best
        previous = (chord.n, shortfall)
        phases = _refine(phases, bad)


_S = TypeVar("_S")


def _guarded(make: Callable[[Spec, float], _S | None], spec: Spec, rate: float) -> _S | None:
    """A seed, or None when its construction meets bad numbers (a failed probe)."""
    try:
        return make(spec, rate)
    except NUMERIC_ERRORS:
        return None


def _seed_out_of_reach(before: tuple[int, float], after: tuple[int, float]) -> bool:
    """Whether a seed's shortfall to its target extrapolates past every grid the search allows.

    ``before`` and ``after`` are (intervals, shortfall [1/s]) at two successive grids; "past"
    is more than twice :data:`SEED_MAX_INTERVALS` intervals.  The sampled P(t_k) miss the
    pointwise decrease condition by O(h) (the chord errors), so the shortfall is modelled as
    d(h) = d∞ + C·h with h = 1/N through the two grids; this is pessimistic when it falls
    faster (O(h²)), hence the factor 2.  Measured: the seed at 0.96 λ of full symmetric gains
    on a lemniscate falls short by 15.4, 7.8, 3.7, 1.6 1/s on 128 to 1024 intervals (d∞ ≥ 0
    from the first two: out of reach), while the seeds that succeed on circles extrapolate to
    351–469 intervals.  A heuristic that orders the work, never a proof.
    """
    (n1, d1), (n2, d2) = before, after
    if d2 <= 0 or n2 <= n1:
        return False
    slope = (d1 - d2) / (1 / n1 - 1 / n2)
    if slope <= 0:
        return False
    limit = d2 - slope / n2
    if limit >= 0:
        return True
    return slope / -limit > 2 * SEED_MAX_INTERVALS


def search_seeded_rate(
    spec: Spec, upper: float, *, work_budget: int = SEED_WORK_BUDGET, with_region: bool = False
) -> tuple[PeriodicCertificate | None, SearchLog, str]:
    """The 6-D path: a periodic seed P(t) sampled on an adaptive grid, proved exactly.

    The Floquet seed (:func:`floquet_seed`) first, on a grid of
    :data:`FLOQUET_GRID_FACTOR` times its predicted size placed by its predicted density, unless
    that exceeds :data:`SEED_MAX_INTERVALS`; then, while the best grid falls short, the periodic
    Lyapunov solutions.  No SDP: P_k = P(t_k) of the seed (the Lyapunov one at rate
    :data:`SEED_FRACTION`·``upper``, the Floquet rate, on a uniform grid of :data:`SEED_START`
    intervals), Y_k the least Y that the conditions allow, and the rate the float conditions
    give on the whole grid; intervals that miss :data:`TARGET_FRACTION`·``upper`` are halved
    until none does or the work budget is spent (counted in interval evaluations, never
    seconds).  When the grid falls short, the lower seeds of :data:`SEED_LADDER` follow.  The
    best grid is proved exactly, backing off the rate when the proof fails (``with_region``:
    the region's proof, which implies the local one, :func:`_prove_local`).  Measured on the
    coupled-gain cases: an SDP solve on 32 intervals of the 6-D LMI takes about 2 s, while a
    seeded grid of 500 intervals takes about 0.5 s to evaluate (bench/bench_periodic.py).
    """
    log = SearchLog([])
    if upper <= 0:
        return None, log, "the linearised rate is not positive"
    grid: _SeededGrid | None = None
    floquet = _guarded(floquet_seed, spec, TARGET_FRACTION * upper)
    log.solves += 1
    n0 = 0 if floquet is None else max(math.ceil(FLOQUET_GRID_FACTOR * floquet.predicted), 16)
    # A seed predicted to need more than the largest grid is left to the Lyapunov seeds (on the
    # coupled circles at 0.3 rad/s it predicts 3100–3600 intervals, their seed needs about 500).
    if floquet is not None and n0 <= SEED_MAX_INTERVALS:
        grid = _seeded_grid(
            spec, floquet, TARGET_FRACTION * upper, log, work_budget, floquet.phases(n0)
        )
        if grid is not None and grid.alpha <= 0:
            grid = None
        log.floquet = grid is not None
    for seed_fraction, target_fraction in SEED_LADDER:
        if log.work >= work_budget or (
            grid is not None and grid.alpha >= 0.99 * TARGET_FRACTION * upper
        ):
            break
        seed = _guarded(lyapunov_seed, spec, seed_fraction * upper)
        log.solves += 1
        if seed is None:
            continue
        got = _seeded_grid(spec, seed, target_fraction * upper, log, work_budget)
        if got is not None and got.alpha > 0 and (grid is None or got.alpha > grid.alpha):
            grid = got
            log.floquet = False
        if grid is not None and grid.alpha >= 0.99 * target_fraction * upper:
            break
    if grid is None:
        return None, log, "the seeded grids prove no positive rate"
    failure = ""
    for back in (1e-6, 1e-3, 1e-2):
        try:
            cert = _prove_local(
                spec, grid.chord, grid.P, grid.Y, grid.alpha * (1 - back), log, with_region
            )
        except NUMERIC_ERRORS as exc:
            cert = numeric_failure(exc)
        if isinstance(cert, PeriodicCertificate):
            return cert, log, ""
        failure = cert
    return None, log, f"exact verification failed: {failure}"


def _solve_full(
    spec: Spec, chord: ChordData, alpha: float, b: float
) -> tuple[tuple[np.ndarray, np.ndarray] | None, str, float]:
    """The periodic LMI of the whole 6-dimensional error system (general path).

    Per interval and end: the yaw remainder (and the e23 interval) at its two vertices, and the
    planar remainder as a disc of radius ρ = ‖(δ1, δ2)‖ through the S-procedure of
    :mod:`omnicert.numeric.sdp` (an 8×8 block with its own multiplier μ); plus Y ⪰ mI,
    Y + F2 ⪰ mI and P_k ⪰ I.  The disc holds the remainder box, so the box-vertex conditions
    that :func:`verify_periodic` proves follow from these.
    """
    n = chord.n
    A_pts = _chord_matrices(spec, chord)
    A3 = a_lin_float(spec)[1][2]
    g = float(spec.robot.a / spec.robot.d1)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    Ar, inv_h, rho_B = [], [], []
    for k in range(n):
        d = [float(x) for x in chord.remainders[k]]
        rho = float(np.hypot(d[0], d[1]))
        r3 = d[2] + b
        for end in (0, 1):
            for sign in (-1.0, 1.0):
                Ar.append(A_pts[k + end] + sign * r3 * A3)
                inv_h.append(float(chord.inv_h[k]))
                rho_B.append(rho * B)
    problem = _sdp.full_periodic(
        A_pts[1:] - A_pts[:-1], np.array(Ar), np.array(inv_h), np.array(rho_B), MARGIN
    )
    out = problem.solve(alpha)
    if out.P is None or out.Y is None:
        return None, out.status, out.solve_seconds
    return (out.P, out.Y), out.status, out.solve_seconds
