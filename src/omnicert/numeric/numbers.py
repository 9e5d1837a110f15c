"""Exact numbers: decimal inputs as rationals, rational matrices, rigorous arb enclosures, text.

The spec keeps every number the user wrote as the exact rational of its decimal text
(``0.03812`` is ``1906/50000``, docs/input.md#exact-inputs), so that verification rebuilds the
problem data exactly instead of trusting the floats a solver saw.  Transcendental values (π,
sin, cos, atan2, square roots) enter verification only as rigorous enclosures computed with
FLINT's ball arithmetic (``flint.arb``), converted here to rational bounds.  Rationals are
written back as exact text: ``p/q`` in certificate files (docs/threat-model.md#format), the
shortest decimal in sweep tables.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from flint import arb, ctx, fmpq, fmpq_mat, fmpz

__all__ = [
    "ARB_PRECISION_BITS",
    "MAX_EXPONENT",
    "MAX_MAGNITUDE",
    "MAX_RATIONAL_DIGITS",
    "MAX_SIGNIFICANT_DIGITS",
    "MIN_POSITIVE",
    "Interval",
    "Matrix3",
    "arb_bounds",
    "arb_from_fraction",
    "diag3",
    "exact_text",
    "matrix_to_float",
    "parse_decimal",
    "parse_rational",
    "rational_matrix_text",
    "rational_text",
    "read_rational",
    "read_rational_matrix",
    "sqrt_upper",
    "to_fmpq",
    "to_fraction",
]

#: Working precision of ball arithmetic [bits].  Far above what any bound here needs; the
#: balls stay tiny and comparisons are decided, while arithmetic stays microseconds.
ARB_PRECISION_BITS = 96
ctx.prec = ARB_PRECISION_BITS

#: Largest magnitude of any number in the input [SI].  Far beyond any robot, and small enough
#: that squares and products of inputs (a = 3I_φ/(2r²), (a·n*)², speed factors up to 100) stay
#: finite floats: without it, 1e400 or a radius of 1e-400 crashed the analyses with an
#: OverflowError (exit 4) instead of an input error (docs/input.md#number-limits).
MAX_MAGNITUDE = Fraction(10**9)
#: Smallest value of a quantity that must be positive [SI] (1/MAX_MAGNITUDE, same reason).
MIN_POSITIVE = Fraction(1, 10**9)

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


# -------------------------------------------------------------------------------------------
# Bounded parsing of number text (docs/input-limits.md)
# -------------------------------------------------------------------------------------------

#: Most significant digits of a decimal number in an input file.  A double carries 17; 100
#: leaves room for any exact constant a user may paste, and keeps every exact rational of the
#: problem data small.
MAX_SIGNIFICANT_DIGITS = 100
#: Largest |decimal exponent| of a number in an input file, as written and of its leading digit
#: (1e300 is the largest power of ten below the double range).  Without it ``1e99999999`` (20
#: bytes) asked for the exact integer 10^99999999 and hung.
MAX_EXPONENT = 300
#: Most digits of the numerator or denominator of a "p/q" rational in a certificate file.  The
#: committed certificates use at most 354; Python refuses to convert integers beyond 4300
#: digits.
MAX_RATIONAL_DIGITS = 4000

_DECIMAL = re.compile(r"([+-]?)(\d*)(?:\.(\d*))?(?:[eE]([+-]?\d+))?", re.ASCII)
_RATIONAL = re.compile(r"\s*([+-]?\d+)\s*(?:/\s*(\d+)\s*)?", re.ASCII)


def parse_decimal(
    text: str,
    max_digits: int = MAX_SIGNIFICANT_DIGITS,
    max_exponent: int = MAX_EXPONENT,
) -> Fraction:
    """The exact rational of a decimal text such as ``-9.58``, ``1e-3`` or ``.5``, bounded.

    The digit count and the exponent are checked on the text, before any big number is built,
    so that no input can make the conversion slow.

    Raises
    ------
    ValueError
        When the text is not a decimal number, or exceeds ``max_digits`` significant digits, or
        its exponent (as written, or of its leading digit) exceeds ``max_exponent`` in size; the
        message says which and what is allowed.
    """
    m = _DECIMAL.fullmatch(text.strip())
    if m is None or not (m.group(2) or m.group(3)):
        raise ValueError("is not a decimal number (allowed: e.g. 9.58, -0.5, 1e-3)")
    sign, whole, frac, exp_text = m.group(1), m.group(2) or "", m.group(3) or "", m.group(4)
    allowed = f"(allowed: |exponent| ≤ {max_exponent})"
    too = "too small in size" if exp_text is not None and exp_text.startswith("-") else "too large"
    if exp_text is not None and len(exp_text.lstrip("+-").lstrip("0")) > len(str(max_exponent)):
        raise ValueError(f"is {too}: its exponent is beyond ±{max_exponent} {allowed}")
    exponent = int(exp_text) if exp_text is not None else 0
    if abs(exponent) > max_exponent:
        raise ValueError(f"is {too}: its exponent is beyond ±{max_exponent} {allowed}")
    digits = (whole + frac).lstrip("0")
    if len(digits) > max_digits:
        raise ValueError(f"has {len(digits)} significant digits (allowed: at most {max_digits})")
    if not digits:
        return Fraction(0)
    # value = int(digits) · 10^(exponent − len(frac)); its leading digit sits at 10^lead.
    scale = exponent - len(frac)
    lead = scale + len(digits) - 1
    if abs(lead) > max_exponent:
        size = "too large" if lead > 0 else "too small in size"
        raise ValueError(
            f"is {size}: of magnitude 1e{lead} (allowed: magnitudes between 1e-{max_exponent} "
            f"and 1e{max_exponent})"
        )
    mantissa = int(digits) * (-1 if sign == "-" else 1)
    return Fraction(mantissa * 10**scale) if scale >= 0 else Fraction(mantissa, 10**-scale)


def parse_rational(text: str, max_digits: int = MAX_RATIONAL_DIGITS) -> Fraction:
    """The rational of a text ``p/q`` or ``p`` (integers), with at most ``max_digits`` digits each.

    Raises
    ------
    ValueError
        When the text is not of that form, has too many digits, or q is 0.
    """
    m = _RATIONAL.fullmatch(text)
    if m is None:
        raise ValueError("is not a rational p/q")
    p, q = m.group(1), m.group(2)
    if len(p.lstrip("+-")) > max_digits or (q is not None and len(q) > max_digits):
        raise ValueError(f"has more than {max_digits} digits in p or q")
    if q is not None and int(q) == 0:
        raise ValueError("has the denominator 0")
    return Fraction(int(p), int(q) if q is not None else 1)


def read_rational(x: Any, where: str, error: Callable[[str], Exception]) -> Fraction:
    """A document's exact rational: text ``p/q`` (:func:`parse_rational`) or an integer.

    Anything else raises ``error(message)``, the message starting with ``where`` (a field path
    of the document that is being read, e.g. a certificate file).
    """
    if not isinstance(x, str | int) or isinstance(x, bool):
        raise error(f"{where}: expected an exact rational as text")
    try:
        return parse_rational(x) if isinstance(x, str) else Fraction(x)
    except ValueError as exc:
        raise error(f"{where}: {str(x)[:40]!r} {exc}") from None


def read_rational_matrix(
    rows: Any, n: int, where: str, error: Callable[[str], Exception]
) -> fmpq_mat:
    """A document's n×n matrix of exact rationals (a list of n lists of n :func:`read_rational`)."""
    if (
        not isinstance(rows, list)
        or len(rows) != n
        or any(not isinstance(r, list) or len(r) != n for r in rows)
    ):
        raise error(f"{where}: must be a {n}x{n} list of rationals")
    out = fmpq_mat(n, n)
    for i in range(n):
        for j in range(n):
            q = read_rational(rows[i][j], where, error)
            out[i, j] = fmpq(q.numerator, q.denominator)
    return out


