"""LMI certificates: rates against the exact linearised truth, speed margins, regions,
soundness under tampering and solver failure (issue 3, "Must show")."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq

from omnicert.analyses import lmi
from omnicert.analyses.lmi import analysis as lmi_analysis
from omnicert.analyses.lmi.region import _region_of_local
from omnicert.analyses.lmi.search import _local_rate, _Search
from omnicert.analyses.records import Status
from omnicert.core.model import matrix_G
from omnicert.numeric import sdp as _sdp
from support import DROP, make_spec

# ---------------------------------------------------------------------------------------------
# Independent truth: on the Table 1 circle with tangent heading the linearised error dynamics
# are block-triangular with constant diagonal blocks (the planar velocity enters only the column
# coupling e23 into the xy rows; the yaw rate w enters the xy block as a constant gyroscopic
# term), so the exact decay rate is −max Re λ of the frozen matrix at any instant.  Computed here
# from the formulas of docs/paper-errata.md#error-dynamics with numpy, not with omnicert's
# error_dynamics.
# ---------------------------------------------------------------------------------------------

MP, IP, IPHI, R_WHEEL, L = 9.58, 0.17, 0.52, 0.03812, 0.1877
A_COEF = 3 * IPHI / (2 * R_WHEEL**2)
D = np.diag([MP + A_COEF, MP + A_COEF, IP + 3 * IPHI * L**2 / R_WHEEL**2])
K1 = np.diag([200.0, 200.0, 200.0])
K2 = np.diag([200.0, 200.0, 100.0])
RR = np.diag([200.0, 200.0, 30.0])


def true_rate(w: float, radius: float = 0.5) -> float:
    s = np.array([0.0, radius * w, w])  # x2* at t = 0 (any instant gives the same rate)
    Di = np.linalg.inv(D)
    A = np.block(
        [
            [np.zeros((3, 3)), np.eye(3)],
            [-Di @ (np.eye(3) + K1), -Di @ (RR + K2 - A_COEF * matrix_G(s))],
        ]
    )
    return float(-np.linalg.eigvals(A).real.max())


def test_truth_matches_issue_numbers() -> None:
    # The issue's rates (4-6 digits) from this independent computation.
    for w, rate in [(0.5, 0.20700), (1.0, 0.12035), (2.0, 0.050480)]:
        assert true_rate(w) == pytest.approx(rate, rel=1e-4)


def circle_spec(w: float, **changes: object) -> object:
    return make_spec(trajectory={"angular_rate": Fraction(str(w))}, initial_state=DROP, **changes)


@pytest.mark.parametrize("w", [0.5, 1.0, 2.0])
def test_local_rate_within_two_percent_below_truth(w: float) -> None:
    certified = lmi.local_decay_rate(circle_spec(w))  # type: ignore[arg-type]
    truth = true_rate(w)
    assert certified is not None
    assert certified <= truth
    assert certified >= 0.98 * truth


@pytest.fixture(scope="module")
def paper_lmi() -> object:
    return lmi.analyse(make_spec())


def test_paper_initial_state_certified_inside_region(paper_lmi: object) -> None:
    r = paper_lmi
    assert r.status is Status.CERTIFIED  # type: ignore[attr-defined]
    rec = r.record  # type: ignore[attr-defined]
    assert rec["initial_error_inside"] is True
    assert rec["verified"] == "exact"
    assert 0 < rec["decay_rate"] <= rec["local_decay_rate"] <= true_rate(0.5)
    # The region holds the initial error: e0ᵀPe0 ≤ c, recomputed here in floats.
    P = np.array(rec["lyapunov_matrix"])
    e0 = np.array([-0.5, 0.0, 1.5 - math.pi / 2, 0.0, -0.25, -0.5])
    assert e0 @ P @ e0 <= rec["region_level"] * (1 + 1e-9)
    # Ω lies inside |e23| ≤ b: c·(P⁻¹)₆₆ ≤ b².
    assert rec["region_level"] * np.linalg.inv(P)[5, 5] <= rec["e23_bound"] ** 2 * (1 + 1e-9)


def test_certified_torque_bound_covers_the_simulated_peak(paper_lmi: object) -> None:
    # The simulation from the same initial state stays in Ω, so a sound bound over Ω is at least
    # the simulated peak of 8.08 N m (issue 4).
    bound = paper_lmi.record["certified_peak_wheel_torque"]  # type: ignore[attr-defined]
    assert bound is not None and min(bound) >= 8.08


def test_speed_margin_against_true_limit() -> None:
    # True limit: the rate falls to 0.1 1/s at w = 1.18911 (issue 3), found here by bisection on
    # the independent truth.
    lo, hi = 1.0, 1.5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if true_rate(mid) >= 0.1 else (lo, mid)
    assert lo == pytest.approx(1.18911, rel=1e-5)
    r = lmi.analyse(circle_spec(1.0, requirements={"min_decay_rate": Fraction("0.1")}))  # type: ignore[arg-type]
    assert r.status is Status.CERTIFIED
    k = r.record["speed_margin"]
    assert 0.97 * lo <= k <= lo
    # With the paper's initial state declared, the margin must also keep e0 inside Ω: smaller.
    with_state = lmi.analyse(
        make_spec(
            trajectory={"angular_rate": Fraction(1)},
            requirements={"min_decay_rate": Fraction("0.1")},
        )
    )
    assert with_state.record["speed_margin"] < k


def test_rate_requirement_above_truth_is_never_certified() -> None:
    r = lmi.analyse(circle_spec(0.5, requirements={"min_decay_rate": Fraction("0.21")}))  # type: ignore[arg-type]
    assert r.status is Status.NOT_CERTIFIED
    assert r.record["speed_margin"] < 1


def test_disc_certificate_holds_at_sampled_points() -> None:
    # The disc pieces use the S-procedure; check the proved P at points on the velocity circle
    # with plain float eigenvalues: the decrease condition must hold everywhere on it.
    spec = circle_spec(1.0)
    search = _Search(spec, lmi.velocity_set(spec.trajectory))  # type: ignore[attr-defined]
    local = _local_rate(search, (Fraction(1),))
    assert not isinstance(local, str)
    cert = local[2]
    P, alpha = cert.P_float(), float(cert.alpha)
    from omnicert.core.error_dynamics import error_matrix

    th = np.linspace(0, 2 * np.pi, 721)
    s = np.stack([-0.5 * np.sin(th), 0.5 * np.cos(th), np.ones_like(th)], axis=1)
    for A in error_matrix(spec.robot, spec.gains, s):  # type: ignore[attr-defined]
        assert np.linalg.eigvalsh(A.T @ P + P @ A + 2 * alpha * P).max() < 0


def test_lemniscate_common_rate_is_a_fraction_of_floquet() -> None:
    # Issue 6: the common P reaches only about 0.043 1/s where the Floquet truth is 0.15328.
    spec = make_spec(
        trajectory={"type": "lemniscate", "size": Fraction("0.8"), "angular_rate": Fraction("0.7")},
        initial_state=DROP,
    )
    rate = lmi.local_decay_rate(spec)
    assert rate is not None
    assert rate <= 0.15328
    assert 0.03 <= rate <= 0.06


# ---------------------------------------------------------------------------------------------
# Solver failures are "not certified", never a crash and never a pass
# ---------------------------------------------------------------------------------------------


# cvxpy's texts (cvxpy/problems/problem.py, unpack_results), advice included: the wording
# solver failures had when the problems went through cvxpy, and the kind of chatter a solver's
# exception may carry.
_CVXPY_FAILED = (
    "Solver 'CLARABEL' failed. Try another solver, or solve with verbose=True for more information."
)
_CVXPY_INACCURATE = (
    "Solution may be inaccurate. Try another solver, adjusting the solver settings, or solve "
    "with verbose=True for more information."
)


def _fake_clarabel(
    status: str, raise_error: bool = False, warn: bool = False
) -> Callable[..., tuple[str, float]]:
    """A stand-in for ``_sdp._clarabel_solve`` (the one solver call) with a given outcome.

    Like cvxpy after a solve, it leaves values in the problem's variables: P = I, zeros for the
    rest (finite, so that only the status decides).
    """

    def solve(problem: object, *_: object) -> tuple[str, float]:
        if raise_error:
            raise RuntimeError(_CVXPY_FAILED)
        if warn:
            warnings.warn(_CVXPY_INACCURATE, UserWarning, stacklevel=1)
        for v in problem.variables():  # type: ignore[attr-defined]
            v.value = np.eye(6) if v.name() == "P" else np.zeros(v.shape)
        return status, 0.001

    return solve


@pytest.mark.parametrize(
    ("status", "raise_error", "warn", "message"),
    [
        ("optimal_inaccurate", False, True, "solver status: optimal_inaccurate"),
        ("infeasible", False, False, "solver status: infeasible"),
        ("infeasible_inaccurate", False, True, "solver status: infeasible_inaccurate"),
        ("user_limit", False, False, "solver status: user_limit"),
        ("optimal", True, False, "solver failed: Solver 'CLARABEL' failed"),
        ("optimal", False, True, "solver warning: Solution may be inaccurate"),
    ],
)
def test_solve_maps_non_optimal_outcomes_to_failure(
    monkeypatch: pytest.MonkeyPatch, status: str, raise_error: bool, warn: bool, message: str
) -> None:
    monkeypatch.setattr(_sdp, "_clarabel_solve", _fake_clarabel(status, raise_error, warn))
    pieces = _Search(make_spec(), lmi.velocity_set(make_spec().trajectory)).pieces(
        (Fraction(1),), Fraction(0)
    )
    out = _sdp.solve_rate(pieces, 0.1)
    assert not out.ok
    assert out.message == message  # one clean sentence: a solver's advice never reaches a reason


def test_solve_accepts_an_optimal_status(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_sdp, "_clarabel_solve", _fake_clarabel("optimal"))
    pieces = _Search(make_spec(), lmi.velocity_set(make_spec().trajectory)).pieces(
        (Fraction(1),), Fraction(0)
    )
    out = _sdp.solve_rate(pieces, 0.1)
    assert out.ok and out.P is not None
    np.testing.assert_array_equal(out.P, np.eye(6))


def test_the_outcome_does_not_depend_on_the_warning_filters() -> None:
    # The tests run with warnings as errors; a solve must answer the same under any filter.
    pieces = _Search(make_spec(), lmi.velocity_set(make_spec().trajectory)).pieces(
        (Fraction(1),), Fraction(0)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        strict = _sdp.solve_rate(pieces, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lax = _sdp.solve_rate(pieces, 0.1)
    assert strict.ok and lax.ok and strict.P is not None and lax.P is not None
    np.testing.assert_array_equal(strict.P, lax.P)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (_CVXPY_FAILED, "Solver 'CLARABEL' failed"),
        (_CVXPY_INACCURATE, "Solution may be inaccurate"),
        (
            "\n    The problem is either infeasible or unbounded, but the solver\n    cannot tell "
            "which. Disable any solver-specific presolve methods",
            "The problem is either infeasible or unbounded, but the solver",
        ),
        ("Try another solver, or solve with verbose=True.", ""),
        ("", ""),
    ],
)
def test_solver_words_keep_the_first_line_without_advice(text: str, words: str) -> None:
    assert _sdp.solver_words(text) == words


def _no_candidate(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without the structured candidate, which proves the paper's case with no solve at all
    (docs/methods/common-lmi.md#at-the-requirement): these tests are about the solver's failures."""
    monkeypatch.setattr(lmi_analysis, "_lyapunov_candidate", lambda *_a, **_k: None)


