"""The pipeline: ``check(spec) → CheckResult``, the one evaluation path.  No I/O.

``omnicert check``, both sweep metrics, ``verify``'s spec checks and the Python API all call
:func:`check` (docs/verdicts.md#one-answer-per-input).  The package, by concept:

- :mod:`~omnicert.pipeline.run`: :func:`check` and its plans (full, verdict);
- :mod:`~omnicert.pipeline.result`: :class:`CheckResult` and its JSON (docs/verdicts.md#json);
- :mod:`~omnicert.pipeline.verdict`: the verdict of the analyses' results;
- :mod:`~omnicert.pipeline.versions`: the versions of the solver stack (importlib.metadata);
- :mod:`~omnicert.pipeline.figure_data`: what only report figures need, computed on request;
- :mod:`~omnicert.pipeline.speed_grid`, :mod:`~omnicert.pipeline.schemas`: the report's speed
  grid, and the JSON Schemas of the output.
"""

from __future__ import annotations

from omnicert._version import SCHEMA_VERSION
from omnicert.analyses.context import Plan
from omnicert.pipeline.result import CheckResult
from omnicert.pipeline.run import ANALYSES, Progress, check

__all__ = ["ANALYSES", "SCHEMA_VERSION", "CheckResult", "Plan", "Progress", "check"]
