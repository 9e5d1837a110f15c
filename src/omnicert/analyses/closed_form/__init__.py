"""Closed-form analyses: the paper's printed test (unsound) and the corrected V2 test.

The package (docs/methods/closed-forms.md):

- :mod:`~omnicert.analyses.closed_form.paper`: ``closed_form_paper``, eq. (23) and the γ's of
  eq. (28) exactly as printed, which certify nothing (docs/paper-errata.md#proposition-8), and
  the same formulas over a whole sweep grid (:func:`paper_columns`);
- :mod:`~omnicert.analyses.closed_form.corrected`: ``closed_form_corrected``, the float search
  of the corrected V2 certificate (docs/paper-errata.md#v2) and its speed margins;
- :mod:`omnicert.proofs.closed_form`: the exact proof of a V2 certificate, without which the
  corrected test never says "certified".
"""

from __future__ import annotations

from omnicert.analyses.closed_form.corrected import (
    analyse_corrected,
    pointwise_margin,
    v2_epsilon_limits,
)
from omnicert.analyses.closed_form.paper import (
    GainEigenvalues,
    analyse_paper,
    corrected_speed_bound_eq23,
    epsilon_interval,
    epsilon_interval_arrays,
    gamma3_speed_bound,
    gamma3_speed_bound_arrays,
    gamma_coefficients_printed,
    gamma_coefficients_v26,
    margin_from_bound,
    paper_columns,
    speed_bound_eq23,
)
from omnicert.proofs.closed_form import V2Certificate

__all__ = [
    "GainEigenvalues",
    "V2Certificate",
    "analyse_corrected",
    "analyse_paper",
    "corrected_speed_bound_eq23",
    "epsilon_interval",
    "epsilon_interval_arrays",
    "gamma3_speed_bound",
    "gamma3_speed_bound_arrays",
    "gamma_coefficients_printed",
    "gamma_coefficients_v26",
    "margin_from_bound",
    "paper_columns",
    "pointwise_margin",
    "speed_bound_eq23",
    "v2_epsilon_limits",
]
