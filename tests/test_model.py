"""Robot model (4) with the paper's errata fixed: Table 1 numbers, structural identities, B(φ).

References are docs/paper-errata.md (#model, #model-numbers, #property-1, #section-3-1,
#error-dynamics, #table-1) and hand-derived closed forms; never the code's own output.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.core.model import (
    RobotParameters,
    coriolis,
    coriolis_alt,
    input_matrix,
    input_matrix_inverse,
    matrix_F,
    matrix_G,
)

#: Table 1 robot with I_p = 0.17 (docs/paper-errata.md#not-given; the paper omits I_p).
TABLE1 = RobotParameters(
    mass=Fraction("9.58"),
    yaw_inertia=Fraction("0.17"),
    wheel_inertia=Fraction("0.52"),
    wheel_radius=Fraction("0.03812"),
    wheel_distance=Fraction("0.1877"),
)
A = float(TABLE1.a)
R_WHEEL = 0.03812
L_WHEEL = 0.1877

# Bounded floats keep the identities' rounding errors small relative to their size; entries
# below 1e-6 are flushed to 0, since LAPACK's eigensolvers lose about 1e-6 relative on matrices
# that mix 1 with 1e-159 (seen with hypothesis), a float artefact unrelated to the identities.
coord = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False).map(
    lambda x: 0.0 if abs(x) < 1e-6 else x
)
vec3 = st.tuples(coord, coord, coord).map(np.array)
angle = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False, allow_infinity=False)


# ---- Table 1 numbers (docs/paper-errata.md#table-1) -----------------------------------------


def test_table1_a_d1_d3_match_the_audit():
    # docs/paper-errata.md#table-1 prints 6 significant figures; a and d1 agree to 1e-6
    # relative at that precision, d3 = 37.992 only to its printed last digit (±5e-4).
    assert float(TABLE1.a) == pytest.approx(536.771, rel=1e-6)
    assert float(TABLE1.d1) == pytest.approx(546.351, rel=1e-6)
    assert float(TABLE1.d3) == pytest.approx(37.992, abs=5e-4)


def test_table1_parameters_are_exact_rationals_of_the_decimals():
    r, ip, m, iphi, L = (Fraction(x) for x in ("0.03812", "0.17", "9.58", "0.52", "0.1877"))
    a = 3 * iphi / (2 * r * r)
    assert TABLE1.a == a
    assert TABLE1.d1 == m + a
    # docs/paper-errata.md#model-numbers: d3 = I_p + 2 a L², the printed 3 I_r L²/r² rewritten.
    assert TABLE1.d3 == ip + 2 * a * L * L
    # docs/paper-errata.md#model-numbers: d3 = 37.822 + I_p.
    assert float(TABLE1.d3 - ip) == pytest.approx(37.822, abs=5e-4)
    # D = diag(d1, d1, d3) by hand from Table 1's raw decimals, d3 in the paper's printed form
    # I_p + 3 I_r L²/r² (not the 2aL² form above), and against the printed numbers of
    # docs/paper-errata.md#table-1.
    d1_hand = m + 3 * iphi / (2 * r * r)
    d3_hand = ip + 3 * iphi * L * L / (r * r)
    assert TABLE1.inertia_exact == ((d1_hand, 0, 0), (0, d1_hand, 0), (0, 0, d3_hand))
    np.testing.assert_allclose(
        TABLE1.inertia, np.diag([float(d1_hand), float(d1_hand), float(d3_hand)]), rtol=0
    )
    # docs/paper-errata.md#table-1: d1 = 546.351 kg, d3 = 37.992 kg m² (half a unit of the
    # last digit).
    np.testing.assert_allclose(
        np.diag(TABLE1.inertia), [546.351, 546.351, 37.992], rtol=0, atol=5e-4
    )


def test_wheel_inertia_dominates_the_mass():
    # docs/paper-errata.md#model-numbers: a / M_p ≈ 56.
    assert float(TABLE1.a / TABLE1.mass) == pytest.approx(56, abs=0.5)


# ---- Coriolis terms (docs/paper-errata.md#model, #property-1) --------------------------------


def test_coriolis_layout_uses_the_yaw_rate():
    # C(q̇) = a [[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]] (the paper prints φ, a typo).
    C = coriolis(2.0, np.array([5.0, 7.0, 3.0]))
    np.testing.assert_array_equal(C, [[0, 6, 0], [-6, 0, 0], [0, 0, 0]])


def test_coriolis_alt_layout():
    # C_a(v) = (a/2) [[0, v3, v2], [−v3, 0, −v1], [−v2, v1, 0]] (Property 1, 'y' read as ẏ).
    Ca = coriolis_alt(2.0, np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(Ca, [[0, 3, 2], [-3, 0, -1], [-2, 1, 0]])


@given(vec3)
def test_coriolis_alt_is_skew(v):
    Ca = coriolis_alt(A, v)
    np.testing.assert_allclose(Ca, -Ca.T, atol=0)


@given(vec3)
def test_coriolis_is_skew_and_does_no_work(v):
    C = coriolis(A, v)
    np.testing.assert_allclose(C, -C.T, atol=0)
    assert abs(v @ C @ v) <= 1e-9 * A * (1 + v @ v) ** 1.5


@given(vec3)
def test_coriolis_alt_times_v_equals_coriolis_times_v(v):
    lhs = coriolis_alt(A, v) @ v
    rhs = coriolis(A, v) @ v
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-9 * A * (1 + v @ v))


@given(vec3)
def test_coriolis_alt_norm_is_half_a_times_norm(v):
    # docs/paper-errata.md#property-1: ‖C_a(q̇)‖₂ = (a/2)‖q̇‖ with equality; Frobenius (a/√2)‖q̇‖.
    Ca = coriolis_alt(A, v)
    n = float(np.linalg.norm(v))
    assert np.linalg.norm(Ca, 2) == pytest.approx(A / 2 * n, rel=1e-9, abs=1e-9)
    assert np.linalg.norm(Ca, "fro") == pytest.approx(A / math.sqrt(2) * n, rel=1e-9, abs=1e-9)


def test_coriolis_alt_argument_order_matters():
    # docs/paper-errata.md#property-1: C_a(v)w ≠ C_a(w)v (row 3 differs).
    v, w = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    assert not np.allclose(coriolis_alt(1.0, v) @ w, coriolis_alt(1.0, w) @ v)


def test_coriolis_vectorises_over_leading_axes():
    vs = np.arange(12.0).reshape(2, 2, 3)
    out = coriolis_alt(A, vs)
    assert out.shape == (2, 2, 3, 3)
    np.testing.assert_array_equal(out[1, 0], coriolis_alt(A, vs[1, 0]))


# ---- F and G (docs/paper-errata.md#section-3-1) -----------------------------------------------


def test_F_and_G_layout():
    s = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(matrix_F(s), [[0, 0, 2], [0, 0, -1], [2, -1, 0]])
    np.testing.assert_array_equal(matrix_G(s), [[0, -3, -2], [3, 0, 1], [0, 0, 0]])


@given(vec3)
def test_norm_of_F_is_the_planar_speed(s):
    assert np.linalg.norm(matrix_F(s), 2) == pytest.approx(
        math.hypot(s[0], s[1]), rel=1e-9, abs=1e-12
    )


@given(vec3)
def test_eigenvalues_of_F_are_zero_and_plus_minus_rho(s):
    rho = math.hypot(s[0], s[1])
    np.testing.assert_allclose(
        np.linalg.eigvalsh(matrix_F(s)), [-rho, 0.0, rho], atol=1e-9 * (1 + rho)
    )


@given(vec3)
def test_norm_of_G_is_the_speed_norm(s):
    assert np.linalg.norm(matrix_G(s), 2) == pytest.approx(
        float(np.linalg.norm(s)), rel=1e-9, abs=1e-12
    )


@given(vec3)
def test_symmetric_part_of_G_is_minus_half_F(s):
    G = matrix_G(s)
    np.testing.assert_allclose((G + G.T) / 2, -matrix_F(s) / 2, atol=0)


@given(vec3, vec3)
def test_coriolis_linearisation_is_a_G(qd, e2):
    # D ė2 of (29): the Coriolis difference −C(q̇)q̇ + C(q̇d)q̇d with q̇ = q̇d + e2 equals
    # aG(q̇d)e2 − C(e2)e2 (docs/paper-errata.md#error-dynamics).
    qdot = qd + e2
    lhs = -coriolis(A, qdot) @ qdot + coriolis(A, qd) @ qd
    rhs = A * matrix_G(qd) @ e2 - coriolis(A, e2) @ e2
    scale = A * (1 + float(qdot @ qdot) + float(qd @ qd))
    np.testing.assert_allclose(lhs, rhs, atol=1e-12 * scale)


# ---- B(φ) and its inverse (docs/paper-errata.md#model-numbers) -------------------------------


@given(angle)
def test_B_times_closed_form_inverse_is_identity(phi):
    B = input_matrix(TABLE1, phi)
    np.testing.assert_allclose(B @ input_matrix_inverse(TABLE1, phi), np.eye(3), atol=1e-12)
    np.testing.assert_allclose(input_matrix_inverse(TABLE1, phi) @ B, np.eye(3), atol=1e-12)


@given(angle)
def test_B_is_Rt_J1t_over_r(phi):
    # docs/paper-errata.md#model-numbers: B = Rᵀ(φ)Eᵀ = (1/r) Rᵀ(φ) J1ᵀ,
    # J1 = [[−½, √3/2, L], [−½, −√3/2, L], [1, 0, L]].
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    J1 = np.array(
        [[-0.5, math.sqrt(3) / 2, L_WHEEL], [-0.5, -math.sqrt(3) / 2, L_WHEEL], [1.0, 0.0, L_WHEEL]]
    )
    np.testing.assert_allclose(
        input_matrix(TABLE1, phi), R.T @ J1.T / R_WHEEL, rtol=1e-12, atol=1e-9
    )


@given(angle)
def test_B_Bt_is_constant(phi):
    # docs/paper-errata.md#model-numbers: BBᵀ = diag(3/2, 3/2, 3L²)/r², independent of φ.
    B = input_matrix(TABLE1, phi)
    expected = np.diag([1.5, 1.5, 3 * L_WHEEL**2]) / R_WHEEL**2
    np.testing.assert_allclose(B @ B.T, expected, rtol=1e-12, atol=1e-8)


@given(angle)
def test_condition_number_of_B_is_one_over_sqrt2_L(phi):
    # docs/paper-errata.md#model-numbers: cond₂(B) = 1/(√2 L) = 3.767218 for every φ;
    # singular values √6/(2r) (×2), √3L/r.
    B = input_matrix(TABLE1, phi)
    assert np.linalg.cond(B, 2) == pytest.approx(1 / (math.sqrt(2) * L_WHEEL), rel=1e-10)
    sv = np.linalg.svd(B, compute_uv=False)
    np.testing.assert_allclose(
        sv, [math.sqrt(6) / (2 * R_WHEEL)] * 2 + [math.sqrt(3) * L_WHEEL / R_WHEEL], rtol=1e-10
    )


def test_condition_number_and_determinant_match_the_audit_numbers():
    B = input_matrix(TABLE1, 0.3)
    assert np.linalg.cond(B, 2) == pytest.approx(3.767218, rel=1e-6)
    # det B = 3√3 L/(2r³) = 8803.54 for every φ.
    assert np.linalg.det(B) == pytest.approx(
        3 * math.sqrt(3) * L_WHEEL / (2 * R_WHEEL**3), rel=1e-10
    )
    assert np.linalg.det(B) == pytest.approx(8803.54, abs=5e-3)


def test_B_vectorises_over_angles():
    phis = np.linspace(-3, 3, 7)
    Bs = input_matrix(TABLE1, phis)
    Binv = input_matrix_inverse(TABLE1, phis)
    assert Bs.shape == Binv.shape == (7, 3, 3)
    np.testing.assert_allclose(Bs @ Binv, np.broadcast_to(np.eye(3), (7, 3, 3)), atol=1e-12)


# ---- Symbolic: the error dynamics follow from model (4) under law (29) -----------------------
# (docs/paper-errata.md#error-dynamics)


def _sym_coriolis(a, v):
    return sp.Matrix([[0, a * v[2], 0], [-a * v[2], 0, 0], [0, 0, 0]])


def _sym_G(s):
    return sp.Matrix([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])


def test_error_dynamics_follow_from_model_4_under_law_29_symbolically():
    a, d1, d3, r, L, phi = sp.symbols("a d1 d3 r L phi", positive=True)
    q = sp.Matrix(sp.symbols("x y th"))
    qdot = sp.Matrix(sp.symbols("xd yd thd"))
    qr = sp.Matrix(sp.symbols("xr yr thr"))
    qr_dot = sp.Matrix(sp.symbols("xrd yrd thrd"))
    qr_ddot = sp.Matrix(sp.symbols("xrdd yrdd thrdd"))
    k1 = sp.diag(*sp.symbols("k11 k12 k13"))
    k2 = sp.diag(*sp.symbols("k21 k22 k23"))
    Rg = sp.diag(*sp.symbols("r1 r2 r3"))
    D = sp.diag(d1, d1, d3)
    eye = sp.eye(3)
    delta = sp.pi / 6
    B = (
        sp.Matrix(
            [
                [-sp.sin(delta + phi), -sp.sin(delta - phi), sp.cos(phi)],
                [sp.cos(delta + phi), -sp.cos(delta - phi), sp.sin(phi)],
                [L, L, L],
            ]
        )
        / r
    )
    J1 = sp.Matrix(
        [
            [-sp.Rational(1, 2), sp.sqrt(3) / 2, L],
            [-sp.Rational(1, 2), -sp.sqrt(3) / 2, L],
            [1, 0, L],
        ]
    )
    Rot = sp.Matrix([[sp.cos(phi), sp.sin(phi), 0], [-sp.sin(phi), sp.cos(phi), 0], [0, 0, 1]])
    B_inv = r * J1 * Rot * sp.diag(sp.Rational(2, 3), sp.Rational(2, 3), 1 / (3 * L**2))
    # Entry by entry: expand sin(π/6 ± φ) and cos(π/6 ± φ), then sin² + cos² = 1.
    BB_inv = (B * B_inv).applyfunc(lambda x: sp.trigsimp(sp.expand(sp.expand_trig(x))))
    assert BB_inv == eye

    e1, e2 = q - qr, qdot - qr_dot
    # Law (29), docs/paper-errata.md#controller-29: τ = B⁻¹ u with
    # u = D q̈d + C(q̇d)q̇d − (I+K1)e1 − (R+K2)e2.
    u = D * qr_ddot + _sym_coriolis(a, qr_dot) * qr_dot - (eye + k1) * e1 - (Rg + k2) * e2
    # Model (4): D q̈ + C(q̇)q̇ = B(φ)τ, so D ė2 = Bτ − C(q̇)q̇ − D q̈d, and Bτ = (BB⁻¹)u.
    b_tau = BB_inv * u
    d_e2dot = b_tau - _sym_coriolis(a, qdot) * qdot - D * qr_ddot
    design = -(eye + k1) * e1 - (Rg + k2 - a * _sym_G(qr_dot)) * e2 - _sym_coriolis(a, e2) * e2
    assert sp.expand(d_e2dot - design) == sp.zeros(3, 1)
    # Row 3 is linear and decoupled: d3 ë13 + (r3 + k23) ė13 + (1 + k13) e13 = 0.
    assert sp.expand(design[2] + (1 + k1[2, 2]) * e1[2] + (Rg[2, 2] + k2[2, 2]) * e2[2]) == 0


def test_symbolic_matrices_match_the_code():
    a = 3.5
    v = np.array([0.3, -1.2, 2.5])
    s_v = [sp.Float(x) for x in v]
    np.testing.assert_allclose(
        coriolis(a, v), np.array(_sym_coriolis(a, s_v), dtype=float), atol=1e-15
    )
    np.testing.assert_allclose(matrix_G(v), np.array(_sym_G(s_v), dtype=float), atol=1e-15)


@settings(max_examples=25)
@given(st.floats(min_value=0.01, max_value=1.0), st.floats(min_value=0.05, max_value=1.0), angle)
def test_inverse_holds_for_other_geometries(r, L, phi):
    params = RobotParameters(
        mass=Fraction(1),
        yaw_inertia=Fraction(1),
        wheel_inertia=Fraction(1),
        wheel_radius=Fraction(r),
        wheel_distance=Fraction(L),
    )
    B = input_matrix(params, phi)
    np.testing.assert_allclose(B @ input_matrix_inverse(params, phi), np.eye(3), atol=1e-10)
    assert np.linalg.cond(B, 2) == pytest.approx(
        max(1 / (math.sqrt(2) * L), math.sqrt(2) * L), rel=1e-9
    )
