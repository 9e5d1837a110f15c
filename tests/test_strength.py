"""How strong a certificate is (issue 12): ``weak`` qualifiers and ``requirements.min_region``."""

from __future__ import annotations

from fractions import Fraction

import pytest

from omnicert.pipeline import check
from omnicert.proofs.strength import WEAK_E23, WEAK_RATE, ball_inside, qualifiers
from support import make_spec


def test_k1_zero_is_certified_and_weak() -> None:
    # Proposition 6 (K1 = 0) with Table 1's K2, R: the V2 analysis proves about 8e-7 1/s and
    # the common P about 7e-4 1/s (issue 12): certificates, far below 1e-3 1/s.
    result = check(make_spec(gains={"K1": [Fraction(0)] * 3}), "closed_form,lmi")
    assert result.verdict.kind.value == "certified" and result.exit_code == 0
    doc = result.to_dict()
    for name in ("closed_form_corrected", "lmi"):
        record = doc["analyses"][name]
        assert record["status"] == "certified"
        assert record["decay_rate"] < WEAK_RATE
        assert any(q.startswith("weak: rate") for q in record["qualifiers"])
    assert any(q.startswith("lmi: weak: rate") for q in doc["qualifiers"])


def test_table1_is_not_weak() -> None:
    result = check(make_spec(), "closed_form")
    assert result.to_dict()["qualifiers"] == []


@pytest.mark.parametrize(
    ("record", "expected"),
    [
        # The waypoint case of issue 12: Ω = {eᵀPe ≤ 1.1e-11}, |e23| ≤ 1e-6.
        ({"decay_rate": 0.05, "e23_bound": 1e-6, "region_e1_radius": 2e-7}, 2),
        ({"decay_rate": 0.05, "e23_bound": 0.2, "region_e1_radius": 0.3}, 0),
        ({"proved_rate": 1e-6, "e23_bound": None}, 1),
        ({"decay_rate": WEAK_RATE, "e23_bound": WEAK_E23}, 0),  # at the thresholds: not weak
    ],
)
def test_qualifiers_at_and_below_the_thresholds(record: dict, expected: int) -> None:
    assert len(qualifiers(**record)) == expected


def test_ball_inside_is_tight() -> None:
    # Q = diag(4, 1, 1): the largest ball inside {e1ᵀQe1 ≤ 1} has radius 1/2, exactly.
    Q = [[4, 0, 0], [0, 1, 0], [0, 0, 1]]
    assert ball_inside(Q, Fraction(1), Fraction(1, 2) - Fraction(1, 10**12))
    assert not ball_inside(Q, Fraction(1), Fraction(1, 2))  # on the boundary: conservative
    assert not ball_inside(Q, Fraction(1), Fraction(1, 2) + Fraction(1, 10**12))


def test_min_region_too_large_is_not_certified() -> None:
    # A 1 km ball of position errors lies in no certified region of this local analysis.
    spec = make_spec(requirements={"min_decay_rate": Fraction(0), "min_region": Fraction(1000)})
    result = check(spec, "closed_form,lmi")
    assert result.verdict.kind.value == "not_certified" and result.exit_code == 3
    assert any("min_region" in r for r in result.verdict.reasons)
