"""The simulation's own DOP853 and its fused right-hand sides, against independent sources.

- :class:`~omnicert.analyses.simulation.dop853.Stepper` against scipy's ``solve_ivp`` (DOP853,
  the same method, an independent implementation): the same steps and the same dense output;
  and against a hand-solvable oscillator, whose solution and ISE integrals are closed forms.
- :func:`~omnicert.analyses.simulation.field.field_for` against model (4) under law (29) and
  under the classical computed-torque law, typed in here from the paper-errata page (B(φ) by
  hand, solved with numpy), also for a plant whose wheels are not the law's.
- Tied peaks: on a circle at constant heading every wheel's feed-forward torque is a sinusoid
  of the same amplitude, peaking twice a period; the peak is reported on wheel 1 at the
  earliest of its maxima, both found by hand.
"""

from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from omnicert.analyses.simulation import analyse
from omnicert.analyses.simulation.dop853 import Stepper, Steps
from omnicert.analyses.simulation.field import field_for
from omnicert.core.controller import ComputedTorqueLaw, PassivityLaw
from omnicert.input.load import load_spec
from support import DROP, EXAMPLE, make_spec, rate_context

M_P, I_P, I_R, R_W, L_W = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_HAND = 3 * I_R / (2 * R_W**2)
D_DIAG = np.array([M_P + A_HAND, M_P + A_HAND, I_P + 3 * I_R * L_W**2 / R_W**2])
KP_29 = np.eye(3) + np.diag([200.0, 200, 200])  # I + K1
KD_29 = np.diag([200.0, 200, 30]) + np.diag([200.0, 200, 100])  # R + K2
RTOL, ATOL = 1e-9, 1e-11


def b_hand(phi, r=R_W, length=L_W):
    """B(φ) of eq. (4) at δ = 30°, typed in."""
    d = math.radians(30.0)
    return (1.0 / r) * np.array(
        [
            [-math.sin(d + phi), -math.sin(d - phi), math.cos(phi)],
            [math.cos(d + phi), -math.cos(d - phi), math.sin(phi)],
            [length, length, length],
        ]
    )


def coriolis_hand(v):
    """C(v)v = a v3 (v2, −v1, 0) of eq. (4) (docs/paper-errata.md#model)."""
    return A_HAND * v[2] * np.array([v[1], -v[0], 0.0])


def model_hand(e, pose, vel, acc, force, d=D_DIAG):
    """ẏ of model (4) in error coordinates, given B(φ)τ = force(q, q̇)."""
    q, qd = pose + e[:3], vel + e[3:6]
    qdd = (force(q, qd) - coriolis_hand(qd)) / d
    return np.concatenate([e[3:6], qdd - acc, [e[0] ** 2 + e[1] ** 2, e[2] ** 2]])


def random_states(seed=5, n=20):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        e = np.concatenate([rng.normal(0, 0.5, 6), rng.uniform(0, 1, 2)])
        pose = rng.normal(0, 2, 3)
        vel = rng.normal(0, 1, 3)
        acc = rng.normal(0, 1, 3)
        yield e, pose, vel, acc


def call(field, e, pose, vel, acc):
    return np.array(field(e.tolist(), pose.tolist(), vel.tolist(), acc.tolist()), dtype=float)


# ---------------------------------------------------------------------------------------------
# The fused right-hand sides
# ---------------------------------------------------------------------------------------------


def test_fused_law_29_is_model_4_under_law_29_by_hand(paper_spec):
    robot = paper_spec.robot
    field = field_for(robot, PassivityLaw.from_gains(robot, paper_spec.gains))
    for e, pose, vel, acc in random_states():

        def force(q, qd, pose=pose, vel=vel, acc=acc):
            # Law (29): D q̈_d + C(q̇_d)q̇_d − (I + K1)e1 − (R + K2)e2.
            return D_DIAG * acc + coriolis_hand(vel) - KP_29 @ (q - pose) - KD_29 @ (qd - vel)

        expected = model_hand(e, pose, vel, acc, force)
        # Rounding: terms of ~10³ (gains × e) cancel to ~1; 1e-12 relative to them.
        np.testing.assert_allclose(call(field, e, pose, vel, acc), expected, rtol=1e-10, atol=1e-11)


