"""The common-P speed margin: the largest grid factor k whose claim is proved on [1, k].

One P proved on the pieces of S and of kS holds on conv(S ∪ kS), so the margin is searched on
the speed grid, steered by the first solve of each step (docs/methods/common-lmi.md#speed-margin);
each factor's claim carries every declared requirement (docs/verdicts.md#speed-margin).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction

import numpy as np

from omnicert.analyses.grid import largest_true
from omnicert.analyses.lmi.candidate import _candidate_test
from omnicert.analyses.lmi.region import _hinted_region, _region_exists
from omnicert.analyses.lmi.search import _Found, _prove, _Search
from omnicert.analyses.margins import feedforward_cap, initial_error_cap, torque_cap
from omnicert.analyses.records import SPEED_GRID, speed_factor
from omnicert.core.error_dynamics import error_matrix
from omnicert.proofs.common import CommonCertificate

__all__: list[str] = []


def _speed_factor(i: int, below: bool) -> Fraction:
    """Grid point i of the speed-factor search (see SPEED_GRID), as a short rational.

    Factors k ≥ 1 are on the log grid of :func:`omnicert.analyses.records.speed_factor`,
    factors below 1 on i/2¹⁰.
    """
    if below:
        return Fraction(i, SPEED_GRID)
    return speed_factor(i)


def _claim_holds(
    search: _Search, factors: tuple[Fraction, ...], alpha: float, hint: Fraction | None = None
) -> _Found | None:
    """The declared claim at rate α over the factors.

    With a region holding the initial errors when an initial state is declared, else local.
    """
    if search.spec.initial_state is not None:
        return _region_exists(search, factors, alpha, hint)
    out = search.rate(factors, Fraction(0), alpha)
    return search.found(out, alpha, Fraction(0), None) if out.ok else None


def _speed_margin(
    search: _Search,
    holds_at_one: bool,
    alpha_req: float,
    meets: Callable[[CommonCertificate], CommonCertificate | None],
    hint: Fraction | None = None,
    start: CommonCertificate | None = None,
) -> tuple[Fraction, bool, CommonCertificate | None]:
    """Largest grid factor k whose claim (with requirements) is proved on [1, k] (or [0, k]).

    ``meets`` returns the proved certificate with what it needs to meet every requirement (its
    torque bound at k) or None when it misses one.  The search on the speed grid is bracketed
    from both sides before it bisects (docs/methods/common-lmi.md#speed-margin):

    - from above, the largest grid factor below the first one at which a frozen system of the
      claim's velocity set is not stable at the rate (:func:`_frozen_cap`: no common P exists
      beyond it), and the one where the feed-forward torque alone exceeds a declared limit
      (:func:`omnicert.analyses.margins.feedforward_cap`);
    - from below, the largest factor that a proved certificate's own P, e23 interval and level
      still prove (:func:`_jump`), for ``start`` (the declared speed's certificate) and for
      every certificate a probe proves, so that the bisection moves its lower end past a
      probe whenever that probe's P reaches further.

    Every factor reported is proved exactly with every requirement; the indices visited depend
    on the problem alone.
    """
    below = not holds_at_one
    proofs: dict[int, CommonCertificate | None] = {}

    def factors_of(i: int) -> tuple[Fraction, ...]:
        k = _speed_factor(i, below)
        return (Fraction(0), k) if below else (Fraction(1), k)

    def settle(f: tuple[Fraction, ...], found: _Found | None) -> CommonCertificate | None:
        cert = None if found is None else _prove(search, f, found)
        return meets(cert) if isinstance(cert, CommonCertificate) else None

    def proved(i: int) -> CommonCertificate | None:
        if i not in proofs:
            f = factors_of(i)
            proofs[i] = settle(f, _claim_holds(search, f, alpha_req, hint))
        return proofs[i]

    def cheap(i: int) -> bool:
        # The first solve of ``proved(i)``: the region at the hinted b (cached, so ``proved``
        # reuses it); when it holds the initial errors and its proof passes, ``proved(i)`` is
        # that result.
        if i in proofs:
            return proofs[i] is not None
        f = factors_of(i)
        if search.spec.initial_state is None or hint is None:
            return proved(i) is not None
        found = _hinted_region(search, f, alpha_req, hint)
        if found is None:
            return False
        proofs[i] = settle(f, found)  # what proved(i) computes from the same solve
        return proofs[i] is not None

    if below:
        if proved(1) is None:
            return Fraction(0), False, None
        i = largest_true(lambda j: proved(j) is not None, 1, SPEED_GRID - 1, cheap=cheap)
        return _speed_factor(i, True), False, proved(i)
    # The declared speed holds (holds_at_one); the cap SPEED_GRID is k = SPEED_CAP.
    top = min(max(0, feedforward_cap(search.spec)), _frozen_cap(search, alpha_req))
    if top <= 0:
        return Fraction(1), False, None
    lo = 0
    best: CommonCertificate | None = None

    def advance(i: int, cert: CommonCertificate) -> None:
        nonlocal lo, best
        if i > lo:
            lo, best = i, cert
        j, jumped = _jump(search, cert, alpha_req, meets, top)
        if j > lo and jumped is not None:
            lo, best = j, jumped
            proofs[j] = jumped

    if start is not None:
        advance(0, start)
    i = _bracketed(proofs, cheap, proved, advance, lambda: lo, top)
    if i == 0:
        return Fraction(1), False, None
    cert = proofs.get(i) if proofs.get(i) is not None else best
    return _speed_factor(i, False), i == SPEED_GRID, cert


def _bracketed(
    proofs: dict[int, CommonCertificate | None],
    cheap: Callable[[int], bool],
    proved: Callable[[int], CommonCertificate | None],
    advance: Callable[[int, CommonCertificate], None],
    lower: Callable[[], int],
    top: int,
) -> int:
    """The largest proved grid index in [lower(), top]: a cheap-first bisection with jumps.

    As :func:`omnicert.analyses.grid.largest_true` with its ``cheap`` test (the top first, then
    a bisection on the cheap test, then the expensive test at the edge), except that every
    certificate proved on the way may move the lower end beyond its own index (``advance``).
    """
    hi = top + 1  # the first index known to fail (one past the top: never evaluated)

    def ok(i: int) -> bool:
        cert = proved(i)
        if cert is not None:
            advance(i, cert)
        return cert is not None

    def cheap_ok(i: int) -> bool:
        good = cheap(i)
        if good:
            cert = proofs.get(i)
            assert cert is not None
            advance(i, cert)
        return good

    if lower() >= top:
        return top
    if cheap_ok(top):
        return top
    hi = top
    while hi - lower() > 1:
        mid = (lower() + hi) // 2
        if not cheap_ok(mid):
            hi = mid
    edge = lower()
    if edge + 1 >= top or not ok(edge + 1):
        return lower()
    hi = top
    while hi - lower() > 1:
        mid = (lower() + hi) // 2
        if not ok(mid):
            hi = mid
    return lower()


def _frozen_cap(search: _Search, alpha: float) -> int:
    """The largest grid index below the first at which a frozen system is not stable at α.

    A common P at rate α over the claim's velocity set makes A(s) + αI Hurwitz at every s of
    it.  The claim on [1, k] holds every k′v (v a point of S, k′ in [1, k]) and, with an
    initial state, yaw rates up to |e0,23(k′)| away from it (the region holds e0(k′), inside
    |e23| ≤ b; |e0,23| is convex in k, so the largest over [1, k] is at an end): if A(k′v ±
    |e0,23(k′)|ê3) + αI is not Hurwitz for some piece point v, no claim on [1, k] holds for
    any k ≥ k′.  The first such grid factor is found by one batched eigenvalue computation
    over the grid (float: a bracket for the search, never a claim; a margin of 10⁻⁹ relative
    keeps rounding from cutting a factor that holds).
    """
    spec = search.spec
    points, discs = search.S.pieces((Fraction(1),), Fraction(0))
    samples = [tuple(float(x) for x in p) for p in points]
    for centre, radius in discs:
        c = [float(x) for x in centre]
        r = float(radius)
        samples.append(tuple(c))
        samples += [
            (c[0] + r * math.cos(t), c[1] + r * math.sin(t), c[2])
            for t in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)
        ]
    V = np.array(samples)  # (n, 3)
    ks = np.array([float(speed_factor(i)) for i in range(SPEED_GRID + 1)])
    e1 = spec.initial_error(1.0)
    if e1 is None:
        shifts = np.zeros_like(ks)
    else:
        e2 = spec.initial_error(2.0)
        assert e2 is not None
        shifts = np.abs(e1[5] + (ks - 1.0) * (e2[5] - e1[5]))
    S = ks[:, None, None] * V[None, :, :]  # (grid, n, 3)
    out = []
    for sign in (1.0, -1.0):
        Ss = S.copy()
        Ss[..., 2] += sign * shifts[:, None]
        out.append(Ss)
    allS = np.concatenate(out, axis=1).reshape(-1, 3)
    mats = error_matrix(spec.robot, spec.gains, allS)
    abscissa = np.linalg.eigvals(mats).real.max(axis=-1).reshape(len(ks), -1).max(axis=1)
    bad = np.nonzero(abscissa >= -alpha * (1.0 - 1e-9))[0]
    return SPEED_GRID if bad.size == 0 else int(bad[0]) - 1


def _jump(
    search: _Search,
    cert: CommonCertificate,
    alpha: float,
    meets: Callable[[CommonCertificate], CommonCertificate | None],
    top: int,
) -> tuple[int, CommonCertificate | None]:
    """The largest grid index ≤ ``top`` at which ``cert``'s own P proves the claim on [1, k].

    The same P, e23 interval b and level at rate α (the requirement): the decrease conditions
    on the pieces of S ⊕ [−b, b]ê3 at the factors 1 and k (the discs' multipliers chosen anew,
    :func:`omnicert.analyses.lmi.candidate._candidate_test`), the initial error at k inside Ω
    (:func:`omnicert.analyses.margins.initial_error_cap`) and the torque bound at k
    (:func:`omnicert.analyses.margins.torque_cap`) are each placed on the grid in floats, then
    the certificate at the least of them is proved exactly (stepping down a few grid points
    when the proof fails: rounding at the edge).  (0, None) when nothing above the
    certificate's own factor is proved.
    """
    spec = search.spec
    P = cert.P_float()
    b = cert.e23_bound
    level = cert.level
    k0 = max(cert.factors)
    first = next((i for i in range(SPEED_GRID + 1) if speed_factor(i) >= k0), SPEED_GRID)
    if first >= top:
        return 0, None

    def float_ok(i: int) -> bool:
        pieces = search.pieces((Fraction(1), speed_factor(i)), b)
        return _candidate_test(pieces, P, alpha) is not None

    hi = largest_true(float_ok, first, top, try_hi=True)
    if level is not None:
        hi = min(hi, torque_cap(spec, [cert.P], level, hi))
        if spec.initial_state is not None:
            hi = min(hi, initial_error_cap(spec, cert.P, level, hi))
    elif spec.limits is not None:
        hi = min(hi, torque_cap(spec, [cert.P], None, hi))
    for i in range(hi, max(hi - _JUMP_BACKOFF, first), -1):
        f = (Fraction(1), speed_factor(i))
        lams = _candidate_test(search.pieces(f, b), P, alpha)
        if lams is None:
            continue
        found = _Found(alpha, b, P, lams, None if level is None else 1.0)
        proved = _prove(search, f, found)
        if isinstance(proved, CommonCertificate):
            good = meets(proved)
            if good is not None:
                return i, good
    return 0, None


#: Grid steps the fixed-P jump backs off when its exact proof fails at the float edge.
_JUMP_BACKOFF = 4
