"""The analyses (docs/verdicts.md#analyses): pure functions from a validated spec to a record.

Sibling analyses never import each other; they share only :mod:`omnicert.analyses.records`
(result records and the speed-factor grid) and, for the LMI methods,
:mod:`omnicert.numeric.sdp` (the LMI problems, in cvxpy).
"""
