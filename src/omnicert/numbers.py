"""Exact numbers: decimal inputs as rationals, rational matrices, rigorous arb enclosures.

The spec keeps every number the user wrote as the exact rational of its decimal text
(``0.03812`` is ``1906/50000``, docs/input.md#exact-inputs), so that verification rebuilds the
problem data exactly instead of trusting the floats a solver saw.  Transcendental values (π,
sin, cos, atan2, square roots) enter verification only as rigorous enclosures computed with
FLINT's ball arithmetic (``flint.arb``), converted here to rational bounds.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction

import numpy as np
from flint import arb, ctx, fmpq, fmpz

__all__ = [
    "ARB_PRECISION_BITS",
    "Interval",
    "Matrix3",
    "arb_bounds",
    "arb_from_fraction",
    "diag3",
    "matrix_to_float",
    "sqrt_upper",
    "to_fmpq",
    "to_fraction",
]

#: Working precision of ball arithmetic [bits].  Far above what any bound here needs; the
#: balls stay tiny and comparisons are decided, while arithmetic stays microseconds.
ARB_PRECISION_BITS = 96
ctx.prec = ARB_PRECISION_BITS

Matrix3 = tuple[tuple[Fraction, Fraction, Fraction], ...]
Interval = tuple[Fraction, Fraction]


def diag3(values: Sequence[Fraction]) -> Matrix3:
    """Return the 3x3 diagonal matrix with the given diagonal, as exact rationals."""
    z = Fraction(0)
    a, b, c = values
    return ((a, z, z), (z, b, z), (z, z, c))


def matrix_to_float(matrix: Iterable[Iterable[Fraction]]) -> np.ndarray:
    """Convert a rational matrix to a float ndarray (nearest doubles)."""
    return np.array([[float(x) for x in row] for row in matrix], dtype=float)


def to_fmpq(x: Fraction | int) -> fmpq:
    """A rational as a FLINT rational, exactly."""
    x = Fraction(x)
    return fmpq(x.numerator, x.denominator)


def to_fraction(q: fmpq) -> Fraction:
    """A FLINT rational as a :class:`fractions.Fraction`, exactly."""
    return Fraction(int(q.p), int(q.q))


def arb_from_fraction(q: Fraction) -> arb:
    """Return a ball that contains the rational ``q`` (exact when q is dyadic)."""
    return arb(fmpq(q.numerator, q.denominator))


def _dyadic_to_fraction(x: arb) -> Fraction:
    man, exp = x.man_exp()
    m = int(fmpz(man))
    e = int(fmpz(exp))
    return Fraction(m * 2**e) if e >= 0 else Fraction(m, 2 ** (-e))


def arb_bounds(x: arb) -> Interval:
    """Return rational ``(lo, hi)`` with ``lo ≤ x ≤ hi`` for every point of the ball ``x``.

    Raises
    ------
    ValueError
        If the ball is not finite (an enclosure that failed).
    """
    if not x.is_finite():
        raise ValueError("ball is not finite")
    return _dyadic_to_fraction(x.lower()), _dyadic_to_fraction(x.upper())


def sqrt_upper(q: Fraction) -> Fraction:
    """Return a rational upper bound of √q, tight to about 2⁻¹⁰⁰ relative [same unit as √q]."""
    if q < 0:
        raise ValueError("square root of a negative number")
    if q == 0:
        return Fraction(0)
    return arb_bounds(arb_from_fraction(q).sqrt())[1]
