"""The common-P search's bookkeeping, the exact proof of its solutions, and the local rate.

:class:`_Search` holds one analysis' solves: the pieces of the velocity set S at given speed
factors and e23 interval (docs/methods/common-lmi.md#velocity-set), the cache of the solves,
their counts and times.  :func:`_prove` rounds a float solution and proves it exactly
(docs/methods/common-lmi.md#exact-verification); :func:`_local_rate` is the largest rate on
its grid with a proved P as the region shrinks to a point
(docs/methods/common-lmi.md#rate-and-region).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from omnicert.analyses.grid import largest_true
from omnicert.analyses.margins import RATE_FLOOR
from omnicert.core.error_dynamics import error_matrix
from omnicert.core.spec import Spec
from omnicert.numeric import sdp as _sdp
from omnicert.numeric.exact import (
    dyadic_floor,
    inverse_diagonal_entry,
    round_dyadic,
    round_symmetric,
)
from omnicert.numeric.scaling import Similarity, balancing
from omnicert.proofs.common import CommonCertificate, verify_common
from omnicert.proofs.torque_bound import feedforward_sup, feedforward_torque, torque_scaling
from omnicert.proofs.velocity_set import Point, VelocitySet, velocity_set

__all__ = ["RATE_GRID", "local_decay_rate"]


#: Bisections on α end on the grid α_j = α_ub·j/2¹⁰ (α_ub the slowest frozen piece's rate, an
#: upper bound of any common-P rate): the result depends on the problem, never on the bracket.
#: 2⁻¹⁰ of α_ub is 0.1 % of the rate, well inside what a user reads.
RATE_GRID = 1 << 10
#: P is rounded to this dyadic grid before the exact test (keeps the rationals short).
_ROUND_BITS = 48
#: Relative slack kept between e0ᵀPe0 and the level c, so that the exact test of "inside" has
#: room for the rounding of P.
_INSIDE_SLACK = 1e-6

#: How many grid steps a search backs off when an exact proof fails at its tightest point.
_BACKOFF = 6


def _coupling(spec: Spec) -> np.ndarray:
    """B = (a/d1)[ê5, −ê4] of the disc S-procedure (:mod:`omnicert.numeric.sdp`), floats."""
    g = float(spec.robot.a / spec.robot.d1)
    B = np.zeros((6, 2))
    B[4, 0] = g
    B[3, 1] = -g
    return B


@dataclass(frozen=True, slots=True)
class _Found:
    """A float solution the search accepted, before its exact proof."""

    alpha: float
    b: Fraction
    P: np.ndarray
    multipliers: np.ndarray
    level: float | None


@dataclass(slots=True)
class _Search:
    """Bookkeeping of one LMI analysis: the solve cache, counts and times (not a result)."""

    spec: Spec
    S: VelocitySet
    solves: int = 0
    solver_seconds: float = 0.0
    wall_seconds: float = 0.0
    last_failure: str = ""
    cache: dict[tuple[Any, ...], _sdp.SolveOutcome] = field(default_factory=dict)
    #: :func:`_coupling` of the spec, made once per search (read-only: shared by the pieces).
    coupling: np.ndarray | None = None
    #: :meth:`pieces` by (factors, b).
    piece_cache: dict[tuple[Any, ...], _sdp.Pieces] = field(default_factory=dict)
    #: :meth:`solve_pieces` by (factors, b).
    scaled_cache: dict[tuple[Any, ...], _sdp.Pieces] = field(default_factory=dict)
    #: The similarity e = T z of every solve (:meth:`similarity`), made once per search.
    _similarity: Similarity | None = None

    def similarity(self) -> Similarity:
        """The similarity e = T z: the balancing of the pieces at factor 1 (numeric.scaling).

        A function of the spec alone (the pieces of S at factor 1 and b = 0), the same for
        every solve of the search: the solver meets T⁻¹A(s)T, whose entries are balanced
        (docs/methods/common-lmi.md#scale).
        """
        if self._similarity is None:
            p = self.pieces((Fraction(1),), Fraction(0))
            self._similarity = balancing(np.concatenate([p.points, p.discs]))
        return self._similarity

    def solve_pieces(self, factors: Sequence[Fraction], b: Fraction) -> _sdp.Pieces:
        """:meth:`pieces` in the coordinates z of :meth:`similarity`, what the solver sees.

        T⁻¹A(s)T for every matrix, T⁻¹B for the discs' coupling and t6²r² for their radii², so
        a disc's multiplier λ is the same in both coordinates (numeric.scaling).
        """
        key = (tuple(factors), b)
        cached = self.scaled_cache.get(key)
        if cached is None:
            p, T = self.pieces(factors, b), self.similarity()
            cached = _sdp.Pieces(
                points=T.matrices(p.points),
                discs=T.matrices(p.discs),
                radii2=p.radii2 * T.t[5] ** 2,
                coupling=T.inputs(p.coupling),
            )
            for array in (cached.points, cached.discs, cached.radii2, cached.coupling):
                array.flags.writeable = False
            self.scaled_cache[key] = cached
        return cached

    def pieces(self, factors: Sequence[Fraction], b: Fraction) -> _sdp.Pieces:
        """The float pieces of S at the factors and e23 interval b, once per search.

        A pure function of the search's spec and S; the arrays are read-only (shared by the
        solves and candidate tests that ask for the same factors and b).
        """
        key = (tuple(factors), b)
        cached = self.piece_cache.get(key)
        if cached is None:
            cached = self.piece_cache[key] = self._pieces(factors, b)
        return cached

    def _pieces(self, factors: Sequence[Fraction], b: Fraction) -> _sdp.Pieces:
        points, discs = self.S.pieces(factors, b)
        robot, gains = self.spec.robot, self.spec.gains

        def mats(ss: Sequence[Point]) -> np.ndarray:
            if not ss:
                return np.zeros((0, 6, 6))
            return error_matrix(robot, gains, np.array([[float(x) for x in p] for p in ss]))

        if self.coupling is None:
            self.coupling = _coupling(self.spec)
            self.coupling.flags.writeable = False
        out = _sdp.Pieces(
            points=mats(points),
            discs=mats([c for c, _ in discs]),
            radii2=np.array([float(r) ** 2 for _, r in discs]),
            coupling=self.coupling,
        )
        for array in (out.points, out.discs, out.radii2):
            array.flags.writeable = False
        return out

    def rate(self, factors: tuple[Fraction, ...], b: Fraction, alpha: float) -> _sdp.SolveOutcome:
        key = ("rate", factors, b, alpha)
        if key not in self.cache:
            self.cache[key] = self._count(_sdp.solve_rate(self.solve_pieces(factors, b), alpha))
        return self.cache[key]

    def region(self, factors: tuple[Fraction, ...], b: Fraction, alpha: float) -> _sdp.SolveOutcome:
        key = ("region", factors, b, alpha)
        if key not in self.cache:
            torque = self._torque(factors)
            self.cache[key] = self.region_budget(factors, b, alpha, torque)
        return self.cache[key]

    def region_budget(
        self,
        factors: tuple[Fraction, ...],
        b: Fraction,
        alpha: float,
        torque: tuple[np.ndarray, float] | None,
    ) -> _sdp.SolveOutcome:
        """The ``region`` problem with the torque budget (S M, τ²) given, counted, not cached.

        Solved in z (numeric.scaling): initial errors T⁻¹e0, e23 bound b/t6, S M T.
        """
        T = self.similarity()
        errors = T.states(_errors(self.spec, factors))
        scaled = None if torque is None else (T.outputs(torque[0]), torque[1])
        return self._count(
            _sdp.solve_region(
                self.solve_pieces(factors, b), alpha, float(b) / T.t[5], errors, scaled
            )
        )

    def least_torque(
        self, factors: tuple[Fraction, ...], b: Fraction, alpha: float
    ) -> _sdp.SolveOutcome:
        """The ``torque`` problem at α and b (solved in z, numeric.scaling), counted."""
        T = self.similarity()
        errors = T.states(_errors(self.spec, factors))
        return self._count(
            _sdp.solve_torque(
                self.solve_pieces(factors, b),
                alpha,
                float(b) / T.t[5],
                errors,
                T.outputs(torque_scaling(self.spec)),
            )
        )

    def feedforward_bounds(self) -> tuple[Fraction, Fraction]:
        """:func:`feedforward_sup` of the spec (a branch and bound, which keeps its last result)."""
        return feedforward_sup(self.spec)

    def _torque(self, factors: Sequence[Fraction]) -> tuple[np.ndarray, float] | None:
        """The region problem's torque budget when a limit is declared (torque_bound).

        On Ω = {eᵀPe ≤ 1} the feedback torque is at most √2·τ when S M P⁻¹ Mᵀ S ⪯ τ²I, so
        τ = (limit − feed-forward at the fastest factor)/√2, with 0.1 % kept for the proof.
        """
        limits = self.spec.limits
        if limits is None:
            return None
        room = float(limits.wheel_torque) - feedforward_torque(
            self.spec, max(factors), self.feedforward_bounds()
        )
        # Ω = {eᵀPe ≤ 1}: the feedback torque is at most τ (torque_scaling), 0.1 % kept for the
        # rounding of P.
        tau = max(room, 0.0) * 0.999
        return torque_scaling(self.spec), tau * tau

    def count(self, out: _sdp.SolveOutcome) -> _sdp.SolveOutcome:
        """Count one solve of this search (its time and its failure, if any)."""
        return self._count(out)

    def _count(self, out: _sdp.SolveOutcome) -> _sdp.SolveOutcome:
        self.solves += 1
        self.solver_seconds += out.solve_seconds
        self.wall_seconds += out.wall_seconds
        if not out.ok:
            self.last_failure = out.message
        return out

    def found(
        self, out: _sdp.SolveOutcome, alpha: float, b: Fraction, level: float | None
    ) -> _Found:
        """A solve's solution as a :class:`_Found`, P back in the coordinates e (P = T⁻ᵀP_zT⁻¹)."""
        assert out.P is not None and out.multipliers is not None
        return _Found(alpha, b, self.similarity().lyapunov_back(out.P), out.multipliers, level)


