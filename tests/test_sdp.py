"""The periodic LMIs and the one-off problems of omnicert.numeric.sdp, on cases solvable by hand.

The common-P problems have their own hand-solvable cases in tests/analyses/test_lmi.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from omnicert.numeric import sdp

MARGIN = 1e-5


def _constant_grid(a: float, n: int, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A periodic grid whose matrices are all −aI: (ΔA = 0, the vertex matrices, 1/h)."""
    rows = 4 * n
    return (
        np.zeros((n, size, size)),
        np.array([-a * np.eye(size)] * rows),
        np.full(rows, float(n)),
    )


@pytest.mark.parametrize("n", [3, 8])
def test_reduced_periodic_rate_of_a_constant_system(n: int) -> None:
    # A(t) = −aI: P_k = I and Y_k = mI meet every condition iff 2(α − a) + m/4 + m ≤ 0, and no
    # P(t) ⪰ I does better than α < a (the trace of the decrease over one period).
    a = 0.4
    dA, Ar, inv_h = _constant_grid(a, n, 4)
    problem = sdp.reduced_periodic(dA, Ar, inv_h, np.full(4 * n, 0.25), 1.0, MARGIN)
    below = problem.solve(a - 1e-3)
    assert below.status == "optimal" and below.P is not None and below.Y is not None
    assert below.P.shape == (n, 4, 4) and below.Y.shape == (n, 4, 4)
    assert min(np.linalg.eigvalsh(P)[0] for P in below.P) >= 1 - 1e-6
    np.testing.assert_allclose(below.P, below.P.transpose(0, 2, 1), atol=0)
    above = problem.solve(a + 1e-2)
    assert above.P is None and above.status.startswith("infeasible")


def test_full_periodic_rate_of_a_constant_system() -> None:
    # As above with 6×6 blocks and a disc of radius ρ = 0: its multiplier can be as large as
    # needed, so the rate is again anything below a.
    a, n = 0.4, 3
    dA, Ar, inv_h = _constant_grid(a, n, 6)
    B = np.zeros((6, 2))
    B[4, 0], B[3, 1] = 3.0, -3.0
    rho_B = np.array([0.0 * B] * (4 * n))
    problem = sdp.full_periodic(dA, Ar, inv_h, rho_B, MARGIN)
    below = problem.solve(a - 1e-2)
    assert below.status == "optimal" and below.P is not None and below.P.shape == (n, 6, 6)
    assert problem.solve(a + 1e-2).P is None


def test_periodic_structure_is_compiled_once_per_grid_size_and_margin() -> None:
    sdp._reduced.cache_clear()
    for a in (0.3, 0.5):
        dA, Ar, inv_h = _constant_grid(a, 5, 4)
        sdp.reduced_periodic(dA, Ar, inv_h, np.full(20, 0.25), 1.0, MARGIN).solve(0.1)
    info = sdp._reduced.cache_info()
    assert (info.misses, info.hits) == (1, 1)
    dA, Ar, inv_h = _constant_grid(0.3, 6, 4)
    sdp.reduced_periodic(dA, Ar, inv_h, np.full(24, 0.25), 1.0, MARGIN)
    assert sdp._reduced.cache_info().misses == 2  # another grid size
    dA, Ar, inv_h = _constant_grid(0.3, 5, 4)
    sdp.reduced_periodic(dA, Ar, inv_h, np.full(20, 0.25), 1.0, 2 * MARGIN)
    assert sdp._reduced.cache_info().misses == 3  # the margin is part of the structure


def test_periodic_margin_is_the_callers() -> None:
    # Y_k ⪰ mI: the least trace of Y is not what the objective asks for, but Y ⪰ mI must hold
    # with the m given, not the common-P problems' m.
    dA, Ar, inv_h = _constant_grid(0.4, 3, 4)
    for m in (1e-5, 1e-2):
        out = sdp.reduced_periodic(dA, Ar, inv_h, np.full(12, 0.25), 1.0, m).solve(0.1)
        assert out.Y is not None
        assert min(np.linalg.eigvalsh(Y)[0] for Y in out.Y) >= m * (1 - 1e-6)


def test_lmi_problem_solves_a_two_by_two_lyapunov_inequality() -> None:
    # minimise tr X  s.t.  X ⪰ I and −(AᵀX + XA) − 2αX ⪰ 0 for A = −diag(1, 3): X = I is optimal
    # for α ≤ 1, and nothing is feasible for α > 1.
    A = -np.diag([1.0, 3.0])
    for alpha, feasible in ((0.9, True), (1.1, False)):
        pr = sdp.LmiProblem.empty()
        X = pr.matrix(2)
        pr.minimise_trace(X, 1.0)
        pr.lmi(-np.eye(2), [(X, 0.5 * np.eye(2), np.eye(2))])
        pr.lmi(np.zeros((2, 2)), [(X, -(A + alpha * np.eye(2)), np.eye(2))])
        status, x, seconds = pr.solve()
        assert seconds >= 0
        if feasible:
            assert status == "optimal" and x is not None
            np.testing.assert_allclose(pr.value(x, X), np.eye(2), atol=1e-6)
        else:
            assert x is None and status.startswith("infeasible")
