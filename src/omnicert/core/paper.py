"""The counterexample to the paper's Proposition 8 test (standard library only).

The paper is "Dynamic Trajectory-Tracking Control of an Omnidirectional Mobile Robot Based on a
Passive Approach"; what it gets wrong is ``docs/paper-errata.md``.  The unsound analysis of the
paper's printed quantities cites this text in its reason, so the citation is written once and
spelled the same everywhere (the page by its title, :func:`omnicert.docs_ref.docs_ref`).
"""

from __future__ import annotations

from omnicert.docs_ref import docs_ref

__all__ = ["AUDIT_COUNTEREXAMPLE"]

AUDIT_COUNTEREXAMPLE = (
    f"{docs_ref('paper-errata.md#proposition-8')}: at ε = 0.05, x2* = 0, e1 = (1, 0, 0), "
    "e2 = (−0.28, 0, 0) "
    "the true V̇ of (26) is +19.53 while the printed bound claims V̇ ≤ −147.2 with γ3 = 16000 > 0, "
    "so the paper's test (γ3 > 0, Proposition 8) is not a valid certificate"
)
