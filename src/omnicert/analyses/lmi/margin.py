"""The common-P speed margin: the largest grid factor k whose claim is proved on [1, k].

One P proved on the pieces of S and of kS holds on conv(S ∪ kS), so the margin is searched on
the speed grid, steered by the first solve of each step (docs/methods/common-lmi.md#speed-margin);
each factor's claim carries every declared requirement (docs/verdicts.md#speed-margin).
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction

from omnicert.analyses.grid import largest_true
from omnicert.analyses.lmi.region import _hinted_region, _region_exists
from omnicert.analyses.lmi.search import _Found, _prove, _Search
from omnicert.analyses.margins import feedforward_cap
from omnicert.analyses.records import SPEED_GRID, speed_factor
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
) -> tuple[Fraction, bool, CommonCertificate | None]:
    """Largest grid factor k whose claim (with requirements) is proved on [1, k] (or [0, k]).

    ``meets`` returns the proved certificate with what it needs to meet every requirement (its
    torque bound at k) or None when it misses one.  Above the factor where the feed-forward
    torque alone exceeds a declared limit no claim holds (:func:`margins.feedforward_cap`): the
    search ends there.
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

    def ok(i: int) -> bool:
        return proved(i) is not None

    def cheap(i: int) -> bool:
        # The first solve of ``ok(i)``: the region at the hinted b (cached, so ``ok`` reuses
        # it); when it holds the initial errors and its proof passes, ``ok(i)`` is that result.
        if i in proofs:
            return proofs[i] is not None
        f = factors_of(i)
        if search.spec.initial_state is None or hint is None:
            return ok(i)
        found = _hinted_region(search, f, alpha_req, hint)
        if found is None:
            return False
        proofs[i] = settle(f, found)  # what ok(i) computes from the same solve
        return proofs[i] is not None

    if below:
        if not ok(1):
            return Fraction(0), False, None
        i = largest_true(ok, 1, SPEED_GRID - 1, cheap=cheap)
        return _speed_factor(i, True), False, proved(i)
    # pred(0), the declared speed, holds (holds_at_one); the cap SPEED_GRID is k = SPEED_CAP.
    top = max(0, feedforward_cap(search.spec))
    i = largest_true(ok, 0, top, cheap=cheap) if top > 0 else 0
    capped = i == SPEED_GRID
    return _speed_factor(i, False), capped, proved(i) if i > 0 else None