def test_fused_computed_torque_is_model_4_under_the_classical_law_by_hand(paper_spec):
    robot = paper_spec.robot
    kp = 2.5
    field = field_for(robot, ComputedTorqueLaw.critically_damped(robot, kp))
    for e, pose, vel, acc in random_states(seed=7):

        def force(q, qd, pose=pose, vel=vel, acc=acc):
            # τ = B⁻¹[D(q̈_d − K_p e1 − K_d e2) + C(q̇)q̇]: B(φ)τ is the bracket.
            return D_DIAG * (acc - kp * (q - pose) - 2 * math.sqrt(kp) * (qd - vel)) + (
                coriolis_hand(qd)
            )

        expected = model_hand(e, pose, vel, acc, force)
        np.testing.assert_allclose(call(field, e, pose, vel, acc), expected, rtol=1e-10, atol=1e-11)
        # The closed loop is exactly ë1 = −kp e1 − 2√kp ė1 (docs/methods/simulation.md).
        got = call(field, e, pose, vel, acc)
        np.testing.assert_allclose(
            got[3:6], -kp * e[:3] - 2 * math.sqrt(kp) * e[3:6], rtol=1e-9, atol=1e-11
        )


def test_a_plant_with_other_wheels_goes_through_the_laws_torques(paper_spec):
    # The plant's wheels are 10% larger and farther out: B(φ)τ is the plant's B times the law's
    # torques, which the law computes with its own (nominal) B⁻¹.
    plant = replace(
        paper_spec.robot,
        wheel_radius=paper_spec.robot.wheel_radius * Fraction(11, 10),
        wheel_distance=paper_spec.robot.wheel_distance * Fraction(11, 10),
    )
    field = field_for(plant, PassivityLaw.from_gains(paper_spec.robot, paper_spec.gains))
    a_p = 3 * I_R / (2 * (1.1 * R_W) ** 2)
    d_p = np.array([M_P + a_p, M_P + a_p, I_P + 3 * I_R * (1.1 * L_W) ** 2 / (1.1 * R_W) ** 2])
    for e, pose, vel, acc in random_states(seed=11, n=5):
        q, qd = pose + e[:3], vel + e[3:6]
        f29 = D_DIAG * acc + coriolis_hand(vel) - KP_29 @ e[:3] - KD_29 @ e[3:6]
        tau = np.linalg.solve(b_hand(q[2]), f29)
        f = b_hand(q[2], 1.1 * R_W, 1.1 * L_W) @ tau
        qdd = (f - a_p * qd[2] * np.array([qd[1], -qd[0], 0.0])) / d_p
        expected = np.concatenate([e[3:6], qdd - acc, [e[0] ** 2 + e[1] ** 2, e[2] ** 2]])
        np.testing.assert_allclose(call(field, e, pose, vel, acc), expected, rtol=1e-9, atol=1e-10)


# ---------------------------------------------------------------------------------------------
# The stepper
# ---------------------------------------------------------------------------------------------


def _run_stepper(field, reference, t0, y0, t1):
    steps = Steps()
    stepper = Stepper(field, reference, RTOL, ATOL, lambda spent: None)
    stepper.start(t0, np.asarray(y0, float), t1, None)
    times = [t0]
    while not stepper.finished:
        stepper.step(steps)
        times.append(stepper.t)
    return np.array(times), steps.dense(field, reference), stepper


