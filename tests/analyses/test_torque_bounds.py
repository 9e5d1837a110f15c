"""Certified wheel-torque bounds (issue 13): the periodic bound over Ω(t), the S-procedure bound
over the heading, and the common LMI's bound of least torque.

Every bound is checked against an independent source: the torque of law (29) computed by the
controller code (:class:`omnicert.core.controller.PassivityLaw`) at sampled errors and times, a
dense sampling of the heading, the operator convexity of the matrix inverse on random matrices, and
the nonlinear simulation's peak.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.analyses import lmi, simulation
from omnicert.analyses.lyapunov import periodic_wanted
from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.core.controller import PassivityLaw
from omnicert.numeric.exact import round_symmetric
from omnicert.proofs.torque import periodic_torque_bound
from omnicert.proofs.torque_bound import circle_sup_upper
from support import DROP, make_spec

F = Fraction


def _random_pd(rng: np.random.Generator, n: int, spread: float) -> np.ndarray:
    A = rng.normal(size=(n, n))
    return np.asarray(A @ A.T + spread * np.eye(n))


# -------------------------------------------------------------------------------------------
# The two facts the periodic bound rests on
# -------------------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), theta=st.floats(0, 1))
def test_the_inverse_of_a_chord_lies_below_the_chord_of_the_inverses(
    seed: int, theta: float
) -> None:
    # Operator convexity of X ↦ X⁻¹: every direction's extent of Ω(θ) is at most the larger of
    # the two ends' (docs/methods/periodic.md#torque-bound).
    rng = np.random.default_rng(seed)
    P0, P1 = _random_pd(rng, 6, 0.1), _random_pd(rng, 6, 0.1)
    mid = np.linalg.inv((1 - theta) * P0 + theta * P1)
    chord = (1 - theta) * np.linalg.inv(P0) + theta * np.linalg.inv(P1)
    assert np.linalg.eigvalsh(chord - mid)[0] >= -1e-9 * np.abs(chord).max()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), skew=st.floats(1e-3, 1e3))
def test_circle_bound_is_the_maximum_over_the_heading(seed: int, skew: float) -> None:
    rng = np.random.default_rng(seed)
    W = _random_pd(rng, 3, 0.0) * np.array([1.0, 1.0, skew])[:, None] * np.array([1, 1, skew])
    Wq = [[F(x) for x in row] for row in 0.5 * (W + W.T)]
    gamma = circle_sup_upper(Wq)
    assert gamma is not None
    psi = np.linspace(0, 2 * np.pi, 200001)
    v = np.stack([np.cos(psi), np.sin(psi), np.ones_like(psi)])
    Wf = np.array([[float(x) for x in row] for row in Wq])
    sampled = float(np.max(np.einsum("in,ij,jn->n", v, Wf, v)))
    assert float(gamma) >= sampled * (1 - 1e-12)  # an upper bound of the true maximum
    assert float(gamma) <= sampled * (1 + 1e-6) + 1e-12 * np.abs(Wf).max()  # and tight


# -------------------------------------------------------------------------------------------
# The periodic bound against the controller's torque
# -------------------------------------------------------------------------------------------


def test_periodic_bound_holds_the_controller_torque_between_grid_points() -> None:
    # A lemniscate (the yaw rate and the feed-forward vary) and P_k on a 4-interval grid with
    # Ω(t) = {eᵀP(t)e ≤ c} large enough that the feedback part matters.
    spec = make_spec(
        trajectory={"type": "lemniscate", "size": F("0.8"), "angular_rate": F("0.7")},
        initial_state=DROP,
    )
    rng = np.random.default_rng(7)
    n = 4
    P = [round_symmetric(_random_pd(rng, 6, 1.0) * 50, 40) for _ in range(n)]
    level = F(1, 4)
    bound = float(periodic_torque_bound(spec, P, level))
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    ref = spec.trajectory
    T = float(ref.period)  # type: ignore[arg-type]
    Pf = [
        np.array([[float(M[i, j].p) / float(M[i, j].q) for j in range(6)] for i in range(6)])
        for M in P
    ]
    worst = 0.0
    for _ in range(400):
        phase = rng.uniform(0, 1)
        k = min(int(phase * n), n - 1)
        theta = phase * n - k
        Pt = (1 - theta) * Pf[k] + theta * Pf[(k + 1) % n]
        # A point of ∂Ω(t): e = √c·L⁻ᵀ·u for a random unit u, L the Cholesky factor of P(t).
        u = rng.normal(size=6)
        u /= np.linalg.norm(u)
        e = math.sqrt(float(level)) * np.linalg.solve(np.linalg.cholesky(Pt).T, u)
        s = ref.sample(np.array([ref.start_time + phase * T]))
        tau = law.torque(s.pose + e[:3], s.velocity + e[3:], s.pose, s.velocity, s.acceleration)
        worst = max(worst, float(np.max(np.abs(tau))))
    assert worst <= bound
    assert worst >= 0.3 * bound  # the bound is of the torque's size, not arbitrarily loose


def test_periodic_method_is_wanted_with_a_torque_limit() -> None:
    spec = make_spec(
        trajectory={
            "type": "lemniscate",
            "size": F("0.8"),
            "angular_rate": F("0.7"),
            "heading": "tangent",
        },
        initial_state=DROP,
        limits={"wheel_torque": F(20)},
    )
    record = LmiRecord.from_dict({"local_decay_rate": 0.043})
    common = AnalysisResult("lmi", True, Status.CERTIFIED, "", "", record)
    # The common P proves 0.28 of the Floquet rate 0.15328 (tests/analyses/test_periodic.py).
    assert periodic_wanted(spec, common, 0.15328)


# -------------------------------------------------------------------------------------------
# The common LMI's bound of least torque, against the simulated peak
# -------------------------------------------------------------------------------------------


def _other_case(**changes: Any) -> Any:
    # Table 1 gains on a circle of radius 1 m at 0.3 rad/s, tangent heading, from a pose off
    # the reference by (0.2, −0.1) m and 0.4 rad, at rest.
    return make_spec(
        trajectory={
            "type": "circle",
            "radius": F(1),
            "center": [F(0), F(0)],
            "angular_rate": F("0.3"),
            "heading": "tangent",
        },
        initial_state={
            "pose": [F("1.2"), F("-0.1"), F("1.9707963")],
            "velocity": [F(0), F(0), F(0)],
        },
        **changes,
    )


def test_least_torque_bound_on_the_paper_case() -> None:
    r = lmi.analyse(make_spec(limits={"wheel_torque": F(20)}))
    assert r.status is Status.CERTIFIED
    bound = r.record["certified_peak_wheel_torque"][0]
    # Sound: e(0) ∈ Ω, so at least the peak at t = 0, 8.0770922… N m by hand
    # (tests/test_controller.py).  Tight: well below the 16.8 N m the budget alone gave.
    assert 8.07709 <= bound <= 11.0


@pytest.mark.slow
def test_least_torque_bound_covers_the_simulated_peak_on_another_case() -> None:
    spec = _other_case(limits={"wheel_torque": F(20)})
    r = lmi.analyse(spec)
    assert r.status is Status.CERTIFIED
    bound = r.record["certified_peak_wheel_torque"][0]
    sim = simulation.analyse(spec)
    peak = max(sim.record["peak_wheel_torque"])
    assert 5.0 <= peak <= bound <= 20


def test_the_feedforward_bound_is_kept_for_the_same_robot_and_reference_only(
    monkeypatch: Any,
) -> None:
    """One check asks three times for the same spec's bound: one search, the same value.

    A different reference (or a copy of the same values) is searched again, so a kept value
    never answers for another case.  The kept value is checked against the tangent circle's
    exact ‖ff_xy‖ = ρw²|a − d1| (D q̈_d and a φ̇*(ẏ_d, −ẋ_d) are both radial, φ̇* = w), which a
    circle's bound now is.
    """
    import omnicert.proofs.torque_bound as tb

    calls: list[Any] = []
    search = tb._feedforward_sup

    def counted(spec: Any) -> tuple[Fraction, Fraction]:
        calls.append(spec)
        return search(spec)

    monkeypatch.setattr(tb, "_feedforward_sup", counted)
    monkeypatch.setattr(tb, "_LAST_FEEDFORWARD", None)
    circle = make_spec()
    faster = make_spec(trajectory={"angular_rate": 1.5})
    first = tb.feedforward_sup(circle)
    assert tb.feedforward_sup(circle) == first and len(calls) == 1
    other = tb.feedforward_sup(faster)
    assert len(calls) == 2 and other != first
    assert tb.feedforward_sup(circle) == first and len(calls) == 3  # the last one was `faster`
    assert tb.feedforward_sup(make_spec()) == first and len(calls) == 4  # equal, not the same
    ref, robot = circle.trajectory, circle.robot
    exact = ref.radius * ref.angular_rate**2 * abs(robot.a - robot.d1)
    assert first == (exact, 0)
    assert float(exact) == pytest.approx(1.1975, rel=1e-12)  # 0.5 · 0.5² · M_p, as a = d1 − M_p


def _sampled_feedforward(spec: Any, n: int = 2001) -> tuple[float, float]:
    """max over n times of one period of ‖(D q̈_d + C(q̇_d)q̇_d)_xy‖ and |d3 φ̈_d|, in floats.

    From the reference's float sampler and the model's constants (paper-errata's (29)), not from
    the closed form or the branch and bound.
    """
    ref, robot = spec.trajectory, spec.robot
    s = ref.sample(np.linspace(0.0, float(ref.period), n))
    d1, d3, a = float(robot.d1), float(robot.d3), float(robot.a)
    v, acc = s.velocity, s.acceleration
    fx = d1 * acc[:, 0] + a * v[:, 2] * v[:, 1]
    fy = d1 * acc[:, 1] - a * v[:, 2] * v[:, 0]
    return float(np.max(np.hypot(fx, fy))), float(np.max(np.abs(d3 * acc[:, 2])))


@settings(max_examples=12, deadline=None)
@given(
    radius=st.fractions(F(1, 20), F(3)).map(lambda q: q.limit_denominator(1000)),
    rate=st.fractions(F(1, 20), F(5)).map(lambda q: q.limit_denominator(1000)),
    clockwise=st.booleans(),
    heading=st.one_of(
        st.just("tangent"), st.fractions(-3, 3).map(lambda q: q.limit_denominator(100))
    ),
    mass=st.fractions(F(2), F(40)).map(lambda q: q.limit_denominator(100)),
)
def test_a_circles_feedforward_bound_is_its_supremum(
    radius: Fraction, rate: Fraction, clockwise: bool, heading: Any, mass: Fraction
) -> None:
    """On any circle the bound is the supremum itself: the sampled maximum of the feed-forward
    (a float evaluation of the reference) reaches it, and the rigorous branch and bound that the
    other shapes use is never below it (both bound the same supremum from above)."""
    import omnicert.proofs.torque_bound as tb

    spec = make_spec(
        robot={"mass": mass},
        trajectory={
            "angular_rate": -rate if clockwise else rate,
            "radius": radius,
            "heading": heading,
        },
    )
    xy, z = tb._feedforward_sup(spec)
    assert z == 0
    sampled_xy, sampled_z = _sampled_feedforward(spec)
    assert sampled_z == pytest.approx(0.0, abs=1e-9 * float(xy) + 1e-12)
    # The norm is constant, so every sample is the supremum, up to float rounding of the terms.
    assert sampled_xy == pytest.approx(float(xy), rel=1e-9)
    search_xy, search_z = tb._feedforward_search(spec)
    assert search_xy >= xy and search_z >= z
