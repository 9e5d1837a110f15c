"""The mismatch error dynamics follow symbolically from model (4) under law (29) built on D̂, Ĉ, B̂.

The real robot has mass, inertias, wheel radius and distance (M, I_p, I_φ, r, L); the
controller uses the nominal (M̂, Î_p, Î_φ, r̂, L̂).  Derived here from scratch, with full
symmetric gains and B(φ) as printed in the paper (docs/methods/robust.md):

1. B(φ)B̂⁻¹(φ) = Λ = diag(r̂/r, r̂/r, r̂L/(rL̂)), constant in φ, entry for entry;
2. with D′ = Λ⁻¹D and a′ = (r/r̂)a, every entry of D′ė2 equals
   −(I+K1)e1 − (R+K2)e2 − C′(x2*)e2 − C′(e2)x2* − C′(e2)e2 + w, w = (D̂ − D′)ẍ2* + (Ĉ − C′)(x2*)x2*
   (for r = r̂, L = L̂ this is the claim of the issue with D′ = D);
3. the same equals −(I+K1)e1 − (R+K2 − a′G(x2* + e23ê3))e2 + w, the form the robust analysis
   uses, and D′⁻¹w is affine in (p1, g, p3) = (1/d1′, a′/d1′, 1/d3′);
4. the code's effective parameters, error matrix and disturbance match these expressions.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from omnicert.core.error_dynamics import error_matrix_exact
from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.plant import effective_parameters

M, Ip, Ir, r, L = sp.symbols("M I_p I_r r L", positive=True)
Mh, Iph, Irh, rh, Lh = sp.symbols("Mh I_ph I_rh rh Lh", positive=True)
phi = sp.symbols("phi", real=True)
EYE = sp.eye(3)


def inertia(m, ip, ir, rr, ll):
    """D = diag(M + a, M + a, I_p + 3 I_r L²/r²), a = 3I_r/(2r²) (eq. (4))."""
    a = 3 * ir / (2 * rr**2)
    return sp.diag(m + a, m + a, ip + 3 * ir * ll**2 / rr**2), a


def coriolis(a, v):
    """C(q̇) = a[[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]] (eq. (4), φ̇ for φ: docs/paper-errata.md)."""
    return sp.Matrix([[0, a * v[2], 0], [-a * v[2], 0, 0], [0, 0, 0]])


def G(s):
    return sp.Matrix([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])


def B_printed(rr, ll):
    """B(φ) of eq. (4) at δ = 30°, as printed."""
    delta = sp.pi / 6
    return (
        sp.Matrix(
            [
                [-sp.sin(delta + phi), -sp.sin(delta - phi), sp.cos(phi)],
                [sp.cos(delta + phi), -sp.cos(delta - phi), sp.sin(phi)],
                [ll, ll, ll],
            ]
        )
        / rr
    )


def sym_symmetric(name):
    s = sp.symbols(f"{name}_11 {name}_12 {name}_13 {name}_22 {name}_23 {name}_33")
    return sp.Matrix([[s[0], s[1], s[2]], [s[1], s[3], s[4]], [s[2], s[4], s[5]]])


def vec(name):
    return sp.Matrix(sp.symbols(f"{name}1 {name}2 {name}3"))


K1, K2, R = sym_symmetric("k1"), sym_symmetric("k2"), sym_symmetric("r")
D, a = inertia(M, Ip, Ir, r, L)
Dh, ah = inertia(Mh, Iph, Irh, rh, Lh)
LAMBDA = sp.diag(rh / r, rh / r, rh * L / (r * Lh))


@pytest.mark.slow
def test_input_matrix_ratio_is_constant_and_diagonal():
    product = B_printed(r, L) * B_printed(rh, Lh).inv()
    for i in range(3):
        for j in range(3):
            assert sp.simplify(sp.expand_trig(product[i, j] - LAMBDA[i, j])) == 0, (i, j)


def closed_loop_rhs():
    """D′ė2 from model (4) and law (29): both sides multiplied by Λ⁻¹ = (B B̂⁻¹)⁻¹."""
    x2s, acc = vec("v"), vec("acc")  # x2*(t), ẍ2*(t) = ẋ2*(t)
    e1, e2 = vec("e"), vec("f")
    qdot = x2s + e2
    # Law (29) with the nominal model (docs/paper-errata.md, item 4):
    # B̂ τ = D̂ ẍ2* + Ĉ(x2*)x2* − (I+K1)e1 − (R+K2)e2.
    force_hat = Dh * acc + coriolis(ah, x2s) * x2s - (EYE + K1) * e1 - (R + K2) * e2
    # Model (4): D q̈ = B τ − C(q̇)q̇ = Λ B̂ τ − C(q̇)q̇, and ė2 = q̈ − ẍ2*.
    qddot = D.inv() * (LAMBDA * force_hat - coriolis(a, qdot) * qdot)
    Dp = LAMBDA.inv() * D
    lhs = Dp * (qddot - acc)
    return lhs, x2s, acc, e1, e2, Dp


def test_mismatch_dynamics_entry_for_entry():
    lhs, x2s, acc, e1, e2, Dp = closed_loop_rhs()
    ap = r / rh * a
    Cp = lambda v: coriolis(ap, v)  # noqa: E731  C′ = Λ⁻¹C: Λ's first two entries are equal
    for v in (x2s, e2):
        assert sp.simplify(LAMBDA.inv() * coriolis(a, v) - Cp(v)) == sp.zeros(3, 3)
    w = (Dh - Dp) * acc + (coriolis(ah, x2s) - Cp(x2s)) * x2s
    claim = -(EYE + K1) * e1 - (R + K2) * e2 - Cp(x2s) * e2 - Cp(e2) * x2s - Cp(e2) * e2 + w
    factored = -(EYE + K1) * e1 - (R + K2 - ap * G(x2s + e2[2] * sp.Matrix([0, 0, 1]))) * e2 + w
    for i in range(3):
        assert sp.simplify(lhs[i] - claim[i]) == 0, i
        assert sp.simplify(lhs[i] - factored[i]) == 0, i
    # With r = r̂ and L = L̂ the issue's form holds with the true D and C.
    same = {rh: r, Lh: L}
    w_true = (Dh - D) * acc + (coriolis(ah, x2s) - coriolis(a, x2s)) * x2s
    issue = (
        -(R + K2) * e2
        - (EYE + K1) * e1
        - coriolis(a, x2s) * e2
        - coriolis(a, e2) * x2s
        - coriolis(a, e2) * e2
        + w_true
    ).subs(same)
    for i in range(3):
        assert sp.simplify(lhs[i].subs(same) - issue[i]) == 0, i


def test_disturbance_is_affine_in_the_effective_coordinates():
    """D′⁻¹w = (p1 d̂1 − 1)ẍ*_xy + (p1 â − g)φ̇*(ẏ*, −ẋ*) and (p3 d̂3 − 1)φ̈* (robust.py)."""
    _, x2s, acc, _, _, Dp = closed_loop_rhs()
    ap = r / rh * a
    w = (Dh - Dp) * acc + (coriolis(ah, x2s) - coriolis(ap, x2s)) * x2s
    scaled = Dp.inv() * w
    p1, g, p3 = 1 / Dp[0, 0], ap / Dp[0, 0], 1 / Dp[2, 2]
    expected = sp.Matrix(
        [
            (p1 * Dh[0, 0] - 1) * acc[0] + (p1 * ah - g) * x2s[2] * x2s[1],
            (p1 * Dh[0, 0] - 1) * acc[1] - (p1 * ah - g) * x2s[2] * x2s[0],
            (p3 * Dh[2, 2] - 1) * acc[2],
        ]
    )
    for i in range(3):
        assert sp.simplify(scaled[i] - expected[i]) == 0, i


def test_code_effective_parameters_and_error_matrix_match_the_derivation():
    nominal = RobotParameters(
        Fraction("9.58"),
        Fraction("0.17"),
        Fraction("0.52"),
        Fraction("0.03812"),
        Fraction("0.1877"),
    )
    plant = RobotParameters(
        Fraction("12.1"), Fraction("0.2"), Fraction("0.6"), Fraction("0.04"), Fraction("0.18")
    )
    eff = effective_parameters(plant, nominal)
    values = {
        M: plant.mass,
        Ip: plant.yaw_inertia,
        Ir: plant.wheel_inertia,
        r: plant.wheel_radius,
        L: plant.wheel_distance,
        Mh: nominal.mass,
        Iph: nominal.yaw_inertia,
        Irh: nominal.wheel_inertia,
        rh: nominal.wheel_radius,
        Lh: nominal.wheel_distance,
    }
    Dp = (LAMBDA.inv() * D).subs(values)
    assert sp.Rational(eff.d1) == sp.nsimplify(Dp[0, 0]) == sp.nsimplify(Dp[1, 1])
    assert sp.Rational(eff.d3) == sp.nsimplify(Dp[2, 2])
    assert sp.Rational(eff.a) == sp.nsimplify((r / rh * a).subs(values))
    # The error matrix of the effective robot is the Jacobian of the factored form at e = 0.
    gains = Gains(
        K1=(
            (Fraction(200), Fraction(3), 0),
            (Fraction(3), Fraction(190), Fraction(1)),
            (0, Fraction(1), Fraction(200)),
        ),
        K2=(
            (Fraction(200), 0, Fraction(2)),
            (0, Fraction(210), 0),
            (Fraction(2), 0, Fraction(100)),
        ),
        R=((Fraction(200), Fraction(1), 0), (Fraction(1), Fraction(200), 0), (0, 0, Fraction(30))),
    )
    s = (Fraction(1, 3), Fraction(-2, 7), Fraction(5, 11))
    A = error_matrix_exact(eff.robot(nominal), gains, s)
    e1, e2 = vec("e"), vec("f")
    sub = {}
    for name, mat in (("k1", gains.K1), ("k2", gains.K2), ("r", gains.R)):
        for i in range(3):
            for j in range(i, 3):
                sub[sp.Symbol(f"{name}_{i + 1}{j + 1}")] = sp.Rational(mat[i][j])
    sv = sp.Matrix([sp.Rational(x) for x in s])
    ap = sp.Rational(eff.a)
    Dn = sp.diag(sp.Rational(eff.d1), sp.Rational(eff.d1), sp.Rational(eff.d3))
    rhs = Dn.inv() * (-(EYE + K1) * e1 - (R + K2 - ap * G(sv)) * e2)
    x = list(e1) + list(e2)
    for i in range(3):
        for j in range(6):
            expected = sp.diff(rhs[i].subs(sub), x[j])
            assert sp.Rational(A[i + 3][j]) == sp.nsimplify(expected), (i, j)
    assert np.allclose([[float(v) for v in row[:3]] for row in A[:3]], np.zeros((3, 3)))


def test_the_tube_error_dynamics_around_any_candidate():
    """δ = e − ẽ obeys D′δ̇2 = −(I+K1)δ1 − (R+K2 − a′G(x2* + ẽ2 + δ23ê3))δ2 + W, W the residual
    of ẽ: W = −(I+K1)ẽ1 − (R+K2 − a′G(x2* + ẽ23ê3))ẽ2 + w − D′ẽ2′ (docs/methods/robust.md#tube),
    with full symmetric gains, every entry."""
    x = sp.symbols("x1:4", real=True)  # x2*
    ec1, ec2, d1s, d2s = (sp.Matrix(sp.symbols(f"{n}1:4", real=True)) for n in ("p", "v", "q", "u"))
    ec2dot = sp.Matrix(sp.symbols("vd1:4", real=True))
    w = sp.Matrix(sp.symbols("w1:4", real=True))
    a, d1, d3 = sp.symbols("a d1 d3", positive=True)
    D = sp.diag(d1, d1, d3)
    K1, K2, R = (
        sp.Matrix(3, 3, lambda i, j, n=n: sp.Symbol(f"{n}{min(i, j)}{max(i, j)}"))
        for n in ("k", "l", "m")
    )
    xs = sp.Matrix(x)
    e1, e2 = ec1 + d1s, ec2 + d2s
    # The exact nonlinear error dynamics: D′ė2 = −(I+K1)e1 − (R+K2 − a′G(x2* + e23ê3))e2 + w.
    rhs = -(EYE + K1) * e1 - (R + K2 - a * G(xs + sp.Matrix([0, 0, e2[2]]))) * e2 + w
    # D′δ̇2 = D′ė2 − D′ẽ2′.
    lhs = rhs - D * ec2dot
    W = -(EYE + K1) * ec1 - (R + K2 - a * G(xs + sp.Matrix([0, 0, ec2[2]]))) * ec2 + w - D * ec2dot
    s_delta = xs + ec2 + sp.Matrix([0, 0, d2s[2]])
    claimed = -(EYE + K1) * d1s - (R + K2 - a * G(s_delta)) * d2s + W
    assert sp.simplify(lhs - claimed) == sp.zeros(3, 1)
