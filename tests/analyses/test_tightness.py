"""Certificates on every robot (issue 24): the LMIs' scaling, and a fixed sample of the corpus.

The truths here are not the certifier's numbers: the common-P rate of a plain cvxpy problem
over sampled reference velocities and the Floquet rate (bench/tightness.py), and hand-made
matrices for the similarity of omnicert.numeric.scaling.  The corpus itself (100 cases, the
distribution of certified/truth) runs by hand: ``python bench/tightness.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from omnicert.analyses.lmi.search import local_decay_rate
from omnicert.analyses.lyapunov import periodic_wanted
from omnicert.analyses.records import AnalysisResult, LmiRecord, Status
from omnicert.input.load import spec_from_data
from omnicert.numeric.scaling import Similarity, balancing

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
import tightness  # noqa: E402

#: A light robot (2.9 kg, wheel inertia 1.23e-3 kg m²: A has entries up to 2.4e3) with full
#: symmetric gains on a circle with a tangent heading: before the LMIs were balanced its common
#: P was proved only at the rate floor.
LIGHT_FULL_CIRCLE: dict[str, Any] = {
    "name": "light-full-circle",
    "robot": {
        "mass": 2.916,
        "yaw_inertia": 0.01112,
        "wheel_inertia": 0.00123,
        "wheel_radius": 0.03354,
        "wheel_distance": 0.1584,
    },
    "gains": {
        "K1": [[84.853, 36.541, -52.601], [36.541, 76.954, -2.1514], [-52.601, -2.1514, 118.03]],
        "K2": [[97.288, 61.176, 9.1496], [61.176, 83.093, 24.607], [9.1496, 24.607, 83.512]],
        "R": [[92.584, 9.2727, 17.162], [9.2727, 134.05, 49.937], [17.162, 49.937, 138.19]],
    },
    "trajectory": {
        "type": "circle",
        "radius": 0.6081,
        "angular_rate": 0.5764,
        "heading": "tangent",
    },
}


def _variant(base: dict[str, Any], **changes: Any) -> dict[str, Any]:
    out = {**base, **changes}
    out["name"] = f"{base['name']}-variant"
    return out


#: The fixed sample: the light full circle, a heavy anisotropic line, a light diagonal circle
#: with a constant heading.
SAMPLE = [
    LIGHT_FULL_CIRCLE,
    _variant(
        LIGHT_FULL_CIRCLE,
        robot={
            "mass": 14.0,
            "yaw_inertia": 0.3,
            "wheel_inertia": 0.2,
            "wheel_radius": 0.05,
            "wheel_distance": 0.2,
        },
        gains={"K1": [40.0, 90.0, 30.0], "K2": [60.0, 20.0, 45.0], "R": [10.0, 30.0, 5.0]},
        trajectory={"type": "line", "start": [0, 0], "velocity": [0.4, -0.3], "heading": 0.5},
    ),
    _variant(
        LIGHT_FULL_CIRCLE,
        gains={"K1": [60.0, 60.0, 40.0], "K2": [80.0, 80.0, 30.0], "R": [20.0, 20.0, 10.0]},
        trajectory={"type": "circle", "radius": 0.4, "angular_rate": 1.3, "heading": 0.7},
    ),
]


@pytest.mark.parametrize("doc", SAMPLE, ids=[d["name"] for d in SAMPLE])
def test_common_rate_reaches_the_sampled_common_p_truth(doc: dict[str, Any]) -> None:
    samples = tightness.reference_velocities(doc["trajectory"])
    assert samples is not None
    truth = tightness.common_p_truth([tightness.frozen_matrix(doc, s) for s in samples])
    assert truth is not None and truth > 0
    certified = local_decay_rate(spec_from_data(doc))
    assert certified is not None
    # The sampled truth is an upper bound of the common-P rate over the whole velocity set
    # (bench/tightness.py), within its bisection's resolution 2⁻¹⁴ of the bracket.
    assert certified <= truth * (1 + 1e-3)
    assert certified >= 0.95 * truth


def test_balancing_is_an_exact_power_of_two_similarity() -> None:
    # A stiff second-order system: rows of a large inverse inertia (1e3) against small ones.
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -np.diag([10.0, 12.0, 1500.0])
    A[3:, 3:] = -np.diag([20.0, 25.0, 2400.0])
    A[5, 0], A[5, 3] = 560.0, -280.0
    T = balancing(A[None])
    assert np.all(T.t <= 1.0) and T.t.max() == 1.0
    assert np.all(np.log2(T.t) == np.round(np.log2(T.t)))  # powers of two: exact in floats
    Az = T.matrices(A)
    # A similarity: the same eigenvalues, and the off-diagonal entries balanced.
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(Az)), np.sort_complex(np.linalg.eigvals(A)), rtol=1e-9
    )
    off = ~np.eye(6, dtype=bool)
    assert np.abs(Az[off]).max() < np.abs(A[off]).max()
    # P = T⁻ᵀP_zT⁻¹ and back, bit for bit (powers of two), and the Lyapunov condition in z
    # is the congruence by T of the one in e: Tᵀ(AᵀP + PA)T = A_zᵀP_z + P_zA_z.
    rng = np.random.default_rng(5)
    M = rng.normal(size=(6, 6))
    Pz = M @ M.T + 6 * np.eye(6)
    P = T.lyapunov_back(Pz)
    np.testing.assert_array_equal(T.lyapunov_to(P), Pz)
    D = np.diag(T.t)
    np.testing.assert_allclose(
        D @ (A.T @ P + P @ A) @ D, Az.T @ Pz + Pz @ Az, rtol=1e-12, atol=1e-9
    )


def test_identity_similarity_changes_nothing() -> None:
    T = Similarity.identity()
    A = np.arange(36.0).reshape(6, 6)
    np.testing.assert_array_equal(T.matrices(A), A)
    np.testing.assert_array_equal(T.lyapunov_back(A), A)


def test_balancing_of_bad_numbers_is_the_identity() -> None:
    A = np.full((1, 6, 6), np.nan)
    np.testing.assert_array_equal(balancing(A).t, np.ones(6))


def test_periodic_method_is_wanted_when_the_common_p_proves_no_local_rate() -> None:
    spec = spec_from_data(LIGHT_FULL_CIRCLE)
    # Certified at the rate floor by the solve at the requirement, no local rate (the record
    # of issue 24's failing case), with a Floquet rate of 0.2017 1/s.
    record = LmiRecord.from_dict({"local_decay_rate": None, "decay_rate": 1e-6})
    common = AnalysisResult("lmi", True, Status.CERTIFIED, "", "", record)
    assert periodic_wanted(spec, common, 0.2017)
    record = LmiRecord.from_dict({"local_decay_rate": 0.2})
    proved = AnalysisResult("lmi", True, Status.CERTIFIED, "", "", record)
    assert not periodic_wanted(spec, proved, 0.2017)


@pytest.mark.slow
def test_a_common_p_between_090_and_095_of_floquet_hands_over_to_the_periodic_p() -> None:
    # Case 84 of the corpus (seed 24): a heavy robot, anisotropic gains, a Gerono lemniscate.
    # Its common P proves 0.913 of the Floquet rate; the periodic P(t) must be tried and reach
    # the corpus' 0.95 of the Floquet truth (bench/tightness.py's own integration).
    from omnicert.pipeline import check

    doc = next(d for d in tightness.corpus(24, 100) if d["name"].startswith("tight-84-"))
    truth = tightness.floquet_truth(doc)
    assert truth is not None and truth > 0
    lmi = check(spec_from_data(doc), ("lmi",)).analysis("lmi")
    assert lmi.status is Status.CERTIFIED
    assert lmi.record.method == "periodic"
    assert 0.95 * truth <= lmi.record.decay_rate <= truth
