"""The robust tube's building blocks (docs/methods/robust.md#tube) against independent sources.

- the quintic Hermite interpolant: its end conditions, in exact rationals;
- the Taylor models of omnicert.proofs.taylor: containment of products and of the Chebyshev
  bound, checked on float samples of the polynomials they stand for (independent evaluation),
  and T₅ (whose Chebyshev bound is exactly 1 where Σ|monomial coefficient| is 41);
- the reference's Taylor models: they hold the reference's own float samples;
- the candidate's defect bound: above its float evaluation at sampled points;
- the branch and bound: a polynomial with a known maximum;
- a hand-solvable case: on a circle with a box of masses and wheel radii the steady state of every
  robot is z = X e^(iωt) (z = e11 + i e12), X = ω²ρ(m′ − m̂)/(1 + k1 − m′ω² + iω(r + k2)),
  and the tube's bound must lie between its largest |X| over the box and 10⁻⁴ above.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from flint import arb

from omnicert.analyses import robust as R  # noqa: N812
from omnicert.analyses.robust.response import build_candidate
from omnicert.core.plant import effective_parameters
from omnicert.input.load import spec_from_data
from omnicert.numeric.numbers import arb_from_fraction
from omnicert.proofs import taylor as T  # noqa: N812
from omnicert.proofs.robust_response import (
    grid_times,
    hermite,
    interval_bounds,
    reference_models,
)
from support import DROP, make_data

F = Fraction


def test_quintic_hermite_meets_its_end_conditions_exactly():
    rng = np.random.default_rng(3)
    for _ in range(5):
        data = [F(int(x), 7) for x in rng.integers(-50, 50, 6)]
        c = hermite(*(arb_from_fraction(d) for d in data))

        def at(s: int, k: int, c: tuple = c) -> arb:
            """The k-th derivative of Σ c_m σ^m at σ = s."""
            return sum((math.perm(m, k) * c[m] * arb(s) ** (m - k) for m in range(k, 6)), arb(0))

        for s, want in ((0, data[0:3]), (1, data[3:6])):
            for k in range(3):
                assert at(s, k).contains(arb_from_fraction(want[k]))
                assert at(s, k).rad() < 1e-20


def _tm(coeffs: dict, rem: float, k: int, cap: int) -> T.TM:
    return T.TM.from_terms(
        {key: [arb(x) for x in v] for key, v in coeffs.items()}, arb(rem), k, cap
    )


def _value(coeffs: dict, s: float, u: np.ndarray) -> float:
    return sum(
        sum(c * s**j for j, c in enumerate(v)) * math.prod(u[i] ** e for i, e in enumerate(key))
        for key, v in coeffs.items()
    )


def test_taylor_model_products_hold_the_product_of_their_functions():
    rng = np.random.default_rng(5)
    k, cap = 2, 3
    keys = list(itertools.product(range(3), repeat=k))
    a = {key: list(rng.normal(size=6)) for key in keys}
    b = {key: list(rng.normal(size=7)) for key in keys}
    A, B = _tm(a, 0.0, k, cap), _tm(b, 0.0, k, cap)
    prod = A * B
    bound = float(prod.bound())
    tight = float(prod.tight_bound())
    for _ in range(300):
        s, u = rng.uniform(0, 1), rng.uniform(-1, 1, k)
        exact = _value(a, s, u) * _value(b, s, u)
        # The product's polynomial part plus its remainder holds the exact product.
        kept = sum(
            sum(float(c.mid()) * s**j for j, c in enumerate(coeffs))
            * math.prod(u[i] ** e for i, e in enumerate(key))
            for key, coeffs in prod.terms().items()
        )
        assert abs(exact - kept) <= float(prod.rem) * (1 + 1e-12) + 1e-9
        assert abs(exact) <= min(bound, tight) + 1e-9


def test_the_chebyshev_bound_of_t5_is_one():
    # T₅(u) = 16u⁵ − 20u³ + 5u: sup |T₅| = 1 on [−1, 1]; Σ|monomial coefficient| = 41.
    k, cap = 1, 6
    coeffs = {(5,): [16], (3,): [-20], (1,): [5]}
    tm = _tm(coeffs, 0.0, k, cap)
    assert float(tm.bound()) == pytest.approx(41)
    assert float(tm.tight_bound()) == pytest.approx(1, abs=1e-12)


def lemniscate(plant=None):
    data = make_data(
        trajectory={
            "type": "lemniscate",
            "size": F("0.8"),
            "angular_rate": F("0.7"),
            "heading": "tangent",
        },
        initial_state=DROP,
    )
    if plant is not None:
        data["plant"] = plant
    return spec_from_data(data)


def test_reference_taylor_models_hold_the_reference():
    spec = lemniscate()
    t0, h = grid_times(spec, 128)
    rng = np.random.default_rng(2)
    for j in (0, 17, 31, 64, 100):
        tms = reference_models(spec, t0 + h * j, h, 0, 1)
        hf = float(h.mid())
        for s in rng.uniform(0, 1, 20):
            sample = spec.trajectory.sample(np.array([float((t0 + h * j).mid()) + s * hf]))
            truth = [*sample.velocity[0], *sample.acceleration[0]]
            for tm, want in zip(tms, truth, strict=True):
                coeffs = tm.terms()[()]
                poly = sum(float(c.mid()) * s**m for m, c in enumerate(coeffs))
                # The remainder holds the Taylor tail (and 10⁻¹² covers the floats here).
                assert abs(poly - want) <= float(tm.rem) + 1e-12 * (1 + abs(want))


@pytest.fixture(scope="module")
def inertia_candidate():
    spec = lemniscate({"wheel_inertia": {"rel": F("0.15")}})
    return spec, build_candidate(spec, spec.plant)


def test_the_defect_bound_holds_the_defect_evaluated_in_floats(inertia_candidate):
    """W = D′(RHS of the exact dynamics at ẽ − ẽ′), evaluated independently in floats."""
    spec, cand = inertia_candidate
    box = spec.plant
    T_ = spec.trajectory.period
    h = T_ / cand.intervals
    K1, K2, Rg = spec.gains.as_float()
    Kp, Kd = np.eye(3) + K1, Rg + K2
    d1h, ah, d3h = float(spec.robot.d1), float(spec.robot.a), float(spec.robot.d3)
    rng = np.random.default_rng(4)
    for j in (0, 13, 40, 77):
        bounds = interval_bounds(spec, cand, j)
        left = np.array([[float(x) for x in r] for r in cand.nodes[j]])
        right = np.array([[float(x) for x in r] for r in cand.nodes[(j + 1) % cand.intervals]])
        for _ in range(10):
            s, u = rng.uniform(0, 1), rng.uniform(-1, 1)
            lo, hi = box.bounds("wheel_inertia")
            robot = box.robot({"wheel_inertia": (lo + hi) / 2 + (hi - lo) / 2 * F(float(u))})
            eff = effective_parameters(robot, spec.robot)
            d1, a, d3 = float(eff.d1), float(eff.a), float(eff.d3)
            mono = np.array([u**m for m in range(cand.degree + 1)])
            L, Rr = mono @ left, mono @ right
            e1, e2, e2d = np.zeros(3), np.zeros(3), np.zeros(3)
            for i in range(3):
                c = [
                    float(x.mid())
                    for x in hermite(
                        *(arb(v) for v in (L[i], L[i + 3], L[i + 6], Rr[i], Rr[i + 3], Rr[i + 6]))
                    )
                ]
                e1[i] = sum(c[m] * s**m for m in range(6))
                e2[i] = sum(m * c[m] * s ** (m - 1) for m in range(1, 6)) / h
                e2d[i] = sum(m * (m - 1) * c[m] * s ** (m - 2) for m in range(2, 6)) / h**2
            ref = spec.trajectory.sample(np.array([(j + s) * h]))
            v, acc = ref.velocity[0], ref.acceleration[0]
            s3 = v[2] + e2[2]
            G = a * np.array([-s3 * e2[1] - v[1] * e2[2], s3 * e2[0] + v[0] * e2[2], 0.0])
            w = np.array(
                [
                    (d1h - d1) * acc[0] + (ah - a) * v[2] * v[1],
                    (d1h - d1) * acc[1] - (ah - a) * v[2] * v[0],
                    (d3h - d3) * acc[2],
                ]
            )
            W = -(Kp @ e1) - (Kd @ e2) + G + w - np.array([d1, d1, d3]) * e2d
            # Floats lose ~10⁻¹³ of the ~50 N terms that cancel in W.
            assert math.hypot(W[0], W[1]) <= float(bounds.force_xy) + 1e-9
            assert abs(W[2]) <= float(bounds.force_z) + 1e-9
            assert abs(e2[2]) <= float(bounds.spread[2]) + 1e-12


def test_the_branch_and_bound_finds_a_known_maximum():
    # q(σ, u) = (σ(1 − σ) + u/4)²: max of √q is 1/4 + 1/4 = 1/2 at σ = 1/2, u = 1.
    c = np.empty((3, 2), dtype=object)
    for idx in np.ndindex(c.shape):
        c[idx] = arb(0)
    c[1, 0], c[2, 0], c[0, 1] = arb(1), arb(-1), arb(0.25)
    p = T.Poly(c)
    bound = T.sup_of_roots([(p * p, F(1, 10))], 1, rtol=1e-6)
    assert F(6, 10) <= bound <= F(6, 10) * (1 + F(1, 10**5))


@pytest.mark.slow
def test_a_box_of_masses_and_wheel_radii_on_the_circle_is_bounded_by_the_hand_solution():
    plant = {"mass": [F("9.58"), F("12.58")], "wheel_radius": [F("0.0375"), F("0.0385")]}
    spec = spec_from_data({**make_data(), "plant": plant})
    result = R.analyse(spec)
    ub = result.record["ultimate_bound"]
    assert ub["position_method"] == "tube"
    w, rho = 0.5, 0.5
    m_hat, r_hat = float(spec.robot.mass), float(spec.robot.wheel_radius)
    worst = 0.0
    for m, r in itertools.product((9.58, 12.58), (0.0375, 0.0385)):
        m_eff = m * r / r_hat  # |X| grows with |m′ − m̂|: its largest value is at a corner
        worst = max(
            worst, w * w * rho * abs(m_eff - m_hat) / abs(201 - m_eff * w * w + 1j * w * 400)
        )
    assert worst <= ub["position_error"] <= worst * (1 + 1e-4)


def test_a_coefficient_ball_around_zero_still_counts_in_the_bounds():
    # arb's ``c != 0`` is False for a ball around 0: such a coefficient must not be skipped.
    k, cap = 1, 2
    tiny = arb(0, 1e-3)
    tm = T.TM.from_terms({(0,): [tiny], (2,): [tiny]}, arb(0), k, cap)
    assert float(tm.bound()) >= 2e-3
    # A product whose out-of-cap term is such a ball keeps it in the remainder.
    u = T.TM.from_terms({(1,): [arb(1)]}, arb(0), k, cap)
    prod = tm * u  # the u³ term (ball around 0) is beyond the cap
    assert float(prod.rem) >= 1e-3
