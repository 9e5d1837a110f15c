"""Reference trajectories: samples against hand formulas, sup norms, rigorous bounds, splines.

Independent references: the shapes' formulas of docs/input.md#trajectory, finite
differences, dense sampling, and the fact that a not-a-knot cubic spline reproduces any cubic
polynomial exactly.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from omnicert.core.trajectory import (
    Circle,
    Lemniscate,
    Line,
    TimeScaled,
    Waypoints,
    planar_velocity_polygon,
)
from omnicert.input.load import load_spec

F = Fraction


def circle(rho="0.5", w="0.5", heading="tangent", phase="0", center=("0", "0")):
    h = heading if heading == "tangent" else F(heading)
    return Circle(
        radius=F(rho),
        angular_rate=F(w),
        center=(F(center[0]), F(center[1])),
        phase=F(phase),
        heading=h,
    )


def lemniscate(size="1", w="0.7", heading="tangent", center=("0", "0")):
    h = heading if heading == "tangent" else F(heading)
    return Lemniscate(
        size=F(size), angular_rate=F(w), center=(F(center[0]), F(center[1])), heading=h
    )


def dense(ref, periods=1.0, n=20001):
    span = (ref.period or 10.0) * periods
    t = ref.start_time + np.linspace(0.0, span, n)
    return t, ref.sample(t)


def assert_derivatives_consistent(ref, t, h=1e-5):
    """Central differences of pose → velocity and of velocity → acceleration (O(h²) error)."""
    s = ref.sample(t)
    up, down = ref.sample(t + h), ref.sample(t - h)
    dv = (up.pose - down.pose) / (2 * h)
    da = (up.velocity - down.velocity) / (2 * h)
    scale_v = 1 + np.abs(s.velocity).max()
    scale_a = 1 + np.abs(s.acceleration).max()
    np.testing.assert_allclose(dv, s.velocity, atol=1e-6 * scale_v * (1 + scale_a))
    np.testing.assert_allclose(da, s.acceleration, atol=1e-5 * scale_a * (1 + scale_a))


# ---- circle -------------------------------------------------------------------------------------


def test_circle_samples_match_the_formula():
    ref = circle(rho="0.5", w="0.5", phase="0.3", center=("1", "-2"))
    t = np.array([0.0, 1.0, 2.5])
    s = ref.sample(t)
    u = 0.3 + 0.5 * t
    np.testing.assert_allclose(s.pose[:, 0], 1 + 0.5 * np.cos(u), rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.pose[:, 1], -2 + 0.5 * np.sin(u), rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.pose[:, 2], u + math.pi / 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.velocity[:, 0], -0.25 * np.sin(u), atol=1e-15)
    np.testing.assert_allclose(s.velocity[:, 1], 0.25 * np.cos(u), atol=1e-15)
    np.testing.assert_allclose(s.velocity[:, 2], 0.5, atol=0)
    np.testing.assert_allclose(
        s.acceleration[:, :2], -0.125 * np.c_[np.cos(u), np.sin(u)], atol=1e-15
    )
    assert ref.period == pytest.approx(4 * math.pi, rel=1e-15)


def test_paper_circle_starts_where_the_paper_says():
    # Section 4: x1d(0) = (0.5, 0, π/2) on the circle of radius 0.5 centred at the origin.
    s = circle().sample(np.array([0.0]))
    np.testing.assert_allclose(s.pose[0], [0.5, 0.0, math.pi / 2], atol=1e-15)


@pytest.mark.parametrize("w", ["0.5", "-0.5", "3"])
def test_tangent_heading_is_the_angle_of_the_velocity(w):
    ref = circle(w=w)
    t, s = dense(ref, periods=2.0, n=2001)
    angle = np.arctan2(s.velocity[:, 1], s.velocity[:, 0])
    turns = (s.pose[:, 2] - angle) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    # Starts at the principal value (docs/input.md#heading-tangent): θ0 + sign(w)·π/2.
    assert s.pose[0, 2] == pytest.approx(math.copysign(math.pi / 2, float(w)), abs=1e-15)
    assert np.all(np.abs(np.diff(s.pose[:, 2])) < 2 * abs(float(w)) * (t[1] - t[0]))


@given(
    st.floats(min_value=0.01, max_value=5.0),
    st.floats(min_value=-5.0, max_value=5.0).filter(lambda w: abs(w) > 1e-3),
)
@settings(max_examples=30, deadline=None)
def test_circle_sup_norms_hand_formula(rho, w):
    # Tangent heading: ‖x2*‖ = √(ρ²w² + w²) = |w|√(ρ² + 1), constant in t; ρ* = ρ|w|.
    ref = Circle(radius=F(rho), angular_rate=F(w))
    assert ref.sup_speed_norm == pytest.approx(abs(w) * math.sqrt(rho**2 + 1), rel=1e-14)
    assert ref.sup_planar_speed == pytest.approx(rho * abs(w), rel=1e-14)
    assert ref.sup_yaw_rate == pytest.approx(abs(w), rel=1e-15)
    n, p, y = ref.sup_bounds()
    assert float(n) >= ref.sup_speed_norm * (1 - 1e-15)
    assert float(n) == pytest.approx(ref.sup_speed_norm, rel=1e-6)
    assert float(p) == pytest.approx(ref.sup_planar_speed, rel=1e-15)
    assert float(y) == pytest.approx(abs(w), rel=1e-15)


def test_circle_constant_heading_has_no_yaw_rate():
    ref = circle(rho="2", w="0.25", heading="0.1")
    _, s = dense(ref, n=101)
    np.testing.assert_array_equal(s.pose[:, 2], 0.1)
    np.testing.assert_array_equal(s.velocity[:, 2], 0.0)
    assert ref.sup_yaw_rate == 0.0
    assert ref.sup_speed_norm == pytest.approx(0.5, rel=1e-15)
    assert [float(x) for x in ref.sup_bounds()] == pytest.approx([0.5, 0.5, 0.0], rel=1e-12)


def test_circle_sup_norms_against_dense_sampling():
    ref = circle(rho="0.5", w="0.5")
    _, s = dense(ref)
    norms = np.linalg.norm(s.velocity, axis=1)
    assert norms.max() == pytest.approx(ref.sup_speed_norm, rel=1e-12)
    assert np.hypot(s.velocity[:, 0], s.velocity[:, 1]).max() == pytest.approx(0.25, rel=1e-12)
    # The paper's case: n* = 0.5·√1.25 = 0.559017
    # (docs/paper-errata.md#table-1: ‖x2*‖ = 1.118034·w).
    assert ref.sup_speed_norm == pytest.approx(1.118034 * 0.5, rel=1e-6)


def test_circle_derivatives_match_finite_differences():
    for ref in (circle(w="1.3", phase="0.4"), circle(w="-0.7", heading="2")):
        assert_derivatives_consistent(ref, np.linspace(0, 10, 37))


@pytest.mark.parametrize("normal", [(1, 0, 0), (0.3, -0.4, 1.0), (-2, 1, -0.5), (0, 0, 1)])
def test_circle_support_is_exact(normal):
    # sup_t nᵀx2* = ρ|w|·‖(n1, n2)‖ + n3·w (the planar velocity runs over a full circle).
    ref = circle(rho="0.5", w="0.8")
    n = [F(x) for x in normal]
    expected = 0.4 * math.hypot(normal[0], normal[1]) + normal[2] * 0.8
    up = float(ref.support_upper(n))
    assert up >= expected - 1e-15
    assert up == pytest.approx(expected, rel=1e-12, abs=1e-15)
    _, s = dense(ref)
    assert up >= float((s.velocity @ np.array(normal, dtype=float)).max()) - 1e-15


# ---- lemniscate ---------------------------------------------------------------------------------


def test_lemniscate_samples_match_the_formula():
    ref = lemniscate(size="1.5", w="0.7", center=("0.2", "0.1"), heading="0")
    t = np.array([0.0, 0.9, 4.0])
    s = ref.sample(t)
    u = 0.7 * t
    np.testing.assert_allclose(s.pose[:, 0], 0.2 + 1.5 * np.sin(u), atol=1e-15)
    np.testing.assert_allclose(s.pose[:, 1], 0.1 + 0.75 * np.sin(2 * u), atol=1e-15)
    np.testing.assert_allclose(s.velocity[:, 0], 1.05 * np.cos(u), atol=1e-15)
    np.testing.assert_allclose(s.velocity[:, 1], 1.05 * np.cos(2 * u), atol=1e-15)


@pytest.mark.parametrize("size,w", [("1", "0.7"), ("0.3", "-2"), ("2", "5")])
def test_lemniscate_planar_sup_is_sqrt2_A_w(size, w):
    ref = lemniscate(size=size, w=w)
    expected = math.sqrt(2) * float(size) * abs(float(w))
    assert ref.sup_planar_speed == pytest.approx(expected, rel=1e-14)
    _, s = dense(ref)
    assert np.hypot(s.velocity[:, 0], s.velocity[:, 1]).max() == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("w", ["0.7", "-1.3"])
def test_lemniscate_sup_norms_against_dense_sampling(w):
    ref = lemniscate(w=w)
    _, s = dense(ref, n=200001)
    assert ref.sup_speed_norm == pytest.approx(np.linalg.norm(s.velocity, axis=1).max(), rel=1e-8)
    assert ref.sup_yaw_rate == pytest.approx(np.abs(s.velocity[:, 2]).max(), rel=1e-8)
    # Closed-form values are the sup: never below the samples.
    assert ref.sup_speed_norm >= np.linalg.norm(s.velocity, axis=1).max() * (1 - 1e-14)
    assert ref.sup_yaw_rate >= np.abs(s.velocity[:, 2]).max() * (1 - 1e-14)


@pytest.mark.parametrize("w", ["0.7", "-1.3"])
def test_lemniscate_rigorous_sup_bounds(w):
    ref = lemniscate(w=w)
    bounds = [float(x) for x in ref.sup_bounds()]
    floats = [ref.sup_speed_norm, ref.sup_planar_speed, ref.sup_yaw_rate]
    for b, f in zip(bounds, floats, strict=True):
        assert b >= f
        assert b == pytest.approx(f, rel=1e-6)


@pytest.mark.parametrize("w", ["0.7", "-1.3", "4"])
def test_lemniscate_tangent_heading_is_continuous_and_follows_the_velocity(w):
    ref = lemniscate(w=w)
    t, s = dense(ref, periods=3.0, n=60001)
    phi = s.pose[:, 2]
    # No jumps: every step is at most sup|φ̇|·Δt (plus rounding).
    assert np.abs(np.diff(phi)).max() <= ref.sup_yaw_rate * (t[1] - t[0]) * 1.001
    # It is the angle of the velocity, modulo whole turns, and starts at the principal value.
    angle = np.arctan2(s.velocity[:, 1], s.velocity[:, 0])
    turns = (phi - angle) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    assert phi[0] == pytest.approx(angle[0], abs=1e-15)
    # A figure eight turns by zero net angle: the heading is periodic.
    assert phi[-1] == pytest.approx(phi[0], abs=1e-9)
    # φ̇ is the derivative of that angle (central differences, O(Δt²)).
    dphi = np.gradient(phi, t)
    np.testing.assert_allclose(
        dphi[1:-1], s.velocity[1:-1, 2], atol=1e-4 * (1 + ref.sup_yaw_rate**3)
    )


def test_lemniscate_derivatives_match_finite_differences():
    for ref in (lemniscate(w="0.7"), lemniscate(w="-1.1", size="0.4"), lemniscate(heading="1")):
        assert_derivatives_consistent(ref, np.linspace(0, 12, 53))


def test_lemniscate_support_upper_bounds_the_samples():
    ref = lemniscate(w="0.9")
    _, s = dense(ref)
    for normal in ((1, 0, 0), (1, 1, 0), (0.2, -1, 0.3), (0, 0, -1)):
        up = float(ref.support_upper([F(x) for x in normal]))
        sampled = float((s.velocity @ np.array(normal, dtype=float)).max())
        assert sampled <= up <= sampled * (1 + 1e-6) + 1e-9


# ---- line ---------------------------------------------------------------------------------------


def test_line_is_constant_velocity():
    ref = Line(start=(F(1), F(2)), velocity=(F(3), F(-4)), heading=F("0.25"))
    t = np.array([0.0, 2.0])
    s = ref.sample(t)
    np.testing.assert_allclose(s.pose, [[1, 2, 0.25], [7, -6, 0.25]])
    np.testing.assert_allclose(s.velocity, [[3, -4, 0], [3, -4, 0]])
    np.testing.assert_array_equal(s.acceleration, 0.0)
    assert ref.period is None
    assert ref.sup_speed_norm == ref.sup_planar_speed == 5.0
    assert ref.sup_yaw_rate == 0.0
    assert [float(x) for x in ref.sup_bounds()] == pytest.approx([5.0, 5.0, 0.0], rel=1e-15)
    assert ref.support_upper([F(1), F(1), F(7)]) == -1


# ---- waypoints ----------------------------------------------------------------------------------

CUBIC_TIMES = (0.0, 0.5, 1.7, 2.0, 3.2)


def cubic(t):
    """A cubic in each channel, which a not-a-knot spline reproduces exactly."""
    t = np.asarray(t, dtype=float)
    x = t**3 - 2 * t
    y = 0.5 * t**2 + 1
    phi = 0.1 * t**3 - 0.3 * t
    v = np.c_[3 * t**2 - 2, t, 0.3 * t**2 - 0.3]
    a = np.c_[6 * t, np.ones_like(t), 0.6 * t]
    return np.c_[x, y, phi], v, a


def write_waypoints(tmp_path, rows, periodic=False, name="path.csv"):
    (tmp_path / name).write_text(
        "t,x,y,phi\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)
    )
    text = (
        "robot: {mass: 9.58, yaw_inertia: 0.17, wheel_inertia: 0.52, wheel_radius: 0.03812,"
        " wheel_distance: 0.1877}\n"
        "gains: {K1: [200, 200, 200], K2: [200, 200, 100], R: [200, 200, 30]}\n"
        f"trajectory: {{type: waypoints, file: {name}, periodic: {str(periodic).lower()}}}\n"
    )
    path = tmp_path / "gains.yaml"
    path.write_text(text)
    return load_spec(path).trajectory


@pytest.fixture
def cubic_waypoints(tmp_path):
    pose, _, _ = cubic(CUBIC_TIMES)
    rows = [(t, *p) for t, p in zip(CUBIC_TIMES, pose, strict=True)]
    return write_waypoints(tmp_path, rows)


def test_waypoints_spline_reproduces_a_cubic(cubic_waypoints):
    ref = cubic_waypoints
    assert isinstance(ref, Waypoints)
    t = np.linspace(0.0, 3.2, 71)
    s = ref.sample(t)
    pose, v, a = cubic(t)
    np.testing.assert_allclose(s.pose, pose, atol=1e-12)
    np.testing.assert_allclose(s.velocity, v, atol=1e-11)
    np.testing.assert_allclose(s.acceleration, a, atol=1e-10)


def test_waypoints_pass_through_the_rows(tmp_path):
    rows = [(0, 0, 0, 0), (1, 1, 0.5, 0.2), (2.5, 1.5, 2, 0.1), (3, 0, 1, -0.4), (4, -1, 0, 0)]
    ref = write_waypoints(tmp_path, rows)
    s = ref.sample(np.array([r[0] for r in rows], dtype=float))
    np.testing.assert_allclose(s.pose, np.array(rows, dtype=float)[:, 1:], atol=1e-12)
    assert ref.period is None
    assert ref.start_time == 0.0


def test_waypoints_hold_still_after_the_last_row(cubic_waypoints):
    ref = cubic_waypoints
    s = ref.sample(np.array([3.2 + 1e-9, 4.0, 100.0]))
    np.testing.assert_array_equal(s.velocity, 0.0)
    np.testing.assert_array_equal(s.acceleration, 0.0)
    last, _, _ = cubic([3.2])
    np.testing.assert_allclose(s.pose, np.repeat(last, 3, axis=0), atol=1e-12)


def test_waypoints_rigorous_sup_bounds(cubic_waypoints):
    # Hand values: ẋ = 3t² − 2 peaks at t = 3.2 with 28.72; ẏ = t; φ̇ = 0.3t² − 0.3 → 2.772.
    ref = cubic_waypoints
    n, p, y = (float(x) for x in ref.sup_bounds())
    t = np.linspace(0, 3.2, 100001)
    _, v, _ = cubic(t)
    assert n >= np.linalg.norm(v, axis=1).max()
    assert p >= np.hypot(v[:, 0], v[:, 1]).max()
    assert y >= 2.772 - 1e-12
    # A rigorous bound, not a wild one: the boxes cost a little on the corners.
    assert n <= np.linalg.norm(v, axis=1).max() * 1.02
    assert y <= 2.772 * 1.02
    # The properties against the hand values at t = 3.2, where all three channels peak together
    # (each is increasing there), so the corner of the last box is attained and the bound is
    # exact up to the float rounding of the CSV rows (~1e-15 relative; 1e-12 leaves room).
    n_hand = math.sqrt(28.72**2 + 3.2**2 + 2.772**2)  # 29.0303700286…
    assert ref.sup_speed_norm == pytest.approx(n_hand, rel=1e-12)
    assert ref.sup_planar_speed == pytest.approx(math.hypot(28.72, 3.2), rel=1e-12)
    assert ref.sup_yaw_rate == pytest.approx(2.772, rel=1e-12)


def test_waypoints_support_upper_bounds_the_samples(cubic_waypoints):
    ref = cubic_waypoints
    t = np.linspace(0, 3.2, 50001)
    v = ref.sample(t).velocity
    for normal in ((1, 0, 0), (-1, 0, 0), (0.3, 0.7, -1), (0, -1, 0)):
        up = float(ref.support_upper([F(x) for x in normal]))
        sampled = max(float((v @ np.array(normal, dtype=float)).max()), 0.0)  # the rest state
        assert sampled <= up <= sampled + 1e-9 * (1 + abs(sampled))


def test_periodic_waypoints(tmp_path):
    period = 4.0
    ts = np.linspace(0.0, period, 9)
    rows = [
        (t, math.cos(2 * math.pi * t / period), math.sin(2 * math.pi * t / period), 0.0) for t in ts
    ]
    rows[-1] = (period, *rows[0][1:])  # the last row repeats the first exactly
    ref = write_waypoints(tmp_path, rows, periodic=True)
    assert ref.period == pytest.approx(period, rel=1e-15)
    t = np.linspace(0.0, period, 41)
    a, b = ref.sample(t), ref.sample(t + period)
    np.testing.assert_allclose(b.pose, a.pose, atol=1e-12)
    np.testing.assert_allclose(b.velocity, a.velocity, atol=1e-12)
    # Periodic boundary conditions: velocity and acceleration agree across the wrap.
    ends = ref.sample(np.array([0.0, period - 1e-12]))
    np.testing.assert_allclose(ends.velocity[0], ends.velocity[1], atol=1e-9)
    np.testing.assert_allclose(ends.acceleration[0], ends.acceleration[1], atol=1e-6)
    # It does not hold still: it keeps going round, close to the sampled unit circle.
    late = ref.sample(np.array([10.5]))
    speed = np.hypot(late.velocity[0, 0], late.velocity[0, 1])
    assert speed == pytest.approx(2 * math.pi / period, rel=0.02)
    s = ref.sample(np.array([r[0] for r in rows]))
    np.testing.assert_allclose(s.pose, np.array(rows)[:, 1:], atol=1e-12)


def test_waypoints_derivatives_match_finite_differences(tmp_path):
    rows = [(0, 0, 0, 0), (1, 1, 0.5, 0.2), (2.5, 1.5, 2, 0.1), (3, 0, 1, -0.4), (4, -1, 0, 0)]
    ref = write_waypoints(tmp_path, rows)
    # Inside the segments (the spline's third derivative jumps at the knots).
    t = np.array([0.3, 0.7, 1.6, 2.2, 2.8, 3.5])
    assert_derivatives_consistent(ref, t)


# ---- time scaling, boxes, polygons --------------------------------------------------------------


def test_time_scaling_is_a_faster_circle():
    k = F(3)
    base = circle(w="0.5")
    fast = base.scaled(k)
    assert isinstance(fast, TimeScaled)
    assert base.scaled(F(1)) is base
    same = circle(w="1.5")
    t = np.linspace(0, 5, 11)
    a, b = fast.sample(t), same.sample(t)
    np.testing.assert_allclose(a.pose, b.pose, atol=1e-14)
    np.testing.assert_allclose(a.velocity, b.velocity, atol=1e-14)
    np.testing.assert_allclose(a.acceleration, b.acceleration, atol=1e-14)
    assert fast.period == pytest.approx(same.period, rel=1e-15)
    assert fast.sup_speed_norm == pytest.approx(same.sup_speed_norm, rel=1e-15)
    assert [float(x) for x in fast.sup_bounds()] == pytest.approx(
        [float(x) for x in same.sup_bounds()], rel=1e-12
    )


@pytest.mark.parametrize(
    "ref", [circle(w="0.9"), lemniscate(w="0.6")], ids=["circle", "lemniscate"]
)
def test_velocity_box_contains_the_samples(ref):
    lo, hi = F(1), F(3, 2)
    box = ref.velocity_box(lo, hi)
    t = np.linspace(1.0, 1.5, 2001)
    s = ref.sample(t)
    v = s.velocity
    # Tightness: the default box is the mean-value form on 4 pieces of h = 1/8 s, so each side
    # overshoots the true range by at most (h/2)·sup|ẍ2*| on the piece; h·max|sampled ẍ2*|
    # allows a factor 2 for the interval overestimate of ẍ2*([t]).  A box of ±∞ (or the
    # whole-period range) fails this.
    h = 1 / 8
    for i in range(3):
        lo, hi = float(box[i][0]), float(box[i][1])
        assert lo <= v[:, i].min() + 1e-15
        assert hi >= v[:, i].max() - 1e-15
        slack = h * np.abs(s.acceleration[:, i]).max() + 1e-12
        assert lo >= v[:, i].min() - slack
        assert hi <= v[:, i].max() + slack


@pytest.mark.parametrize(
    "ref",
    [
        circle(w="0.9"),
        lemniscate(w="0.6"),
        Line(start=(F(0), F(0)), velocity=(F(1), F(2)), heading=F(0)),
    ],
    ids=["circle", "lemniscate", "line"],
)
def test_planar_velocity_polygon_contains_every_velocity(ref):
    directions = 64
    poly = np.array([[float(x), float(y)] for x, y in planar_velocity_polygon(ref, directions)])
    _, s = dense(ref, n=5001)
    v = s.velocity[:, :2]
    if len(poly) >= 3:
        # Every velocity lies inside the hull of the vertices (unit outward normals, so the
        # tolerance is a distance [m/s]).
        hull = ConvexHull(poly)
        dist = v @ hull.equations[:, :2].T + hull.equations[:, 2]
        assert dist.max() <= 1e-12
    else:
        # A constant velocity: the polygon collapses onto it.
        np.testing.assert_allclose(poly, v[:1].repeat(len(poly), axis=0), atol=1e-12)
    if isinstance(ref, Circle):
        rho = ref.sup_planar_speed
        radii = np.hypot(poly[:, 0], poly[:, 1])
        assert radii.min() >= rho * (1 - 1e-12)
        # Rational directions near (cos, sin) cost a hair beyond the exact 1/cos(π/N).
        assert radii.max() <= rho / math.cos(math.pi / directions) * (1 + 1e-5)


# ---- fast evaluation for integrators -------------------------------------------------------------


def test_waypoint_sample_and_sampler_are_scipys_spline(tmp_path):
    # Independent: scipy's not-a-knot CubicSpline through the same rows, still after the last row
    # (docs/input.md#trajectory-waypoints); sampled at random times, knots and the end itself.
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(7)
    times = np.cumsum(rng.uniform(0.05, 0.4, 40))
    table = np.c_[times, rng.normal(size=(40, 3))]
    ref = write_waypoints(tmp_path, [tuple(r) for r in table])
    splines = [CubicSpline(times, table[:, k], bc_type="not-a-knot") for k in (1, 2, 3)]
    t = np.concatenate([rng.uniform(times[0], times[-1] + 2, 500), times])
    moving = t <= times[-1]
    tl = np.minimum(t, times[-1])
    want = [
        np.stack([sp(tl, d) * (moving if d else 1) for sp in splines], axis=1) for d in (0, 1, 2)
    ]
    s = ref.sample(t)
    one = ref.sampler()
    for got, exp in zip((s.pose, s.velocity, s.acceleration), want, strict=True):
        np.testing.assert_allclose(got, exp, rtol=1e-12, atol=1e-12)
    for k, tk in enumerate(t):
        for got, exp in zip(one(float(tk)), want, strict=True):
            np.testing.assert_allclose(got, exp[k], rtol=1e-12, atol=1e-12)
    # Breakpoints: the knots inside the interval (the last row is where the spline stops).
    np.testing.assert_array_equal(ref.breakpoints(times[3], times[-1] + 1), times[4:])
    assert ref.breakpoints(times[-1], times[-1] + 5).size == 0


def test_samplers_agree_with_sample_for_every_shape(paper_spec, spec_variant):
    refs = [
        paper_spec.trajectory,
        paper_spec.trajectory.scaled(Fraction(3, 2)),
        spec_variant(
            trajectory={
                "type": "lemniscate",
                "size": Fraction("0.8"),
                "angular_rate": Fraction("0.7"),
                "heading": "tangent",
            }
        ).trajectory,
        spec_variant(
            trajectory={"type": "line", "start": [0, 0], "velocity": [1, 0], "heading": 0}
        ).trajectory,
    ]
    t = np.linspace(-1.0, 30.0, 97)
    for ref in refs:
        s, one = ref.sample(t), ref.sampler()
        for k, tk in enumerate(t):
            for got, exp in zip(one(float(tk)), (s.pose, s.velocity, s.acceleration), strict=True):
                np.testing.assert_allclose(got, exp[k], rtol=1e-13, atol=1e-13)
        assert ref.breakpoints(0.0, 30.0).size == 0


def test_waypoint_sup_bounds_are_the_exact_maximum_over_every_piece(tmp_path):
    # Independent brute force in Fractions: the exact range of each velocity quadratic of
    # scipy's spline on 16 pieces of every segment, squared and summed (the rule the bounds
    # state); the module does exact work only where floats cannot rule a piece out, and
    # must give the same rationals.  Ties (a constant yaw rate on many segments) included.
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(11)
    times = np.cumsum(rng.uniform(0.1, 0.3, 30))
    table = np.c_[times, rng.normal(size=(30, 2)), 0.7 * times]
    ref = write_waypoints(tmp_path, [tuple(r) for r in table])
    splines = [CubicSpline(times, table[:, k], bc_type="not-a-knot") for k in (1, 2, 3)]

    def qrange(c0, c1, c2, lo, hi):
        vals = [(c0 * s + c1) * s + c2 for s in (lo, hi)]
        if c0 != 0 and lo < -c1 / (2 * c0) < hi:
            s = -c1 / (2 * c0)
            vals.append((c0 * s + c1) * s + c2)
        return min(vals), max(vals)

    norm2 = planar2 = yaw = Fraction(0)
    for i in range(times.size - 1):
        h = Fraction(float(times[i + 1])) - Fraction(float(times[i]))
        polys = [
            tuple(Fraction(float(x)) * k for x, k in zip(sp.c[:3, i], (3, 2, 1), strict=True))
            for sp in splines
        ]
        for j in range(16):
            sq = []
            for ch, p in enumerate(polys):
                a, b = qrange(*p, h * j / 16, h * (j + 1) / 16)
                sq.append(max(a * a, b * b))
                if ch == 2:
                    yaw = max(yaw, abs(a), abs(b))
            norm2, planar2 = max(norm2, sum(sq)), max(planar2, sq[0] + sq[1])
    n, p, y = ref.sup_bounds()
    assert y == yaw
    assert n >= 0 and n * n >= norm2 and (n * (1 - Fraction(1, 10**25))) ** 2 < norm2
    assert p * p >= planar2 and (p * (1 - Fraction(1, 10**25))) ** 2 < planar2


@pytest.mark.parametrize("periodic", [False, True])
def test_waypoint_support_upper_is_the_exact_maximum_over_every_segment(tmp_path, periodic):
    # Independent brute force in Fractions over every segment of scipy's spline (the module
    # screens the segments with floats first and must give the same rational), in directions
    # that include exact ties (n = (0, 0, 1) on a constant yaw rate) and the rest state's 0.
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(5)
    times = np.cumsum(rng.uniform(0.1, 0.3, 40))
    table = np.c_[times, rng.normal(size=(40, 2)), 0.7 * times]
    if periodic:
        table[-1, 1:3] = table[0, 1:3]
        table[:, 3] = 0.0
    ref = write_waypoints(tmp_path, [tuple(r) for r in table], periodic=periodic)
    bc = "periodic" if periodic else "not-a-knot"
    splines = [CubicSpline(times, table[:, k], bc_type=bc) for k in (1, 2, 3)]

    def qmax(c0, c1, c2, h):
        vals = [c2, (c0 * h + c1) * h + c2]
        if c0 != 0 and 0 < -c1 / (2 * c0) < h:
            s = -c1 / (2 * c0)
            vals.append((c0 * s + c1) * s + c2)
        return max(vals)

    normals = [(1, 0, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    normals += [tuple(Fraction(int(k), 7) for k in rng.integers(-9, 10, 3)) for _ in range(6)]
    for normal in normals:
        n = [Fraction(c) for c in normal]
        best = None if periodic else Fraction(0)
        for i in range(times.size - 1):
            h = Fraction(float(times[i + 1])) - Fraction(float(times[i]))
            polys = [
                [Fraction(float(x)) * k for x, k in zip(sp.c[:3, i], (3, 2, 1), strict=True)]
                for sp in splines
            ]
            q = [sum(n[c] * polys[c][j] for c in range(3)) for j in range(3)]
            value = qmax(*q, h)
            best = value if best is None or value > best else best
        assert ref.support_upper(n) == best, normal
