"""Control laws (29), (6) corrected, and classical computed torque.

Expected values come from hand evaluations of the printed formulas (the paper's B(φ), the
corrected laws and closed loops of docs/paper-errata.md), never from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.core.controller import (
    ComputedTorqueLaw,
    PassivityLaw,
    classical_computed_torque,
    coriolis_correction,
    corrected_computed_torque,
    feedforward_torque,
    passivity_torque,
)

# Table 1 robot, written out (the paper's Section 4 values; I_p = 0.17 as in
# docs/paper-errata.md#table-1).
M_P, I_P, I_R, R_W, L_W = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_HAND = 3 * I_R / (2 * R_W**2)
D1_HAND = M_P + A_HAND
D3_HAND = I_P + 3 * I_R * L_W**2 / R_W**2
D_HAND = np.diag([D1_HAND, D1_HAND, D3_HAND])
K1_T1 = np.diag([200.0, 200.0, 200.0])
K2_T1 = np.diag([200.0, 200.0, 100.0])
R_T1 = np.diag([200.0, 200.0, 30.0])


def b_hand(phi: float) -> np.ndarray:
    """B(φ) of eq. (4) at δ = 30°, typed from the paper."""
    d = math.radians(30.0)
    return (1.0 / R_W) * np.array(
        [
            [-math.sin(d + phi), -math.sin(d - phi), math.cos(phi)],
            [math.cos(d + phi), -math.cos(d - phi), math.sin(phi)],
            [L_W, L_W, L_W],
        ]
    )


def c_hand(a: float, v: np.ndarray) -> np.ndarray:
    """C(q̇) = a[[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]] (docs/paper-errata.md#model)."""
    return a * np.array([[0.0, v[2], 0.0], [-v[2], 0.0, 0.0], [0.0, 0.0, 0.0]])


def ca_hand(a: float, v: np.ndarray) -> np.ndarray:
    """C_a(v) = (a/2)[[0, v3, v2], [−v3, 0, −v1], [−v2, v1, 0]].

    As in docs/paper-errata.md#property-1.
    """
    return 0.5 * a * np.array([[0.0, v[2], v[1]], [-v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def g_hand(s: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -s[2], -s[1]], [s[2], 0.0, s[0]], [0.0, 0.0, 0.0]])


def model_acceleration(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """q̈ from model (4), D q̈ + C(q̇) q̇ = B(φ) τ, with the hand-typed matrices."""
    return np.linalg.solve(D_HAND, b_hand(q[2]) @ tau - c_hand(A_HAND, qd) @ qd)


# The paper's initial instant: robot at x1(0) = (0, 0, 1.5), at rest; reference on the circle
# of radius 0.5 m at w = 0.5 rad/s, tangent heading: q_d(0) = (0.5, 0, π/2),
# q̇_d(0) = (0, ρw, w) = (0, 0.25, 0.5), q̈_d(0) = (−ρw², 0, 0) = (−0.125, 0, 0).
Q0 = np.array([0.0, 0.0, 1.5])
QD0 = np.zeros(3)
REF_POSE0 = np.array([0.5, 0.0, math.pi / 2])
REF_VEL0 = np.array([0.0, 0.25, 0.5])
REF_ACC0 = np.array([-0.125, 0.0, 0.0])


def paper_torque_at_zero_by_hand() -> np.ndarray:
    e1 = Q0 - REF_POSE0
    e2 = QD0 - REF_VEL0
    # C(q̇_d) q̇_d = a φ̇_d (ẏ_d, −ẋ_d, 0) = a · 0.5 · (0.25, 0, 0).
    coriolis_ff = np.array([A_HAND * 0.5 * 0.25, 0.0, 0.0])
    f = D_HAND @ REF_ACC0 + coriolis_ff - (np.eye(3) + K1_T1) @ e1 - (R_T1 + K2_T1) @ e2
    return np.linalg.solve(b_hand(1.5), f)


def test_law_29_at_the_papers_initial_state_equals_the_hand_evaluation(paper_spec):
    expected = paper_torque_at_zero_by_hand()
    got = passivity_torque(
        paper_spec.robot, paper_spec.gains, Q0, QD0, REF_POSE0, REF_VEL0, REF_ACC0
    )
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_peak_torque_at_t0_is_8_08_on_wheel_3(paper_spec):
    # issue 4: "the peak wheel torque is 8.08 N m (wheel 3, at t = 0)".
    tau = passivity_torque(
        paper_spec.robot, paper_spec.gains, Q0, QD0, REF_POSE0, REF_VEL0, REF_ACC0
    )
    assert int(np.argmax(np.abs(tau))) == 2
    # 8.08 is printed to 3 digits (hand value 8.07709…, test above): half a unit of the last.
    assert abs(tau[2]) == pytest.approx(8.08, abs=0.005)


def test_coriolis_correction_layout_and_annihilates_the_reference_velocity():
    v = np.array([0.3, -0.7, 1.1])
    cr = coriolis_correction(2.0, v)
    np.testing.assert_array_equal(cr, [[0, 0, 0], [0, 0, 0], [2 * -0.7, -2 * 0.3, 0]])
    np.testing.assert_allclose(cr @ v, 0.0, atol=1e-15)


finite = st.floats(-3.0, 3.0, allow_nan=False)
vec3 = st.tuples(finite, finite, finite).map(np.array)


@settings(max_examples=60, deadline=None)
@given(q=vec3, qd=vec3, p=vec3, v=vec3, acc=vec3)
def test_closed_loop_of_29_is_the_audits_error_dynamics(paper_spec, q, qd, p, v, acc):
    # docs/paper-errata.md#error-dynamics: D ė2 = −(I+K1)e1 − (R + K2 − aG(q̇_d))e2 − C(e2)e2.
    tau = passivity_torque(paper_spec.robot, paper_spec.gains, q, qd, p, v, acc)
    e1, e2 = q - p, qd - v
    lhs = D_HAND @ (model_acceleration(q, qd, tau) - acc)
    rhs = (
        -(np.eye(3) + K1_T1) @ e1
        - (R_T1 + K2_T1 - A_HAND * g_hand(v)) @ e2
        - c_hand(A_HAND, e2) @ e2
    )
    np.testing.assert_allclose(lhs, rhs, rtol=1e-9, atol=1e-8)


@settings(max_examples=60, deadline=None)
@given(q=vec3, qd=vec3, p=vec3, v=vec3, acc=vec3)
def test_corrected_law_6_closed_loop_is_skew_and_dissipative(paper_spec, q, qd, p, v, acc):
    # docs/paper-errata.md#law-6: D ë1 + [2C_a(q̇_d) + C_a(e2)] e2 + K_d e2 + K_p e1 = 0, hence
    # V̇_CT = e2ᵀ D ë1 + e1ᵀ K_p e2 = −e2ᵀ K_d e2.
    kp = np.array([[30.0, 2.0, 0.0], [2.0, 20.0, 1.0], [0.0, 1.0, 5.0]])
    kd = np.diag([40.0, 35.0, 6.0])
    tau = corrected_computed_torque(paper_spec.robot, kp, kd, q, qd, p, v, acc)
    e1, e2 = q - p, qd - v
    ddot_e1 = model_acceleration(q, qd, tau) - acc
    residual = (
        D_HAND @ ddot_e1 + (2 * ca_hand(A_HAND, v) + ca_hand(A_HAND, e2)) @ e2 + kd @ e2 + kp @ e1
    )
    np.testing.assert_allclose(residual, 0.0, atol=1e-8 * (1 + np.abs(D_HAND @ ddot_e1).max()))
    vdot = e2 @ D_HAND @ ddot_e1 + e1 @ kp @ e2
    assert vdot == pytest.approx(-(e2 @ kd @ e2), rel=1e-8, abs=1e-8)


@settings(max_examples=60, deadline=None)
@given(q=vec3, qd=vec3, p=vec3, v=vec3, acc=vec3, kp=st.floats(0.01, 100.0))
def test_classical_computed_torque_linearises_model_4_exactly(paper_spec, q, qd, p, v, acc, kp):
    # docs/methods/simulation.md#computed-torque: ë1 = −K_p e1 − K_d e2.
    kd = 2 * math.sqrt(kp)
    tau = classical_computed_torque(paper_spec.robot, kp, kd, q, qd, p, v, acc)
    e1, e2 = q - p, qd - v
    ddot_e1 = model_acceleration(q, qd, tau) - acc
    np.testing.assert_allclose(ddot_e1, -kp * e1 - kd * e2, rtol=1e-9, atol=1e-9 * (1 + kp))


def test_critically_damped_law_has_kd_two_sqrt_kp(paper_spec):
    law = ComputedTorqueLaw.critically_damped(paper_spec.robot, 0.49)
    np.testing.assert_allclose(law.kp, 0.49 * np.eye(3))
    np.testing.assert_allclose(law.kd, 1.4 * np.eye(3))
    assert law.classical


def test_law_6_with_audit_gains_is_29_plus_the_cr_term_and_equal_at_rest(paper_spec):
    # docs/methods/simulation.md#computed-torque: law (6) corrected with K_p = I + K1,
    # K_d = R + K2 equals (29) at t = 0 (the robot starts at rest, q̇ = 0, so C_r(q̇_d)q̇ = 0):
    # no comparison.
    robot, gains = paper_spec.robot, paper_spec.gains
    kp, kd = np.eye(3) + K1_T1, R_T1 + K2_T1
    at_rest = corrected_computed_torque(robot, kp, kd, Q0, QD0, REF_POSE0, REF_VEL0, REF_ACC0)
    np.testing.assert_allclose(at_rest, paper_torque_at_zero_by_hand(), rtol=1e-12)
    qd = np.array([0.2, -0.1, 0.3])
    diff = corrected_computed_torque(robot, kp, kd, Q0, qd, REF_POSE0, REF_VEL0, REF_ACC0) - (
        passivity_torque(robot, gains, Q0, qd, REF_POSE0, REF_VEL0, REF_ACC0)
    )
    cr_qd = A_HAND * np.array([0.0, 0.0, REF_VEL0[1] * qd[0] - REF_VEL0[0] * qd[1]])
    np.testing.assert_allclose(diff, np.linalg.solve(b_hand(Q0[2]), cr_qd), rtol=1e-10)


def test_every_law_applies_the_feedforward_on_the_reference(paper_spec):
    robot = paper_spec.robot
    ff = feedforward_torque(robot, REF_POSE0, REF_VEL0, REF_ACC0)
    # Circle, tangent heading: D q̈_d + C(q̇_d)q̇_d = (a − d1) ρw² (cos θ, sin θ, 0) =
    # −M_p ρ w² (1, 0, 0) at θ = 0: only the body's centripetal force (a hand identity).
    f = np.array([-M_P * 0.5 * 0.25, 0.0, 0.0])
    np.testing.assert_allclose(ff, np.linalg.solve(b_hand(math.pi / 2), f), rtol=1e-10, atol=1e-13)
    args = (REF_POSE0, REF_VEL0, REF_POSE0, REF_VEL0, REF_ACC0)
    np.testing.assert_allclose(passivity_torque(robot, paper_spec.gains, *args), ff, atol=1e-12)
    np.testing.assert_allclose(corrected_computed_torque(robot, 7.0, 3.0, *args), ff, atol=1e-12)
    np.testing.assert_allclose(classical_computed_torque(robot, 7.0, 3.0, *args), ff, atol=1e-12)


def test_laws_vectorise_over_leading_axes(paper_spec):
    rng = np.random.default_rng(4)
    q, qd, p, v, acc = (rng.normal(size=(4, 5, 3)) for _ in range(5))
    law = PassivityLaw.from_gains(paper_spec.robot, paper_spec.gains)
    ct = ComputedTorqueLaw.from_gains(paper_spec.robot, [1.0, 2.0, 3.0], 0.5, classical=False)
    batch = law.torque(q, qd, p, v, acc)
    batch_ct = ct.torque(q, qd, p, v, acc)
    assert batch.shape == (4, 5, 3)
    for i in range(4):
        for j in range(5):
            args = (q[i, j], qd[i, j], p[i, j], v[i, j], acc[i, j])
            np.testing.assert_allclose(batch[i, j], law.torque(*args), rtol=1e-13)
            np.testing.assert_allclose(batch_ct[i, j], ct.torque(*args), rtol=1e-13)


def test_full_symmetric_gains_enter_as_matrices(spec_variant):
    spec = spec_variant(
        gains={
            "K1": [[200, 0, 50], [0, 200, 0], [50, 0, 200]],
            "K2": [[200, 10, 0], [10, 200, 0], [0, 0, 100]],
            "R": [200, 200, 30],
        }
    )
    k1 = np.array([[200.0, 0, 50], [0, 200, 0], [50, 0, 200]])
    k2 = np.array([[200.0, 10, 0], [10, 200, 0], [0, 0, 100]])
    e1, e2 = Q0 - REF_POSE0, QD0 - REF_VEL0
    coriolis_ff = np.array([A_HAND * 0.5 * 0.25, 0.0, 0.0])
    f = D_HAND @ REF_ACC0 + coriolis_ff - (np.eye(3) + k1) @ e1 - (R_T1 + k2) @ e2
    got = passivity_torque(spec.robot, spec.gains, Q0, QD0, REF_POSE0, REF_VEL0, REF_ACC0)
    np.testing.assert_allclose(got, np.linalg.solve(b_hand(1.5), f), rtol=1e-12)


def test_gain_of_wrong_shape_is_rejected(paper_spec):
    with pytest.raises(ValueError, match="3x3"):
        ComputedTorqueLaw.from_gains(paper_spec.robot, np.ones((2, 2)), 1.0)
