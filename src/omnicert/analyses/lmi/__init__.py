"""LMI Lyapunov certificates V = eᵀPe common to every reference velocity, re-proved exactly.

One P for all time, with the decrease condition on every piece of the velocity set S ⊕ [−b, b]ê3
(docs/methods/common-lmi.md).  By concept:

- :mod:`.search`: the search's bookkeeping (the pieces of S, the solves), the exact proof of a
  solution, the local rate;
- :mod:`.region`: regions holding the initial error, the region of the local certificate;
- :mod:`.candidate`: the structured candidate P tried before the solve at the requirement;
- :mod:`.margin`: the speed margin;
- :mod:`.torque`: the torque bound a certificate carries, and the least one;
- :mod:`.claim`: what a proved certificate establishes, and the requirements it misses;
- :mod:`.analysis`: the analysis entry :func:`analyse`, :func:`quick_test` and
  :func:`certify_at`.

Everything the solver returns is re-proved from the decimal inputs in exact rational arithmetic
(:func:`omnicert.proofs.common.verify_common`, re-exported here) before this analysis may say
"certified".
"""

from omnicert.analyses.lmi.analysis import analyse, certify_at, quick_test
from omnicert.analyses.lmi.search import local_decay_rate
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.velocity_set import VelocitySet, velocity_set

__all__ = [
    "CommonCertificate",
    "VelocitySet",
    "analyse",
    "certify_at",
    "local_decay_rate",
    "quick_test",
    "velocity_set",
    "verify_common",
]
