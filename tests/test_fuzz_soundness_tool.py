"""tools/fuzz_soundness.py: its rules flag what they must, and its draws are valid input.

The fuzz itself (random full checks, minutes) runs by hand; these tests keep its rules honest,
on hand-made check documents whose right answer is stated here.  The speed-margin rule runs
only linearised checks and simulations of circles (no LMI solve); its feed-forward sampler is
checked against a circle worked out by hand.
"""

from __future__ import annotations

import json
import math
import random
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.input.load import spec_from_data, spec_from_document
from support import DROP, make_data, make_spec

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import fuzz_soundness as fz  # noqa: E402


def _doc(verdict: str = "certified", **analyses: dict[str, Any]) -> dict[str, Any]:
    base: dict[str, dict[str, Any]] = {
        "linearised": {"status": "corroborates", "decay_rate": 0.2, "error_estimate": 1e-12},
        "lmi": {"status": "certified", "local_decay_rate": 0.19},
        "closed_form_corrected": {"status": "not_certified", "verified": "none"},
        "simulation": {"status": "corroborates"},
    }
    for name, changes in analyses.items():
        base[name] = {**base[name], **changes}
    return {"verdict": verdict, "exit_code": 0, "analyses": base}


def test_a_sound_document_has_no_violation() -> None:
    assert fz.violations(_doc()) == []


def test_a_proved_rate_above_the_floquet_rate_is_flagged_whatever_the_status() -> None:
    above = {"status": "not_certified", "local_decay_rate": 0.2001}
    assert len(fz.violations(_doc("not_certified", lmi=above))) == 1
    periodic = {"periodic_local_decay_rate": 0.25}
    assert "periodic_local_decay_rate" in fz.violations(_doc(lmi=periodic))[0]


def test_the_closed_form_rate_counts_only_when_verified() -> None:
    fast = {"decay_rate": 0.3}
    assert fz.violations(_doc(closed_form_corrected=fast)) == []
    proved = {"decay_rate": 0.3, "verified": "exact", "status": "certified"}
    assert len(fz.violations(_doc(closed_form_corrected=proved))) == 1


def test_a_certified_case_that_a_simulation_refutes_is_flagged() -> None:
    refutes = {"status": "refutes", "reason": "diverges"}
    assert len(fz.violations(_doc(simulation=refutes))) == 1
    assert fz.violations(_doc("refuted", simulation=refutes)) == []


def test_an_internal_error_is_flagged() -> None:
    doc = _doc("internal_error")
    doc["exit_code"] = 4
    assert len(fz.violations(doc)) == 1


def test_the_draws_are_valid_gains_files() -> None:
    rng = random.Random(7)
    for index in range(60):
        data = json.loads(json.dumps(fz._jsonable(fz.draw(rng, index))))
        spec_from_data(data)  # raises InputError on an invalid draw


# ---- speed margins (rule 4) ---------------------------------------------------------------------

#: A circle the paper's robot tracks at rates from well below to well above ×3 (a case of
#: exact block eigenvalues: its linearised check is one eigenvalue problem).
_CIRCLE = {
    "type": "circle",
    "radius": Fraction("0.5"),
    "center": [Fraction(0), Fraction(0)],
    "angular_rate": Fraction("0.5"),
    "heading": Fraction("0.3"),
}


def _margin_doc(data: dict[str, Any], margin: float, analysis: str = "lmi") -> dict[str, Any]:
    """A fake check result of ``data`` whose ``analysis`` reports the speed margin ``margin``."""
    doc = _doc()
    doc["spec"] = spec_from_data(data).document
    doc["analyses"]["closed_form_corrected"]["speed_margin"] = 0.0  # none: not a claim
    doc["analyses"][analysis] = {
        **doc["analyses"].get(analysis, {}),
        "speed_margin": margin,
        "speed_margin_capped": margin >= 100,
    }
    return doc


def _hand_circle_torques(data: dict[str, Any], t: np.ndarray) -> np.ndarray:
    """τ* of a circle by hand: the reference written out, B(φ) of eq. (4), τ = B⁻¹f by a solve."""
    r = data["robot"]
    m, ip, iw = float(r["mass"]), float(r["yaw_inertia"]), float(r["wheel_inertia"])
    rad, L = float(r["wheel_radius"]), float(r["wheel_distance"])
    a = 3 * iw / (2 * rad**2)
    d1, d3 = m + a, ip + 3 * iw * L**2 / rad**2
    c = data["trajectory"]
    rho, w = float(c["radius"]), float(c["angular_rate"])
    u = w * t
    vx, vy = -rho * w * np.sin(u), rho * w * np.cos(u)
    ax, ay = -rho * w * w * np.cos(u), -rho * w * w * np.sin(u)
    if c["heading"] == "tangent":
        phi, dphi = np.arctan2(vy, vx), np.full_like(t, w)
    else:
        phi, dphi = np.full_like(t, float(c["heading"])), np.zeros_like(t)
    # D q̈* + C(q̇*)q̇*, C(q̇) = a[[0, φ̇, 0], [−φ̇, 0, 0], [0, 0, 0]], φ̈* = 0.
    f = np.stack([d1 * ax + a * dphi * vy, d1 * ay - a * dphi * vx, d3 * 0.0 * t], axis=1)
    d = math.radians(30)
    out = np.empty_like(f)
    for j, p in enumerate(phi):
        B = (
            np.array(
                [
                    [-math.sin(d + p), -math.sin(d - p), math.cos(p)],
                    [math.cos(d + p), -math.cos(d - p), math.sin(p)],
                    [L, L, L],
                ]
            )
            / rad
        )
        out[j] = np.linalg.solve(B, f[j])
    return out


