"""Linearised cross-check: Floquet multipliers (scipy) and frozen-time poles (numpy).

The package (docs/methods/floquet.md):

- :mod:`~omnicert.analyses.linearised.rates`: the affine error matrix A(s), the true decay
  rate of the linearised error dynamics by the reference's kind (exact eigenvalues,
  block-triangular circles, the integrated monodromy and its Floquet multipliers, the rest
  state of an aperiodic reference), :func:`spec_rate` (the rate a check shares) and
  :func:`decay_rate` (the rate at a speed factor);
- :mod:`~omnicert.analyses.linearised.frozen`: frozen-time poles, python-control's ``damp``
  written out in numpy, and its cross-check against python-control;
- :mod:`~omnicert.analyses.linearised.analysis`: the ``linearised`` analysis and its record.
"""

from __future__ import annotations

from omnicert.analyses.linearised.analysis import LINEARISED_KEYS, analyse
from omnicert.analyses.linearised.frozen import (
    FROZEN_SAMPLES,
    FrozenTimePoles,
    frozen_time_poles,
    python_control_crosscheck,
)
from omnicert.analyses.linearised.rates import (
    FLOQUET_ATOL,
    FLOQUET_RTOL,
    AffineErrorMatrix,
    FloquetResult,
    LinearisedRate,
    decay_rate,
    eigenvalue_rate,
    floquet,
    linearised_rate,
    spec_rate,
)

__all__ = [
    "FLOQUET_ATOL",
    "FLOQUET_RTOL",
    "FROZEN_SAMPLES",
    "LINEARISED_KEYS",
    "AffineErrorMatrix",
    "FloquetResult",
    "FrozenTimePoles",
    "LinearisedRate",
    "analyse",
    "decay_rate",
    "eigenvalue_rate",
    "floquet",
    "frozen_time_poles",
    "linearised_rate",
    "python_control_crosscheck",
    "spec_rate",
]
