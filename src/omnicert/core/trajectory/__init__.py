"""Reference trajectories x1*(t), x2*(t) = ẋ1*(t), ẋ2*(t): sup norms and rigorous enclosures.

Only the reference velocity x2*(t) enters the tracking-error dynamics of (29)
(docs/verdicts.md#claim), so each reference provides, besides float samples for simulation and
plots:

- the sup norms n* = sup‖x2*‖, ρ* = sup‖(x21*, x22*)‖ and sup|φ̇*| (closed form for the
  analytic shapes, rigorous upper bounds for waypoints);
- rigorous ball-arithmetic enclosures of x2* and ẋ2* over time intervals (``flint.arb``), from
  which verification proves that a polytope contains every reference velocity
  (:meth:`Reference.support_upper`) and that a box holds x2* on a time interval
  (:meth:`Reference.velocity_box`).

Time scaling: running a reference k times faster maps x2* to k·x2*(k t)
(docs/verdicts.md#speed-margin); :meth:`Reference.scaled` returns that reference.
"""

from __future__ import annotations

import bisect
import functools
import heapq
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

import numpy as np
from flint import arb, ctx, fmpq

from omnicert.numeric.numbers import (
    Interval,
    arb_bounds,
    arb_from_fraction,
    sqrt_upper,
    to_fmpq,
    to_fraction,
)

__all__ = [
    "Circle",
    "Heading",
    "Lemniscate",
    "Line",
    "Reference",
    "ReferenceSample",
    "TimeScaled",
    "Waypoints",
    "arb_interval",
    "planar_velocity_polygon",
    "rigorous_sup",
]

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


# -------------------------------------------------------------------------------------------
# Branch and bound
# -------------------------------------------------------------------------------------------

#: The default relative gap at which a rigorous supremum search stops is 1e-7: the returned
#: bound is rigorous in any case, the gap only limits how much it may overestimate, and 1e-7
#: is far below every tolerance of the analyses that use it.
_SUP_MAX_BOXES = 100_000


def _ball(lo: float, hi: float) -> arb:
    """Ball containing the float interval [lo, hi] (floats are exact dyadics)."""
    return arb(lo).union(arb(hi))


def rigorous_sup(
    ball_fn: Callable[[arb], arb],
    slope: Callable[[arb], arb] | None = None,
    *,
    cover: Sequence[Interval],
    rtol: float = 1e-7,
    max_boxes: int = _SUP_MAX_BOXES,
) -> Fraction:
    """Return a rational upper bound of sup f over the union of ``cover``.

    ``ball_fn`` is an interval extension of f; ``slope`` optionally one of f′ (mean-value form).
    Boxes are split at their midpoint, largest upper bound first, until that bound is within
    ``rtol`` of the best value seen at a box centre (a lower bound of the sup).  Box ends
    are floats, hence exact dyadic rationals, so that splitting stays cheap; the cover's ends
    are widened outwards to floats first.  After ``max_boxes`` splits the largest upper bound
    left is returned: still rigorous, only less tight.
    """

    def bound(lo: float, hi: float) -> tuple[float, float]:
        box = _ball(lo, hi)
        up = ball_fn(box).upper()
        mid = 0.5 * (lo + hi)
        centre = ball_fn(arb(mid))
        if slope is not None and hi > lo:
            mv = centre + (box - mid) * slope(box)
            up = min(up, mv.upper())
        return float(up.mid()) if up.is_exact() else math.inf, float(centre.lower().mid())

    heap: list[tuple[float, float, float]] = []
    best_below = -math.inf
    for lo_q, hi_q in cover:
        lo = math.nextafter(float(lo_q), -math.inf) if Fraction(float(lo_q)) > lo_q else float(lo_q)
        hi = math.nextafter(float(hi_q), math.inf) if Fraction(float(hi_q)) < hi_q else float(hi_q)
        up, below = bound(lo, hi)
        best_below = max(best_below, below)
        heapq.heappush(heap, (-up, lo, hi))
    for _ in range(max_boxes):
        neg_up, lo, hi = heap[0]
        up = -neg_up
        if up - best_below <= rtol * max(abs(best_below), 1e-12):
            break
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:  # cannot split further in floats: keep the bound as it is
            break
        heapq.heappop(heap)
        for a, b in ((lo, mid), (mid, hi)):
            u, below = bound(a, b)
            best_below = max(best_below, below)
            heapq.heappush(heap, (-u, a, b))
    top = -heap[0][0]
    if not math.isfinite(top):
        raise ValueError("supremum enclosure diverged")
    # Round the float bound up to be safe against the float conversion of the arb endpoint.
    return Fraction(math.nextafter(top, math.inf))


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