@pytest.mark.parametrize(("w", "heading"), [("0.8", "tangent"), ("-2.5", "tangent"), ("1.7", "1")])
def test_the_feedforward_sampler_against_a_circle_by_hand(w: str, heading: str) -> None:
    traj = {**_CIRCLE, "angular_rate": Fraction(w), "radius": Fraction("0.7")}
    traj["heading"] = heading if heading == "tangent" else Fraction(heading)
    data = make_data(trajectory=traj)
    spec = spec_from_data(data)
    got = fz.feedforward_peak(spec)
    r = spec.robot
    rho, wf = 0.7, float(w)
    a, d1 = 3 * float(r.wheel_inertia) / (2 * float(r.wheel_radius) ** 2), float(r.d1)
    # ‖f_xy‖ = ρ|w|·|a·φ̇* − d1·w| (both terms radial), f3 = 0 as φ̈* = 0; each row of B⁻¹ has
    # first two entries of norm 2r/3 (B⁻¹ = r J1 R(φ) diag(2/3, 2/3, 1/(3L²))).
    yaw_rate = wf if heading == "tangent" else 0.0
    bound = 2 * float(r.wheel_radius) / 3 * rho * abs(wf) * abs(a * yaw_rate - d1 * wf)
    assert got.peak <= bound * (1 + 1e-12)
    times = fz.feedforward_times(spec)
    assert times.size == 4096 and times[-1] < spec.trajectory.period
    hand = _hand_circle_torques(data, times)
    assert got.peak == pytest.approx(np.abs(hand).max(), rel=1e-10)
    if heading != "tangent":
        # f turns once a period at a fixed heading: it lines up with every wheel's row, so the
        # sampled maximum is the bound to within the grid (1 − cos(π/4096) < 3e-7).
        assert got.peak == pytest.approx(bound, rel=3e-7)


@pytest.mark.parametrize(
    "traj",
    [
        {**_CIRCLE, "phase": Fraction("0.4"), "heading": "tangent"},
        {"type": "lemniscate", "size": Fraction("0.8"), "angular_rate": Fraction("0.7")},
        {
            "type": "line",
            "start": [Fraction(1), Fraction(0)],
            "velocity": [Fraction("0.3"), Fraction("-0.1")],
            "heading": Fraction("0.5"),
        },
    ],
)
def test_the_scaled_document_is_the_time_scaled_reference(traj: dict[str, Any]) -> None:
    spec = make_spec(trajectory=traj)
    k = Fraction(7, 3)
    fast = spec_from_data(json.loads(json.dumps(fz._plain_data(json.loads(spec.document)))))
    scaled = fz.scaled_document(json.loads(fast.document), k)
    mine = spec_from_document(scaled).trajectory.sample(np.linspace(0, 5, 41))
    theirs = spec.trajectory.scaled(k).sample(np.linspace(0, 5, 41))
    for name in ("pose", "velocity", "acceleration"):
        np.testing.assert_allclose(getattr(mine, name), getattr(theirs, name), atol=1e-12)


def test_the_speed_factors_span_the_claim() -> None:
    above = fz.MarginClaim("lmi", 100.0, True)
    ks = fz.speed_factors(above, 5, random.Random("x"))
    assert ks[:2] == [Fraction(100), Fraction("50.5")] and len(ks) == 5
    assert all(1 <= k <= 100 for k in ks)
    assert ks == fz.speed_factors(above, 5, random.Random("x"))  # from the seed alone
    below = fz.MarginClaim("closed_form_corrected", 0.3, False)
    ks = fz.speed_factors(below, 4, random.Random("y"))
    assert ks[0] == Fraction(0.3) and ks[1] == Fraction("0.15")
    assert all(0 < k <= Fraction(0.3) for k in ks)
    assert fz.speed_factors(above, 1, random.Random(0)) == [Fraction(100)]


def test_only_margins_other_than_one_are_claims() -> None:
    doc = _doc()
    doc["analyses"]["lmi"]["speed_margin"] = 1.0
    doc["analyses"]["closed_form_corrected"]["speed_margin"] = 0.0
    assert fz.margin_claims(doc) == []
    doc["analyses"]["lmi"].update(speed_margin=100.0, speed_margin_capped=True, method="periodic")
    doc["analyses"]["closed_form_corrected"]["speed_margin"] = 0.25
    claims = fz.margin_claims(doc)
    assert [(c.analysis, c.margin, c.capped, c.below) for c in claims] == [
        ("lmi", 100.0, True, False),
        ("closed_form_corrected", 0.25, False, True),
    ]


