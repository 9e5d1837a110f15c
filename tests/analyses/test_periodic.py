"""Periodic certificates V = eᵀP(t)e (issue 6): the lemniscate, circles, soundness."""

from __future__ import annotations

import copy
import math
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.analyses import lmi, periodic
from omnicert.analyses.periodic import analysis, conditions, proof, seeded
from omnicert.certificate import read_certificate, verify_document
from omnicert.input.load import load_spec, spec_from_document
from omnicert.numeric.exact import float_matrix
from omnicert.pipeline import check
from support import DROP, make_spec

ROOT = Path(__file__).resolve().parents[2]
LEMNISCATE = ROOT / "certificates" / "lemniscate-table1"
#: Floquet rate of Table 1 gains on the Gerono lemniscate of size 0.8 at w = 0.7 (issue 6; the
#: linearised analysis reproduces it, tests/analyses/test_linearised.py).
FLOQUET = 0.15328


def lemniscate_spec(**changes: Any) -> Any:
    return make_spec(
        trajectory={"type": "lemniscate", "size": Fraction("0.8"), "angular_rate": Fraction("0.7")},
        initial_state=DROP,
        **changes,
    )


@pytest.fixture(scope="module")
def committed() -> dict[str, Any]:
    return read_certificate(LEMNISCATE / "certificate.json")


def verify(doc: dict[str, Any], spec: Any = None) -> Any:
    return verify_document(doc, spec_from_document, spec)


def test_committed_lemniscate_certificate_proves_95_percent_of_floquet(
    committed: dict[str, Any],
) -> None:
    result = verify(committed, load_spec(LEMNISCATE / "gains.yaml"))
    assert result.valid, result.reason
    alpha = float(Fraction(committed["claim"]["decay_rate"]))
    assert 0.95 * FLOQUET <= alpha <= FLOQUET
    assert committed["method"] == "periodic"


def test_rate_above_floquet_fails(committed: dict[str, Any]) -> None:
    doc = copy.deepcopy(committed)
    doc["claim"]["decay_rate"] = str(Fraction(FLOQUET) * (1 + Fraction(1, 10**6)))
    assert not verify(doc).valid


def test_perturbed_P_k_fails(committed: dict[str, Any]) -> None:
    doc = copy.deepcopy(committed)
    k = 17
    P = np.array([[float(Fraction(x)) for x in row] for row in doc["P"][k]])
    lam, vec = np.linalg.eigh(P)
    Q = P - (1 + 1e-6) * lam[0] * np.outer(vec[:, 0], vec[:, 0])
    doc["P"][k] = [[str(Fraction(float(x))) for x in row] for row in 0.5 * (Q + Q.T)]
    result = verify(doc)
    assert not result.valid
    assert "P_17" in result.reason or "interval 1" in result.reason


def test_coarser_grid_with_the_same_P_fails(committed: dict[str, Any]) -> None:
    # Drop every other grid point (and its P_k, Y_k): the intervals double and the certificate,
    # tight on its own grid, no longer proves the rate.
    doc = copy.deepcopy(committed)
    doc["grid"]["phases"] = doc["grid"]["phases"][::2]
    doc["P"] = doc["P"][::2]
    doc["Y"] = doc["Y"][::2]
    assert not verify(doc).valid


def test_small_grid_search_is_proved_and_below_floquet() -> None:
    spec = lemniscate_spec()
    cert, log, why = periodic.search_local_rate(spec, FLOQUET, start_intervals=16, max_intervals=32)
    assert cert is not None, why
    assert cert.chord.n <= 32
    assert 0 < float(cert.alpha) < FLOQUET
    # Better than the common P's ≈ 0.043 already on 32 intervals.
    common = lmi.local_decay_rate(spec)
    assert common is not None and float(cert.alpha) > common
    check_ = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    assert check_.ok
    assert [s["intervals"] for s in log.stages] == sorted(s["intervals"] for s in log.stages)


