"""The common-P LMI analysis entry: its searches in order, the record, the verdict plan's test.

:func:`analyse` runs the local rate, the region and its least torque bound, the solve at the
requirement and, under the full plan, the speed margin, and builds the record
(docs/methods/common-lmi.md); :func:`certify_at` is the one solve at a fixed rate that the
verdict plan tries first (docs/methods/common-lmi.md#at-the-requirement).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.lmi.candidate import _lyapunov_candidate
from omnicert.analyses.lmi.claim import _requirements_unmet, proved_claim
from omnicert.analyses.lmi.margin import _speed_margin
from omnicert.analyses.lmi.region import _rate_with_region, _region_of_local
from omnicert.analyses.lmi.search import _INSIDE_SLACK, _local_rate, _prove, _Search
from omnicert.analyses.lmi.torque import _least_torque, _with_torque
from omnicert.analyses.margins import (
    PLANT_NOT_COVERED,
    RATE_FLOOR,
    margin_at,
    margin_tag,
    margin_text,
    required_rate,
)
from omnicert.analyses.records import (
    NUMERIC_ERRORS,
    AnalysisResult,
    LmiProofs,
    LmiRecord,
    MarginAt,
    Status,
    finite_or_none,
)
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.proofs.common import CommonCertificate
from omnicert.proofs.velocity_set import velocity_set

__all__ = ["VERDICT_B_FACTOR", "VERDICT_B_OFFSET", "analyse", "certify_at", "quick_test"]


def _e1_radius(cert: CommonCertificate) -> float | None:
    """Radius of the largest ball of e1 (e2 = 0) inside Ω: √(c / λmax(P11)) [SI]."""
    if cert.level is None:
        return None
    lam = float(np.linalg.eigvalsh(cert.P_float()[:3, :3])[-1])
    return finite_or_none(math.sqrt(float(cert.level) / lam))


def analyse(spec: Spec, ctx: Context | None = None) -> AnalysisResult:
    """The common-P LMI analysis (docs/methods/common-lmi.md); solver failures become reasons.

    The status is decided by two searches, in this order under the verdict plan and the other
    way round under the full plan, so both plans reach the same status
    (docs/verdicts.md#one-answer-per-input):

    1. one solve at the required rate (:func:`certify_at`), proved exactly;
    2. the largest rate on its grid, with a region holding the initial error and the torque
       bound, proved exactly.

    The case is certified when either proves the requirements.  The full plan then reports
    the best proved numbers and the speed margin; the verdict plan stops at the first proof
    and reports only what it proved (``proved_rate``), never a maximised rate.
    """
    ctx = ctx or Context()
    quick: CommonCertificate | str | None = None
    if ctx.plan is Plan.VERDICT:
        if "lmi" in ctx.quick_failed:  # the pipeline tried it already (quick_test)
            quick = "the solve at the required rate did not prove it"
        else:
            quick, solves = _certify_at(spec)
            if isinstance(quick, CommonCertificate):
                return _verdict_result(spec, quick, solves)
    t0 = time.perf_counter()
    S = velocity_set(spec.trajectory)
    search = _Search(spec, S)
    one = (Fraction(1),)
    alpha_req = required_rate(spec)
    limit = spec.limits.wheel_torque if spec.limits is not None else None
    ff = search.feedforward_bounds() if limit is not None else None

    def torqued(cert: CommonCertificate) -> CommonCertificate:
        # The torque bound is a claim only with a declared limit; without one the full plan
        # still reports it, the verdict plan skips it (it cannot change the status).
        if limit is None and ctx.plan is Plan.VERDICT:
            return cert
        return _with_torque(spec, cert, ff)

    def meets(cert: CommonCertificate) -> CommonCertificate | None:
        # A margin's claim at [1, k] with every requirement (docs/verdicts.md#speed-margin):
        # its torque bound at k, and a region of its own P for requirements.min_region.
        if limit is not None:
            cert = _with_torque(spec, cert, ff)
        if spec.requirements.min_region is not None and cert.level is None:
            cert = _region_of_local(search, cert) or cert
            if limit is not None:
                cert = _with_torque(spec, cert, ff)
        return None if _requirements_unmet(spec, cert) else cert

    reason = ""
    cert: CommonCertificate | None = None
    local = _local_rate(search, one)
    local_proof = None if isinstance(local, str) else local[2]
    local_rate: float | None = None
    if isinstance(local, str):
        reason = f"no common quadratic Lyapunov function proved at any positive rate: {local}"
    else:
        ub, local_j, local_cert = local
        local_rate = float(local_cert.alpha)
        if spec.initial_state is not None:
            failure = "no region certificate holds the initial error (at any rate)"
            for region in _rate_with_region(search, one, ub, local_j):
                proved = _prove(search, one, region)
                if isinstance(proved, CommonCertificate):
                    cert = torqued(proved)
                    break
                failure = f"exact re-verification of the region failed: {proved}"
        else:
            failure = "the local certificate proves no region of positive size"
            own = _region_of_local(search, local_cert)
            cert = torqued(own) if own is not None else None
        if cert is None:
            reason = failure
    if cert is not None and limit is not None and cert.initial_error_inside:
        # The torque bound is then a claim: make it the least one at the proved rate.  Without
        # a limit the region stays the one the search shaped for the initial error (the larger
        # Ω, a stronger claim of attraction); its torque bound is only reported.
        cert = _least_torque(search, cert, search.feedforward_bounds())
    holds = False
    proved_rate: float | None = None
    if cert is not None:
        unmet = _requirements_unmet(spec, cert)
        holds = not unmet
        reason = unmet or reason
    if not holds:
        # The verdict plan's first search (the docstring): the requirement itself.
        if quick is None:
            quick, solves = _certify_at(spec)
            search.solves += solves
        if isinstance(quick, CommonCertificate):
            cert, holds = quick, True
            proved_rate = float(cert.alpha)
    # What the certified rate (and the torque bound, the region) holds at: the declared speed.
    decay_rate_at = (
        margin_at(spec, proved_claim(spec, cert)) if holds and cert is not None else None
    )
    hint = cert.e23_bound if cert is not None and cert.e23_bound > 0 else None
    margin_cert: CommonCertificate | None = None
    speed_margin: float | None = None
    capped = False
    speed_margin_at: MarginAt | None = None
    margin_reason: str | None = None
    # The verdict plan searches no speed margin: its record has none of the margin's keys.
    omitted = frozenset() if ctx.plan is Plan.FULL else _MARGIN_KEYS
    if ctx.plan is Plan.FULL and spec.plant is not None:
        margin_reason = PLANT_NOT_COVERED
    elif ctx.plan is Plan.FULL:
        # The fixed-P bracket from below starts at the declared speed's proof: the region's
        # with an initial state, else the local one (the margin's claim is then local).
        start = (cert if spec.initial_state is not None else local_proof) if holds else None
        margin, capped, margin_cert = _speed_margin(search, holds, alpha_req, meets, hint, start)
        speed_margin = float(margin)
        # What the margin holds at: its own proof, or the declared speed's (k = 1).
        at = margin_cert if margin_cert is not None else (cert if holds and margin else None)
        speed_margin_at = margin_at(spec, proved_claim(spec, at) if at else None)
    shown = _Shown.of(cert)
    record = LmiRecord(
        method="common",
        local_decay_rate=local_rate,
        decay_rate=shown.decay_rate,
        speed_margin=speed_margin,
        speed_margin_capped=capped,
        region_level=shown.region_level,
        e23_bound=shown.e23_bound,
        region_e1_radius=shown.region_e1_radius,
        initial_error_inside=shown.initial_error_inside,
        certified_peak_wheel_torque=shown.certified_peak_wheel_torque,
        verified=shown.verified,
        min_pivot=shown.min_pivot,
        certificate=None,
        velocity_set=S.describe(),
        kappa=_sdp.KAPPA,
        margin=_sdp.MARGIN,
        lyapunov_matrix=shown.lyapunov_matrix,
        proved_rate=proved_rate,
        decay_rate_at=decay_rate_at,
        speed_margin_at=speed_margin_at,
        speed_margin_reason=margin_reason,
        solves=search.solves,
        solver_seconds=search.solver_seconds,
        cvxpy_seconds=search.wall_seconds,
        seconds=time.perf_counter() - t0,
        omitted=omitted,
    )
    speed = (
        f"speed margin ×{record.speed_margin:.4g} " + margin_text(record.speed_margin_at)
        if record.speed_margin is not None
        else "speed margin not searched"
        + (" (plant: box declared)" if spec.plant is not None else " (verdict plan)")
    )
    if holds and cert is not None:
        status = Status.CERTIFIED
        reason = f"common P proved exactly: {_claim_text(cert)}, {speed}"
        summary = f"α = {float(cert.alpha):.4g} 1/s" + (
            f" (local {local_rate:.4g})" if local_rate is not None else ""
        )
        if record.speed_margin is not None:
            summary += "; " + margin_tag(record.speed_margin, record.speed_margin_at)
    else:
        status = Status.NOT_CERTIFIED
        summary = (
            margin_tag(record.speed_margin, record.speed_margin_at)
            if record.speed_margin
            else "none"
        )
        if local_rate is not None:
            summary = f"local α = {local_rate:.4g} 1/s; " + summary
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=status,
        reason=reason,
        margin=summary,
        record=record,
        data=LmiProofs(
            certificate=cert, speed_certificate=margin_cert, local_certificate=local_proof
        ),
    )


def quick_test(spec: Spec, ctx: Context | None = None) -> AnalysisResult | None:
    """The verdict plan's cheap sufficient test: one solve at the requirement, proved exactly.

    The certified result of :func:`analyse` under the verdict plan when it proves the
    requirements, else None (the pipeline then tries the cheaper analyses before the full
    search, docs/verdicts.md#one-answer-per-input).
    """
    del ctx
    cert, solves = _certify_at(spec)
    return _verdict_result(spec, cert, solves) if isinstance(cert, CommonCertificate) else None


def _claim_text(cert: CommonCertificate) -> str:
    where = "holding the initial error" if cert.initial_error_inside else "local"
    return (
        f"rate {float(cert.alpha):.4g} 1/s on Ω = {{eᵀPe ≤ {float(cert.level or 0):.4g}}} "
        f"({where}, |e23| ≤ {float(cert.e23_bound):.3g})"
    )


@dataclass(frozen=True, slots=True)
class _Shown:
    """The record's numbers of the certificate it reports (nulls without one)."""

    decay_rate: float | None
    region_level: float | None
    e23_bound: float | None
    region_e1_radius: float | None
    initial_error_inside: bool | None
    certified_peak_wheel_torque: tuple[float, ...] | None
    verified: str
    min_pivot: float | None
    lyapunov_matrix: tuple[tuple[float, ...], ...] | None

    @classmethod
    def of(cls, cert: CommonCertificate | None) -> _Shown:
        if cert is None:
            return cls(None, None, None, None, None, None, "none", None, None)
        return cls(
            decay_rate=float(cert.alpha),
            region_level=float(cert.level) if cert.level is not None else None,
            e23_bound=float(cert.e23_bound),
            region_e1_radius=_e1_radius(cert),
            initial_error_inside=cert.initial_error_inside,
            certified_peak_wheel_torque=(float(cert.torque_bound),) * 3
            if cert.torque_bound is not None
            else None,
            verified="exact",
            min_pivot=float(cert.min_pivot),
            lyapunov_matrix=tuple(tuple(row) for row in cert.P_float().tolist()),
        )


#: The keys of the speed margin's claim, which the verdict plan does not search.
_MARGIN_KEYS = frozenset({"speed_margin_at", "speed_margin_reason"})


def _verdict_result(spec: Spec, cert: CommonCertificate, solves: int = 1) -> AnalysisResult:
    """The verdict plan's result when the solve at the requirement proves it.

    ``solves`` is the number of solves made (0 when the structured candidate was proved).

    It reports what was proved (``proved_rate``: the required rate, or the rate floor) and the
    certificate's region and torque bound, never a maximised rate: ``decay_rate``,
    ``local_decay_rate`` and ``speed_margin`` are the full plan's numbers, null here.
    """
    shown = _Shown.of(cert)
    record = LmiRecord(
        method="common",
        local_decay_rate=None,
        decay_rate=None,
        speed_margin=None,
        speed_margin_capped=False,
        region_level=shown.region_level,
        e23_bound=shown.e23_bound,
        region_e1_radius=shown.region_e1_radius,
        initial_error_inside=shown.initial_error_inside,
        certified_peak_wheel_torque=shown.certified_peak_wheel_torque,
        verified=shown.verified,
        min_pivot=shown.min_pivot,
        certificate=None,
        velocity_set=cert.velocities.describe(),
        kappa=_sdp.KAPPA,
        margin=_sdp.MARGIN,
        lyapunov_matrix=shown.lyapunov_matrix,
        proved_rate=float(cert.alpha),
        decay_rate_at=None,
        speed_margin_at=None,
        speed_margin_reason=None,
        solves=solves,
        omitted=_MARGIN_KEYS | {"decay_rate_at"},
    )
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=Status.CERTIFIED,
        reason=f"common P proved exactly at the required rate: {_claim_text(cert)}",
        margin=f"α ≥ {float(cert.alpha):.4g} 1/s (verdict plan)",
        record=record,
        data=LmiProofs(certificate=cert),
    )


#: The e23 interval of :func:`certify_at` with an initial state: b = 5/4·|e0,23| + 1/100 [rad/s].
#: The region must hold e0, so b > |e0,23|; a wider interval makes every vertex condition
#: harder.  On the paper's case the full search settles at b ≈ 1.19·|e0,23|.
VERDICT_B_FACTOR = Fraction(5, 4)
VERDICT_B_OFFSET = Fraction(1, 100)


def certify_at(
    spec: Spec, alpha: float | None = None, e23_bound: Fraction | None = None
) -> CommonCertificate | str:
    """One LMI solve at a fixed rate, proved exactly: the ``--metric verdict`` of sweeps.

    Solves the common-P problem once at α = ``alpha`` (default: the requirement, at least
    :data:`RATE_FLOOR`) and proves the result exactly, with the region holding the initial error
    when one is declared (e23 interval b = ``e23_bound``, default 5/4·|e0,23| + 1/100) and the
    torque bound checked against the limit when one is declared.  Returns the certificate or
    the reason there is none.  Its certificates are proved like :func:`analyse`'s, by the same
    exact conditions.  It may say "not certified" where the full search, which also moves b
    and α, succeeds; and it may certify a requirement that lies just above the last point of
    :func:`analyse`'s rate grid (within one step of 2⁻¹⁰ of α_ub), which solves at the grid's
    rates only.

    With an initial state a structured candidate P (:func:`_lyapunov_candidate`) is tried
    before the solve; when it is proved exactly and meets every requirement no solve is made.
    """
    return _certify_at(spec, alpha, e23_bound)[0]


def _certify_at(
    spec: Spec, alpha: float | None = None, e23_bound: Fraction | None = None
) -> tuple[CommonCertificate | str, int]:
    """:func:`certify_at`, with the number of solves it made (0 when the candidate proves it)."""
    # The proof claims α rounded down to a multiple of 2⁻⁴⁰ (exact.dyadic_floor): solving 2⁻³⁹
    # above the requirement keeps the proved rate at or above it.
    a = (
        max(float(spec.requirements.min_decay_rate), RATE_FLOOR) + 2.0**-39
        if alpha is None
        else alpha
    )
    search = _Search(spec, velocity_set(spec.trajectory))
    one = (Fraction(1),)

    def meets(cert: CommonCertificate) -> CommonCertificate | str:
        if spec.limits is not None:
            cert = _with_torque(spec, cert, search.feedforward_bounds())
        unmet = _requirements_unmet(spec, cert)
        return unmet if unmet else cert

    if spec.initial_state is None:
        out = search.rate(one, Fraction(0), a)
        if not out.ok:
            return out.message, search.solves
        found = search.found(out, a, Fraction(0), None)
        cert = _prove(search, one, found)
        if isinstance(cert, str):
            return cert, search.solves
        own = _region_of_local(search, cert)
        cert = own if own is not None else cert
    else:
        e0 = spec.initial_error()
        assert e0 is not None
        b = (
            e23_bound
            if e23_bound is not None
            else VERDICT_B_FACTOR * Fraction(abs(float(e0[5]))) + VERDICT_B_OFFSET
        )
        b = Fraction(b).limit_denominator(1 << 30)
        # A structured candidate first (no solve): when it is proved and meets every
        # requirement it is the answer; otherwise the solve decides, as without it.
        try:
            candidate = _lyapunov_candidate(search, one, b, a)
        except NUMERIC_ERRORS:  # the structured candidate meets bad numbers: solve instead
            candidate = None
        if candidate is not None:
            proved = _prove(search, one, candidate)
            if isinstance(proved, CommonCertificate):
                done = meets(proved)
                if isinstance(done, CommonCertificate):
                    return done, 0
        out = search.region(one, b, a)
        if not out.ok or out.value is None:
            return out.message or "no region certificate at this rate", search.solves
        if out.value > 1.0 - _INSIDE_SLACK:
            return (
                "the region at this rate and e23 interval does not hold the initial error",
                search.solves,
            )
        proved = _prove(search, one, search.found(out, a, b, 1.0))
        if isinstance(proved, str):
            return proved, search.solves
        cert = proved
    return meets(cert), search.solves
