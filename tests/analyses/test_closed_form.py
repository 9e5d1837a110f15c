"""Closed-form analyses against docs/paper-errata.md (#proposition-8, #v2, #table-1).

Every expected number comes from the Table 1 numbers of docs/paper-errata.md#table-1 or is
re-derived here by hand from the formulas of that page (with numpy for the 6x6 eigenvalues),
never from the code under test.  Where the page prints fewer digits than 1e-6 relative, the
test uses its precision and, beside it, the exact closed form.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from omnicert.analyses.closed_form import (
    analyse_corrected,
    analyse_paper,
    pointwise_margin,
    v2_epsilon_limits,
)
from omnicert.analyses.records import Status
from support import DROP, make_spec

F = Fraction

# ---- Table 1 by hand (docs/paper-errata.md#table-1) ------------------------------------------
MP, IP, IPHI, RW, LW = (F(x) for x in ("9.58", "0.17", "0.52", "0.03812", "0.1877"))
A_EXACT = 3 * IPHI / (2 * RW**2)
A = float(A_EXACT)
D1 = float(MP + A_EXACT)
D3 = float(IP + 3 * IPHI * LW**2 / RW**2)
K1 = np.diag([200.0, 200.0, 200.0])
K2 = np.diag([200.0, 200.0, 100.0])
RG = np.diag([200.0, 200.0, 30.0])
DM = np.diag([D1, D1, D3])
# λm(K1) = λM(K1) = 200, λm(K2) = 100, λm(R) = 30, λM(R) = 200 (docs/paper-errata.md#table-1).
K1_MIN = K1_MAX = 200.0
K2_MIN, R_MIN, R_MAX = 100.0, 30.0, 200.0

#: The exact pointwise limit ρ* < 2√(400·130)/a (docs/paper-errata.md#table-1): on the block
#: [[400, (a/2)ρ], [(a/2)ρ, 130]] of R + K2 + (a/2)F, λmin = 265 − √(135² + (aρ/2)²).
RHO_POINTWISE = 2 * math.sqrt(400 * 130) / A
W_POINTWISE = RHO_POINTWISE / 0.5  # circle of radius 0.5


def rest():
    """x2* ≡ 0: a line at zero velocity (n* = ρ* = 0)."""
    return {"type": "line", "start": [F(0), F(0)], "velocity": [F(0), F(0)], "heading": F(0)}


def line(speed):
    """Constant x2* = (speed, 0, 0): n* = ρ* = speed."""
    return {"type": "line", "start": [F(0), F(0)], "velocity": [F(speed), F(0)], "heading": F(0)}


def paper_circle(w):
    return {"type": "circle", "radius": F("0.5"), "angular_rate": F(w), "heading": "tangent"}


def pointwise_by_hand(rho):
    return 265.0 - math.sqrt(135.0**2 + (A * rho / 2) ** 2)


def h2(eps):
    """H2 = [[I + K1 + εK2, εD], [εD, D]] (docs/paper-errata.md#v2-region)."""
    return np.block([[np.eye(3) + K1 + eps * K2, eps * DM], [eps * DM, DM]])


def paper_initial_error(w=0.5):
    """e(0) of the paper's Section 4: x1(0) = (0, 0, 1.5), x2(0) = 0; x1d(0) = (0.5, 0, π/2)."""
    e1 = np.array([0.0 - 0.5, 0.0, 1.5 - math.pi / 2])
    e2 = np.array([0.0, 0.0 - 0.5 * w, 0.0 - w])
    return np.r_[e1, e2]


def v2_rate(eps, e_bar, beta, n_star):
    """λmin(P)/λmax(H2) of V2 (docs/methods/closed-forms.md#corrected), −inf unless P ≻ 0."""
    p11 = eps * (1 + K1_MIN)
    p12 = -eps / 2 * (R_MAX + A * n_star)
    p22 = beta - eps * (D1 + A / 2 * e_bar)
    mu = np.linalg.eigvalsh(np.array([[p11, p12], [p12, p22]]))[0]
    return mu / np.linalg.eigvalsh(h2(eps))[-1] if mu > 0 else -math.inf


# ---- the paper's formulas as printed (docs/paper-errata.md#table-1) ---------------------------


@pytest.fixture(scope="module")
def paper_at_rest():
    return analyse_paper(make_spec(trajectory=rest(), initial_state=DROP))


def test_printed_eq23_bound(paper_at_rest):
    rec = paper_at_rest.record
    assert rec["eq23_bound"] == pytest.approx(0.242189, rel=1e-6)
    assert rec["eq23_bound"] == pytest.approx(130 / A, rel=1e-12)
    assert rec["eq23_holds"] is True


def test_printed_gamma3_at_zero_speed_is_16000(paper_at_rest):
    # γ3 = λm(K1)[λm(K2) + λm(R)] − ¼λM(K1)² = 200·130 − 10000.
    assert paper_at_rest.record["gamma3"] == pytest.approx(16000, rel=1e-12)


def test_printed_gamma3_speed_limit(paper_at_rest):
    # 80/a = 0.14903943: the six figures of docs/paper-errata.md#table-1 fix it to ±5e-7 (3e-6
    # relative).
    assert paper_at_rest.record["gamma3_bound"] == pytest.approx(0.149039, abs=5e-7)
    assert paper_at_rest.record["gamma3_bound"] == pytest.approx(80 / A, rel=1e-12)


def test_printed_gamma1_gamma2_at_rest(paper_at_rest):
    rec = paper_at_rest.record
    assert rec["gamma1"] == pytest.approx(D1 + 0.25 * R_MAX**2, rel=1e-12)
    assert rec["gamma2"] == pytest.approx(130 - K1_MIN * D1 - K1_MAX * R_MAX, rel=1e-12)
    assert rec["gamma2_half_restored"] == pytest.approx(
        130 - K1_MIN * D1 - 0.5 * K1_MAX * R_MAX, rel=1e-12
    )


def _positive_root(g1, g2, g3):
    return (g2 + math.sqrt(g2 * g2 + 4 * g1 * g3)) / (2 * g1)


def test_printed_epsilon_interval(paper_at_rest):
    # docs/paper-errata.md#table-1: printed (28) gives ε ∈ (0, 0.10648); with γ2's ½ restored
    # (0, 0.12267).
    rec = paper_at_rest.record
    lo, hi = rec["epsilon_interval"]
    assert lo == 0.0
    assert hi == pytest.approx(0.10648, abs=5e-6)
    g1 = D1 + 0.25 * R_MAX**2
    assert hi == pytest.approx(_positive_root(g1, 130 - 200 * D1 - 40000, 16000), rel=1e-9)
    lo_h, hi_h = rec["epsilon_interval_half_restored"]
    assert lo_h == 0.0
    assert hi_h == pytest.approx(0.12267, abs=5e-6)
    assert hi_h == pytest.approx(_positive_root(g1, 130 - 200 * D1 - 20000, 16000), rel=1e-9)


def test_paper_v26_corrected_is_never_feasible(paper_at_rest):
    # docs/paper-errata.md#proposition-8: γ1c = 119 816.5, γ2c = 6130, γ3c = −10 000 at n* = 0,
    # ‖e1‖ = 0, and the discriminant −4.755e9 < 0: no ε works, even at standstill.
    v26 = paper_at_rest.record["v26_corrected"]
    assert v26["gamma1"] == pytest.approx(119816.5, abs=0.05)
    assert v26["gamma2"] == pytest.approx(6130, rel=1e-12)
    assert v26["gamma3"] == pytest.approx(-10000, rel=1e-12)
    assert v26["gamma2"] ** 2 + 4 * v26["gamma1"] * v26["gamma3"] == pytest.approx(
        -4.755e9, rel=1e-3
    )
    assert v26["epsilon_interval"] is None
    assert v26["feasible"] is False


def test_paper_analysis_is_informational_and_unsound(paper_at_rest):
    assert paper_at_rest.sound is False
    assert paper_at_rest.status is Status.INFORMATIONAL
    # It cites the counterexample (docs/paper-errata.md#counterexample): V̇ = +19.53 where the bound
    # claims −147.2.
    assert "19.53" in paper_at_rest.record["why_unsound"]
    assert "What the paper gets wrong, § Proposition 8" in paper_at_rest.reason
    assert "not a valid certificate" in paper_at_rest.reason


def test_paper_analysis_on_the_example(paper_spec):
    res = analyse_paper(paper_spec)
    rec = res.record
    n = 0.5 * math.sqrt(1.25)
    e1 = math.hypot(0.5, 1.5 - math.pi / 2)  # ‖e1(0)‖ of the paper's initial state
    assert rec["e1_norm"] == pytest.approx(e1, rel=1e-12)
    assert rec["eq23_holds"] is False  # 0.559 > 0.242
    gamma1 = D1 + A * e1 + 0.25 * (R_MAX + A * n) ** 2
    head = K2_MIN + R_MIN - A * n - K1_MIN * (D1 + A * e1)
    gamma3 = K1_MIN * (K2_MIN + R_MIN - A * n) - 0.25 * K1_MAX**2
    assert rec["gamma1"] == pytest.approx(gamma1, rel=1e-12)
    assert rec["gamma2"] == pytest.approx(head - K1_MAX * (R_MAX + A * n), rel=1e-12)
    assert rec["gamma3"] == pytest.approx(gamma3, rel=1e-12)
    # Speed margins: docs/paper-errata.md#table-1 gives w < 0.21662 (eq. 23) and w < 0.13331
    # (γ3 > 0) at w = 0.5.  The exact value of the second is (80/a)/√1.25 = 0.1333048, which
    # that page rounds up in its last digit; the test allows that digit.
    assert rec["eq23_speed_margin"] * 0.5 == pytest.approx(0.21662, abs=5e-6)
    assert rec["eq23_speed_margin"] == pytest.approx((130 / A) / n, rel=1e-12)
    assert rec["gamma3_speed_margin"] * 0.5 == pytest.approx(0.13331, abs=1e-5)
    assert rec["gamma3_speed_margin"] == pytest.approx((80 / A) / n, rel=1e-12)
    assert rec["speed_margin"] == min(rec["eq23_speed_margin"], rec["gamma3_speed_margin"])
    assert res.status is Status.INFORMATIONAL


@pytest.mark.parametrize("side,holds", [(-1, True), (1, False)])
def test_printed_eq23_is_tight(side, holds):
    speed = F(130) / A_EXACT * (1 + side * F(1, 10**6))
    rec = analyse_paper(make_spec(trajectory=line(speed), initial_state=DROP)).record
    assert rec["eq23_holds"] is holds


@pytest.mark.parametrize("side,positive", [(-1, True), (1, False)])
def test_printed_gamma3_is_tight(side, positive):
    speed = F(80) / A_EXACT * (1 + side * F(1, 10**6))
    rec = analyse_paper(make_spec(trajectory=line(speed), initial_state=DROP)).record
    assert (rec["gamma3"] > 0) is positive
    assert rec["gamma3_holds"] is positive


def test_proposition_6_has_no_gamma3_limit():
    # K1 = 0: the printed γ3 = 0·(…) − 0 is never > 0, and V(26) = V2 (γ3c = 0).
    spec = make_spec(gains={"K1": [F(0)] * 3}, trajectory=rest(), initial_state=DROP)
    rec = analyse_paper(spec).record
    assert rec["gamma3"] == 0
    assert rec["gamma3_bound"] is None
    assert rec["v26_corrected"]["gamma3"] == 0


# ---- the corrected V2 certificate --------------------------------------------------------------


def test_corrected_eq23_bound():
    res = analyse_corrected(make_spec(trajectory=rest(), initial_state=DROP))
    assert res.record["eq23_bound"] == pytest.approx(0.484378, rel=1e-6)
    assert res.record["eq23_bound"] == pytest.approx(260 / A, rel=1e-12)


@pytest.mark.parametrize("side,holds", [(-1, True), (1, False)])
def test_corrected_eq23_is_tight(side, holds):
    speed = F(260) / A_EXACT * (1 + side * F(1, 10**6))
    rec = analyse_corrected(make_spec(trajectory=line(speed), initial_state=DROP)).record
    assert rec["eq23_holds"] is holds


def test_v2_epsilon_limits_at_rest():
    # docs/paper-errata.md#table-1: V2 PD ε < 0.81659; V2 det at n* = 0 ε < 0.218083 = 201·130/γ1′
    # with γ1′ = 201·d1 + ¼·200².  With e(0) = 0 the region shrinks to a point, so the interval
    # reported is the one at ‖e1‖ = 0.
    spec = make_spec(trajectory=rest(), initial_state={"pose": [F(0)] * 3, "velocity": [F(0)] * 3})
    c0 = (200 + math.sqrt(200**2 + 4 * D1 * 201)) / (2 * D1)
    assert v2_epsilon_limits(spec) == pytest.approx(0.81659, abs=5e-6)
    assert v2_epsilon_limits(spec) == pytest.approx(c0, rel=1e-12)
    res = analyse_corrected(spec)
    rec = res.record
    assert rec["epsilon_c0_limit"] == pytest.approx(c0, rel=1e-12)
    lo, hi = rec["epsilon_interval"]
    assert lo == 0.0
    assert hi == pytest.approx(0.218083, abs=5e-7)  # the page's six figures
    assert hi == pytest.approx(201 * 130 / (201 * D1 + 0.25 * 200**2), rel=1e-9)
    assert rec["pointwise_margin"] == pytest.approx(130, rel=1e-12)
    assert res.status is Status.CERTIFIED
    assert rec["initial_error_inside"] is True


def test_v2_epsilon_limit_for_full_gains():
    # Non-diagonal K1, K2: the C0 limit is where λmin(H2(ε)) crosses 0 (numpy scan).
    K1f = [[F(200), F(50), F(0)], [F(50), F(200), F(0)], [F(0), F(0), F(200)]]
    K2f = [[F(200), F(0), F(60)], [F(0), F(200), F(0)], [F(60), F(0), F(100)]]
    spec = make_spec(gains={"K1": K1f, "K2": K2f}, trajectory=rest(), initial_state=DROP)
    limit = v2_epsilon_limits(spec)
    k1 = np.array(K1f, dtype=float)
    k2 = np.array(K2f, dtype=float)

    def lam_min(eps):
        H = np.block([[np.eye(3) + k1 + eps * k2, eps * DM], [eps * DM, DM]])
        return np.linalg.eigvalsh(H)[0]

    assert lam_min(limit * (1 - 1e-6)) > 0
    assert lam_min(limit * (1 + 1e-6)) < 0


@pytest.mark.parametrize("rho", [0.0, 0.25, 0.5, 0.8])
def test_pointwise_margin_hand_formula(rho):
    spec = make_spec(trajectory=line(rho), initial_state=DROP)
    assert pointwise_margin(spec) == pytest.approx(pointwise_by_hand(rho), rel=1e-9, abs=1e-9)


def test_pointwise_limit_matches_the_errata():
    # Checks the hand formula used below against the printed limits of docs/paper-errata.md#table-1.
    assert pytest.approx(0.849655, rel=1e-6) == RHO_POINTWISE
    assert pytest.approx(1.69931, rel=1e-6) == W_POINTWISE


@pytest.mark.parametrize("side", [-1, 1])
def test_pointwise_test_is_tight(side):
    w = F(W_POINTWISE) * (1 + side * F(1, 10**6))
    spec = make_spec(trajectory=paper_circle(w), initial_state=DROP)
    margin = pointwise_margin(spec)
    assert (margin > 0) is (side < 0)
    assert margin == pytest.approx(pointwise_by_hand(0.5 * float(w)), abs=1e-9)


def test_v2_certificate_just_inside_the_pointwise_limit():
    # The exact proof bounds the velocity circle by a 128-gon whose vertices lie 1/cos(π/128)
    # − 1 = 3.0e-4 outside it, so "just inside" is 1e-3 relative here.
    w = F(W_POINTWISE) * (1 - F(1, 1000))
    res = analyse_corrected(make_spec(trajectory=paper_circle(w), initial_state=DROP))
    rec = res.record
    assert res.status is Status.CERTIFIED
    assert rec["verified"] == "exact"
    assert rec["decay_rate"] > 0
    assert rec["initial_error_inside"] is None
    assert rec["region_level"] > 0
    assert rec["local"] is True


@pytest.mark.parametrize("rel", [F(1, 10**4), F(1, 100)])
def test_v2_certificate_just_outside_the_pointwise_limit(rel):
    w = F(W_POINTWISE) * (1 + rel)
    res = analyse_corrected(make_spec(trajectory=paper_circle(w), initial_state=DROP))
    assert res.status is Status.NOT_CERTIFIED
    assert res.record["verified"] == "none"
    assert res.record["decay_rate"] is None
    assert res.record["pointwise_holds"] is False
    assert "pointwise" in res.reason


# ---- the shipped example (the paper's Section 4 case) -----------------------------------------


@pytest.fixture(scope="module")
def corrected_example():
    from omnicert.input.load import load_spec
    from support import EXAMPLE

    return analyse_corrected(load_spec(EXAMPLE))


def test_example_is_certified_locally_and_exactly(corrected_example):
    res = corrected_example
    rec = res.record
    assert res.sound is True
    assert res.status is Status.CERTIFIED
    assert rec["verified"] == "exact"
    assert rec["initial_error_inside"] is True
    assert rec["local"] is True
    assert rec["eq23_holds"] is True  # ρ* = 0.25 < 0.484378
    assert rec["pointwise_margin"] == pytest.approx(pointwise_by_hand(0.25), rel=1e-9)


def test_example_region_and_rate_are_consistent(corrected_example):
    rec = corrected_example.record
    eps, e_bar, level = rec["epsilon"], rec["region_radius"], rec["region_level"]
    assert 0 < eps < rec["epsilon_c0_limit"]
    H = h2(eps)
    lam = np.linalg.eigvalsh(H)
    assert level == pytest.approx(0.5 * lam[0] * e_bar**2, rel=1e-6)
    e0 = paper_initial_error()
    assert 0.5 * e0 @ H @ e0 <= level * (1 + 1e-9)
    # The certified rate cannot beat the best λmin(P)/λmax(H2) over ε with the smallest region
    # that holds e(0) and the exact pointwise β (a dense scan of the formulas of
    # docs/paper-errata.md#v2).
    n_star = 0.5 * math.sqrt(1.25)
    beta = pointwise_by_hand(0.25)
    best = -math.inf
    for e in np.geomspace(1e-4, 0.8, 4000):
        Hs = h2(e)
        lmin = np.linalg.eigvalsh(Hs)[0]
        if lmin <= 0:
            continue
        eb = math.sqrt(e0 @ Hs @ e0 / lmin)
        best = max(best, v2_rate(e, eb, beta, n_star))
    assert 0 < rec["decay_rate"] <= best * (1 + 1e-6)
    # The proved rate at the reported ε and region.
    assert rec["decay_rate"] <= v2_rate(eps, e_bar, beta, n_star) * (1 + 1e-6)


def test_paper_case_epsilon_002_region_2():
    # Issue 2: at ε = 0.02 and ē = 2 the paper's initial error lies inside the V2 level
    # set, with a small positive rate, even with the conservative β of the corrected (23).
    eps, e_bar = 0.02, 2.0
    n_star, rho_star = 0.5 * math.sqrt(1.25), 0.25
    H = h2(eps)
    lam = np.linalg.eigvalsh(H)
    assert lam[0] > 0  # C0
    e0 = paper_initial_error()
    v0 = 0.5 * e0 @ H @ e0
    c = 0.5 * lam[0] * e_bar**2
    assert v0 < c
    assert math.hypot(*e0[:3]) < e_bar  # ‖e1(0)‖ inside the region the bound used
    beta = K2_MIN + R_MIN - A / 2 * rho_star  # C1
    assert beta > 0
    c2 = (
        (1 + K1_MIN)
        * beta
        / ((1 + K1_MIN) * (D1 + A / 2 * e_bar) + 0.25 * (R_MAX + A * n_star) ** 2)
    )
    assert eps < c2  # C2
    rate = v2_rate(eps, e_bar, beta, n_star)
    assert 0 < rate < 0.05
    # The tool optimises ε and the region: it certifies at least this rate.
    res = analyse_corrected(make_spec())
    assert res.status is Status.CERTIFIED
    assert res.record["decay_rate"] >= rate


def test_example_speed_margins_stay_inside_the_limits(corrected_example):
    rec = corrected_example.record
    # The declared speed is k = 1; the pointwise limit is k < 1.69931/0.5 and the corrected
    # (23) limit is ρ*·k < 0.484378, i.e. k < 0.96876/0.5 (docs/paper-errata.md#table-1).
    assert 1.0 < rec["speed_margin"] < W_POINTWISE / 0.5
    assert rec["speed_margin"] == rec["pointwise_speed_margin"]
    assert rec["speed_margin_capped"] is False
    assert 1.0 < rec["eq23_speed_margin"] < (260 / A) / 0.25
    # Not far below the limit either: the region needed for e(0) costs a few per cent.
    assert rec["speed_margin"] > 0.95 * W_POINTWISE / 0.5


def test_example_speed_margin_is_certified_and_the_limit_is_not(corrected_example):
    k = F(corrected_example.record["speed_margin"])
    at_margin = analyse_corrected(make_spec(trajectory=paper_circle(F("0.5") * k)))
    assert at_margin.status is Status.CERTIFIED
    beyond = analyse_corrected(make_spec(trajectory=paper_circle(F(W_POINTWISE) * F(10001, 10000))))
    assert beyond.status is Status.NOT_CERTIFIED


def test_speed_margin_is_never_more_than_the_exact_proof_covers(monkeypatch):
    # Make the exact proof refuse every factor above the declared speed, as if it disagreed
    # with the float search everywhere: the claimed margin must fall back to k = 1, the one the
    # proof still covers, never stay at a grid factor the float search chose.
    from omnicert.analyses.closed_form import corrected
    from omnicert.input.load import load_spec
    from support import EXAMPLE

    real = corrected._certify_at

    def refuse_above_one(p, test, k):
        if k > 1.0:
            return None, None, "refused by the test"
        return real(p, test, k)

    monkeypatch.setattr(corrected, "_certify_at", refuse_above_one)
    rec = analyse_corrected(load_spec(EXAMPLE)).record
    assert rec["speed_margin"] == 1.0
    assert rec["speed_margin_capped"] is False
    assert rec["pointwise_speed_margin"] == 1.0


@pytest.mark.parametrize("required,certified", [("0.01", True), ("1", False)])
def test_min_decay_rate_requirement(required, certified):
    res = analyse_corrected(make_spec(requirements={"min_decay_rate": F(required)}))
    assert (res.status is Status.CERTIFIED) is certified
    if certified:
        assert res.record["decay_rate"] >= float(required)
    else:
        assert res.record["decay_rate"] is None


def test_fast_circle_is_not_certified():
    res = analyse_corrected(make_spec(trajectory=paper_circle(3)))
    assert res.status is Status.NOT_CERTIFIED
    assert res.record["pointwise_margin"] == pytest.approx(pointwise_by_hand(1.5), rel=1e-9)
    assert res.record["pointwise_margin"] < 0
    # How much slower would pass: a factor below 1, below the pointwise limit.
    assert 0 < res.record["speed_margin"] < W_POINTWISE / 3


# ---- contract keys (docs/verdicts.md#json-analyses) -------------------------------------------

PAPER_CONTRACT = (
    "eq23_bound", "eq23_holds", "gamma1", "gamma2", "gamma2_half_restored", "gamma3",
    "epsilon_interval", "eq23_speed_margin", "gamma3_speed_margin", "speed_margin",
)  # fmt: skip
CORRECTED_CONTRACT = (
    "eq23_bound", "pointwise_margin", "epsilon", "epsilon_interval", "decay_rate",
    "region_level", "initial_error_inside", "speed_margin", "speed_margin_capped", "verified",
)  # fmt: skip


def test_records_hold_the_contract_keys(paper_spec, corrected_example):
    paper = analyse_paper(paper_spec).to_dict()
    corrected = corrected_example.to_dict()
    assert set(PAPER_CONTRACT) | {"sound", "status"} <= set(paper)
    assert set(CORRECTED_CONTRACT) | {"sound", "status"} <= set(corrected)
    assert paper["sound"] is False and paper["status"] == "informational"
    assert corrected["sound"] is True and corrected["status"] == "certified"


def _simulate_error(e0, x2_ref, t_end, dt=2e-3):
    """RK4 of the error dynamics (docs/paper-errata.md#error-dynamics), written out independently.

    ė1 = e2,  D ė2 = −(I+K1)e1 − (R + K2 − aG(x2*))e2 − C(e2)e2,
    with C(e2)e2 = a·e23·(e22, −e21, 0).
    """

    def rhs(t, e):
        e1, e2 = e[:3], e[3:]
        s = x2_ref(t)
        G = np.array([[0, -s[2], -s[1]], [s[2], 0, s[0]], [0, 0, 0]])
        ce = A * e2[2] * np.array([e2[1], -e2[0], 0.0])
        force = -(np.eye(3) + K1) @ e1 - (RG + K2 - A * G) @ e2 - ce
        return np.r_[e2, force / np.diag(DM)]

    ts = np.arange(0.0, t_end + dt / 2, dt)
    out = np.empty((ts.size, 6))
    e = np.array(e0, dtype=float)
    for i, t in enumerate(ts):
        out[i] = e
        k1 = rhs(t, e)
        k2 = rhs(t + dt / 2, e + dt / 2 * k1)
        k3 = rhs(t + dt / 2, e + dt / 2 * k2)
        k4 = rhs(t + dt, e + dt * k3)
        e = e + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, out


def test_example_certificate_holds_along_a_simulation(corrected_example):
    # V̇2 ≤ −λmin(P)‖e‖² and V2 ≤ ½λmax(H2)‖e‖² give V2(e(t)) ≤ V2(e(0))·e^(−2αt) on Ω, for the
    # certified α: check it along the true (nonlinear) error trajectory from the paper's e(0).
    rec = corrected_example.record
    H = h2(rec["epsilon"])
    alpha = rec["decay_rate"]

    def x2_ref(t):
        return np.array([-0.25 * math.sin(0.5 * t), 0.25 * math.cos(0.5 * t), 0.5])

    ts, es = _simulate_error(paper_initial_error(), x2_ref, t_end=20.0)
    v = 0.5 * np.einsum("ni,ij,nj->n", es, H, es)
    assert v[0] <= rec["region_level"]
    assert np.all(v <= rec["region_level"] * (1 + 1e-9))  # Ω is invariant
    assert np.all(v <= v[0] * np.exp(-2 * alpha * ts) * (1 + 1e-6))
    # And the bound is not vacuous: the error really decays over the run.
    assert v[-1] < 0.5 * v[0]


# ---- the exact pointwise C1 test (issue 16: the same decision, fewer operations) -----------


def _sylvester_by_hand(m: list[list[Fraction]]) -> bool:
    """Sylvester's criterion of a symmetric 3×3 rational matrix, the cofactor determinant."""
    det = (
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    )
    return m[0][0] > 0 and m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0 and det > 0


@pytest.mark.parametrize(
    "examples", [pytest.param(60, id="60"), pytest.param(300, id="300", marks=pytest.mark.slow)]
)
def test_pointwise_c1_exact_is_sylvester_at_every_vertex(examples: int) -> None:
    """The hoisted test decides what Sylvester's criterion decides at every factor and vertex
    (random rationals, many of them near the boundary of definiteness); 300 examples in the
    slow run."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from omnicert.numeric.numbers import to_fmpq
    from omnicert.proofs.closed_form import _pointwise_c1_exact

    small = st.fractions(min_value=-3, max_value=3, max_denominator=7)

    @settings(max_examples=examples, deadline=None, derandomize=True)
    @given(
        diag=st.tuples(*(st.fractions(min_value=0, max_value=4, max_denominator=5),) * 3),
        off=st.tuples(small, small, small),
        half_a=st.fractions(min_value=0, max_value=2, max_denominator=4),
        ks=st.lists(st.sampled_from([F(0), F(1, 2), F(1), F(3, 2), F(5)]), min_size=1, max_size=2),
        polygon=st.lists(st.tuples(small, small), min_size=1, max_size=6),
    )
    def prop(
        diag: tuple[F, F, F],
        off: tuple[F, F, F],
        half_a: F,
        ks: list[F],
        polygon: list[tuple[F, F]],
    ) -> None:
        (d0, d1, d2), (m01, m02, m12) = diag, off
        base = [[d0, m01, m02], [m01, d1, m12], [m02, m12, d2]]
        expected = True
        for k in ks:
            for vx, vy in polygon if k != 0 else [(F(0), F(0))]:
                m = [row[:] for row in base]
                # R + K2 + (a/2)F(k v): F(s) = [[0, 0, s2], [0, 0, −s1], [s2, −s1, 0]].
                m[0][2] = m[2][0] = base[0][2] + half_a * k * vy
                m[1][2] = m[2][1] = base[1][2] - half_a * k * vx
                expected = expected and _sylvester_by_hand(m)
        got = _pointwise_c1_exact(
            [[to_fmpq(x) for x in row] for row in base],
            to_fmpq(half_a),
            ks,
            [(to_fmpq(x), to_fmpq(y)) for x, y in polygon],
        )
        assert got is expected

    prop()