def test_a_margin_whose_scaled_feedforward_exceeds_the_limit_is_flagged() -> None:
    # Feed-forward ∝ k² at a fixed heading: twice the declared peak is passed before k = 1.5.
    spec = make_spec(trajectory=_CIRCLE, initial_state=DROP)
    peak = fz.feedforward_peak(spec).peak
    data = make_data(
        trajectory=_CIRCLE, initial_state=DROP, limits={"wheel_torque": fz._dec(2 * peak)}
    )
    report = fz.margin_violations(_margin_doc(data, 3.0), samples=2, key="t")
    assert report.factors == 2 and [c.margin for c in report.claims] == [3.0]
    kinds = {fz.violation_kind(p) for p in report.problems}
    assert kinds == {"margin_feedforward", "margin_simulation"}  # at k = 3 and k = 2
    assert all("lmi speed margin ×3" in p and "at k = " in p for p in report.problems)
    assert report.first_failure is not None and report.first_failure[0] == 3
    assert not report.inconclusive


def test_a_margin_that_holds_is_not_flagged() -> None:
    spec = make_spec(trajectory=_CIRCLE, initial_state=DROP)
    peak = fz.feedforward_peak(spec).peak
    data = make_data(
        trajectory=_CIRCLE, initial_state=DROP, limits={"wheel_torque": fz._dec(4 * peak)}
    )
    report = fz.margin_violations(_margin_doc(data, 1.5), samples=3, key="t")
    assert report.factors == 3 and report.problems == [] and not report.inconclusive
    # The three checks ran (at the margin itself): within the limit, decaying.
    at = fz.check_factor(json.loads(spec_from_data(data).document), Fraction(3, 2))
    assert at.findings == [] and at.linearised_rate is not None and at.linearised_rate > 0
    assert at.feedforward is not None and at.simulated_peak is not None
    assert at.feedforward <= at.simulated_peak * (1 + 1e-6) <= 4 * peak


def test_a_margin_below_one_is_checked_on_its_range_and_a_rate_below_the_requirement_flagged() -> (
    None
):
    data = make_data(trajectory=_CIRCLE, requirements={"min_decay_rate": Fraction(1000)})
    report = fz.margin_violations(
        _margin_doc(data, 0.5, "closed_form_corrected"), samples=2, key="t", checks=("floquet",)
    )
    assert report.factors == 2
    assert [fz.violation_kind(p) for p in report.problems] == ["margin_floquet"] * 2
    assert "closed_form_corrected speed margin ×0.5" in report.problems[0]
    assert "(0, 0.5]" in report.problems[0] and "required 1000" in report.problems[0]


def test_torque_limits_keep_the_other_draws_and_sit_above_the_feedforward() -> None:
    plain, limited = random.Random(3), random.Random(3)
    for index in range(12):
        a = fz.draw(plain, index)
        b = fz.with_torque_limit(fz.draw(limited, index), 3, index)
        assert {k: v for k, v in a.items() if k != "limits"} == {
            k: v for k, v in b.items() if k != "limits"
        }
        spec = spec_from_data(json.loads(json.dumps(fz._jsonable(b))))
        peak = fz.feedforward_peak(spec).peak
        limit = float(spec.limits.wheel_torque)
        if peak > 1e-9:
            assert 1.3 * peak <= limit <= 4 * peak
        else:
            assert a["trajectory"]["type"] == "line" and 2 <= limit <= 60


def test_a_margin_violation_writes_the_case_and_the_scaled_case(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import omnicert.pipeline

    data = make_data(trajectory=_CIRCLE, initial_state=DROP, limits={"wheel_torque": 1})
    fake = _margin_doc(data, 3.0)

    class _Result:
        def to_dict(self) -> dict[str, Any]:
            return fake

    monkeypatch.setattr(omnicert.pipeline, "check", lambda *a, **k: _Result())
    monkeypatch.setattr(
        fz,
        "check_factor",
        lambda doc, k, checks=fz.FACTOR_CHECKS: fz.FactorOutcome(k, [("feedforward", "too big")]),
    )
    campaign = fz.Campaign()
    fz.run_case(
        "9-1", spec_from_data(data), data, out_dir=tmp_path, samples=1, key="", campaign=campaign
    )
    text = (tmp_path / "case-9-1.txt").read_text()
    assert "margin feedforward: lmi speed margin ×3" in text and "at k = 3: too big" in text
    replay = json.loads((tmp_path / "case-9-1-k3.yaml").read_text())
    assert replay["trajectory"]["angular_rate"] == 1.5
    spec_from_data(replay)  # a valid gains file
    assert campaign.kinds == {"margin_feedforward": 1} and campaign.factors == 1
    assert "margin_feedforward 1" in campaign.summary("test")
