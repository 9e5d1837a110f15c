"""Benchmark of design-space sweeps (issue 7) on this machine.

The issue's sweep ``--vary gains.K2*=0.25:2:15 --vary trajectory.angular_rate=0.1:3:20`` (300
points) of certificates/paper-table1/gains.yaml (closed forms + linearised + LMI):

- verdict metric: points per second over two local workers (forked, as ``--jobs 2``), worker
  start-up excluded (a warm-up sweep starts the workers and compiles their LMI structures first),
  each point's certificate proved exactly; where the time goes (Clarabel, cvxpy, exact proof)
  from an instrumented in-process sample;
- full metric (``check`` per point) on a 3 × 5 sub-grid of the same ranges (the whole grid takes
  about 10 minutes at ~4 s a point; ``--full-grid`` runs it): points per second, LMI solves per
  point, Clarabel time against the total;
- closed forms only: the vectorised kernel on the 300 points, and on 10⁶ points;
- the grid's validation (per point, before any work) in points per second.

It writes the maps as PNG beside the HTML report, to look at.  Timings are wall clock on a
shared 2-core machine: the load average is printed with them.

Run: python bench/bench_sweep.py [--out DIR] [--full-grid]
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"
AXES = ["gains.K2*=0.25:2:15", "trajectory.angular_rate=0.1:3:20"]
FULL_SUBGRID = ["gains.K2*=0.25:2:3", "trajectory.angular_rate=0.1:3:5"]
WORKERS = 2


def _timed_sweep(
    axes: list[str], metric: str, out: Path, executor: Any
) -> tuple[Any, Any, list[dict[str, Any]]]:
    from omnicert import sweeps as sweep

    plan = sweep.plan_sweep(EXAMPLE, axes, metric)
    outcome = sweep.run_sweep(plan, out, executor=executor, report=True)
    return plan, outcome, sweep.read_table(out).to_pylist()


def _instrumented_sample(n: int) -> dict[str, float]:
    """Verdict points in this process with the solver calls timed: Clarabel's own time and
    cvxpy's wall time per solve (bench-only instrumentation of analyses/_sdp.py)."""
    from omnicert import sweeps as sweep
    from omnicert.numeric import sdp as _sdp
    from omnicert.sweeps import evaluate as sweep_evaluate
    from omnicert.sweeps import run as sweep_run

    plan = sweep.plan_sweep(EXAMPLE, AXES)
    acc = {"clarabel": 0.0, "cvxpy": 0.0, "solves": 0.0}
    original = _sdp._solve

    def timed(problem: Any, P: Any, lam: Any) -> Any:
        out = original(problem, P, lam)
        acc["clarabel"] += out.solve_seconds
        acc["cvxpy"] += out.wall_seconds
        acc["solves"] += 1
        return out

    idx = sorted(random.Random(1).sample(range(plan.size), n))
    tasks = sweep_run._batches(plan, idx[:1], 1)
    sweep_evaluate.evaluate_task(tasks[0])  # compile in this process first
    _sdp._solve = timed
    try:
        tasks = sweep_run._batches(plan, idx, 1)
        t0 = time.perf_counter()
        rows = [r for t in tasks for r in sweep_evaluate.evaluate_task(t).rows]
        total = time.perf_counter() - t0
    finally:
        _sdp._solve = original
    return {
        "points": float(len(rows)),
        "total": total,
        "clarabel": acc["clarabel"],
        "cvxpy": acc["cvxpy"],
        "lmi": sum(r.get("lmi_seconds") or 0.0 for r in rows),
        "solves": acc["solves"],
    }


