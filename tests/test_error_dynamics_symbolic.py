"""The error dynamics (docs/paper-errata.md#error-dynamics) follow from model (4) under (29).

With full symmetric gains (docs/input.md#gains), the exact closed loop is

    ė1 = e2,   D ė2 = −(I+K1)e1 − (R + K2 − aG(x2*))e2 − C(e2)e2

(docs/paper-errata.md#error-dynamics)

and it equals ė = A(x2* + e23·ê3) e (the factorisation of omnicert.core.error_dynamics), whose
Jacobian at e = 0 is A(x2*), the matrix the linearised analysis integrates.  The code's
matrices and laws are then checked against these symbolic expressions at random points; the
laws are evaluated with B(φ) as printed in the paper and inverted numerically, independently of
the closed-form B⁻¹ the code uses.  The computed-torque closed loops of
docs/paper-errata.md#law-6 are derived the same way.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from omnicert.core.controller import (
    classical_computed_torque,
    corrected_computed_torque,
    passivity_torque,
)
from omnicert.core.error_dynamics import error_matrix, error_matrix_exact, error_rhs
from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters

a, d1, d3, r, L, phi = sp.symbols("a d1 d3 r L phi", positive=True)
D = sp.diag(d1, d1, d3)
EYE = sp.eye(3)


def sym_symmetric(name):
    """A full symmetric 3x3 matrix of symbols (docs/input.md#gains: gains may be full symmetric)."""
    s = sp.symbols(f"{name}_11 {name}_12 {name}_13 {name}_22 {name}_23 {name}_33")
    return sp.Matrix([[s[0], s[1], s[2]], [s[1], s[3], s[4]], [s[2], s[4], s[5]]])


def vec(name):
    return sp.Matrix(sp.symbols(f"{name}1 {name}2 {name}3"))


def C(v):
    """C(q̇) = a[[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]] (docs/paper-errata.md#model)."""
    return sp.Matrix([[0, a * v[2], 0], [-a * v[2], 0, 0], [0, 0, 0]])


def Ca(v):
    """C_a(v) = (a/2)[[0, v3, v2], [−v3, 0, −v1], [−v2, v1, 0]].

    As in docs/paper-errata.md#property-1.
    """
    return a / 2 * sp.Matrix([[0, v[2], v[1]], [-v[2], 0, -v[0]], [-v[1], v[0], 0]])


def G(s):
    return sp.Matrix([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])


def Cr(v):
    """C_r(q̇_d) = a[[0, 0, 0], [0, 0, 0], [ẏ_d, −ẋ_d, 0]] (docs/paper-errata.md#law-6)."""
    return sp.Matrix([[0, 0, 0], [0, 0, 0], [a * v[1], -a * v[0], 0]])


def B_printed():
    delta = sp.pi / 6
    return (
        sp.Matrix(
            [
                [-sp.sin(delta + phi), -sp.sin(delta - phi), sp.cos(phi)],
                [sp.cos(delta + phi), -sp.cos(delta - phi), sp.sin(phi)],
                [L, L, L],
            ]
        )
        / r
    )


K1, K2, R = sym_symmetric("k1"), sym_symmetric("k2"), sym_symmetric("r")
q, qd = vec("q"), vec("qd")  # actual pose and rate
p, v, acc = vec("p"), vec("v"), vec("acc")  # q_d, q̇_d, q̈_d
e1, e2 = q - p, qd - v


def law_29_force():
    """B(φ)τ of law (29): D q̈_d + C(q̇_d)q̇_d − (I+K1)e1 − (R+K2)e2.

    As in docs/paper-errata.md#controller-29.
    """
    return D * acc + C(v) * v - (EYE + K1) * e1 - (R + K2) * e2


def closed_loop_D_e2dot(force):
    """D ė2 from model (4), D q̈ + C(q̇)q̇ = B(φ)τ = force (Bτ written as the force)."""
    return force - C(qd) * qd - D * acc


def design_rhs():
    return -(EYE + K1) * e1 - (R + K2 - a * G(v)) * e2 - C(e2) * e2


def A_of(s):
    Dinv = sp.diag(1 / d1, 1 / d1, 1 / d3)
    top = sp.zeros(3, 3).row_join(EYE)
    bottom = (-Dinv * (EYE + K1)).row_join(-Dinv * (R + K2 - a * G(s)))
    return top.col_join(bottom)


def test_error_dynamics_follow_from_model_4_under_law_29_with_full_gains():
    residual = closed_loop_D_e2dot(law_29_force()) - design_rhs()
    assert sp.expand(residual) == sp.zeros(3, 1)


def test_coriolis_difference_is_aG_minus_the_quadratic_term():
    # C(q̇_d)q̇_d − C(q̇)q̇ = aG(q̇_d)e2 − C(e2)e2 for q̇ = q̇_d + e2 (the step behind item 6).
    lhs = C(v) * v - C(qd) * qd
    rhs = a * G(v) * e2 - C(e2) * e2
    assert sp.expand(lhs - rhs) == sp.zeros(3, 1)


def test_quadratic_term_is_the_linear_system_at_the_actual_yaw_rate():
    # error_dynamics: a·G(s)e2 − C(e2)e2 = a·G(s + e23·ê3)e2, so ė = A(x2* + e23·ê3)e exactly.
    e = sp.Matrix.vstack(e1, e2)
    shifted = v + sp.Matrix([0, 0, e2[2]])
    exact = sp.Matrix.vstack(e2, sp.diag(1 / d1, 1 / d1, 1 / d3) * design_rhs())
    assert sp.expand(A_of(shifted) * e - exact) == sp.zeros(6, 1)
    # C(e2)e2 depends on e23 alone in the sense of docs/methods/common-lmi.md#nonlinear-term.
    assert sp.expand(C(e2) * e2 - a * e2[2] * sp.Matrix([e2[1], -e2[0], 0])) == sp.zeros(3, 1)


def test_linearisation_at_zero_error_is_A_of_the_reference_velocity():
    rhs = sp.Matrix.vstack(e2, sp.diag(1 / d1, 1 / d1, 1 / d3) * design_rhs())
    # Differentiate with respect to the error coordinates: substitute q = p + ε1, q̇ = v + ε2.
    eps = sp.Matrix(sp.symbols("eps1:7"))
    subs = {q[i]: p[i] + eps[i] for i in range(3)} | {qd[i]: v[i] + eps[3 + i] for i in range(3)}
    rhs_eps = rhs.subs(subs)
    jac = rhs_eps.jacobian(eps).subs({x: 0 for x in eps})
    assert sp.simplify(jac - A_of(v)) == sp.zeros(6, 6)


def test_corrected_law_6_closed_loop_is_skew_and_dissipative():
    # docs/paper-errata.md#law-6: D ë1 + [2C_a(q̇_d) + C_a(e2)]e2 + K_d e2 + K_p e1 = 0, with a skew
    # bracket, so V̇_CT = e2ᵀ D ë1 + e1ᵀ K_p e2 = −e2ᵀ K_d e2.
    Kp, Kd = sym_symmetric("kp"), sym_symmetric("kd")
    force = D * acc + C(v) * v - Kp * e1 - Kd * e2 + Cr(v) * qd
    D_e2dot = closed_loop_D_e2dot(force)
    bracket = 2 * Ca(v) + Ca(e2)
    assert sp.expand(D_e2dot + bracket * e2 + Kd * e2 + Kp * e1) == sp.zeros(3, 1)
    assert sp.expand(bracket + bracket.T) == sp.zeros(3, 3)
    vdot = (e2.T * D_e2dot + e1.T * Kp * e2)[0]
    assert sp.expand(vdot + (e2.T * Kd * e2)[0]) == 0


def test_classical_computed_torque_closed_loop_is_linear():
    Kp, Kd = sym_symmetric("kp"), sym_symmetric("kd")
    force = D * (acc - Kp * e1 - Kd * e2) + C(qd) * qd
    ddot_e1 = D.inv() * closed_loop_D_e2dot(force)
    assert sp.simplify(ddot_e1 + Kp * e1 + Kd * e2) == sp.zeros(3, 1)


def test_circle_feedforward_is_the_body_centripetal_force():
    # x = ρ cos θ, y = ρ sin θ, θ = wt, tangent heading: D q̈_d + C(q̇_d)q̇_d with
    # d1 = M_p + a is −M_p ρ w² (cos θ, sin θ, 0): the wheels' inertia terms cancel.
    t, rho, w, Mp = sp.symbols("t rho w M_p", positive=True)
    pose = sp.Matrix([rho * sp.cos(w * t), rho * sp.sin(w * t), w * t + sp.pi / 2])
    vel, accel = pose.diff(t), pose.diff(t, 2)
    ff = (D * accel + C(vel) * vel).subs(d1, Mp + a)
    expected = -Mp * rho * w**2 * sp.Matrix([sp.cos(w * t), sp.sin(w * t), 0])
    assert sp.simplify(ff - expected) == sp.zeros(3, 1)


# ---- the code against the symbolic expressions, full gains ---------------------------------

ROBOT = RobotParameters(
    mass=Fraction("9.58"),
    yaw_inertia=Fraction("0.17"),
    wheel_inertia=Fraction("0.52"),
    wheel_radius=Fraction("0.03812"),
    wheel_distance=Fraction("0.1877"),
)
K1_N = [[200, 20, -15], [20, 180, 10], [-15, 10, 150]]
K2_N = [[200, -5, 8], [-5, 190, 3], [8, 3, 100]]
R_N = [[200, 0, 12], [0, 210, -6], [12, -6, 30]]
GAINS = Gains(
    K1=tuple(tuple(Fraction(x) for x in row) for row in K1_N),
    K2=tuple(tuple(Fraction(x) for x in row) for row in K2_N),
    R=tuple(tuple(Fraction(x) for x in row) for row in R_N),
)


def numeric_subs():
    out = {
        a: float(ROBOT.a),
        d1: float(ROBOT.d1),
        d3: float(ROBOT.d3),
        r: float(ROBOT.wheel_radius),
        L: float(ROBOT.wheel_distance),
    }
    for name, M in (("k1", K1_N), ("k2", K2_N), ("r", R_N)):
        for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
            out[sp.Symbol(f"{name}_{i + 1}{j + 1}")] = float(M[i][j])
    return out


@pytest.fixture(scope="module")
def lambdified():
    subs = numeric_subs()
    A_fn = sp.lambdify([v], A_of(v).subs(subs), "numpy")
    rhs = sp.Matrix.vstack(e2, sp.diag(1 / d1, 1 / d1, 1 / d3) * design_rhs()).subs(subs)
    rhs_fn = sp.lambdify([q, qd, p, v], rhs, "numpy")
    B_fn = sp.lambdify([phi], B_printed().subs(subs), "numpy")
    force_fn = sp.lambdify([q, qd, p, v, acc], law_29_force().subs(subs), "numpy")
    return A_fn, rhs_fn, B_fn, force_fn


def test_code_error_matrix_and_rhs_equal_the_symbolic_ones(lambdified):
    A_fn, rhs_fn, _, _ = lambdified
    rng = np.random.default_rng(7)
    for _ in range(20):
        s = rng.normal(size=3)
        np.testing.assert_allclose(
            error_matrix(ROBOT, GAINS, s), np.array(A_fn(s), float), rtol=1e-12, atol=1e-14
        )
        qv, qdv, pv = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        e = np.concatenate([qv - pv, qdv - s])
        np.testing.assert_allclose(
            error_rhs(ROBOT, GAINS, s, e),
            np.array(rhs_fn(qv, qdv, pv, s), float).ravel(),
            rtol=1e-11,
            atol=1e-12,
        )


def test_exact_error_matrix_equals_the_symbolic_one_exactly():
    # error_matrix_exact builds A(s) for every exact proof (LMI, periodic): with full gains and
    # rational s it must equal the symbolic A of the derivation above, entry for entry.
    subs = {
        a: sp.Rational(str(ROBOT.a)),
        d1: sp.Rational(str(ROBOT.d1)),
        d3: sp.Rational(str(ROBOT.d3)),
    }
    for name, M in (("k1", K1_N), ("k2", K2_N), ("r", R_N)):
        for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
            subs[sp.Symbol(f"{name}_{i + 1}{j + 1}")] = sp.Integer(M[i][j])
    for s in [(0, 0, 0), (Fraction(3, 7), Fraction(-5, 11), Fraction(13, 17)), (1, 2, -3)]:
        exact = error_matrix_exact(ROBOT, GAINS, [Fraction(x) for x in s])
        sym = A_of(sp.Matrix([sp.Rational(str(Fraction(x))) for x in s])).subs(subs)
        for i in range(6):
            for j in range(6):
                assert sp.Rational(str(exact[i][j])) == sp.simplify(sym[i, j]), (s, i, j)


def test_code_laws_equal_the_symbolic_laws_with_the_printed_B(lambdified):
    _, _, B_fn, force_fn = lambdified
    rng = np.random.default_rng(11)
    a_f, Dn = float(ROBOT.a), np.diag([float(ROBOT.d1), float(ROBOT.d1), float(ROBOT.d3)])
    for _ in range(20):
        qv, qdv, pv, vv, av = (rng.normal(size=3) for _ in range(5))
        B = np.array(B_fn(qv[2]), float)
        tau = np.linalg.solve(B, np.array(force_fn(qv, qdv, pv, vv, av), float).ravel())
        np.testing.assert_allclose(
            passivity_torque(ROBOT, GAINS, qv, qdv, pv, vv, av), tau, rtol=1e-10, atol=1e-12
        )
        Cv = a_f * np.array([vv[1] * vv[2], -vv[0] * vv[2], 0.0])  # C(q̇_d)q̇_d
        Cq = a_f * np.array([qdv[1] * qdv[2], -qdv[0] * qdv[2], 0.0])  # C(q̇)q̇
        Crq = a_f * np.array([0.0, 0.0, vv[1] * qdv[0] - vv[0] * qdv[1]])  # C_r(q̇_d)q̇
        kp, kd = 3.0, 2.5
        f6 = Dn @ av + Cv - kp * (qv - pv) - kd * (qdv - vv) + Crq
        np.testing.assert_allclose(
            corrected_computed_torque(ROBOT, kp, kd, qv, qdv, pv, vv, av),
            np.linalg.solve(B, f6),
            rtol=1e-10,
            atol=1e-12,
        )
        fct = Dn @ (av - kp * (qv - pv) - kd * (qdv - vv)) + Cq
        np.testing.assert_allclose(
            classical_computed_torque(ROBOT, kp, kd, qv, qdv, pv, vv, av),
            np.linalg.solve(B, fct),
            rtol=1e-10,
            atol=1e-12,
        )
