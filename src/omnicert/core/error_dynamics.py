"""Tracking-error dynamics of controller (29), corrected (docs/paper-errata.md#error-dynamics).

    ė1 = e2
    D ė2 = −(I + K1) e1 − (R + K2 − a G(x2*)) e2 − C(e2) e2

with e = (e1, e2) ∈ R⁶, e1 = q − q_d, e2 = q̇ − q̇_d.  The quadratic term is
C(e2)e2 = a·e23·(e22, −e21, 0), and a·G(s)e2 − C(e2)e2 = a·G(s + e23·ê3)e2 (the third entry of s
only multiplies (−e22, e21, 0) in G), so the whole nonlinear system is

    ė = A(x2*(t) + e23·ê3) e,   A(s) = [[0, I], [−D⁻¹(I + K1), −D⁻¹(R + K2 − a G(s))]],

affine in s: the nonlinearity is the linear system evaluated at the *actual* yaw rate
x23 = x23* + e23.  This factorisation is what lets a Lyapunov search cover C(e2)e2 with an
interval |e23| ≤ b (docs/methods/common-lmi.md#nonlinear-term).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import TypeVar

import numpy as np

from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters, coriolis, matrix_G

__all__ = [
    "error_matrix",
    "error_matrix_exact",
    "error_rhs",
    "per_robot_and_gains",
]


def error_matrix(robot: RobotParameters, gains: Gains, s: np.ndarray) -> np.ndarray:
    """A(s) of the error dynamics for parameter vectors s of shape (..., 3) → (..., 6, 6).

    With s = x2*(t) it is the linearisation along the reference; with s = x2*(t) + e23·ê3 it
    is the exact nonlinear system (module docstring).
    """
    D_inv, a, stiffness, damping = _float_parts(robot, gains)
    s = np.asarray(s, dtype=float)
    out = np.zeros((*s.shape[:-1], 6, 6))
    out[..., :3, 3:] = np.eye(3)
    out[..., 3:, :3] = stiffness
    out[..., 3:, 3:] = -D_inv @ (damping - a * matrix_G(s))
    return out


_T = TypeVar("_T")


def per_robot_and_gains(
    fn: Callable[[RobotParameters, Gains], _T],
) -> Callable[[RobotParameters, Gains], _T]:
    """Cache ``fn(robot, gains)`` (a pure function of the two values) per robot and gains.

    An LRU cache by value, in front of which the same two objects as the last call are
    recognised by identity, without hashing their rationals (analyses call these once per
    matrix, thousands of times per check).  The last objects are held, so their ids cannot be
    reused meanwhile.
    """
    by_value = functools.lru_cache(maxsize=64)(fn)
    last: list[tuple[RobotParameters, Gains, _T]] = []

    @functools.wraps(fn)
    def cached(robot: RobotParameters, gains: Gains) -> _T:
        if last and last[0][0] is robot and last[0][1] is gains:
            return last[0][2]
        value = by_value(robot, gains)
        last[:] = [(robot, gains, value)]
        return value

    return cached


_FloatParts = tuple[np.ndarray, float, np.ndarray, np.ndarray]


@per_robot_and_gains
def _float_parts(robot: RobotParameters, gains: Gains) -> _FloatParts:
    """(D⁻¹, a, −D⁻¹(I + K1), R + K2) as floats, once per robot and gains (pure values).

    :func:`error_matrix` combines them by the same operations as before they were cached, so
    its matrices are the same to the last bit.  The arrays are read-only (shared by callers).
    """
    K1, K2, R = gains.as_float()
    D_inv = np.diag(1.0 / np.diag(robot.inertia))
    stiffness = -D_inv @ (np.eye(3) + K1)
    damping = R + K2
    for m in (D_inv, stiffness, damping):
        m.flags.writeable = False
    return D_inv, float(robot.a), stiffness, damping


def error_rhs(
    robot: RobotParameters, gains: Gains, x2_ref: np.ndarray, e: np.ndarray
) -> np.ndarray:
    """ė of the nonlinear error dynamics at one instant (x2_ref, e of shapes (3,), (6,))."""
    K1, K2, R = gains.as_float()
    D = np.diag(robot.inertia)
    a = float(robot.a)
    e1, e2 = e[:3], e[3:]
    force = -(np.eye(3) + K1) @ e1 - (R + K2 - a * matrix_G(x2_ref)) @ e2 - coriolis(a, e2) @ e2
    return np.concatenate([e2, force / D])


def error_matrix_exact(
    robot: RobotParameters, gains: Gains, s: Sequence[Fraction]
) -> list[list[Fraction]]:
    """A(s) in exact rational arithmetic, from the spec's decimals (for verification)."""
    d = (robot.d1, robot.d1, robot.d3)
    a = robot.a
    s1, s2, s3 = (Fraction(x) for x in s)
    G = ((Fraction(0), -s3, -s2), (s3, Fraction(0), s1), (Fraction(0), Fraction(0), Fraction(0)))
    K1, K2, R = gains.K1, gains.K2, gains.R
    A = [[Fraction(0)] * 6 for _ in range(6)]
    for i in range(3):
        A[i][i + 3] = Fraction(1)
        for j in range(3):
            A[i + 3][j] = -((1 if i == j else 0) + K1[i][j]) / d[i]
            A[i + 3][j + 3] = -(R[i][j] + K2[i][j] - a * G[i][j]) / d[i]
    return A
