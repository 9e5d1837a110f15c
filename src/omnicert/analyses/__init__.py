"""The analyses (docs/verdicts.md#analyses): pure functions from a validated spec to a record.

Sibling analyses never import each other; they share only the modules below them:
:mod:`omnicert.analyses.records` (result records and the speed-factor grid),
:mod:`omnicert.analyses.context` (the plan and the facts shared within one check),
:mod:`omnicert.analyses.grid` (the largest index of a grid where a monotone test holds),
:mod:`omnicert.analyses.margins` (what a speed margin holds at, and its caps) and, for the LMI
methods, :mod:`omnicert.numeric.sdp` (the LMI problems, in cvxpy).
"""