def _rate_upper_bound(search: _Search, factors: tuple[Fraction, ...]) -> float:
    """Min over the pieces' centre matrices of −max Re λ(A) [1/s].

    No common P certifies a faster rate: a point of S is a frozen system that V must certify at
    rate α.
    """
    p = search.pieces(factors, Fraction(0))
    mats = np.concatenate([p.points, p.discs])
    return float(min(-np.max(np.linalg.eigvals(A).real) for A in mats))


def _errors(spec: Spec, factors: Sequence[Fraction]) -> list[np.ndarray]:
    out = []
    for k in factors:
        e = spec.initial_error(float(k))
        if e is not None:
            out.append(e)
    return out


def _local_rate(
    search: _Search, factors: tuple[Fraction, ...]
) -> tuple[float, int, CommonCertificate] | str:
    """Largest α on its grid with a proved common P at b = 0: (α_ub, grid index, certificate).

    The tightest grid point's solution is the worst conditioned; when its exact proof fails the
    search backs off a few grid steps (each one costs 2⁻¹⁰ of α_ub, see RATE_GRID).  Returns
    the reason when there is none.
    """
    ub = _rate_upper_bound(search, factors)
    if ub <= RATE_FLOOR:
        return f"a frozen system of S decays at only {ub:.4g} 1/s"

    def alpha_of(j: int) -> float:
        return max(ub * j / RATE_GRID, RATE_FLOOR)

    def ok(j: int) -> bool:
        return search.rate(factors, Fraction(0), alpha_of(j)).ok

    if not ok(0):
        return search.last_failure or "no common P exists at any positive rate"
    top = largest_true(ok, 0, RATE_GRID)
    failure = ""
    for j in range(top, max(top - _BACKOFF, -1), -1):
        out = search.rate(factors, Fraction(0), alpha_of(j))
        if not out.ok:
            continue
        cert = _prove(search, factors, search.found(out, alpha_of(j), Fraction(0), None))
        if isinstance(cert, CommonCertificate):
            return ub, j, cert
        failure = cert
    return f"exact re-verification failed: {failure}"


