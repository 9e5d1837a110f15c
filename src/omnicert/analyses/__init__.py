"""The analyses of DESIGN.md: pure functions from a validated spec to a result record.

Sibling analyses never import each other; they share only :mod:`omnicert.analyses.base`
(result records and the speed-factor grid) and, for the LMI methods,
:mod:`omnicert.analyses._sdp` (the only cvxpy importer).
"""
