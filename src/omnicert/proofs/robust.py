"""Exact proofs of the robust claims (``plant:``): the analysis and ``omnicert verify`` share them.

The searches of :mod:`omnicert.analyses.robust` find the matrices; everything that makes them a
proof is here, below the solvers (the import-layer contract in ``pyproject.toml``), so that the
analysis and ``omnicert verify`` run the same checks (docs/methods/robust.md, docs/threat-model.md):

- the box's effective-parameter vertices θ
  (:meth:`~omnicert.core.plant.ParameterBox.effective_vertices`) and the velocity set S
  (:mod:`omnicert.proofs.velocity_set`): the vertex pairs (θ, s) at which every decrease
  condition is proved (A(θ, s) is bi-affine, docs/methods/robust.md);
- ``robust_stability``: one P with A(θ, s)ᵀP + PA(θ, s) + 2αP ≺ 0 at every vertex pair;
- the disturbance bounds δ_xy ≥ sup‖d_xy‖, δ_z ≥ sup|d_z| of d = D′⁻¹w, recomputed rigorously;
- the invariant ellipsoids of the ultimate bound (Boyd, El Ghaoui, Feron, Balakrishnan, *LMIs in
  System and Control Theory*, SIAM 1994, §6.1.3): the region Ω1 holding e0, the steady-state
  ellipsoid (two stages, or the heading cascade), the bounds on ‖e1,xy‖ and |e13| read from it,
  and the wheel-torque bound over the region
  (:func:`omnicert.proofs.torque_bound.certified_torque_bound`: the law's torque is computed
  from the nominal model and the measured state, so it does not depend on the real robot).

:func:`prove_robust` proves a :class:`RobustCertificate` (every number rebuilt from the spec's
decimals, every matrix inequality by exact LDLᵀ), whether it comes from the analysis or from the
``robust`` section of a certificate file (:mod:`omnicert.certificate.robust` writes and reads it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from flint import arb, fmpq_mat

from omnicert.core.error_dynamics import error_matrix, error_matrix_exact
from omnicert.core.model import RobotParameters
from omnicert.core.plant import EffectiveParameters, ParameterBox
from omnicert.core.spec import Spec
from omnicert.core.trajectory import rigorous_sup
from omnicert.numeric.display import Summarised, decimal, quantity
from omnicert.numeric.exact import (
    float_matrix,
    inverse_diagonal_entry,
    prove_positive_definite,
    rational_lower_bound,
    rational_matrix,
)
from omnicert.numeric.numbers import (
    arb_bounds,
    arb_from_fraction,
    sqrt_upper,
    to_fmpq,
    to_fraction,
)
from omnicert.proofs.torque_bound import certified_torque_bound
from omnicert.proofs.velocity_set import Point, VelocitySet, verify_velocity_set

if TYPE_CHECKING:
    from omnicert.proofs.robust_tube import GridBounds, TubeCertificate, TubeFacts

__all__ = [
    "SUP_BOXES",
    "Decrease",
    "HeadingCertificate",
    "Piece",
    "RobustCertificate",
    "RobustFacts",
    "RobustProblem",
    "RobustRejected",
    "disturbance_bounds",
    "e_columns",
    "heading_decoupled",
    "heading_deg_upper",
    "lambda_max_upper",
    "prove_robust",
    "quad_upper",
    "robust_problem",
    "robust_unmet",
    "verify_decrease",
    "verify_heading",
]

FloatArray = npt.NDArray[np.float64]

#: Box budget of the disturbance sup (rigorous whatever the budget; 0.1 % is all it needs).
SUP_BOXES = 300

# -------------------------------------------------------------------------------------------
# Vertex pieces
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Piece:
    """One vertex pair: A(θ, s) (float and exact) and, for a disc, its scaled radius."""

    A: FloatArray
    A_exact: fmpq_mat
    radius: Fraction | None


@dataclass(frozen=True, slots=True)
class RobustProblem:
    """The data every LMI of one analysis shares."""

    spec: Spec
    box: ParameterBox
    thetas: tuple[EffectiveParameters, ...]
    S: VelocitySet
    coupling: Fraction  # g of the nominal model: B = g[ê5, −ê4] of the disc S-procedure

    def robots(self) -> list[RobotParameters]:
        """The vertices as nominal-model robots (:meth:`EffectiveParameters.robot`)."""
        return [t.robot(self.spec.robot) for t in self.thetas]

    def pieces(self, b: Fraction) -> list[Piece]:
        """Every (θ-vertex, S ⊕ [−b, b]ê3 piece); a disc's radius scaled by g_θ/g (module doc)."""
        points, discs = self.S.pieces((Fraction(1),), b)
        out = []
        for theta, robot in zip(self.thetas, self.robots(), strict=True):
            kappa = (theta.a / theta.d1) / self.coupling
            for p in points:
                out.append(_piece(robot, self.spec, p, None))
            for c, radius in discs:
                out.append(_piece(robot, self.spec, c, kappa * radius))
        return out


