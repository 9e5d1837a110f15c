"""Taylor models and exact polynomials on the box [0, 1] × [−1, 1]ᵏ, in ball arithmetic.

The robust tube (docs/methods/robust.md#tube) bounds functions of the local time σ ∈ [0, 1] of
one interval and of the normalised uncertain parameters u ∈ [−1, 1]ᵏ.  Two kinds of object:

:class:`TM`, a Taylor model (Makino and Berz, *Taylor models and other validated functional
inclusion methods*, Int. J. Pure Appl. Math. 4, 2003, §2): a polynomial p(σ, u) = Σ c_(j,α) σʲu^α
with ball coefficients and a remainder r ≥ 0, standing for every function f with

    f(σ, u) ∈ p(σ, u) + [−r, r]   for every (σ, u) in the box.

Sums are exact; a product (one univariate product of FLINT's ``arb_poly``, the variables packed
by Kronecker substitution) keeps the terms of σ-degree ≤ :data:`SIGMA_DEGREE` and u-degree ≤ the
model's cap in every variable, and moves every other term into the remainder by its bound
(|σʲu^α| ≤ 1 on the box); the remainders propagate as |fg − pq| ≤ r_f·(|q| + r_g) + r_g·|p|.
:meth:`TM.bound` is Σ|coefficient| + r, an upper bound of |f| on the box, and
:meth:`TM.tight_bound` the same in the Chebyshev basis.

:class:`Poly`, an exact polynomial in (σ, u) (dyadic rational coefficients as balls), with
:func:`sup_of_roots`, a branch and bound for a rigorous upper bound of max_j (√q_j + c_j) over
the box (the certified position and heading bounds).
"""

from __future__ import annotations

import functools
import heapq
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from flint import arb, arb_mat, arb_poly, arb_series, ctx

from omnicert.numeric.numbers import arb_bounds, arb_from_fraction

__all__ = [
    "SIGMA_DEGREE",
    "TM",
    "Poly",
    "series_of",
    "sup_of_roots",
]

#: σ-degree kept in a Taylor model (higher terms go to the remainder).  With the robust
#: candidate's 128 intervals per period the reference's 8th Taylor coefficient over an interval
#: is below 10⁻⁵ of its value on the Table 1 lemniscate (the worst shape measured).
SIGMA_DEGREE = 7
#: Length of a σ-series built here.  Series arithmetic truncates to the context's length (10 by
#: default), and the reference's Taylor coefficients are read to degree SIGMA_DEGREE + 1, so the
#: length is raised, once.
_LENGTH = 2 * SIGMA_DEGREE + 2
ctx.cap = max(ctx.cap, _LENGTH)

Key = tuple[int, ...]


def _abs_upper(x: arb) -> arb:
    """An exact (point) ball ≥ |x|."""
    return abs(x).upper()


def series_of(coefficients: Sequence[arb | int]) -> arb_series:
    """A σ-series of the working length with these coefficients."""
    return arb_series(list(coefficients), prec=_LENGTH)


def _series_bound(s: arb_series, start: int = 0) -> arb:
    total = arb(0)
    for c in s.coeffs()[start:]:
        total += _abs_upper(c)
    return total


@functools.lru_cache(maxsize=32)
def _layout(k: int, cap: int) -> tuple[int, int, tuple[bool, ...]]:
    """(Lσ, Lu, kept): the packed layout of a Taylor model and which of its indices are kept.

    Index j + Lσ·(α1 + Lu·(α2 + …)), Lσ = 2·SIGMA_DEGREE + 1 and Lu = 2·cap + 1: a product of two
    kept terms (j ≤ SIGMA_DEGREE, αᵢ ≤ cap) lands on one index without carrying into the next
    variable (Kronecker substitution), so one univariate product of FLINT multiplies the models.
    """
    ls, lu = 2 * SIGMA_DEGREE + 1, 2 * cap + 1
    kept = []
    for idx in range(ls * lu**k):
        j, rest = idx % ls, idx // ls
        ok = j <= SIGMA_DEGREE
        for _ in range(k):
            ok = ok and rest % lu <= cap
            rest //= lu
        kept.append(ok)
    return ls, lu, tuple(kept)


