"""Linearised cross-check: Floquet rates against independent references.

Independent sources: the issue's numbers and docs/paper-errata.md#floquet-numbers, exact block
eigenvalues of hand-built matrices (the circle's linearisation is block triangular with
constant diagonal blocks), a fixed-step RK4 monodromy of a hand-built A(t) with hand-derived
reference velocities, and hand formulas for decoupled channels.  Never numbers the code
produced earlier.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.linalg import expm

from omnicert.analyses.linearised import (
    LINEARISED_KEYS,
    AffineErrorMatrix,
    analyse,
    decay_rate,
    floquet,
    frozen_time_poles,
)
from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.pipeline import check
from omnicert.pipeline.verdict import VerdictKind, decide

# Table 1 robot, written out (paper Section 4; I_p = 0.17 as in docs/paper-errata.md#table-1).
M_P, I_P, I_R, R_W, L_W = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_HAND = 3 * I_R / (2 * R_W**2)
D1 = M_P + A_HAND
D3 = I_P + 3 * I_R * L_W**2 / R_W**2
T1_GAINS = (np.diag([200.0, 200, 200]), np.diag([200.0, 200, 100]), np.diag([200.0, 200, 30]))


def a_hand(s, K1, K2, R):
    """A(s) = [[0, I], [−D⁻¹(I+K1), −D⁻¹(R + K2 − aG(s))]], typed by hand.

    As in docs/methods/floquet.md#what.
    """
    G = np.array([[0.0, -s[2], -s[1]], [s[2], 0.0, s[0]], [0.0, 0.0, 0.0]])
    Dinv = np.diag([1 / D1, 1 / D1, 1 / D3])
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -Dinv @ (np.eye(3) + K1)
    A[3:, 3:] = -Dinv @ (R + K2 - A_HAND * G)
    return A


def circle_velocity(t, rho, w, tangent=True):
    """x2* of the circle x = ρ cos wt, y = ρ sin wt (phase 0), by hand."""
    return np.array([-rho * w * math.sin(w * t), rho * w * math.cos(w * t), w if tangent else 0.0])


def gerono_velocity(t, A, w):
    """x2* of the Gerono lemniscate x = A sin wt, y = (A/2) sin 2wt, tangent heading.

    φ* = atan2(ẏ, ẋ), so φ̇* = (ẋÿ − ẏẍ)/(ẋ² + ẏ²) (derived by hand, not the module's g(u)).
    """
    xd, yd = A * w * math.cos(w * t), A * w * math.cos(2 * w * t)
    xdd, ydd = -A * w * w * math.sin(w * t), -2 * A * w * w * math.sin(2 * w * t)
    return np.array([xd, yd, (xd * ydd - yd * xdd) / (xd * xd + yd * yd)])


def rk4_monodromy(velocity, period, gains, steps=4000):
    """Φ(T) by classical RK4 with a fixed step (an integrator independent of solve_ivp)."""
    h = period / steps
    Phi = np.eye(6)
    for k in range(steps):
        t = k * h
        A1 = a_hand(velocity(t), *gains)
        Am = a_hand(velocity(t + h / 2), *gains)
        A4 = a_hand(velocity(t + h), *gains)
        k1 = A1 @ Phi
        k2 = Am @ (Phi + h / 2 * k1)
        k3 = Am @ (Phi + h / 2 * k2)
        k4 = A4 @ (Phi + h * k3)
        Phi = Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return Phi


def rate_of(Phi, period):
    return -math.log(np.abs(np.linalg.eigvals(Phi)).max()) / period


def circle_data(w, *, radius="0.5", heading="tangent"):
    return {
        "type": "circle",
        "radius": Fraction(radius),
        "angular_rate": Fraction(w),
        "heading": heading,
    }


# A full-symmetric-gain design with xy-φ coupling on a constant-heading circle of radius 1 m
# (found by a random search with this module's Floquet rate, then rounded).  Its y channel
# feeds nothing back, so the y-mode rate (R_yy + K2_yy)/(2 d1) is a Floquet exponent exactly.
RESONANT_GAINS = {
    "K1": [[8, 0, Fraction("0.9")], [0, 190, 0], [Fraction("0.9"), 0, 37]],
    "K2": [
        [Fraction("2.2"), 0, Fraction("1.3")],
        [0, 34, 0],
        [Fraction("1.3"), 0, Fraction("1.1")],
    ],
    "R": [[55, 0, Fraction("9.7")], [0, Fraction("5.6"), 0], [Fraction("9.7"), 0, 2]],
}
RESONANT_FLOAT = (
    np.array([[8, 0, 0.9], [0, 190, 0], [0.9, 0, 37]]),
    np.array([[2.2, 0, 1.3], [0, 34, 0], [1.3, 0, 1.1]]),
    np.array([[55, 0, 9.7], [0, 5.6, 0], [9.7, 0, 2]]),
)
Y_MODE_RATE = (5.6 + 34) / (2 * D1)


@pytest.fixture(scope="module")
def paper_result(paper_spec):
    return analyse(paper_spec, {})


# ---------------------------------------------------------------------------------------------
# Table 1, circle of radius 0.5 m, tangent heading
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("w", "expected"),
    [("0.5", 0.20700), ("1", 0.12035), ("2", 0.050480), ("5", 0.010466)],
)
def test_table1_circle_rates_match_the_issue(spec_variant, w, expected):
    spec = spec_variant(trajectory=circle_data(w))
    assert decay_rate(spec) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("w", [0.5, 1.0, 2.0, 5.0])
def test_floquet_equals_the_exact_block_eigenvalues_on_the_circle(paper_spec, w):
    # On the tangent-heading circle x2* = (−ρw sin wt, ρw cos wt, w): the φ rows of A never
    # see e_xy (G's third row is 0, diagonal gains), and the diagonal blocks depend only on
    # the constant s3 = w.  So A(t) is block triangular with constant diagonal blocks, and the
    # Floquet exponents are exactly the real parts of the blocks' eigenvalues.
    xy, ph = [0, 1, 3, 4], [2, 5]
    mats = [a_hand(circle_velocity(t, 0.5, w), *T1_GAINS) for t in np.linspace(0, 7, 9)]
    for A in mats:
        np.testing.assert_array_equal(A[np.ix_(ph, xy)], 0.0)
        np.testing.assert_allclose(A[np.ix_(xy, xy)], mats[0][np.ix_(xy, xy)], atol=1e-15)
        np.testing.assert_allclose(A[np.ix_(ph, ph)], mats[0][np.ix_(ph, ph)], atol=1e-15)
    blocks = np.concatenate(
        [np.linalg.eigvals(mats[0][np.ix_(xy, xy)]), np.linalg.eigvals(mats[0][np.ix_(ph, ph)])]
    )
    exact = -blocks.real.max()
    k = Fraction(w) / Fraction(1, 2)
    result = floquet(paper_spec.robot, paper_spec.gains, paper_spec.trajectory.scaled(k))
    assert result.decay_rate == pytest.approx(exact, rel=1e-9)
    period = 2 * math.pi / w
    np.testing.assert_allclose(
        np.sort(np.abs(result.multipliers)),
        np.sort(np.exp(blocks.real * period)),
        rtol=1e-7,
        atol=1e-12,
    )


@pytest.mark.parametrize(
    ("w", "mu", "half_digit"),
    [("0.2", 9.8e-5, 0.05e-5), ("1", 0.469, 5e-4), ("3", 0.946, 5e-4), ("10", 0.998, 5e-4)],
)
def test_largest_multipliers_match_the_errata(paper_spec, w, mu, half_digit):
    # docs/paper-errata.md#floquet-numbers: the largest Floquet multipliers on the
    # circle, printed to 2-3 digits (tolerance: half a unit of the last printed digit).
    k = Fraction(w) / Fraction("0.5")
    result = floquet(paper_spec.robot, paper_spec.gains, paper_spec.trajectory.scaled(k))
    assert abs(np.abs(result.multipliers).max() - mu) <= half_digit


def test_paper_case_record(paper_result):
    r = paper_result
    assert r.name == "linearised" and not r.sound
    assert r.status is Status.CORROBORATES
    rec = r.record
    assert set(LINEARISED_KEYS) <= set(rec)
    assert rec["method"] == "block_eigenvalues"  # exact on this circle (below)
    assert rec["period"] == pytest.approx(4 * math.pi)
    assert rec["decay_rate"] == pytest.approx(0.20700, rel=1e-4)
    assert 0.0 <= rec["error_estimate"] < 1e-9
    assert len(rec["multipliers"]) == 6
    # Independent monodromy: A(t) is block triangular with constant diagonal blocks on this
    # circle (see the test above), so the multipliers are the eigenvalues of scipy's
    # expm(A_block·T) of the hand-built blocks, and max ln|μ|/T = max Re λ(blocks).
    period = 4 * math.pi
    A = a_hand(circle_velocity(0.0, 0.5, 0.5), *T1_GAINS)
    xy, ph = [0, 1, 3, 4], [2, 5]
    blocks = [A[np.ix_(b, b)] for b in (xy, ph)]
    mu_hand = np.concatenate([np.linalg.eigvals(expm(B * period)) for B in blocks])
    mu_rec = np.array([complex(*m) for m in rec["multipliers"]])
    for mu in mu_hand:  # each hand multiplier is one of the recorded ones (rtol as above)
        assert np.abs(mu_rec - mu).min() <= 1e-7 * abs(mu) + 1e-12
    np.testing.assert_allclose(
        np.sort(np.abs(mu_rec)), np.sort(np.abs(mu_hand)), rtol=1e-7, atol=1e-12
    )
    top_log = max(math.log(abs(m)) for m in mu_rec) / period
    hand_abscissa = max(np.linalg.eigvals(B).real.max() for B in blocks)
    assert top_log == pytest.approx(hand_abscissa, rel=1e-9)
    # Here the frozen matrices have constant blocks, so frozen-time poles give the true rate.
    assert rec["frozen_vs_true"] == "agree"
    assert rec["frozen"]["rate_min"] == pytest.approx(rec["decay_rate"], rel=1e-9)
    json.dumps(r.to_dict(), allow_nan=False)


def test_frozen_poles_damping_and_natural_frequency_by_hand(paper_result):
    # The φ channel is decoupled: d3 λ² + (r3 + k23) λ + (1 + k13) = 0
    # (docs/paper-errata.md#error-dynamics), so
    # its ωₙ = √(201/d3) and ζ = 130/(2√(201 d3)) are poles of every frozen system.
    poles = paper_result.data["frozen_poles"][0]
    wn_phi = math.sqrt(201 / D3)
    zeta_phi = 130 / (2 * math.sqrt(201 * D3))
    phi_pole = poles[np.argmin(np.abs(np.abs(poles) - wn_phi))]
    assert abs(phi_pole) == pytest.approx(wn_phi, rel=1e-9)
    assert -phi_pole.real / abs(phi_pole) == pytest.approx(zeta_phi, rel=1e-9)
    # The summary against the hand-built A of this circle (its poles are the same at every t):
    # the fastest pole is the φ one, the least damped is the xy pair (ζ ≈ 0.54 < ζ_φ ≈ 0.74).
    hand = np.linalg.eigvals(a_hand(circle_velocity(0.0, 0.5, 0.5), *T1_GAINS))
    rec = paper_result.record["frozen"]
    assert rec["natural_frequency_max"] == pytest.approx(wn_phi, rel=1e-9)
    assert rec["natural_frequency_max"] == pytest.approx(np.abs(hand).max(), rel=1e-9)
    assert rec["min_damping_ratio"] == pytest.approx((-hand.real / np.abs(hand)).min(), rel=1e-9)
    assert rec["min_damping_ratio"] < zeta_phi
    assert rec["unstable"] is False


def test_long_period_is_integrated_in_segments_and_stays_exact(paper_spec):
    # w = 0.05 rad/s: T = 126 s, max|μ| ≈ e^(−26); the segments keep it accurate.
    k = Fraction("0.05") / Fraction("0.5")
    result = floquet(paper_spec.robot, paper_spec.gains, paper_spec.trajectory.scaled(k))
    A = a_hand(circle_velocity(0.0, 0.5, 0.05), *T1_GAINS)
    xy, ph = [0, 1, 3, 4], [2, 5]
    exact = -max(
        np.linalg.eigvals(A[np.ix_(xy, xy)]).real.max(),
        np.linalg.eigvals(A[np.ix_(ph, ph)]).real.max(),
    )
    assert result.segments > 1
    assert result.decay_rate == pytest.approx(exact, rel=1e-8)


def test_rate_falls_as_speed_grows_but_stays_positive_up_to_10_rad_s(paper_spec):
    # docs/paper-errata.md#floquet-numbers: Floquet multipliers below 1 at least to 10 rad/s.
    rates = [decay_rate(paper_spec, k) for k in (1, 2, 4, 10, 20)]
    assert all(r > 0 for r in rates)
    assert rates == sorted(rates, reverse=True)


# ---------------------------------------------------------------------------------------------
# Lemniscate: time-varying yaw rate, Floquet and frozen-time poles differ
# ---------------------------------------------------------------------------------------------


@pytest.fixture
def lemniscate_spec(spec_variant):
    return spec_variant(
        trajectory={
            "type": "lemniscate",
            "size": Fraction("0.8"),
            "angular_rate": Fraction("0.7"),
            "heading": "tangent",
        }
    )


def test_lemniscate_floquet_rate_matches_issue_6_and_an_independent_rk4(lemniscate_spec):
    period = 2 * math.pi / 0.7
    result = floquet(lemniscate_spec.robot, lemniscate_spec.gains, lemniscate_spec.trajectory)
    assert result.decay_rate == pytest.approx(0.15328, rel=1e-4)
    Phi = rk4_monodromy(lambda t: gerono_velocity(t, 0.8, 0.7), period, T1_GAINS)
    # Error budget: RK4 with 4000 steps is off by ~6e-13 relative (halving the steps moves the
    # rate by 8.5e-12, /15 for 4th order); the module integrates at rtol 1e-10, which moves
    # ln|μ| by ~1e-10 against |ln μ| ≈ 1.4.  rel=1e-8 leaves a factor ~100 over both.
    assert result.decay_rate == pytest.approx(rate_of(Phi, period), rel=1e-8)


def test_lemniscate_shows_why_floquet_is_the_rate_used(lemniscate_spec):
    # Frozen-time poles: the slowest one over the period, from hand-built matrices.
    ts = np.linspace(0, 2 * math.pi / 0.7, 2001)
    abscissae = [
        np.linalg.eigvals(a_hand(gerono_velocity(t, 0.8, 0.7), *T1_GAINS)).real.max() for t in ts
    ]
    frozen_worst = -max(abscissae)
    frozen_best = -min(abscissae)
    # The true decay of the time-varying system, measured directly: one solution over eight
    # periods (fixed-step RK4 of the hand-built system), its per-period contraction.
    period = 2 * math.pi / 0.7
    Phi = rk4_monodromy(lambda t: gerono_velocity(t, 0.8, 0.7), period, T1_GAINS, steps=3000)
    e = np.random.default_rng(0).normal(size=6)
    norms = []
    for _ in range(8):
        e = Phi @ e
        norms.append(np.linalg.norm(e))
    observed = -math.log(norms[-1] / norms[-2]) / period
    truth = decay_rate(lemniscate_spec)
    assert observed == pytest.approx(truth, rel=1e-3)
    # Neither the slowest nor the fastest frozen pole is the true rate: they are off by more
    # than a factor 2 either way, so a tool trusting them would refute (or certify) wrongly.
    assert frozen_worst == pytest.approx(0.0431, rel=1e-2)
    assert frozen_worst < truth / 3
    assert frozen_best > 2 * truth
    result = analyse(lemniscate_spec, {})
    assert result.record["method"] == "floquet"
    assert result.record["frozen_vs_true"] == "frozen_slower"
    assert result.record["frozen"]["rate_min"] == pytest.approx(frozen_worst, rel=1e-4)


def test_requirement_between_frozen_and_true_rate_is_decided_by_floquet(spec_variant):
    lem = {
        "type": "lemniscate",
        "size": Fraction("0.8"),
        "angular_rate": Fraction("0.7"),
        "heading": "tangent",
    }
    # 0.1 1/s: the slowest frozen pole (0.043) would refute it; the true rate 0.153 meets it.
    ok = analyse(spec_variant(trajectory=lem, requirements={"min_decay_rate": Fraction("0.1")}))
    assert ok.status is Status.CORROBORATES
    slow = analyse(spec_variant(trajectory=lem, requirements={"min_decay_rate": Fraction("0.16")}))
    assert slow.status is Status.REFUTED
    assert "0.153278" in slow.reason and "0.16" in slow.reason


# ---------------------------------------------------------------------------------------------
# Speed can destabilise: an instability band in w (parametric resonance)
# ---------------------------------------------------------------------------------------------


def resonant_spec(spec_variant, w):
    return spec_variant(
        gains=RESONANT_GAINS,
        trajectory=circle_data(w, radius="1", heading=Fraction(0)),
        initial_state={
            "pose": [Fraction(1), Fraction("0.05"), Fraction("0.02")],
            "velocity": [Fraction(0), Fraction(w), Fraction(0)],
        },
    )


@pytest.mark.parametrize("w", ["1.5", "3"])
def test_outside_the_band_the_rate_is_the_decoupled_y_mode(spec_variant, w):
    # Hand formula: the y channel's poles solve d1 λ² + (R_yy + K2_yy) λ + (1 + K1_yy) = 0.
    spec = resonant_spec(spec_variant, w)
    assert decay_rate(spec) == pytest.approx(Y_MODE_RATE, rel=1e-6)


def test_instability_band_caught_at_the_declared_speed_while_frozen_poles_are_stable(spec_variant):
    spec = resonant_spec(spec_variant, "2")
    period = math.pi
    Phi = rk4_monodromy(
        lambda t: circle_velocity(t, 1.0, 2.0, tangent=False), period, RESONANT_FLOAT, steps=4000
    )
    independent = rate_of(Phi, period)
    assert independent < -0.09  # a multiplier outside the unit circle
    # Every frozen-time matrix is stable (checked by hand-built eigenvalues).
    ts = np.linspace(0, period, 721)
    worst = max(
        np.linalg.eigvals(a_hand(circle_velocity(t, 1.0, 2.0, False), *RESONANT_FLOAT)).real.max()
        for t in ts
    )
    assert worst < -0.02
    result = analyse(spec, {})
    assert result.record["decay_rate"] == pytest.approx(independent, rel=1e-6)
    assert result.status is Status.REFUTED
    assert "unstable" in result.reason
    assert result.record["frozen_vs_true"] == "frozen_faster"
    assert result.record["frozen"]["unstable"] is False
    # Slower and faster runs of the same path are stable: the band is bounded on both sides.
    assert decay_rate(spec, Fraction(3, 4)) > 0.03
    assert decay_rate(spec, Fraction(3, 2)) > 0.03


def test_above_the_band_frozen_poles_are_unstable_but_the_system_decays(spec_variant):
    spec = resonant_spec(spec_variant, "3")
    result = analyse(spec, {})
    assert result.status is Status.CORROBORATES
    assert result.record["frozen"]["unstable"] is True
    assert result.record["frozen_vs_true"] == "frozen_unstable"
    assert result.record["decay_rate"] == pytest.approx(Y_MODE_RATE, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# Constant and aperiodic references
# ---------------------------------------------------------------------------------------------


def test_line_uses_exact_eigenvalues(spec_variant):
    spec = spec_variant(
        trajectory={
            "type": "line",
            "start": [Fraction(0), Fraction(0)],
            "velocity": [Fraction("0.3"), Fraction("-0.4")],
            "heading": Fraction(0),
        }
    )
    result = analyse(spec, {})
    A = a_hand(np.array([0.3, -0.4, 0.0]), *T1_GAINS)
    assert result.record["method"] == "eigenvalues"
    assert result.record["decay_rate"] == pytest.approx(-np.linalg.eigvals(A).real.max(), rel=1e-12)
    assert len(result.record["poles"]) == 6
    assert result.record["error_estimate"] < 1e-12
    assert result.record["multipliers"] is None


def test_standstill_rate_is_the_slowest_decoupled_channel(spec_variant):
    # x2* = 0: each channel d λ² + (r + k2) λ + (1 + k1) = 0; xy: 546.35 λ² + 400 λ + 201 has
    # complex roots with Re = −400/(2 d1), the slowest of the three channels.
    spec = spec_variant(trajectory=circle_data("0", heading=Fraction(0)))
    assert spec.trajectory.constant_velocity() == (0, 0, 0)
    assert decay_rate(spec) == pytest.approx(400 / (2 * D1), rel=1e-12)


def test_aperiodic_waypoints_use_the_rest_state_rate_and_record_the_transient(tmp_path):
    from omnicert.input.load import spec_from_data

    rows = [
        "t,x,y,phi",
        "0,0,0,0",
        "1,0.5,0.1,0.2",
        "2,1.2,0.5,0.6",
        "3,1.5,1.2,1.0",
        "4,1.6,2,1.2",
    ]
    (tmp_path / "path.csv").write_text("\n".join(rows) + "\n")
    data = {
        "robot": {
            "mass": Fraction("9.58"),
            "yaw_inertia": Fraction("0.17"),
            "wheel_inertia": Fraction("0.52"),
            "wheel_radius": Fraction("0.03812"),
            "wheel_distance": Fraction("0.1877"),
        },
        "gains": {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]},
        "trajectory": {"type": "waypoints", "file": "path.csv"},
    }
    spec = spec_from_data(data, file=str(tmp_path / "gains.yaml"), base_dir=tmp_path)
    result = analyse(spec, {})
    rec = result.record
    assert rec["method"] == "transition_matrix"
    # After the last row the reference holds still: the uniform rate is the standstill one.
    assert rec["decay_rate"] == pytest.approx(400 / (2 * D1), rel=1e-12)
    # The moving window is [first row, last row] = [0, 4] s (docs/input.md#trajectory-waypoints:
    # the reference holds still after the last row), not the marker instant of the rest state
    # after it.
    assert rec["window"] == [0.0, 4.0]
    # Independent transition matrix: the not-a-knot spline of docs/input.md#trajectory-waypoints
    # built here with scipy, the
    # hand-built A(t), fixed-step RK4 (40 steps per 1/16 s, ~1e-12 truncation) and ‖Φ(t, 0)‖₂
    # at the 65 ends of 64 equal pieces, where the module samples its transient gain.
    times = [0.0, 1.0, 2.0, 3.0, 4.0]
    splines = [
        CubicSpline(times, col, bc_type="not-a-knot")
        for col in ([0, 0.5, 1.2, 1.5, 1.6], [0, 0.1, 0.5, 1.2, 2], [0, 0.2, 0.6, 1.0, 1.2])
    ]

    def velocity(t):
        return np.array([float(sp(t, 1)) for sp in splines])

    Phi, norms, sub = np.eye(6), [1.0], 40
    for a in np.linspace(0.0, 4.0, 65)[:-1]:
        h = (4.0 / 64) / sub
        for k in range(sub):
            t = a + k * h
            A1, Am, A4 = (a_hand(velocity(x), *T1_GAINS) for x in (t, t + h / 2, t + h))
            k1 = A1 @ Phi
            k2 = Am @ (Phi + h / 2 * k1)
            k3 = Am @ (Phi + h / 2 * k2)
            k4 = A4 @ (Phi + h * k3)
            Phi = Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        norms.append(np.linalg.norm(Phi, 2))
    # rel=1e-6: the module's rtol 1e-10 and RK4's ~1e-12, with room for the sampled maximum.
    assert rec["transient_gain"] == pytest.approx(max(norms), rel=1e-6)
    assert rec["transient_gain"] > 1.2  # the path does excite a transient (≈ 1.25)
    assert rec["window_rate"] == pytest.approx(-math.log(norms[-1]) / 4.0, rel=1e-6)
    assert result.status is Status.CORROBORATES


# ---------------------------------------------------------------------------------------------
# Verdict integration
# ---------------------------------------------------------------------------------------------


def test_min_decay_rate_above_the_truth_is_refuted_by_the_pipeline(spec_variant):
    spec = spec_variant(requirements={"min_decay_rate": Fraction("0.25")})
    result = check(spec, ["linearised", "simulation"])
    assert result.verdict.exit_code == 1
    assert result.verdict.kind is VerdictKind.REFUTED
    text = " ".join(result.verdict.reasons)
    assert "linearised" in text and "0.207003" in text and "0.25" in text


def test_unstable_linearisation_is_refuted_by_the_pipeline(spec_variant):
    result = check(resonant_spec(spec_variant, "2"), ["linearised"])
    assert result.verdict.exit_code == 1
    assert "unstable" in " ".join(result.verdict.reasons)


def _fake_certificate(alpha):
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=Status.CERTIFIED,
        reason="test double",
        margin="",
        record=LmiRecord.from_dict({"decay_rate": alpha, "local_decay_rate": alpha}),
    )


def test_a_certified_rate_above_floquet_is_an_internal_contradiction(paper_result):
    truth = paper_result.record["decay_rate"]
    bad = decide([paper_result, _fake_certificate(truth * (1 + 1e-4))])
    assert bad.kind is VerdictKind.INTERNAL_ERROR and bad.exit_code == 4
    good = decide([paper_result, _fake_certificate(truth * (1 - 1e-4))])
    assert good.kind is VerdictKind.CERTIFIED


def test_decay_rate_does_not_import_python_control():
    code = (
        "import sys\n"
        "from omnicert.input.load import load_spec\n"
        "from omnicert.analyses.linearised import decay_rate\n"
        "s = load_spec('certificates/paper-table1/gains.yaml')\n"
        "assert abs(decay_rate(s) - 0.20700) < 1e-4\n"
        "assert 'control' not in sys.modules, 'python-control was imported'\n"
    )
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root)


def test_speed_factor_must_be_positive(paper_spec):
    with pytest.raises(ValueError, match="> 0"):
        decay_rate(paper_spec, 0.0)


def test_frozen_time_poles_of_a_constant_reference_are_one_sample(spec_variant):
    spec = spec_variant(trajectory=circle_data("0", heading=Fraction(0)))
    frozen = frozen_time_poles(spec.robot, spec.gains, spec.trajectory)
    assert frozen.times.size == 1
    assert frozen.rate_min == pytest.approx(400 / (2 * D1), rel=1e-12)


def test_frozen_time_poles_are_python_controls_damp(paper_spec):
    # The analysis computes python-control's damp with numpy, to keep its 1.5 s of import off
    # the check; python-control itself is the independent source here.
    control = pytest.importorskip("control")
    frozen = frozen_time_poles(paper_spec.robot, paper_spec.gains, paper_spec.trajectory)
    affine = AffineErrorMatrix.from_spec(paper_spec.robot, paper_spec.gains)
    mats = affine.at(paper_spec.trajectory.sample(frozen.times).velocity)
    b_in = np.vstack([np.zeros((3, 3)), np.diag(1.0 / affine.inertia)])
    c_out = np.hstack([np.eye(3), np.zeros((3, 3))])
    for k, a_mat in enumerate(mats):
        wn, zeta, poles = control.damp(
            control.ss(a_mat, b_in, c_out, np.zeros((3, 3))), doprint=False
        )
        np.testing.assert_array_equal(frozen.poles[k], poles)
        np.testing.assert_array_equal(frozen.natural_frequencies[k], wn)
        np.testing.assert_array_equal(frozen.damping_ratios[k], zeta)


def test_frozen_time_poles_do_not_import_python_control():
    code = (
        "import sys\n"
        "from omnicert.input.load import load_spec\n"
        "from omnicert.analyses.linearised import frozen_time_poles\n"
        "s = load_spec('certificates/paper-table1/gains.yaml')\n"
        "frozen_time_poles(s.robot, s.gains, s.trajectory)\n"
        "assert 'control' not in sys.modules, 'python-control was imported'\n"
    )
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root)


def test_python_control_crosscheck_agrees_on_the_paper_case(paper_spec):
    # The report's cross-check runs python-control itself on the frozen-time systems; with the
    # numpy values written out as python-control's damp, they agree to rounding.
    from omnicert.analyses.linearised import python_control_crosscheck

    out = python_control_crosscheck(paper_spec.robot, paper_spec.gains, paper_spec.trajectory)
    assert out["agrees"] is True
    assert out["samples"] >= 1
    assert out["max_relative_deviation"] <= 1e-12