def _piece(robot: RobotParameters, spec: Spec, s: Point, radius: Fraction | None) -> Piece:
    A = error_matrix(robot, spec.gains, np.array([float(x) for x in s]))
    return Piece(A, rational_matrix(error_matrix_exact(robot, spec.gains, s)), radius)


def robust_problem(spec: Spec, box: ParameterBox, S: VelocitySet) -> RobustProblem:
    """The vertex data of ``box`` (its effective-parameter vertices) and S."""
    return RobustProblem(
        spec, box, tuple(box.effective_vertices()), S, spec.robot.a / spec.robot.d1
    )


# -------------------------------------------------------------------------------------------
# The disturbance bound
# -------------------------------------------------------------------------------------------


def disturbance_bounds(
    spec: Spec, thetas: Sequence[EffectiveParameters]
) -> tuple[Fraction, Fraction]:
    """Rigorous (δ_xy, δ_z) with ‖d_xy(t)‖ ≤ δ_xy and |d_z(t)| ≤ δ_z for every t and robot.

    d = D′⁻¹w (module docstring) is affine in (p1, g, p3); ‖d_xy‖² is convex in θ, so the
    vertices bound it; at each vertex sup_t ‖d_xy‖² comes from ball-arithmetic branch and bound
    (0.1 % is all a bound needs).  d_z = (p3 d̂3 − 1)φ̈* gives δ_z = max|p3 d̂3 − 1|·sup|φ̈*|.
    Exactly 0 when every vertex is the nominal model.
    """
    ref = spec.trajectory
    d1h, ah, d3h = spec.robot.d1, spec.robot.a, spec.robot.d3
    cover = ref.time_cover()
    xy = Fraction(0)
    seen: set[tuple[Fraction, Fraction]] = set()
    for th in thetas:
        p1, g, _ = th.coordinates
        c1, c2 = p1 * d1h - 1, p1 * ah - g
        if (c1, c2) in seen or (c1 == 0 and c2 == 0):
            continue
        seen.add((c1, c2))
        b1, b2 = arb_from_fraction(c1), arb_from_fraction(c2)

        def sq(t: arb, b1: arb = b1, b2: arb = b2) -> arb:
            v, acc = ref.velocity_ball(t), ref.acceleration_ball(t)
            fx = b1 * acc[0] + b2 * v[2] * v[1]
            fy = b1 * acc[1] - b2 * v[2] * v[0]
            return fx * fx + fy * fy

        xy = max(xy, rigorous_sup(sq, cover=cover, rtol=1e-3, max_boxes=SUP_BOXES))
    factors = [abs(th.coordinates[2] * d3h - 1) for th in thetas]
    z = Fraction(0)
    if max(factors) > 0:
        sup = rigorous_sup(
            lambda t: abs(ref.acceleration_ball(t)[2]), cover=cover, rtol=1e-3, max_boxes=SUP_BOXES
        )
        z = max(factors) * max(sup, Fraction(0))
    xy_up = sqrt_upper(xy) if xy > 0 else Fraction(0)
    return xy_up, z


# -------------------------------------------------------------------------------------------
# Exact verification
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Decrease:
    """A decrease certificate: P, its rate, disturbance multipliers, disc multipliers, E."""

    P: fmpq_mat
    alpha: Fraction
    mu: tuple[Fraction, ...]  # one per disturbance channel group (xy, z), present ones only
    lam: tuple[Fraction, ...]  # one per disc piece, in piece order
    E: tuple[tuple[int, Fraction, int], ...]  # (state row, coefficient, group) per column
    b: Fraction
    tau: Fraction = Fraction(0)  # S-procedure multiplier of the heading set (cascade)
    Pz: fmpq_mat | None = None  # its matrix, embedded 6×6 in the coordinates of P


def e_columns(
    delta: tuple[Fraction, Fraction], scale: Fraction
) -> tuple[tuple[int, Fraction, int], ...]:
    """Columns of E (state row, δ/scale, multiplier group); channels with δ = 0 are dropped."""
    cols: list[tuple[int, Fraction, int]] = []
    group = 0
    if delta[0] > 0:
        cols += [(3, delta[0] / scale, group), (4, delta[0] / scale, group)]
        group += 1
    if delta[1] > 0:
        cols.append((5, delta[1] / scale, group))
    return tuple(cols)


