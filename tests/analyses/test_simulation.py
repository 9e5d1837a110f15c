"""Simulation of model (4) under (29), and the computed-torque comparison.

Independent sources: hand evaluations of the laws at t = 0 (the paper's B(φ) typed in), a
fixed-step RK4 of the error dynamics (docs/paper-errata.md#error-dynamics), the closed-form
critically damped solution of the computed-torque loop and its ISE integral, and the hand
identity that the circle's feed-forward force is the body's centripetal force.
"""

from __future__ import annotations

import itertools
import json
import math
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest

from omnicert.analyses.records import Status
from omnicert.analyses.simulation import (
    SIMULATION_KEYS,
    analyse,
    integrate,
    simulate,
    simulation_horizon,
)
from omnicert.core.controller import PassivityLaw
from omnicert.pipeline import check
from support import rate_context

M_P, I_P, I_R, R_W, L_W = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_HAND = 3 * I_R / (2 * R_W**2)
D1 = M_P + A_HAND
D3 = I_P + 3 * I_R * L_W**2 / R_W**2
D_HAND = np.diag([D1, D1, D3])
KP_29 = np.eye(3) + np.diag([200.0, 200, 200])  # I + K1
KD_29 = np.diag([200.0, 200, 30]) + np.diag([200.0, 200, 100])  # R + K2
ALPHA_PAPER = 0.20700  # issue 4, Table 1 circle at w = 0.5

# The paper's initial instant (see tests/test_controller.py for the derivation).
Q0 = np.array([0.0, 0.0, 1.5])
REF_POSE0 = np.array([0.5, 0.0, math.pi / 2])
REF_VEL0 = np.array([0.0, 0.25, 0.5])
REF_ACC0 = np.array([-0.125, 0.0, 0.0])
E1_0 = Q0 - REF_POSE0
E2_0 = -REF_VEL0


def b_hand(phi):
    d = math.radians(30.0)
    return (1.0 / R_W) * np.array(
        [
            [-math.sin(d + phi), -math.sin(d - phi), math.cos(phi)],
            [math.cos(d + phi), -math.cos(d - phi), math.sin(phi)],
            [L_W, L_W, L_W],
        ]
    )


def circle_ref(t, rho=0.5, w=0.5):
    """Pose, velocity of the paper's circle at time t (phase 0, tangent heading), by hand."""
    th = w * t
    pose = np.array([rho * math.cos(th), rho * math.sin(th), th + math.pi / 2])
    vel = np.array([-rho * w * math.sin(th), rho * w * math.cos(th), w])
    return pose, vel


@pytest.fixture(scope="module")
def paper_run(paper_spec):
    return analyse(paper_spec, rate_context(ALPHA_PAPER))


# ---------------------------------------------------------------------------------------------
# The paper's Section 4 run
# ---------------------------------------------------------------------------------------------


def test_paper_run_converges_with_the_record_keys(paper_run):
    r = paper_run
    assert r.name == "simulation" and not r.sound
    assert r.status is Status.CORROBORATES
    rec = r.record
    assert set(SIMULATION_KEYS) <= set(rec)
    assert rec["converged"] is True and rec["diverged"] is False
    assert rec["final_error"] < 0.02 * rec["initial_error"]
    assert rec["horizon"] == pytest.approx(2 * math.log(50) / ALPHA_PAPER)
    assert rec["exceeds_limit"] is None and rec["wheel_torque_limit"] is None
    json.dumps(r.to_dict(), allow_nan=False)


def test_peak_torque_is_8_08_on_wheel_3_at_t0(paper_run):
    rec = paper_run.record
    assert rec["peak_wheel"] == 3
    assert rec["peak_time"] == pytest.approx(0.0, abs=1e-9)
    # Issue 4 prints 8.08 N m (hand value 8.07709…, next test): half a unit of the last digit.
    assert rec["peak_wheel_torque"][2] == pytest.approx(8.08, abs=0.005)


