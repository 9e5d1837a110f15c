"""The forced periodic response of the box's robots, as data, and rigorous bounds of its defect.

The robust tube (docs/methods/robust.md#tube) starts from a *candidate* ẽ(t, u): a periodic
function of time for every robot of the ``plant:`` box, u ∈ [−1, 1]ᵏ the box's uncertain
physical parameters normalised (parameter = centre + half-width·u).  It is pure data — any
candidate gives a sound bound, a good one a tight bound — and this module proves what the tube
needs about it, in ball arithmetic (``flint.arb``):

- **The candidate.** On the uniform phase grid t_j = t0 + jT/N (T the period), e1 is on each
  interval, in the local time σ = (t − t_j)/h ∈ [0, 1], the quintic Hermite interpolant of the
  node data (e1, h·ė1, h²·ë1) at both ends, each a polynomial in u of degree ≤ n in every u_i;
  e2 = ė1 exactly (so the kinematic rows have no defect), and the node data of node N are those
  of node 0 (so ẽ is T-periodic, C² in e1 and C¹ in e2).
- **Its defect, in force units.** With e = ẽ + δ the exact error dynamics (docs/methods/robust.md,
  "The mismatch dynamics") give δ̇1 = δ2 and

      D′δ̇2 = −(I + K1)δ1 − (R + K2 − a′G(x2* + ẽ2 + δ23ê3))δ2 + W(t, u),
      W = −(I + K1)ẽ1 − (R + K2 − a′G(x2* + ẽ23ê3))ẽ2 + w(t, θ) − D′ẽ2',

  (docs/methods/robust.md#tube derives it; tests/test_mismatch_symbolic.py checks it in sympy):
  W is the residual of ẽ in the exact nonlinear dynamics, multiplied by D′.
  :func:`interval_bounds` encloses W on each interval as a Taylor model in (σ, u)
  (:mod:`omnicert.proofs.taylor`): the reference's velocity and acceleration by their Taylor
  polynomials in σ with the Lagrange remainder over the interval (``flint.arb_series`` at the
  interval's start, and over sub-balls of the interval for the last coefficient), the effective
  parameters (m′, a′, d3′) of the physical ones exactly (geometric series with their remainder
  for 1/r and 1/L), the candidate exactly.  It also bounds |ẽ2,i| (the velocity spread the tube's
  frozen matrices must cover).
- **Its size.** :func:`position_items` and :func:`heading_items` give the exact polynomials
  ‖ẽ_xy‖² and ẽ13² of every interval, for the branch and bound of
  :func:`omnicert.proofs.taylor.sup_of_roots`.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import cast

import numpy as np
from flint import arb, arb_poly, arb_series

from omnicert.core.spec import Spec
from omnicert.numeric.numbers import arb_bounds, arb_from_fraction
from omnicert.proofs.taylor import SIGMA_DEGREE, TM, Poly, series_of

__all__ = [
    "ANALYTIC_REFERENCES",
    "MAX_CANDIDATE_DEGREE",
    "MAX_DEGREE",
    "MAX_PARAMETERS",
    "NODE_WIDTH",
    "REMAINDER_SUBBALLS",
    "Candidate",
    "IntervalBounds",
    "check_shape",
    "grid_times",
    "heading_items",
    "hermite",
    "interval_bounds",
    "position_items",
]

#: The references whose interval extensions are built of +, ×, /, sin and cos of t alone, so
#: that they take Taylor series (``flint.arb_series``) for t and return the reference's Taylor
#: coefficients; a waypoint spline is piecewise (its pieces are chosen by comparing t), which a
#: series cannot decide.
ANALYTIC_REFERENCES = ("circle", "lemniscate")
#: Largest u-degree of a candidate read, by its number of uncertain parameters (at most 3): the
#: degrees the analysis builds.  The Taylor models then have at most 15·19 (k = 1), 15·11²
#: (k = 2) and 15·7³ (k = 3) packed terms, which bounds the work a certificate file can ask of
#: ``verify``.
MAX_DEGREE = {1: 8, 2: 4, 3: 2}
MAX_CANDIDATE_DEGREE = max(MAX_DEGREE.values())
MAX_PARAMETERS = max(MAX_DEGREE)
#: Sub-balls of an interval on which the reference's last Taylor coefficient is enclosed: the
#: union of 4 is 5–40 times tighter than one ball on the Table 1 lemniscate's yaw rate.
REMAINDER_SUBBALLS = 4
#: Data per node and u-monomial: e1 (3), h·ė1 (3), h²·ë1 (3).
NODE_WIDTH = 9


@dataclass(frozen=True, slots=True)
class Candidate:
    r"""The candidate response ẽ(t, u) (module docstring), every number rational.

    Attributes
    ----------
    names
        The box's uncertain physical parameters, in ``plant:`` order: u_i normalises names[i].
    degree
        n: the degree in each u_i.
    nodes
        nodes[j][a] = the 9 numbers (e1, h·ė1, h²·ë1) at t_j of the u-monomial
        :meth:`alphas`\\[a], j = 0..N−1 (node N is node 0).
    """

    names: tuple[str, ...]
    degree: int
    nodes: tuple[tuple[tuple[Fraction, ...], ...], ...]

    @property
    def k(self) -> int:
        """Number of u variables."""
        return len(self.names)

    @property
    def intervals(self) -> int:
        """N: intervals per period."""
        return len(self.nodes)

    def alphas(self) -> list[tuple[int, ...]]:
        """The u-exponents, in the order of the node data."""
        return list(itertools.product(range(self.degree + 1), repeat=self.k))


def hermite(
    p0: arb, d0: arb, s0: arb, p1: arb, d1: arb, s1: arb
) -> tuple[arb, arb, arb, arb, arb, arb]:
    """Coefficients c0..c5 in σ of the quintic with value, slope and curvature p, d, s at σ = 0, 1.

    The standard quintic Hermite basis (solving the 6×6 system of the end conditions; a test
    checks the end conditions exactly).
    """
    dp = p1 - p0
    c3 = 10 * dp - 6 * d0 - 4 * d1 - (3 * s0 - s1) / 2
    c4 = -15 * dp + 8 * d0 + 7 * d1 + (3 * s0 - 2 * s1) / 2
    c5 = 6 * dp - 3 * (d0 + d1) - (s0 - s1) / 2
    return p0, d0, s0 / 2, c3, c4, c5


def _interval_coefficients(cand: Candidate, j: int) -> list[list[tuple[arb, ...]]]:
    """[a][component] → the 6 σ-coefficients of ẽ1 on interval j (exact balls of the data)."""
    n = cand.intervals
    left, right = cand.nodes[j], cand.nodes[(j + 1) % n]
    out: list[list[tuple[arb, ...]]] = []
    for a in range(len(left)):
        comps: list[tuple[arb, ...]] = []
        for i in range(3):
            L = [arb_from_fraction(left[a][i + 3 * m]) for m in range(3)]
            R = [arb_from_fraction(right[a][i + 3 * m]) for m in range(3)]
            comps.append(hermite(L[0], L[1], L[2], R[0], R[1], R[2]))
        out.append(comps)
    return out


def grid_times(spec: Spec, intervals: int) -> tuple[arb, arb]:
    """(t0, h): the start of phase 0 and the interval length T/N, as balls [s]."""
    T = spec.trajectory.period_ball()
    if T is None:
        raise ValueError("the robust tube needs a periodic reference")
    t0 = arb_from_fraction(Fraction(spec.trajectory.start_time))
    return t0, T / intervals


# -------------------------------------------------------------------------------------------
# Taylor models of the parameters, the reference and the candidate
# -------------------------------------------------------------------------------------------


def _chebyshev_monomials(n: int) -> list[list[int]]:
    """T_j(x) = Σ_m M[j][m] xᵐ for j ≤ n (T_(j+1) = 2xT_j − T_(j−1), integers)."""
    rows = [[1] + [0] * n, [0, 1] + [0] * (n - 1)][: n + 1]
    for j in range(2, n + 1):
        rows.append([2 * (rows[j - 1][m - 1] if m else 0) - rows[j - 2][m] for m in range(n + 1)])
    return rows


def _inverse(centre: Fraction, half: Fraction, axis: int | None, k: int, cap: int) -> TM:
    """1/(c + w·u_axis) on |u| ≤ 1, by its Chebyshev series truncated at degree ``cap``.

    With a = c/w > 1 (every interval of ``plant:`` has a positive lower end), s = √(a² − 1) and
    q = a − s < 1, 1/(a + u) = (2/s)Σ'_(j ≥ 0) (−q)ʲ T_j(u) (the j = 0 term halved; from the
    generating function Σ tʲT_j(u) = (1 − tu)/(1 − 2tu + t²), Mason and Handscomb, *Chebyshev
    Polynomials*, 2003, §5.3), and |T_j| ≤ 1 bounds the tail by (2/s)q^(cap+1)/(1 − q): for
    ρ = w/c = 0.3 it is 9 times smaller at degree 3 than the geometric series' ρ⁴/(1 − ρ).
    """
    if axis is None or half == 0:
        return TM.constant(1 / centre, k, cap)
    a = arb_from_fraction(centre / half)
    s_ = (a * a - 1).sqrt()
    q = a - s_
    w = arb_from_fraction(half)
    cheb = [1 / s_] + [2 / s_ * (-q) ** j for j in range(1, cap + 1)]
    mono = [arb(0)] * (cap + 1)
    for j, row in enumerate(_chebyshev_monomials(cap)):
        for m, c in enumerate(row):
            if c:
                mono[m] += cheb[j] * c
    terms = {}
    for m in range(cap + 1):
        key = tuple(m if i == axis else 0 for i in range(k))
        terms[key] = [mono[m] / w]
    tail = 2 / s_ * q ** (cap + 1) / (1 - q) / w
    return TM.from_terms(terms, abs(tail).upper(), k, cap)


def parameter_models(spec: Spec, cand: Candidate, cap: int) -> tuple[TM, TM, TM]:
    """(m′, a′, d3′) of the robot with parameters u, as Taylor models in u (exact up to 1/r, 1/L).

    With the nominal r̂, L̂ (:func:`omnicert.core.plant.effective_parameters`): m′ = (r/r̂)M,
    a′ = 3I_φ/(2r r̂), d3′ = (rL̂/(r̂L))I_p + 3I_φLL̂/(r r̂) (and d1′ = m′ + a′).
    """
    box = spec.plant
    if box is None:
        raise ValueError("the robust tube needs a plant: box")
    k = cand.k
    axis = {n: i for i, n in enumerate(cand.names)}

    def param(name: str) -> tuple[Fraction, Fraction, int | None]:
        lo, hi = box.bounds(name)
        return (lo + hi) / 2, (hi - lo) / 2, axis.get(name) if hi > lo else None

    def tm(name: str) -> TM:
        c, w, ax = param(name)
        return TM.affine(c, w, ax, k, cap)

    r_hat, L_hat = spec.robot.wheel_radius, spec.robot.wheel_distance
    r, L = tm("wheel_radius"), tm("wheel_distance")
    inv_r, inv_L = (
        _inverse(*param("wheel_radius"), k, cap),
        _inverse(*param("wheel_distance"), k, cap),
    )
    mass, ip, iphi = tm("mass"), tm("yaw_inertia"), tm("wheel_inertia")
    m_eff = (r * mass).scale(1 / r_hat)
    a_eff = (iphi * inv_r).scale(Fraction(3) / (2 * r_hat))
    d3_eff = (r * ip * inv_L).scale(L_hat / r_hat) + (iphi * L * inv_r).scale(3 * L_hat / r_hat)
    return m_eff, a_eff, d3_eff


def _arg(x: arb_series) -> arb:
    return cast(arb, x)


def _as_series(x: arb | arb_series) -> arb_series:
    return x if isinstance(x, arb_series) else arb_series([x], prec=SIGMA_DEGREE + 2)


def reference_models(spec: Spec, t_start: arb, h: arb, k: int, cap: int) -> list[TM]:
    """x2* (3) and ẋ2* (3) on [t_start, t_start + h] as Taylor models in σ = (t − t_start)/h.

    Taylor's theorem with the Lagrange remainder: f(t_start + hσ) = Σ_{l ≤ D} cₗσˡ +
    c_{D+1}(ξ)σ^(D+1) for some ξ in the interval, cₗ the Taylor coefficients at t_start
    (``arb_series`` of the reference's interval extensions) and c_{D+1}(ξ) enclosed by the same
    coefficient computed on sub-balls covering the interval (every arb function encloses its value
    on a ball).
    """
    ref = spec.trajectory
    if ref.kind not in ANALYTIC_REFERENCES:
        raise ValueError(f"a {ref.kind} reference has no Taylor series enclosure")
    n = SIGMA_DEGREE + 2
    at = arb_series([t_start, h], prec=n)
    # The reference's interval extensions take Taylor series as well as balls (duck typing:
    # every shape here is built of +, ×, /, sin and cos); a series argument is cast for mypy.
    point = [*ref.velocity_ball(_arg(at)), *ref.acceleration_ball(_arg(at))]
    last: list[arb | None] = [None] * 6
    for q in range(REMAINDER_SUBBALLS):
        a = t_start + h * q / REMAINDER_SUBBALLS
        b = t_start + h * (q + 1) / REMAINDER_SUBBALLS
        ball = arb_series([a.union(b), h], prec=n)
        values = [*ref.velocity_ball(_arg(ball)), *ref.acceleration_ball(_arg(ball))]
        for i, v in enumerate(values):
            coeffs = _as_series(v).coeffs()
            c = coeffs[n - 1] if len(coeffs) >= n else arb(0)
            last[i] = c if last[i] is None else last[i].union(c)  # type: ignore[union-attr]
    out = []
    for i, v in enumerate(point):
        coeffs = _as_series(v).coeffs()[: n - 1]
        rem = last[i]
        assert rem is not None
        if not rem.is_finite() or not all(c.is_finite() for c in coeffs):
            raise ValueError("the reference's Taylor enclosure is not finite")
        out.append(TM.of_sigma(series_of(coeffs or [arb(0)]), abs(rem).upper(), k, cap))
    return out


def candidate_models(
    cand: Candidate, j: int, h: arb, cap: int
) -> tuple[list[TM], list[TM], list[TM]]:
    """(ẽ1, ẽ2 = ė1, ẽ2′) on interval j (3 Taylor models each, exact but for 1/h)."""
    coeffs = _interval_coefficients(cand, j)
    alphas = cand.alphas()
    inv_h = 1 / h
    e1, e2, e2d = [], [], []
    for i in range(3):
        t1: dict[tuple[int, ...], list[arb]] = {}
        t2: dict[tuple[int, ...], list[arb]] = {}
        t3: dict[tuple[int, ...], list[arb]] = {}
        for a, alpha in enumerate(alphas):
            c = coeffs[a][i]
            t1[alpha] = list(c)
            t2[alpha] = [(m + 1) * c[m + 1] * inv_h for m in range(5)]
            t3[alpha] = [(m + 2) * (m + 1) * c[m + 2] * inv_h * inv_h for m in range(4)]
        e1.append(TM.from_terms(t1, arb(0), cand.k, cap))
        e2.append(TM.from_terms(t2, arb(0), cand.k, cap))
        e2d.append(TM.from_terms(t3, arb(0), cand.k, cap))
    return e1, e2, e2d


# -------------------------------------------------------------------------------------------
# The defect of one interval
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class IntervalBounds:
    """Rigorous bounds on one candidate interval, over every σ and u (rationals).

    Attributes
    ----------
    force_xy, force_z
        sup ‖(W_x, W_y)‖ [N] and sup |W_z| [N m] of the force residual W.
    spread
        sup |ẽ2,i| for i = 1, 2, 3 [m/s, m/s, rad/s].
    """

    force_xy: Fraction
    force_z: Fraction
    spread: tuple[Fraction, Fraction, Fraction]


def _upper(x: arb) -> Fraction:
    return arb_bounds(x)[1]


def interval_bounds(spec: Spec, cand: Candidate, j: int) -> IntervalBounds:
    """The bounds of interval j (module docstring: W and the velocity spread)."""
    cap = cand.degree + 1
    k = cand.k
    t0, h = grid_times(spec, cand.intervals)
    mp, ap, d3p = parameter_models(spec, cand, cap)
    ref = reference_models(spec, t0 + h * j, h, k, cap)
    # Each reference signal as its Taylor polynomial (exact) plus its Lagrange remainder alone.
    v1, v2, v3, a1, a2, a3 = (TM(t.poly, arb(0), k, cap) for t in ref)
    r1, r2, r3, q1, q2, q3 = (TM(arb_poly([]), t.rem, k, cap) for t in ref)
    e1, e2, e2d = candidate_models(cand, j, h, cap)
    K1, K2, R = spec.gains.K1, spec.gains.K2, spec.gains.R
    lin = []
    for i in range(3):
        acc = TM.constant(0, k, cap)
        for m in range(3):
            kp = (1 if i == m else 0) + K1[i][m]
            kd = R[i][m] + K2[i][m]
            if kp:
                acc = acc - e1[m].scale(Fraction(kp))
            if kd:
                acc = acc - e2[m].scale(Fraction(kd))
        lin.append(acc)
    # W = W̄ + Δ.  W̄ is W of the reference's Taylor polynomials, grouped by parameter
    # (d1′ = m′ + a′), so that each parameter's remainder (from 1/r, 1/L) meets one bracket, small
    # where the physics cancels (on a circle at the tangent heading ẍ* + φ̇*(ẏ*, −ẋ*) = 0):
    #   W̄_x = lin_x + d̂1ẍ* + âφ̇*ẏ* − m′(ẍ* + ẽ2′_x) + a′([G(s)ẽ2]_x − ẍ* − φ̇*ẏ* − ẽ2′_x),
    #   W̄_y = lin_y + d̂1ÿ* − âφ̇*ẋ* − m′(ÿ* + ẽ2′_y) + a′([G(s)ẽ2]_y − ÿ* + φ̇*ẋ* − ẽ2′_y),
    #   W̄_z = lin_z + d̂3φ̈* − d3′(φ̈* + ẽ2′_z),   s = x2* + ẽ23ê3;
    # Δ is what the remainders ε add, grouped by signal, so that each remainder meets its small
    # coefficient (d̂ − d′, â − a′) rather than d̂ and d′ apart:
    #   Δ_x = (d̂1 − d1′)ε(ẍ*) + (â − a′)(φ̇*ε(ẏ*) + ε(φ̇*)ẏ* + ε(φ̇*)ε(ẏ*))
    #         − a′(ε(φ̇*)ẽ22 + ε(ẏ*)ẽ23),
    #   Δ_y = (d̂1 − d1′)ε(ÿ*) − (â − a′)(φ̇*ε(ẋ*) + ε(φ̇*)ẋ* + ε(φ̇*)ε(ẋ*))
    #         + a′(ε(φ̇*)ẽ21 + ε(ẋ*)ẽ23),
    #   Δ_z = (d̂3 − d3′)ε(φ̈*).
    s3 = v3 + e2[2]
    g_x = -(s3 * e2[1] + v2 * e2[2])
    g_y = s3 * e2[0] + v1 * e2[2]
    d1h, ah, d3h = spec.robot.d1, spec.robot.a, spec.robot.d3
    yaw_v2, yaw_v1 = v3 * v2, v3 * v1
    W_x = (
        lin[0]
        + a1.scale(d1h)
        + yaw_v2.scale(ah)
        - mp * (a1 + e2d[0])
        + ap * (g_x - a1 - yaw_v2 - e2d[0])
    )
    W_y = (
        lin[1]
        + a2.scale(d1h)
        - yaw_v1.scale(ah)
        - mp * (a2 + e2d[1])
        + ap * (g_y - a2 + yaw_v1 - e2d[1])
    )
    W_z = lin[2] + a3.scale(d3h) - d3p * (a3 + e2d[2])
    dd1 = TM.constant(d1h, k, cap) - mp - ap
    da = TM.constant(ah, k, cap) - ap
    W_x = W_x + dd1 * q1 + da * (v3 * r2 + r3 * v2 + r3 * r2) - ap * (r3 * e2[1] + r2 * e2[2])
    W_y = W_y + dd1 * q2 - da * (v3 * r1 + r3 * v1 + r3 * r1) + ap * (r3 * e2[0] + r1 * e2[2])
    W_z = W_z + (TM.constant(d3h, k, cap) - d3p) * q3
    bx, by = W_x.tight_bound(), W_y.tight_bound()
    xy = (bx * bx + by * by).sqrt()
    return IntervalBounds(
        _upper(xy),
        _upper(W_z.tight_bound()),
        (_upper(e2[0].bound()), _upper(e2[1].bound()), _upper(e2[2].tight_bound())),
    )


# -------------------------------------------------------------------------------------------
# Exact polynomials of ẽ1 for the claimed bounds
# -------------------------------------------------------------------------------------------


def _component_polys(cand: Candidate, j: int) -> list[Poly]:
    """ẽ1,i on interval j as exact polynomials in (σ, u) (coefficient arrays (6, n+1, …))."""
    coeffs = _interval_coefficients(cand, j)
    shape = (6, *((cand.degree + 1,) * cand.k))
    out = []
    for i in range(3):
        arr = np.empty(shape, dtype=object)
        for a, alpha in enumerate(cand.alphas()):
            for m in range(6):
                arr[(m, *alpha)] = coeffs[a][i][m]
        out.append(Poly(arr))
    return out


@functools.lru_cache(maxsize=4)
def position_items(cand: Candidate) -> list[Poly]:
    """‖(ẽ11, ẽ12)‖² of every interval, exactly (kept for the candidate: search and proof)."""
    out = []
    for j in range(cand.intervals):
        x, y, _ = _component_polys(cand, j)
        out.append(x * x + y * y)
    return out


@functools.lru_cache(maxsize=4)
def heading_items(cand: Candidate) -> list[Poly]:
    """ẽ13² of every interval, exactly (kept for the candidate: search and proof)."""
    out = []
    for j in range(cand.intervals):
        z = _component_polys(cand, j)[2]
        out.append(z * z)
    return out


def check_shape(cand: Candidate, names: Sequence[str]) -> str | None:
    """Why a candidate cannot be the box's (its parameters, degree or data shape), or None."""
    if tuple(names) != cand.names:
        return "parameters: not the box's uncertain parameters"
    if cand.k > MAX_PARAMETERS:
        return f"parameters: more than {MAX_PARAMETERS}"
    if not 0 <= cand.degree <= MAX_DEGREE.get(cand.k, 0):
        return f"degree: not in [0, {MAX_DEGREE.get(cand.k, 0)}] for {cand.k} parameters"
    width = (cand.degree + 1) ** cand.k
    for node in cand.nodes:
        if len(node) != width or any(len(x) != NODE_WIDTH for x in node):
            return f"nodes: each node holds {width} rows of {NODE_WIDTH} numbers"
    return None