def verify_decrease(problem: RobustProblem, cert: Decrease) -> tuple[bool, str, Fraction]:
    """Prove every vertex pair's decrease LMI exactly; (ok, failing condition, min pivot).

    Point pieces: −[[AᵀP + PA + αP, PE], [EᵀP, −M]] ≻ 0 (with no disturbance columns this is
    −(AᵀP + PA + αP) ≻ 0).  Disc pieces: the S-procedure block with [ê5, −ê4]·g and the scaled
    radius, λ > 0.  Every A is rebuilt exactly from the spec's decimals and the box's vertices;
    every multiplier must be > 0.
    """
    P = cert.P
    proof = prove_positive_definite(P)
    if not proof.positive_definite:
        return False, "P is not positive definite", proof.min_pivot
    if any(m <= 0 for m in cert.mu) or any(lam <= 0 for lam in cert.lam) or cert.tau < 0:
        return False, "a multiplier is not positive", Fraction(0)
    pieces = problem.pieces(cert.b)
    n_disc = sum(1 for p in pieces if p.radius is not None)
    if n_disc != len(cert.lam):
        return False, f"{len(cert.lam)} disc multipliers for {n_disc} discs", Fraction(0)
    g = to_fmpq(problem.coupling)
    alpha = to_fmpq(cert.alpha)
    nd = len(cert.E)
    min_pivot = proof.min_pivot
    k = 0
    for piece in pieces:
        A = piece.A_exact
        top = A.transpose() * P + P * A + alpha * P
        if cert.Pz is not None:
            top -= to_fmpq(cert.tau) * cert.Pz
        extra = 0 if piece.radius is None else 2
        n = 6 + extra + nd
        block = fmpq_mat(n, n)
        for i in range(6):
            for j in range(6):
                block[i, j] = -top[i, j]
        if piece.radius is not None:
            lam = to_fmpq(cert.lam[k])
            k += 1
            block[5, 5] -= lam * to_fmpq(piece.radius) ** 2
            # −PB with B = g[ê5, −ê4]: column 0 is g·P[:, 4], column 1 is −g·P[:, 3].
            for i in range(6):
                block[i, 6] = block[6, i] = -g * P[i, 4]
                block[i, 7] = block[7, i] = g * P[i, 3]
            block[6, 6] = block[7, 7] = lam
        for c, (row, coef, group) in enumerate(cert.E):
            col = 6 + extra + c
            q = to_fmpq(coef)
            for i in range(6):
                block[i, col] = block[col, i] = -q * P[i, row]
            block[col, col] = to_fmpq(cert.mu[group])
        pr = prove_positive_definite(block)
        if not pr.positive_definite:
            return False, "a vertex decrease condition fails", pr.min_pivot
        min_pivot = min(min_pivot, pr.min_pivot)
    return True, "", min_pivot


def quad_upper(P: fmpq_mat, box: Sequence[tuple[Fraction, Fraction]], scale: Fraction) -> Fraction:
    """Rigorous upper bound of (e/scale)ᵀP(e/scale) over a box of e (ball arithmetic)."""
    s = arb_from_fraction(scale)
    balls = [arb_from_fraction(lo).union(arb_from_fraction(hi)) / s for lo, hi in box]
    total = arb(0)
    for i in range(6):
        for j in range(6):
            total += arb(P[i, j]) * balls[i] * balls[j]
    return arb_bounds(total)[1]


def lambda_max_upper(M: fmpq_mat) -> Fraction | None:
    """A proved rational upper bound of λmax of a small symmetric rational matrix, or None."""
    n = M.nrows()
    lam = float(np.linalg.eigvalsh(float_matrix(M))[-1])
    up = -rational_lower_bound(-lam, relative=1e-7, absolute=1e-30)
    shifted = fmpq_mat(n, n)
    for i in range(n):
        for j in range(n):
            shifted[i, j] = (to_fmpq(up) if i == j else 0) - M[i, j]
    return up if prove_positive_definite(shifted).positive_definite else None


# -------------------------------------------------------------------------------------------
# The heading channel (the cascade)
# -------------------------------------------------------------------------------------------


def heading_decoupled(spec: Spec) -> bool:
    """Whether rows and columns 3 of K1, K2 and R are diagonal.

    Then the heading channel is linear and autonomous, d3′ë13 + (r3 + k2,3)ė13 + (1 + k1,3)e13 =
    w3, since G(s)'s row 3 is 0 (docs/methods/robust.md).
    """
    return all(
        M[2][j] == 0 and M[j][2] == 0
        for M in (spec.gains.K1, spec.gains.K2, spec.gains.R)
        for j in (0, 1)
    )