# -------------------------------------------------------------------------------------------
# Exact text of rationals
# -------------------------------------------------------------------------------------------


def rational_text(x: Fraction | fmpq | int) -> str:
    """A rational as the text :func:`parse_rational` reads: ``p/q``, or ``p`` for an integer."""
    if isinstance(x, fmpq):
        p, q = int(x.p), int(x.q)
    else:
        p, q = x.numerator, x.denominator
    return f"{p}/{q}" if q != 1 else str(p)


def rational_matrix_text(M: fmpq_mat) -> list[list[str]]:
    """A rational matrix as rows of :func:`rational_text` (read back by read_rational_matrix)."""
    return [[rational_text(M[i, j]) for j in range(M.ncols())] for i in range(M.nrows())]


def exact_text(q: Fraction) -> str:
    """Shortest exact text of a rational: a terminating decimal when there is one, else p/q."""
    if q.denominator == 1:
        return str(q.numerator)
    d, twos, fives = q.denominator, 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1:
        return f"{q.numerator}/{q.denominator}"
    digits = max(twos, fives)
    scaled = abs(q.numerator * 10**digits // q.denominator)
    s = str(scaled).rjust(digits + 1, "0")
    sign = "-" if q < 0 else ""
    return f"{sign}{s[:-digits]}.{s[-digits:]}".rstrip("0").rstrip(".")
