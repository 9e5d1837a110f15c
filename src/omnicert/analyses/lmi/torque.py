"""The certified torque bound a common-P certificate carries, and the certificate of least bound.

The bound over Ω is proved exactly from the spec and P (docs/methods/common-lmi.md#torque-bound);
with a declared limit and a region holding the initial error, one more solve minimises it at
the proved rate.
"""

from __future__ import annotations

from collections.abc import Iterator
from fractions import Fraction

from omnicert.analyses.lmi.claim import _requirements_unmet
from omnicert.analyses.lmi.search import _INSIDE_SLACK, _prove, _Search
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.proofs.common import CommonCertificate
from omnicert.proofs.torque_bound import certified_torque_bound, torque_scaling

__all__: list[str] = []


def _with_torque(
    spec: Spec, cert: CommonCertificate, ff: tuple[Fraction, Fraction] | None
) -> CommonCertificate:
    # The local certificate's region is a point: its torques are the feed-forward's.
    level = cert.level if cert.level is not None else Fraction(0)
    bound = certified_torque_bound(spec, cert.P, level, max(cert.factors), ff)
    return CommonCertificate(
        cert.P,
        cert.multipliers,
        cert.alpha,
        cert.e23_bound,
        cert.level,
        cert.factors,
        cert.velocities,
        cert.min_pivot,
        cert.initial_error_inside,
        bound,
    )


def _least_torque(
    search: _Search, cert: CommonCertificate, ff: tuple[Fraction, Fraction]
) -> CommonCertificate:
    """The region certificate of least torque bound at ``cert``'s rate, b and speed factors.

    ``cert`` holds the initial error and carries its torque bound.  One more solve (the
    ``torque`` problem of :mod:`omnicert.numeric.sdp`: minimise the S-procedure bound γ of the
    feedback torque over Ω at the proved rate and e23 interval, with Ω still holding e0), proved
    exactly like every certificate (docs/methods/common-lmi.md#torque-bound).  The optimum sits
    on the boundary of the decrease conditions; when its exact proof fails, the region problem
    is solved with the budget γ·(1 + δ) for δ in :data:`_TORQUE_BACKOFF` (its solutions are
    centred by minimising e0ᵀPe0) and the first one proved is taken.  The new certificate
    replaces ``cert`` only when its proved bound is smaller and it still meets every
    requirement; otherwise ``cert`` is returned.
    """
    spec = search.spec
    factors, b, alpha = cert.factors, cert.e23_bound, float(cert.alpha)
    out = search.least_torque(factors, b, alpha)
    if not out.ok or out.value is None:
        return cert
    gamma = out.value

    def tries() -> Iterator[_sdp.SolveOutcome]:
        yield out
        for g in _TORQUE_BACKOFF:  # solved only when the earlier ones' proofs fail
            budget = (torque_scaling(spec), gamma * g)
            yield search.region_budget(factors, b, alpha, budget)

    for attempt in tries():
        # The torque problem imposes e0ᵀPe0 ≤ 1 − 10⁻⁵ (its value is γ); a region solve's
        # value is max e0ᵀPe0.
        inside = attempt is out or (
            attempt.value is not None and attempt.value <= 1.0 - _INSIDE_SLACK
        )
        if not attempt.ok or not inside:
            continue
        proved = _prove(search, factors, search.found(attempt, alpha, b, 1.0))
        if isinstance(proved, str) or not proved.initial_error_inside:
            continue
        tight = _with_torque(spec, proved, ff)
        assert tight.torque_bound is not None and cert.torque_bound is not None
        if tight.torque_bound >= cert.torque_bound or _requirements_unmet(spec, tight):
            return cert
        return tight
    return cert


#: Relative torque budgets above the least one tried when the least one's proof fails.
_TORQUE_BACKOFF = (1.02, 1.1, 1.3)
