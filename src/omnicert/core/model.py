"""Robot model (4) of the (3,0) omnidirectional robot, with the corrections of docs/paper-errata.md.

All formulas follow docs/paper-errata.md (#model, #property-1, #section-3-1); the paper's
typos are noted where the code departs from the printed text.  Pure functions; no I/O.

References
----------
[1] The paper, Section 2.1, eq. (4) and Properties 1-2.
[2] docs/paper-errata.md, sections #model, #property-1 and #section-3-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from omnicert.numeric.numbers import Matrix3, diag3

__all__ = [
    "RobotParameters",
    "coriolis",
    "coriolis_alt",
    "input_matrix",
    "input_matrix_inverse",
    "matrix_F",
    "matrix_G",
]

_SQRT3_2 = math.sqrt(3.0) / 2.0


@dataclass(frozen=True, slots=True)
class RobotParameters:
    """Physical parameters of the robot, exact as the user wrote them.

    Parameters
    ----------
    mass
        M_p, the vehicle mass [kg].
    yaw_inertia
        I_p, the vehicle's moment of inertia about the vertical axis [kg m²] (not given in
        the paper).
    wheel_inertia
        I_φ, each wheel's moment of inertia about its axle [kg m²] (the paper's scalar "I_r").
    wheel_radius
        r [m].
    wheel_distance
        L, the distance from the centre to each wheel [m].
    wheel_angle_deg
        δ [deg]; the model's D is constant only at 30° (docs/paper-errata.md#model), the only value
        accepted.
    """

    mass: Fraction
    yaw_inertia: Fraction
    wheel_inertia: Fraction
    wheel_radius: Fraction
    wheel_distance: Fraction
    wheel_angle_deg: Fraction = Fraction(30)

    @property
    def a(self) -> Fraction:
        """A = 3 I_φ / (2 r²) [kg] (eq. (4); docs/paper-errata.md#model), exact."""
        return 3 * self.wheel_inertia / (2 * self.wheel_radius**2)

    @property
    def d1(self) -> Fraction:
        """d1 = M_p + 3 I_φ / (2 r²) = M_p + a [kg] (eq. (4)), exact."""
        return self.mass + self.a

    @property
    def d3(self) -> Fraction:
        """d3 = I_p + 3 I_φ L² / r² [kg m²] (eq. (4)), exact."""
        return (
            self.yaw_inertia
            + 3 * self.wheel_inertia * self.wheel_distance**2 / self.wheel_radius**2
        )

    @property
    def inertia_exact(self) -> Matrix3:
        """D = diag(d1, d1, d3) of eq. (4), exact [kg, kg, kg m²]."""
        return diag3((self.d1, self.d1, self.d3))

    @property
    def inertia(self) -> np.ndarray:
        """D = diag(d1, d1, d3) of eq. (4) as floats."""
        return np.diag([float(self.d1), float(self.d1), float(self.d3)])


def coriolis(a: float, qdot: np.ndarray) -> np.ndarray:
    """C(q̇) = a [[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]] of eq. (4), for q̇ of shape (..., 3).

    Notes
    -----
    The paper prints C(q) with φ; docs/paper-errata.md#model shows φ̇ is meant.
    """
    qdot = np.asarray(qdot, dtype=float)
    out = np.zeros((*qdot.shape[:-1], 3, 3))
    out[..., 0, 1] = a * qdot[..., 2]
    out[..., 1, 0] = -a * qdot[..., 2]
    return out


def coriolis_alt(a: float, v: np.ndarray) -> np.ndarray:
    """C_a(v) = (a/2) [[0, v3, v2], [−v3, 0, −v1], [−v2, v1, 0]] of Property 1 (skew).

    Notes
    -----
    The paper prints 'y' in the (1, 3) entry; docs/paper-errata.md#property-1 shows ẏ is
    meant.  C_a(v) v = C(v) v, but C_a(v) w ≠ C_a(w) v: evaluate it with the same vector in both
    slots.
    """
    v = np.asarray(v, dtype=float)
    h = a / 2.0
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1] = h * v[..., 2]
    out[..., 0, 2] = h * v[..., 1]
    out[..., 1, 0] = -h * v[..., 2]
    out[..., 1, 2] = -h * v[..., 0]
    out[..., 2, 0] = -h * v[..., 1]
    out[..., 2, 1] = h * v[..., 0]
    return out


