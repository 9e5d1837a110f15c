"""Controller gains K1, K2, R of eq. (29), exact and validated.

Each gain is a symmetric 3x3 matrix of exact rationals; a list of three numbers in the input is
its diagonal.  docs/input.md#gains: K1 ⪰ 0 (K1 = 0 is the paper's Proposition 6),
K2 ≻ 0 and R ≻ 0; every analysis needs only I + K1 ≻ 0 and R + K2 ≻ 0.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations

import numpy as np

from omnicert.numeric.numbers import Matrix3, matrix_to_float

__all__ = ["Definiteness", "Gains", "definiteness_problem", "is_diagonal"]


def is_diagonal(m: Matrix3) -> bool:
    """Return whether every off-diagonal entry of ``m`` is exactly zero."""
    return all(m[i][j] == 0 for i in range(3) for j in range(3) if i != j)


def _minor(m: Matrix3, idx: tuple[int, ...]) -> Fraction:
    if len(idx) == 1:
        return m[idx[0]][idx[0]]
    if len(idx) == 2:
        i, j = idx
        return m[i][i] * m[j][j] - m[i][j] * m[j][i]
    (a, b, c), (d, e, f), (g, h, k) = m
    return a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g)


class Definiteness(enum.Enum):
    """Definiteness a gain must have (docs/input.md#gains)."""

    POSITIVE_DEFINITE = "positive definite"
    POSITIVE_SEMIDEFINITE = "positive semidefinite"


def definiteness_problem(m: Matrix3, required: Definiteness) -> str | None:
    """Return why the symmetric rational ``m`` is not ``required``-definite, or None if it is.

    Decided exactly: Sylvester's criterion on the leading principal minors for definiteness,
    and on all principal minors for semidefiniteness.  The message reports the smallest
    eigenvalue (float) so that a user sees how far the gain is from admissible.
    """
    if required is Definiteness.POSITIVE_DEFINITE:
        ok = all(_minor(m, tuple(range(k))) > 0 for k in (1, 2, 3))
    else:
        ok = all(_minor(m, idx) >= 0 for k in (1, 2, 3) for idx in combinations(range(3), k))
    if ok:
        return None
    smallest = float(np.linalg.eigvalsh(matrix_to_float(m))[0])
    return f"is not {required.value}: smallest eigenvalue {smallest:.6g}"


@dataclass(frozen=True, slots=True)
class Gains:
    """Gains of the ETEDPOF controller (29), each a symmetric 3x3 rational matrix.

    Parameters
    ----------
    K1
        Position-error gain [N/m on x, y; N m/rad on φ], K1 ⪰ 0.
    K2
        Velocity-error gain [N s/m; N m s/rad], K2 ≻ 0.
    R
        Damping injection of eq. (18) [N s/m; N m s/rad], R ≻ 0.
    """

    K1: Matrix3
    K2: Matrix3
    R: Matrix3

    @property
    def diagonal(self) -> bool:
        """Whether all three gains are diagonal (the paper's setting)."""
        return is_diagonal(self.K1) and is_diagonal(self.K2) and is_diagonal(self.R)

    @property
    def phi_decoupled(self) -> bool:
        """Whether no gain couples the (x, y) rows to the φ row (docs/methods/periodic.md#cascade).

        The gains are symmetric, so the entries ``[0][2]`` and ``[1][2]`` settle it.
        """
        return all(m[i][2] == 0 for m in (self.K1, self.K2, self.R) for i in (0, 1))

    def as_float(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (K1, K2, R) as float arrays."""
        return matrix_to_float(self.K1), matrix_to_float(self.K2), matrix_to_float(self.R)
