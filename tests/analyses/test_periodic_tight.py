"""The periodic P(t) method on the 6-D path (issue 13): tight, sound, with regions and margins.

The cases are the YAML files of ``tests/analyses/periodic_cases`` (full symmetric gains that
couple x and φ, so the cascade path does not apply).  Their Floquet rates are stated here and
checked against an RK4 monodromy of the error matrix built by hand with numpy (not omnicert's
error_dynamics).  The full tightness table of every case is ``bench/bench_periodic.py``.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.analyses import lmi, periodic
from omnicert.analyses.records import speed_factor
from omnicert.input.load import load_spec
from omnicert.numeric.exact import float_matrix

ROOT = Path(__file__).resolve().parents[2]
CASES = Path(__file__).resolve().parent / "periodic_cases"
COUPLED = ROOT / "certificates" / "coupled-circle" / "gains.yaml"

#: Floquet rates [1/s] of the cases (the hand RK4 monodromy below reproduces them to 1e-4).
FLOQUET = {
    "coupled-circle": 0.0627262,
    "coupled-circle-tangent": 0.1252469,
    "coupled-circle-fast": 0.0910511,
    "coupled-resonance": -0.0543402,
    "coupled-lemniscate": 0.0416306,
}


def _hand_matrix(spec: Any, s: np.ndarray) -> np.ndarray:
    """A(s) of docs/paper-errata.md (the corrected error dynamics), built here with numpy."""
    K1, K2, R = (np.array(m, dtype=float) for m in spec.gains.as_float())
    a = float(spec.robot.a)
    D = np.diag([float(spec.robot.d1), float(spec.robot.d1), float(spec.robot.d3)])
    G = np.array([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])
    Di = np.linalg.inv(D)
    return np.block(
        [[np.zeros((3, 3)), np.eye(3)], [-Di @ (np.eye(3) + K1), -Di @ (R + K2 - a * G)]]
    )


def _circle(radius: float, w: float, tangent: bool) -> Callable[[float], np.ndarray]:
    def velocity(t: float) -> np.ndarray:
        return np.array([-radius * w * np.sin(w * t), radius * w * np.cos(w * t), w * tangent])

    return velocity


def _lemniscate(size: float, w: float) -> Callable[[float], np.ndarray]:
    """x2*(t) of the Gerono lemniscate x = A sin wt, y = (A/2) sin 2wt with tangent heading.

    φ̇* = (ẋÿ − ẏẍ)/(ẋ² + ẏ²), the turning rate of the velocity (t ↦ atan2(ẏ, ẋ)).
    """

    def velocity(t: float) -> np.ndarray:
        u = w * t
        dx, dy = size * w * np.cos(u), size * w * np.cos(2 * u)
        ddx, ddy = -size * w * w * np.sin(u), -2 * size * w * w * np.sin(2 * u)
        return np.array([dx, dy, (dx * ddy - dy * ddx) / (dx * dx + dy * dy)])

    return velocity


def _rk4_floquet(spec: Any, velocity: Callable[[float], np.ndarray], T: float, steps: int) -> float:
    h = T / steps
    Phi = np.eye(6)
    for i in range(steps):
        t = i * h
        k1 = _hand_matrix(spec, velocity(t)) @ Phi
        k2 = _hand_matrix(spec, velocity(t + h / 2)) @ (Phi + h / 2 * k1)
        k3 = _hand_matrix(spec, velocity(t + h / 2)) @ (Phi + h / 2 * k2)
        k4 = _hand_matrix(spec, velocity(t + h)) @ (Phi + h * k3)
        Phi = Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return float(-np.log(np.abs(np.linalg.eigvals(Phi)).max()) / T)


@pytest.mark.parametrize(
    ("name", "radius", "w", "tangent"),
    [
        ("coupled-circle-tangent", 2.0, 0.3, True),
        ("coupled-circle-fast", 0.1, 6.0, False),
        ("coupled-resonance", 0.7042, 1.42, False),
    ],
)
def test_stated_floquet_rates_match_a_hand_monodromy(
    name: str, radius: float, w: float, tangent: bool
) -> None:
    spec = load_spec(CASES / f"{name}.yaml")
    rate = _rk4_floquet(spec, _circle(radius, w, tangent), 2 * np.pi / w, 1500)
    assert rate == pytest.approx(FLOQUET[name], rel=1e-4, abs=1e-6)


def test_the_coupled_lemniscate_floquet_rate_matches_a_hand_monodromy() -> None:
    spec = load_spec(CASES / "coupled-lemniscate.yaml")
    rate = _rk4_floquet(spec, _lemniscate(0.8, 0.7), 2 * np.pi / 0.7, 1500)
    assert rate == pytest.approx(FLOQUET["coupled-lemniscate"], rel=1e-4)


def test_the_fast_circle_has_no_common_P() -> None:
    # A frozen A(t) is unstable (hand-built), so no V = eᵀPe decreases along all of them, and
    # the common LMI is infeasible at every positive rate; the Floquet rate is 0.091 1/s.
    spec = load_spec(CASES / "coupled-circle-fast.yaml")
    velocity = _circle(0.1, 6.0, False)
    frozen = max(
        np.linalg.eigvals(_hand_matrix(spec, velocity(t))).real.max()
        for t in np.linspace(0, 2 * np.pi / 6, 181)
    )
    assert frozen > 0.04
    assert lmi.local_decay_rate(spec) is None


def test_the_seed_solves_the_periodic_lyapunov_equation() -> None:
    # −Ṗ = (A + α_sI)ᵀP + P(A + α_sI) + I along the reference, and P(t0 + T) = P(t0).
    spec = load_spec(CASES / "coupled-circle-fast.yaml")
    alpha = 0.5 * FLOQUET["coupled-circle-fast"]
    seed = periodic.lyapunov_seed(spec, alpha)
    assert seed is not None
    T = 2 * np.pi / 6
    velocity = _circle(0.1, 6.0, False)
    assert np.allclose(seed.at(0.0), seed.at(1.0), rtol=1e-6)
    for theta in (0.1, 0.35, 0.8):
        t = theta * T
        eps = 1e-5
        dP = (seed.at(theta + eps / T) - seed.at(theta - eps / T)) / (2 * eps)
        A = _hand_matrix(spec, velocity(t)) + alpha * np.eye(6)
        P = seed.at(theta)
        residual = dP + A.T @ P + P @ A + np.eye(6)
        assert np.abs(residual).max() < 1e-4 * np.abs(P).max()
        assert np.linalg.eigvalsh(P)[0] > 0


def test_no_seed_beyond_the_floquet_rate() -> None:
    spec = load_spec(CASES / "coupled-circle-fast.yaml")
    assert periodic.lyapunov_seed(spec, 1.05 * FLOQUET["coupled-circle-fast"]) is None


def test_seeded_search_reaches_095_of_floquet_on_coupled_circle() -> None:
    spec = load_spec(COUPLED)
    truth = FLOQUET["coupled-circle"]
    cert, log, why = periodic.search_seeded_rate(spec, truth)
    assert cert is not None, why
    assert 0.95 * truth <= float(cert.alpha) < truth
    # No SDP: the Floquet seed (it predicts more than the largest grid here) and one Lyapunov
    # integration.
    assert log.solves == 2 and log.solver_seconds == 0.0
    check = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    assert check.ok, check.reason


def test_the_floquet_seed_decays_at_the_floquet_rate() -> None:
    # Floquet–Lyapunov: each term d_i|m_i(t)e|² of the seed decays at exactly 2·Re ν_i, so
    # Ṗ + AᵀP + PA + 2λP ⪯ 0 along the reference (A built by hand), with P(t + T) = P(t).
    spec = load_spec(CASES / "coupled-lemniscate.yaml")
    truth = FLOQUET["coupled-lemniscate"]
    seed = periodic.floquet_seed(spec, 0.951 * truth)
    assert seed is not None
    T = 2 * np.pi / 0.7
    velocity = _lemniscate(0.8, 0.7)
    assert np.allclose(seed.at(0.0), seed.at(1.0), rtol=1e-6, atol=1e-9)
    for theta in (0.1, 0.36, 0.8):
        eps = 1e-6
        dP = (seed.at(theta + eps) - seed.at(theta - eps)) / (2 * eps * T)
        A = _hand_matrix(spec, velocity(theta * T))
        P = seed.at(theta)
        L = np.linalg.inv(np.linalg.cholesky(P))
        decay = -0.5 * np.linalg.eigvalsh(L @ (dP + A.T @ P + P @ A) @ L.T)
        assert decay.min() == pytest.approx(truth, rel=1e-3)  # the slowest mode's rate


@pytest.mark.slow  # the same search on the coupled circle, and this seed, run by default
def test_seeded_search_reaches_095_of_floquet_on_coupled_lemniscate() -> None:
    # Full symmetric gains on a lemniscate: no common P; the Floquet seed on a grid
    # equidistributing its predicted density reaches 0.95 of the Floquet rate.
    spec = load_spec(CASES / "coupled-lemniscate.yaml")
    truth = FLOQUET["coupled-lemniscate"]
    cert, _, why = periodic.search_seeded_rate(spec, truth)
    assert cert is not None, why
    assert 0.95 * truth <= float(cert.alpha) < truth
    check = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    assert check.ok, check.reason


@pytest.mark.slow
def test_a_floquet_grid_region_holds_the_initial_error_on_the_coupled_lemniscate() -> None:
    # The region's candidates on the Floquet seed's grid are Floquet seeds: e0 ∈ Ω(t0), and the
    # rate on Ω(t) is more than half the Floquet rate.
    spec = load_spec(CASES / "coupled-lemniscate-start.yaml")
    truth = FLOQUET["coupled-lemniscate"]
    local, log, why = periodic.search_seeded_rate(spec, truth)
    assert local is not None and log.floquet, why
    region, why = periodic.search_seeded_region(spec, local, truth, floquet=True)
    assert region is not None, why
    assert region.initial_error_inside is True
    assert 0.5 * truth <= float(region.alpha) < truth
    check = periodic.verify_periodic(
        spec, region.chord, region.P, region.Y, region.alpha, region.e23_bound, region.level
    )
    assert check.ok, check.reason


def test_a_parametric_resonance_is_refuted_by_check() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnicert", "check", str(CASES / "coupled-resonance.yaml"), "-q"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 1, out.stdout + out.stderr
    assert "REFUTED" in out.stdout
    assert "periodic P(t)" not in out.stdout  # no method certifies


@pytest.mark.slow
def test_region_and_speed_margin_on_a_coupled_case() -> None:
    from omnicert.analyses.context import Context, Plan

    spec = load_spec(CASES / "coupled-circle-start.yaml")
    truth = FLOQUET["coupled-circle"]
    ctx = Context(plan=Plan.FULL, linearised_provider=lambda: _Rate(truth))
    result = periodic.analyse(spec, ctx)
    rec = result.record
    assert rec["initial_error_inside"] is True, rec.get("region_failure")
    assert 0 < rec["decay_rate"] < truth
    # The robot starts on the reference's velocity, so at k times the speed the initial error
    # gains q̇*(0)·(1 − k) (docs/verdicts.md#speed-margin): 0.6 m/s·(k − 1) in e22, which the
    # region (|e23| ≤ 0.01 rad/s, ‖e1‖ ≤ 1.8 mm) cannot hold at the next grid factor.  The
    # margin is the declared speed itself.
    assert rec["speed_margin"] == 1.0
    cert = result.data.certificate
    P0 = float_matrix(cert.P[0])
    next_k = float(speed_factor(1))
    e0 = spec.initial_error(next_k)
    assert e0 is not None and float(e0 @ P0 @ e0) > float(cert.level)
    check = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    assert check.ok, check.reason
    assert float(cert.e23_bound) > 0 and cert.level is not None


class _Rate:
    def __init__(self, rate: float) -> None:
        self.decay_rate = rate


def _rotating_frame_matrix(spec: Any, t: float, radius: float, w: float) -> np.ndarray:
    """TᵀA(t)T − TᵀṪ for T = diag(R(wt), 1, R(wt), 1): the error dynamics in the rotating frame."""
    c, s = np.cos(w * t), np.sin(w * t)
    R = np.array([[c, -s], [s, c]])
    dR = w * np.array([[-s, -c], [c, -s]])
    T = np.zeros((6, 6))
    dT = np.zeros((6, 6))
    for o in (0, 3):
        T[o : o + 2, o : o + 2] = R
        T[o + 2, o + 2] = 1.0
        dT[o : o + 2, o : o + 2] = dR
    A = _hand_matrix(spec, _circle(radius, w, True)(t))
    out: np.ndarray = T.T @ A @ T - T.T @ dT
    return out


def test_the_rotating_frame_is_time_invariant_only_for_isotropic_decoupled_gains() -> None:
    # The claim (a circle with tangent heading is time-invariant in the rotating frame)
    # holds for gains whose xy blocks are isotropic and that do not couple x, y to φ, and fails
    # for the full symmetric gains of the coupled cases: their periodic P(t) is not constant.
    coupled = load_spec(CASES / "coupled-circle-tangent.yaml")
    iso = load_spec(ROOT / "certificates" / "lemniscate-table1" / "gains.yaml")  # K = diag(a, a, b)
    times = (0.0, 1.3, 4.0)
    iso_mats = [_rotating_frame_matrix(iso, t, 2.0, 0.3) for t in times]
    assert all(np.allclose(M, iso_mats[0], atol=1e-9) for M in iso_mats)
    coupled_mats = [_rotating_frame_matrix(coupled, t, 2.0, 0.3) for t in times]
    assert max(np.abs(M - coupled_mats[0]).max() for M in coupled_mats) > 1.0