def matrix_F(s: np.ndarray) -> np.ndarray:
    """F(s) = [[0, 0, s2], [0, 0, −s1], [s2, −s1, 0]] (the paper's Section 3.3).

    ‖F(s)‖₂ = √(s1² + s2²), the planar speed.  R22* = R + (a/2) F(x2*)
    (docs/paper-errata.md#section-3-1).
    """
    s = np.asarray(s, dtype=float)
    out = np.zeros((*s.shape[:-1], 3, 3))
    out[..., 0, 2] = s[..., 1]
    out[..., 1, 2] = -s[..., 0]
    out[..., 2, 0] = s[..., 1]
    out[..., 2, 1] = -s[..., 0]
    return out


def matrix_G(s: np.ndarray) -> np.ndarray:
    """G(s) = [[0, −s3, −s2], [s3, 0, s1], [0, 0, 0]] (the paper's Section 3.3).

    ‖G(s)‖₂ = ‖s‖, and sym(G) = −F/2 (docs/paper-errata.md#section-3-1).
    """
    s = np.asarray(s, dtype=float)
    out = np.zeros((*s.shape[:-1], 3, 3))
    out[..., 0, 1] = -s[..., 2]
    out[..., 0, 2] = -s[..., 1]
    out[..., 1, 0] = s[..., 2]
    out[..., 1, 2] = s[..., 0]
    return out


def input_matrix(params: RobotParameters, phi: np.ndarray | float) -> np.ndarray:
    """B(φ) of eq. (4) at δ = 30°, for φ of any shape (returns shape (..., 3, 3)) [1/m].

    B(φ) = (1/r) [[−sin(δ+φ), −sin(δ−φ), cos φ], [cos(δ+φ), −cos(δ−φ), sin φ], [L, L, L]].
    """
    phi = np.asarray(phi, dtype=float)
    r = float(params.wheel_radius)
    L = float(params.wheel_distance)
    d = math.radians(float(params.wheel_angle_deg))
    out = np.empty((*phi.shape, 3, 3))
    out[..., 0, 0] = -np.sin(d + phi)
    out[..., 0, 1] = -np.sin(d - phi)
    out[..., 0, 2] = np.cos(phi)
    out[..., 1, 0] = np.cos(d + phi)
    out[..., 1, 1] = -np.cos(d - phi)
    out[..., 1, 2] = np.sin(phi)
    out[..., 2, :] = L
    return out / r


def input_matrix_inverse(params: RobotParameters, phi: np.ndarray | float) -> np.ndarray:
    """B⁻¹(φ) = r J1 R(φ) diag(2/3, 2/3, 1/(3L²)) in closed form (docs/paper-errata.md#model) [m].

    J1 = [[−½, √3/2, L], [−½, −√3/2, L], [1, 0, L]] and R(φ) the rotation of eq. (1).
    """
    phi = np.asarray(phi, dtype=float)
    r = float(params.wheel_radius)
    L = float(params.wheel_distance)
    c, s = np.cos(phi), np.sin(phi)
    # Row i of J1 R(φ) is (j_i1 c − j_i2 s, j_i1 s + j_i2 c, L); scale the columns by
    # (2/3, 2/3, 1/(3L²)).
    j = ((-0.5, _SQRT3_2), (-0.5, -_SQRT3_2), (1.0, 0.0))
    out = np.empty((*phi.shape, 3, 3))
    for i, (j1, j2) in enumerate(j):
        out[..., i, 0] = (j1 * c - j2 * s) * (2.0 / 3.0)
        out[..., i, 1] = (j1 * s + j2 * c) * (2.0 / 3.0)
        out[..., i, 2] = L / (3.0 * L * L)
    return r * out
