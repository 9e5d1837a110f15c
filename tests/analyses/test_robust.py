"""The robust analysis (issue 14): parameter boxes, robust rate, ultimate bound, cross-checks.

Independent sources: the full model (4) under law (29) simulated by
:func:`omnicert.analyses.simulation.simulate` with the real robot as the plant (not the error
equation the analysis integrates); the Floquet rate of :func:`omnicert.analyses.linearised.floquet`
(scipy, not the RK4 screen); the common-P local rate of :mod:`omnicert.analyses.lmi` for a
zero-width box; hand formulas for the disturbance of a circle.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from omnicert.analyses import lmi
from omnicert.analyses import robust as R  # noqa: N812
from omnicert.analyses.linearised import floquet
from omnicert.analyses.records import Status
from omnicert.analyses.robust import search as S  # noqa: N812
from omnicert.analyses.simulation import simulate
from omnicert.core.controller import PassivityLaw
from omnicert.core.plant import ParameterBox, effective_parameters
from omnicert.core.spec import Spec
from omnicert.errors import InputError
from omnicert.input.load import spec_from_data
from omnicert.numeric.exact import float_matrix
from support import DROP, make_data

F = Fraction


def paper(plant=None, **changes) -> Spec:
    """The paper's Section 4 case (Table 1 gains, circle r = 0.5 at 0.5 rad/s, paper e0)."""
    data = make_data(**changes)
    if plant is not None:
        data["plant"] = plant
    return spec_from_data(data)


@pytest.fixture(scope="module")
def payload_result():
    spec = paper({"mass": [F("9.58"), F("14.58")]})
    return spec, R.analyse(spec)


# ---------------------------------------------------------------------------------------------
# Input
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("plant", "field", "words"),
    [
        ({"mass": [F(10), F(14)]}, "plant.mass", "does not hold robot.mass"),
        ({"mass": [F(0), F(14)]}, "plant.mass[0]", "must be > 0"),
        ({"mass": [F(14), F(10)]}, "plant.mass", "lo > hi"),
        ({"wheel_inertia": {"rel": F("1.2")}}, "plant.wheel_inertia.rel", "< 1"),
        (
            {"wheel_inertia": {"nominal": F("0.5"), "rel": F("0.1")}},
            "plant.wheel_inertia",
            "differs",
        ),
        ({"wheel_angle_deg": [F(29), F(31)]}, "plant.wheel_angle_deg", "unknown key"),
        ({"mass": F(3)}, "plant.mass", "a list or a mapping"),
    ],
)
def test_bad_plant_entries_name_the_field(plant, field, words):
    with pytest.raises(InputError) as err:
        paper(plant)
    assert err.value.field.startswith(field)
    assert words in str(err.value)


def test_relative_interval_and_omitted_parameters_are_exact():
    spec = paper({"wheel_inertia": {"rel": F("0.15")}})
    assert spec.plant is not None
    assert spec.plant.bounds("wheel_inertia") == (F("0.442"), F("0.598"))
    assert spec.plant.bounds("mass") == (F("9.58"), F("9.58"))
    assert len(spec.plant.corners()) == 2


def test_effective_polytope_holds_every_robot_of_the_box():
    """(p1, g) in the quadrilateral of the corners, p3 in its interval, for random robots."""
    spec = paper(
        {
            "mass": [F("9.58"), F("14.58")],
            "wheel_inertia": {"rel": F("0.2")},
            "wheel_radius": [F("0.036"), F("0.04")],
            "wheel_distance": [F("0.18"), F("0.19")],
            "yaw_inertia": [F("0.1"), F("0.3")],
        }
    )
    box = spec.plant
    assert box is not None
    (m_lo, m_hi), (a_lo, a_hi), (d_lo, d_hi) = box.effective_box()
    for robot in box.samples(200, 3) + box.corners():
        eff = effective_parameters(robot, spec.robot)
        p1, g, p3 = eff.coordinates
        # The quadrilateral's four half-planes (ParameterBox.effective_vertices).
        assert a_lo * p1 <= g <= a_hi * p1
        assert 1 - m_hi * p1 <= g <= 1 - m_lo * p1
        assert 1 / d_hi <= p3 <= 1 / d_lo


# ---------------------------------------------------------------------------------------------
# The error equation the analysis integrates is model (4) under law (29)
# ---------------------------------------------------------------------------------------------


