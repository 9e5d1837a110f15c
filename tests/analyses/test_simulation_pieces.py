"""The fast simulation paths (issue 16) against independent slow references.

The simulation integrates model (4) in error coordinates, restarted at a waypoint spline's
knots; the linearised window's transition matrix is built from Magnus steps.  Each is compared
with an independent reference computed here: the robot in its own coordinates (q, q̇), with the
law (29) typed in by hand, the reference spline built with scipy's ``CubicSpline`` as the
waypoint rule of docs/input.md#trajectory-waypoints says (not-a-knot, rest after the last
row), integrated by ``solve_ivp`` at rtol 1e-12 and restarted at every knot (so that no step
straddles a kink of the spline).

Small versions of the benchmarked cases (bench/bench_simulation.py), for CI: a 200-row waypoint
file over 10 s that ends at rest, the same path stopping dead (a velocity jump), and the Table 1
circle at 8 rad/s, whose Floquet multipliers are close to 1.

Tolerances: the run's rtol 1e-9 on the error coordinates bounds each step's error by about
1e-9·‖e‖ + 1e-11; over a few thousand steps of a contracting system the global error of e stays
below ~1e-8 (measured: 4e-9 on the 2 000-row case), hence ``abs=1e-7`` on e and on the final
error, rel 1e-7 on the ISEs (integrals of e², relative error twice that of e over the part
that matters), and rel 1e-7 on the peak torque (a maximum of a smooth function refined to
1e-10 s; the torque is Lipschitz in e with constant ‖B⁻¹‖·‖(I + K1, R + K2)‖ ≈ 10⁴, so
1e-8 on e moves it by ~1e-4 N m only at the start, where e is exact).
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from omnicert.analyses.linearised import linearised_rate
from omnicert.analyses.records import Status
from omnicert.analyses.simulation import Comparison, analyse
from omnicert.analyses.simulation import analysis as simulation_analysis
from omnicert.input.load import load_spec
from support import make_spec, rate_context

M_P, I_P, I_R, R_W, L_W = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_HAND = 3 * I_R / (2 * R_W**2)
D_DIAG = np.array([M_P + A_HAND, M_P + A_HAND, I_P + 3 * I_R * L_W**2 / R_W**2])
KP_29 = np.eye(3) + np.diag([200.0, 200, 200])  # I + K1
KD_29 = np.diag([200.0, 200, 30]) + np.diag([200.0, 200, 100])  # R + K2
Q0 = np.array([0.0, 0.0, 1.5])

ROBOT_GAINS = (
    "robot: {mass: 9.58, yaw_inertia: 0.17, wheel_inertia: 0.52, wheel_radius: 0.03812,"
    " wheel_distance: 0.1877}\n"
    "gains: {K1: [200, 200, 200], K2: [200, 200, 100], R: [200, 200, 30]}\n"
)
INITIAL = "initial_state: {pose: [0, 0, 1.5], velocity: [0, 0, 0]}\n"


def b_hand(phi):
    """B(φ) of eq. (4) at δ = 30°, typed in."""
    d = math.radians(30.0)
    return (1.0 / R_W) * np.array(
        [
            [-math.sin(d + phi), -math.sin(d - phi), math.cos(phi)],
            [math.cos(d + phi), -math.cos(d - phi), math.sin(phi)],
            [L_W, L_W, L_W],
        ]
    )


def smooth_angle(t, span, w=0.5, stop_at_rest=True):
    """θ(t): θ̇ = w·s(t) with s rising 0 → 1 over the first tenth of the span (quintic), then,
    if ``stop_at_rest``, falling back to 0 by 0.9·span; θ held afterwards.  By quadrature."""
    ramp = 0.1 * span
    if stop_at_rest:
        t = min(t, 0.9 * span)  # the same value on every row after the stop

    def rate(u):
        def smooth(x):
            x = min(1.0, max(0.0, x))
            return x**3 * (10 - 15 * x + 6 * x * x)

        up = smooth(u / ramp)
        if stop_at_rest:
            up -= smooth((u - (0.9 * span - ramp)) / ramp)
        return w * up

    # Gauss-Legendre on 64 pieces: the integrand is a polynomial on each ramp, to ~1e-15.
    x, wts = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0.0, t, 65)
    total = 0.0
    for a, b in itertools.pairwise(edges):
        total += (
            0.5
            * (b - a)
            * sum(
                wi * rate(0.5 * (b - a) * xi + 0.5 * (a + b)) for xi, wi in zip(x, wts, strict=True)
            )
        )
    return total


def waypoint_case(tmp_path, rows=200, span=10.0, stop_at_rest=True):
    times = np.linspace(0.0, span, rows)
    theta = np.array([smooth_angle(t, span, stop_at_rest=stop_at_rest) for t in times])
    table = np.c_[times, 0.5 * np.cos(theta), 0.5 * np.sin(theta), theta + math.pi / 2]
    (tmp_path / "path.csv").write_text(
        "t,x,y,phi\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in table)
    )
    (tmp_path / "gains.yaml").write_text(
        ROBOT_GAINS + "trajectory: {type: waypoints, file: path.csv}\n" + INITIAL
    )
    return load_spec(tmp_path / "gains.yaml"), table


def spline_reference(table):
    """x_d(t), ẋ_d, ẍ_d by scipy: not-a-knot, still after the end.

    The waypoint rule of docs/input.md#trajectory-waypoints.
    """
    splines = [CubicSpline(table[:, 0], table[:, k], bc_type="not-a-knot") for k in (1, 2, 3)]
    t_end = table[-1, 0]

    def ref(t):
        tl = min(t, t_end)
        moving = t <= t_end
        pose = np.array([sp(tl) for sp in splines])
        vel = np.array([sp(tl, 1) if moving else 0.0 for sp in splines])
        acc = np.array([sp(tl, 2) if moving else 0.0 for sp in splines])
        return pose, vel, acc

    return ref, list(table[:, 0])


def circle_reference(w, rho=0.5):
    def ref(t):
        th = w * t
        c, s = math.cos(th), math.sin(th)
        return (
            np.array([rho * c, rho * s, th + math.pi / 2]),
            np.array([-rho * w * s, rho * w * c, w]),
            np.array([-rho * w * w * c, -rho * w * w * s, 0.0]),
        )

    return ref


def force_29(q, qd, pose, vel, acc):
    """B(φ)τ of law (29): D q̈_d + C(q̇_d)q̇_d − (I + K1)e1 − (R + K2)e2, C(v)v = a v3 (v2, −v1, 0)."""
    cv = A_HAND * vel[2] * np.array([vel[1], -vel[0], 0.0])
    return D_DIAG * acc + cv - KP_29 @ (q - pose) - KD_29 @ (qd - vel)


def reference_run(ref, knots, horizon):
    """The robot in (q, q̇) by solve_ivp (DOP853, rtol 1e-12), restarted at every knot."""

    def rhs(t, y):
        q, qd = y[:3], y[3:6]
        pose, vel, acc = ref(t)
        f = force_29(q, qd, pose, vel, acc)
        cq = A_HAND * qd[2] * np.array([qd[1], -qd[0], 0.0])
        e1 = q - pose
        return np.concatenate([qd, (f - cq) / D_DIAG, [e1[0] ** 2 + e1[1] ** 2, e1[2] ** 2]])

    _pose0, _, _ = ref(0.0)
    y = np.concatenate([Q0, np.zeros(3), [0.0, 0.0]])
    edges = [0.0] + [k for k in knots if 0.0 < k < horizon] + [horizon]
    pieces = []
    for a, b in itertools.pairwise(edges):
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        assert sol.status == 0
        pieces.append((a, b, sol.sol))
        y = sol.y[:, -1]

    def state(t):
        for _a, b, f in pieces:
            if t <= b:
                return f(t)
        return pieces[-1][2](t)

    def errors(t):
        s = state(t)
        pose, vel, _ = ref(t)
        return np.concatenate([s[:3] - pose, s[3:6] - vel])

    def torque(t):
        s = state(t)
        pose, vel, acc = ref(t)
        return np.linalg.solve(b_hand(s[2]), force_29(s[:3], s[3:6], pose, vel, acc))

    return errors, torque, y


def compare(result, ref, knots, samples=400):
    rec = result.record
    horizon = rec["horizon"]
    errors, torque, y_end = reference_run(ref, knots, horizon)
    e_end = errors(horizon)
    assert rec["final_error"] == pytest.approx(float(np.linalg.norm(e_end)), abs=1e-7)
    assert rec["ise_position"] == pytest.approx(y_end[6], rel=1e-7)
    assert rec["ise_heading"] == pytest.approx(y_end[7], rel=1e-7)
    t = np.asarray(result.data["t"])
    idx = np.linspace(0, t.size - 1, samples).astype(int)
    e_ref = np.array([errors(float(t[i])) for i in idx])
    e_run = np.c_[result.data["e1"], result.data["e2"]][idx]
    np.testing.assert_allclose(e_run, e_ref, atol=1e-7)
    # The peak: the reference's |τ| on the run's time series and at the reported peak time
    # (the run refines it between samples; it must be the larger, and no sample above it).
    tau_ref = np.abs(np.array([torque(float(t[i])) for i in idx]))
    peak = max(rec["peak_wheel_torque"])
    at_peak = np.abs(torque(rec["peak_time"]))
    assert peak == pytest.approx(float(at_peak.max()), rel=1e-7)
    assert tau_ref.max() <= peak * (1 + 1e-7)


@pytest.fixture(scope="module")
def tmp_module(tmp_path_factory):
    return tmp_path_factory.mktemp("pieces")


def test_waypoints_ending_at_rest_match_the_per_knot_reference(tmp_module):
    folder = tmp_module / "rest"
    folder.mkdir()
    spec, table = waypoint_case(folder)
    assert spec.trajectory.velocity_jump() is None
    # A large rate keeps the horizon short: the rest state's standstill rate is ≈ 0.366 1/s.
    result = analyse(spec, rate_context(0.5))
    assert result.status is Status.CORROBORATES and result.record["converged"] is True
    ref, knots = spline_reference(table)
    compare(result, ref, knots)


def test_waypoints_stopping_dead_rebase_the_error_at_the_jump(tmp_module, monkeypatch):
    # The path still turns at 0.5 rad/s at its last row: x2* jumps to 0 there, and so must e2
    # (the robot's q̇ is continuous); the peak torque comes just after the jump.
    folder = tmp_module / "jump"
    folder.mkdir()
    spec, table = waypoint_case(folder, stop_at_rest=False)
    jump = spec.trajectory.velocity_jump()
    assert jump is not None and jump[1] == pytest.approx(math.hypot(0.25, 0.5), rel=1e-3)
    # The computed-torque comparison (tests/analyses/test_simulation.py) needs a dozen runs
    # here: skipped, it does not touch the passive run's metrics compared below.
    monkeypatch.setattr(
        simulation_analysis,
        "compare_computed_torque",
        lambda *a, **k: Comparison(None, None, None, 0, "skipped"),
    )
    result = analyse(spec, rate_context(0.5))
    ref, knots = spline_reference(table)
    # compare() samples e after the jump too, where e2 has jumped by x2*(10 s⁻).
    compare(result, ref, knots)


def test_fast_circle_matches_the_reference_and_runs_in_few_steps():
    # Table 1 gains on the circle at 8 rad/s: Floquet rate ≈ 0.0042 1/s (slow), so the check's
    # horizon is the 300 s cap; here a rate of 0.2 in the context keeps it at 39 s for CI.
    spec = make_spec(
        trajectory={
            "type": "circle",
            "radius": Fraction(1, 2),
            "angular_rate": Fraction(8),
            "heading": "tangent",
        }
    )
    result = analyse(spec, rate_context(0.2))
    assert result.record["horizon"] == pytest.approx(2 * math.log(50) / 0.2)
    assert result.status is Status.CORROBORATES
    compare(result, circle_reference(8.0), [])


def test_magnus_window_matches_a_per_knot_dop853_transition_matrix(tmp_module):
    folder = tmp_module / "magnus"
    folder.mkdir()
    spec, table = waypoint_case(folder, rows=120, span=6.0)
    lr = linearised_rate(spec.robot, spec.gains, spec.trajectory)
    assert lr.method == "transition_matrix" and lr.window == (0.0, 6.0)
    _, knots = spline_reference(table)
    splines = [CubicSpline(table[:, 0], table[:, k], bc_type="not-a-knot") for k in (1, 2, 3)]

    def a_of(t):
        v = np.array([sp(t, 1) for sp in splines])
        # Linearised error dynamics (paper-errata page): ë1 = D⁻¹(−(I + K1)e1 − (R + K2 −
        # a G(v))e2), G(s) = [[0, −s3, −s2], [s3, 0, s1], [0, 0, 0]].
        g = np.array([[0.0, -v[2], -v[1]], [v[2], 0.0, v[0]], [0.0, 0.0, 0.0]])
        lower = np.hstack([-KP_29, -(KD_29 - A_HAND * g)]) / D_DIAG[:, None]
        return np.vstack([np.hstack([np.zeros((3, 3)), np.eye(3)]), lower])

    pieces = np.linspace(0.0, 6.0, 65)
    edges = sorted(set(knots) | set(pieces.tolist()))
    phi, norms = np.eye(6), [1.0]
    for a, b in itertools.pairwise(edges):
        sol = solve_ivp(
            lambda t, y: (a_of(t) @ y.reshape(6, 6)).ravel(),
            (a, b),
            phi.ravel(),
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
        )
        phi = sol.y[:, -1].reshape(6, 6)
        if np.isclose(pieces, b, rtol=0, atol=1e-12).any():
            norms.append(np.linalg.norm(phi, 2))
    assert len(norms) == 65
    assert lr.transient_gain == pytest.approx(max(norms), rel=1e-9)
    assert lr.window_rate == pytest.approx(-math.log(norms[-1]) / 6.0, rel=1e-9)