def _heading_text(h: Heading) -> str:
    return "tangent heading" if h == "tangent" else f"constant heading {float(h):g} rad"


# -------------------------------------------------------------------------------------------
# Circle
# -------------------------------------------------------------------------------------------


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
        if self.angular_rate == 0:
            return None
        return 2 * _arb_pi() / arb_from_fraction(abs(self.angular_rate))

    def time_cover(self) -> list[Interval]:  # noqa: D102
        if self.angular_rate == 0:
            return [(Fraction(0), Fraction(0))]
        # One period 2π/|w|, covered from above by a rational bound (covering more than a
        # period only repeats values).
        t_hi = arb_bounds(2 * _arb_pi() / arb_from_fraction(abs(self.angular_rate)))[1]
        n = 64
        return [(t_hi * j / n, t_hi * (j + 1) / n) for j in range(n)]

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


# -------------------------------------------------------------------------------------------
# Lemniscate of Gerono
# -------------------------------------------------------------------------------------------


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
        if self.angular_rate == 0:
            return None
        return 2 * _arb_pi() / arb_from_fraction(abs(self.angular_rate))

    def time_cover(self) -> list[Interval]:  # noqa: D102
        if self.angular_rate == 0:
            return [(Fraction(0), Fraction(0))]
        t_hi = arb_bounds(2 * _arb_pi() / arb_from_fraction(abs(self.angular_rate)))[1]
        n = 128
        return [(t_hi * j / n, t_hi * (j + 1) / n) for j in range(n)]


# -------------------------------------------------------------------------------------------
# Line
# -------------------------------------------------------------------------------------------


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


# -------------------------------------------------------------------------------------------
# Waypoints
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Segment:
    """One spline piece: value = Σ c_k (t − t0)^(3−k) on [t0, t1], coefficients exact."""

    t0: Fraction
    t1: Fraction
    coeffs: tuple[tuple[Fraction, Fraction, Fraction, Fraction], ...]  # per channel x, y, φ


def _arb_bounds_q(x: arb) -> tuple[fmpq, fmpq]:
    """:func:`omnicert.numeric.numbers.arb_bounds` as FLINT rationals (exact ends of the ball)."""
    if not x.is_finite():
        raise ValueError("ball is not finite")

    def exact(end: arb) -> fmpq:
        man, exp = end.man_exp()
        m, e = int(man), int(exp)
        return fmpq(m * 2**e) if e >= 0 else fmpq(m, 2 ** (-e))

    return exact(x.lower()), exact(x.upper())


