"""Equation identifiers of the paper and the errata of the math audit (standard library only).

The paper is "Dynamic Trajectory-Tracking Control of an Omnidirectional Mobile Robot Based on a
Passive Approach" (``shared/seed/omnidirectional-passive-tracking.md``); the audit is
``shared/math-audit.md``.  Results, reasons and reports cite these ids rather than free text, so
that a citation is written once and spelled the same everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["AUDIT_COUNTEREXAMPLE", "ERRATA", "PAPER_TITLE", "Erratum", "cite"]

PAPER_TITLE = (
    "Dynamic Trajectory-Tracking Control of an Omnidirectional Mobile Robot "
    "Based on a Passive Approach"
)

EQUATIONS: dict[str, str] = {
    "4": "robot model D q̈ + C(q̇) q̇ = B(φ) τ",
    "6": "computed-torque law",
    "23": "speed bound of Proposition 6: (λm(R) + λm(K2)) / a > ‖x2*‖",
    "25": "closed-loop tracking-error dynamics",
    "26": "Lyapunov candidate V",
    "27": "derivative of V along (25)",
    "28": "det P > 0 as a quadratic −γ1 ε² + γ2 ε + γ3 > 0",
    "29": "ETEDPOF controller of Proposition 8",
}


@dataclass(frozen=True, slots=True)
class Erratum:
    """One finding of the math audit that omnicert acts on."""

    key: str
    audit_section: str
    text: str


ERRATA: tuple[Erratum, ...] = (
    Erratum("C_dot", "Task 1", "C(q) uses φ where φ̇ is meant; omnicert uses C(q̇)."),
    Erratum("Ca_ydot", "Task 2", "Property 1: the entry 'y' of C_a must be ẏ."),
    Erratum("ct_law", "Task 3", "Law (6): q̈_d for q̇_d, C(q̇_d) and C_r(q̇_d) with velocities."),
    Erratum("half_factor", "Task 4", "C(t), J22* and R22* carry a/2, not a."),
    Erratum("eq27_K1", "Task 5", "In (27) ε wrongly multiplies the K1 cross term."),
    Erratum("P11", "Task 5", "P11 is ε(1 + λm(K1)), not λm(K1) + ε."),
    Erratum("gamma2_half", "Task 5", "γ2 of (28) is missing a factor ½ on its last term."),
    Erratum(
        "gamma3",
        "Task 5",
        "With V (26) det P → −λM(K1)²/4 < 0 as ε → 0: γ3 > 0 certifies nothing.",
    ),
)

AUDIT_COUNTEREXAMPLE = (
    "math-audit §5 (Task 5): at ε = 0.05, x2* = 0, e1 = (1, 0, 0), e2 = (−0.28, 0, 0) the true "
    "V̇ of (26) is +19.53 while the printed bound claims V̇ ≤ −147.2 with γ3 = 16000 > 0, so the "
    "paper's test (γ3 > 0, Proposition 8) is not a valid certificate"
)


def cite(equation: str) -> str:
    """Return the citation text ``eq. (N)`` for a paper equation, checking that it exists.

    Parameters
    ----------
    equation
        The paper's equation number, e.g. ``"23"``.
    """
    if equation not in EQUATIONS:
        raise KeyError(f"unknown paper equation {equation!r}")
    return f"eq. ({equation})"