def test_solver_chatter_never_reaches_the_lmi_reason(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_sdp, "_clarabel_solve", _fake_clarabel("optimal", raise_error=True))
    _no_candidate(monkeypatch)
    r = lmi.analyse(make_spec())
    assert r.status is Status.NOT_CERTIFIED
    assert "solver failed: Solver 'CLARABEL' failed" in r.reason
    assert "verbose" not in r.reason and "Try another solver" not in r.reason


@pytest.mark.parametrize("status", ["optimal_inaccurate", "infeasible", "SolverError"])
def test_analysis_with_failing_solver_is_not_certified(
    monkeypatch: pytest.MonkeyPatch, status: str
) -> None:
    def failing(*_: object, **__: object) -> _sdp.SolveOutcome:
        return _sdp.SolveOutcome(
            False, status, f"solver status: {status}", None, None, None, 0.0, 0.0
        )

    monkeypatch.setattr(_sdp, "solve_rate", failing)
    monkeypatch.setattr(_sdp, "solve_region", failing)
    _no_candidate(monkeypatch)
    r = lmi.analyse(make_spec())
    assert r.status is Status.NOT_CERTIFIED
    assert status in r.reason
    assert r.record["verified"] == "none"


def test_margin_free_formulation_returns_zero() -> None:
    # Why omnicert never writes P ≻ 0 as P ⪰ 0: the margin-free LMI is solved by P = 0, which
    # certifies nothing.  omnicert's problem normalises I ⪯ P and adds a margin m.
    import cvxpy as cp

    spec = circle_spec(0.5)
    A = (
        _Search(spec, lmi.velocity_set(spec.trajectory))
        .pieces((Fraction(1),), Fraction(0))
        .discs[0]
    )  # type: ignore[attr-defined]
    P = cp.Variable((6, 6), symmetric=True)
    prob = cp.Problem(cp.Minimize(cp.trace(P)), [P >> 0, -(A.T @ P + P @ A) >> 0])
    prob.solve(solver=cp.CLARABEL)
    assert np.abs(P.value).max() < 1e-6
    out = _sdp.solve_rate(
        _Search(spec, lmi.velocity_set(spec.trajectory)).pieces((Fraction(1),), Fraction(0)),
        0.1,
    )  # type: ignore[attr-defined]
    assert out.ok and out.P is not None
    assert np.linalg.eigvalsh(out.P)[0] >= 1 - 1e-6


