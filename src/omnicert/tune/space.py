"""The search space of ``omnicert tune``: gains as a point x of ℝⁿ, as exact decimals.

The variables are the natural logarithms of the diagonal entries of K1, K2 and R (eq. 29), so a
step of x is a relative change of a gain and positivity holds by construction
(docs/howto/tune.md#variables).  With ``--structure symmetric`` each gain also has three
partial correlations z = 0.95·tanh(u) (the canonical parametrisation of a correlation matrix:
C = L Lᵀ with L from z12, z13, z23 has unit diagonal and is positive definite for |z| < 1), and
the gain is G = diag(√g) C diag(√g): positive definite for every x.

Every candidate is rounded to :data:`SIGNIFICANT` significant digits before it is scored, and
the rounded decimals are the exact rationals the spec holds and the tuned file says: what was
proved is what is written.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from decimal import ROUND_HALF_EVEN, Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

from omnicert.core.gains import Definiteness, definiteness_problem
from omnicert.errors import InputError

__all__ = [
    "DEFAULT_BOUNDS",
    "GAIN_NAMES",
    "SIGNIFICANT",
    "GainSpace",
    "Structure",
    "decimal_text",
    "read_bounds",
]

#: The three gains of eq. (29), in the order of x.
GAIN_NAMES = ("K1", "K2", "R")
#: Default range of every diagonal gain entry [SI gain units: N/m, N s/m, N m/rad, N m s/rad].
DEFAULT_BOUNDS = (Fraction(1), Fraction(2000))
#: Significant digits of a tuned gain entry: 0.05 % steps, well below what changes a proof.
SIGNIFICANT = 4
#: Largest |partial correlation| of a symmetric gain: keeps the gain well conditioned.
_Z_MAX = 0.95
#: Off-diagonal entries are rounded to this absolute step [SI] as well (no exponent in YAML).
_OFF_STEP = Decimal("0.001")

Bounds = dict[str, tuple[tuple[Fraction, Fraction], ...]]


class Structure(enum.StrEnum):
    """Which entries of each gain are free (``--structure``)."""

    DIAGONAL = "diagonal"
    SYMMETRIC = "symmetric"


def decimal_text(value: Decimal) -> str:
    """Plain decimal text of ``value``, without exponent or trailing zeros."""
    text = format(value.normalize(), "f")
    return "0" if text in ("-0", "") else text


def _round_significant(value: float, digits: int = SIGNIFICANT) -> Decimal:
    if value == 0.0:
        return Decimal(0)
    exponent = math.floor(math.log10(abs(value))) - digits + 1
    return Decimal(repr(value)).quantize(Decimal(1).scaleb(exponent), rounding=ROUND_HALF_EVEN)


@dataclass(frozen=True, slots=True)
class GainSpace:
    """Map between x and gain matrices, within per-entry bounds.

    Attributes
    ----------
    structure
        :class:`Structure`.
    bounds
        For each gain name, the (lo, hi) range of each of its three diagonal entries [SI].
    """

    structure: Structure
    bounds: Bounds

    @property
    def dimension(self) -> int:
        """Number of variables: 9 (diagonal) or 18 (symmetric)."""
        return 9 if self.structure is Structure.DIAGONAL else 18

    def box(self) -> tuple[list[float], list[float]]:
        """Lower and upper bounds of x (log-gains; correlations' u unbounded in practice)."""
        lo = [math.log(float(b[0])) for g in GAIN_NAMES for b in self.bounds[g]]
        hi = [math.log(float(b[1])) for g in GAIN_NAMES for b in self.bounds[g]]
        if self.structure is Structure.SYMMETRIC:
            lo += [-3.0] * 9
            hi += [3.0] * 9
        return lo, hi

    def clip(self, x: Sequence[float]) -> list[float]:
        """The point x moved into the box."""
        lo, hi = self.box()
        return [min(max(float(v), a), b) for v, a, b in zip(x, lo, hi, strict=True)]

    def to_gains(self, x: Sequence[float]) -> dict[str, list[list[Decimal]]]:
        """The rounded gain matrices of x, as exact decimals (3x3 each)."""
        x = self.clip(x)
        out: dict[str, list[list[Decimal]]] = {}
        for gi, name in enumerate(GAIN_NAMES):
            lo_hi = self.bounds[name]
            diag = []
            for i in range(3):
                d = _round_significant(math.exp(x[3 * gi + i]))
                lo, hi = lo_hi[i]
                d = min(max(d, Decimal(lo.numerator) / lo.denominator), _dec(hi))
                diag.append(d)
            m = [[Decimal(0)] * 3 for _ in range(3)]
            for i in range(3):
                m[i][i] = diag[i]
            if self.structure is Structure.SYMMETRIC:
                z12, z13, z23 = (_Z_MAX * math.tanh(x[9 + 3 * gi + k]) for k in range(3))
                corr = _correlation(z12, z13, z23)
                for i, j in ((0, 1), (0, 2), (1, 2)):
                    v = corr[i][j] * math.sqrt(float(diag[i]) * float(diag[j]))
                    q = _round_significant(v).quantize(_OFF_STEP, rounding=ROUND_HALF_EVEN)
                    m[i][j] = m[j][i] = q
                m = _definite(m)
            out[name] = m
        return out

    def from_gains(self, gains: dict[str, Any]) -> list[float]:
        """The x of exact gain matrices (the start point); off-diagonals fitted by correlations."""
        x: list[float] = []
        mats = {n: [[float(v) for v in row] for row in gains[n]] for n in GAIN_NAMES}
        for name in GAIN_NAMES:
            x += [math.log(max(mats[name][i][i], 1e-12)) for i in range(3)]
        if self.structure is Structure.SYMMETRIC:
            for name in GAIN_NAMES:
                x += _partial_correlations(mats[name])
        return self.clip(x)


def _dec(q: Fraction) -> Decimal:
    return Decimal(q.numerator) / Decimal(q.denominator)


def _correlation(z12: float, z13: float, z23: float) -> list[list[float]]:
    """C = L Lᵀ from partial correlations: unit diagonal, positive definite for |z| < 1."""
    s13 = math.sqrt(1.0 - z13 * z13)
    L = [
        [1.0, 0.0, 0.0],
        [z12, math.sqrt(1.0 - z12 * z12), 0.0],
        [z13, z23 * s13, s13 * math.sqrt(1.0 - z23 * z23)],
    ]
    return [[sum(L[i][k] * L[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def _partial_correlations(m: list[list[float]]) -> list[float]:
    """The u of a symmetric positive definite gain (inverse of :func:`_correlation`)."""
    d = [math.sqrt(m[i][i]) for i in range(3)]
    c = [[m[i][j] / (d[i] * d[j]) for j in range(3)] for i in range(3)]
    z12, z13 = c[0][1], c[0][2]
    denom = math.sqrt(max((1 - z12 * z12) * (1 - z13 * z13), 1e-12))
    z23 = (c[1][2] - z12 * z13) / denom
    lim = _Z_MAX * 0.999
    return [math.atanh(max(min(z / _Z_MAX, lim), -lim)) for z in (z12, z13, z23)]


def _definite(m: list[list[Decimal]]) -> list[list[Decimal]]:
    """m, with its off-diagonals shrunk by tenths until the rounded matrix is positive definite."""
    for step in range(10, -1, -1):
        f = Decimal(step) / 10
        t = [
            [m[i][j] if i == j else (m[i][j] * f).quantize(_OFF_STEP) for j in range(3)]
            for i in range(3)
        ]
        exact = tuple(tuple(Fraction(v) for v in row) for row in t)
        if definiteness_problem(exact, Definiteness.POSITIVE_DEFINITE) is None:  # type: ignore[arg-type]
            return t
    return m  # diagonal with positive entries: never reached


def _bad_bounds(file: str, pos: tuple[int, int] | None, field: str, what: str) -> InputError:
    line, col = pos or (None, None)
    return InputError(
        file,
        line,
        col,
        field,
        what,
        "a mapping of K1, K2, R to [lo, hi] or a list of three [lo, hi], 0 < lo ≤ hi",
    )


def read_bounds(path: str | Path | None) -> Bounds:
    """The per-entry gain bounds of a ``--bounds`` YAML file (docs/howto/tune.md#bounds).

    The file maps each of ``K1``, ``K2``, ``R`` (each optional) to ``[lo, hi]`` for all three
    diagonal entries, or to a list of three ``[lo, hi]``; a gain left out keeps
    :data:`DEFAULT_BOUNDS`.

    Raises
    ------
    InputError
        Naming the file, line and field of the first problem (exit 2).
    """
    out: Bounds = {name: (DEFAULT_BOUNDS,) * 3 for name in GAIN_NAMES}
    if path is None:
        return out
    from omnicert.input.load import read_document

    data, positions, file, _raw = read_document(path)
    if not isinstance(data, dict):
        raise _bad_bounds(file, positions.of(()), "", "the document must be a mapping")
    for key, value in data.items():
        if key not in GAIN_NAMES:
            raise _bad_bounds(file, positions.of((key,), key=True), str(key), "unknown gain")
        out[key] = _entry_bounds(value, file, positions, key)
    return out


def _pair(value: Any, file: str, positions: Any, path: tuple[Any, ...], field: str) -> Any:
    if not isinstance(value, list) or len(value) != 2:
        raise _bad_bounds(file, positions.of(path), field, "must be a pair [lo, hi]")
    lo_hi = []
    for k, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, Fraction | int):
            raise _bad_bounds(file, positions.of((*path, k)), f"{field}[{k}]", "must be a number")
        lo_hi.append(Fraction(v))
    lo, hi = lo_hi
    if not 0 < lo <= hi:
        raise _bad_bounds(file, positions.of(path), field, f"needs 0 < lo ≤ hi, got [{lo}, {hi}]")
    return lo, hi


def _entry_bounds(
    value: Any, file: str, positions: Any, key: str
) -> tuple[tuple[Fraction, Fraction], ...]:
    if isinstance(value, list) and len(value) == 3 and all(isinstance(v, list) for v in value):
        return tuple(
            _pair(v, file, positions, (key, i), f"{key}[{i}]") for i, v in enumerate(value)
        )
    return (_pair(value, file, positions, (key,), key),) * 3
