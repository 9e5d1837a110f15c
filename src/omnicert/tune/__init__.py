"""``omnicert tune``: gains with the largest certified objective, proved exactly.

The how-to is docs/howto/tune.md.

- :mod:`~omnicert.tune.space`: gains ↔ log-gain variables, bounds, exact decimals;
- :mod:`~omnicert.tune.objective`: the objectives, read off pipeline results;
- :mod:`~omnicert.tune.search`: CMA-ES and the random-search baseline, budgets in evaluations;
- :mod:`~omnicert.tune.output`: the tuned gains.yaml (round-trip), the HTML report, the plot;
- :mod:`~omnicert.tune.run`: search, then write, re-load and check the result from scratch.
"""

from __future__ import annotations

from omnicert.tune.objective import Objective, Scoring
from omnicert.tune.run import FILES, TuneOptions, TuneOutcome, tune
from omnicert.tune.search import Method
from omnicert.tune.space import Structure

__all__ = [
    "FILES",
    "Method",
    "Objective",
    "Scoring",
    "Structure",
    "TuneOptions",
    "TuneOutcome",
    "tune",
]
