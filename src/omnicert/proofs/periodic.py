"""The exact proof of a periodic certificate V(t, e) = eᵀP(t)e, and its rigorous chord data.

P(t) is piecewise linear on a grid 0 = θ_0 < … < θ_N = 1 of the period's phase
(t_k = t0 + θ_k T), with P(θ_N) = P(θ_0); the conditions and why they suffice are derived in
``docs/methods/periodic.md#interval-condition``.  In short, on interval k
(local time θ ∈ [0, 1], length h) the reference velocity is a chord plus a remainder,
x2*(t) = ṽ_k + θΔṽ + r(t) with |r_i| ≤ δ_i (:func:`chord_data`, rigorous), and

    Q_j + L_j(r) + ¼Y_k ⪯ −mI  at both ends j and every vertex r of the remainder box,
    Y_k ≻ 0,  Y_k + F2_k ≻ 0  (F2 = ΔAᵀΔP + ΔPΔA),

imply V̇ ≤ −2αV along every solution that stays in |e23| ≤ b; Ω(t) = {eᵀP(t)e ≤ c} lies in
|e23| ≤ b when c·(P_k⁻¹)₆₆ ≤ b² at every grid point.  1/h enters as a rational m_h with
|1/h − m_h| ≤ ε_h, and the condition is proved with the extra −ε_h‖ΔP‖_F·I.

:func:`verify_periodic` rebuilds every matrix from the spec's decimals and proves every condition
by exact LDLᵀ.  :func:`verify_chord_enclosure` proves that chord data a certificate file carries
encloses the reference, by comparison with the data rebuilt here from the spec.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from flint import arb, fmpq, fmpq_mat, fmpz, fmpz_mat

from omnicert.core.error_dynamics import error_matrix_exact
from omnicert.core.spec import Spec
from omnicert.core.trajectory import Reference
from omnicert.numeric.display import Summarised, decimal, numbers, quantity
from omnicert.numeric.exact import inverse_diagonal_entry, rational_matrix, to_fraction
from omnicert.numeric.numbers import arb_bounds, arb_from_fraction, sqrt_upper, to_fmpq
from omnicert.proofs.common import exact_error_matrix, quad_upper

__all__ = [
    "ChordCache",
    "ChordData",
    "PeriodicCertificate",
    "PeriodicVerification",
    "chord_data",
    "scale_chord",
    "verify_chord_enclosure",
    "verify_periodic",
    "with_declared_chords",
]

Point = tuple[Fraction, Fraction, Fraction]

#: Pieces of each interval's acceleration enclosure (their union is the interval's range).
_ACC_PIECES = 8


# -------------------------------------------------------------------------------------------
# Rigorous chord data
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ChordData:
    """Chord points and remainders of a grid (module docstring), every number rational.

    Attributes
    ----------
    phases
        θ_0 = 0 < … < θ_N = 1.
    points
        ṽ_k for k = 0..N−1 (ṽ_N = ṽ_0: x2* is periodic).
    remainders
        (δ1, δ2, δ3) of each interval: |x2*(t) − chord| ≤ δ componentwise.
    inv_h, inv_h_err
        m_h and ε_h with |1/h_k − m_h| ≤ ε_h [1/s].
    """

    phases: tuple[Fraction, ...]
    points: tuple[Point, ...]
    remainders: tuple[Point, ...]
    inv_h: tuple[Fraction, ...]
    inv_h_err: tuple[Fraction, ...]

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.phases) - 1

    def point(self, k: int) -> Point:
        """ṽ_k, with ṽ_N = ṽ_0."""
        return self.points[k % self.n]


def _mid_and_radius(x: arb) -> tuple[Fraction, Fraction]:
    lo, hi = arb_bounds(x)
    mid_f = float((lo + hi) / 2)
    scale = 1 << 40
    mid = Fraction(round(mid_f * scale), scale)
    return mid, max(hi - mid, mid - lo)


@dataclass(frozen=True, slots=True)
class ChordCache:
    """What :func:`chord_data` computed for one reference, by phase and by interval.

    Every entry is a function of its phase (the chord point and its enclosure radius) or of its
    interval's two phases (the acceleration widths and 1/h) alone, so chord data built from the
    cache are the ones built afresh: a refined grid recomputes only its new points and
    intervals.
    """

    points: dict[Fraction, tuple[Point, Point]]
    intervals: dict[tuple[Fraction, Fraction], tuple[list[Fraction], Fraction, Fraction, Fraction]]

    @classmethod
    def empty(cls) -> ChordCache:
        """A cache with nothing in it."""
        return cls({}, {})


def chord_data(
    reference: Reference, phases: Sequence[Fraction], cache: ChordCache | None = None
) -> ChordData:
    """Rigorous chord points, remainders and interval lengths for a periodic reference.

    ``cache`` (of this reference only) keeps the points and intervals computed, for the next
    grid (:class:`ChordCache`).
    """
    T = reference.period_ball()
    if T is None:
        raise ValueError("the periodic method needs a periodic reference")
    cache = cache if cache is not None else ChordCache.empty()
    n = len(phases) - 1
    t0 = arb_from_fraction(Fraction(reference.start_time))
    pts: list[Point] = []
    errs: list[Point] = []
    for k in range(n):
        if phases[k] not in cache.points:
            tk = t0 + arb_from_fraction(phases[k]) * T
            v = reference.velocity_ball(tk)
            mr = [_mid_and_radius(c) for c in v]
            cache.points[phases[k]] = (
                (mr[0][0], mr[1][0], mr[2][0]),
                (mr[0][1], mr[1][1], mr[2][1]),
            )
        point, err = cache.points[phases[k]]
        pts.append(point)
        errs.append(err)
    rems: list[Point] = []
    inv_h: list[Fraction] = []
    inv_h_err: list[Fraction] = []
    for k in range(n):
        key = (phases[k], phases[k + 1])
        if key not in cache.intervals:
            lo, hi = reference.phase_times(phases[k], phases[k + 1])
            h_ball = arb_from_fraction(phases[k + 1] - phases[k]) * T
            h_hi = arb_bounds(h_ball)[1]
            step = (hi - lo) / _ACC_PIECES
            lows: list[list[arb]] = [[], [], []]
            highs: list[list[arb]] = [[], [], []]
            for q in range(_ACC_PIECES):
                a, b = lo + q * step, lo + (q + 1) * step
                acc = reference.acceleration_ball(arb_from_fraction(a).union(arb_from_fraction(b)))
                for i in range(3):
                    if not acc[i].is_finite():
                        raise ValueError("ball is not finite")
                    lows[i].append(acc[i].lower())
                    highs[i].append(acc[i].upper())
            # The range of the pieces' union: its end points are exact dyadics, compared exactly
            # and converted once (the same numbers as the bounds of every piece).
            widths = [arb_bounds(max(highs[i]))[1] - arb_bounds(min(lows[i]))[0] for i in range(3)]
            m, m_radius = _mid_and_radius(1 / h_ball)
            cache.intervals[key] = (widths, h_hi, m, _round_up(m_radius))
        widths, h_hi, m, m_err = cache.intervals[key]
        e0, e1 = errs[k], errs[(k + 1) % n]
        rems.append(_round_up_point([h_hi / 4 * widths[i] + max(e0[i], e1[i]) for i in range(3)]))
        inv_h.append(m)
        inv_h_err.append(m_err)
    return ChordData(tuple(phases), tuple(pts), tuple(rems), tuple(inv_h), tuple(inv_h_err))


def _round_up(x: Fraction) -> Fraction:
    """A short rational ≥ x (keeps verification arithmetic small)."""
    scale = 1 << 60
    return Fraction(math.ceil(x * scale), scale)


def _round_up_point(p: Sequence[Fraction]) -> Point:
    return (_round_up(p[0]), _round_up(p[1]), _round_up(p[2]))


# -------------------------------------------------------------------------------------------
# The certificate and its exact verification
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, repr=False)
class PeriodicCertificate(Summarised):
    """A periodic certificate, every number exact.

    Its repr is one line of decimals (rate, region, grid, factors, torque bound), never the
    entries of the P_k.

    Attributes
    ----------
    chord
        The grid and its chord data.
    P, Y
        P_k and Y_k for k = 0..N−1 (6×6 rationals).
    alpha
        Certified rate [1/s].
    e23_bound
        b: Ω(t) ⊂ {|e23| ≤ b} (0 for the local certificate).
    level
        c of Ω(t) = {eᵀP(t)e ≤ c}, or None (local).
    min_pivot
        Smallest exact pivot of all conditions.
    initial_error_inside
        Proved e0ᵀP(t0)e0 ≤ c, or None.
    factors
        The speed factors proved, (1,) or (1, K): the same P_k hold at every speed in [1, K]
        with Y scaled by the speed (:func:`search_speed_margin`).
    torque_bound
        Certified bound on each |τ_i| over Ω(t) at the largest factor [N m]
        (:func:`omnicert.proofs.torque.periodic_torque_bound`), or None when not computed.
    """

    chord: ChordData
    P: tuple[fmpq_mat, ...]
    Y: tuple[fmpq_mat, ...]
    alpha: Fraction
    e23_bound: Fraction
    level: Fraction | None
    min_pivot: Fraction
    initial_error_inside: bool | None
    factors: tuple[Fraction, ...] = (Fraction(1),)
    torque_bound: Fraction | None = None

    _repr_keys = ("alpha", "level", "intervals", "factors", "torque_bound")

    def _summary(self) -> list[tuple[str, str]]:
        n = len(self.P)
        size = f"{self.P[0].nrows()}×{self.P[0].ncols()}" if n else "no"
        return [
            ("alpha", quantity(self.alpha, "1/s")),
            ("level", "local" if self.level is None else decimal(self.level)),
            ("e23_bound", quantity(self.e23_bound, "rad/s")),
            ("intervals", str(self.chord.n)),
            ("factors", numbers(self.factors)),
            ("P", f"{n} matrices P_k, {size} exact rationals"),
            ("min_pivot", decimal(self.min_pivot)),
            ("initial_error_inside", str(self.initial_error_inside)),
            ("torque_bound", quantity(self.torque_bound, "N m")),
        ]


@dataclass(frozen=True, slots=True)
class PeriodicVerification:
    """Outcome of :func:`verify_periodic`."""

    ok: bool
    reason: str
    min_pivot: Fraction | None = None


def _frobenius_upper(M: fmpq_mat) -> Fraction:
    """A rational upper bound of the Frobenius norm of M (the sum of squares is exact)."""
    s = fmpq(0)
    for x in M.entries():
        s += x * x
    return sqrt_upper(to_fraction(s))


def _a_lin_basis(spec: Spec) -> tuple[fmpq_mat, fmpq_mat, fmpq_mat]:
    """A_lin(ê_i) = A(ê_i) − A(0), exactly, so that A_lin(r) = Σ r_i A_lin(ê_i) (A is affine)."""
    zero = rational_matrix(error_matrix_exact(spec.robot, spec.gains, (Fraction(0),) * 3))
    out = []
    for i in range(3):
        e = [Fraction(int(i == j)) for j in range(3)]
        out.append(rational_matrix(error_matrix_exact(spec.robot, spec.gains, e)) - zero)
    return out[0], out[1], out[2]


def verify_periodic(
    spec: Spec,
    chord: ChordData,
    P: Sequence[fmpq_mat],
    Y: Sequence[fmpq_mat],
    alpha: Fraction,
    e23_bound: Fraction,
    level: Fraction | None,
    initial_factor: Fraction = Fraction(1),
) -> PeriodicVerification:
    """Prove a periodic certificate in exact arithmetic (module docstring, every condition).

    With a level and an initial state, e0 ∈ Ω(t0) is proved for the initial error at speed
    factor ``initial_factor`` (e0 = (q(0) − q*(0), q̇(0) − k q̇*(0)), docs/verdicts.md#speed-margin).
    """
    n = chord.n
    if len(P) != n or len(Y) != n:
        return PeriodicVerification(False, "P, Y: the grid and the number of P_k or Y_k differ")
    a2 = to_fmpq(2 * alpha)
    quarter = fmpq(1, 4)
    pivots: list[fmpq] = []

    def check(M: fmpq_mat, what: str) -> str | None:
        if M.transpose() != M:
            return f"{what} is not symmetric"
        pivot = _min_pivot_if_positive_definite(M)
        if pivot is None:
            return f"{what} fails"
        pivots.append(pivot)
        return None

    for k in range(n):
        if (why := check(P[k], f"P[{k}]: P_{k} ≻ 0")) is not None:
            return PeriodicVerification(False, why)
    # The region's conditions are cheap: proved before the decrease conditions.
    if level is not None:
        for k in range(n):
            pinv66 = inverse_diagonal_entry(P[k], 5)
            if level * pinv66 > e23_bound**2:
                return PeriodicVerification(
                    False,
                    f"claim.region_level, claim.e23_bound: Ω(t_{k}) is not inside the e23 "
                    "interval |e23| ≤ b",
                )
        box = spec.initial_error_enclosure(initial_factor)
        if box is not None and quad_upper(P[0], box) > level:
            at = "" if initial_factor == 1 else f" at speed factor {float(initial_factor):g}"
            return PeriodicVerification(
                False, f"claim.initial_error_inside: the initial error{at} is not inside Ω(t0)"
            )
    A_at = [exact_error_matrix(spec.robot, spec.gains, chord.point(k)) for k in range(n)]
    basis = _a_lin_basis(spec)
    for k in range(n):
        P0, P1 = P[k], P[(k + 1) % n]
        dP = P1 - P0
        A0, A1 = A_at[k], A_at[(k + 1) % n]
        dA = A1 - A0
        F2 = dA.transpose() * dP + dP * dA
        if (why := check(Y[k], f"Y[{k}]: Y_{k} ≻ 0")) is not None:
            return PeriodicVerification(False, why)
        if (why := check(Y[k] + F2, f"Y[{k}]: Y_{k} + F2_{k} ≻ 0 (interval {k})")) is not None:
            return PeriodicVerification(False, why)
        delta = chord.remainders[k]
        r3 = delta[2] + e23_bound
        shift = to_fmpq(chord.inv_h_err[k] * _frobenius_upper(dP))
        eye = fmpq_mat(6, 6)
        for i in range(6):
            eye[i, i] = shift
        dP_h = dP * to_fmpq(chord.inv_h[k])
        radii = (to_fmpq(delta[0]), to_fmpq(delta[1]), to_fmpq(r3))
        for end, (Pe, Ae) in enumerate(((P0, A0), (P1, A1))):
            # −(base + L(r)ᵀPe + PeL(r)) − ε_h‖ΔP‖I with L(r) = Σ r_i A_lin(ê_i): the three
            # terms r_i(A_lin(ê_i)ᵀPe + PeA_lin(ê_i)) are formed once per end, then signed.
            neg_base = -(dP_h + Ae.transpose() * Pe + Pe * Ae + a2 * Pe + quarter * Y[k]) - eye
            terms = []
            for i in range(3):
                BP = basis[i].transpose() * Pe
                terms.append((BP + BP.transpose()) * radii[i])
            # The 8 sign vertices as a tree of partial sums (14 matrix additions, not 24),
            # in the order of itertools.product((−1, 1), repeat=3).
            vertices = [neg_base]
            for term in terms:
                vertices = [M + sign_term for M in vertices for sign_term in (term, -term)]
            what = f"P, Y, claim.decay_rate: decrease condition on interval {k} at end {end}"
            for M in vertices:
                if (why := check(M, what)) is not None:
                    return PeriodicVerification(False, why)
    return PeriodicVerification(True, "", to_fraction(min(pivots)) if pivots else None)


def _min_pivot_if_positive_definite(M: fmpq_mat) -> fmpq | None:
    """The least LDLᵀ pivot of the symmetric rational M when M ≻ 0, else None; exact.

    Sylvester's criterion as in :func:`~omnicert.numeric.exact.prove_positive_definite` (M ≻ 0
    iff every leading principal minor is > 0; the pivots are d_k = Δ_k/Δ_{k−1}), with the minors
    of the integer matrix λM (λ a common denominator) from one fraction-free (Bareiss) elimination:
    its k-th pivot is Δ_k(λM), every division exact.  FLINT's ``fflu`` does it in C when it
    needs no row exchange (P·λM = L·D⁻¹·U with P = I: then U's diagonal holds the leading
    minors); otherwise (a zero leading minor, so M is not ≻ 0) the elimination here decides.
    """
    n = M.nrows()
    num, den = M.numer_denom()
    perm, _, _, U = num.fflu()
    if perm.is_one():
        # Pivot k is Δ_k/(Δ_{k−1}·λ); all positive, so they are compared by cross products and
        # only the least is reduced to lowest terms.
        previous_minor = fmpz(1)
        least_num, least_den = fmpz(0), fmpz(0)
        for k in range(n):
            minor = U[k, k]
            if minor <= 0:
                return None
            pden = previous_minor * den
            if k == 0 or minor * least_den < least_num * pden:
                least_num, least_den = minor, pden
            previous_minor = minor
        return fmpq(least_num, least_den)
    return _bareiss_min_pivot(num, den)


def _bareiss_min_pivot(num: fmpz_mat, den: fmpz) -> fmpq | None:
    """:func:`_min_pivot_if_positive_definite` of num/den by Bareiss elimination in Python."""
    n = num.nrows()
    a = [[num[i, j] for j in range(n)] for i in range(n)]
    previous = fmpz(1)
    least: fmpq | None = None
    for k in range(n):
        minor = a[k][k]
        if minor <= 0:
            return None
        pivot = fmpq(minor, previous * den)
        least = pivot if least is None or pivot < least else least
        for i in range(k + 1, n):
            aik = a[i][k]
            row, top = a[i], a[k]
            for j in range(k + 1, n):
                row[j] = (row[j] * minor - aik * top[j]) // previous
        previous = minor
    return least


def scale_chord(chord: ChordData, factor: Fraction) -> ChordData:
    """Chord data of the reference run k times faster, from the declared one's, exactly.

    With x2*_k(t) = k·x2*(kt) on the same phase grid: the chord points and remainders scale by
    k (|x2*_k − k·chord| = k·|x2* − chord| ≤ k·δ) and so does 1/h (the intervals shrink by k).
    """
    k = Fraction(factor)
    return ChordData(
        chord.phases,
        tuple((k * p[0], k * p[1], k * p[2]) for p in chord.points),
        tuple((k * r[0], k * r[1], k * r[2]) for r in chord.remainders),
        tuple(k * x for x in chord.inv_h),
        tuple(k * x for x in chord.inv_h_err),
    )


def verify_chord_enclosure(
    rebuilt: ChordData, points: Sequence[Point], remainders: Sequence[Point]
) -> str | None:
    """Prove that declared chord data enclose the reference; None, or why not.

    ``rebuilt`` is :func:`chord_data` of the spec on the declared phases: x2*(t) lies within
    δ_k (componentwise) of its chord ℓ_k(θ) = (1−θ)ṽ_k + θṽ_{k+1}.  A declared chord with points
    w_k differs from ℓ_k by at most max(|w_k − ṽ_k|, |w_{k+1} − ṽ_{k+1}|) (the difference of two
    chords is itself a chord), so the declared remainders d_k enclose the reference when

        d_k ≥ δ_k + max(|w_k − ṽ_k|, |w_{k+1} − ṽ_{k+1}|)   componentwise, on every interval.

    With equal points (the usual case) this is d_k ≥ δ_k; declared data that a different build
    of the rigorous enclosures produced still verify as long as they enclose.
    """
    n = rebuilt.n
    if len(points) != n:
        return f"grid.chord_points: {len(points)} points for {n} intervals"
    if len(remainders) != n:
        return f"grid.remainders: {len(remainders)} remainders for {n} intervals"
    for k in range(n):
        k1 = (k + 1) % n
        for i in range(3):
            moved = max(
                abs(points[k][i] - rebuilt.points[k][i]),
                abs(points[k1][i] - rebuilt.points[k1][i]),
            )
            if remainders[k][i] < rebuilt.remainders[k][i] + moved:
                what = "grid.remainders" if moved == 0 else "grid.chord_points, grid.remainders"
                return (
                    f"{what}: on interval {k} the declared chord and remainder do not enclose "
                    f"the reference velocity (component {i + 1}: remainder "
                    f"{float(remainders[k][i]):.6g} < rigorous "
                    f"{float(rebuilt.remainders[k][i]):.6g} + chord offset {float(moved):.3g})"
                )
    return None


def with_declared_chords(
    rebuilt: ChordData, points: Sequence[Point], remainders: Sequence[Point]
) -> ChordData:
    """The rebuilt chord data with the declared points and remainders (after the proof above)."""
    return ChordData(
        rebuilt.phases, tuple(points), tuple(remainders), rebuilt.inv_h, rebuilt.inv_h_err
    )