def heading_matrices(problem: RobustProblem) -> list[tuple[tuple[Fraction, Fraction], ...]]:
    """A_z(p3) = [[0, 1], [−p3(1 + k1,3), −p3(r3 + k2,3)]] at every d3′ of the vertices."""
    gains = problem.spec.gains
    k1, k2, r = gains.K1[2][2], gains.K2[2][2], gains.R[2][2]
    d3s = sorted({t.d3 for t in problem.thetas})
    return [((Fraction(0), Fraction(1)), (-(1 + k1) / d3, -(r + k2) / d3)) for d3 in d3s]


def verify_heading(
    problem: RobustProblem, delta_z: Fraction, Pz: fmpq_mat, alpha: Fraction, mu: Fraction
) -> tuple[bool, Fraction]:
    """Prove −[[A_zᵀP_z + P_zA_z + αP_z, P_z e2 δ_z], [·, −μ]] ≻ 0 at every p3 vertex exactly.

    Then V_z = zᵀP_z z, z = (e13, e23), obeys V̇_z ≤ −α(V_z − μ/α) for every |d_z| ≤ δ_z: the
    linear heading channel enters {V_z ≤ ρ} for any ρ > μ/α in finite time, from anywhere,
    and stays there.  Returns (ok, min pivot).
    """
    if alpha <= 0 or mu <= 0 or Pz.nrows() != 2 or Pz[0, 1] != Pz[1, 0]:
        return False, Fraction(0)
    proof = prove_positive_definite(Pz)
    if not proof.positive_definite:
        return False, proof.min_pivot
    pivot = proof.min_pivot
    for m in heading_matrices(problem):
        A = rational_matrix([list(row) for row in m])
        top = A.transpose() * Pz + Pz * A + to_fmpq(alpha) * Pz
        block = fmpq_mat(3, 3)
        for i in range(2):
            for j in range(2):
                block[i, j] = -top[i, j]
            block[i, 2] = block[2, i] = -to_fmpq(delta_z) * Pz[i, 1]
        block[2, 2] = to_fmpq(mu)
        pr = prove_positive_definite(block)
        if not pr.positive_definite:
            return False, pr.min_pivot
        pivot = min(pivot, pr.min_pivot)
    return True, pivot


def embed_heading(Pz: fmpq_mat, scale: Fraction) -> fmpq_mat:
    """σ²·P_z on the coordinates (e13, e23) of ẽ = e/σ, embedded 6×6."""
    emb = fmpq_mat(6, 6)
    s2 = to_fmpq(scale * scale)
    for i, a in enumerate((2, 5)):
        for j, b in enumerate((2, 5)):
            emb[a, b] = s2 * Pz[i, j]
    return emb


# -------------------------------------------------------------------------------------------
# The whole robust certificate
# -------------------------------------------------------------------------------------------


class RobustRejected(ValueError):
    """An element of a robust certificate that is not proved (the message names it)."""


@dataclass(frozen=True, slots=True)
class HeadingCertificate:
    """Z = {zᵀP_z z ≤ level}, z = (e13, e23), with level > μ/α: the heading channel's set.

    Attributes
    ----------
    Pz
        2×2 [SI].
    alpha
        Rate of the heading decrease condition [1/s].
    mu
        Disturbance multiplier of the heading condition.
    level
        The level entered in finite time and kept (> μ/α).
    """

    Pz: fmpq_mat
    alpha: Fraction
    mu: Fraction
    level: Fraction


