"""Cheap versions of issue 16's benchmarked cases, for tests/test_speed_regression.py.

Each case returns JSON (``check``'s document, or a sweep's rows) computed through the public
API only, so that the same file runs on the code before a speed change and after it::

    PYTHONPATH=/path/to/old/src python tests/speed_cases.py --record tests/data/speed_before.json

records the old code's results (the committed file says which commit it came from), and the
test recomputes them with the current code and compares (tests/compare.py).  The cases:

- ``paper_full``: the full ``check`` of certificates/paper-table1 (every analysis, the LMI
  search with its speed margin, the frozen-time poles, the simulation);
- ``paper_closed_form``: ``check --analyses closed_form`` of the same file;
- ``waypoints``: a 200-row aperiodic waypoint file over 10 s (bench/bench_simulation.py's
  accelerate-run-stop circle, at a tenth of its 2 000 rows), linearised and simulation analyses;
- ``fast_circle``: the Table 1 gains on the circle at 10 rad/s (slowly decaying, the simulation
  runs its whole horizon), linearised and simulation analyses;
- ``sweep_verdict``: a 3 × 3 corner of the README's sweep, ``--metric verdict`` (one worker);
- ``sweep_full``: 2 points of it, ``--metric full``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "certificates" / "paper-table1" / "gains.yaml"

sys.path.insert(0, str(ROOT / "bench"))
# The cases of issue 16's simulation benchmark, written by the same functions.
from bench_simulation import write_fast_circle, write_waypoints  # noqa: E402


def _check(path: Path, analyses: str | None = None) -> dict[str, Any]:
    import omnicert

    spec = omnicert.load(path)
    names = None if analyses is None else analyses.split(",")
    result = omnicert.check(spec, names)
    doc: dict[str, Any] = result.to_dict()
    # The file's folder differs between runs; the input's name and digest stay.
    doc.pop("input", None)
    return doc


#: The README sweep's axes, cut to a corner (verdict) and to two points (full).
SWEEP_VERDICT_AXES = ("gains.K2*=0.25:2:3", "trajectory.angular_rate=0.1:3:3")
SWEEP_FULL_AXES = ("gains.K2*=1", "trajectory.angular_rate=0.5,1.5")
SWEEP_COLUMNS_SKIPPED = frozenset({"seconds", "cpu_seconds", "lmi_seconds", "solver_seconds"})


def _sweep(axes: tuple[str, ...], metric: str) -> list[dict[str, Any]]:
    from omnicert import sweeps as sweep

    plan = sweep.plan_sweep(PAPER, list(axes), metric)
    with tempfile.TemporaryDirectory() as tmp:
        sweep.run_sweep(plan, tmp, executor=sweep.JoblibExecutor(1), report=False)
        rows = sweep.read_table(tmp).to_pylist()
    return [{k: v for k, v in row.items() if k not in SWEEP_COLUMNS_SKIPPED} for row in rows]


def cases(folder: Path) -> dict[str, Callable[[], Any]]:
    """The cases by name; files are written into ``folder``."""
    return {
        "paper_full": lambda: _check(PAPER),
        "paper_closed_form": lambda: _check(PAPER, "closed_form"),
        "waypoints": lambda: _check(write_waypoints(folder, 200, 10.0), "linearised,simulation"),
        "fast_circle": lambda: _check(write_fast_circle(folder, 10), "linearised,simulation"),
        "sweep_verdict": lambda: _sweep(SWEEP_VERDICT_AXES, "verdict"),
        "sweep_full": lambda: _sweep(SWEEP_FULL_AXES, "full"),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--record", type=Path, required=True, help="JSON file to write")
    args = ap.parse_args()
    import omnicert

    commit = subprocess.run(
        ["git", "rev-parse", "HEAD"],
        cwd=Path(omnicert.__file__).parent,
        capture_output=True,
        text=True,
    ).stdout.strip()
    out: dict[str, Any] = {"recorded_from": {"source": omnicert.__file__, "commit": commit}}
    with tempfile.TemporaryDirectory() as tmp:
        for name, run in cases(Path(tmp)).items():
            out[name] = run()
            print(f"{name}: done", file=sys.stderr)
    args.record.parent.mkdir(parents=True, exist_ok=True)
    args.record.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
