"""The certified torque bound of a periodic certificate, added to the periodic method's result.

The bound itself, and why the grid points suffice, is
:func:`omnicert.proofs.torque.periodic_torque_bound` (docs/methods/periodic.md#torque-bound).
It is computed when a limit is declared (then it decides the claim: the periodic certificate
meets the spec only if the bound is within ``limits.wheel_torque``) and, under the full plan,
always, as the common LMI reports its own.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.records import AnalysisResult, PeriodicProofs, PeriodicRecord, Status
from omnicert.core.spec import Spec
from omnicert.proofs.torque import periodic_torque_bound

__all__ = ["with_torque_bound"]


def with_torque_bound(spec: Spec, result: AnalysisResult, ctx: Context) -> AnalysisResult:
    """``result`` with the certified torque bound over its certificate's Ω(t), when wanted.

    The bound is over the certificate the result reports (the region, or the local one at
    c → 0), at its largest speed factor.  It goes to the record's
    ``certified_peak_wheel_torque`` (one value per wheel, as the common LMI's) and, exact, to
    the proofs' ``torque_bound``.
    """
    proofs, record = result.data, result.record
    if result.status is not Status.CERTIFIED or not isinstance(proofs, PeriodicProofs):
        return result
    cert = proofs.certificate
    if cert is None or not isinstance(record, PeriodicRecord):
        return result
    if spec.limits is None and ctx.plan is not Plan.FULL:
        return result  # no claim depends on it
    bound: Fraction = periodic_torque_bound(spec, cert.P, cert.level, max(cert.factors))
    return replace(
        result,
        record=replace(record, certified_peak_wheel_torque=(float(bound),) * 3),
        data=replace(proofs, torque_bound=bound),
    )