@dataclass(frozen=True, slots=True, repr=False)
class RobustCertificate(Summarised):
    """Every element the robust claims rest on (what ``robust`` in a certificate file holds).

    Its repr is one line of decimals (rate, steady-state bounds, torque bound), never the
    matrices.

    Attributes
    ----------
    velocities
        S, holding every reference velocity.
    disturbance
        (δ_xy [m/s²], δ_z [rad/s²]) bounds of D′⁻¹w over the box and the reference.
    rate
        ``robust_stability``: P, α and the discs' multipliers at b = 0 (no disturbance).
    region
        Stage 1 (with an initial state): Ω1 = {eᵀQe ≤ 1}, Q = region.P, |e23| ≤ region.b on it,
        its multipliers (disturbance columns δ, physical units); or None.
    heading
        The heading cascade's set, or None (two stages).
    steady
        The steady-state ellipsoid {ẽᵀPẽ ≤ ρ2}, ẽ = e/σ, P = steady.P: its decrease condition
        at |e23| ≤ steady.b (disturbance columns δ/σ, heading multiplier τ), or None when δ = 0.
    scale
        σ > 0.
    level
        c2 ≥ ρ2: Ω2 = {ẽᵀPẽ ≤ c2} (two stages: it holds the end of stage 1 and lies in the e23
        interval).
    position_error, heading_error
        The claimed steady-state bounds on ‖(e11, e12)‖ [m] and |e13| [rad].
    torque_bound
        The claimed bound on every |τ_i| over the region (Ω1, else Ω2) [N m], or None.
    tube
        The tube around the forced response (:mod:`omnicert.proofs.robust_tube`), or None.
        Each claimed bound must be proved by the invariant ellipsoids or by the tube.
    """

    velocities: VelocitySet
    disturbance: tuple[Fraction, Fraction]
    rate: Decrease
    region: Decrease | None
    heading: HeadingCertificate | None
    steady: Decrease | None
    scale: Fraction
    level: Fraction
    position_error: Fraction
    heading_error: Fraction
    torque_bound: Fraction | None
    tube: TubeCertificate | None = None

    _repr_keys = ("decay_rate", "position_error", "heading_error", "torque_bound")

    def _summary(self) -> list[tuple[str, str]]:
        delta_xy, delta_z = self.disturbance
        return [
            ("decay_rate", quantity(self.rate.alpha / 2, "1/s")),  # V decreases at 2× it
            ("position_error", quantity(self.position_error, "m")),
            ("heading_error", quantity(self.heading_error, "rad")),
            ("torque_bound", quantity(self.torque_bound, "N m")),
            ("velocities", self.velocities.describe()),
            (
                "disturbance",
                f"δ_xy = {quantity(delta_xy, 'm/s²')}, δ_z = {quantity(delta_z, 'rad/s²')}",
            ),
            ("region", "none (no initial state)" if self.region is None else "Ω1 = {eᵀQe ≤ 1}"),
            ("heading_cascade", "yes" if self.heading is not None else "no"),
            ("scale", decimal(self.scale)),
            ("level", decimal(self.level)),
        ]


@dataclass(frozen=True, slots=True, repr=False)
class RobustFacts(Summarised):
    """What :func:`prove_robust` proved (nothing here is taken from a file unproved).

    Its repr is one line of decimals; the checks are in the notebook's table.

    Attributes
    ----------
    decay_rate
        The robust rate [1/s].
    position_error, heading_error
        Proved steady-state bounds [m], [rad].
    region_level
        ρ1 = Σμ/α of stage 1 (< 1), or None.
    steady_level
        ρ2: the steady-state ellipsoid is {ẽᵀPẽ ≤ ρ2}.
    initial_error_inside
        e0 ∈ Ω1 proved.
    torque_bound
        Proved bound on every |τ_i| over the region [N m], or None.
    min_pivot
        Smallest exact pivot of every proof.
    checks
        What was proved, one line each.
    position_method, heading_method
        Which proof gives each claimed bound: ``tube`` or ``invariant_ellipsoid``.
    tube
        The tube's proved facts, or None.
    """

    decay_rate: Fraction
    position_error: Fraction
    heading_error: Fraction
    region_level: Fraction | None
    steady_level: Fraction
    initial_error_inside: bool
    torque_bound: Fraction | None
    min_pivot: Fraction
    checks: tuple[str, ...]
    position_method: str = "invariant_ellipsoid"
    heading_method: str = "invariant_ellipsoid"
    tube: TubeFacts | None = None

    _repr_keys = ("decay_rate", "position_error", "heading_error", "torque_bound")

    def _summary(self) -> list[tuple[str, str]]:
        rows = [
            ("decay_rate", quantity(self.decay_rate, "1/s")),
            ("position_error", quantity(self.position_error, "m")),
            ("heading_error", quantity(self.heading_error, "rad")),
            ("torque_bound", quantity(self.torque_bound, "N m")),
            ("region_level", decimal(self.region_level)),
            ("steady_level", decimal(self.steady_level)),
            ("initial_error_inside", str(self.initial_error_inside)),
            ("min_pivot", decimal(self.min_pivot)),
        ]
        return rows + [("check", c) for c in self.checks]


def _groups(E: Sequence[tuple[int, Fraction, int]]) -> int:
    return len({g for _, _, g in E})


def _prove_decrease(problem: RobustProblem, cert: Decrease, what: str) -> Fraction:
    if cert.alpha <= 0:
        raise RobustRejected(f"robust.{what}.decay_rate: not positive")
    if len(cert.mu) != _groups(cert.E):
        raise RobustRejected(
            f"robust.{what}.disturbance_multipliers: {len(cert.mu)} for "
            f"{_groups(cert.E)} disturbance channels"
        )
    ok, why, pivot = verify_decrease(problem, cert)
    if not ok:
        raise RobustRejected(f"robust.{what}: {why}")
    return pivot