def test_mismatch_integrator_matches_the_full_model_with_other_wheels():
    """A real robot with a heavier body, other wheels (r, L, I_φ) than the controller's model."""
    spec = paper()
    plant = ParameterBox(spec.robot, ()).robot(
        {
            "mass": F("13.1"),
            "wheel_inertia": F("0.6"),
            "wheel_radius": F("0.04"),
            "wheel_distance": F("0.18"),
            "yaw_inertia": F("0.25"),
        }
    )
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    q0 = np.array([float(x) for x in spec.initial_state.pose])
    v0 = np.array([float(x) for x in spec.initial_state.velocity])
    run = simulate(plant, spec.trajectory, law, q0, v0, 30.0, rtol=1e-10, atol=1e-12)
    times, errors = R.simulate_mismatch(spec, [plant], 30.0, spec.initial_error())
    e1, e2 = run.errors(times[1:])
    full = np.concatenate([e1, e2], axis=1)
    assert np.max(np.abs(full - errors[1:, 0])) < 1e-6
    # The steady state differs from the nominal one: the mismatch is visible.
    assert np.linalg.norm(full[-1, :2]) > 1e-4


# ---------------------------------------------------------------------------------------------
# The paper case with a payload of up to 5 kg
# ---------------------------------------------------------------------------------------------


def test_payload_disturbance_bound_is_the_hand_value(payload_result):
    # Circle: ‖ẍ*_xy‖ = ρω² = 0.125 m/s², the mass enters d only: δ_xy = (1 − d̂1/d1,max)·ρω².
    spec, result = payload_result
    d1_hat = float(spec.robot.d1)
    hand = (1 - d1_hat / (d1_hat + 5)) * 0.5 * 0.25
    dxy, dz = result.record["disturbance_bound"]
    assert dz == 0.0
    assert hand <= dxy <= hand * 1.01


def test_payload_case_is_certified_with_a_bound_above_every_simulation(payload_result):
    spec, result = payload_result
    assert result.status is Status.CERTIFIED
    ub = result.record["ultimate_bound"]
    rs = result.record["robust_stability"]
    assert ub["certified"] and ub["verified"] == "exact" and ub["initial_error_inside"] is True
    assert rs["certified"] and rs["verified"] == "exact"
    # The robust rate is below the nominal Floquet rate 0.207003
    # (docs/paper-errata.md#floquet-numbers; the heavy corner is slower) and positive.
    assert 0.15 < rs["decay_rate"] < 0.207003
    cc = result.record["cross_check"]
    # Independent lower bound: the full model (4) at the heavy corner, steady state.  160 s let
    # the slowest mode (0.206 1/s) fall by e⁻³³: the transient left is far below DOP853's 1e-9.
    heavy = spec.plant.corners()[-1]
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    horizon = 160.0
    run = simulate(
        heavy,
        spec.trajectory,
        law,
        [float(x) for x in spec.initial_state.pose],
        [float(x) for x in spec.initial_state.velocity],
        horizon,
    )
    tail = np.linspace(horizon - 4 * math.pi, horizon, 801)
    e1, _ = run.errors(tail)
    observed = float(np.max(np.linalg.norm(e1[:, :2], axis=1)))
    assert cc["worst_simulated_position_error"] == pytest.approx(observed, rel=1e-3)
    assert ub["position_error"] >= observed
    # The hand solution (docs/methods/robust.md#tube): on this circle e23 → 0, and in complex
    # notation z = e11 + i e12 the heavy robot's steady state is z = X e^(iωt) with
    # X = ω²ρΔM / (1 + k1 − m′ω² + iω(r + k2)): the tube's bound is within 10⁻⁴ above it (its
    # branch and bound stops at 10⁻⁴).
    w, rho, dm, m = 0.5, 0.5, 5.0, 14.58
    exact = w * w * rho * dm / abs(201 - m * w * w + 1j * w * 400)
    assert exact <= ub["position_error"] <= exact * (1 + 1e-4)
    assert ub["position_method"] == "tube"
    assert ub["position_error_mm"] == pytest.approx(1e3 * ub["position_error"])
    # Conservatism: the goal of the issue is a ratio ≤ 3.
    assert cc["conservatism_ratio"] <= 3.0
    assert cc["min_floquet_rate"] > 0 and cc["unstable_robot"] is None


@pytest.mark.slow
def test_requirements_decide_certified_not_certified_and_refuted(payload_result):
    _, result = payload_result
    bound = result.record["ultimate_bound"]["position_error"]
    seen = result.record["cross_check"]["worst_simulated_position_error"]
    plant = {"mass": [F("9.58"), F("14.58")]}
    between = F(seen + bound) / 2
    r_mid = R.analyse(paper(plant, requirements={"max_tracking_error": between}))
    assert r_mid.status is Status.NOT_CERTIFIED
    assert "exceeds requirements.max_tracking_error" in r_mid.reason
    r_low = R.analyse(paper(plant, requirements={"max_tracking_error": F(seen) / 2}))
    assert r_low.status is Status.REFUTED
    r_ok = R.analyse(paper(plant, requirements={"max_tracking_error": F(bound) * 2}))
    assert r_ok.status is Status.CERTIFIED


# ---------------------------------------------------------------------------------------------
# A zero-width box is the nominal case; a wide box is refuted
# ---------------------------------------------------------------------------------------------