def _prove(
    search: _Search, factors: tuple[Fraction, ...], found: _Found
) -> CommonCertificate | str:
    """Round a float solution and prove it exactly; the certificate, or the failing condition."""
    spec = search.spec
    P = round_symmetric(found.P, _ROUND_BITS)
    multipliers = tuple(round_dyadic(float(x), _ROUND_BITS) for x in found.multipliers)
    alpha = dyadic_floor(found.alpha)
    level: Fraction | None = None
    if found.level is not None:
        # The largest level whose Ω lies in |e23| ≤ b, computed exactly from the rounded P
        # (the solve made (P⁻¹)₆₆ ≤ b² tight, so rounding may move it either way); with an
        # initial state Ω = {eᵀPe ≤ 1} was solved for, and the slack on e0ᵀPe0 ≤ 1 absorbs it.
        level = found.b**2 / inverse_diagonal_entry(P, 5)
        if spec.initial_state is not None:
            level = min(level, Fraction(1))
    check = verify_common(spec, P, multipliers, alpha, search.S, factors, found.b, level)
    if not check.ok:
        return check.reason
    assert check.min_pivot is not None
    inside = None if spec.initial_state is None or level is None else True
    return CommonCertificate(
        P, multipliers, alpha, found.b, level, factors, search.S, check.min_pivot, inside
    )


def local_decay_rate(spec: Spec, factor: Fraction = Fraction(1)) -> float | None:
    """The proved local common-P rate at one speed factor k [1/s], or None (for plots).

    The same search and exact proof as :func:`analyse`'s ``local_decay_rate``, for the declared
    trajectory run k times faster (only k·S is covered, not [1, k]).
    """
    scaled = spec.trajectory.scaled(Fraction(factor)) if factor != 1 else spec.trajectory
    search = _Search(spec, velocity_set(scaled))
    one = (Fraction(1),)
    local = _local_rate(search, one)
    return None if isinstance(local, str) else float(local[2].alpha)