def _closed_form_rates(plan: Any) -> tuple[float, float]:
    from omnicert import sweeps as sweep

    n = plan.size
    # Rebuild the kernel's inputs from the plan's points (as plan_sweep does), then time it.
    small = sweep.closed_form_inputs(((sweep.point_spec(plan, i), i) for i in range(n)), n)

    def inputs(reps: int) -> Any:
        return sweep.ClosedFormInputs(
            K1=np.tile(small.K1, (reps, 1, 1)),
            K2=np.tile(small.K2, (reps, 1, 1)),
            R=np.tile(small.R, (reps, 1, 1)),
            a=np.tile(small.a, reps),
            d_max=np.tile(small.d_max, reps),
            speed_norm=np.tile(small.speed_norm, reps),
            planar_speed=np.tile(small.planar_speed, reps),
            e1_norm=np.tile(small.e1_norm, reps),
            circle_speed=np.tile(small.circle_speed, reps),
            line_velocity=np.tile(small.line_velocity, (reps, 1)),
        )

    reps = 200
    t0 = time.perf_counter()
    for _ in range(reps):
        sweep.closed_form_columns(small)
    small_rate = reps * n / (time.perf_counter() - t0)
    big = inputs(-(-1_000_000 // n))
    t0 = time.perf_counter()
    sweep.closed_form_columns(big)
    big_rate = big.size / (time.perf_counter() - t0)
    return small_rate, big_rate


def _pngs(folder: Path, out: Path, tag: str, columns: list[str]) -> list[Path]:
    import matplotlib

    from omnicert import sweeps as sweep
    from omnicert.report import sweep as report

    meta = json.loads((folder / sweep.FILES["meta"]).read_text())
    rows = sweep.read_table(folder).to_pylist()
    paths = []
    with matplotlib.rc_context(dict(report._RC)):  # type: ignore[arg-type]
        for col in columns:
            fig = report.map_figure(meta, rows, 1, 0, col)
            path = out / f"{tag}-{col}.png"
            fig.savefig(path, dpi=140)
            paths.append(path)
    return paths


def main() -> None:
    from omnicert import sweeps as sweep
    from omnicert.sweeps import run as sweep_run

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out", type=Path, default=Path(tempfile.gettempdir()) / "omnicert-bench-sweep"
    )
    ap.add_argument(
        "--full-grid", action="store_true", help="run the full metric on all 300 points"
    )
    args = ap.parse_args()
    out: Path = args.out
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    print(f"machine before: {sweep_run._load_note()}")

    t0 = time.perf_counter()
    plan = sweep.plan_sweep(EXAMPLE, AXES)
    plan_seconds = time.perf_counter() - t0

    executor = sweep.local_executor(WORKERS)
    t0 = time.perf_counter()
    _timed_sweep(
        ["gains.K2*=0.25,2", "trajectory.angular_rate=0.1,1,2,3"],
        "verdict",
        out / "warmup",
        executor,
    )
    _timed_sweep(
        ["gains.K2*=0.25,2", "trajectory.angular_rate=0.1,2"], "full", out / "warmup-full", executor
    )
    warmup = time.perf_counter() - t0

    _, verdict, vrows = _timed_sweep(AXES, "verdict", out / "verdict", executor)
    v_rate = verdict.computed / verdict.seconds
    v_point = statistics.mean(r["seconds"] for r in vrows)
    v_lmi = statistics.mean(r["lmi_seconds"] or 0.0 for r in vrows)
    v_cpu = statistics.mean(r["cpu_seconds"] for r in vrows)
    exact = sum(1 for r in vrows if r["verdict"] == "certified")
    v2 = sum(1 for r in vrows if r["closed_form_corrected_status"] == "certified")
    load_after_verdict = sweep_run._load_note()

    sample = _instrumented_sample(60)

    full_axes = AXES if args.full_grid else FULL_SUBGRID
    _, full, frows = _timed_sweep(full_axes, "full", out / "full", executor)
    f_rate = full.computed / full.seconds
    f_solves = statistics.mean(r["solves"] for r in frows)
    f_solver = sum(r["solver_seconds"] or 0.0 for r in frows)
    f_lmi = sum(r["lmi_seconds"] or 0.0 for r in frows)
    f_total = sum(r["seconds"] for r in frows)
    f_cpu = statistics.mean(r["cpu_seconds"] for r in frows)

    cf_small, cf_big = _closed_form_rates(plan)

    pngs = _pngs(out / "verdict", out, "verdict", ["verdict", "linearised_decay_rate"])
    pngs += _pngs(
        out / "full", out, "full", ["verdict", "speed_margin", "certified_decay_rate", "rate_ratio"]
    )

    per = sample["points"]
    shape = " x ".join(map(str, plan.shape))
    rows = [
        ("grid", f"{plan.size} points ({shape}), {EXAMPLE.relative_to(ROOT)}"),
        (
            "validation before work",
            f"{plan.size / plan_seconds:,.0f} points/s ({plan_seconds:.2f} s)",
        ),
        ("worker start-up + warm-up (excluded)", f"{warmup:.1f} s"),
        (
            "verdict metric",
            f"{v_rate:.1f} points/s on {WORKERS} workers "
            f"({verdict.seconds:.2f} s for {verdict.computed})",
        ),
        ("  certified, each proved exactly", f"{exact} of {plan.size} (LMI {exact - v2}, V2 {v2})"),
        (
            "  per point in a worker",
            f"{1000 * v_point:.1f} ms wall, LMI step {1000 * v_lmi:.1f} ms",
        ),
        (
            "  CPU time per point",
            f"{1000 * v_cpu:.1f} ms: {WORKERS} idle cores ≈ {WORKERS / v_cpu:.0f} points/s",
        ),
        (
            "  random sample in-process (60 points)",
            f"{1000 * sample['total'] / per:.1f} ms/point: Clarabel "
            f"{1000 * sample['clarabel'] / per:.1f}, "
            f"cvxpy wall {1000 * sample['cvxpy'] / per:.1f}, "
            f"certify_at {1000 * sample['lmi'] / per:.1f} ms; "
            f"{sample['solves'] / per:.2f} solves/point",
        ),
        (
            f"full metric ({'whole grid' if args.full_grid else '3 x 5 sub-grid'})",
            f"{f_rate:.2f} points/s on {WORKERS} workers "
            f"({full.seconds:.1f} s for {full.computed})",
        ),
        (
            "  CPU time per point",
            f"{f_cpu:.2f} s: {WORKERS} idle cores ≈ {WORKERS / f_cpu:.2f} points/s",
        ),
        ("  LMI solves per point", f"{f_solves:.1f} (no brackets: each point searched alone)"),
        (
            "  Clarabel / LMI analysis / point total",
            f"{f_solver:.1f} s / {f_lmi:.1f} s / {f_total:.1f} s (summed over points)",
        ),
        ("closed forms only (300 points)", f"{cf_small:,.0f} points/s"),
        ("closed forms only (10^6 points)", f"{cf_big:,.0f} points/s"),
        ("machine after the verdict run", load_after_verdict),
        ("machine at the end", sweep_run._load_note()),
    ]
    width = max(len(k) for k, _ in rows)
    print()
    for k, v in rows:
        print(f"{k.ljust(width)}  {v}")
    print()
    print(
        f"report: {out / 'verdict' / sweep.FILES['report']}, {out / 'full' / sweep.FILES['report']}"
    )
    for p in pngs:
        print(f"map: {p}")


if __name__ == "__main__":
    main()