# ---------------------------------------------------------------------------------------------
# Tampering just past the boundary fails the exact verification
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_cert() -> tuple[object, object]:
    spec = circle_spec(0.5)
    search = _Search(spec, lmi.velocity_set(spec.trajectory))  # type: ignore[attr-defined]
    local = _local_rate(search, (Fraction(1),))
    assert not isinstance(local, str)
    return spec, local[2]


def _verify(spec: object, cert: object, **over: object) -> lmi.Verification:
    c = cert
    args = {
        "P": c.P,
        "multipliers": c.multipliers,
        "alpha": c.alpha,
        "velocities": c.velocities,  # type: ignore[attr-defined]
        "factors": c.factors,
        "e23_bound": c.e23_bound,
        "level": c.level,  # type: ignore[attr-defined]
    }
    args.update(over)
    return lmi.verify_common(spec, **args)  # type: ignore[arg-type]


def test_untampered_certificate_verifies(local_cert: tuple[object, object]) -> None:
    assert _verify(*local_cert).ok


def test_rate_above_truth_fails(local_cert: tuple[object, object]) -> None:
    spec, cert = local_cert
    too_fast = Fraction(true_rate(0.5)) * (1 + Fraction(1, 10**6))
    assert not _verify(spec, cert, alpha=too_fast).ok


