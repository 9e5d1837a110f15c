"""Exact verification of matrix inequalities in rational arithmetic.

A symmetric rational matrix M is positive definite exactly when every leading principal minor
is positive (Sylvester's criterion), equivalently every pivot of its LDLᵀ factorisation without
pivoting.  The minors are computed by FLINT in exact integers, so the answer is a proof, not a
floating-point estimate; the smallest pivot is reported as the certificate's exact margin.

Float results of solvers enter here only after rounding to rationals; problem data enters as the
exact rationals of the user's decimals (docs/input.md#exact-inputs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import fmpq, fmpq_mat, fmpz, fmpz_mat

from omnicert.errors import NonFiniteValue
from omnicert.numeric.numbers import to_fmpq, to_fraction

__all__ = [
    "DefinitenessProof",
    "QMatrix",
    "dyadic_floor",
    "float_matrix",
    "inverse_diagonal_entry",
    "polytope_vertices",
    "prove_positive_definite",
    "rational_lower_bound",
    "rational_matrix",
    "round_dyadic",
    "round_symmetric",
    "to_fraction",
]

QMatrix = fmpq_mat


def float_matrix(matrix: QMatrix) -> np.ndarray:
    """A rational matrix as floats (nearest doubles), for float pre-checks and reports."""
    return np.array([[float(x) for x in row] for row in matrix.tolist()], dtype=float)


def _q(x: Fraction | int | fmpq) -> fmpq:
    if isinstance(x, fmpq):
        return x
    return to_fmpq(x)


def rational_matrix(rows: Sequence[Sequence[Fraction | int | fmpq]]) -> QMatrix:
    """Build an exact rational matrix from nested sequences of rationals."""
    n, m = len(rows), len(rows[0])
    return fmpq_mat(n, m, [_q(x) for row in rows for x in row])


def inverse_diagonal_entry(matrix: QMatrix, i: int) -> Fraction:
    """(M⁻¹)ᵢᵢ exactly, from one solve M x = êᵢ rather than the whole inverse.

    The same rational as ``to_fraction(matrix.inv()[i, i])`` (both are exact), for about half
    the work on a 6×6 matrix; a singular matrix raises ``ZeroDivisionError`` as ``inv`` does.
    """
    n = matrix.nrows()
    unit = fmpq_mat(n, 1, [fmpq(1) if k == i else fmpq(0) for k in range(n)])
    return to_fraction(matrix.solve(unit)[i, 0])


def round_symmetric(matrix: np.ndarray, bits: int = 48) -> QMatrix:
    """Round a float matrix to an exactly symmetric dyadic rational one.

    Each entry of (M + Mᵀ)/2 is rounded to the nearest multiple of 2⁻ᵇⁱᵗˢ: short rationals keep
    the exact LDLᵀ cheap, and the verified matrix is the one stored in a certificate.
    """
    n = matrix.shape[0]
    if not np.all(np.isfinite(matrix)):
        raise NonFiniteValue("a matrix to round to rationals has NaN or infinite entries")
    out = fmpq_mat(n, n)
    for i in range(n):
        for j in range(i, n):
            x = round_dyadic(0.5 * (float(matrix[i, j]) + float(matrix[j, i])), bits)
            out[i, j] = out[j, i] = fmpq(x.numerator, x.denominator)
    return out


def round_dyadic(x: float, bits: int = 48) -> Fraction:
    """The nearest multiple of 2⁻ᵇⁱᵗˢ to x.

    Raises
    ------
    NonFiniteValue
        When x is NaN or infinite (no rational is near it).
    """
    if not math.isfinite(x):
        raise NonFiniteValue(f"cannot round {x!r} to a rational")
    return Fraction(round(x * (1 << bits)), 1 << bits)


def dyadic_floor(x: float, bits: int = 40) -> Fraction:
    """The largest multiple of 2⁻ᵇⁱᵗˢ not above x: a short rational a proof may claim.

    Raises
    ------
    NonFiniteValue
        When x is NaN or infinite.
    """
    if not math.isfinite(x):
        raise NonFiniteValue(f"cannot round {x!r} down to a rational")
    return Fraction(math.floor(x * (1 << bits)), 1 << bits)


@dataclass(frozen=True, slots=True)
class DefinitenessProof:
    """Outcome of an exact LDLᵀ test.

    Attributes
    ----------
    positive_definite
        Whether every pivot is > 0 (then the matrix is positive definite, exactly).
    min_pivot
        The smallest pivot computed (the first non-positive one when the test fails).
    failing_index
        Index of the first non-positive pivot, or None.
    """

    positive_definite: bool
    min_pivot: Fraction
    failing_index: int | None


def prove_positive_definite(matrix: QMatrix) -> DefinitenessProof:
    """Decide exactly whether the symmetric rational ``matrix`` is positive definite.

    Sylvester's criterion: M ≻ 0 iff every leading principal minor Δ_k is > 0.  The pivots of
    the LDLᵀ factorisation without pivoting are d_k = Δ_k/Δ_{k−1} (Δ_0 = 1), so the first
    non-positive minor is the first non-positive pivot, and it disproves definiteness.  The
    minors are computed by FLINT on the integer matrix λM (λ the lcm of the denominators, so
    Δ_k(M) = Δ_k(λM)/λᵏ and d_k = Δ_k(λM)/(λ·Δ_{k−1}(λM))): exact, and about twice as fast as
    the LDLᵀ in Python rationals it replaces.
    """
    n = matrix.nrows()
    if matrix.ncols() != n:
        raise ValueError("matrix is not square")
    if matrix != matrix.transpose():
        raise ValueError("matrix is not exactly symmetric")
    scaled, scale = matrix.numer_denom()  # λM with λ a common denominator
    fast = _leading_minors(scaled)
    if fast is not None:
        pivots = [fmpq(fast[0], scale)] + [fmpq(fast[k], fast[k - 1] * scale) for k in range(1, n)]
        return DefinitenessProof(True, to_fraction(min(pivots)), None)
    ints = scaled.entries()
    previous = fmpz(1)
    min_pivot: fmpq | None = None
    for k in range(1, n + 1):
        minor = fmpz_mat(k, k, [ints[i * n + j] for i in range(k) for j in range(k)]).det()
        pivot = fmpq(minor, previous * scale)
        min_pivot = pivot if min_pivot is None or pivot < min_pivot else min_pivot
        if minor <= 0:
            return DefinitenessProof(False, to_fraction(pivot), k - 1)
        previous = minor
    assert min_pivot is not None
    return DefinitenessProof(True, to_fraction(min_pivot), None)


def _leading_minors(scaled: fmpz_mat) -> list[fmpz] | None:
    """Every leading principal minor Δ_k of an integer matrix when all are > 0, else None.

    The fraction-free LU of FLINT (Bareiss) leaves Δ_k on the diagonal of U when it made no
    row exchange, which it makes only at a zero pivot; one factorisation replaces n
    determinants.  None (any exchange, or a minor ≤ 0) sends the caller to its minor-by-minor
    loop, which then names the first failing pivot.
    """
    n = scaled.nrows()
    if n == 0:
        return None
    perm, _, _, upper = scaled.fflu()
    if not perm.is_one():
        return None
    minors = [upper[k, k] for k in range(n)]
    return minors if all(m > 0 for m in minors) else None


def rational_lower_bound(x: float, relative: float = 1e-9, absolute: float = 1e-12) -> Fraction:
    """A short rational slightly below the float ``x``, to be proved by an exact test.

    The slack (``relative``·|x| + ``absolute``) absorbs the float error of the estimate; the
    bound is only trusted after the exact test that follows it.
    """
    y = x - relative * abs(x) - absolute
    return Fraction(y).limit_denominator(10**15) if y == y else Fraction(0)


def _det3(m: Sequence[Sequence[fmpq]]) -> fmpq:
    (a, b, c), (d, e, f), (g, h, k) = m
    return a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g)


def polytope_vertices(
    normals: Sequence[Sequence[Fraction]], offsets: Sequence[Fraction]
) -> list[tuple[Fraction, Fraction, Fraction]]:
    """Exact vertices of the bounded 3-D polytope {v : n_jᵀv ≤ c_j} (flat ones included).

    Every triple of planes with independent normals is intersected by Cramer's rule in exact
    rationals, and the point is kept when it satisfies every inequality exactly.  For a
    bounded polytope this is its vertex set, so conv(vertices) equals the polytope; callers
    must pass a bounded system (e.g. with ±ê_i among the normals).
    """
    N = [[_q(x) for x in n] for n in normals]
    C = [_q(c) for c in offsets]
    found: set[tuple[fmpq, fmpq, fmpq]] = set()
    m = len(N)
    for i in range(m):
        for j in range(i + 1, m):
            for k in range(j + 1, m):
                rows = (N[i], N[j], N[k])
                det = _det3(rows)
                if det == 0:
                    continue
                rhs = (C[i], C[j], C[k])
                point = []
                for col in range(3):
                    mat = [[rhs[r] if c == col else rows[r][c] for c in range(3)] for r in range(3)]
                    point.append(_det3(mat) / det)
                if all(
                    N[t][0] * point[0] + N[t][1] * point[1] + N[t][2] * point[2] <= C[t]
                    for t in range(m)
                ):
                    found.add((point[0], point[1], point[2]))
    return sorted((to_fraction(x), to_fraction(y), to_fraction(z)) for x, y, z in found)