def _float_quadratic_range(
    c: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Float range (min, max) of c0 s² + c1 s + c2 on [lo, hi], and a magnitude bound.

    ``c`` has shape (..., 3); the magnitude |c0|·m² + |c1|·m + |c2| with m = max(|lo|, |hi|)
    bounds every value and every term, so float rounding is far below 1e-12 of it.
    """
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    a = (c0 * lo + c1) * lo + c2
    b = (c0 * hi + c1) * hi + c2
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(c0 != 0.0, -c1 / (2.0 * c0), lo)
    inside = (lo < s) & (s < hi)
    v = np.where(inside, (c0 * s + c1) * s + c2, a)
    low = np.minimum(np.minimum(a, b), v)
    high = np.maximum(np.maximum(a, b), v)
    m = np.maximum(np.abs(lo), np.abs(hi))
    return low, high, (np.abs(c0) * m + np.abs(c1)) * m + np.abs(c2)


#: Relative margin of the float evaluations that rule sub-intervals out of an exact supremum:
#: about 10⁴ times their rounding error (a few units of 1e-16 of the magnitude bound).
_FLOAT_MARGIN = 1e-12


def _sup_candidates(
    coef: np.ndarray, lengths: np.ndarray, pieces: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the exact maxima of ‖x2*‖², ‖x2*_xy‖² and |φ̇*| may be (the rest are below).

    Returned: the sub-intervals (index segment·pieces + j) that may hold the maximum of
    ‖x2*‖², those for ‖x2*_xy‖², and the segments that may hold the maximum of |φ̇*|.
    ``coef`` holds the spline's float coefficients (segments, 4, 3).  For each quantity the
    float value f_p of every candidate p carries a margin δ_p far above its rounding, so that
    the exact value lies in [f_p − δ_p, f_p + δ_p]; L = max_p (f_p − δ_p) is then below the
    exact maximum, and a p with f_p + δ_p < L cannot attain it.
    """
    vel = np.stack([3.0 * coef[:, 0], 2.0 * coef[:, 1], coef[:, 2]], axis=-1)  # (n, ch, 3)
    j = np.arange(pieces)
    lo = (lengths[:, None] * j / pieces)[:, :, None]  # (n, pieces, 1): same for channels
    hi = (lengths[:, None] * (j + 1) / pieces)[:, :, None]
    low, high, mag = _float_quadratic_range(vel[:, None, :, :], lo, hi)
    sq = np.maximum(low * low, high * high)  # (n, pieces, ch)
    sq_mag = mag * mag

    def keep(value: np.ndarray, magnitude: np.ndarray) -> np.ndarray:
        margin = _FLOAT_MARGIN * magnitude + 1e-300
        floor = float(np.max(value - margin))
        out: np.ndarray = np.flatnonzero(value + margin >= floor)
        return out

    norm = keep(sq.sum(axis=-1).ravel(), sq_mag.sum(axis=-1).ravel())
    planar = keep(sq[..., :2].sum(axis=-1).ravel(), sq_mag[..., :2].sum(axis=-1).ravel())
    ylow, yhigh, ymag = _float_quadratic_range(vel[:, 2, :], np.zeros_like(lengths), lengths)
    yaw = keep(np.maximum(np.abs(ylow), np.abs(yhigh)), ymag)
    return norm, planar, yaw


def _quadratic_range_q(c0: fmpq, c1: fmpq, c2: fmpq, lo: fmpq, hi: fmpq) -> tuple[fmpq, fmpq]:
    """Exact range of c0 s² + c1 s + c2 on s ∈ [lo, hi], in FLINT rationals.

    FLINT's fmpq is about ten times faster than Fraction here, where waypoints with thousands
    of rows made the rigorous bounds take minutes.
    """
    a = (c0 * lo + c1) * lo + c2
    b = (c0 * hi + c1) * hi + c2
    low, high = (a, b) if a <= b else (b, a)
    if c0 != 0:
        s = -c1 / (2 * c0)
        if lo < s < hi:
            v = (c0 * s + c1) * s + c2
            low, high = min(low, v), max(high, v)
    return low, high


@dataclass(frozen=True, slots=True)
class Waypoints(Reference):
    """Not-a-knot cubic spline through (t, x, y, φ) rows (docs/input.md#trajectory-waypoints).

    Periodic only with ``periodic=True`` (then the last row repeats the first and the spline is
    periodic).  After the last time the reference holds still (x2* = 0), and that rest state is
    part of the velocity set.  The spline's float coefficients define the reference; rigorous
    bounds treat them as the exact rationals they are.

    Parameters
    ----------
    times, xs, ys, phis
        The rows [s, m, m, rad], times strictly increasing.
    periodic
        Whether the path repeats with period t_last − t_first.
    source
        The CSV file's name, for descriptions.
    """

    times: tuple[float, ...]
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    phis: tuple[float, ...]
    periodic: bool = False
    source: str = ""
    kind: str = field(default="waypoints", init=False)
    _segments: tuple[_Segment, ...] = field(default=(), init=False, repr=False, compare=False)
    _splines: tuple[object, ...] = field(default=(), init=False, repr=False, compare=False)
    # The spline's float coefficients, shape (segments, 4, 3): value = Σ_k c[i, k] s^(3−k) with
    # s = t − times[i], for the channels x, y, φ (the same numbers as the splines' own).
    _coef: np.ndarray = field(
        default_factory=lambda: np.zeros((0, 4, 3)), init=False, repr=False, compare=False
    )
    _knots: np.ndarray = field(
        default_factory=lambda: np.zeros(0), init=False, repr=False, compare=False
    )
    # Per segment its exact acceleration polynomials (6c0, 2c1) of x, y, φ as FLINT rationals,
    # and the row times as FLINT rationals, built on first use (see _velocity_q).
    _exact: list[tuple[tuple[fmpq, ...], list[tuple[tuple[fmpq, fmpq], ...]]]] = field(
        default_factory=list, init=False, repr=False, compare=False
    )
    # Per segment, its length h and the exact velocity polynomials (3c0, 2c1, c2) of x, y, φ as
    # FLINT rationals, built on first use (a one-element list: the dataclass is frozen).
    _velocity_q: list[list[tuple[fmpq, tuple[tuple[fmpq, fmpq, fmpq], ...]]]] = field(
        default_factory=list, init=False, repr=False, compare=False
    )
    # sup_bounds() is exact work over every segment, asked for by every analysis and summary:
    # computed once (a one-element list, since the dataclass is frozen).
    _sup_cache: list[tuple[Fraction, Fraction, Fraction]] = field(
        default_factory=list, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline  # only waypoints need splines

        t = np.array(self.times)
        bc = "periodic" if self.periodic else "not-a-knot"
        splines = tuple(
            CubicSpline(t, np.array(vals), bc_type=bc) for vals in (self.xs, self.ys, self.phis)
        )
        segments = []
        for i in range(t.size - 1):
            coeffs = tuple(tuple(Fraction(float(sp.c[k, i])) for k in range(4)) for sp in splines)
            segments.append(
                _Segment(Fraction(self.times[i]), Fraction(self.times[i + 1]), coeffs)  # type: ignore[arg-type]
            )
        object.__setattr__(self, "_splines", splines)
        object.__setattr__(self, "_segments", tuple(segments))
        coef = np.stack([np.asarray(sp.c, dtype=float).T for sp in splines], axis=-1)
        object.__setattr__(self, "_coef", np.ascontiguousarray(coef))
        object.__setattr__(self, "_knots", t)

    @property
    def start_time(self) -> float:  # noqa: D102
        return self.times[0]

    @property
    def end_time(self) -> float:
        """Last waypoint time [s]; afterwards the reference holds still (aperiodic case)."""
        return self.times[-1]

    @property
    def moving_end(self) -> float | None:  # noqa: D102
        return None if self.periodic else self.end_time

    def velocity_jump(self) -> tuple[float, float] | None:
        """The spline's velocity at the last row, where an aperiodic reference stops dead."""
        if self.periodic:
            return None
        t_end = self.times[-1]
        v = np.array([float(sp(t_end, 1)) for sp in self._splines])  # type: ignore[operator]
        size = float(np.linalg.norm(v))
        # Below 1e-9 (SI) the spline's own rounding, not a jump.
        return (t_end, size) if size > 1e-9 else None

    def _local_time(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t0, t1 = self.times[0], self.times[-1]
        if self.periodic:
            return t0 + np.mod(t - t0, t1 - t0), np.zeros(t.shape, dtype=bool)
        hold = t > t1
        return np.clip(t, t0, t1), hold

    def sample(self, t: np.ndarray) -> ReferenceSample:
        """Evaluate the spline and its first two derivatives at ``t`` (vectorised).

        One bisection of the row times and Horner's rule on the spline's own coefficients, for
        the three channels at once (the same polynomials as the splines, to rounding).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        tl, hold = self._local_time(t)
        knots = self._knots
        i = np.clip(np.searchsorted(knots, tl, side="right") - 1, 0, knots.size - 2)
        s = (tl - knots[i])[:, None]
        c = self._coef[i]
        c0, c1, c2, c3 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        pose = ((c0 * s + c1) * s + c2) * s + c3
        vel = (3.0 * c0 * s + 2.0 * c1) * s + c2
        acc = 6.0 * c0 * s + 2.0 * c1
        if hold.any():
            vel[hold] = 0.0
            acc[hold] = 0.0
        return ReferenceSample(t, pose, vel, acc)

    def sampler(self) -> Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """:meth:`sample` at one time: a bisection of the row times, Horner's rule in floats."""
        times = list(self.times)
        first, last = times[0], times[-1]
        period = last - first
        segments = len(times) - 2
        # Per segment (cx0..cx3, cy0..cy3, cφ0..cφ3) as Python floats: plain float arithmetic
        # on 12 numbers is cheaper than numpy's per-call overhead on arrays of 3.
        rows = [tuple(float(x) for x in c.T.ravel()) for c in self._coef]
        periodic = self.periodic
        find = bisect.bisect_right
        array = np.array

        def one(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            hold = False
            if periodic:
                tl = first + float(np.mod(t - first, period))
            elif t > last:
                tl, hold = last, True
            else:
                tl = first if t < first else t
            i = min(max(find(times, tl) - 1, 0), segments)
            s = tl - times[i]
            x0, x1, x2, x3, y0, y1, y2, y3, p0, p1, p2, p3 = rows[i]
            pose = array(
                (
                    ((x0 * s + x1) * s + x2) * s + x3,
                    ((y0 * s + y1) * s + y2) * s + y3,
                    ((p0 * s + p1) * s + p2) * s + p3,
                )
            )
            if hold:
                return pose, np.zeros(3), np.zeros(3)
            vel = array(
                (
                    (3.0 * x0 * s + 2.0 * x1) * s + x2,
                    (3.0 * y0 * s + 2.0 * y1) * s + y2,
                    (3.0 * p0 * s + 2.0 * p1) * s + p2,
                )
            )
            acc = array((6.0 * x0 * s + 2.0 * x1, 6.0 * y0 * s + 2.0 * y1, 6.0 * p0 * s + 2.0 * p1))
            return pose, vel, acc

        return one

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """The row times (and, periodic, their repeats) in (t0, t1): the spline's knots [s].

        Each knot is a jump of the spline's third derivative, so a kink of ẋ2*; the last row of
        an aperiodic spline is where it stops dead (x2* → 0).
        """
        knots = self._knots
        if self.periodic:
            period = knots[-1] - knots[0]
            k0 = math.floor((t0 - knots[0]) / period)
            k1 = math.ceil((t1 - knots[0]) / period)
            knots = np.concatenate([knots[:-1] + k * period for k in range(k0, k1 + 1)])
        out: np.ndarray = knots[(knots > t0) & (knots < t1)]
        return out

    @property
    def period(self) -> float | None:  # noqa: D102
        return self.times[-1] - self.times[0] if self.periodic else None

    def sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:  # noqa: D102
        if not self._sup_cache:
            self._sup_cache.append(self._sup_bounds())
        return self._sup_cache[0]

    def _velocity_polys(self) -> list[tuple[fmpq, tuple[tuple[fmpq, fmpq, fmpq], ...]]]:
        if not self._velocity_q:
            self._velocity_q.append(
                [
                    (
                        to_fmpq(seg.t1 - seg.t0),
                        tuple(
                            (to_fmpq(3 * c[0]), to_fmpq(2 * c[1]), to_fmpq(c[2]))
                            for c in seg.coeffs
                        ),
                    )
                    for seg in self._segments
                ]
            )
        return self._velocity_q[0]

    def _sup_bounds(self) -> tuple[Fraction, Fraction, Fraction]:
        # The exact ranges of x2* on 16 sub-intervals of every segment; their corners bound the
        # norms.  The rest state after the last row (x2* = 0) adds nothing to a supremum ≥ 0.
        # The exact work is done only where the maximum can be: a float evaluation of every
        # sub-interval, with an error margin far above its rounding, rules out those whose
        # value is provably below another's, so the result is the exact maximum over all.
        pieces = 16
        zero = fmpq(0)
        polys = self._velocity_polys()
        norm_c, planar_c, yaw_c = _sup_candidates(self._coef, np.diff(self._knots), pieces)
        norm2 = planar2 = yaw = zero
        for k in sorted(set(norm_c.tolist()) | set(planar_c.tolist())):
            seg, j = divmod(k, pieces)
            h, channels = polys[seg]
            lo, hi = h * j / pieces, h * (j + 1) / pieces
            sq = []
            for c0, c1, c2 in channels:
                a, b = _quadratic_range_q(c0, c1, c2, lo, hi)
                sq.append(max(a * a, b * b))
            norm2 = max(norm2, sq[0] + sq[1] + sq[2])
            planar2 = max(planar2, sq[0] + sq[1])
        # |φ̇*| over the 16 pieces of a segment is its range over the whole segment.
        for seg in yaw_c.tolist():
            h, channels = polys[seg]
            c0, c1, c2 = channels[2]
            a, b = _quadratic_range_q(c0, c1, c2, zero, h)
            yaw = max(yaw, abs(a), abs(b))
        return sqrt_upper(to_fraction(norm2)), sqrt_upper(to_fraction(planar2)), to_fraction(yaw)

    @property
    def sup_speed_norm(self) -> float:
        """Rigorous upper bound of n* (waypoints have no closed form)."""
        return float(self.sup_bounds()[0])

    @property
    def sup_planar_speed(self) -> float:  # noqa: D102
        return float(self.sup_bounds()[1])

    @property
    def sup_yaw_rate(self) -> float:  # noqa: D102
        return float(self.sup_bounds()[2])

    def describe(self) -> str:  # noqa: D102
        shape = "periodic " if self.periodic else ""
        return f"{shape}waypoint spline {self.source} ({len(self.times)} rows)"

    def _segment_of(self, t: Fraction) -> _Segment:
        """The first segment whose end is ≥ t (the last one beyond the end): a bisection."""
        j = bisect.bisect_left(self.times, t, 1, len(self.times))
        return self._segments[min(j, len(self._segments)) - 1]

    def _exact_tables(
        self,
    ) -> tuple[tuple[fmpq, ...], list[tuple[tuple[fmpq, fmpq], ...]]]:
        """Row times and per-segment acceleration polynomials (6c0, 2c1), as FLINT rationals."""
        if not self._exact:
            times = tuple(to_fmpq(Fraction(t)) for t in self.times)
            acc = [
                tuple((to_fmpq(6 * c[0]), to_fmpq(2 * c[1])) for c in seg.coeffs)
                for seg in self._segments
            ]
            self._exact.append((times, acc))
        return self._exact[0]

    def _ball_from_poly(self, t: arb, derivative: int) -> Ball3:
        """The exact range of x2* (derivative 1) or ẋ2* (2) over the ball t, as balls.

        Exact rational work in FLINT rationals (fmpq): the segments meeting the interval are
        found by bisection on the float row times (widened by one segment each side, then
        tested exactly), and on each the quadratic or linear polynomial's exact range is taken.
        """
        times, _ = self._exact_tables()
        lo, hi = _arb_bounds_q(t)
        t0, t1 = times[0], times[-1]
        if self.periodic:
            period = t1 - t0
            if hi - lo >= period:
                lo, hi = t0, t1
            else:
                shift = ((lo - t0) / period).floor() * period
                lo, hi = lo - shift, hi - shift
        ranges: list[list[fmpq]] = [[], [], []]
        if not self.periodic and hi > t1:
            for r in ranges:
                r.append(fmpq(0))
            hi = t1
        if self.periodic and hi > t1:
            self._poly_ranges(t0, hi - period, derivative, ranges)
            hi = t1
        if lo < t0:
            lo = t0
        if lo <= hi:
            self._poly_ranges(lo, hi, derivative, ranges)
        out = []
        for r in ranges:
            out.append(arb(min(r)).union(arb(max(r))))
        return out[0], out[1], out[2]

    def _poly_ranges(self, lo: fmpq, hi: fmpq, derivative: int, ranges: list[list[fmpq]]) -> None:
        """Append to ``ranges[i]`` the exact range ends of channel i over [lo, hi] ⊂ the rows."""
        times, acc = self._exact_tables()
        velocity = self._velocity_polys()
        n = len(self._segments)
        # Segment i spans [times[i], times[i + 1]]; the float bisection may be off by one at
        # a rounding boundary, so one more segment on each side is tested exactly.
        first = max(bisect.bisect_left(self.times, float(lo), 1, len(self.times)) - 2, 0)
        last = min(bisect.bisect_right(self.times, float(hi)) + 1, n)
        for k in range(first, last):
            s0, s1 = times[k], times[k + 1]
            a = lo if lo > s0 else s0
            b = hi if hi < s1 else s1
            if a > b:
                continue
            a, b = a - s0, b - s0
            if derivative == 1:
                for i, (c0, c1, c2) in enumerate(velocity[k][1]):
                    low, high = _quadratic_range_q(c0, c1, c2, a, b)
                    ranges[i].append(low)
                    ranges[i].append(high)
            else:
                for i, (c1, c2) in enumerate(acc[k]):
                    ranges[i].append(c1 * a + c2)
                    ranges[i].append(c1 * b + c2)

    def velocity_ball(self, t: arb) -> Ball3:  # noqa: D102
        return self._ball_from_poly(t, 1)

    def acceleration_ball(self, t: arb) -> Ball3:  # noqa: D102
        return self._ball_from_poly(t, 2)

    def pose_ball(self, t: arb) -> Ball3:  # noqa: D102
        lo, hi = arb_bounds(t)
        if lo != hi:
            raise ValueError("waypoint pose enclosure is only provided at points")
        tl = Fraction(float(self._local_time(np.array([float(lo)]))[0][0]))
        seg = self._segment_of(tl)
        s = tl - seg.t0
        vals = [((c[0] * s + c[1]) * s + c[2]) * s + c[3] for c in seg.coeffs]
        return arb_from_fraction(vals[0]), arb_from_fraction(vals[1]), arb_from_fraction(vals[2])

    def period_ball(self) -> arb | None:  # noqa: D102
        if not self.periodic:
            return None
        return arb_from_fraction(Fraction(self.times[-1]) - Fraction(self.times[0]))

    def time_cover(self) -> list[Interval]:  # noqa: D102
        cover = [(seg.t0, seg.t1) for seg in self._segments]
        if not self.periodic:
            end = Fraction(self.times[-1])
            cover.append((end + 1, end + 1))  # the rest state after the last row
        return cover

    def support_upper(self, normal: Sequence[Fraction]) -> Fraction:
        """Exact: nᵀx2* is a quadratic on each segment; the rest state contributes 0.

        The exact maximum is taken over the segments that may hold it only: a float evaluation
        of every segment's range, with a margin far above its rounding (as in
        :func:`_sup_candidates`), rules out those provably below another's, so the result is
        the exact maximum over all segments at a few segments' exact cost.
        """
        n0, n1, n2 = (to_fmpq(Fraction(c)) for c in normal)
        zero = fmpq(0)
        best: fmpq | None = None if self.periodic else zero
        polys = self._velocity_polys()
        for k in self._support_candidates(normal):
            h, (px, py, pphi) = polys[k]
            q = [n0 * px[j] + n1 * py[j] + n2 * pphi[j] for j in range(3)]
            _, hi = _quadratic_range_q(q[0], q[1], q[2], zero, h)
            best = hi if best is None or hi > best else best
        assert best is not None
        return to_fraction(best)

    def _support_candidates(self, normal: Sequence[Fraction]) -> np.ndarray:
        """Segments whose maximum of nᵀx2* may be the largest (float screen with margins)."""
        coef = self._coef
        vel = np.stack([3.0 * coef[:, 0], 2.0 * coef[:, 1], coef[:, 2]], axis=-1)  # (n, ch, 3)
        nf = np.array([float(c) for c in normal])
        q = np.einsum("c,nck->nk", nf, vel)
        q_abs = np.einsum("c,nck->nk", np.abs(nf), np.abs(vel))
        lengths = np.diff(self._knots)
        _, high, _ = _float_quadratic_range(q, np.zeros_like(lengths), lengths)
        # |value| ≤ Σ|n_c|(|a|h² + |b|h + |c|) bounds every term; the float error of the
        # combination, of the rounded normal and of the float lengths is a few units of 1e-16
        # of it, far below the margin.
        mag = (q_abs[:, 0] * lengths + q_abs[:, 1]) * lengths + q_abs[:, 2]
        margin = _FLOAT_MARGIN * mag + 1e-300
        floor = float(np.max(high - margin))
        if not self.periodic:
            floor = max(floor, 0.0)  # the rest state's 0 is a value of the supremum too
        out: np.ndarray = np.flatnonzero(high + margin >= floor)
        return out


# -------------------------------------------------------------------------------------------
# Time scaling
# -------------------------------------------------------------------------------------------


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


# -------------------------------------------------------------------------------------------
# Rigorous velocity sets
# -------------------------------------------------------------------------------------------


def _rational_direction(theta: float) -> tuple[Fraction, Fraction]:
    """A short rational vector close to (cos θ, sin θ); any nonzero vector would do."""
    return (
        Fraction(math.cos(theta)).limit_denominator(4096),
        Fraction(math.sin(theta)).limit_denominator(4096),
    )


def planar_velocity_polygon(
    reference: Reference, directions: int = 128
) -> list[tuple[Fraction, Fraction]]:
    """Vertices of a polygon that provably contains every planar velocity (x21*, x22*).

    The polygon is the intersection of the half-planes n_jᵀv ≤ c_j with c_j a rigorous upper
    bound of sup_t n_jᵀx2*(t) (:meth:`Reference.support_upper`), for ``directions`` rational
    directions n_j around the circle; each half-plane contains the whole velocity curve, hence
    so does their intersection.  Its vertices are the exact intersections of consecutive lines.
    For a circle of planar speed ρ the polygon's vertices lie within ρ/cos(π/directions).
    """
    normals = [_rational_direction(_TWO_PI * j / directions) for j in range(directions)]
    offsets = [reference.support_upper((n[0], n[1], Fraction(0))) for n in normals]
    vertices: list[tuple[Fraction, Fraction]] = []
    for j in range(directions):
        (a1, b1), c1 = normals[j], offsets[j]
        (a2, b2), c2 = normals[(j + 1) % directions], offsets[(j + 1) % directions]
        det = a1 * b2 - a2 * b1
        x = (c1 * b2 - c2 * b1) / det
        y = (a1 * c2 - a2 * c1) / det
        if not vertices or vertices[-1] != (x, y):
            vertices.append((x, y))
    return vertices