def test_P_moved_along_smallest_pivot_direction_fails(local_cert: tuple[object, object]) -> None:
    spec, cert = local_cert
    P = cert.P_float()  # type: ignore[attr-defined]
    lam, vec = np.linalg.eigh(P)
    v = vec[:, 0]
    # Subtracting a little more than λmin along its eigenvector makes P indefinite.
    Q = cert.P - _outer(v, lam[0] * (1 + 1e-6))  # type: ignore[attr-defined]
    assert not _verify(spec, cert, P=Q).ok


def _outer(v: np.ndarray, scale: float) -> object:
    from flint import fmpq_mat

    out = fmpq_mat(6, 6)
    for i in range(6):
        for j in range(6):
            x = Fraction(float(v[i] * v[j] * scale))
            out[i, j] = fmpq(x.numerator, x.denominator)
    return out


def test_smaller_velocity_set_or_region_tampering_fails(local_cert: tuple[object, object]) -> None:
    spec, cert = local_cert
    own = _region_of_local(_Search(spec, cert.velocities), cert)  # type: ignore[attr-defined]
    assert own is not None
    assert _verify(spec, own).ok
    # c a little larger: Ω leaves the e23 interval.
    assert not _verify(spec, own, level=own.level * (1 + Fraction(1, 10**6))).ok
    # b a little smaller with the same c: Ω leaves the interval.
    assert not _verify(spec, own, e23_bound=own.e23_bound * (1 - Fraction(1, 10**6))).ok


