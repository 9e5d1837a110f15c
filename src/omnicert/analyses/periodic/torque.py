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
from typing import Any

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.records import AnalysisResult, Status
from omnicert.core.spec import Spec
from omnicert.proofs.periodic import PeriodicCertificate
from omnicert.proofs.torque import periodic_torque_bound

__all__ = ["TORQUE_KEY", "with_torque_bound"]

#: Key of the proved bound [N m] (a Fraction) in the periodic result's ``data``.
TORQUE_KEY = "torque_bound"


def with_torque_bound(spec: Spec, result: AnalysisResult, ctx: Context) -> AnalysisResult:
    """``result`` with the certified torque bound over its certificate's Ω(t), when wanted.

    The bound is over the certificate the result reports (the region, or the local one at
    c → 0), at its largest speed factor.  It goes to ``record["certified_peak_wheel_torque"]``
    (one value per wheel, as the common LMI's) and, exact, to ``data["torque_bound"]``.
    """
    cert = result.data.get("certificate") if result.status is Status.CERTIFIED else None
    if not isinstance(cert, PeriodicCertificate):
        return result
    if spec.limits is None and ctx.plan is not Plan.FULL:
        return result  # no claim depends on it
    bound: Fraction = periodic_torque_bound(spec, cert.P, cert.level, max(cert.factors))
    record: dict[str, Any] = dict(result.record)
    record["certified_peak_wheel_torque"] = [float(bound)] * 3
    data = dict(result.data)
    data[TORQUE_KEY] = bound
    return replace(result, record=record, data=data)