def test_on_circles_periodic_agrees_with_common() -> None:
    spec = make_spec(trajectory={"angular_rate": Fraction(1)}, initial_state=DROP)
    truth = 0.12034867940151896  # exact block eigenvalues (tests/analyses/test_lmi.py)
    common = lmi.local_decay_rate(spec)
    # target_fraction=1: the bisection runs its 7 steps (the default stops at the first rate
    # ≥ 0.952 of the truth).
    cert, _, why = periodic.search_local_rate(
        spec, truth, start_intervals=8, max_intervals=8, target_fraction=1.0
    )
    assert cert is not None, why
    assert common is not None
    # Not worse than the common P, within the bisection's resolution (7 halvings of [0, truth]).
    assert float(cert.alpha) >= common - truth / 2**7
    assert float(cert.alpha) <= truth


def test_floquet_below_requirement_is_never_certified() -> None:
    spec = lemniscate_spec(requirements={"min_decay_rate": Fraction("0.16")})
    result = check(spec, ["linearised", "lmi"])
    assert result.verdict.exit_code == 1  # the linearised truth 0.153 refutes the requirement
    assert result.analysis("lmi").status.value != "certified"  # type: ignore[union-attr]


def test_the_search_goal_rises_to_a_requirement_above_it() -> None:
    # 0.952 of the Floquet rate by default; just above a higher requirement (1e-4 of room for
    # the rounding of the proved rate), never beyond 0.999 of it.
    assert periodic.search_goal(0.0, 0.2) == 0.952
    assert periodic.search_goal(0.19, 0.2) == 0.952  # 0.95 of it: below the default goal
    assert periodic.search_goal(0.194, 0.2) == pytest.approx(0.97 * 1.0001, rel=1e-12)
    assert periodic.search_goal(0.25, 0.2) == 0.999  # above the Floquet rate: refuted anyway
    assert periodic.search_goal(0.1, None) == periodic.search_goal(0.1, -0.3) == 0.952


def test_the_analysis_searches_for_the_declared_requirement(monkeypatch: Any) -> None:
    from support import rate_context

    seen: list[float] = []

    def search(spec: Any, upper: Any, **kw: Any) -> Any:
        seen.append(kw["target_fraction"])
        return None, periodic.SearchLog([]), "not searched here"

    monkeypatch.setattr(analysis, "search_local_rate", search)  # where analyse looks it up
    required = Fraction(97, 100) * Fraction(FLOQUET)
    periodic.analyse(
        lemniscate_spec(requirements={"min_decay_rate": required}), rate_context(FLOQUET)
    )
    periodic.analyse(lemniscate_spec(), rate_context(FLOQUET))
    assert seen == [pytest.approx(0.97 * 1.0001, rel=1e-9), 0.952]


def test_a_goal_above_the_default_is_reached_and_proved() -> None:
    # The search stopped at 0.952 of Floquet whatever the requirement, so a required 0.955 was
    # never certified (found by tools/fuzz_soundness.py on a lemniscate at 0.96); on the same
    # 128 intervals and as many solves the goal 0.955 is proved.
    spec = lemniscate_spec()
    cert, _, why = periodic.search_local_rate(
        spec, FLOQUET, max_intervals=128, target_fraction=0.955, with_region=True
    )
    assert cert is not None, why
    assert cert.chord.n <= 128
    assert 0.955 * FLOQUET * (1 - 1e-9) <= float(cert.alpha) < FLOQUET  # rounded down
    assert verify_periodic_local(spec, cert)


def verify_periodic_local(spec: Any, cert: Any) -> bool:
    """The certificate's local claim, proved again from the problem data."""
    from omnicert.proofs.periodic import verify_periodic

    return verify_periodic(spec, cert.chord, cert.P, cert.Y, cert.alpha, Fraction(0), None).ok


# ---------------------------------------------------------------------------------------------
# Coupled gains: no common P exists, the periodic P(t) certifies (issue 6)
# ---------------------------------------------------------------------------------------------

COUPLED = ROOT / "certificates" / "coupled-circle"


