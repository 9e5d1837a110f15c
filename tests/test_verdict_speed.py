"""Issue 16, sweep throughput: the faster verdict plan proves what it claims, as before.

- The exact definiteness test (one fraction-free LU) gives the pivots of Sylvester's criterion,
  computed here independently by Gaussian elimination in Python rationals.
- The exact A(s) of the proofs, rebuilt from a cached A(0), is the error dynamics' own matrix
  entry by entry; the cached float constants of ``error_matrix`` never mix two cases up.
- The structured Lyapunov candidate of ``certify_at`` (no solve) certifies the paper's case
  at the requirement and e23 interval the docs state, and its certificate passes the exact
  re-verification on its own; a wrong candidate is never certified: the solve decides.
- The cached velocity polygon of the closed forms is the polygon itself.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.analyses import lmi
from omnicert.analyses.closed_form import corrected
from omnicert.analyses.lmi import analysis as lmi_analysis
from omnicert.analyses.lmi.search import _Found, _Search
from omnicert.core.error_dynamics import error_matrix, error_matrix_exact
from omnicert.core.trajectory import planar_velocity_polygon
from omnicert.numeric.exact import prove_positive_definite, rational_matrix
from omnicert.proofs.common import exact_error_matrix, verify_common
from support import make_spec


def _pivots(rows: list[list[Fraction]]) -> list[Fraction]:
    """LDLᵀ pivots without pivoting, by Gaussian elimination (stops at the first pivot ≤ 0)."""
    m = [row[:] for row in rows]
    n = len(m)
    out = []
    for k in range(n):
        d = m[k][k]
        out.append(d)
        if d <= 0:
            break
        for i in range(k + 1, n):
            f = m[i][k] / d
            for j in range(k, n):
                m[i][j] -= f * m[k][j]
    return out


small = st.fractions(min_value=-20, max_value=20, max_denominator=50)


@settings(max_examples=20, deadline=None)  # 80 in the slow run (below)
@given(
    n=st.integers(1, 8),
    data=st.data(),
)
def test_definiteness_test_gives_sylvesters_pivots(n: int, data: st.DataObject) -> None:
    B = [[data.draw(small) for _ in range(n)] for _ in range(n)]
    shift = data.draw(st.fractions(min_value=-30, max_value=30, max_denominator=7))
    # BᵀB + shift·I: positive definite, semidefinite or indefinite depending on the shift.
    M = [
        [sum(B[k][i] * B[k][j] for k in range(n)) + (shift if i == j else 0) for j in range(n)]
        for i in range(n)
    ]
    pivots = _pivots(M)
    proof = prove_positive_definite(rational_matrix(M))
    assert proof.positive_definite == (len(pivots) == n and pivots[-1] > 0)
    assert proof.min_pivot == min(pivots)
    assert proof.failing_index == (None if proof.positive_definite else len(pivots) - 1)


@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(n=st.integers(1, 8), data=st.data())
def test_definiteness_test_gives_sylvesters_pivots_80(n: int, data: st.DataObject) -> None:
    test_definiteness_test_gives_sylvesters_pivots.hypothesis.inner_test(n, data)


FULL_GAINS = {
    "K1": [[236.74, 0.0, -4.794], [0.0, 91.655, 0.0], [-4.794, 0.0, 136.596]],
    "K2": [[41.078, 0.0, 43.611], [0.0, 121.531, 0.0], [43.611, 0.0, 61.833]],
    "R": [[79.432, 0.0, 68.217], [0.0, 225.359, 0.0], [68.217, 0.0, 84.842]],
}


@settings(max_examples=40, deadline=None)
@given(s=st.tuples(small, small, small), full=st.booleans())
def test_exact_error_matrix_is_the_error_dynamics_matrix(
    s: tuple[Fraction, Fraction, Fraction], full: bool
) -> None:
    spec = (
        make_spec(
            gains={k: [[Fraction(str(x)) for x in r] for r in v] for k, v in FULL_GAINS.items()}
        )
        if full
        else make_spec()
    )
    want = rational_matrix(error_matrix_exact(spec.robot, spec.gains, s))
    assert exact_error_matrix(spec.robot, spec.gains, s) == want


def test_cached_float_constants_never_mix_two_cases() -> None:
    a = make_spec()
    b = make_spec(gains={"K2": [Fraction(50), Fraction(70), Fraction(10)]})
    s = np.array([[0.3, -0.2, 0.7]])
    first = error_matrix(a.robot, a.gains, s)
    other = error_matrix(b.robot, b.gains, s)
    again = error_matrix(a.robot, a.gains, s)
    assert np.array_equal(first, again)
    # K2 enters the (e2, e2) block only: −(R + K2)/d on the diagonal, by hand for the x row.
    d1 = float(a.robot.d1)
    assert first[0, 3, 3] == pytest.approx(-(200 + 200) / d1)
    assert other[0, 3, 3] == pytest.approx(-(200 + 50) / d1)


def test_the_candidate_certifies_the_paper_case_without_a_solve() -> None:
    spec = make_spec()  # certificates/paper-table1: e0,23 = 0 − 0.5 rad/s
    cert, solves = lmi_analysis._certify_at(spec)
    assert isinstance(cert, lmi.CommonCertificate)
    assert solves == 0
    # b = 5/4·|e0,23| + 1/100 (lmi_analysis.VERDICT_B_FACTOR, VERDICT_B_OFFSET) = 0.635 rad/s.
    assert cert.e23_bound == Fraction(635, 1000)
    assert cert.level == 1
    assert cert.initial_error_inside is True
    assert 1e-6 <= float(cert.alpha) <= 1e-6 + 2.0**-39
    # Re-proved from scratch, exactly: the candidate's certificate stands on its own.
    check = verify_common(
        spec,
        cert.P,
        cert.multipliers,
        cert.alpha,
        cert.velocities,
        cert.factors,
        cert.e23_bound,
        cert.level,
    )
    assert check.ok, check.reason


def test_a_wrong_candidate_is_never_certified(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = make_spec()

    def wrong(search: _Search, factors: tuple[Fraction, ...], b: Fraction, alpha: float) -> _Found:
        # P = I holds e0 = (−0.5, 0, …) only with ‖e0‖² ≤ 1 but (P⁻¹)₆₆ = 1 > b² = 0.40:
        # Ω = {eᵀe ≤ 1} is not inside |e23| ≤ b, the exact proof must refuse it.
        return _Found(alpha, b, np.eye(6), np.ones(2), 1.0)

    monkeypatch.setattr(lmi_analysis, "_lyapunov_candidate", wrong)
    cert, solves = lmi_analysis._certify_at(spec)
    assert solves == 1  # the solve decided
    assert isinstance(cert, lmi.CommonCertificate)
    assert not np.allclose(cert.P_float(), np.eye(6))


def test_cached_polygon_is_the_polygon() -> None:
    ref = make_spec().trajectory
    same = make_spec().trajectory
    assert ref is not same and ref == same
    poly = corrected._velocity_polygon(ref, 128)
    assert poly == tuple(planar_velocity_polygon(same, 128))
    assert corrected._velocity_polygon(same, 128) is poly


def test_the_candidate_needs_no_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every solve fails: the full analysis still certifies the paper's case, by the candidate's
    exact proof at the requirement (its fallback), and reports the proved rate."""
    from omnicert.analyses.records import Status
    from omnicert.numeric import sdp as _sdp

    def failing(*_: object, **__: object) -> _sdp.SolveOutcome:
        return _sdp.SolveOutcome(
            False, "infeasible", "solver status: infeasible", None, None, None, 0.0, 0.0
        )

    monkeypatch.setattr(_sdp, "solve_rate", failing)
    monkeypatch.setattr(_sdp, "solve_region", failing)
    r = lmi.analyse(make_spec())
    assert r.status is Status.CERTIFIED
    assert r.record["verified"] == "exact"
    assert 1e-6 <= r.record["proved_rate"] <= 1e-6 + 2.0**-39  # the rate floor, solved 2⁻³⁹ above
