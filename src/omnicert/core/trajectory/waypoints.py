"""Waypoints: a cubic spline through CSV rows, with exact bounds per segment.

The input and its rules: docs/input.md#trajectory-waypoints.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from flint import arb, fmpq

from omnicert.core.trajectory.base import Ball3, Reference, ReferenceSample
from omnicert.numeric.numbers import (
    Interval,
    arb_bounds,
    arb_from_fraction,
    sqrt_upper,
    to_fmpq,
    to_fraction,
)

__all__ = ["Waypoints"]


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
