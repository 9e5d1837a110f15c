"""Robust tube, the search: the heading tube, then the periodic P(t) of the planar tube (floats).

The conditions are those :func:`omnicert.proofs.robust_tube.prove_tube` proves
(docs/methods/robust.md#tube); here the solver finds P_k, Y_k and the multipliers on the
uniform phase grid, one SDP per rate tried, and only the solution is proved exactly
(docs/methods/periodic.md#search-economy).

- The heading tube is the invariant ellipsoid of
  :func:`~omnicert.analyses.robust.search.heading_stage` for a unit disturbance, scaled: a
  certificate (P_z, μ, level) for |d_z| ≤ 1 is one for |d_z| ≤ δ with (P_z, δ²μ, δ²level) (the
  congruence diag(I, δ) of the decrease condition), so one small SDP serves every disturbance bound.
- The planar tube minimises the largest planar extent t ≥ λmax((P_k⁻¹)_xy) over the grid, at a
  rate α given as a fraction of the box's slowest Floquet rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from omnicert.analyses.robust.search import Heading, heading_stage
from omnicert.core.error_dynamics import error_matrix
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import round_dyadic, round_symmetric
from omnicert.proofs.robust import HeadingCertificate, RobustProblem, RobustRejected
from omnicert.proofs.robust_response import Candidate, heading_items, position_items
from omnicert.proofs.robust_tube import (
    XY,
    GridBounds,
    TubeCertificate,
    heading_extents,
    planar_vertices,
    required_coefficients,
    tube_radii,
    verify_tube_lmis,
)
from omnicert.proofs.taylor import sup_of_roots

__all__ = ["GRID", "RATE_FRACTIONS", "TubeOutcome", "search_tube", "unit_heading"]

FloatArray = npt.NDArray[np.float64]

#: Intervals of the tube's periodic P(t) (a divisor of the candidate's 128).
GRID = 16
#: Rates α of the planar tube tried in turn, as fractions of the slowest Floquet rate of the box's
#: vertices, until one is proved: the tube's size grows like 1/α at a fixed slack, and a rate
#: near the Floquet rate leaves no slack on 16 intervals (0.5 has no solution on the Table 1
#: lemniscate, 0.35 has, with a radius of 0.22 mm).
RATE_FRACTIONS = (0.35, 0.2, 0.1)
#: Margin of the decrease conditions, in the units of P (δ̃ = δ/σ, level 1): far above the
#: solver's tolerance, far below the conditions' own size (α·P ≈ 10⁻³ on the two committed cases).
MARGIN = 1e-6
_ROUND_BITS = 48
#: Multipliers are raised by this factor before the proof (a larger μ only helps the decrease
#: condition, and the level keeps 10⁻⁶ of room).
_MU_BUMP = 1 + 1e-7
#: The claimed bounds are the branch and bound's, raised by this factor: the proof's own branch
#: and bound then stops below them.
_CLAIM_ROOM = Fraction(1) + Fraction(1, 10**6)
#: The least heading disturbance bound used (when the defect's is exactly 0) [rad/s²].
_TINY = Fraction(1, 2**60)


def unit_heading(problem: RobustProblem) -> Heading | None:
    """The heading tube for |d_z| ≤ 1 (module docstring)."""
    return heading_stage(problem, Fraction(1))


def _scaled(base: Heading, delta: Fraction) -> HeadingCertificate:
    return HeadingCertificate(
        base.Pz, base.alpha, base.mu * delta * delta, base.level * delta * delta
    )


def _round_up(x: Fraction, bits: int = 40) -> Fraction:
    """A short dyadic ≥ x (relative step 2⁻ᵇⁱᵗˢ)."""
    if x <= 0:
        return Fraction(0)
    e = math.floor(math.log2(float(x))) - bits
    step = Fraction(2) ** e
    return math.ceil(x / step) * step


def _unit(n: int, i: int, c: float = 1.0) -> FloatArray:
    v = np.zeros((1, n))
    v[0, i] = c
    return v


@dataclass(frozen=True, slots=True)
class TubeOutcome:
    """A proved tube certificate, and what the search spent."""

    certificate: TubeCertificate
    solves: int
    radius: Fraction


def _solve(
    problem: RobustProblem,
    chord_points: list[tuple[float, float, float]],
    inv_h: list[float],
    force: list[Fraction],
    r3: list[Fraction],
    sigma: Fraction,
    alpha: float,
) -> tuple[list[np.ndarray], list[np.ndarray], list[float]] | None:
    """P_k, Y_k, μ_k of the planar tube at rate α (the conditions of proofs.robust_tube)."""
    spec = problem.spec
    n = len(force)
    prob = _sdp.LmiProblem.empty()
    P = [prob.matrix(4) for _ in range(n)]
    Y = [prob.matrix(4) for _ in range(n)]
    mu = [prob.matrix(1) for _ in range(n)]
    t = prob.matrix(1)
    xy = np.ix_(XY, XY)
    robots = [(th, th.robot(spec.robot)) for th in planar_vertices(problem)]
    I4 = np.eye(4)
    W6 = np.zeros((4, 6))
    W6[:, :4] = I4
    const6 = np.zeros((6, 6))
    const6[:4, :4] = -MARGIN * I4
    one = np.array([[1.0]])
    for k in range(n):
        k1 = (k + 1) % n
        prob.lmi(-MARGIN * I4, [(P[k], 0.5 * I4, I4)])
        prob.lmi(-MARGIN * I4, [(Y[k], 0.5 * I4, I4)])
        prob.lmi(np.zeros((1, 1)), [(mu[k], 0.5 * one, one)])
        # 0 ≤ μ_k ≤ α(1 − 10⁻⁶): a relative 10⁻⁶ of room below α for the rounding of μ_k
        # (_MU_BUMP raises it by 10⁻⁷) before the exact proof checks 0 < μ_k ≤ α.
        prob.lmi(np.array([[alpha * (1 - 1e-6)]]), [(mu[k], -0.5 * one, one)])
        v0 = np.array(chord_points[k])
        v1 = np.array(chord_points[k1])
        f = float(force[k] / sigma)
        for theta, robot in robots:
            A0 = error_matrix(robot, spec.gains, v0)[xy]
            A1 = error_matrix(robot, spec.gains, v1)[xy]
            dA = A1 - A0
            prob.lmi(-MARGIN * I4, [(Y[k], 0.5 * I4, I4), (P[k1], dA, I4), (P[k], -dA, I4)])
            p1 = 1 / float(theta.d1)
            for Pe, ve in ((P[k], v0), (P[k1], v1)):
                for sign in (-1.0, 1.0):
                    s = ve + np.array([0.0, 0.0, sign * float(r3[k])])
                    A = error_matrix(robot, spec.gains, s)[xy]
                    U = np.zeros((4, 6))
                    U[:, :4] = A + 0.5 * alpha * I4
                    U[2, 4] = U[3, 5] = p1 * f
                    prob.lmi(
                        const6,
                        [
                            (Pe, -U, W6),
                            (P[k1], -0.5 * inv_h[k] * W6, W6),
                            (P[k], 0.5 * inv_h[k] * W6, W6),
                            (Y[k], -0.125 * W6, W6),
                            (mu[k], _unit(6, 4, 0.5), _unit(6, 4)),
                            (mu[k], _unit(6, 5, 0.5), _unit(6, 5)),
                        ],
                    )
    # (P_k⁻¹)_xy ⪯ t I: [[P_k, [ê1 ê2]], [·, t I₂]] ⪰ 0 (Schur complement).
    const6e = np.zeros((6, 6))
    const6e[4, 0] = const6e[0, 4] = const6e[5, 1] = const6e[1, 5] = 1.0
    for k in range(n):
        prob.lmi(
            const6e,
            [
                (P[k], 0.5 * W6, W6),
                (t, _unit(6, 4, 0.5), _unit(6, 4)),
                (t, _unit(6, 5, 0.5), _unit(6, 5)),
            ],
        )
    prob.minimise_trace(t, 1.0)
    # "optimal_inaccurate" too: the solution only steers, the exact proof decides.
    status, x, _ = prob.solve(max_iter=300)
    if status not in ("optimal", "optimal_inaccurate") or x is None:
        return None
    return (
        [prob.value(x, v) for v in P],
        [prob.value(x, v) for v in Y],
        [float(prob.value(x, v)[0, 0]) for v in mu],
    )


def search_tube(
    problem: RobustProblem,
    cand: Candidate,
    gb: GridBounds,
    base: Heading,
    floquet_rate: float,
) -> TubeOutcome | str:
    """The tube of the module docstring for ``cand``, proved; or why none was found."""
    n = gb.chord.n
    p3_max = max(1 / t.d3 for t in problem.thetas)
    p1_max = max(1 / t.d1 for t in problem.thetas)
    delta_z = max(_round_up(p3_max * max(gb.force_z)), _TINY)
    heading = _scaled(base, delta_z)
    b_z, h_z = heading_extents(heading)
    force_exact, r3_exact = required_coefficients(problem, gb, b_z)
    force = [_round_up(x) for x in force_exact]
    r3 = [_round_up(x) for x in r3_exact]
    biggest = p1_max * max(force)
    sigma = Fraction(2) ** math.ceil(math.log2(float(biggest))) if biggest > 0 else Fraction(1)
    points = [tuple(float(c) for c in gb.chord.point(k)) for k in range(n)]
    inv_h = [float(x) for x in gb.chord.inv_h]
    why = "no tube found"
    for solves, fraction in enumerate(RATE_FRACTIONS, start=1):
        alpha = fraction * floquet_rate
        sol = _solve(problem, points, inv_h, force, r3, sigma, alpha)  # type: ignore[arg-type]
        if sol is None:
            why = f"the tube's SDP has no solution at α = {alpha:.4g} 1/s"
            continue
        Pf, Yf, muf = sol
        tube = TubeCertificate(
            cand,
            heading,
            delta_z,
            sigma,
            Fraction(alpha).limit_denominator(1 << 20),
            tuple(round_symmetric(M, _ROUND_BITS) for M in Pf),
            tuple(round_symmetric(M, _ROUND_BITS) for M in Yf),
            tuple(round_dyadic(max(x, 0.0) * _MU_BUMP + 1e-13, _ROUND_BITS) for x in muf),
            tuple(force),
            tuple(r3),
            Fraction(0),
            Fraction(0),
        )
        try:
            verify_tube_lmis(problem, tube, gb.chord)
            radii = tube_radii(tube)
        except RobustRejected as exc:
            why = f"the tube at α = {alpha:.4g} 1/s is not proved: {exc}"
            continue
        sub = cand.intervals // n
        items = [
            (q, max(radii[j // sub], radii[(j // sub + 1) % n]))
            for j, q in enumerate(position_items(cand))
        ]
        pos = _round_up(sup_of_roots(items, cand.k) * _CLAIM_ROOM)
        heads = [(q, h_z) for q in heading_items(cand)]
        head = _round_up(sup_of_roots(heads, cand.k) * _CLAIM_ROOM)
        done = replace(tube, position_error=pos, heading_error=head)
        return TubeOutcome(done, solves, max(radii))
    return why