def _xy_block(M: fmpq_mat) -> fmpq_mat:
    return fmpq_mat(2, 2, [M[0, 0], M[0, 1], M[1, 0], M[1, 1]])


def prove_robust(
    spec: Spec,
    cert: RobustCertificate,
    declared_vertices: Sequence[tuple[Fraction, Fraction, Fraction]] | None = None,
    tube_bounds: GridBounds | None = None,
) -> RobustFacts:
    """Prove every element of ``cert`` for ``spec`` from scratch (module docstring).

    Parameters
    ----------
    spec
        The spec; its ``plant:`` box and decimals are the only trusted inputs.
    cert
        The certificate (from the analysis, or read from a file).
    declared_vertices
        The effective-parameter vertices (d1′, a′, d3′) a file lists, compared with the ones
        derived here (None: none listed).
    tube_bounds
        The tube's rigorous grid bounds when the caller has just computed them for this spec
        and candidate (the analysis); None: recomputed.

    Returns
    -------
    RobustFacts
        The proved facts.

    Raises
    ------
    RobustRejected
        Naming the first element that is not proved.
    """
    box = spec.plant
    if box is None:
        raise RobustRejected("robust: the spec has no plant: section")
    checks: list[str] = []
    why = verify_velocity_set(spec, cert.velocities, None)
    if why:
        raise RobustRejected(f"robust.{why}")
    problem = robust_problem(spec, box, cert.velocities)
    if declared_vertices is not None:
        derived = sorted((t.d1, t.a, t.d3) for t in problem.thetas)
        if sorted(declared_vertices) != derived:
            raise RobustRejected(
                "robust.vertices: not the vertices of the box's effective-parameter polytope"
            )
    checks.append(
        f"robust: S holds every reference velocity ({cert.velocities.describe()}); "
        f"{len(problem.thetas)} effective-parameter vertices re-derived from the plant: box"
    )
    # robust_stability: no disturbance columns, b = 0.
    r = cert.rate
    rate = Decrease(r.P, r.alpha, (), r.lam, (), Fraction(0))
    min_pivot = _prove_decrease(problem, rate, "robust_stability")
    checks.append(
        f"robust: a common P decreases at rate {float(r.alpha / 2):.6g} 1/s at every vertex pair "
        "(box × S), proved by exact LDLᵀ"
    )
    # The disturbance bounds, recomputed.
    dxy, dz = disturbance_bounds(spec, problem.thetas)
    delta = cert.disturbance
    if delta[0] < dxy or delta[1] < dz:
        raise RobustRejected(
            f"robust.disturbance_bound: ({float(delta[0]):.6g}, {float(delta[1]):.6g}) is not "
            f"proved (recomputed rigorously: ({float(dxy):.6g}, {float(dz):.6g}))"
        )
    checks.append(
        f"robust: ‖d_xy‖ ≤ {float(delta[0]):.6g} m/s², |d_z| ≤ {float(delta[1]):.6g} rad/s² "
        "(recomputed by ball-arithmetic branch and bound at every vertex)"
    )
    # Stage 1: the region.
    Q: fmpq_mat | None = None
    rho1: Fraction | None = None
    inside = False
    if cert.region is not None:
        g = cert.region
        region = Decrease(g.P, g.alpha, g.mu, g.lam, e_columns(delta, Fraction(1)), g.b)
        min_pivot = min(min_pivot, _prove_decrease(problem, region, "region"))
        Q = g.P
        rho1 = sum(g.mu, Fraction(0)) / g.alpha
        if rho1 >= 1:
            raise RobustRejected(f"robust.region: its level ρ1 = {float(rho1):.6g} is not < 1")
        if inverse_diagonal_entry(Q, 5) > g.b * g.b:
            raise RobustRejected("robust.region: Ω1 does not lie in its e23 interval")
        box0 = spec.initial_error_enclosure()
        if box0 is not None:
            if quad_upper(Q, box0, Fraction(1)) > 1:
                raise RobustRejected("robust.region: the initial error is not proved to lie in Ω1")
            inside = True
        checks.append(
            f"robust: Ω1 = {{eᵀQe ≤ 1}} is invariant (|e23| ≤ {float(g.b):.6g} on it) and "
            f"every error in it ends in {{eᵀQe ≤ {float(rho1):.6g}}}"
            + ("; the initial error lies in Ω1" if inside else "")
        )
    sigma = cert.scale
    if sigma <= 0:
        raise RobustRejected("robust.steady.scale: not positive")
    pos, head = cert.position_error, cert.heading_error
    if pos < 0 or head < 0:
        raise RobustRejected("robust.claim: a negative bound")
    pos_fail: str | None = None
    head_fail: str | None = None
    if delta[0] == 0 and delta[1] == 0 and cert.steady is None:
        # No disturbance: every error of Ω1 tends to 0 (ρ1 = 0); nothing else is claimed.
        if Q is None:
            raise RobustRejected("robust.region: no disturbance and no region: nothing is proved")
        rho2 = Fraction(0)
        level = Fraction(0)
        Pt: fmpq_mat | None = Q
    elif cert.steady is None:
        if cert.tube is None:
            raise RobustRejected("robust.steady: missing (the disturbance is not zero)")
        rho2, level, Pt = Fraction(0), Fraction(0), None
        pos_fail = head_fail = "robust.claim: no steady-state ellipsoid; the tube must prove it"
    else:
        s = cert.steady
        E = e_columns(delta, sigma)
        level = cert.level
        if cert.heading is not None:
            h = cert.heading
            if not heading_decoupled(spec):
                raise RobustRejected(
                    "robust.heading: the heading channel is coupled (K1, K2 or R not diagonal "
                    "in row 3), the cascade does not apply"
                )
            ok, hp = verify_heading(problem, delta[1], h.Pz, h.alpha, h.mu)
            if not ok:
                raise RobustRejected("robust.heading: a heading decrease condition fails")
            min_pivot = min(min_pivot, hp)
            if h.level <= h.mu / h.alpha:
                raise RobustRejected("robust.heading.level: not above μ/α")
            Pz_inv = h.Pz.inv()
            if s.b * s.b < h.level * to_fraction(Pz_inv[1, 1]):
                raise RobustRejected("robust.steady.e23_bound: below the heading set's e23 extent")
            if head * head < h.level * to_fraction(Pz_inv[0, 0]):
                head_fail = (
                    "robust.claim.heading_error: not proved (below the heading set's extent)"
                )
            if s.tau < 0:
                raise RobustRejected("robust.steady.heading_multiplier: negative")
            steady = Decrease(s.P, s.alpha, s.mu, s.lam, E, s.b, s.tau, embed_heading(h.Pz, sigma))
            min_pivot = min(min_pivot, _prove_decrease(problem, steady, "steady"))
            rho2 = (sum(s.mu, Fraction(0)) + s.tau * h.level) / s.alpha
            if level < rho2:
                raise RobustRejected("robust.steady.level: below ρ2")
            extent = math.sqrt(float(h.level * to_fraction(Pz_inv[0, 0])))
            checks.append(
                f"robust: the heading channel enters {{zᵀP_z z ≤ {float(h.level):.6g}}} and stays "
                f"(|e13| ≤ {math.degrees(extent):.6g}°); then the planar decrease condition "
                f"holds at every vertex pair with |e23| ≤ {float(s.b):.6g}"
            )
        else:
            if s.tau != 0:
                raise RobustRejected("robust.steady.heading_multiplier: no heading set is given")
            steady = Decrease(s.P, s.alpha, s.mu, s.lam, E, s.b)
            min_pivot = min(min_pivot, _prove_decrease(problem, steady, "steady"))
            rho2 = sum(s.mu, Fraction(0)) / s.alpha
            if level < rho2:
                raise RobustRejected("robust.steady.level: below ρ2")
            if Q is not None:
                assert rho1 is not None
                M = to_fmpq(level * sigma * sigma) * Q - to_fmpq(rho1) * s.P
                if not prove_positive_definite(M).positive_definite:
                    raise RobustRejected("robust.steady.level: Ω2 does not hold the end of stage 1")
            Pinv = s.P.inv()
            if level * sigma * sigma * to_fraction(Pinv[5, 5]) > s.b * s.b:
                raise RobustRejected("robust.steady: Ω2 does not lie in its e23 interval")
            if head * head < sigma * sigma * rho2 * to_fraction(Pinv[2, 2]):
                head_fail = "robust.claim.heading_error: not proved"
            checks.append(
                f"robust: Ω2 = {{ẽᵀPẽ ≤ {float(level):.6g}}} holds the end of stage 1, lies in "
                f"|e23| ≤ {float(s.b):.6g} and every error in it ends in {{ẽᵀPẽ ≤ "
                f"{float(rho2):.6g}}}"
            )
        Pt = s.P
        # ‖e_xy‖² ≤ σ²ρ2 λmax((P⁻¹)_xy) ≤ pos²: pos²I − σ²ρ2(P⁻¹)_xy ≻ 0, exactly.
        sub = _xy_block(Pt.inv())
        M2 = fmpq_mat(2, 2)
        for i in range(2):
            for j in range(2):
                M2[i, j] = (to_fmpq(pos * pos) if i == j else 0) - to_fmpq(
                    sigma * sigma * rho2
                ) * sub[i, j]
        if not prove_positive_definite(M2).positive_definite:
            pos_fail = f"robust.claim.position_error: {1e3 * float(pos):.6g} mm is not proved"
    tube_facts = None
    if cert.tube is not None:
        from omnicert.proofs.robust_tube import prove_tube

        tube_facts = prove_tube(problem, cert.tube, tube_bounds)
        min_pivot = min(min_pivot, tube_facts.min_pivot)
        checks.extend(tube_facts.checks)
    # Each claimed bound rests on the ellipsoids or on the tube: the tube when its own bound is
    # within the claim, else the ellipsoids, which must then prove it.
    methods = []
    for fail, tube_bound, claimed in (
        (pos_fail, None if tube_facts is None else tube_facts.position_error, pos),
        (head_fail, None if tube_facts is None else tube_facts.heading_error, head),
    ):
        if tube_bound is not None and tube_bound <= claimed:
            methods.append("tube")
        elif fail is not None:
            raise RobustRejected(fail)
        else:
            methods.append("invariant_ellipsoid")
    checks.append(
        f"robust: steady state ‖(e11, e12)‖ ≤ {1e3 * float(pos):.6g} mm ({methods[0]}) and "
        f"|e13| ≤ {math.degrees(float(head)):.6g}° ({methods[1]}) (proved exactly)"
    )
    # The tube holds every error from any start (docs/methods/robust.md#tube): the declared
    # initial state too.
    inside = inside or tube_facts is not None
    torque: Fraction | None = None
    if cert.torque_bound is not None:
        if Q is not None and spec.initial_state is not None:
            bound = certified_torque_bound(spec, Q, Fraction(1))
        elif Pt is None:
            raise RobustRejected("robust.claim.torque_bound: no region to bound it over")
        else:
            bound = certified_torque_bound(spec, Pt * to_fmpq(1 / (sigma * sigma)), level)
        if bound > cert.torque_bound:
            raise RobustRejected(
                f"robust.claim.torque_bound: {float(cert.torque_bound):.6g} N m is not proved "
                f"(recomputed over the region: {float(bound):.6g} N m)"
            )
        torque = cert.torque_bound
        checks.append(f"robust: every wheel torque ≤ {float(torque):.6g} N m over the region")
    return RobustFacts(
        r.alpha / 2,
        pos,
        head,
        rho1,
        rho2,
        inside,
        torque,
        min_pivot,
        tuple(checks),
        methods[0],
        methods[1],
        tube_facts,
    )


