"""Points per second of ``sweep --metric full``, before and after, on local workers and Dask.

The measurement of docs/howto/sweeps.md's full metric on the README grid's corner
(``gains.K2*=0.25:2:N`` × ``trajectory.angular_rate=0.1:3:3`` of
certificates/paper-table1/gains.yaml): for each source tree and each executor, a 12-point and
a 24-point sweep, and points/s = 12 / (t24 − t12), which cancels the start-up (imports, worker
start, first compilations) that both runs pay.  The runs of the trees alternate, so a change in
the machine's load falls on both alike; the load average is printed beside each figure.

Executors: ``--jobs 1``, ``--jobs 2`` (forked local workers) and ``--dask local`` (a
``distributed.LocalCluster`` the sweep starts, one worker process per core).

Run: python bench/bench_full_sweep.py [--before SRC] [--after SRC] [--executors j1,j2,dask]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"
EXECUTORS = {"j1": ["--jobs", "1"], "j2": ["--jobs", "2"], "dask": ["--dask", "local"]}


def _sweep(src: Path, k2_points: int, executor: list[str], out: Path) -> float:
    """Wall seconds of one sweep of 3·k2_points points with the tree ``src``."""
    cmd = [
        sys.executable,
        "-m",
        "omnicert",
        "sweep",
        str(EXAMPLE),
        "--vary",
        f"gains.K2*=0.25:2:{k2_points}",
        "--vary",
        "trajectory.angular_rate=0.1:3:3",
        "--metric",
        "full",
        "-o",
        str(out),
        "--quiet",
        *executor,
    ]
    env = {**os.environ, "PYTHONPATH": str(src)}
    t0 = time.perf_counter()
    run = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - t0
    if run.returncode not in (0, 1):  # 1: some point not certified, still a complete sweep
        raise SystemExit(f"sweep failed ({run.returncode}) with {src}:\n{run.stderr[-2000:]}")
    return seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, help="the source tree before (its src/)")
    ap.add_argument("--after", type=Path, default=ROOT / "src")
    ap.add_argument("--executors", default="j1,j2,dask")
    args = ap.parse_args()
    trees = {"after": args.after}
    if args.before is not None:
        trees = {"before": args.before, **trees}
    print(f"{'tree':<7} {'executor':<9} {'t12 s':>7} {'t24 s':>7} {'points/s':>9}  load")
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.executors.split(","):
            executor = EXECUTORS[name]
            times: dict[str, list[float]] = {t: [] for t in trees}
            for k2 in (4, 8):
                for tree, src in trees.items():
                    out = Path(tmp) / f"{tree}-{name}-{k2}"
                    times[tree].append(_sweep(src, k2, executor, out))
            for tree, (t12, t24) in times.items():
                rate = 12 / (t24 - t12) if t24 > t12 else float("inf")
                load = os.getloadavg()[0]
                print(f"{tree:<7} {name:<9} {t12:7.1f} {t24:7.1f} {rate:9.2f}  {load:.2f}")


if __name__ == "__main__":
    main()
