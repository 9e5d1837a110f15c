"""What a proved common-P certificate establishes, and which declared requirements it misses.

The claim (:class:`omnicert.proofs.requirements.ProvedClaim`) is what a margin or the verdict
rests on (docs/verdicts.md#speed-margin); a certificate meets the spec when its rate, torque
bound and region meet every declared requirement.
"""

from __future__ import annotations

from omnicert.core.spec import Spec
from omnicert.proofs.common import CommonCertificate
from omnicert.proofs.requirements import ProvedClaim, claim_of, min_region_held

__all__ = ["proved_claim"]


def _requirements_unmet(spec: Spec, cert: CommonCertificate) -> str:
    """Why ``cert`` does not meet the spec's requirements, or "" when it does."""
    min_rate = spec.requirements.min_decay_rate
    if cert.alpha < min_rate:
        return (
            f"certified rate {float(cert.alpha):.6g} 1/s is below the required "
            f"{float(min_rate):g} 1/s"
        )
    limit = spec.limits.wheel_torque if spec.limits is not None else None
    if limit is not None and (cert.torque_bound is None or cert.torque_bound > limit):
        bound = "none" if cert.torque_bound is None else f"{float(cert.torque_bound):.4g} N m"
        return f"certified torque bound {bound} over Ω exceeds the limit {float(limit):g} N m"
    radius = spec.requirements.min_region
    if radius is not None and not min_region_held(spec, [cert.P], cert.level):
        return f"Ω does not hold the ball ‖e1‖ ≤ {float(radius):g} m of requirements.min_region"
    return ""


def proved_claim(spec: Spec, cert: CommonCertificate) -> ProvedClaim:
    """What a proved common certificate establishes, for :mod:`omnicert.proofs.requirements`."""
    return claim_of(spec, cert, [cert.P])