def _index(j: int, alpha: Key, k: int, cap: int) -> int:
    ls, lu, _ = _layout(k, cap)
    out, scale = j, ls
    for a in alpha:
        out += a * scale
        scale *= lu
    return out


@dataclass(slots=True)
class TM:
    """A Taylor model in (σ, u) on [0, 1] × [−1, 1]ᵏ (module docstring).

    Attributes
    ----------
    poly
        Σ c_(j,α) σʲu^α packed into one polynomial (:func:`_layout`); only kept terms are
        non-zero.
    rem
        r ≥ 0 (an exact point ball): the model holds f up to ±r.
    k
        Number of u variables.
    cap
        Largest u-degree kept in each variable.
    """

    poly: arb_poly
    rem: arb
    k: int
    cap: int

    @classmethod
    def from_terms(cls, terms: Mapping[Key, Sequence[arb]], rem: arb, k: int, cap: int) -> TM:
        """Σ_α (Σ_j terms[α][j] σʲ) u^α ± rem; every degree must be within the caps."""
        _, _, kept = _layout(k, cap)
        out = [arb(0)] * len(kept)
        for alpha, coeffs in terms.items():
            for j, c in enumerate(coeffs):
                i = _index(j, alpha, k, cap)
                if j > SIGMA_DEGREE or not kept[i]:
                    raise ValueError("a term beyond the Taylor model's degrees")
                out[i] = c
        return cls(arb_poly(out), _abs_upper(rem), k, cap)

    @classmethod
    def constant(cls, value: arb | int | Fraction, k: int, cap: int) -> TM:
        """The constant ``value`` (a ball: its radius is kept in the coefficient)."""
        x = arb_from_fraction(value) if isinstance(value, Fraction) else arb(value)
        return cls(arb_poly([x]), arb(0), k, cap)

    @classmethod
    def of_sigma(cls, s: arb_series, rem: arb, k: int, cap: int) -> TM:
        """A function of σ alone: the polynomial ``s`` (degree ≤ SIGMA_DEGREE) and ``rem``."""
        coeffs = s.coeffs()
        extra = _series_bound(s, SIGMA_DEGREE + 1)
        return cls.from_terms(
            {(0,) * k: coeffs[: SIGMA_DEGREE + 1]}, _abs_upper(rem) + extra, k, cap
        )

    @classmethod
    def affine(
        cls, centre: Fraction, half_width: Fraction, axis: int | None, k: int, cap: int
    ) -> TM:
        """Centre + half_width·u_axis (a parameter over its interval; axis None: exact)."""
        terms: dict[Key, Sequence[arb]] = {(0,) * k: [arb_from_fraction(centre)]}
        if axis is not None and half_width != 0:
            key = tuple(1 if i == axis else 0 for i in range(k))
            terms[key] = [arb_from_fraction(half_width)]
        return cls.from_terms(terms, arb(0), k, cap)

    def terms(self) -> dict[Key, list[arb]]:
        """α ↦ the σ-coefficients of the kept terms (zeros dropped)."""
        ls, lu, _ = _layout(self.k, self.cap)
        out: dict[Key, list[arb]] = {}
        for idx, c in enumerate(self.poly.coeffs()):
            if c.is_zero():
                continue
            j, rest = idx % ls, idx // ls
            alpha = []
            for _ in range(self.k):
                alpha.append(rest % lu)
                rest //= lu
            row = out.setdefault(tuple(alpha), [arb(0)] * (SIGMA_DEGREE + 1))
            row[j] = c
        return out

    def bound(self) -> arb:
        """An exact point ball ≥ |f| on the whole box: Σ|monomial coefficient| + r (cheap)."""
        total = _abs_upper(self.rem)
        for c in self.poly.coeffs():
            # Not ``c != 0``: for a ball around 0 that is False (not certainly non-zero).
            if not c.is_zero():
                total += _abs_upper(c)
        return total

    def tight_bound(self) -> arb:
        """An exact point ball ≥ |f| on the box: Σ|Chebyshev coefficient| + r.

        The polynomial part is rewritten exactly in the tensor Chebyshev basis of the box
        (T_l(2σ − 1) T_α(u), each bounded by 1 there).  A small residual whose monomial
        coefficients cancel (an interpolation error, ~ T_(n+1)) keeps small Chebyshev
        coefficients, where Σ|monomial coefficient| can be 40 times its size.
        """
        dims = (SIGMA_DEGREE + 1, *((self.cap + 1,) * self.k))
        dense: list[arb] = [arb(0)] * math.prod(dims)
        strides = [math.prod(dims[i + 1 :]) for i in range(len(dims))]
        for key, coeffs in self.terms().items():
            base = sum(e * st for e, st in zip(key, strides[1:], strict=True))
            for j, c in enumerate(coeffs):
                dense[j * strides[0] + base] = c
        # One axis at a time: X (dim × rest, that axis first) ↦ M·X, in FLINT's arb_mat.
        shape = list(dims)
        for axis in range(len(dims)):
            n = shape[0]
            rest = len(dense) // n
            X = arb_mat(n, rest, dense)
            Y = _to_chebyshev(n, axis == 0) * X
            # Rotate: the next axis first (row-major order of the remaining axes kept).
            shape = shape[1:] + shape[:1]
            dense = [Y[i, j] for j in range(rest) for i in range(n)]
        total = _abs_upper(self.rem)
        for c in dense:
            total += _abs_upper(c)
        return total

    def _like(self, poly: arb_poly, rem: arb) -> TM:
        return TM(poly, rem, self.k, self.cap)

    def __add__(self, other: TM) -> TM:
        return self._like(self.poly + other.poly, self.rem + other.rem)

    def __neg__(self) -> TM:
        return self._like(-self.poly, self.rem)

    def __sub__(self, other: TM) -> TM:
        return self._like(self.poly - other.poly, self.rem + other.rem)

    def scale(self, x: arb | int | Fraction) -> TM:
        """x·f for a ball (or exact number) x."""
        c = arb_from_fraction(x) if isinstance(x, Fraction) else arb(x)
        return self._like(self.poly * c, self.rem * _abs_upper(c))

    def __mul__(self, other: TM) -> TM:
        _, _, kept = _layout(self.k, self.cap)
        coeffs = (self.poly * other.poly).coeffs()
        extra = arb(0)
        out = [arb(0)] * len(kept)
        for i, c in enumerate(coeffs):
            if kept[i]:
                out[i] = c
            elif not c.is_zero():
                extra += _abs_upper(c)
        # |fg − pq| ≤ r_f·(|q| + r_g) + r_g·|p| (the bounds are only needed when r ≠ 0).
        rem = extra
        if not self.rem.is_zero():
            rem += self.rem * other.bound()
        if not other.rem.is_zero():
            rem += other.rem * self._like(self.poly, arb(0)).bound()
        return self._like(arb_poly(out), _abs_upper(rem))


