"""A reference run k times faster: x2* ↦ k·x2*(k t) (docs/verdicts.md#speed-margin)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from flint import arb

from omnicert.core.trajectory.base import Ball3, Reference, ReferenceSample
from omnicert.numeric.numbers import Interval, arb_from_fraction

__all__ = ["TimeScaled"]


@dataclass(frozen=True, slots=True)
class TimeScaled(Reference):
    """The reference ``base`` run ``factor`` times faster: x1*(t) = base(k t), x2* = k·base′(k t).

    Parameters
    ----------
    base
        The declared reference.
    factor
        k > 0, the speed factor of docs/verdicts.md#speed-margin.
    """

    base: Reference
    factor: Fraction
    kind: str = field(default="scaled", init=False)

    def sample(self, t: np.ndarray) -> ReferenceSample:  # noqa: D102
        k = float(self.factor)
        t = np.asarray(t, dtype=float)
        s = self.base.sample(k * t)
        return ReferenceSample(t, s.pose, k * s.velocity, k * k * s.acceleration)

    def sampler(self) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:  # noqa: D102
        k = float(self.factor)
        base = self.base.sampler()

        def one(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            pose, vel, acc = base(k * t)
            return pose, k * vel, (k * k) * acc

        return one

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:  # noqa: D102
        k = float(self.factor)
        out: np.ndarray = self.base.breakpoints(k * t0, k * t1) / k
        return out[(out > t0) & (out < t1)]

    @property
    def period(self) -> float | None:  # noqa: D102
        p = self.base.period
        return None if p is None else p / float(self.factor)

    @property
    def start_time(self) -> float:  # noqa: D102
        return self.base.start_time / float(self.factor)

    @property
    def moving_end(self) -> float | None:  # noqa: D102
        end = self.base.moving_end
        return None if end is None else end / float(self.factor)

    @property
    def sup_speed_norm(self) -> float:  # noqa: D102
        return float(self.factor) * self.base.sup_speed_norm

    @property
    def sup_planar_speed(self) -> float:  # noqa: D102
        return float(self.factor) * self.base.sup_planar_speed

    @property
    def sup_yaw_rate(self) -> float:  # noqa: D102
        return float(self.factor) * self.base.sup_yaw_rate

    def describe(self) -> str:  # noqa: D102
        return f"{self.base.describe()}, run {float(self.factor):g}× faster"

    def _k(self) -> arb:
        return arb_from_fraction(self.factor)

    def velocity_ball(self, t: arb) -> Ball3:  # noqa: D102
        k = self._k()
        v = self.base.velocity_ball(k * t)
        return k * v[0], k * v[1], k * v[2]

    def acceleration_ball(self, t: arb) -> Ball3:  # noqa: D102
        k = self._k()
        a = self.base.acceleration_ball(k * t)
        return k * k * a[0], k * k * a[1], k * k * a[2]

    def pose_ball(self, t: arb) -> Ball3:  # noqa: D102
        return self.base.pose_ball(self._k() * t)

    def period_ball(self) -> arb | None:  # noqa: D102
        T = self.base.period_ball()
        return None if T is None else T / self._k()

    def time_cover(self) -> list[Interval]:  # noqa: D102
        return [(lo / self.factor, hi / self.factor) for lo, hi in self.base.time_cover()]

    def sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:  # noqa: D102
        n, p, y = self.base.sup_bounds()
        return self.factor * n, self.factor * p, self.factor * y

    def support_upper(self, normal: Sequence[Fraction]) -> Fraction:  # noqa: D102
        return self.factor * self.base.support_upper(normal)

    def planar_velocity_circle(self) -> tuple[Fraction, Fraction] | None:  # noqa: D102
        c = self.base.planar_velocity_circle()
        return None if c is None else (self.factor * c[0], self.factor * c[1])

    def constant_velocity(self) -> tuple[Fraction, Fraction, Fraction] | None:  # noqa: D102
        v = self.base.constant_velocity()
        return None if v is None else (self.factor * v[0], self.factor * v[1], self.factor * v[2])
