"""Where a ``sweep --metric full`` point spends its time, and the floor that sets on points/s.

Issue 16 asks for ≥ 5 points/s from ``sweep --metric full`` on 2 workers: 0.4 s of one core per
point, for every number ``check`` reports.  This script measures, in one warm process (as a
forked sweep worker is), each point of bench_speed.py's 4 × 3 corner of the README sweep
(``gains.K2*=0.25:2:4``, ``trajectory.angular_rate=0.1:3:3`` on
certificates/paper-table1/gains.yaml):

- the whole full check, and its analyses (the pipeline's own timings);
- the LMI's Clarabel solves, grouped by the search that asked for them (local rate, the rate of
  a region holding the initial error, the speed margin, the least torque), with their
  iterations and Clarabel's own time;
- the solves near the edge of feasibility (over 60 interior-point iterations: a bisection's
  last steps, which end at the boundary of the feasible set by construction).

It then prints two floors on 2 workers: with the LMI free (the other analyses alone), and with
every LMI solve at the fastest one's cost (Clarabel's ~15 iterations of a well-posed solve).
The instrumentation wraps ``omnicert.numeric.sdp._clarabel_solve`` and reads the iteration
count from cvxpy's solver statistics; the solves are the check's own.

``--speed-grid N`` is a what-if for a decision, not a setting of omnicert: it runs the points
with the speed-margin grid of N log-spaced factors on [1, 100] instead of
``omnicert.analyses.records.SPEED_GRID`` (2¹⁰), patched into this process only, and prints each
point's speed margin beside the one on the shipped grid (run without the option first: the
margins are read from ``--compare``, a JSON file that a run without it writes with ``--save``).

Run: python bench/bench_full_metric.py [--points N] [--save F] [--speed-grid N --compare F]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"
AXES = ["gains.K2*=0.25:2:4", "trajectory.angular_rate=0.1:3:3"]
WORKERS = 2
#: A solve with more interior-point iterations than this is "near the boundary" here.
HARD_ITERATIONS = 60
#: The searches of omnicert.analyses.lmi, by the function of theirs on the call stack.
PHASES = (
    ("_speed_margin", "speed margin"),
    ("_least_torque", "least torque"),
    ("_rate_with_region", "region rate"),
    ("_local_rate", "local rate"),
    ("_certify_at", "rate at the requirement"),
)


def _phase() -> str:
    stack = traceback.extract_stack()
    names = {f.name for f in stack if Path(f.filename).parent.name == "lmi"}
    for fn, label in PHASES:
        if fn in names:
            return label
    return "other"


def _instrument(log: list[tuple[str, int, float, str]]) -> None:
    """Wrap the one solver call (numeric.sdp._clarabel_solve) to log phase and iterations."""
    from omnicert.numeric import sdp as _sdp

    original = _sdp._clarabel_solve

    def solve(problem: Any, max_iter: int | None, *rest: Any) -> tuple[str, float]:
        status, seconds = original(problem, max_iter, *rest)
        stats = problem.solver_stats
        iters = int(stats.num_iters) if stats is not None and stats.num_iters is not None else 0
        log.append((_phase(), iters, float(seconds), status))
        return status, seconds

    _sdp._clarabel_solve = solve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=None, help="only the first N points")
    parser.add_argument("--save", type=Path, help="write the points' speed margins here (JSON)")
    parser.add_argument("--speed-grid", type=int, help="what-if: this many speed grid points")
    parser.add_argument("--compare", type=Path, help="speed margins of a --save run")
    args = parser.parse_args()
    if args.speed_grid is not None:
        from omnicert.analyses import records as base
        from omnicert.analyses.lmi import margin as lmi_margin
        from omnicert.analyses.periodic import margin as periodic_margin

        for module in (base, lmi_margin, periodic_margin):
            module.SPEED_GRID = args.speed_grid  # type: ignore[attr-defined]
    before = json.loads(args.compare.read_text()) if args.compare else {}
    margins: dict[str, float | None] = {}

    from omnicert import sweeps as sweep
    from omnicert.pipeline import check
    from omnicert.sweeps.plan import point_spec

    plan = sweep.plan_sweep(EXAMPLE, AXES, "full")
    log: list[tuple[str, int, float, str]] = []
    _instrument(log)
    check(point_spec(plan, 0), plan="full")  # warm: imports, structures (a worker's start)
    n = plan.size if args.points is None else min(args.points, plan.size)
    print(f"load average {os.getloadavg()[0]:.2f}; {n} points of {' '.join(AXES)}, metric full")
    print(
        f"{'point':>46} {'total':>6} {'lmi':>6} {'solver':>6} {'other':>6} {'solves':>6} "
        f"{'hard':>4} {'hard s':>6} {'margin s':>8}"
    )
    totals: collections.Counter[str] = collections.Counter()
    phase_time: collections.Counter[str] = collections.Counter()
    phase_solves: collections.Counter[str] = collections.Counter()
    iterations: list[int] = []
    per_iteration: list[float] = []
    for index in range(n):
        spec = point_spec(plan, index)
        start = len(log)
        t0 = time.perf_counter()
        result = check(spec, plan="full")
        total = time.perf_counter() - t0
        timings = {a.name: a.seconds for a in result.analyses}
        lmi = timings.get("lmi", 0.0)
        mine = log[start:]
        solver = sum(t for _, _, t, _ in mine)
        hard = [(p, it, t) for p, it, t, _ in mine if it > HARD_ITERATIONS]
        margin = sum(t for p, _, t, _ in mine if p == "speed margin")
        for p, it, t, _ in mine:
            phase_time[p] += t
            phase_solves[p] += 1
            iterations.append(it)
            per_iteration.append(t / max(it, 1))
        totals.update(
            total=total,
            lmi=lmi,
            solver=solver,
            other=total - lmi,
            solves=len(mine),
            hard=len(hard),
            hard_s=sum(t for _, _, t in hard),
        )
        label = plan.label(index)
        lmi_result = result.analysis("lmi")
        margins[label] = lmi_result.record.speed_margin if lmi_result else None
        print(
            f"{label:>46} {total:6.2f} {lmi:6.2f} {solver:6.2f} {total - lmi:6.2f} "
            f"{len(mine):6d} {len(hard):4d} {sum(t for _, _, t in hard):6.2f} {margin:8.2f}"
        )
        if label in before:
            old, new = before[label], margins[label]
            ratio = f"{new / old:.4f}" if old and new is not None else "-"
            print(f"{'':>46} speed margin {new} (shipped grid {old}, ratio {ratio})")
    print()
    print(
        f"mean per point: {totals['total'] / n:.2f} s (LMI {totals['lmi'] / n:.2f} s, Clarabel "
        f"{totals['solver'] / n:.2f} s, other analyses {totals['other'] / n:.2f} s), "
        f"{totals['solves'] / n:.1f} solves, {totals['hard'] / n:.1f} of them over "
        f"{HARD_ITERATIONS} iterations ({totals['hard_s'] / n:.2f} s)"
    )
    print("Clarabel time by search:")
    for p, t in phase_time.most_common():
        print(f"  {p:>24}: {t / n:6.2f} s/point, {phase_solves[p] / n:5.1f} solves/point")
    it = np.array(iterations)
    print(
        f"iterations per solve: median {np.median(it):.0f}, 90th percentile "
        f"{np.percentile(it, 90):.0f}, max {it.max()}; Clarabel time per iteration: median "
        f"{1e3 * float(np.median(per_iteration)):.2f} ms"
    )
    if args.save:
        args.save.write_text(json.dumps(margins, indent=1))
    fastest = float(np.min([t for _, _, t, _ in log]))
    now = WORKERS * n / totals["total"]
    lmi_free = WORKERS * n / totals["other"]
    floor = WORKERS * n / (totals["other"] + totals["solves"] * fastest)
    print(
        f"points/s on {WORKERS} workers: measured here {now:.2f}; with the LMI free "
        f"{lmi_free:.2f}; with every solve at the fastest one's {1e3 * fastest:.1f} ms "
        f"{floor:.2f} (target 5)"
    )


if __name__ == "__main__":
    main()
