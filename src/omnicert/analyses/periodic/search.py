"""The adaptive search for the largest local periodic rate, on either path, proved exactly.

Stages on refined phase grids bisect the rate in floats, within a budget of work and up to a
goal (docs/methods/periodic.md#budgets); only the best stage's solution is proved
(docs/methods/periodic.md#search-economy).  The cascade path solves the reduced problem of
:mod:`.cascade`; the 6-dimensional path tries the seeded grids of :mod:`.seeded` first.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from omnicert.analyses.periodic.cascade import (
    PHI,
    _assemble,
    _phi_lyapunov,
    _reduced_problem,
    _tightness,
)
from omnicert.analyses.periodic.conditions import _float_conditions_hold
from omnicert.analyses.periodic.proof import SearchLog, _prove_local, _refine, _refined_mask
from omnicert.analyses.periodic.seeded import _solve_full, search_seeded_rate
from omnicert.analyses.records import NUMERIC_ERRORS, PeriodicStage, numeric_failure
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.proofs.periodic import ChordCache, ChordData, PeriodicCertificate, chord_data

__all__ = [
    "CASCADE_WORK_BUDGET",
    "FULL_WORK_BUDGET",
    "GOAL_FRACTION",
    "MAX_GOAL_FRACTION",
    "MAX_INTERVALS",
    "REQUIREMENT_ROOM",
    "search_goal",
    "search_local_rate",
]


#: Default size budget of the adaptive search [intervals].
MAX_INTERVALS = 512
#: The adaptive search's goal, as a fraction of the Floquet rate: it stops at the first stage
#: that proves this much (docs/methods/periodic.md#budgets) ...
GOAL_FRACTION = 0.952
#: ... or, when the declared min_decay_rate is above that, this much above the requirement
#: (room for the rounding of the proved rate to a dyadic rational), up to
#: :data:`MAX_GOAL_FRACTION` of the Floquet rate (no certificate reaches the rate itself).
REQUIREMENT_ROOM = 1e-4
MAX_GOAL_FRACTION = 0.999
#: Work budgets of the adaptive search, in interval-solves (the sum over its SDP solves of the
#: grid's number of intervals, which the cost of a solve grows with).  Work, never seconds,
#: bounds the search, so its result is a function of the input alone
#: (docs/verdicts.md#one-answer-per-input).  The cascade path's 4-dimensional solves are cheap:
#: 4096 allows the stages 32, 64, 128, 256 and 512.  The 6-dimensional path costs about ten
#: times more per interval: 224 is its first stage (32 intervals, 7 bisection steps).
CASCADE_WORK_BUDGET = 4096
FULL_WORK_BUDGET = 224


#: Share of the gap between the proved rate and the upper bracket that one refinement of the
#: grid closes (measured on the Table 1 lemniscate: each doubling closes about 55 %).  A
#: stage whose predicted rate, lo + this·(upper − lo), is within 2 % of the goal tries the goal
#: first; the prediction orders the solves, it proves nothing.
GAP_CLOSED_PER_REFINEMENT = 0.55


@dataclass(frozen=True, slots=True)
class _Candidate:
    """The best float solution of one stage: its grid, solution and rate [1/s] (unproved)."""

    chord: ChordData
    solution: Any
    alpha: float


def _stage(
    spec: Spec,
    chord: ChordData,
    lo: float,
    hi: float,
    steps: int,
    log: SearchLog,
    budget: int,
    goal: float | None = None,
    goal_first: bool = False,
) -> tuple[_Candidate | None, str]:
    """Bisect α on one grid in floats; (the best feasible solution, the failure).

    Each solve costs ``chord.n`` units of work; no solve starts that would pass ``budget``.
    The bisection stops at the first feasible α ≥ ``goal`` (the search's target, when given),
    and with ``goal_first`` its first solve is at the goal.  Nothing is proved here: the
    search proves only the certificate it returns (:func:`_prove_candidate`).
    """
    cascade = spec.gains.phi_decoupled
    problem = _reduced_problem(spec, chord, 0.0) if cascade else None
    best: _Candidate | None = None
    failure = "no feasible rate"
    for step in range(steps):
        if log.work + chord.n > budget:
            failure = f"work budget of {budget} interval-solves spent"
            break
        if step == 0 and goal_first and goal is not None and lo < goal < hi:
            mid = goal
        else:
            mid = 0.5 * (lo + hi) if lo > 0 else 0.5 * hi
        sol: Any
        try:
            if problem is not None:
                sol, status, secs = problem.solve(mid)
            else:
                sol, status, secs = _solve_full(spec, chord, mid, 0.0)
                # An "AlmostSolved" answer must still satisfy the conditions it will be proved
                # on.
                if sol is not None and not _float_conditions_hold(
                    spec, chord, list(sol[0]), list(sol[1]), mid, 0.0
                ):
                    sol, status = None, f"{status}, conditions violated"
        except NUMERIC_ERRORS as exc:  # a failed probe: the bisection goes on below it
            sol, status, secs = None, numeric_failure(exc), 0.0
        log.solves += 1
        log.work += chord.n
        log.solver_seconds += secs
        if sol is not None:
            lo, best = mid, _Candidate(chord, sol, mid)
            if goal is not None and mid >= goal:
                break
        else:
            hi = mid
            failure = f"solver status: {status}"
    return best, failure


def _prove_candidate(
    spec: Spec, cand: _Candidate, log: SearchLog, with_region: bool
) -> PeriodicCertificate | str:
    """The exact certificate of a stage's solution (cascade assembly first), or why not.

    ``with_region``: :func:`_prove_local`.
    """
    try:
        if spec.gains.phi_decoupled:
            P_phi = _phi_lyapunov(spec, cand.alpha)
            asm = (
                _assemble(spec, cand.chord, cand.solution, P_phi, 0.0)
                if P_phi is not None
                else None
            )
            if asm is None:
                return "the cascade assembly failed"
            P_full, Y_full = asm
        else:
            P_full, Y_full = list(cand.solution[0]), list(cand.solution[1])
        cert = _prove_local(spec, cand.chord, P_full, Y_full, cand.alpha, log, with_region)
    except NUMERIC_ERRORS as exc:
        return numeric_failure(exc)
    return cert if isinstance(cert, PeriodicCertificate) else f"exact verification failed: {cert}"


def search_local_rate(
    spec: Spec,
    upper: float | None = None,
    *,
    start_intervals: int = 32,
    max_intervals: int = MAX_INTERVALS,
    work_budget: int | None = None,
    target_fraction: float = GOAL_FRACTION,
    with_region: bool = False,
) -> tuple[PeriodicCertificate | None, SearchLog, str]:
    """Adaptive search for the largest local periodic rate, proved exactly.

    Starts from a uniform grid, bisects α (bracketed by ``upper``, e.g. the Floquet rate, when
    known), then refines the intervals whose conditions are tight at a higher rate, keeping the
    best rate as the next lower bracket (a certificate on a grid stays one on its refinement:
    every interval's data only shrinks).  Stops when the rate improves by less than 0.5 %,
    reaches ``target_fraction`` of ``upper``, or the size or work budget is spent (default
    :data:`CASCADE_WORK_BUDGET` or :data:`FULL_WORK_BUDGET`).  Uses the cascade path when the
    gains allow it (module docstring), else the full 6-dimensional LMI.

    The stages search in floats; only the best stage's solution is proved exactly, and the
    next best when that proof fails (one exact proof per certificate, not per stage).  With
    ``with_region`` that proof is the one of its region (no initial state: ``log.region``),
    which implies the local claim (:func:`_prove_local`).
    """
    log = SearchLog([])
    ref = spec.trajectory
    cascade = spec.gains.phi_decoupled
    if work_budget is None:
        work_budget = CASCADE_WORK_BUDGET if cascade else FULL_WORK_BUDGET
    hi = upper if upper is not None and upper > 0 else 10.0
    if cascade:
        phi = error_matrix(spec.robot, spec.gains, np.zeros(3))[np.ix_(PHI, PHI)]
        hi = min(hi, -0.999 * float(np.max(np.linalg.eigvals(phi).real)))
    if not cascade and upper is not None and upper > 0:
        seeded, seed_log, _ = search_seeded_rate(spec, upper, with_region=with_region)
        if seeded is not None:
            return seeded, seed_log, ""
        # The SDP of the 6-D LMI, with its own budget, when the seeded grid proves nothing.
        log.stages.extend(seed_log.stages)
        log.solves += seed_log.solves
        work_budget += seed_log.work
        log.work = seed_log.work
    goal = target_fraction * upper if upper is not None and upper > 0 else None
    phases = tuple(Fraction(k, start_intervals) for k in range(start_intervals + 1))
    found: list[_Candidate] = []
    lo = 0.0
    jumped = 1  # refinements since the last stage
    failure = "no feasible rate"
    cache = ChordCache.empty()
    while True:
        chord = chord_data(ref, phases, cache)
        # A refined grid closes a part of the gap to the upper bracket, not all of it: its
        # bisection searches the lower three quarters of [best rate, upper] (15/16 after two
        # refinements).
        first = not found
        top = hi if first else lo + (1 - 0.25**jumped) * (hi - lo)
        predicted = lo + GAP_CLOSED_PER_REFINEMENT * (hi - lo) if jumped == 1 else lo
        if jumped == 2:
            predicted = lo + (1 - (1 - GAP_CLOSED_PER_REFINEMENT) ** 2) * (hi - lo)
        goal_first = not first and goal is not None and predicted >= 0.98 * goal
        # On the cascade path the first stage only brackets when a refinement can follow it:
        # 5 steps, else 7 (the 6-D SDP's budget is its first stage of 7).
        steps = 7 if first and (not cascade or 2 * chord.n > max_intervals) else 5
        cand, why = _stage(spec, chord, lo, top, steps, log, work_budget, goal, goal_first)
        failure = why or failure
        log.stages.append(
            PeriodicStage(intervals=chord.n, rate=cand.alpha if cand else None, solves=log.solves)
        )
        improved = cand is not None and (not found or cand.alpha > found[-1].alpha * 1.005)
        if cand is not None and (not found or cand.alpha > found[-1].alpha):
            found.append(cand)
            lo = cand.alpha
        if (
            not improved
            or chord.n * 2 > max_intervals
            or log.work + 2 * chord.n > work_budget
            or (goal is not None and found and found[-1].alpha >= goal)
        ):
            break
        tight = [True] * chord.n
        if cascade and cand is not None:
            try:
                tight = _tightness(spec, chord, cand.solution, min(hi, 1.02 * cand.alpha), 0.0)
            except NUMERIC_ERRORS:  # no estimate: refine everywhere
                tight = [True] * chord.n
        if sum(tight) == 0 or sum(tight) > 0.6 * chord.n:
            tight = [True] * chord.n
        phases = _refine(phases, tight)
        # Two refinements at once when one is predicted to fall short of the goal and two to
        # reach it (GAP_CLOSED_PER_REFINEMENT): the stage in between would only bracket.
        gap = hi - lo
        closed_twice = 1 - (1 - GAP_CLOSED_PER_REFINEMENT) ** 2
        grown = len(phases) - 1
        jumped = 1
        if (
            goal is not None
            and lo + GAP_CLOSED_PER_REFINEMENT * gap < 0.98 * goal <= lo + closed_twice * gap
            and 2 * grown <= max_intervals
            and log.work + 2 * grown <= work_budget
        ):
            doubled = [True] * grown if all(tight) else _refined_mask(tight)
            phases = _refine(phases, doubled)
            jumped = 2
    for cand in reversed(found):
        proved = _prove_candidate(spec, cand, log, with_region)
        if isinstance(proved, PeriodicCertificate):
            return proved, log, ""
        failure = proved
    return None, log, failure


def search_goal(required: float, upper: float | None) -> float:
    """The adaptive search's goal as a fraction of the Floquet rate ``upper``.

    :data:`GOAL_FRACTION`, or just above the declared rate ``required`` when that is higher
    (a requirement between 0.952 and 1 of the Floquet rate is then proved when the grid allows
    it, instead of the search stopping below it), at most :data:`MAX_GOAL_FRACTION`.  A
    function of the input alone: the requirement and the linearised rate.
    """
    if upper is None or upper <= 0:
        return GOAL_FRACTION
    wanted = required * (1.0 + REQUIREMENT_ROOM) / upper
    return max(GOAL_FRACTION, min(wanted, MAX_GOAL_FRACTION))