def test_torque_at_t0_equals_the_law_by_hand(paper_run):
    f = (
        D_HAND @ REF_ACC0
        + np.array([A_HAND * 0.5 * 0.25, 0.0, 0.0])  # C(q̇_d)q̇_d = a φ̇_d (ẏ_d, −ẋ_d, 0)
        - KP_29 @ E1_0
        - KD_29 @ E2_0
    )
    expected = np.linalg.solve(b_hand(1.5), f)
    np.testing.assert_allclose(paper_run.data["torque"][0], expected, rtol=1e-10)
    assert paper_run.record["peak_wheel_torque"][2] == pytest.approx(abs(expected[2]), rel=1e-9)


def _rk4_error_dynamics(times, substeps=8):
    """The error dynamics of docs/paper-errata.md#error-dynamics, fixed-step RK4, by hand."""

    def G(s):
        return np.array([[0.0, -s[2], -s[1]], [s[2], 0.0, s[0]], [0.0, 0.0, 0.0]])

    def f(t, e):
        _, v = circle_ref(t)
        e1, e2 = e[:3], e[3:]
        c = A_HAND * e2[2] * np.array([e2[1], -e2[0], 0.0])  # C(e2)e2
        force = -KP_29 @ e1 - (KD_29 - A_HAND * G(v)) @ e2 - c
        return np.concatenate([e2, force / np.diag(D_HAND)])

    e = np.concatenate([E1_0, E2_0])
    out = [e]
    for a, b in itertools.pairwise(times):
        h = (b - a) / substeps
        for k in range(substeps):
            t = a + k * h
            k1 = f(t, e)
            k2 = f(t + h / 2, e + h / 2 * k1)
            k3 = f(t + h / 2, e + h / 2 * k2)
            k4 = f(t + h, e + h * k3)
            e = e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(e)
    return np.array(out)


def test_robot_simulation_follows_the_documented_error_dynamics(paper_run):
    # The robot is simulated, not the error equation; the two must agree (residual ≤ 1.6e-11
    # along nonlinear simulations: docs/paper-errata.md#error-dynamics-residual).
    t = paper_run.data["t"]
    ref = _rk4_error_dynamics(t)
    # Error budget: RK4 at h ≈ 2.4 ms is within ~2e-12 (16 substeps move it by 1.7e-12); the
    # robot run (DOP853, rtol 1e-9 on |e| ≤ 0.6) differs by ~2.4e-9.  atol=1e-7 is a factor
    # 40 above that and 2e-7 of ‖e(0)‖, far below any modelling error.
    np.testing.assert_allclose(paper_run.data["e1"], ref[:, :3], atol=1e-7)
    np.testing.assert_allclose(paper_run.data["e2"], ref[:, 3:], atol=1e-7)
    # ISE by Simpson's rule on the independent solution.
    from scipy.integrate import simpson

    ise_xy = simpson(ref[:, 0] ** 2 + ref[:, 1] ** 2, x=t)
    ise_phi = simpson(ref[:, 2] ** 2, x=t)
    assert paper_run.record["ise_position"] == pytest.approx(ise_xy, rel=1e-6)
    assert paper_run.record["ise_heading"] == pytest.approx(ise_phi, rel=1e-6)


def _rk4_norm_e1(times):
    return np.linalg.norm(_rk4_error_dynamics(times)[:, :3], axis=1)


def test_settling_time_is_the_last_exit_from_the_2_percent_band(paper_run):
    # Independent: the hand RK4 solution, its last exit from 2% of ‖e1(0)‖ (‖e1(0)‖ by hand),
    # located on the run's grid and then on 64 sub-steps of that grid interval, by linear
    # interpolation (error ~(dt/64)² ≈ 1e-7 s·|n''|/|n'|).
    t = paper_run.data["t"]
    n = _rk4_norm_e1(t)
    threshold = 0.02 * float(np.linalg.norm(E1_0))
    assert n[0] == pytest.approx(np.linalg.norm(E1_0), rel=1e-15)
    j = int(np.nonzero(n > threshold)[0][-1])
    assert j < t.size - 1
    fine = np.linspace(t[j], t[j + 1], 65)
    nf = _rk4_norm_e1(np.concatenate([t[:j], fine]))[j:]
    k = int(np.nonzero(nf > threshold)[0][-1])
    crossing = fine[k] + (nf[k] - threshold) / (nf[k] - nf[k + 1]) * (fine[k + 1] - fine[k])
    # Budget: the run's e1 differs from RK4 by ≤ 1e-7 (test above) and ‖e1‖ falls at ~2e-3 m/s
    # here, so the crossing moves by ≤ 5e-5 s; abs=1e-4 s (the grid step is 1.9e-2 s).
    assert paper_run.record["settling_time"] == pytest.approx(crossing, abs=1e-4)


