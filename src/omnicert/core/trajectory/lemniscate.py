"""The lemniscate-of-Gerono reference (docs/input.md#trajectory-lemniscate)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from flint import arb, ctx

from omnicert.core.trajectory.base import (
    _TWO_PI,
    Ball3,
    Heading,
    Reference,
    ReferenceSample,
    _arb_pi,
    _heading_text,
    angular_period_ball,
    angular_period_cover,
)
from omnicert.numeric.numbers import Interval, arb_from_fraction

__all__ = ["Lemniscate"]


def _maximize_1d(f: Callable[[np.ndarray], np.ndarray], lo: float, hi: float) -> float:
    """Max of a smooth function on [lo, hi] to about machine precision (float, not rigorous).

    A dense grid locates the best sample; golden-section search refines its bracket.
    """
    grid = np.linspace(lo, hi, 8193)
    vals = f(grid)
    j = int(np.argmax(vals))
    a = grid[max(j - 1, 0)]
    b = grid[min(j + 1, grid.size - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = float(f(np.array([c]))[0]), float(f(np.array([d]))[0])
    for _ in range(80):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = float(f(np.array([c]))[0])
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = float(f(np.array([d]))[0])
    return max(float(vals[j]), fc, fd)


def _gerono_g(u: np.ndarray) -> np.ndarray:
    """g(u) = sin u (1 + 2cos²u) / (cos²u + cos²2u), so that φ̇* = −w g(w t) (tangent)."""
    c = np.cos(u)
    out: np.ndarray = np.sin(u) * (1.0 + 2.0 * c * c) / (c * c + np.cos(2.0 * u) ** 2)
    return out


def _gerono_g_prime(u: np.ndarray) -> np.ndarray:
    """g′(u) by the quotient rule: N′ = cos u (6cos²u − 3), Dn′ = −sin 2u − 2 sin 4u."""
    c, s = np.cos(u), np.sin(u)
    num = s * (1.0 + 2.0 * c * c)
    den = c * c + np.cos(2.0 * u) ** 2
    dnum = c * (6.0 * c * c - 3.0)
    dden = -np.sin(2.0 * u) - 2.0 * np.sin(4.0 * u)
    out: np.ndarray = (dnum * den - num * dden) / (den * den)
    return out


def _gerono_tangent_angle(u: np.ndarray, w: float) -> np.ndarray:
    """Continuous angle of the Gerono velocity, starting at its principal value at u = 0.

    The velocity direction is sign(w)·(cos u, cos 2u).  For w > 0 the principal angle
    atan2(cos 2u, cos u) jumps by 2π where cos u < 0 and cos 2u changes sign (u mod 2π = 3π/4,
    5π/4); between those points (where the principal value is positive and u mod 2π lies in
    (π/2, 3π/2)) the continuous angle is the principal one minus 2π.  The net turn over a
    period is zero (a figure eight), so the angle is periodic.
    """
    principal = np.arctan2(np.cos(2.0 * u), np.cos(u))
    um = np.mod(u, _TWO_PI)
    lobe = (um > math.pi / 2.0) & (um < 1.5 * math.pi) & (principal > 0.0)
    psi = principal - _TWO_PI * lobe
    out: np.ndarray = psi if w > 0 else psi - math.pi
    return out


@functools.lru_cache(maxsize=64)
def _lemniscate_balls(w: tuple[int, int], size: tuple[int, int], prec: int) -> tuple[arb, arb, arb]:
    """(w, A·w, A·w²) of a :class:`Lemniscate` as balls at working precision ``prec``.

    As :func:`_circle_balls`: the conversions every ball evaluation made, made once.
    """
    del prec
    rate, A = Fraction(*w), Fraction(*size)
    return arb_from_fraction(rate), arb_from_fraction(A * rate), arb_from_fraction(A * rate**2)


@dataclass(frozen=True, slots=True)
class Lemniscate(Reference):
    """Lemniscate of Gerono x = cx + A sin(w t), y = cy + (A/2) sin(2 w t).

    Parameters
    ----------
    size
        A [m], > 0.
    angular_rate
        w [rad/s], ≠ 0 with tangent heading.
    center
        (cx, cy) [m].
    heading
        ``"tangent"``: the continuous angle of the velocity, φ̇* = −w g(w t) with
        g(u) = sin u (1 + 2cos²u)/(cos²u + cos²2u); or a constant [rad].
    """

    size: Fraction
    angular_rate: Fraction
    center: tuple[Fraction, Fraction] = (Fraction(0), Fraction(0))
    heading: Heading = "tangent"
    kind: str = field(default="lemniscate", init=False)

    def sample(self, t: np.ndarray) -> ReferenceSample:  # noqa: D102
        t = np.asarray(t, dtype=float)
        A, w = float(self.size), float(self.angular_rate)
        u = w * t
        pose = np.empty((t.size, 3))
        vel = np.empty((t.size, 3))
        acc = np.empty((t.size, 3))
        pose[:, 0] = float(self.center[0]) + A * np.sin(u)
        pose[:, 1] = float(self.center[1]) + 0.5 * A * np.sin(2.0 * u)
        vel[:, 0] = A * w * np.cos(u)
        vel[:, 1] = A * w * np.cos(2.0 * u)
        acc[:, 0] = -A * w * w * np.sin(u)
        acc[:, 1] = -2.0 * A * w * w * np.sin(2.0 * u)
        if self.heading == "tangent":
            pose[:, 2] = _gerono_tangent_angle(u, w)
            vel[:, 2] = -w * _gerono_g(u)
            acc[:, 2] = -w * w * _gerono_g_prime(u)
        else:
            pose[:, 2] = float(self.heading)
            vel[:, 2] = 0.0
            acc[:, 2] = 0.0
        return ReferenceSample(t, pose, vel, acc)

    @property
    def period(self) -> float | None:  # noqa: D102
        w = float(self.angular_rate)
        return _TWO_PI / abs(w) if w != 0 else None

    @property
    def sup_planar_speed(self) -> float:
        """ρ* = √2·A·|w|, at u = 0 where cos²u + cos²2u reaches its maximum 2."""
        return math.sqrt(2.0) * float(self.size) * abs(float(self.angular_rate))

    @property
    def sup_yaw_rate(self) -> float:
        """|w|·max|g|, maximised numerically over one half period (g(u + π) = −g(u))."""
        if self.heading != "tangent" or self.angular_rate == 0:
            return 0.0
        return abs(float(self.angular_rate)) * _maximize_1d(
            lambda u: np.abs(_gerono_g(u)), 0.0, math.pi
        )

    @property
    def sup_speed_norm(self) -> float:  # noqa: D102
        A, w = float(self.size), abs(float(self.angular_rate))
        if w == 0:
            return 0.0
        tangent = self.heading == "tangent"

        def norm2(u: np.ndarray) -> np.ndarray:
            planar = (A * w) ** 2 * (np.cos(u) ** 2 + np.cos(2.0 * u) ** 2)
            yaw = (w * _gerono_g(u)) ** 2 if tangent else 0.0
            out: np.ndarray = np.sqrt(planar + yaw)
            return out

        return _maximize_1d(norm2, 0.0, math.pi)

    def describe(self) -> str:  # noqa: D102
        return (
            f"Gerono lemniscate of size {float(self.size):g} m at "
            f"{float(self.angular_rate):g} rad/s, {_heading_text(self.heading)}"
        )

    def _balls(self) -> tuple[arb, arb, arb]:
        """(w, A·w, A·w²) as balls, converted once per working precision (:func:`_circle_balls`)."""
        w, size = self.angular_rate, self.size
        return _lemniscate_balls(
            (w.numerator, w.denominator), (size.numerator, size.denominator), ctx.prec
        )

    def velocity_ball(self, t: arb) -> Ball3:  # noqa: D102
        w, aw, _ = self._balls()
        u = w * t
        cu, c2u = u.cos(), (2 * u).cos()
        if self.heading == "tangent":
            yaw = -w * u.sin() * (1 + 2 * cu * cu) / (cu * cu + c2u * c2u)
        else:
            yaw = arb(0)
        return aw * cu, aw * c2u, yaw

    def acceleration_ball(self, t: arb) -> Ball3:  # noqa: D102
        w, _, aw2 = self._balls()
        u = w * t
        if self.heading == "tangent":
            c, s = u.cos(), u.sin()
            c2, s2, s4 = (2 * u).cos(), (2 * u).sin(), (4 * u).sin()
            num = s * (1 + 2 * c * c)
            den = c * c + c2 * c2
            dnum = c * (6 * c * c - 3)
            dden = -s2 - 2 * s4
            yaw_acc = -(w * w) * (dnum * den - num * dden) / (den * den)
        else:
            yaw_acc = arb(0)
        return -aw2 * u.sin(), -2 * aw2 * (2 * u).sin(), yaw_acc

    def pose_ball(self, t: arb) -> Ball3:  # noqa: D102
        w = arb_from_fraction(self.angular_rate)
        A = arb_from_fraction(self.size)
        u = w * t
        x = arb_from_fraction(self.center[0]) + A * u.sin()
        y = arb_from_fraction(self.center[1]) + A / 2 * (2 * u).sin()
        if self.heading == "tangent":
            mid, rad = t.mid(), t.rad()
            if rad != 0:
                raise ValueError("tangent heading enclosure is only provided at points")
            tf = float(mid)
            phi_float = float(
                _gerono_tangent_angle(
                    np.array([float(self.angular_rate) * tf]), float(self.angular_rate)
                )[0]
            )
            # The principal branch is known exactly; pick the continuous one by the float angle.
            principal = arb.atan2(
                arb_from_fraction(self.angular_rate) * (2 * u).cos(),
                arb_from_fraction(self.angular_rate) * u.cos(),
            )
            turns = round((phi_float - float(principal.mid())) / _TWO_PI)
            phi = principal + 2 * turns * _arb_pi()
        else:
            phi = arb_from_fraction(self.heading)
        return x, y, phi

    def period_ball(self) -> arb | None:  # noqa: D102
        return angular_period_ball(self.angular_rate)

    def time_cover(self) -> list[Interval]:  # noqa: D102
        return angular_period_cover(self.angular_rate, 128)
