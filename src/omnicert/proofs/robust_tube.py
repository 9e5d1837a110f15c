"""Exact proof of the robust tube: the box's errors end near the forced response, periodically.

docs/methods/robust.md#tube derives every condition; in short, for the candidate ẽ(t, u) of
:mod:`omnicert.proofs.robust_response` and δ = e − ẽ, every robot of the box (heading channel
decoupled) obeys δ̇1 = δ2,

    D′δ̇2 = −(I + K1)δ1 − (R + K2 − a′G(x2* + ẽ2 + δ23ê3))δ2 + W(t, u),

whose heading part (δ13, δ23) is a linear time-invariant system of its own, and whose planar
part (δ11, δ12, δ21, δ22) is linear given δ23.  The proof:

1. **The defect.** On every candidate interval ‖(W_x, W_y)‖ and |W_z| are bounded
   (:func:`~omnicert.proofs.robust_response.interval_bounds`).
2. **The heading tube.** Z = {δ_zᵀP_zδ_z ≤ level} with the heading decrease condition at every
   p3 vertex for the disturbance p3·W_z (:func:`omnicert.proofs.robust.verify_heading`): the
   linear heading error enters Z in finite time from anywhere and stays; there |δ23| ≤ b_z and
   |δ13| ≤ h_z.
3. **The planar tube.** Once δ_z ∈ Z, with s = (chord₁, chord₂, chord₃ + r) the reference
   velocity's chord on the tube's grid and |r| ≤ r3,k, δ_xy obeys

       δ̇_xy = A_xy(θ, s)δ_xy + [0; p1 f],   f = W_xy + a′(−s2*, s1*)δ23,  s* = x2* + ẽ2,

   and the declared F_k must hold ‖f‖ on interval k: the defect's bound plus
   a′·‖(s1*, s2*)‖·b_z, and r3,k the chord's yaw remainder + sup|ẽ23| + b_z.  V = δ̃ᵀP(t)δ̃,
   δ̃ = δ_xy/σ, P(t) piecewise linear and periodic on the uniform phase grid
   (docs/methods/periodic.md#interval-condition): at both ends of every interval, every
   (p1, g) vertex and both signs of r,

       −[[ΔP_k/h + AᵀP_e + P_eA + αP_e + ¼Y_k, P_eẼ_k(θ)], [·, −μ_k I₂]] ≻ 0,
       Y_k ≻ 0,  Y_k + ΔA(θ)ᵀΔP_k + ΔP_kΔA(θ) ≻ 0,  μ_k ≤ α,

   Ẽ_k(θ) = [0; p1 F_k I₂]/σ: then V̇ ≤ −α(V − 1) for every δ_xy, so V → [0, 1] and the error
   enters, in finite time, and stays near ẽ(t, u) + {δ : V ≤ 1 + ε}, for every ε > 0.
4. **The bounds.** ‖e_xy(t)‖ ≤ ‖ẽ_xy(t, u)‖ + σ√λmax(P_k⁻¹) at the worse end of the interval
   (operator convexity of the inverse between grid points), bounded by branch and bound over
   the intervals (:func:`omnicert.proofs.taylor.sup_of_roots`); |e13| ≤ |ẽ13| + h_z.

Every matrix is rebuilt from the spec's decimals and the box's vertices, every condition is
proved by exact LDLᵀ, every bound of the candidate recomputed here from its data.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from flint import fmpq, fmpq_mat

from omnicert.core.plant import EffectiveParameters
from omnicert.core.spec import Spec
from omnicert.numeric.exact import prove_positive_definite, rational_matrix
from omnicert.numeric.numbers import sqrt_upper, to_fmpq, to_fraction
from omnicert.proofs.common import exact_error_matrix
from omnicert.proofs.periodic import ChordData, chord_data
from omnicert.proofs.robust import (
    HeadingCertificate,
    RobustProblem,
    RobustRejected,
    heading_decoupled,
    lambda_max_upper,
    verify_heading,
)
from omnicert.proofs.robust_response import (
    ANALYTIC_REFERENCES,
    Candidate,
    IntervalBounds,
    check_shape,
    heading_items,
    interval_bounds,
    position_items,
)
from omnicert.proofs.taylor import sup_of_roots

__all__ = [
    "XY",
    "GridBounds",
    "TubeCertificate",
    "TubeFacts",
    "grid_bounds",
    "heading_extents",
    "planar_vertices",
    "prove_tube",
    "required_coefficients",
    "tube_radii",
    "verify_tube_lmis",
]

#: Boxes of the branch and bound that proves a claimed bound (it stops once below the claim).
PROOF_BOXES = 20000


@dataclass(frozen=True, slots=True)
class TubeCertificate:
    """Every element the tube's claims rest on (what ``robust.tube`` in a certificate holds).

    Attributes
    ----------
    candidate
        ẽ(t, u) (its grid has a multiple of ``intervals`` intervals).
    heading
        The heading tube Z (P_z, α_z, μ_z, level).
    heading_disturbance
        The bound of |p3 W_z| its decrease condition uses [rad/s²].
    scale
        σ > 0 of δ̃ = δ_xy/σ.
    alpha
        α of the planar tube [1/s].
    P, Y
        P_k and Y_k (4×4, in δ̃) of the tube's grid.
    mu
        μ_k > 0, the disturbance multipliers.
    force
        F_k [N], the bound of the planar force f on each interval.
    yaw_remainder
        r3,k [rad/s] of each interval.
    position_error, heading_error
        The claimed steady-state bounds [m], [rad].
    """

    candidate: Candidate
    heading: HeadingCertificate
    heading_disturbance: Fraction
    scale: Fraction
    alpha: Fraction
    P: tuple[fmpq_mat, ...]
    Y: tuple[fmpq_mat, ...]
    mu: tuple[Fraction, ...]
    force: tuple[Fraction, ...]
    yaw_remainder: tuple[Fraction, ...]
    position_error: Fraction
    heading_error: Fraction

    @property
    def intervals(self) -> int:
        """Intervals of the tube's grid."""
        return len(self.P)