# ---------------------------------------------------------------------------------------------
# Computed-torque comparison
# ---------------------------------------------------------------------------------------------


def test_computed_torque_comparison_matches_the_peak_and_reports_both_ises(paper_run):
    cmp = paper_run.record["comparison"]
    assert cmp is not None and cmp["reason"] is None
    kp = cmp["kp"]
    assert kp > 0 and cmp["kd"] == pytest.approx(2 * math.sqrt(kp))
    target = max(paper_run.record["peak_wheel_torque"])
    assert max(cmp["peak_wheel_torque"]) == pytest.approx(target, rel=1e-6)
    # By hand: the classical law at t = 0 with this kp gives the same peak on wheel 3.
    f = D_HAND @ (REF_ACC0 - kp * E1_0 - 2 * math.sqrt(kp) * E2_0)  # q̇(0) = 0: C(q̇)q̇ = 0
    tau0 = np.linalg.solve(b_hand(1.5), f)
    assert abs(tau0[2]) == pytest.approx(target, rel=1e-6)
    ise = cmp["ise_position"], cmp["ise_heading"]
    assert ise[0]["passive"] == paper_run.record["ise_position"]
    # The verdicts from independent ISEs: the passive one by Simpson on the hand RK4 solution,
    # the computed-torque one in closed form (next test).  Passive 0.435 vs CT 0.412 m² s in
    # position (5% apart), 0.016 vs 0.176 rad² s in heading.
    passive_xy, passive_phi = _rk4_passive_ise(paper_run.data["t"])
    ct_xy, ct_phi = _ct_closed_form_ise(kp)
    assert passive_xy > ct_xy and passive_phi < ct_phi
    assert cmp["passive_better_position"] is False
    assert cmp["passive_better_heading"] is True
    assert cmp["passive_better"] is False


def test_computed_torque_run_is_the_critically_damped_closed_form(paper_run):
    # Classical CT makes ë1 = −kp e1 − 2√kp ė1 exactly, so e1(t) = (A + B t) e^(−ωt) with
    # ω = √kp, A = e1(0), B = e2(0) + ω e1(0); ∫(A + Bt)² e^(−2ωt) dt over [0, ∞) =
    # A²/(2ω) + 2AB/(2ω)² + 2B²/(2ω)³ (the tail beyond the horizon is below e^(−60)).
    cmp = paper_run.record["comparison"]
    w = math.sqrt(cmp["kp"])
    t = paper_run.data["ct_t"]
    A, B = E1_0, E2_0 + w * E1_0
    closed = (A[None, :] + B[None, :] * t[:, None]) * np.exp(-w * t)[:, None]
    np.testing.assert_allclose(paper_run.data["ct_e1"], closed, atol=1e-8)
    ise_xy, ise_phi = _ct_closed_form_ise(cmp["kp"])
    assert cmp["ise_position"]["computed_torque"] == pytest.approx(ise_xy, rel=1e-7)
    assert cmp["ise_heading"]["computed_torque"] == pytest.approx(ise_phi, rel=1e-7)


def _ct_closed_form_ise(kp):
    """(ISE_xy, ISE_φ) of e1 = (A + Bt)e^(−ωt), ω = √kp (previous test's closed form)."""
    w = math.sqrt(kp)
    A, B = E1_0, E2_0 + w * E1_0

    def ise(a, b):
        return a * a / (2 * w) + 2 * a * b / (2 * w) ** 2 + 2 * b * b / (2 * w) ** 3

    return ise(A[0], B[0]) + ise(A[1], B[1]), ise(A[2], B[2])


def _rk4_passive_ise(t):
    """(ISE_xy, ISE_φ) of the passive run by Simpson's rule on the hand RK4 solution."""
    from scipy.integrate import simpson

    ref = _rk4_error_dynamics(t)
    return simpson(ref[:, 0] ** 2 + ref[:, 1] ** 2, x=t), simpson(ref[:, 2] ** 2, x=t)


