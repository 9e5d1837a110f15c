"""Gains K1, K2, R: exact definiteness (Sylvester), diagonal detection, float views."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnicert.core.gains import Definiteness, Gains, definiteness_problem, is_diagonal
from omnicert.numeric.numbers import diag3

PD = Definiteness.POSITIVE_DEFINITE
PSD = Definiteness.POSITIVE_SEMIDEFINITE


def q3(rows):
    return tuple(tuple(Fraction(x) for x in row) for row in rows)


def test_table1_gains_are_admissible():
    K1 = diag3([Fraction(200)] * 3)
    K2 = diag3([Fraction(200), Fraction(200), Fraction(100)])
    R = diag3([Fraction(200), Fraction(200), Fraction(30)])
    assert definiteness_problem(K1, PSD) is None
    assert definiteness_problem(K2, PD) is None
    assert definiteness_problem(R, PD) is None
    g = Gains(K1, K2, R)
    assert g.diagonal
    k1, k2, r = g.as_float()
    np.testing.assert_array_equal(k2, np.diag([200.0, 200.0, 100.0]))
    np.testing.assert_array_equal(r, np.diag([200.0, 200.0, 30.0]))
    np.testing.assert_array_equal(k1, 200.0 * np.eye(3))


def test_zero_K1_is_semidefinite_but_not_definite():
    # K1 = 0 is the paper's Proposition 6: allowed for K1 (⪰ 0), never for K2 or R (≻ 0).
    zero = diag3([Fraction(0)] * 3)
    assert definiteness_problem(zero, PSD) is None
    problem = definiteness_problem(zero, PD)
    assert problem is not None
    assert "positive definite" in problem
    assert "smallest eigenvalue 0" in problem


def test_indefinite_gain_reports_its_smallest_eigenvalue():
    # [[200, 300], [300, 200]] has eigenvalues 500 and −100 (hand-solvable).
    m = q3([[200, 300, 0], [300, 200, 0], [0, 0, 30]])
    problem = definiteness_problem(m, PD)
    assert problem is not None
    assert "smallest eigenvalue -100" in problem


def test_semidefiniteness_checks_every_principal_minor():
    # Leading minors 0, 0, 0 (all ≥ 0) yet the minor on {2, 3} is 1 − 4 = −3 < 0: not ⪰ 0.
    m = q3([[0, 0, 0], [0, 1, 2], [0, 2, 1]])
    assert definiteness_problem(m, PSD) is not None
    assert definiteness_problem(q3([[0, 0, 0], [0, 0, 0], [0, 0, -1]]), PSD) is not None
    # Rank one, ⪰ 0: v vᵀ with v = (1, 2, 3).
    assert definiteness_problem(q3([[1, 2, 3], [2, 4, 6], [3, 6, 9]]), PSD) is None
    assert definiteness_problem(q3([[1, 2, 3], [2, 4, 6], [3, 6, 9]]), PD) is not None


def test_definiteness_is_exact_at_the_boundary():
    # [[1, 1], [1, 1 + δ]] is ≻ 0 for every δ > 0, however small: floats would call 1e-30 zero.
    tiny = Fraction(1, 10**30)
    assert definiteness_problem(q3([[1, 1, 0], [1, 1 + tiny, 0], [0, 0, 1]]), PD) is None
    assert definiteness_problem(q3([[1, 1, 0], [1, 1 - tiny, 0], [0, 0, 1]]), PD) is not None
    assert definiteness_problem(q3([[1, 1, 0], [1, 1 - tiny, 0], [0, 0, 1]]), PSD) is not None


entry = st.integers(min_value=-20, max_value=20)


@given(st.lists(entry, min_size=6, max_size=6))
def test_exact_definiteness_agrees_with_eigenvalues(v):
    a, b, c, d, e, f = v
    m = q3([[a, b, c], [b, d, e], [c, e, f]])
    lam = np.linalg.eigvalsh(np.array(m, dtype=float))
    # Integer entries of size ≤ 20: a nonzero eigenvalue is at least 1/60² in size (the
    # products of the nonzero eigenvalues are nonzero integer minors, each eigenvalue ≤ 60), so
    # the float eigenvalues decide definiteness with a 1e-9 threshold.
    pd = bool(lam[0] > 1e-9)
    psd = bool(lam[0] > -1e-9)
    assert (definiteness_problem(m, PD) is None) == pd
    assert (definiteness_problem(m, PSD) is None) == psd


def test_is_diagonal_and_gains_diagonal_flag():
    d = diag3([Fraction(1), Fraction(2), Fraction(3)])
    full = q3([[2, 1, 0], [1, 2, 0], [0, 0, 1]])
    assert is_diagonal(d)
    assert not is_diagonal(full)
    assert not Gains(d, full, d).diagonal
    assert Gains(d, d, d).diagonal


@pytest.mark.parametrize("required", [PD, PSD])
def test_message_names_the_requirement(required):
    problem = definiteness_problem(q3([[-1, 0, 0], [0, 1, 0], [0, 0, 1]]), required)
    assert problem is not None
    assert required.value in problem
    assert "-1" in problem