@dataclass(frozen=True, slots=True)
class GridBounds:
    """What each interval of the tube's grid needs (the maxima of its candidate intervals).

    Attributes
    ----------
    per_candidate
        :class:`~omnicert.proofs.robust_response.IntervalBounds` of every candidate interval.
    chord
        The reference's chord data on the tube's grid (:func:`omnicert.proofs.periodic.chord_data`).
    force_xy, force_z
        Largest defect bounds of each interval [N], [N m].
    spread
        Largest |ẽ2,i| of each interval.
    """

    per_candidate: tuple[IntervalBounds, ...]
    chord: ChordData
    force_xy: tuple[Fraction, ...]
    force_z: tuple[Fraction, ...]
    spread: tuple[tuple[Fraction, Fraction, Fraction], ...]


def grid_bounds(spec: Spec, cand: Candidate, intervals: int) -> GridBounds:
    """The defect and spread of every candidate interval, gathered on the tube's grid."""
    per = tuple(interval_bounds(spec, cand, j) for j in range(cand.intervals))
    sub = cand.intervals // intervals
    chord = chord_data(spec.trajectory, [Fraction(k, intervals) for k in range(intervals + 1)])
    fxy, fz, spread = [], [], []
    for k in range(intervals):
        part = per[k * sub : (k + 1) * sub]
        fxy.append(max(b.force_xy for b in part))
        fz.append(max(b.force_z for b in part))
        spread.append(tuple(max(b.spread[i] for b in part) for i in range(3)))
    return GridBounds(per, chord, tuple(fxy), tuple(fz), tuple(spread))  # type: ignore[arg-type]


