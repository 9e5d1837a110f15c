"""The common-P speed margin's brackets (omnicert.analyses.lmi.margin).

From above, the frozen-system cap: no common P at rate α exists over a velocity set holding a
point whose frozen matrix A(s) + αI is not Hurwitz (a Lyapunov inequality AᵀP + PA + 2αP ≺ 0
with P ≻ 0 forces Re λ(A) < −α).  From below, the fixed-P jump: a proved certificate's own P
proves the claim up to the factor where its conditions stop holding.  Both are checked against
the definitions directly, not against the search that uses them.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.lmi import analysis as lmi_analysis
from omnicert.analyses.lmi.margin import _frozen_cap, _jump
from omnicert.analyses.lmi.search import _Search
from omnicert.analyses.margins import required_rate
from omnicert.analyses.records import SPEED_GRID, speed_factor
from omnicert.core.error_dynamics import error_matrix
from omnicert.input.load import load_spec, spec_from_document
from omnicert.proofs.common import verify_common
from omnicert.proofs.requirements import unmet_requirements
from omnicert.proofs.velocity_set import velocity_set

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "certificates" / "paper-table1" / "gains.yaml"


def _fast_circle(rate: str) -> dict:
    return {
        "name": "fast",
        "robot": {
            "mass": "9.58",
            "yaw_inertia": "0.17",
            "wheel_inertia": "0.52",
            "wheel_radius": "0.03812",
            "wheel_distance": "0.1877",
        },
        "gains": {"K1": [200, 200, 200], "K2": [20, 20, 10], "R": [5, 5, 3]},
        "trajectory": {"type": "circle", "radius": "0.5", "angular_rate": rate},
    }


def _spectral_abscissa(spec, s) -> float:
    return float(np.max(np.linalg.eigvals(error_matrix(spec.robot, spec.gains, np.array(s))).real))


def test_the_frozen_cap_stops_where_a_frozen_system_decays_too_slowly() -> None:
    # Low damping: the gyroscopic coupling a·G(x2*) of a fast circle destabilises the frozen
    # error matrix at some speed factor; the cap is the grid point below the first such factor.
    spec = spec_from_document(_fast_circle("2"))
    S = velocity_set(spec.trajectory)
    search = _Search(spec, S)
    alpha = required_rate(spec)
    cap = _frozen_cap(search, alpha)
    assert 0 <= cap < SPEED_GRID
    # At every grid factor up to the cap the disc's centre and rim are stable at the rate; one
    # step above, some point of k·S is not (the disc of planar speeds at its yaw rate).
    ((centre, radius),) = S.pieces((Fraction(1),), Fraction(0))[1]
    c = np.array([float(x) for x in centre])
    rim = [
        c + float(radius) * np.array([np.cos(t), np.sin(t), 0.0]) for t in np.linspace(0, 6.28, 64)
    ]

    def worst(k: float) -> float:
        return max(_spectral_abscissa(spec, k * p) for p in [c, *rim])

    assert worst(float(speed_factor(cap))) < -alpha
    assert worst(float(speed_factor(cap + 1))) >= -alpha * 1.01


def test_the_frozen_cap_is_the_whole_grid_when_nothing_loses_stability() -> None:
    spec = load_spec(PAPER)
    search = _Search(spec, velocity_set(spec.trajectory))
    cap = _frozen_cap(search, required_rate(spec))
    # The paper's gains keep every frozen system stable far beyond the margin: the cap does not
    # cut the search (the certified margin is x16.9, proved by the region claims).
    assert float(speed_factor(cap)) > 20.0


@pytest.fixture(scope="module")
def paper_main():
    spec = load_spec(PAPER)
    result = lmi_analysis.analyse(spec, Context(plan=Plan.FULL))
    cert = result.data.certificate
    return spec, cert


def test_the_jump_of_a_proved_certificate_is_proved_with_every_requirement(paper_main) -> None:
    spec, cert = paper_main
    search = _Search(spec, velocity_set(spec.trajectory))
    alpha = required_rate(spec)
    i, jumped = _jump(search, cert, alpha, lambda c: c, SPEED_GRID)
    assert i > 0 and jumped is not None
    assert jumped.factors == (Fraction(1), speed_factor(i))
    # Re-proved from the certificate's own numbers, with the initial error at both factors.
    check = verify_common(
        spec,
        jumped.P,
        jumped.multipliers,
        jumped.alpha,
        jumped.velocities,
        jumped.factors,
        jumped.e23_bound,
        jumped.level,
    )
    assert check.ok, check.reason
    assert jumped.P == cert.P  # the same P: a jump, not a solve
    from omnicert.analyses.lmi.claim import proved_claim

    assert not unmet_requirements(spec, proved_claim(spec, jumped), speed_margin=True)
    # Tight: one grid step above, the same Ω no longer holds the initial error at that speed.
    e = spec.initial_error(float(speed_factor(i + 1)))
    assert e is not None
    assert float(e @ jumped.P_float() @ e) > float(jumped.level) * (1 - 1e-9)
