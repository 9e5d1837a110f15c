"""The exact definiteness test against hand-solvable cases and an independent LDLᵀ; the exact
diagonal of an inverse against cofactors."""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnicert.numeric.exact import inverse_diagonal_entry, prove_positive_definite, rational_matrix

F = Fraction


def _ldl_reference(M: list[list[Fraction]]) -> tuple[bool, Fraction, int | None]:
    """LDLᵀ without pivoting in Python fractions (the textbook recurrence), stopping at d ≤ 0."""
    n = len(M)
    L = [[F(0)] * n for _ in range(n)]
    d = [F(0)] * n
    smallest: Fraction | None = None
    for k in range(n):
        s = M[k][k] - sum(L[k][j] ** 2 * d[j] for j in range(k))
        d[k] = s
        smallest = s if smallest is None else min(smallest, s)
        if s <= 0:
            return False, s, k
        for i in range(k + 1, n):
            L[i][k] = (M[i][k] - sum(L[i][j] * L[k][j] * d[j] for j in range(k))) / s
    assert smallest is not None
    return True, smallest, None


def test_hand_cases() -> None:
    pd = prove_positive_definite(rational_matrix([[2, 1], [1, 2]]))
    assert pd.positive_definite and pd.min_pivot == F(3, 2)  # pivots 2, 2 − 1/2
    indefinite = prove_positive_definite(rational_matrix([[1, 2], [2, 1]]))
    assert not indefinite.positive_definite
    assert indefinite.failing_index == 1 and indefinite.min_pivot == -3  # 1 − 4
    singular = prove_positive_definite(rational_matrix([[1, 1], [1, 1]]))
    assert not singular.positive_definite and singular.min_pivot == 0


entries = st.fractions(min_value=-10, max_value=10, max_denominator=2**20)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(1, 6).flatmap(lambda n: st.lists(entries, min_size=n * n, max_size=n * n)))
def test_agrees_with_the_textbook_ldl(values: list[Fraction]) -> None:
    n = round(len(values) ** 0.5)
    A = [values[i * n : (i + 1) * n] for i in range(n)]
    # Symmetric, and positive definite about half the time (AᵀA + shift).
    shift = values[0]
    M = [
        [sum(A[k][i] * A[k][j] for k in range(n)) + (shift if i == j else 0) for j in range(n)]
        for i in range(n)
    ]
    proof = prove_positive_definite(rational_matrix(M))
    assert (proof.positive_definite, proof.min_pivot, proof.failing_index) == _ldl_reference(M)


def test_inverse_diagonal_entry_by_hand() -> None:
    # [[2, 1], [1, 1]]⁻¹ = [[1, −1], [−1, 2]]; diag(4, 1/3)⁻¹ = diag(1/4, 3).
    M = rational_matrix([[2, 1], [1, 1]])
    assert [inverse_diagonal_entry(M, i) for i in range(2)] == [F(1), F(2)]
    D = rational_matrix([[4, 0], [0, F(1, 3)]])
    assert [inverse_diagonal_entry(D, i) for i in range(2)] == [F(1, 4), F(3)]
    with pytest.raises(ZeroDivisionError):
        inverse_diagonal_entry(rational_matrix([[1, 2], [2, 4]]), 0)


def _det(M: list[list[Fraction]]) -> Fraction:
    """Laplace expansion along the first row (no elimination: independent of flint's solve)."""
    if len(M) == 1:
        return M[0][0]
    return sum(
        ((-1) ** j) * M[0][j] * _det([row[:j] + row[j + 1 :] for row in M[1:]])
        for j in range(len(M))
    )


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 4),
    entries=st.lists(st.fractions(-5, 5, max_denominator=50), min_size=16, max_size=16),
    i=st.integers(0, 3),
)
def test_inverse_diagonal_entry_is_the_cofactor_ratio(
    n: int, entries: list[Fraction], i: int
) -> None:
    """(M⁻¹)ᵢᵢ = det(M without row and column i) / det M (Cramer), exactly."""
    i = i % n
    A = [[entries[4 * r + c] for c in range(n)] for r in range(n)]
    M = [
        [sum(A[k][r] * A[k][c] for k in range(n)) + (1 if r == c else 0) for c in range(n)]
        for r in range(n)
    ]
    minor = [row[:i] + row[i + 1 :] for k, row in enumerate(M) if k != i]
    expected = _det(minor) / _det(M) if minor else 1 / M[0][0]
    assert inverse_diagonal_entry(rational_matrix(M), i) == expected