# ---------------------------------------------------------------------------------------------
# Torque limits: a certified bound over Ω, searched for inside the LMI
# ---------------------------------------------------------------------------------------------


def test_torque_limit_above_the_true_peak_is_certified_with_a_bound_below_it() -> None:
    # The simulated peak from the paper's initial state is 8.08 N m at t = 0 (issue 4).  Ω holds
    # e(0), so any sound bound over Ω is at least that; a 10 N m limit leaves room for one.
    r = lmi.analyse(make_spec(limits={"wheel_torque": Fraction(10)}))
    assert r.status is Status.CERTIFIED
    bound = r.record["certified_peak_wheel_torque"][0]
    # Soundness: e(0) ∈ Ω, so the bound is at least the peak at t = 0, 8.0770922… N m by hand
    # (tests/test_controller.py); 8.07709 is that value truncated, a strict lower bound.
    assert 8.07709 <= bound <= 10.0


def test_torque_limit_below_the_true_peak_is_never_certified() -> None:
    r = lmi.analyse(make_spec(limits={"wheel_torque": Fraction(8)}))
    assert r.status is Status.NOT_CERTIFIED
    assert r.record["speed_margin"] < 1


# ---------------------------------------------------------------------------------------------
# The problems of omnicert.numeric.sdp on LMIs solvable by hand, and their structure cache
# ---------------------------------------------------------------------------------------------


def _diagonal_pieces(rates: Sequence[float], n_points: int = 1) -> _sdp.Pieces:
    """Point pieces A = −diag(rates) (6 rates [1/s]), repeated, and no disc."""
    A = -np.diag(np.asarray(rates, dtype=float))
    return _sdp.Pieces(
        points=np.array([A] * n_points),
        discs=np.zeros((0, 6, 6)),
        radii2=np.zeros(0),
        coupling=np.zeros((6, 2)),
    )


def test_rate_problem_certifies_the_slowest_mode_and_no_more() -> None:
    # A = −diag(a): AᵀP + PA + 2αP + mI ⪯ 0 with P = I holds iff α ≤ min(a) − m/2, and no P ⪰ I
    # does better (the (6, 6) entry: 2(α − a6)P66 + m ≤ 0 needs α < a6).  The least tr P is 6.
    rates = [3.0, 2.5, 2.0, 1.5, 1.2, 0.8]
    pieces = _diagonal_pieces(rates)
    below = _sdp.solve_rate(pieces, 0.8 - 1e-3)
    assert below.ok and below.P is not None and below.multipliers is not None
    assert below.value == pytest.approx(6.0, rel=1e-6)
    assert np.linalg.eigvalsh(below.P)[0] >= 1 - 1e-6
    assert below.multipliers.shape == (0,)
    above = _sdp.solve_rate(pieces, 0.8 + 1e-3)
    assert not above.ok and above.status == "infeasible"
    assert above.message == "solver status: infeasible"


