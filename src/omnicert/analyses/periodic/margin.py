"""Speed margins of periodic certificates: the largest grid factor K proved on [1, K].

One set of P_k serves every speed s on the same phase grid, with Y scaled by s, and every
condition is affine in s, so the exact proofs at s = 1 and s = K prove the claim on [1, K];
each claim carries every declared requirement (docs/verdicts.md#speed-margin).  The cascade
path searches a certificate of its own at the requirement (:func:`search_speed_margin`);
either path moves the speed of a proved certificate (:func:`certificate_speed_margin`), the
6-dimensional path that of a coarse seeded one (:func:`seeded_speed_margin`).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from flint import fmpq, fmpq_mat

from omnicert.analyses.grid import largest_true, step_down
from omnicert.analyses.margins import feedforward_cap, initial_error_cap, torque_cap
from omnicert.analyses.periodic.cascade import _assemble, _phi_lyapunov, _solve_reduced
from omnicert.analyses.periodic.conditions import (
    _conditions_rate,
    _interval_rates,
    _largest_speed,
)
from omnicert.analyses.periodic.proof import _prove_assembled
from omnicert.analyses.periodic.seeds import lyapunov_seed
from omnicert.analyses.records import SPEED_GRID, speed_factor
from omnicert.core.spec import Spec
from omnicert.numeric.exact import dyadic_floor, float_matrix
from omnicert.proofs.periodic import PeriodicCertificate, chord_data, scale_chord, verify_periodic
from omnicert.proofs.torque import periodic_torque_bound

__all__ = [
    "MARGIN_INTERVALS",
    "MARGIN_SEED_FRACTION",
    "MARGIN_TRACE_WEIGHT",
    "certificate_speed_margin",
    "search_speed_margin",
    "seeded_speed_margin",
]


#: Objective weight of the speed margin's SDP (:func:`_reduced_problem`): at the largest
#: factors the conditions barely hold, and with the trace at full weight Clarabel spends its
#: 200 iterations there (lemniscate-table1 at K = 100: 200 iterations, against 22 at 1e-3).
MARGIN_TRACE_WEIGHT = 1e-3


def search_speed_margin(
    spec: Spec, phases: Sequence[Fraction], alpha: float, *, cap_only: bool = False
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """Largest grid factor K whose periodic certificate at rate α covers every speed in [1, K].

    One set of P_k serves every speed s on the same phase grid, with Y scaled by s.  At speed s
    the chord data are the declared ones scaled by s (:func:`scale_chord`) and A(s·v) =
    A(0) + s·A_lin(v), so each decrease condition of :func:`verify_periodic` is
    s·X + Z ⪯ −(margin) with X, Z independent of s, and Y_s + F2_s = s(Y + F2): affine in s.
    Proving the conditions exactly at s = 1 and s = K therefore proves them on [1, K].
    Cascade path, local claim (no initial state): with a declared limit its torque bound is the
    feed-forward's at K (Ω shrinks to the reference), so the search ends at the factor where
    that exceeds the limit (:func:`omnicert.analyses.margins.feedforward_cap`).  Returns (K,
    capped, the certificate at K, with its torque bound).  Its work is fixed: a bisection on the
    speed grid (at most 12 solves); with ``cap_only`` only the largest factor is tried (one
    solve), and K = 1 is returned when it fails.
    """
    chord = chord_data(spec.trajectory, phases)
    P_phi = _phi_lyapunov(spec, alpha)
    if P_phi is None or not spec.gains.phi_decoupled:
        return Fraction(1), False, None
    top = feedforward_cap(spec)
    if top <= 0:
        return Fraction(1), False, None
    proofs: dict[int, PeriodicCertificate | None] = {}

    def proved(i: int) -> PeriodicCertificate | None:
        if i in proofs:
            return proofs[i]
        K = speed_factor(i)
        fast = scale_chord(chord, K)
        sol, _, _ = _solve_reduced(
            spec, chord, alpha, 0.0, [(float(K), fast)], trace_weight=MARGIN_TRACE_WEIGHT
        )
        cert = None
        asm = None if sol is None else _assemble(spec, chord, sol, P_phi, 0.0, [(float(K), fast)])
        if asm is not None:
            at_one = _prove_assembled(spec, chord, asm[0], asm[1], alpha, Fraction(0), None)
            if isinstance(at_one, PeriodicCertificate):
                scaled_Y = tuple(M * fmpq(K.numerator, K.denominator) for M in at_one.Y)
                check = verify_periodic(
                    spec, fast, at_one.P, scaled_Y, at_one.alpha, Fraction(0), None
                )
                if check.ok:
                    cert = PeriodicCertificate(
                        chord,
                        at_one.P,
                        at_one.Y,
                        at_one.alpha,
                        Fraction(0),
                        None,
                        min(at_one.min_pivot, check.min_pivot or at_one.min_pivot),
                        None,
                        (Fraction(1), K),
                        _margin_torque(spec, at_one.P, None, K),
                    )
        proofs[i] = cert
        return cert

    if proved(top) is not None:
        return speed_factor(top), top >= SPEED_GRID, proofs[top]
    if cap_only:
        return Fraction(1), False, None
    lo = largest_true(lambda i: proved(i) is not None, 0, top)
    return speed_factor(lo), False, proofs.get(lo)


def _margin_torque(
    spec: Spec, P: Sequence[fmpq_mat], level: Fraction | None, factor: Fraction
) -> Fraction | None:
    """The certified torque bound over Ω(t) at ``factor`` when a limit is declared, else None."""
    if spec.limits is None:
        return None
    return periodic_torque_bound(spec, P, level, factor)


def certificate_speed_margin(
    spec: Spec, cert: PeriodicCertificate, alpha: float
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """Largest grid factor K at which ``cert``'s own P_k (Y scaled by K) prove the claim on [1, K].

    Either path, local or region claim (the e23 bound b and the level c are the certificate's):
    at speed s the decrease conditions are s·X + Z ⪯ −(margin) with X, Z independent of s
    (:func:`search_speed_margin`; the e23 interval adds the same ±b at every speed, and Ω(t)
    does not depend on s), so the exact proofs at s = 1 (``cert`` itself, at a rate ≥ α) and at
    s = K prove the rate on [1, K].  The other requirements at K (docs/verdicts.md#speed-margin):
    the initial error e0(K), affine in K, inside Ω(t0) (both ends then hold every factor
    between, Ω being convex), and the certified torque bound at K within a declared limit (it
    grows with K², so K bounds every factor below).  K is the speed-grid point below the least
    of the float estimates (:func:`_largest_speed`, :func:`omnicert.analyses.margins.torque_cap`,
    :func:`omnicert.analyses.margins.initial_error_cap`), confirmed by the rate's pre-check; the
    exact proof at K backs off down the grid when it fails.  Returns (K, capped, the
    certificate with factors (1, K) and its torque bound); K = 1 and None when nothing is
    proved beyond the declared speed.
    """
    if float(cert.alpha) < alpha:
        return Fraction(1), False, None
    Pf = [float_matrix(M) for M in cert.P]
    Yf = [float_matrix(M) for M in cert.Y]
    b = float(cert.e23_bound)

    def holds(i: int) -> bool:
        K = speed_factor(i)
        fast = scale_chord(cert.chord, K)
        return _conditions_rate(spec, fast, Pf, [float(K) * M for M in Yf], b) > alpha

    # The grid point below the supremum (:func:`_largest_speed`), confirmed by the pre-check
    # and moved down while it fails (float rounding at the edge).
    sup = _largest_speed(spec, cert.chord, Pf, Yf, b, alpha)
    lo = largest_true(lambda i: float(speed_factor(i)) < sup, 0, SPEED_GRID, try_hi=True)
    # The requirements with a known dependence on K cap it (each exactly at its grid point).
    lo = min(lo, torque_cap(spec, list(cert.P), cert.level, lo))
    if cert.level is not None and spec.initial_state is not None:
        lo = min(lo, initial_error_cap(spec, cert.P[0], cert.level, lo))
    lo = step_down(holds, lo, 1)  # 0, the declared speed, when no factor above it holds
    aq = dyadic_floor(alpha)
    for i in (lo, lo * 15 // 16, lo * 3 // 4, lo // 2):
        if i <= 0:
            break
        K = speed_factor(i)
        scaled_Y = tuple(M * fmpq(K.numerator, K.denominator) for M in cert.Y)
        fast = scale_chord(cert.chord, K)
        check = verify_periodic(
            spec, fast, cert.P, scaled_Y, aq, cert.e23_bound, cert.level, initial_factor=K
        )
        torque = _margin_torque(spec, cert.P, cert.level, K)
        if check.ok and (torque is None or torque <= _limit(spec)):
            # Both ends are proved at the requirement's dyadic floor (the end s = 1 at a rate
            # ≥ it): the claim on [1, K] is that rate, not the certificate's own.
            proved = PeriodicCertificate(
                cert.chord,
                cert.P,
                cert.Y,
                aq,
                cert.e23_bound,
                cert.level,
                min(cert.min_pivot, check.min_pivot or cert.min_pivot),
                cert.initial_error_inside,
                (Fraction(1), K),
                torque,
            )
            return K, i >= SPEED_GRID, proved
    return Fraction(1), False, None


def _limit(spec: Spec) -> Fraction:
    assert spec.limits is not None
    return spec.limits.wheel_torque


#: The 6-D speed margin's certificate: its grid [intervals] and seed rate (fraction of the
#: Floquet rate).  The margin is proved at the requirement, usually far below the Floquet
#: rate, so a coarse grid and a well-conditioned seed serve (bench/bench_periodic.py).
MARGIN_INTERVALS = 128
MARGIN_SEED_FRACTION = 0.5


def seeded_speed_margin(
    spec: Spec, upper: float, alpha: float
) -> tuple[Fraction, bool, PeriodicCertificate | None]:
    """The 6-D path's speed margin of the local claim at rate α, from a certificate of its own.

    The seed at :data:`MARGIN_SEED_FRACTION`·``upper`` on a uniform grid of
    :data:`MARGIN_INTERVALS` intervals gives P_k and Y_k; when its float conditions reach α,
    it is proved exactly at s = 1 and :func:`certificate_speed_margin` moves the speed.  Fixed
    work: one seed, one grid.  Returns (K, capped, the certificate with factors (1, K)).
    """
    if upper <= alpha:
        return Fraction(1), False, None
    seed = lyapunov_seed(spec, max(MARGIN_SEED_FRACTION * upper, alpha))
    if seed is None:
        return Fraction(1), False, None
    n = MARGIN_INTERVALS
    phases = tuple(Fraction(k, n) for k in range(n + 1))
    chord = chord_data(spec.trajectory, phases)
    P = [seed.at(float(th)) for th in phases[:-1]]
    rates, Y = _interval_rates(spec, chord, P, 0.0)
    if min(rates) <= alpha:
        return Fraction(1), False, None
    cert = _prove_assembled(spec, chord, P, Y, min(rates) * (1 - 1e-6), Fraction(0), None)
    if isinstance(cert, str):
        return Fraction(1), False, None
    return certificate_speed_margin(spec, cert, alpha)