def test_zero_width_box_gives_the_nominal_rate_and_a_zero_bound():
    spec = paper({"mass": [F("9.58"), F("9.58")]})
    result = R.analyse(spec)
    assert result.status is Status.CERTIFIED
    assert result.record["disturbance_bound"] == [0.0, 0.0]
    assert result.record["ultimate_bound"]["position_error"] == 0.0
    assert result.record["ultimate_bound"]["heading_error"] == 0.0
    nominal = lmi.local_decay_rate(paper())
    assert result.record["robust_stability"]["decay_rate"] == nominal


def test_a_box_with_an_unstable_corner_is_refuted_by_floquet_there():
    # Full symmetric gains on a constant-heading circle of radius 1 m at 1.5 rad/s: stable with
    # the model (its Floquet rate is the y-mode's), inside a parametric-resonance band for a
    # heavier wheel (tests/analyses/test_linearised.py has the band at 2 rad/s).
    gains = {
        "K1": [[8, 0, F("0.9")], [0, 190, 0], [F("0.9"), 0, 37]],
        "K2": [[F("2.2"), 0, F("1.3")], [0, 34, 0], [F("1.3"), 0, F("1.1")]],
        "R": [[55, 0, F("9.7")], [0, F("5.6"), 0], [F("9.7"), 0, 2]],
    }
    data = make_data(
        gains=gains,
        trajectory={"type": "circle", "radius": F(1), "angular_rate": F("1.5"), "heading": F(0)},
        initial_state={"pose": [F(1), F("0.05"), F("0.02")], "velocity": [F(0), F("1.5"), F(0)]},
    )
    nominal = spec_from_data(data)
    assert floquet(nominal.robot, nominal.gains, nominal.trajectory).decay_rate > 0.03
    data["plant"] = {"wheel_inertia": [F("0.3"), F("0.9")]}
    spec = spec_from_data(data)
    result = R.analyse(spec)
    assert result.status is Status.REFUTED
    assert result.record["cross_check"]["unstable_robot"] == {"wheel_inertia": 0.9}
    heavy = effective_parameters(spec.plant.corners()[-1], spec.robot).robot(spec.robot)
    assert floquet(heavy, spec.gains, spec.trajectory).decay_rate < -0.03
    assert result.record["robust_stability"]["certified"] is False


# ---------------------------------------------------------------------------------------------
# Exact verification rejects what it must
# ---------------------------------------------------------------------------------------------


def test_exact_verification_rejects_tampered_certificates():
    spec = paper({"mass": [F("9.58"), F("14.58")]})
    problem = R.problem_of(spec, spec.plant)
    delta = R.disturbance_bounds(spec, problem.thetas)
    res = S._stage2(problem, delta, 0.2, F(1, 100), max(delta), None)
    assert not isinstance(res, str)
    cert = res[0]
    ok, _, _ = R.verify_decrease(problem, cert)
    assert ok
    from dataclasses import replace

    # A faster rate, a smaller disturbance multiplier, a flipped sign, a lost disc multiplier.
    assert not R.verify_decrease(problem, replace(cert, alpha=cert.alpha * 3))[0]
    assert not R.verify_decrease(problem, replace(cert, mu=tuple(m / 100 for m in cert.mu)))[0]
    assert not R.verify_decrease(problem, replace(cert, P=-cert.P))[0]
    assert not R.verify_decrease(problem, replace(cert, lam=cert.lam[:-1]))[0]


# ---------------------------------------------------------------------------------------------
# The heading cascade (decoupled heading channel), on the Table 1 lemniscate
# ---------------------------------------------------------------------------------------------


def test_heading_cascade_bounds_hold_above_the_simulated_errors():
    lem = {"type": "lemniscate", "size": F("0.8"), "angular_rate": F("0.7"), "heading": "tangent"}
    data = make_data(trajectory=lem, initial_state=DROP)
    data["plant"] = {"wheel_inertia": {"rel": F("0.15")}}
    spec = spec_from_data(data)
    assert R.heading_decoupled(spec)
    problem = R.problem_of(spec, spec.plant)
    delta = R.disturbance_bounds(spec, problem.thetas)
    # d_z = (p3 d̂3 − 1)φ̈*: the hand factor at the light corner times a sampled sup of |φ̈*|.
    t = np.linspace(0, 2 * math.pi / 0.7, 20001)
    phi_dd = float(np.max(np.abs(spec.trajectory.sample(t).acceleration[:, 2])))
    d3_light = float(spec.plant.effective_box()[2][0])
    assert float(delta[1]) >= (float(spec.robot.d3) / d3_light - 1) * phi_dd
    heading = R.heading_stage(problem, delta[1])
    assert heading is not None
    res = S._stage2_cascade(problem, delta, 0.03, heading, max(delta))
    assert not isinstance(res, str)
    _, _, t_xy, _ = res
    position = float(max(delta)) * math.sqrt(float(t_xy))
    times, errors = R.simulate_mismatch(spec, spec.plant.corners(), 120.0)
    tail = times > 120.0 - 2 * math.pi / 0.7
    seen_pos = np.linalg.norm(errors[tail][:, :, :2], axis=2).max()
    seen_head = np.abs(errors[tail][:, :, 2]).max()
    seen_rate = np.abs(errors[tail][:, :, 5]).max()
    assert float(heading.e13) >= seen_head
    assert float(heading.e23) >= seen_rate
    assert position >= seen_pos


