"""Simulation of the robot model (4) under law (29), with the computed-torque comparison.

The package (docs/methods/simulation.md):

- :mod:`~omnicert.analyses.simulation.integrate`: one run of model (4) under a control law
  (the pieces between the reference's breakpoints, the blow-up event, the work budget) and the
  horizon rule;
- :mod:`~omnicert.analyses.simulation.field`: its right-hand side, model (4) under law (29) or
  the computed-torque law written out;
- :mod:`~omnicert.analyses.simulation.dop853`: the DOP853 steps (scipy's method, stages fused
  with the right-hand side) and their dense output;
- :mod:`~omnicert.analyses.simulation.metrics`: final error, ISE, settling time, peak wheel
  torques and the first excess over a limit;
- :mod:`~omnicert.analyses.simulation.computed_torque`: the classical computed-torque law at
  the passive law's peak wheel torque;
- :mod:`~omnicert.analyses.simulation.analysis`: the ``simulation`` analysis and its record.
"""

from __future__ import annotations

from omnicert.analyses.simulation.analysis import SIMULATION_KEYS, analyse
from omnicert.analyses.simulation.computed_torque import Comparison, compare_computed_torque
from omnicert.analyses.simulation.integrate import (
    BLOWUP_FACTOR,
    HORIZON_CAP,
    Run,
    simulate,
    simulation_horizon,
)
from omnicert.analyses.simulation.metrics import RunMetrics, run_metrics

__all__ = [
    "BLOWUP_FACTOR",
    "HORIZON_CAP",
    "SIMULATION_KEYS",
    "Comparison",
    "Run",
    "RunMetrics",
    "analyse",
    "compare_computed_torque",
    "run_metrics",
    "simulate",
    "simulation_horizon",
]
