"""The periodic method's analysis entry: the local rate, a region and a speed margin, proved.

:func:`analyse` runs the adaptive search (:mod:`.search`) bracketed by the linearised rate, the
region of the local certificate or one holding a declared initial error (:mod:`.proof`,
:mod:`.region`) and, under the full plan, the speed margin (:mod:`.margin`), and builds the
record (docs/methods/periodic.md, docs/verdicts.md#speed-margin).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.margins import PLANT_NOT_COVERED, margin_at, required_rate
from omnicert.analyses.periodic.margin import (
    certificate_speed_margin,
    search_speed_margin,
    seeded_speed_margin,
)
from omnicert.analyses.periodic.proof import region_of_local
from omnicert.analyses.periodic.region import search_region_rate, search_seeded_region
from omnicert.analyses.periodic.search import MAX_INTERVALS, search_goal, search_local_rate
from omnicert.analyses.records import (
    NUMERIC_ERRORS,
    AnalysisResult,
    MarginAt,
    PeriodicProofs,
    PeriodicRecord,
    PeriodicStage,
    Status,
    numeric_failure,
)
from omnicert.core.spec import Spec
from omnicert.numeric.exact import float_matrix
from omnicert.proofs.periodic import PeriodicCertificate
from omnicert.proofs.requirements import ProvedClaim, claim_of

__all__ = ["analyse", "proved_claim"]


def proved_claim(spec: Spec, cert: PeriodicCertificate) -> ProvedClaim:
    """What a proved periodic certificate establishes (:mod:`omnicert.proofs.requirements`)."""
    return claim_of(spec, cert, cert.P)


@dataclass(frozen=True, slots=True)
class _Searched:
    """What the local search did and proved (the record's first keys)."""

    local_decay_rate: float | None
    grid_intervals: int | None
    stages: tuple[PeriodicStage, ...]
    solves: int
    work: int
    solver_seconds: float
    verify_seconds: float
    verified: str
    min_pivot: float | None

    def record(self) -> PeriodicRecord:
        """The record of a search that proved nothing."""
        return PeriodicRecord.blank(
            method="periodic",
            local_decay_rate=self.local_decay_rate,
            grid_intervals=self.grid_intervals,
            stages=self.stages,
            solves=self.solves,
            work=self.work,
            solver_seconds=self.solver_seconds,
            verify_seconds=self.verify_seconds,
            verified=self.verified,
            min_pivot=self.min_pivot,
        )


def _coarsened(phases: tuple[Fraction, ...], most: int) -> tuple[Fraction, ...]:
    """Every other point of the grid, repeatedly, until it has at most ``most`` intervals."""
    while len(phases) - 1 > most:
        phases = phases[::2]
    return phases


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The periodic method: the local rate, a region and (full plan) a speed margin, proved.

    The adaptive search is bracketed by the linearised rate, a shared fact of the check
    (:class:`~omnicert.analyses.context.Context`).  Under the verdict plan the speed-margin
    search is skipped: it does not change the status.  The searches treat bad numbers as
    failed probes; one that escapes them ends the method as not certified with its reason,
    never as a failed analysis (valid input never makes it fail).
    """
    try:
        return _analyse(spec, ctx or Context())
    except NUMERIC_ERRORS as exc:
        return AnalysisResult(
            name="periodic",
            sound=True,
            status=Status.NOT_CERTIFIED,
            reason=f"periodic method: {numeric_failure(exc)}",
            margin="no periodic certificate",
            record=PeriodicRecord.blank(method="periodic"),
        )


def _analyse(spec: Spec, ctx: Context) -> AnalysisResult:
    if spec.trajectory.period is None:
        return AnalysisResult(
            name="periodic",
            sound=True,
            status=Status.SKIPPED,
            reason="the reference is not periodic",
            margin="not run",
            record=PeriodicRecord.blank(method="periodic"),
        )
    # With an initial state the region's grid has at most 128 intervals (below), and so does
    # the local search: a finer local grid would not raise the region's rate.
    # Without an initial state the region of the local P(t) is proved with it (one proof).
    upper = ctx.linearised_decay_rate()
    cert, log, why = search_local_rate(
        spec,
        upper,
        max_intervals=128 if spec.initial_state is not None else MAX_INTERVALS,
        target_fraction=search_goal(float(spec.requirements.min_decay_rate), upper),
        with_region=spec.initial_state is None,
    )
    searched = _Searched(
        local_decay_rate=float(cert.alpha) if cert else None,
        grid_intervals=cert.chord.n if cert else None,
        stages=tuple(log.stages),
        solves=log.solves,
        work=log.work,
        solver_seconds=log.solver_seconds,
        verify_seconds=log.verify_seconds,
        verified="exact" if cert else "none",
        min_pivot=float(cert.min_pivot) if cert else None,
    )
    if cert is None:
        return AnalysisResult(
            name="periodic",
            sound=True,
            status=Status.NOT_CERTIFIED,
            reason=f"periodic method: {why}",
            margin="no periodic certificate",
            record=searched.record(),
        )
    margin_cert: PeriodicCertificate | None = None
    region: PeriodicCertificate | None = None
    alpha_req = required_rate(spec)
    # Margins carry every requirement (omnicert.analyses.margins): none covers a plant: box.
    margins = ctx.plan is Plan.FULL and spec.plant is None
    margin: Fraction | None = None
    capped: bool | None = None
    margin_reason: str | None = None
    region_failure: str | None = None
    if spec.plant is not None and ctx.plan is Plan.FULL:
        margin_reason = PLANT_NOT_COVERED
    if spec.initial_state is None:
        region = log.region or region_of_local(spec, cert)
    if spec.initial_state is None and margins:
        if spec.gains.phi_decoupled:
            # The speed margin of the local claim with the requirement (speed is what the
            # search moves, not the rate): the largest factor on a grid of at most 16
            # intervals first (one cheap solve that often proves it), then the bisection on a
            # grid of at most 64.
            margin, capped, margin_cert = search_speed_margin(
                spec, _coarsened(cert.chord.phases, 16), alpha_req, cap_only=True
            )
            if not capped:
                margin, capped, margin_cert = search_speed_margin(
                    spec, _coarsened(cert.chord.phases, 64), alpha_req
                )
        else:
            # The 6-D path: a coarser certificate of its own at the requirement.
            margin, capped, margin_cert = (
                seeded_speed_margin(spec, upper, alpha_req)
                if upper is not None
                else (Fraction(1), False, None)
            )
    elif spec.initial_state is not None:
        if spec.gains.phi_decoupled:
            # The region's rate is bounded by the e23 interval it needs, not by the grid: a
            # grid of at most 128 intervals (every other point of a finer one) keeps it cheap.
            phases = _coarsened(cert.chord.phases, 128)
            region, why_region = search_region_rate(spec, phases, float(cert.alpha))
        elif upper is not None and upper > 0:
            region, why_region = search_seeded_region(spec, cert, upper, floquet=log.floquet)
        else:
            region, why_region = None, "the 6-D region needs the linearised rate"
        region_failure = why_region or None
        if region is not None and region.initial_error_inside and margins:
            # The speed margin of the region claim: the region's own P_k, b and c.
            margin, capped, margin_cert = certificate_speed_margin(spec, region, alpha_req)
    speed_at: MarginAt | None = None
    if margin_cert is not None:
        speed_at = margin_at(spec, proved_claim(spec, margin_cert))
    record = PeriodicRecord(
        method="periodic",
        local_decay_rate=searched.local_decay_rate,
        grid_intervals=searched.grid_intervals,
        stages=searched.stages,
        solves=searched.solves,
        work=searched.work,
        solver_seconds=searched.solver_seconds,
        verify_seconds=searched.verify_seconds,
        verified=searched.verified,
        min_pivot=searched.min_pivot,
        speed_margin=float(margin) if margin is not None else None,
        speed_margin_capped=capped,
        speed_margin_at=speed_at,
        speed_margin_reason=margin_reason,
        speed_certificate_factors=tuple(float(k) for k in margin_cert.factors)
        if margin_cert is not None
        else None,
        region_failure=region_failure,
        region_level=float(region.level) if region and region.level is not None else None,
        e23_bound=float(region.e23_bound) if region else None,
        decay_rate=float(region.alpha) if region else None,
        initial_error_inside=region.initial_error_inside if region else None,
        # P(t0): the region Ω(t0) = {eᵀP(t0)e ≤ c} the report draws with the initial error.
        lyapunov_matrix=tuple(tuple(row) for row in float_matrix((region or cert).P[0]).tolist()),
    )
    reason = (
        f"periodic P(t) on {cert.chord.n} intervals proved exactly: local rate "
        f"{float(cert.alpha):.4g} 1/s"
    )
    if region is not None and region.initial_error_inside:
        reason += (
            f"; rate {float(region.alpha):.4g} 1/s on Ω(t) = {{eᵀP(t)e ≤ c}} holding the initial "
            f"error (|e23| ≤ {float(region.e23_bound):.3g})"
        )
    return AnalysisResult(
        name="periodic",
        sound=True,
        status=Status.CERTIFIED,
        reason=reason,
        margin=f"local α = {float(cert.alpha):.4g} 1/s (N = {cert.chord.n})",
        record=record,
        data=PeriodicProofs(
            certificate=region or cert, local_certificate=cert, speed_certificate=margin_cert
        ),
    )