def _hand_matched_kp():
    """kp for which the classical law's |τ3(0)| equals the passive peak, both by hand.

    Both peaks are at t = 0 on wheel 3 (tests above).  τ3(0) = c2 s² + c1 s + c0 with s = √kp
    (from f = D(q̈_d − s² e1 − 2s e2)); the positive root of τ3 = 8.07709… is s ≈ 0.8162.
    """
    f = D_HAND @ REF_ACC0 + np.array([A_HAND * 0.5 * 0.25, 0.0, 0.0]) - KP_29 @ E1_0 - KD_29 @ E2_0
    peak = abs(np.linalg.solve(b_hand(1.5), f)[2])
    row = np.linalg.solve(b_hand(1.5).T, np.eye(3)[2]) @ D_HAND  # row 3 of B⁻¹D
    c0, c1, c2 = row @ REF_ACC0, -2 * row @ E2_0, -row @ E1_0
    roots = np.roots([c2, c1, c0 - peak])
    s = roots[(roots.real > 0) & (abs(roots.imag) < 1e-12)].real
    assert s.size == 1
    return float(s[0]) ** 2


def test_comparison_is_data_in_the_json(paper_spec):
    result = check(paper_spec, ["linearised", "simulation"])
    doc = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    cmp = doc["analyses"]["simulation"]["comparison"]
    for key in ("kp", "ise_position", "ise_heading", "passive_better"):
        assert key in cmp
    assert isinstance(cmp["passive_better"], bool)
    # The values survive the JSON: kp solved by hand (the peak match is to 1e-7 relative, so
    # kp to ~1e-6), the closed-form CT ISE, and the verdict of the ISEs (previous tests).
    kp = _hand_matched_kp()
    assert cmp["kp"] == pytest.approx(kp, rel=1e-5)
    ct_xy, ct_phi = _ct_closed_form_ise(cmp["kp"])
    assert cmp["ise_position"]["computed_torque"] == pytest.approx(ct_xy, rel=1e-7)
    assert cmp["ise_heading"]["computed_torque"] == pytest.approx(ct_phi, rel=1e-7)
    assert cmp["passive_better"] is False


# ---------------------------------------------------------------------------------------------
# Refutations through the pipeline
# ---------------------------------------------------------------------------------------------


def test_torque_limit_below_the_peak_is_refuted_naming_wheel_and_time(spec_variant):
    spec = spec_variant(limits={"wheel_torque": Fraction(7)})
    result = check(spec, ["linearised", "simulation"])
    assert result.verdict.exit_code == 1
    s = result.analysis("simulation")
    assert s is not None and s.status is Status.REFUTED
    assert "wheel 3" in s.reason and "t = 0 s" in s.reason and "7 N m" in s.reason
    assert s.record["exceeds_limit"] is True
    assert s.record["first_exceedance"] == {"wheel": 3, "time": 0.0}


def test_torque_limit_above_the_peak_is_not_refuted(spec_variant):
    spec = spec_variant(limits={"wheel_torque": Fraction(9)})
    s = analyse(spec, rate_context(ALPHA_PAPER))
    assert s.status is Status.CORROBORATES
    assert s.record["exceeds_limit"] is False
    assert "within the limit 9 N m" in s.reason


def test_later_exceedance_is_timed_by_root_finding(spec_variant):
    # Start on a lemniscate's reference (x = A sin wt, y = (A/2) sin 2wt, tangent heading:
    # q_d(0) = (0, 0, π/4), q̇_d(0) = (Aw, Aw, 0)); the feed-forward torques then vary along
    # the path, and a limit between |τ(0)| and the peak is first crossed later.
    lem = {
        "type": "lemniscate",
        "size": Fraction("0.8"),
        "angular_rate": Fraction("0.7"),
        "heading": "tangent",
    }
    start = {
        "pose": [0, 0, Fraction(math.pi / 4)],
        "velocity": [Fraction("0.56"), Fraction("0.56"), 0],
    }
    # A large rate in the context keeps the horizon at one period (8.98 s) → 10 s floor.
    free = analyse(spec_variant(trajectory=lem, initial_state=start), rate_context(1.0))
    t, tau = free.data["t"], np.abs(free.data["torque"])
    peak = max(free.record["peak_wheel_torque"])
    limit = 0.5 * (tau[0].max() + peak)
    assert tau[0].max() < limit < peak
    capped = analyse(
        spec_variant(trajectory=lem, initial_state=start, limits={"wheel_torque": Fraction(limit)}),
        rate_context(1.0),
    )
    first = capped.record["first_exceedance"]
    wheel = first["wheel"] - 1
    j = int(np.nonzero(tau.max(axis=1) > limit)[0][0])
    assert int(np.argmax(tau[j])) == wheel
    assert t[j - 1] - 1e-9 <= first["time"] <= t[j] + 1e-9
    assert capped.status is Status.REFUTED
    assert f"wheel {first['wheel']}" in capped.reason
    assert f"t = {first['time']:.6g} s" in capped.reason


