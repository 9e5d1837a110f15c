"""Speed margins carry every declared requirement (omnicert.analyses.margins).

The truths here do not come from the code under test: the open-loop torque of law (29) is
sampled from the model (B⁻¹(φ*)[D q̈* + C(q̇*)q̇*], omnicert.core.model) along the scaled reference,
and the hand cases have closed forms.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from flint import fmpq_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.analyses import margins
from omnicert.analyses.records import SPEED_GRID, speed_factor
from omnicert.core.model import input_matrix_inverse
from omnicert.core.spec import Spec
from omnicert.input.load import load_spec, spec_from_document
from omnicert.proofs.torque_bound import certified_torque_bound

ROOT = Path(__file__).resolve().parents[2]
LEMNISCATE_TORQUE = ROOT / "certificates" / "lemniscate-torque" / "gains.yaml"
PAPER = ROOT / "certificates" / "paper-table1" / "gains.yaml"


def sampled_feedforward_peak(spec: Spec, factor: float, points: int = 4096) -> float:
    """max |τ*_i| over t and i on the reference run ``factor`` times faster [N m], sampled."""
    ref = spec.trajectory.scaled(Fraction(factor).limit_denominator(1 << 30))
    period = ref.period if ref.period is not None else 10.0
    t = np.linspace(0.0, period, points, endpoint=False)
    s = ref.sample(t)
    robot = spec.robot
    d1, d3, a = float(robot.d1), float(robot.d3), float(robot.a)
    v, acc = s.velocity, s.acceleration
    # D q̈* + C(q̇*)q̇* with C(q̇)q̇ = a φ̇ (ẏ, −ẋ, 0) (paper eq. 4, corrected C).
    force = np.stack(
        [
            d1 * acc[:, 0] + a * v[:, 2] * v[:, 1],
            d1 * acc[:, 1] - a * v[:, 2] * v[:, 0],
            d3 * acc[:, 2],
        ],
        axis=1,
    )
    tau = np.einsum("nij,nj->ni", input_matrix_inverse(robot, s.pose[:, 2]), force)
    return float(np.abs(tau).max())


def _document(kind: str, size: float, rate: float, heading: str | float, mass: float) -> dict:
    traj: dict = {"type": kind, "angular_rate": f"{rate:.4g}", "heading": heading}
    traj["radius" if kind == "circle" else "size"] = f"{size:.4g}"
    return {
        "name": "margin-case",
        "robot": {
            "mass": f"{mass:.4g}",
            "yaw_inertia": "0.17",
            "wheel_inertia": "0.52",
            "wheel_radius": "0.03812",
            "wheel_distance": "0.1877",
        },
        "gains": {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]},
        "trajectory": traj,
        "limits": {"wheel_torque": "20"},
    }


# -------------------------------------------------------------------------------------------
# The rate and the grid
# -------------------------------------------------------------------------------------------


@given(st.fractions(min_value=0, max_value=50, max_denominator=10**6))
def test_required_rate_is_a_dyadic_at_or_above_the_requirement(need: Fraction) -> None:
    doc = _document("circle", 0.5, 0.5, "tangent", 9.58)
    doc["requirements"] = {"min_decay_rate": str(need)}
    doc.pop("limits")
    spec = spec_from_document(doc)
    alpha = margins.required_rate(spec)
    q = Fraction(alpha)
    assert q >= need and q >= Fraction(margins.RATE_FLOOR)
    assert q.denominator <= 1 << 40  # a dyadic the proofs' dyadic floor leaves unchanged
    assert q - max(need, Fraction(margins.RATE_FLOOR)) < Fraction(1, 1 << 40)


def test_grid_cap_is_the_largest_grid_factor_that_fits() -> None:
    for bound in (1.0, 1.3, 3.7, 42.0, 99.99, 150.0):
        expected = max((i for i in range(SPEED_GRID + 1) if speed_factor(i) <= bound), default=-1)
        for estimate in (bound, bound * 1.01, bound * 0.99, 1.0):
            got = margins.grid_cap(lambda k, b=bound: k <= b, estimate)
            # From an estimate below the truth the placement may stop short of it, never above.
            assert got <= expected
            if estimate >= bound:
                assert got == expected, (bound, estimate)


def test_grid_cap_says_minus_one_when_the_declared_speed_does_not_fit() -> None:
    assert margins.grid_cap(lambda k: False, 3.0) == -1


# -------------------------------------------------------------------------------------------
# The torque requirement
# -------------------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(
    kind=st.sampled_from(["circle", "lemniscate"]),
    size=st.floats(0.1, 2.0),
    rate=st.floats(0.1, 2.0),
    heading=st.sampled_from(["tangent", 0.3]),
    mass=st.floats(3.0, 30.0),
)
def test_no_factor_below_the_feedforward_cap_exceeds_the_limit(
    kind: str, size: float, rate: float, heading: str | float, mass: float
) -> None:
    # The property of docs/verdicts.md#speed-margin: a margin's factors never reach one where
    # the torque on the reference itself exceeds the limit.  The cap is where every margin
    # search ends; the sampled open-loop torque there is within the limit, and one grid step
    # above it the certified feed-forward bound is not.
    spec = spec_from_document(_document(kind, size, rate, heading, mass))
    cap = margins.feedforward_cap(spec)
    limit = float(spec.limits.wheel_torque)
    if cap >= 0:
        assert sampled_feedforward_peak(spec, float(speed_factor(cap))) <= limit
    if cap < SPEED_GRID:
        above = speed_factor(cap + 1)
        assert certified_torque_bound(spec, IDENTITY, Fraction(0), above) > limit


IDENTITY = fmpq_mat([[int(i == j) for j in range(6)] for i in range(6)])


def test_torque_cap_over_a_region_is_where_k2_f_plus_g_reaches_the_limit() -> None:
    # Over a region the bound is k²·F + G with G the feedback's (independent of k): the cap is
    # the largest grid factor with the exact bound within the limit.
    spec = spec_from_document(_document("circle", 0.5, 1.0, "tangent", 9.58))
    P = fmpq_mat([[1000 * int(i == j) for j in range(6)] for i in range(6)])
    level = Fraction(1, 1000)
    i = margins.torque_cap(spec, [P], level)
    limit = spec.limits.wheel_torque
    assert 0 <= i < SPEED_GRID
    assert certified_torque_bound(spec, P, level, speed_factor(i)) <= limit
    assert certified_torque_bound(spec, P, level, speed_factor(i + 1)) > limit


# -------------------------------------------------------------------------------------------
# The initial error at k
# -------------------------------------------------------------------------------------------


def test_initial_error_cap_by_hand_on_the_paper_circle() -> None:
    # P = I: e0(k)ᵀe0(k) = ‖e_pose‖² + ‖q̇(0) − k q̇*(0)‖² ≤ c; the paper's robot starts at rest,
    # so the second term is k²‖q̇*(0)‖² with ‖q̇*(0)‖² = ρ²w² + w² (tangent heading, yaw rate w).
    spec = load_spec(PAPER)
    e = spec.initial_error(1.0)
    assert e is not None
    pose2 = float(e[:3] @ e[:3])
    speed2 = 0.25**2 + 0.5**2
    k_max = 3.0
    level = Fraction(pose2 + k_max**2 * speed2).limit_denominator(1 << 40)
    expected = max(
        i for i in range(SPEED_GRID + 1) if pose2 + float(speed_factor(i)) ** 2 * speed2 <= level
    )
    got = margins.initial_error_cap(spec, IDENTITY, level)
    assert got in (expected, expected - 1)  # the ball enclosure may cost the last step
    assert float(speed_factor(got)) <= k_max


# -------------------------------------------------------------------------------------------
# The committed example of the bug: certificates/lemniscate-torque
# -------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lemniscate_torque_lmi() -> dict:
    from omnicert.pipeline import check

    return check(load_spec(LEMNISCATE_TORQUE), {"lmi"}).to_dict()["analyses"]["lmi"]


@pytest.mark.slow
def test_lemniscate_torque_margin_holds_its_torque_bound_at_every_covered_factor(
    lemniscate_torque_lmi: dict,
) -> None:
    spec = load_spec(LEMNISCATE_TORQUE)
    rec = lemniscate_torque_lmi
    K = rec["speed_margin"]
    at = rec["speed_margin_at"]
    assert rec["status"] == "certified" and not rec["speed_margin_capped"]
    assert at["factors"] == [1.0, K] and at["torque_limit"] == 20.0
    assert at["torque_bound"] <= 20.0
    # Independent truth at sampled factors of [1, K]: the torque on the reference itself.
    for u in (0.0, 0.25, 0.5, 0.75, 1.0):
        k = 1.0 + u * (K - 1.0)
        assert sampled_feedforward_peak(spec, k) <= at["torque_bound"] + 1e-9
    # Derived, not guessed: no claim is local here (no initial state), so its bound is the
    # feed-forward's, K²·F; F is within 10 % of the sampled peak (the bound is uniform in the
    # heading), and K is the largest grid factor whose K²·F is within 20 N m.
    peak = sampled_feedforward_peak(spec, 1.0)
    F = at["torque_bound"] / K**2
    assert peak <= F <= 1.1 * peak
    expected = max(i for i in range(SPEED_GRID + 1) if float(speed_factor(i)) ** 2 * F <= 20.0)
    assert math.isclose(K, float(speed_factor(expected)), rel_tol=1e-12)
    # And the truth: above √(20/peak) the reference itself needs more than 20 N m.
    assert math.sqrt(20.0 / peak) >= K
    assert 0.95 * math.sqrt(20.0 / peak) <= K
