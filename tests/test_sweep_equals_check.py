"""Both sweep metrics and ``check`` agree on every point (issue 10).

41 points over gains × speeds × torque limits × requirements: the paper's circle (including
issue 10's point, 0.1 rad/s with a 10 N m limit, that the old sweep called not certified while
check certified it, and other slow trajectories with torque limits), a Gerono lemniscate, and
full symmetric gains that couple x and φ.  Both metrics must give check's verdict and exit code,
and ``full`` must give check's numbers.  Every number compared here is computed by the same
deterministic pipeline, so equality is exact; the test is what keeps the sweep from growing a
second evaluation path again.

The 35 paper and lemniscate points cost minutes: they are ``slow``, split into grids of 2 to 9
points (one value of the first axis each, the same specs as the whole grid's, each grid crossing
a verdict boundary) so that they spread over the workers.  The default run keeps the coupled
grid and adds a cheap 2-point grid on the paper's circle with a torque limit (a certified point
and one refuted by its requirement).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from omnicert import sweeps as sweep
from omnicert.analyses.registry import REGISTRY, record_value, sweep_column
from omnicert.pipeline import check
from support import EXAMPLE

LEMNISCATE = """\
name: lemniscate-constant-heading
robot: {mass: 9.58, yaw_inertia: 0.17, wheel_inertia: 0.52, wheel_radius: 0.03812,
        wheel_distance: 0.1877}
gains: {K1: [200, 200, 200], K2: [200, 200, 100], R: [200, 200, 30]}
trajectory: {type: lemniscate, size: 0.8, angular_rate: 0.7, heading: 0.3}
initial_state: {pose: [0.05, 0.0, 0.35], velocity: [0.5, 0.3, 0]}
"""

COUPLED = """\
name: coupled-line
robot: {mass: 9.58, yaw_inertia: 0.17, wheel_inertia: 0.52, wheel_radius: 0.03812,
        wheel_distance: 0.1877}
gains:
  K1: [[236.74, 0.0, -4.794], [0.0, 91.655, 0.0], [-4.794, 0.0, 136.596]]
  K2: [[41.078, 0.0, 43.611], [0.0, 121.531, 0.0], [43.611, 0.0, 61.833]]
  R:  [[79.432, 0.0, 68.217], [0.0, 225.359, 0.0], [68.217, 0.0, 84.842]]
trajectory: {type: line, start: [0, 0], velocity: [0.3, 0.1], heading: 0}
"""

_PAPER_REST = ["trajectory.angular_rate=0.1,0.5,1.2", "limits.wheel_torque=8,10,30"]
_LEMNISCATE_REST = ["requirements.min_decay_rate=0,5"]
slow = pytest.mark.slow

CASES = [
    # 2 × 3 = 6: coupled gains, requirements around the true rate.
    pytest.param(
        "coupled",
        COUPLED,
        ["trajectory.velocity[0]=0.3,2", "requirements.min_decay_rate=0,0.01,5"],
        id="coupled",
    ),
    # 2: the paper's circle at 1.2 rad/s with half its K1 and a 30 N m limit, certified, and
    # refuted by a required rate of 5 1/s (seconds, where the grid below takes minutes).
    pytest.param(
        "paper",
        None,
        [
            "gains.K1*=0.5",
            "trajectory.angular_rate=1.2",
            "limits.wheel_torque=30",
            "requirements.min_decay_rate=0,5",
        ],
        id="paper-cheap",
    ),
    # 3 × 3 × 3 = 27: gains, slow to fast circles, tight to loose torque limits; issue 10's
    # point is K1 × 1, 0.1 rad/s, 10 N m.
    *(
        pytest.param(
            "paper", None, [f"gains.K1*={k}", *_PAPER_REST], id=f"paper-K1x{k}", marks=slow
        )
        for k in ("0.5", "1", "2")
    ),
    # 4 × 2 = 8: a lemniscate with and without a rate requirement.
    *(
        pytest.param(
            "lemniscate",
            LEMNISCATE,
            [f"trajectory.angular_rate={w}", *_LEMNISCATE_REST],
            id=f"lemniscate-w{w.replace(',', '-')}",
            marks=slow,
        )
        for w in ("0.3,0.7", "1.5", "3")
    ),
]


def _rows(folder: Path) -> dict[int, dict[str, Any]]:
    return {r["point"]: r for r in sweep.read_table(folder).to_pylist()}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return bool(a == b)


@pytest.mark.parametrize(("name", "text", "axes"), CASES)
def test_both_metrics_give_checks_verdict_and_full_gives_its_numbers(
    name: str, text: str | None, axes: list[str], tmp_path: Path
) -> None:
    path = EXAMPLE
    if text is not None:
        path = tmp_path / f"{name}.yaml"
        path.write_text(text)
    tables = {}
    for metric in ("verdict", "full"):
        plan = sweep.plan_sweep(path, axes, metric)
        out = tmp_path / metric
        sweep.run_sweep(plan, out, executor=sweep.JoblibExecutor(2), report=False)
        tables[metric] = _rows(out)
    seen = set()
    for i in range(plan.size):
        result = check(sweep.point_spec(plan, i))
        expected = (result.verdict.kind.value, result.verdict.exit_code)
        seen.add(expected[0])
        for metric, rows in tables.items():
            got = (rows[i]["verdict"], rows[i]["exit_code"])
            assert got == expected, f"{metric} at {plan.label(i)}: {got} != check's {expected}"
        full = tables["full"][i]
        doc = result.to_dict()["analyses"]
        for e in REGISTRY:
            assert full[f"{e.name}_status"] == doc[e.name]["status"], (plan.label(i), e.name)
            for key, kind in e.sweep_columns:
                want = record_value(doc[e.name], key)
                if kind == "max":
                    want = max(want) if want else None
                assert _same(full[sweep_column(e.name, key)], want), (plan.label(i), e.name, key)
    assert len(seen) >= 2, seen  # the grid crosses a verdict boundary
