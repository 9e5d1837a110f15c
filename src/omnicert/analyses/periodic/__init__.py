"""Periodic Lyapunov certificates V(t, e) = eᵀP(t)e, P periodic, searched in floats, proved exactly.

P(t) is piecewise linear on a grid of the period's phase; the interval conditions, the cascade
fast path and the 6-dimensional seeds are derived in docs/methods/periodic.md.  By concept:

- :mod:`.conditions`: float twins of the exact conditions (rates, e23 bounds, speeds);
- :mod:`.cascade`: the reduced (x, y) problem and the assembly of the cascade fast path;
- :mod:`.seeded` and :mod:`.seeds`: the 6-dimensional path and its seeds;
- :mod:`.proof`: rounding and the exact proof, the region of a local certificate;
- :mod:`.search`: the adaptive search for the largest local rate;
- :mod:`.region`: regions holding a declared initial error;
- :mod:`.margin`: speed margins;
- :mod:`.analysis`: the analysis entry :func:`analyse`;
- :mod:`.torque`: the certified torque bound added to its result.

Every certificate is proved by :func:`omnicert.proofs.periodic.verify_periodic` (re-exported
here), from the decimal inputs and the rigorous chord data, by exact LDLᵀ.
"""

from omnicert.analyses.periodic.analysis import analyse, proved_claim
from omnicert.analyses.periodic.margin import (
    certificate_speed_margin,
    search_speed_margin,
    seeded_speed_margin,
)
from omnicert.analyses.periodic.proof import SearchLog, region_of_local
from omnicert.analyses.periodic.region import search_region_rate, search_seeded_region
from omnicert.analyses.periodic.search import search_goal, search_local_rate
from omnicert.analyses.periodic.seeded import search_seeded_rate
from omnicert.analyses.periodic.seeds import FloquetSeed, floquet_seed, lyapunov_seed
from omnicert.proofs.periodic import (
    ChordCache,
    ChordData,
    PeriodicCertificate,
    PeriodicVerification,
    chord_data,
    scale_chord,
    verify_periodic,
)

__all__ = [
    "ChordCache",
    "ChordData",
    "FloquetSeed",
    "PeriodicCertificate",
    "PeriodicVerification",
    "SearchLog",
    "analyse",
    "certificate_speed_margin",
    "chord_data",
    "floquet_seed",
    "lyapunov_seed",
    "proved_claim",
    "region_of_local",
    "scale_chord",
    "search_goal",
    "search_local_rate",
    "search_region_rate",
    "search_seeded_rate",
    "search_seeded_region",
    "search_speed_margin",
    "seeded_speed_margin",
    "verify_periodic",
]