def heading_extents(h: HeadingCertificate) -> tuple[Fraction, Fraction]:
    """(b_z, h_z): rational bounds of |δ23| and |δ13| on the heading set Z."""
    inv = h.Pz.inv()
    return (
        sqrt_upper(h.level * to_fraction(inv[1, 1])),
        sqrt_upper(h.level * to_fraction(inv[0, 0])),
    )


def required_coefficients(
    problem: RobustProblem, gb: GridBounds, b_z: Fraction
) -> tuple[list[Fraction], list[Fraction]]:
    """The least F_k and r3,k item 3 of the module docstring allows (rationals).

    |s_i*| ≤ max(|chord point|) + chord remainder + sup|ẽ2,i| on each interval (a chord's
    largest modulus is at an end).
    """
    a_max = max(t.a for t in problem.thetas)
    force, r3 = [], []
    for k in range(gb.chord.n):
        rem = gb.chord.remainders[k]
        s = gb.spread[k]
        ends = (gb.chord.point(k), gb.chord.point(k + 1))
        s1, s2 = (max(abs(ends[0][i]), abs(ends[1][i])) + rem[i] + s[i] for i in (0, 1))
        force.append(gb.force_xy[k] + a_max * sqrt_upper(s1 * s1 + s2 * s2) * b_z)
        r3.append(rem[2] + s[2] + b_z)
    return force, r3


def planar_vertices(problem: RobustProblem) -> list[EffectiveParameters]:
    """The θ-vertices with distinct (d1′, a′): A_xy and Ẽ depend on (p1, g) alone."""
    seen: dict[tuple[Fraction, Fraction], EffectiveParameters] = {}
    for t in problem.thetas:
        seen.setdefault((t.d1, t.a), t)
    return list(seen.values())


#: The planar errors (e11, e12, e21, e22): indices of e.
XY = (0, 1, 3, 4)


def _planar(A: fmpq_mat) -> fmpq_mat:
    out = fmpq_mat(4, 4)
    for i, a in enumerate(XY):
        for j, b in enumerate(XY):
            out[i, j] = A[a, b]
    return out


def _robots(problem: RobustProblem) -> list[tuple[EffectiveParameters, object]]:
    return [(t, t.robot(problem.spec.robot)) for t in planar_vertices(problem)]


def _frobenius_upper(M: fmpq_mat) -> Fraction:
    s = fmpq(0)
    for x in M.entries():
        s += x * x
    return sqrt_upper(to_fraction(s))


def verify_tube_lmis(problem: RobustProblem, tube: TubeCertificate, chord: ChordData) -> Fraction:
    """Prove item 3's conditions of the module docstring exactly; returns the least pivot.

    Raises
    ------
    RobustRejected
        Naming the first condition that fails.
    """
    spec = problem.spec
    n = tube.intervals
    alpha = to_fmpq(tube.alpha)
    quarter = fmpq(1, 4)
    pivots: list[Fraction] = []

    def pd(M: fmpq_mat, what: str) -> None:
        proof = prove_positive_definite(M)
        if not proof.positive_definite:
            raise RobustRejected(f"robust.tube.{what}")
        pivots.append(proof.min_pivot)

    for k in range(n):
        if tube.P[k].nrows() != 4 or tube.Y[k].nrows() != 4:
            raise RobustRejected(f"robust.tube.P, robust.tube.Y: interval {k} is not 4×4")
        pd(tube.P[k], f"P: P_{k} is not positive definite")
        if not 0 < tube.mu[k] <= tube.alpha:
            raise RobustRejected(f"robust.tube.disturbance_multipliers: interval {k} not in (0, α]")
    robots = _robots(problem)
    gains = spec.gains
    for k in range(n):
        k1 = (k + 1) % n
        P0, P1 = tube.P[k], tube.P[k1]
        dP = P1 - P0
        Y = tube.Y[k]
        pd(Y, f"Y: Y_{k} is not positive definite")
        v0, v1 = chord.point(k), chord.point(k + 1)
        shift = to_fmpq(chord.inv_h_err[k] * _frobenius_upper(dP))
        dP_h = dP * to_fmpq(chord.inv_h[k])
        r3 = tube.yaw_remainder[k]
        mu = to_fmpq(tube.mu[k])
        for theta, robot in robots:
            A0 = _planar(exact_error_matrix(robot, gains, v0))  # type: ignore[arg-type]
            A1 = _planar(exact_error_matrix(robot, gains, v1))  # type: ignore[arg-type]
            dA = A1 - A0
            pd(Y + dA.transpose() * dP + dP * dA, f"Y: Y_{k} + F2 is not positive definite")
            coef = to_fmpq(tube.force[k] / (theta.d1 * tube.scale))
            for Pe, ve in ((P0, v0), (P1, v1)):
                for sign in (-1, 1):
                    s = (ve[0], ve[1], ve[2] + sign * r3)
                    A = _planar(exact_error_matrix(robot, gains, s))  # type: ignore[arg-type]
                    top = dP_h + A.transpose() * Pe + Pe * A + alpha * Pe + quarter * Y
                    block = fmpq_mat(6, 6)
                    for i in range(4):
                        for j in range(4):
                            block[i, j] = -top[i, j]
                        block[i, i] -= shift
                    for c, row in enumerate((2, 3)):
                        for i in range(4):
                            block[i, 4 + c] = block[4 + c, i] = -coef * Pe[i, row]
                        block[4 + c, 4 + c] = mu
                    pd(block, f"P, Y, disturbance_multipliers: decrease condition on interval {k}")
    return min(pivots)