def _hand_matrix(spec: Any, s: np.ndarray) -> np.ndarray:
    """A(s) of docs/methods/floquet.md#what, by numpy (not omnicert's error_dynamics)."""
    K1, K2, R = (np.array(m, dtype=float) for m in spec.gains.as_float())
    a = float(spec.robot.a)
    D = np.diag([float(spec.robot.d1), float(spec.robot.d1), float(spec.robot.d3)])
    G = np.array([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])
    Di = np.linalg.inv(D)
    return np.block(
        [[np.zeros((3, 3)), np.eye(3)], [-Di @ (np.eye(3) + K1), -Di @ (R + K2 - a * G)]]
    )


@pytest.mark.slow
def test_coupled_case_has_no_common_P_but_is_stable_and_periodically_certified() -> None:
    spec = load_spec(COUPLED / "gains.yaml")
    radius, w = 2.0, 0.3
    T = 2 * np.pi / w

    def velocity(t: float) -> np.ndarray:
        return np.array([-radius * w * np.sin(w * t), radius * w * np.cos(w * t), 0.0])

    # Some frozen-time matrix is unstable: no V = eᵀPe can decrease along it.
    frozen = max(
        np.linalg.eigvals(_hand_matrix(spec, velocity(t))).real.max()
        for t in np.linspace(0, T, 361)
    )
    assert frozen > 0.04
    assert lmi.local_decay_rate(spec) is None
    # The time-varying system decays: an RK4 monodromy of the hand-built A(t).
    steps = 4000
    h = T / steps
    Phi = np.eye(6)
    for i in range(steps):
        t = i * h
        k1 = _hand_matrix(spec, velocity(t)) @ Phi
        k2 = _hand_matrix(spec, velocity(t + h / 2)) @ (Phi + h / 2 * k1)
        k3 = _hand_matrix(spec, velocity(t + h / 2)) @ (Phi + h / 2 * k2)
        k4 = _hand_matrix(spec, velocity(t + h)) @ (Phi + h * k3)
        Phi = Phi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    floquet = -np.log(np.abs(np.linalg.eigvals(Phi)).max()) / T
    assert floquet == pytest.approx(0.0627262, rel=1e-4)
    # The committed periodic certificate proves a positive rate below the truth, exactly.
    doc = read_certificate(COUPLED / "certificate.json")
    result = verify(doc, spec)
    assert result.valid, result.reason
    alpha = float(Fraction(doc["claim"]["decay_rate"]))
    assert 0.5 * floquet < alpha < floquet


def test_periodic_region_holds_the_initial_error_on_a_small_grid() -> None:
    spec = make_spec(
        trajectory={"type": "lemniscate", "size": Fraction("0.8"), "angular_rate": Fraction("0.7")},
        initial_state={
            "pose": [Fraction(0), Fraction(0), Fraction("0.785")],
            "velocity": [Fraction("0.5"), Fraction("0.5"), Fraction("-0.6")],
        },
    )
    phases = tuple(Fraction(k, 32) for k in range(33))
    cert, why = periodic.search_region_rate(spec, phases, 0.11)
    assert cert is not None, why
    assert cert.initial_error_inside is True and cert.level is not None
    assert 0 < float(cert.alpha) < FLOQUET
    # The exact proof again, from scratch (the search already ran it).
    check_ = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    assert check_.ok
    # Ω(t0) holds e(0): recomputed here in floats from P(t0).
    e0 = spec.initial_error()
    P0 = np.array(
        [[float(Fraction(int(x.p), int(x.q))) for x in row] for row in cert.P[0].tolist()]
    )
    assert e0 @ P0 @ e0 <= float(cert.level)
    # At twice the speed the initial velocity error is q̇(0) − 2q̇*(0): Ω(t0) no longer holds
    # it (in floats here), and the exact proof at that factor names the claim, as it must for
    # every factor of a speed margin (the slow 6-D file test of test_verify_periodic_claims.py).
    e2 = spec.initial_error(2.0)
    assert e2 @ P0 @ e2 > float(cert.level)
    at2 = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level, Fraction(2)
    )
    assert not at2.ok
    assert at2.reason.startswith("claim.initial_error_inside: the initial error at speed factor 2 ")


