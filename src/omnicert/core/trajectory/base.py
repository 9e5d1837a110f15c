"""The reference trajectory interface: float samples, sup norms and rigorous enclosures.

Only the reference velocity x2*(t) enters the tracking-error dynamics (docs/verdicts.md#claim);
each shape of docs/input.md#trajectory is one :class:`Reference` subclass in its own module of
:mod:`omnicert.core.trajectory`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

import numpy as np
from flint import arb

from omnicert.core.trajectory.bounds import rigorous_sup
from omnicert.numeric.numbers import Interval, arb_bounds, arb_from_fraction, sqrt_upper

__all__ = ["Heading", "Reference", "ReferenceSample", "arb_interval"]

Heading = Literal["tangent"] | Fraction
Ball3 = tuple[arb, arb, arb]
Box3 = tuple[Interval, Interval, Interval]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True)
class ReferenceSample:
    """Reference values at times ``t`` (shape (n,)): arrays of shape (n, 3).

    Attributes
    ----------
    t
        Times [s].
    pose
        x1* = (x*, y*, φ*) [m, m, rad]; φ* unwrapped (continuous).
    velocity
        x2* = q̇_d [m/s, m/s, rad/s] (world frame).
    acceleration
        ẋ2* = q̈_d [m/s², m/s², rad/s²].
    """

    t: np.ndarray
    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


# Balls are squared by multiplication, never with ``**``: python-flint's arb power goes through
# exp/log and returns NaN for a ball whose midpoint is exactly 0 (e.g. the difference of two
# equal balls).


def arb_interval(lo: Fraction, hi: Fraction) -> arb:
    """Return a ball containing the closed rational interval [lo, hi]."""
    return arb_from_fraction(lo).union(arb_from_fraction(hi))


def _arb_pi() -> arb:
    return arb.pi()


def angular_period_ball(angular_rate: Fraction) -> arb | None:
    """The period 2π/|w| of a reference turning at ``angular_rate`` w, as a ball; None at w = 0."""
    if angular_rate == 0:
        return None
    return 2 * _arb_pi() / arb_from_fraction(abs(angular_rate))


def angular_period_cover(angular_rate: Fraction, pieces: int) -> list[Interval]:
    """``pieces`` equal rational intervals covering one period 2π/|w| (from above); [0, 0] at w = 0.

    Covering more than a period only repeats values, so the period's upper bound is used.
    """
    if angular_rate == 0:
        return [(Fraction(0), Fraction(0))]
    t_hi = arb_bounds(2 * _arb_pi() / arb_from_fraction(abs(angular_rate)))[1]
    return [(t_hi * j / pieces, t_hi * (j + 1) / pieces) for j in range(pieces)]


class Reference(ABC):
    """A reference trajectory; subclasses are frozen dataclasses of exact parameters."""

    __slots__ = ()
    kind: str

    # ---- float evaluation -------------------------------------------------------------------
    @abstractmethod
    def sample(self, t: np.ndarray) -> ReferenceSample:
        """Evaluate x1*, x2*, ẋ2* at the times ``t`` [s] (vectorised)."""

    @property
    @abstractmethod
    def period(self) -> float | None:
        """Period of x2*(t) [s], or None when the reference is not periodic."""

    @property
    def start_time(self) -> float:
        """Time at which the reference starts and the robot is released [s]."""
        return 0.0

    @property
    def moving_end(self) -> float | None:
        """Time after which an aperiodic reference holds still [s]; None if it never does."""
        return None

    @property
    @abstractmethod
    def sup_speed_norm(self) -> float:
        """n* = sup_t ‖x2*(t)‖ [SI, m/s and rad/s mixed as in the paper]."""

    @property
    @abstractmethod
    def sup_planar_speed(self) -> float:
        """ρ* = sup_t √(x21*² + x22*²) [m/s]."""

    @property
    @abstractmethod
    def sup_yaw_rate(self) -> float:
        """sup_t |φ̇*(t)| [rad/s]."""

    @abstractmethod
    def describe(self) -> str:
        """One phrase naming the shape and its speed, for summaries and reports."""

    # ---- rigorous enclosures ----------------------------------------------------------------
    @abstractmethod
    def velocity_ball(self, t: arb) -> Ball3:
        """Interval extension of x2* on the ball ``t`` (encloses x2*(τ) for every τ in t)."""

    @abstractmethod
    def acceleration_ball(self, t: arb) -> Ball3:
        """Interval extension of ẋ2* on the ball ``t``."""

    @abstractmethod
    def pose_ball(self, t: arb) -> Ball3:
        """Interval extension of x1* on the ball ``t``."""

    @abstractmethod
    def time_cover(self) -> list[Interval]:
        """Rational time intervals whose union holds every time the reference visits."""

    def sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:
        """Rigorous rational upper bounds of (n*, ρ*, sup|φ̇*|), by branch and bound.

        Squared norms are bounded with their derivative 2 x2*ᵀẋ2* in the mean-value form, so
        that the boxes near the maximum need not be tiny.
        """

        def sq(channels: tuple[int, ...]) -> tuple[Callable[[arb], arb], Callable[[arb], arb]]:
            def value(t: arb) -> arb:
                v = self.velocity_ball(t)
                return sum((v[i] * v[i] for i in channels), arb(0))

            def slope(t: arb) -> arb:
                v, acc = self.velocity_ball(t), self.acceleration_ball(t)
                return 2 * sum((v[i] * acc[i] for i in channels), arb(0))

            return value, slope

        def yaw(sign: int) -> tuple[Callable[[arb], arb], Callable[[arb], arb]]:
            return (
                lambda t: sign * self.velocity_ball(t)[2],
                lambda t: sign * self.acceleration_ball(t)[2],
            )

        cover = self.time_cover()
        norm2 = rigorous_sup(*sq((0, 1, 2)), cover=cover)
        planar2 = rigorous_sup(*sq((0, 1)), cover=cover)
        yaw_max = max(rigorous_sup(*yaw(1), cover=cover), rigorous_sup(*yaw(-1), cover=cover))
        return (
            sqrt_upper(max(norm2, Fraction(0))),
            sqrt_upper(max(planar2, Fraction(0))),
            max(yaw_max, Fraction(0)),
        )

    def velocity_box(self, t_lo: Fraction, t_hi: Fraction, pieces: int = 4) -> Box3:
        """Rigorous box holding x2*(t) for every t in [t_lo, t_hi] (rational bounds).

        The interval is cut into ``pieces`` and, on each piece, the mean-value form
        x2*(t_m) + [−h, h]·ẋ2*([t]) is intersected with the direct enclosure; the box is the
        union of the pieces' boxes.  A piece whose enclosure is not finite (an interval
        extension can blow up on a wide interval, e.g. a denominator ball that reaches 0) is
        halved until it is, up to 2⁻²⁰ of the interval.
        """
        ranges: list[list[Fraction]] = [[], [], []]
        step = (t_hi - t_lo) / pieces
        todo = [(t_lo + j * step, t_lo + (j + 1) * step, 0) for j in range(pieces)]
        while todo:
            a, b, depth = todo.pop()
            ball = self._velocity_mean_value(a, b)
            if not all(x.is_finite() for x in ball):
                if depth >= 20:
                    raise ValueError("the velocity enclosure does not converge")
                mid = (a + b) / 2
                todo += [(a, mid, depth + 1), (mid, b, depth + 1)]
                continue
            for i in range(3):
                ranges[i].extend(arb_bounds(ball[i]))
        return tuple((min(r), max(r)) for r in ranges)  # type: ignore[return-value]

    def period_ball(self) -> arb | None:
        """The period of x2* as a ball (exact when rational), or None when aperiodic."""
        return None

    def phase_times(self, theta_lo: Fraction, theta_hi: Fraction) -> Interval:
        """A rational interval holding every t = t0 + θT for θ in [θ_lo, θ_hi] (periodic only)."""
        T = self.period_ball()
        if T is None:
            raise ValueError("phase times need a periodic reference")
        t0 = arb_from_fraction(Fraction(self.start_time))
        lo = arb_bounds(t0 + arb_from_fraction(theta_lo) * T)[0]
        hi = arb_bounds(t0 + arb_from_fraction(theta_hi) * T)[1]
        return lo, hi

    def _velocity_mean_value(self, a: Fraction, b: Fraction) -> Ball3:
        tm = arb_from_fraction((a + b) / 2)
        half = arb_interval(-(b - a) / 2, (b - a) / 2)
        direct = self.velocity_ball(arb_interval(a, b))
        centre = self.velocity_ball(tm)
        slope = self.acceleration_ball(arb_interval(a, b))
        out = []
        for i in range(3):
            mv = centre[i] + half * slope[i]
            if not direct[i].is_finite():
                out.append(mv)
            elif not mv.is_finite():
                out.append(direct[i])
            else:
                out.append(mv.intersection(direct[i]) if mv.overlaps(direct[i]) else mv)
        return out[0], out[1], out[2]

    def support_upper(self, normal: Sequence[Fraction]) -> Fraction:
        """Rigorous upper bound of sup_t nᵀx2*(t) for a rational direction n.

        Used to prove that a polytope {v : n_jᵀv ≤ c_j} contains every reference velocity.
        Generic branch and bound with the mean-value form; analytic shapes override it with a
        closed form.
        """
        n = [arb_from_fraction(Fraction(c)) for c in normal]

        def support_ball(t: arb) -> arb:
            v = self.velocity_ball(t)
            return n[0] * v[0] + n[1] * v[1] + n[2] * v[2]

        def support_slope(t: arb) -> arb:
            acc = self.acceleration_ball(t)
            return n[0] * acc[0] + n[1] * acc[1] + n[2] * acc[2]

        return rigorous_sup(support_ball, support_slope, cover=self.time_cover())

    # ---- derived ----------------------------------------------------------------------------
    def scaled(self, k: Fraction) -> Reference:
        """The same path run k times faster: x2* ↦ k·x2*(k t) (k > 0)."""
        from omnicert.core.trajectory.scaled import TimeScaled  # a subclass of this one

        if k == 1:
            return self
        return TimeScaled(self, Fraction(k))

    def planar_velocity_circle(self) -> tuple[Fraction, Fraction] | None:
        """Return (ρ, φ̇*) when x2* runs on a planar circle of radius ρ at constant yaw rate."""
        return None

    def velocity_jump(self) -> tuple[float, float] | None:
        """(time [s], size ‖Δx2*‖) of a jump of the reference velocity, or None if continuous.

        Certificates are about the error dynamics ė = A(x2*)e, which hold while x2* is
        continuous; a jump of x2* is a jump of e2 that no certificate here covers.
        """
        return None

    def constant_velocity(self) -> tuple[Fraction, Fraction, Fraction] | None:
        """Return x2* when it is constant (exact), else None."""
        return None

    # ---- fast float evaluation for integrators ----------------------------------------------
    def sampler(self) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """A function t ↦ (x1*(t), x2*(t), ẋ2*(t)), each shape (3,), for one time t [s].

        The same values as :meth:`sample` (to rounding), without its per-call array set-up:
        an integrator's right-hand side calls it at every evaluation.  Subclasses with a
        cheap scalar form override it.
        """

        def one(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            s = self.sample(np.array([t]))
            return s.pose[0], s.velocity[0], s.acceleration[0]

        return one

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Times in the open interval (t0, t1) where x2* is not smooth [s], sorted.

        Inside the pieces between them every derivative of x2* is continuous, which a
        high-order integrator's error control assumes; it is restarted at each of them.  Empty
        for the analytic shapes; a waypoint spline's knots and its stop.
        """
        del t0, t1
        return np.zeros(0)


def _heading_text(h: Heading) -> str:
    return "tangent heading" if h == "tangent" else f"constant heading {float(h):g} rad"