@functools.lru_cache(maxsize=16)
def _to_chebyshev(n: int, unit: bool) -> arb_mat:
    """M with x^m = Σ_i M[i][m] T_i(x) on [−1, 1] (``unit``: of σ^m with T_i(2σ − 1) on [0, 1]).

    x^m = 2^(1−m) Σ_{j ≤ m/2} C(m, j) T_(m−2j)(x) (the j = m/2 term halved; Mason and
    Handscomb, *Chebyshev Polynomials*, 2003, §2.3.1), and σ^m = 2^(−m) Σ_l C(m, l) x^l for
    σ = (1 + x)/2; exact rationals, then balls.
    """
    cheb = [[Fraction(0)] * n for _ in range(n)]
    for m in range(n):
        for j in range(m // 2 + 1):
            c = Fraction(math.comb(m, j), 2 ** (m - 1)) if m else Fraction(1)
            if m and 2 * j == m:
                c /= 2
            cheb[m - 2 * j][m] += c
    if unit:
        shifted = [[Fraction(0)] * n for _ in range(n)]
        for m in range(n):
            for l in range(m + 1):
                w = Fraction(math.comb(m, l), 2**m)
                for i in range(n):
                    shifted[i][m] += w * cheb[i][l]
        cheb = shifted
    return arb_mat([[arb_from_fraction(x) for x in row] for row in cheb])


def _coeff_array(shape: tuple[int, ...]) -> np.ndarray:
    out = np.empty(shape, dtype=object)
    for idx in np.ndindex(shape):
        out[idx] = arb(0)
    return out


@dataclass(frozen=True, slots=True)
class Poly:
    """An exact polynomial Σ c[j, α] σʲ u^α (``coeffs`` of shape (dσ+1, du+1, …), balls)."""

    coeffs: np.ndarray
    #: The innermost axis' polynomials (``flint.arb_poly``), one per leading index, built on
    #: the first evaluation.
    _inner: list[arb_poly] = field(init=False, repr=False, compare=False, default_factory=list)

    def _inner_polys(self) -> list[arb_poly]:
        if not self._inner:
            flat = self.coeffs.reshape(-1, self.coeffs.shape[-1])
            self._inner.extend(arb_poly(list(row)) for row in flat)
        return self._inner

    @property
    def k(self) -> int:
        """Number of u variables."""
        return self.coeffs.ndim - 1

    def __add__(self, other: Poly) -> Poly:
        shape = tuple(max(a, b) for a, b in zip(self.coeffs.shape, other.coeffs.shape, strict=True))
        out = _coeff_array(shape)
        out[tuple(slice(0, n) for n in self.coeffs.shape)] += self.coeffs
        out[tuple(slice(0, n) for n in other.coeffs.shape)] += other.coeffs
        return Poly(out)

    def __mul__(self, other: Poly) -> Poly:
        """The product, by Kronecker substitution.

        The coefficient arrays are packed into univariate polynomials with the product's
        strides (no index can carry into the next), multiplied by FLINT and unpacked.
        """
        shape = tuple(a + b - 1 for a, b in zip(self.coeffs.shape, other.coeffs.shape, strict=True))
        strides = [math.prod(shape[i + 1 :]) for i in range(len(shape))]

        def packed(c: np.ndarray) -> arb_poly:
            out = [arb(0)] * math.prod(shape)
            for idx in np.ndindex(c.shape):
                out[sum(i * st for i, st in zip(idx, strides, strict=True))] = c[idx]
            return arb_poly(out)

        prod = (packed(self.coeffs) * packed(other.coeffs)).coeffs()
        flat = np.empty(math.prod(shape), dtype=object)
        flat[:] = [arb(0)] * flat.size
        flat[: len(prod)] = prod
        return Poly(flat.reshape(shape))

    def derivative(self, axis: int) -> Poly:
        """∂/∂(variable ``axis``): 0 is σ, i ≥ 1 is u_i."""
        n = self.coeffs.shape[axis]
        if n == 1:
            return Poly(_coeff_array(self.coeffs.shape))
        moved = np.moveaxis(self.coeffs, axis, 0)[1:].copy()
        for j in range(moved.shape[0]):
            moved[j] = moved[j] * (j + 1)
        return Poly(np.moveaxis(moved, 0, axis))

    def __call__(self, point: Sequence[arb]) -> arb:
        """The value at a point or box (a ball per variable), by Horner's rule on each axis."""
        values = [p(point[-1]) for p in self._inner_polys()]
        shape = self.coeffs.shape[:-1]
        for x in reversed(point[:-1]):
            n = shape[-1]
            values = [arb_poly(values[i : i + n])(x) for i in range(0, len(values), n)]
            shape = shape[:-1]
        return values[0]


Box = tuple[tuple[float, float], ...]


def _ball(lo: float, hi: float) -> arb:
    return arb(lo).union(arb(hi))


def _upper_on(q: Poly, grads: Sequence[Poly], box: Box) -> tuple[arb, arb]:
    """(upper bound of q on the box, q at a point of it): monotonicity and the mean value.

    In each variable whose partial derivative has one sign on the box the maximum lies on one
    face, so that variable is fixed there; in the others q ≤ q(c) + Σ ∂ᵢq(box)·(xᵢ − cᵢ)
    (the mean-value theorem), c the centre (moved to the faces).
    """
    balls = [_ball(lo, hi) for lo, hi in box]
    centre = [0.5 * (lo + hi) for lo, hi in box]
    point = list(centre)
    slopes = [g(balls) for g in grads]
    free = []
    for i, (lo, hi) in enumerate(box):
        s = slopes[i]
        if s >= 0:
            point[i] = hi
        elif s <= 0:
            point[i] = lo
        else:
            free.append(i)
    value = q([arb(x) for x in point])
    up = value
    for i in free:
        lo, hi = box[i]
        up = up + slopes[i] * (_ball(lo, hi) - point[i])
    direct = q(balls)
    best = min(up.upper(), direct.upper())
    # q at the moved centre is q at a point of the box: a lower bound of its maximum.
    return best, value


def sup_of_roots(
    items: Sequence[tuple[Poly, Fraction]],
    k: int,
    rtol: float = 1e-4,
    max_boxes: int = 4000,
    target: Fraction | None = None,
) -> Fraction:
    """A rational upper bound of max over j and the box of √q_j(σ, u) + c_j (q_j ≥ 0).

    Branch and bound over [0, 1] × [−1, 1]ᵏ for every item at once: the box of the largest
    upper bound is halved along its widest variable (σ counted at half its width, its range
    being half as long) until that bound is within ``rtol`` of the best value seen at a centre,
    or, with ``target``, below it; after ``max_boxes`` splits the largest upper bound left is
    returned (still rigorous, only less tight).
    """
    heap: list[tuple[float, int, int, Box, arb]] = []
    best_below = 0.0
    grads = [[q.derivative(i) for i in range(k + 1)] for q, _ in items]
    roots = [arb_from_fraction(c) for _, c in items]
    counter = itertools.count()

    def push(j: int, box: Box) -> None:
        nonlocal best_below
        up, mid = _upper_on(items[j][0], grads[j], box)
        up_root = (up if up > 0 else arb(0)).sqrt() + roots[j]
        below = max(mid.lower(), arb(0)).sqrt() + roots[j]
        best_below = max(best_below, float(below.lower()))
        heapq.heappush(heap, (-float(up_root.upper()), next(counter), j, box, up_root.upper()))

    full: Box = ((0.0, 1.0), *(((-1.0, 1.0),) * k))
    for j in range(len(items)):
        push(j, full)
    for _ in range(max_boxes):
        neg, _, j, box, _ = heap[0]
        up = -neg
        if target is not None and up <= float(target):
            break
        if up - best_below <= rtol * max(best_below, 1e-30):
            break
        heapq.heappop(heap)
        widths = [(hi - lo) * (0.5 if i == 0 else 1.0) for i, (lo, hi) in enumerate(box)]
        axis = int(np.argmax(widths))
        lo, hi = box[axis]
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            heapq.heappush(heap, (neg, next(counter), j, box, arb(up)))
            break
        for part in ((lo, mid), (mid, hi)):
            push(j, tuple(part if i == axis else b for i, b in enumerate(box)))
    top = max(entry[4] for entry in heap)
    return arb_bounds(top)[1]