def test_the_two_stages_chain_float_check(payload_result):
    """{eᵀQe ≤ ρ1} ⊂ Ω2 = {eᵀ(P/σ²)e ≤ c2} ⊂ {|e23| ≤ b2} and e0 ∈ Ω1, rechecked in floats."""
    spec, result = payload_result
    problem = R.problem_of(spec, spec.plant)
    delta = R.disturbance_bounds(spec, problem.thetas)
    rate = result.record["robust_stability"]["decay_rate"]
    ult, why, _ = R.ultimate_bound(problem, delta, rate)
    assert ult is not None, why
    Q = float_matrix(ult.Q)
    P = float_matrix(ult.P) / float(ult.scale) ** 2
    rho1, c2 = float(ult.level1), float(ult.level2)
    # max over {eᵀQe ≤ ρ1} of eᵀPe = ρ1 λmax(Q⁻¹P).
    assert rho1 * np.max(np.linalg.eigvals(np.linalg.solve(Q, P)).real) <= c2
    assert math.sqrt(c2 * np.linalg.inv(P)[5, 5]) <= float(ult.b2)
    e0 = spec.initial_error()
    assert e0 @ Q @ e0 <= 1.0
    assert math.sqrt(np.linalg.inv(Q)[5, 5]) <= float(ult.b1)
    # The position bound is the largest ‖e1,xy‖ on Ω∞ = {eᵀPe ≤ ρ2 ≤ c2}.
    xy = np.linalg.inv(P)[:2, :2]
    assert math.sqrt(np.linalg.eigvalsh(xy)[-1]) <= float(ult.position) * (1 + 1e-9)


@pytest.mark.slow
def test_with_a_plant_only_the_robust_analysis_can_certify():
    from omnicert.pipeline import check
    from omnicert.pipeline.verdict import VerdictKind

    plant = {"mass": [F("9.58"), F("14.58")]}
    # The corrected closed form certifies the nominal model; a requirement the robust bound
    # misses leaves the case not certified, with the robust reason: 2.22437 mm lies between the
    # heavy robot's steady state, 2.2243684 mm (the hand solution of
    # test_payload_case_is_certified_with_a_bound_above_every_simulation), and the bound,
    # 2.2243712 mm.
    result = check(
        paper(plant, requirements={"max_tracking_error": F("0.00222437")}),
        ["closed_form", "robust"],
    )
    assert result.analysis("closed_form_corrected").status is Status.CERTIFIED
    assert result.verdict.kind is VerdictKind.NOT_CERTIFIED
    reasons = " ".join(result.verdict.reasons)
    assert "exceeds requirements.max_tracking_error = 2.22437 mm" in reasons
    # Without the robust analysis nothing covers the box.
    assert check(paper(plant), ["closed_form"]).verdict.kind is VerdictKind.NOT_CERTIFIED
    # No plant: robust is optional and absent from the default run, skipped when asked for.
    assert check(paper(), ["closed_form", "robust"]).analysis("robust").status is Status.SKIPPED


@pytest.mark.slow
def test_torque_bound_over_the_region_holds_the_simulated_torques_of_the_box():
    plant = {"mass": [F("9.58"), F("14.58")]}
    spec = paper(plant, limits={"wheel_torque": F(30)})
    result = R.analyse(spec)
    assert result.status is Status.CERTIFIED
    bound = result.record["ultimate_bound"]["certified_peak_wheel_torque"][0]
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    peak = 0.0
    for robot in spec.plant.corners():
        run = simulate(
            robot,
            spec.trajectory,
            law,
            [float(x) for x in spec.initial_state.pose],
            [float(x) for x in spec.initial_state.velocity],
            40.0,
        )
        peak = max(peak, float(np.abs(run.torques(np.linspace(0.0, 40.0, 4001))).max()))
    # The law's peak on the paper case is 8.07709 N m (tests/analyses/test_simulation.py).
    assert peak > 8.0
    assert peak <= bound <= 30
    # A limit just below a torque the box's robots really reach can never be certified.
    below = R.analyse(paper(plant, limits={"wheel_torque": F(peak) * F(99, 100)}))
    assert below.status is not Status.CERTIFIED
