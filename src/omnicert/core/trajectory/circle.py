"""The circle reference (docs/input.md#trajectory-circle)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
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
from omnicert.numeric.numbers import Interval, arb_from_fraction, sqrt_upper

__all__ = ["Circle"]


@functools.lru_cache(maxsize=64)
def _circle_balls(
    phase: tuple[int, int], w: tuple[int, int], radius: tuple[int, int], tangent: bool, prec: int
) -> tuple[arb, arb, arb, arb, arb]:
    """(θ0, w, ρw, yaw rate, ρw²) of a :class:`Circle` as balls, at working precision ``prec``.

    The rationals come as (numerator, denominator) pairs (cheap to hash, unlike Fractions).  The
    same conversions as at every call (:func:`~omnicert.numeric.numbers.arb_from_fraction` rounds
    to the working precision, hence ``prec`` in the key), made once: the branch and bound of
    :func:`rigorous_sup` calls the balls thousands of times.
    """
    del prec
    th, rate, rho = Fraction(*phase), Fraction(*w), Fraction(*radius)
    return (
        arb_from_fraction(th),
        arb_from_fraction(rate),
        arb_from_fraction(rho * rate),
        arb_from_fraction(rate if tangent else Fraction(0)),
        arb_from_fraction(rho * rate**2),
    )


@dataclass(frozen=True, slots=True)
class Circle(Reference):
    """Circle x = cx + ρ cos(θ0 + w t), y = cy + ρ sin(θ0 + w t) (paper, Section 4).

    Parameters
    ----------
    radius
        ρ [m], > 0.
    angular_rate
        w [rad/s]; the sign sets the direction.
    center
        (cx, cy) [m].
    phase
        θ0 [rad].
    heading
        ``"tangent"``: φ*(t) = θ0 + w t + sign(w)·π/2 (docs/input.md#heading-tangent); or a
        constant [rad].
    """

    radius: Fraction
    angular_rate: Fraction
    center: tuple[Fraction, Fraction] = (Fraction(0), Fraction(0))
    phase: Fraction = Fraction(0)
    heading: Heading = "tangent"
    kind: str = field(default="circle", init=False)

    def sample(self, t: np.ndarray) -> ReferenceSample:  # noqa: D102
        t = np.asarray(t, dtype=float)
        rho, w = float(self.radius), float(self.angular_rate)
        u = float(self.phase) + w * t
        c, s = np.cos(u), np.sin(u)
        pose = np.empty((t.size, 3))
        vel = np.empty((t.size, 3))
        acc = np.empty((t.size, 3))
        pose[:, 0] = float(self.center[0]) + rho * c
        pose[:, 1] = float(self.center[1]) + rho * s
        vel[:, 0] = -rho * w * s
        vel[:, 1] = rho * w * c
        acc[:, 0] = -rho * w * w * c
        acc[:, 1] = -rho * w * w * s
        if self.heading == "tangent":
            pose[:, 2] = u + math.copysign(math.pi / 2.0, w)
            vel[:, 2] = w
        else:
            pose[:, 2] = float(self.heading)
            vel[:, 2] = 0.0
        acc[:, 2] = 0.0
        return ReferenceSample(t, pose, vel, acc)

    def sampler(self) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """:meth:`sample` at one time, with the parameters converted to floats once."""
        rho, w = float(self.radius), float(self.angular_rate)
        cx, cy, u0 = float(self.center[0]), float(self.center[1]), float(self.phase)
        tangent = self.heading == "tangent"
        offset = math.copysign(math.pi / 2.0, w) if tangent else float(self.heading)
        yaw_rate = w if tangent else 0.0
        array = np.array

        def one(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            u = u0 + w * t
            c, s = math.cos(u), math.sin(u)
            heading = u + offset if tangent else offset
            return (
                array((cx + rho * c, cy + rho * s, heading)),
                array((-rho * w * s, rho * w * c, yaw_rate)),
                array((-rho * w * w * c, -rho * w * w * s, 0.0)),
            )

        return one

    @property
    def period(self) -> float | None:  # noqa: D102
        w = float(self.angular_rate)
        return _TWO_PI / abs(w) if w != 0 else None

    @property
    def sup_planar_speed(self) -> float:  # noqa: D102
        return float(self.radius * abs(self.angular_rate))

    @property
    def sup_yaw_rate(self) -> float:  # noqa: D102
        return float(abs(self.angular_rate)) if self.heading == "tangent" else 0.0

    @property
    def sup_speed_norm(self) -> float:  # noqa: D102
        return math.hypot(self.sup_planar_speed, self.sup_yaw_rate)

    def describe(self) -> str:  # noqa: D102
        return (
            f"circle of radius {float(self.radius):g} m at {float(self.angular_rate):g} rad/s, "
            f"{_heading_text(self.heading)}"
        )

    def _balls(self) -> tuple[arb, arb, arb, arb, arb]:
        """(θ0, w, ρw, yaw rate, ρw²) as balls, converted once per working precision."""
        th, w, rho = self.phase, self.angular_rate, self.radius
        return _circle_balls(
            (th.numerator, th.denominator),
            (w.numerator, w.denominator),
            (rho.numerator, rho.denominator),
            self.heading == "tangent",
            ctx.prec,
        )

    def _u(self, t: arb) -> arb:
        phase, w = self._balls()[:2]
        return phase + w * t

    def velocity_ball(self, t: arb) -> Ball3:  # noqa: D102
        u = self._u(t)
        _, _, rw, yaw, _ = self._balls()
        return -rw * u.sin(), rw * u.cos(), yaw

    def acceleration_ball(self, t: arb) -> Ball3:  # noqa: D102
        u = self._u(t)
        rw2 = self._balls()[4]
        return -rw2 * u.cos(), -rw2 * u.sin(), arb(0)

    def pose_ball(self, t: arb) -> Ball3:  # noqa: D102
        u = self._u(t)
        rho = arb_from_fraction(self.radius)
        x = arb_from_fraction(self.center[0]) + rho * u.cos()
        y = arb_from_fraction(self.center[1]) + rho * u.sin()
        if self.heading == "tangent":
            half_pi = _arb_pi() / 2
            phi = u + (half_pi if self.angular_rate > 0 else -half_pi)
        else:
            phi = arb_from_fraction(self.heading)
        return x, y, phi

    def period_ball(self) -> arb | None:  # noqa: D102
        return angular_period_ball(self.angular_rate)

    def time_cover(self) -> list[Interval]:  # noqa: D102
        return angular_period_cover(self.angular_rate, 64)

    def sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:  # noqa: D102
        planar = self.radius * abs(self.angular_rate)
        yaw = abs(self.angular_rate) if self.heading == "tangent" else Fraction(0)
        return sqrt_upper(planar**2 + yaw**2), planar, yaw

    def support_upper(self, normal: Sequence[Fraction]) -> Fraction:
        """sup_t nᵀx2*(t) = ρ|w|·‖(n1, n2)‖ + n3·φ̇*, exactly up to the square root's bound."""
        n1, n2, n3 = (Fraction(c) for c in normal)
        planar = self.radius * abs(self.angular_rate)
        yaw = self.angular_rate if self.heading == "tangent" else Fraction(0)
        if planar == 0:
            return n3 * yaw
        return sqrt_upper(planar**2 * (n1**2 + n2**2)) + n3 * yaw

    def planar_velocity_circle(self) -> tuple[Fraction, Fraction] | None:  # noqa: D102
        yaw = self.angular_rate if self.heading == "tangent" else Fraction(0)
        return self.radius * abs(self.angular_rate), yaw

    def constant_velocity(self) -> tuple[Fraction, Fraction, Fraction] | None:  # noqa: D102
        if self.angular_rate == 0:
            return (Fraction(0), Fraction(0), Fraction(0))
        return None