def test_min_decay_rate_above_the_truth_is_refuted(spec_variant):
    spec = spec_variant(requirements={"min_decay_rate": Fraction("0.21")})
    result = check(spec, ["linearised", "simulation"])
    assert result.verdict.exit_code == 1
    assert result.analysis("linearised").status is Status.REFUTED
    # The simulation itself still corroborates convergence: the refutation is the rate.
    assert result.analysis("simulation").status is Status.CORROBORATES


class _Unstable:
    """A destabilising law (negative damping) to exercise the blow-up event."""

    def torque(self, q, qdot, pose_ref, vel_ref, acc_ref):
        e1, e2 = q - pose_ref, qdot - vel_ref
        f = acc_ref @ D_HAND.T - e1 @ KP_29.T + 5 * e2 @ KD_29.T
        return (
            np.linalg.solve(b_hand(float(q[2])), f)
            if np.ndim(q) == 1
            else np.stack(
                [np.linalg.solve(b_hand(float(qi[2])), fi) for qi, fi in zip(q, f, strict=True)]
            )
        )


def test_blowup_bound_ends_the_run_and_refutes(paper_spec, monkeypatch):
    monkeypatch.setattr(
        PassivityLaw, "from_gains", classmethod(lambda cls, robot, gains: _Unstable())
    )
    result = analyse(paper_spec, rate_context(ALPHA_PAPER))
    assert result.status is Status.REFUTED
    assert "diverges" in result.reason and "blow-up bound 1000" in result.reason
    assert result.record["diverged"] is True and result.record["converged"] is False
    e = np.concatenate([result.data["e1"][-1], result.data["e2"][-1]])
    assert np.linalg.norm(e) == pytest.approx(1000.0, rel=1e-3)


class _NaNLaw:
    def torque(self, q, qdot, pose_ref, vel_ref, acc_ref):
        return np.full(np.shape(q), np.nan)


def test_integration_failure_is_a_result_not_an_exception(paper_spec, monkeypatch):
    run = simulate(paper_spec.robot, paper_spec.trajectory, _NaNLaw(), Q0, np.zeros(3), 5.0)
    assert not run.success
    monkeypatch.setattr(
        PassivityLaw, "from_gains", classmethod(lambda cls, robot, gains: _NaNLaw())
    )
    result = analyse(paper_spec, rate_context(ALPHA_PAPER))
    assert result.status is Status.REFUTED
    assert "integration" in result.reason


def test_work_budget_is_no_conclusion_not_a_refutation(paper_spec, monkeypatch):
    # The paper's case converges (tests above); a run cut short by the tool's own work budget
    # says nothing about the gains, so it must not refute them.
    monkeypatch.setattr(integrate, "_MAX_EVALUATIONS", 50)
    result = analyse(paper_spec, rate_context(ALPHA_PAPER))
    assert result.status is Status.FAILED
    assert "work budget" in result.reason and "50 right-hand-side evaluations" in result.reason


# ---------------------------------------------------------------------------------------------
# Without an initial state; horizon rule
# ---------------------------------------------------------------------------------------------


