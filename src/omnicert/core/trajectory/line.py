"""The straight-line reference (docs/input.md#trajectory-line)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from flint import arb

from omnicert.core.trajectory.base import Ball3, Reference, ReferenceSample, _heading_text
from omnicert.numeric.numbers import Interval, arb_from_fraction, sqrt_upper

__all__ = ["Line"]


@dataclass(frozen=True, slots=True)
class Line(Reference):
    """Straight line at constant velocity, constant heading.

    Parameters
    ----------
    start
        (x0, y0) [m] at t = 0.
    velocity
        (vx, vy) [m/s].
    heading
        φ* [rad], a number (docs/input.md#trajectory-line: a number only).
    """

    start: tuple[Fraction, Fraction]
    velocity: tuple[Fraction, Fraction]
    heading: Fraction = Fraction(0)
    kind: str = field(default="line", init=False)

    def sample(self, t: np.ndarray) -> ReferenceSample:  # noqa: D102
        t = np.asarray(t, dtype=float)
        vx, vy = float(self.velocity[0]), float(self.velocity[1])
        pose = np.empty((t.size, 3))
        pose[:, 0] = float(self.start[0]) + vx * t
        pose[:, 1] = float(self.start[1]) + vy * t
        pose[:, 2] = float(self.heading)
        vel = np.tile([vx, vy, 0.0], (t.size, 1))
        return ReferenceSample(t, pose, vel, np.zeros((t.size, 3)))

    @property
    def period(self) -> float | None:  # noqa: D102
        return None

    @property
    def sup_planar_speed(self) -> float:  # noqa: D102
        return math.hypot(float(self.velocity[0]), float(self.velocity[1]))

    @property
    def sup_yaw_rate(self) -> float:  # noqa: D102
        return 0.0

    @property
    def sup_speed_norm(self) -> float:  # noqa: D102
        return self.sup_planar_speed

    def describe(self) -> str:  # noqa: D102
        return (
            f"line at velocity ({float(self.velocity[0]):g}, {float(self.velocity[1]):g}) m/s, "
            f"{_heading_text(self.heading)}"
        )

    def velocity_ball(self, t: arb) -> Ball3:  # noqa: D102
        return (arb_from_fraction(self.velocity[0]), arb_from_fraction(self.velocity[1]), arb(0))

    def acceleration_ball(self, t: arb) -> Ball3:  # noqa: D102
        return arb(0), arb(0), arb(0)

    def pose_ball(self, t: arb) -> Ball3:  # noqa: D102
        return (
            arb_from_fraction(self.start[0]) + arb_from_fraction(self.velocity[0]) * t,
            arb_from_fraction(self.start[1]) + arb_from_fraction(self.velocity[1]) * t,
            arb_from_fraction(self.heading),
        )

    def time_cover(self) -> list[Interval]:  # noqa: D102
        return [(Fraction(0), Fraction(0))]

    def sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:  # noqa: D102
        planar = sqrt_upper(self.velocity[0] ** 2 + self.velocity[1] ** 2)
        return planar, planar, Fraction(0)

    def support_upper(self, normal: Sequence[Fraction]) -> Fraction:  # noqa: D102
        return Fraction(normal[0]) * self.velocity[0] + Fraction(normal[1]) * self.velocity[1]

    def constant_velocity(self) -> tuple[Fraction, Fraction, Fraction] | None:  # noqa: D102
        return (self.velocity[0], self.velocity[1], Fraction(0))