def tube_radii(tube: TubeCertificate) -> list[Fraction]:
    """R_k ≥ σ√λmax((P_k⁻¹)_xy) at every grid point, proved (rationals) [m].

    (P_k⁻¹)_xy is the block of the position errors (δ11, δ12), the first two of δ_xy.
    """
    out = []
    for k, P in enumerate(tube.P):
        inv = P.inv()
        sub = rational_matrix([[inv[0, 0], inv[0, 1]], [inv[1, 0], inv[1, 1]]])  # (δ11, δ12)
        lam = lambda_max_upper(sub)
        if lam is None:
            raise RobustRejected(f"robust.tube.P: the extent of P_{k} is not proved")
        out.append(tube.scale * sqrt_upper(lam))
    return out


@dataclass(frozen=True, slots=True)
class TubeFacts:
    """What :func:`prove_tube` proved.

    Attributes
    ----------
    position_error, heading_error
        The proved steady-state bounds [m], [rad].
    radius
        Largest tube radius max_k R_k [m] (the bound's share from the tube).
    heading_radius
        h_z [rad].
    min_pivot
        Smallest exact pivot.
    checks
        What was proved, one line each.
    """

    position_error: Fraction
    heading_error: Fraction
    radius: Fraction
    heading_radius: Fraction
    min_pivot: Fraction
    checks: tuple[str, ...]


def _declared(declared: Sequence[Fraction], needed: Sequence[Fraction], what: str) -> None:
    for k, (d, r) in enumerate(zip(declared, needed, strict=True)):
        if d < r:
            raise RobustRejected(
                f"robust.tube.{what}: interval {k} declares {float(d):.6g}, below the rigorous "
                f"{float(r):.6g}"
            )