@pytest.mark.parametrize("n_discs", [1, 3])
def test_a_disc_of_radius_zero_is_its_centre(n_discs: int) -> None:
    # [[2(α − a)P + mI, PB], [BᵀP, −λI]] ⪯ 0 with A = −aI and r = 0: P = I and a large λ hold
    # it for every α < a, and nothing does for α > a (its top-left block alone fails).
    a = 0.7
    coupling = np.zeros((6, 2))
    coupling[4, 0], coupling[3, 1] = 3.0, -3.0
    pieces = _sdp.Pieces(
        points=np.zeros((0, 6, 6)),
        discs=np.array([-a * np.eye(6)] * n_discs),
        radii2=np.zeros(n_discs),
        coupling=coupling,
    )
    below = _sdp.solve_rate(pieces, a - 0.01)
    assert below.ok and below.multipliers is not None and below.multipliers.shape == (n_discs,)
    assert np.all(below.multipliers > 0)
    assert not _sdp.solve_rate(pieces, a + 0.01).ok


def test_region_problem_value_in_closed_form() -> None:
    # A = −aI: the decrease needs P ⪰ m/(2(a − α))·I, (P⁻¹)₆₆ ≤ b² is then slack, so the least
    # e0ᵀPe0 for e0 = s·ê1 is s²m/(2(a − α)).
    a, alpha, s = 1.0, 0.5, 1000.0
    pieces = _diagonal_pieces([a] * 6)
    e0 = np.zeros(6)
    e0[0] = s
    out = _sdp.solve_region(pieces, alpha, 1.0, [e0])
    assert out.ok and out.value is not None
    assert out.value == pytest.approx(s * s * _sdp.MARGIN / (2 * (a - alpha)), rel=1e-4)


def test_torque_problem_keeps_its_two_constraints() -> None:
    # minimise γ with e0ᵀPe0 ≤ 1 − 10⁻⁵ and diag(μ, μ, γ − μ) ⪰ W = S M P⁻¹ Mᵀ S: at the
    # solution e0 is inside, and γ ≥ W33 + max(W11, W22) (the diagonal of the second).
    pieces = _diagonal_pieces([1.0] * 6)
    SM = np.hstack([np.eye(3), np.zeros((3, 3))])
    e0 = np.full(6, 1.0)
    out = _sdp.solve_torque(pieces, 0.5, 10.0, [e0], SM)
    assert out.ok and out.value is not None and out.P is not None
    assert float(e0 @ out.P @ e0) <= _sdp.TORQUE_INSIDE + 1e-7
    W = SM @ np.linalg.solve(out.P, SM.T)
    assert out.value >= W[2, 2] + max(W[0, 0], W[1, 1]) - 1e-6


def test_structure_is_compiled_once_and_reused() -> None:
    _sdp._common.cache_clear()
    one = _diagonal_pieces([1.0] * 6, n_points=3)
    _sdp.solve_rate(one, 0.1)
    _sdp.solve_rate(_diagonal_pieces([2.0] * 6, n_points=3), 0.5)
    info = _sdp._common.cache_info()
    assert (info.misses, info.hits) == (1, 1)  # the same structure: compiled once
    _sdp.solve_rate(_diagonal_pieces([1.0] * 6, n_points=4), 0.1)
    assert _sdp._common.cache_info().misses == 2  # another number of points: its own problem
    _sdp.solve_region(one, 0.1, 1.0, [np.ones(6)])
    assert _sdp._common.cache_info().misses == 3  # another kind


def test_a_solve_does_not_depend_on_what_the_process_solved_before() -> None:
    # Every structure is compiled before its first solve, so the first solve takes the path of
    # every later one: the same data give the same floats, bit for bit.
    _sdp._common.cache_clear()
    spec = circle_spec(0.5)
    pieces = _Search(spec, lmi.velocity_set(spec.trajectory)).pieces((Fraction(1),), Fraction(1, 2))
    first = _sdp.solve_rate(pieces, 0.05)
    _sdp.solve_rate(pieces, 0.1)
    again = _sdp.solve_rate(pieces, 0.05)
    assert first.ok and again.ok and first.P is not None and again.P is not None
    assert first.value == again.value
    np.testing.assert_array_equal(first.P, again.P)