def heading_deg_upper(rad: Fraction) -> Fraction:
    """A rational upper bound of rad·180/π [deg] (rigorous)."""
    return arb_bounds(arb_from_fraction(rad) * 180 / arb.pi())[1]


def robust_unmet(spec: Spec, facts: RobustFacts) -> list[str]:
    """The requirements of the spec that the proved robust facts do not meet."""
    req = spec.requirements
    out = []
    if facts.decay_rate < req.min_decay_rate:
        out.append(
            f"robust.claim.decay_rate: the robust rate {float(facts.decay_rate):.6g} 1/s is "
            f"below requirements.min_decay_rate = {float(req.min_decay_rate):g} 1/s"
        )
    if req.max_tracking_error is not None and facts.position_error > req.max_tracking_error:
        out.append(
            f"robust.claim.position_error: {1e3 * float(facts.position_error):.6g} mm exceeds "
            f"requirements.max_tracking_error = {1e3 * float(req.max_tracking_error):g} mm"
        )
    if (
        req.max_heading_error_deg is not None
        and heading_deg_upper(facts.heading_error) > req.max_heading_error_deg
    ):
        out.append(
            f"robust.claim.heading_error: {math.degrees(float(facts.heading_error)):.6g}° "
            f"exceeds requirements.max_heading_error_deg = {float(req.max_heading_error_deg):g}°"
        )
    if spec.initial_state is not None and not facts.initial_error_inside:
        out.append(
            "robust: the spec declares initial_state; the robust certificate proves no region "
            "holding the initial error"
        )
    if spec.limits is not None:
        if facts.torque_bound is None:
            out.append(
                f"robust: the spec declares limits.wheel_torque = "
                f"{float(spec.limits.wheel_torque):g} N m; the robust certificate proves no "
                "torque bound"
            )
        elif facts.torque_bound > spec.limits.wheel_torque:
            out.append(
                f"robust.claim.torque_bound: {float(facts.torque_bound):.6g} N m exceeds "
                f"limits.wheel_torque = {float(spec.limits.wheel_torque):g} N m"
            )
    return out
