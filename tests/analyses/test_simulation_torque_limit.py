"""The simulation's torque check decides on the refined peak it reports (issue 11, item 6).

With a limit just below the refined peak, the exceedance test used to look at the time grid
only and answer "within the limit" while reporting a peak above it.  Here the peak is found
independently of the metric under test (a dense scan of |τᵢ(t)| and a bounded maximisation
around its best sample), and the limit is set a hair below and above it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from omnicert.analyses.simulation import run_metrics, simulate
from omnicert.analyses.simulation.metrics import _first_exceedance
from omnicert.core.controller import PassivityLaw
from omnicert.input.load import load_spec

GAINS = Path(__file__).resolve().parents[2] / "certificates" / "lemniscate-table1" / "gains.yaml"


@pytest.fixture(scope="module")
def run() -> Any:
    spec = load_spec(GAINS)
    law = PassivityLaw.from_gains(spec.robot, spec.gains)
    # Started on the reference: the torques are the feed-forward's, which vary along the
    # lemniscate, so that their peaks fall between the samples of the metrics' grid (a
    # circle's feed-forward torques are constant: their "peaks" would be rounding).
    ref = spec.trajectory.sample(np.array([0.0]))
    return simulate(spec.robot, spec.trajectory, law, ref.pose[0], ref.velocity[0], 8.0)


def _true_peak(run: Any) -> float:
    t = np.linspace(float(run.t[0]), float(run.t[-1]), 20001)
    tau = np.abs(run.torques(t))
    j, i = np.unravel_index(int(np.argmax(tau)), tau.shape)
    lo, hi = t[max(j - 1, 0)], t[min(j + 1, t.size - 1)]
    res = minimize_scalar(
        lambda s: -abs(float(run.torques(np.array([s]))[0, i])),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return max(float(tau[j, i]), -float(res.fun))


def test_the_peak_lies_between_grid_points(run: Any) -> None:
    m = run_metrics(run)
    grid_peak = float(np.max(np.abs(run.torques(m.grid))))
    peak = _true_peak(run)
    assert max(m.peak_wheel_torque) == pytest.approx(peak, rel=1e-9)
    assert grid_peak < max(m.peak_wheel_torque)  # else the boundary test below tests nothing


@pytest.mark.parametrize("where", ["between the grid's peak and the refined peak", "above"])
def test_limit_just_below_or_above_the_refined_peak(run: Any, where: str) -> None:
    m = run_metrics(run)
    grid_peak = float(np.max(np.abs(run.torques(m.grid))))
    peak = max(m.peak_wheel_torque)
    below = where != "above"
    # Below: a limit the grid's samples all respect, which the reported peak exceeds.
    limit = 0.5 * (grid_peak + peak) if below else peak * (1 + 1e-9)
    assert (limit < peak) is below
    hit = _first_exceedance(run, m.grid, limit, m.peak_wheel_torque)
    assert (hit is not None) is below
    if hit is not None:
        wheel, when = hit
        assert wheel == m.peak_wheel
        assert 0.0 <= when <= m.peak_time + 1e-9