def test_without_initial_state_the_run_measures_the_feedforward(spec_variant):
    from omnicert.input.load import spec_from_data

    spec = spec_from_data(
        {
            "robot": {
                "mass": Fraction("9.58"),
                "yaw_inertia": Fraction("0.17"),
                "wheel_inertia": Fraction("0.52"),
                "wheel_radius": Fraction("0.03812"),
                "wheel_distance": Fraction("0.1877"),
            },
            "gains": {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]},
            "trajectory": {
                "type": "circle",
                "radius": Fraction("0.5"),
                "angular_rate": Fraction("0.5"),
                "heading": "tangent",
            },
        }
    )
    assert spec.initial_state is None
    result = analyse(spec, rate_context(ALPHA_PAPER))
    rec = result.record
    assert rec["start_on_reference"] is True and rec["comparison"] is None
    assert rec["converged"] is True and rec["final_error"] < 1e-6
    assert rec["settling_time"] is None
    assert rec["horizon"] == pytest.approx(max(4 * math.pi, 10.0))
    # On the tangent-heading circle D q̈_d + C(q̇_d)q̇_d = (a − d1)ρw²(cos θ, sin θ, 0) =
    # −M_p ρ w² (cos θ, sin θ, 0): only the body's centripetal force, constant in the body
    # frame, so every wheel torque is constant in time.
    f = np.array([-M_P * 0.5 * 0.25, 0.0, 0.0])
    tau = np.abs(np.linalg.solve(b_hand(math.pi / 2), f))
    np.testing.assert_allclose(rec["peak_wheel_torque"], tau, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(
        np.abs(result.data["torque"]),
        np.tile(tau, (len(result.data["t"]), 1)),
        rtol=1e-5,
        atol=1e-7,
    )


def test_horizon_rule(paper_spec, spec_variant):
    ref = paper_spec.trajectory
    assert simulation_horizon(ref, 0.2) == pytest.approx(2 * math.log(50) / 0.2)
    assert simulation_horizon(ref, None) == pytest.approx(60.0)
    assert simulation_horizon(ref, 1e-4) == pytest.approx(300.0)  # capped
    assert simulation_horizon(ref, 50.0) == pytest.approx(4 * math.pi)  # at least a period
    # Unstable: twice the time to grow from ‖e(0)‖ to the blow-up bound.
    assert simulation_horizon(ref, -0.5, 0.01) == pytest.approx(2 * math.log(1e5) / 0.5)
    assert simulation_horizon(ref, -0.5, 2.0) == pytest.approx(2 * math.log(1e3) / 0.5)
    line = spec_variant(
        trajectory={"type": "line", "start": [0, 0], "velocity": [1, 0], "heading": 0}
    ).trajectory
    assert simulation_horizon(line, 5.0) == pytest.approx(10.0)  # the floor
    assert simulation_horizon(line, 0.3, 0.0) == pytest.approx(10.0)


def test_horizon_covers_the_whole_declared_path():
    # A 900 s aperiodic path (a long waypoint file): the 300 s cap bounds the settling allowance
    # only, so the run reaches the path's end and what follows it (a late torque exceedance is
    # seen), with or without an initial error.
    path = SimpleNamespace(period=None, moving_end=950.0, start_time=50.0)
    assert simulation_horizon(path, 0.2) == pytest.approx(900.0 + 2 * math.log(50) / 0.2)
    assert simulation_horizon(path, 1e-4) == pytest.approx(900.0 + 300.0)
    assert simulation_horizon(path, None) == pytest.approx(900.0 + 60.0)
    assert simulation_horizon(path, 0.3, 0.0) == pytest.approx(910.0)


def test_inconclusive_run_is_informational(spec_variant):
    # Full gains with a strong x–φ coupling on a line at 1 m/s: the linearisation is unstable
    # and the error grows from 0.01, but the nonlinear loop stays bounded (no blow-up).
    gains = {
        "K1": [[200, 0, 190], [0, 200, 0], [190, 0, 200]],
        "K2": [[200, 0, 130], [0, 200, 0], [130, 0, 100]],
        "R": [[200, 0, 70], [0, 200, 0], [70, 0, 30]],
    }
    spec = spec_variant(
        gains=gains,
        trajectory={"type": "line", "start": [0, 0], "velocity": [0, 1], "heading": 0},
        initial_state={"pose": [Fraction("0.01"), 0, 0], "velocity": [0, 1, 0]},
    )
    # A 10 s horizon (the floor) keeps the test fast; the error is then near 4 m.
    result = analyse(spec, rate_context(1.0))
    assert result.record["horizon"] == pytest.approx(10.0)
    assert result.status is Status.INFORMATIONAL
    assert "inconclusive" in result.reason
    assert result.record["converged"] is False and result.record["final_error"] > 0.01