def test_periodic_speed_margin_covers_the_interval_and_verifies() -> None:
    from omnicert.certificate import periodic_certificate_document

    spec = lemniscate_spec()
    phases = tuple(Fraction(k, 16) for k in range(17))
    margin, capped, cert = periodic.search_speed_margin(spec, phases, 0.01)
    assert cert is not None and not capped
    assert margin > 1 and cert.factors == (Fraction(1), margin)
    doc = periodic_certificate_document(spec, cert, {})
    assert verify(doc).valid
    # Twice the proved factor is not covered by the same P(t).
    doc["claim"]["speed_factors"] = ["1", str(2 * margin)]
    assert not verify(doc).valid
    # Independently: the true linearised rate at the margin is above the certified 0.01 1/s.
    from omnicert.analyses.linearised import decay_rate

    assert decay_rate(spec, margin) > 0.01


def test_chord_data_from_the_cache_equal_the_data_built_afresh() -> None:
    # A refined grid built with the cache of the coarser one reuses its points and intervals;
    # every entry depends only on its phases, so the data must be the ones built from nothing.
    spec = lemniscate_spec()
    coarse = tuple(Fraction(k, 16) for k in range(17))
    cache = periodic.ChordCache.empty()
    periodic.chord_data(spec.trajectory, coarse, cache)
    fine = proof._refine(coarse, [k % 3 == 0 for k in range(16)])
    assert periodic.chord_data(spec.trajectory, fine, cache) == periodic.chord_data(
        spec.trajectory, fine
    )
    # 16 coarse points plus 6 midpoints; 16 coarse intervals plus 12 halves.
    assert (len(cache.points), len(cache.intervals)) == (22, 28)


def test_the_direct_e23_bound_and_speed_factor_are_the_edges_of_the_float_conditions() -> None:
    # The conditions are affine in the e23 bound b and in the speed factor K, so the supremum
    # that one generalised eigenvalue pass gives must be where the float pre-check flips.
    spec = lemniscate_spec()
    cert, _, why = periodic.search_local_rate(spec, FLOQUET, start_intervals=16, max_intervals=16)
    assert cert is not None, why
    P = [float_matrix(M) for M in cert.P]
    Y = [float_matrix(M) for M in cert.Y]
    alpha = 0.9 * float(cert.alpha)
    b = conditions._largest_b(spec, cert.chord, P, Y, alpha)
    assert 0 < b < math.inf
    for factor, holds in ((0.99, True), (1.01, False)):
        assert conditions._float_conditions_hold(spec, cert.chord, P, Y, alpha, b * factor) is holds
    K = conditions._largest_speed(spec, cert.chord, P, Y, 0.0, alpha)
    assert 1 < K < math.inf
    for factor, holds in ((0.99, True), (1.01, False)):
        fast = periodic.scale_chord(cert.chord, Fraction(K * factor))
        rate = conditions._conditions_rate(spec, fast, P, [K * factor * M for M in Y], 0.0)
        assert (rate > alpha) is holds


def test_a_seed_is_given_up_only_when_its_shortfall_extrapolates_past_the_largest_grid() -> None:
    # d(h) = d∞ + C·h through two grids (h = 1/N), by hand: 15.36 and 7.76 1/s short on 128 and
    # 256 intervals give C = 7.6·256 = 1945.6 and d∞ = 7.76 − 7.6 = 0.16 ≥ 0 (never reached);
    # 0.662 and 0.147 on 128 and 253 give C ≈ 133.4, d∞ ≈ −0.380, so N ≈ 351 suffices.
    assert seeded._seed_out_of_reach((128, 15.36), (256, 7.76))
    assert not seeded._seed_out_of_reach((128, 0.662), (253, 0.147))
    # C = 1/(1/100 − 1/200) = 200 and d∞ = 2 − 1 = 1 ≥ 0; a shortfall that does not fall is
    # not extrapolated (the refinement goes on).
    assert seeded._seed_out_of_reach((100, 3.0), (200, 2.0))
    assert not seeded._seed_out_of_reach((100, 2.0), (200, 2.0))
    # C = 4000, d∞ = −1: N = C/−d∞ = 4000 > 2·1536; C = 3000, d∞ = −1: N = 3000 will do.
    assert seeded._seed_out_of_reach((1000, 3.0), (2000, 1.0))
    assert not seeded._seed_out_of_reach((1000, 2.0), (2000, 0.5))