def prove_tube(
    problem: RobustProblem, tube: TubeCertificate, gb: GridBounds | None = None
) -> TubeFacts:
    """Prove every element of ``tube`` (module docstring) from the spec; ``gb`` may be reused.

    Raises
    ------
    RobustRejected
        Naming the first element that is not proved.
    """
    spec = problem.spec
    box = spec.plant
    assert box is not None
    if not heading_decoupled(spec):
        raise RobustRejected("robust.tube: the heading channel is coupled; the tube needs it not")
    if spec.trajectory.period_ball() is None:
        raise RobustRejected("robust.tube: the reference is not periodic")
    if spec.trajectory.kind not in ANALYTIC_REFERENCES:
        raise RobustRejected(
            f"robust.tube: a {spec.trajectory.kind} reference has no Taylor series enclosure"
        )
    cand = tube.candidate
    why = check_shape(cand, box.uncertain)
    if why:
        raise RobustRejected(f"robust.tube.candidate.{why}")
    n = tube.intervals
    lengths = {len(tube.Y), len(tube.mu), len(tube.force), len(tube.yaw_remainder)}
    if n < 1 or lengths != {n} or cand.intervals % n:
        raise RobustRejected("robust.tube: the grid's lists differ in length or do not divide")
    if tube.scale <= 0 or tube.alpha <= 0:
        raise RobustRejected("robust.tube.scale, robust.tube.alpha: not positive")
    if gb is None or gb.chord.n != n:
        try:
            gb = grid_bounds(spec, cand, n)
        except ValueError as exc:  # an enclosure that is not finite
            raise RobustRejected(
                f"robust.tube.candidate: its defect is not enclosed ({exc})"
            ) from exc
    # 2. The heading tube.
    h = tube.heading
    p3_max = max(1 / t.d3 for t in problem.thetas)
    if tube.heading_disturbance < p3_max * max(gb.force_z):
        raise RobustRejected("robust.tube.heading.disturbance_bound: below p3·sup|W_z|")
    ok, hp = verify_heading(problem, tube.heading_disturbance, h.Pz, h.alpha, h.mu)
    if not ok:
        raise RobustRejected("robust.tube.heading: a heading decrease condition fails")
    if h.level <= h.mu / h.alpha:
        raise RobustRejected("robust.tube.heading.level: not above μ/α")
    b_z, h_z = heading_extents(h)
    # 3. The declared coefficients cover the rigorous ones.
    force, r3 = required_coefficients(problem, gb, b_z)
    _declared(tube.force, force, "force_bound")
    _declared(tube.yaw_remainder, r3, "yaw_remainder")
    pivot = min(hp, verify_tube_lmis(problem, tube, gb.chord))
    # 4. The bounds.
    radii = tube_radii(tube)
    sub = cand.intervals // n
    items = []
    for j, q in enumerate(position_items(cand)):
        k = j // sub
        items.append((q, max(radii[k], radii[(k + 1) % n])))
    pos = sup_of_roots(items, cand.k, max_boxes=PROOF_BOXES, target=tube.position_error)
    if pos > tube.position_error:
        raise RobustRejected(
            f"robust.tube.position_error: {1e3 * float(tube.position_error):.6g} mm is not "
            f"proved (branch and bound: {1e3 * float(pos):.6g} mm)"
        )
    head_items = [(q, h_z) for q in heading_items(cand)]
    head = sup_of_roots(head_items, cand.k, max_boxes=PROOF_BOXES, target=tube.heading_error)
    if head > tube.heading_error:
        raise RobustRejected("robust.tube.heading_error: not proved")
    checks = (
        f"robust: the tube's candidate response ({cand.intervals} intervals, degree "
        f"{cand.degree} in {', '.join(cand.names)}) has a force defect ≤ "
        f"{float(max(gb.force_xy)):.3g} N (xy), {float(max(gb.force_z)):.3g} N m (heading), "
        "by Taylor models in ball arithmetic",
        f"robust: the heading error enters |δ13| ≤ {float(h_z):.3g} rad, |δ23| ≤ "
        f"{float(b_z):.3g} rad/s around the candidate in finite time and stays",
        f"robust: a periodic P(t) on {n} intervals makes every robot's error enter the tube of "
        f"radius ≤ {1e3 * float(max(radii)):.3g} mm around the candidate in finite time "
        "(exact LDLᵀ at every vertex)",
        f"robust: tube bounds ‖(e11, e12)‖ ≤ {1e3 * float(tube.position_error):.6g} mm and "
        f"|e13| ≤ {math.degrees(float(tube.heading_error)):.6g}° (branch and bound)",
    )
    return TubeFacts(tube.position_error, tube.heading_error, max(radii), h_z, pivot, checks)