def test_the_stepper_takes_scipys_dop853_steps(paper_spec):
    # Model (4) under (29) from the paper's initial error on its circle, 20 s: scipy's
    # solve_ivp with the same right-hand side and tolerances must take the same steps (the
    # same method and step-size control), and the dense outputs agree.
    robot, reference = paper_spec.robot, paper_spec.trajectory
    field = field_for(robot, PassivityLaw.from_gains(robot, paper_spec.gains))
    ref0 = reference.sample(np.array([0.0]))
    y0 = np.concatenate([[0.0, 0.0, 1.5] - ref0.pose[0], -ref0.velocity[0], [0.0, 0.0]])
    times, dense, stepper = _run_stepper(field, reference, 0.0, y0, 20.0)

    def rhs(t, y):
        s = reference.sample(np.array([t]))
        return call(field, y, s.pose[0], s.velocity[0], s.acceleration[0])

    sol = solve_ivp(rhs, (0.0, 20.0), y0, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    assert sol.status == 0
    # Step for step: the same number of steps and evaluations, the same step ends to ~1e-7
    # relative.  The error estimate is a difference of stages ~1e-9 of their size, so the
    # summation order alone moves it by ~1e-7 relative (measured: 1.3e-7 after one step), and
    # the next step size by an eighth of that.
    assert times.size == sol.t.size
    np.testing.assert_allclose(times, sol.t, rtol=1e-6, atol=0)
    assert stepper.evaluations == sol.nfev
    grid = np.linspace(0.0, 20.0, 997)
    # Steps 1e-7 apart change each local error (≤ 1e-9·|y| + 1e-11) by 1e-7 of itself: the
    # two solutions agree to rounding (measured 1.4e-15), and 1e-12 is far below atol.
    np.testing.assert_allclose(dense(grid), sol.sol(grid), rtol=0, atol=1e-12)


def test_the_stepper_solves_an_oscillator_to_its_tolerance(paper_spec):
    # ė1 = e2, ė2 = −ω² e1 in each channel (the reference unused), from e1 = (1, 0, 0.5),
    # e2 = (0, ω, 0): e1 = (cos ωt, sin ωt, 0.5 cos ωt), and the ISE states integrate
    # e11² + e12² = 1 and e13² = cos²(ωt)/4 in closed form.
    w = 3.0

    def field(e, pose, vel, acc):
        return (e[3], e[4], e[5], -w * w * e[0], -w * w * e[1], -w * w * e[2],
                e[0] * e[0] + e[1] * e[1], e[2] * e[2])  # fmt: skip

    y0 = [1.0, 0.0, 0.5, 0.0, w, 0.0, 0.0, 0.0]
    times, dense, _ = _run_stepper(field, paper_spec.trajectory, 0.0, y0, 10.0)
    t = np.linspace(0.0, 10.0, 1001)
    y = dense(t)
    exact = np.array(
        [np.cos(w * t), np.sin(w * t), 0.5 * np.cos(w * t), -w * np.sin(w * t), w * np.cos(w * t),
         -0.5 * w * np.sin(w * t), t, (t / 2 + np.sin(2 * w * t) / (4 * w)) / 4]
    )  # fmt: skip
    # Budget: rtol 1e-9 per step on values of order 1-3, over ~100 steps of a neutral
    # oscillator: the global error grows linearly, to ~1e-8; 1e-7 leaves a factor ten.
    np.testing.assert_allclose(y, exact, rtol=0, atol=1e-7)
    assert times[-1] == 10.0


# ---------------------------------------------------------------------------------------------
# Tied peaks
# ---------------------------------------------------------------------------------------------


def test_tied_peaks_go_to_the_earliest_instant_and_the_lowest_wheel():
    # Circle of radius 2 m at 0.3 rad/s, heading 0, started on the reference: B(φ)τ =
    # D q̈_d = −d1 ρ w² (cos θ, sin θ, 0) (φ̇_d = 0, no Coriolis term), so τ = B(0)⁻¹ of that:
    # each wheel's torque is −d1 ρ w² (αᵢ cos θ + βᵢ sin θ) with (αᵢ, βᵢ) from B(0) by hand,
    # all of the same amplitude, each peaking at θ = atan2(βᵢ, αᵢ) mod π, twice a period.
    rho, w = 2.0, 0.3
    spec = make_spec(
        trajectory={
            "type": "circle",
            "radius": Fraction(2),
            "angular_rate": Fraction(3, 10),
            "heading": 0,
        },
        initial_state=DROP,
    )
    result = analyse(spec, rate_context(0.2))
    rec = result.record
    unit = np.linalg.solve(b_hand(0.0), np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]))
    amplitude = D_DIAG[0] * rho * w * w * np.hypot(unit[:, 0], unit[:, 1])
    np.testing.assert_allclose(amplitude, amplitude[0], rtol=1e-12)  # a three-way tie
    # The run's rounding error (~1e-12 N m) is far below the 1e-9 relative asked here.
    np.testing.assert_allclose(rec["peak_wheel_torque"], amplitude, rtol=1e-9)
    assert rec["peak_wheel"] == 1
    theta = math.atan2(unit[0, 1], unit[0, 0]) % math.pi  # wheel 1's first maximum
    assert theta == pytest.approx(2 * math.pi / 3)
    # The zoom stops at 1e-10·max(1, t) s; a flat maximum puts the time at ~√(1e-16) of it.
    assert rec["peak_time"] == pytest.approx(theta / w, abs=1e-6)


def test_the_paper_case_keeps_its_peak_on_wheel_3_at_t0():
    spec = load_spec(EXAMPLE)
    rec = analyse(spec, rate_context(0.207)).record
    assert rec["peak_wheel"] == 3 and rec["peak_time"] == 0.0
