"""Benchmark of issue 10 (one evaluation path): sweep throughput and full checks, any tree.

Runs the command line of a source tree (``--src``, default this repository's ``src``) in fresh
processes, so the same script times the code before and after a change on the same machine:

- the README's verdict-metric sweep, ``--vary gains.K2*=0.25:2:15 --vary
  trajectory.angular_rate=0.1:3:20`` (300 points) of certificates/paper-table1 on 2 workers:
  points per second as the sweep reports it (its own compute time, worker start included),
  and the verdict counts;
- ``omnicert check FILE`` of each committed case, in a cold process: wall time, verdict, and the
  lmi record's method and certified rate.

Wall clock on a shared 2-core machine: the load average is printed with the numbers.

Run: python bench/bench_one_answer.py [--src DIR] [--skip-sweep]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper-table1", "lemniscate-table1", "coupled-circle")
AXES = ["gains.K2*=0.25:2:15", "trajectory.angular_rate=0.1:3:20"]


def run(src: Path, *args: str) -> tuple[float, subprocess.CompletedProcess[str]]:
    env = dict(os.environ, PYTHONPATH=str(src))
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "omnicert", *args], env=env, capture_output=True, text=True
    )
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--src", type=Path, default=ROOT / "src")
    ap.add_argument("--skip-sweep", action="store_true")
    args = ap.parse_args()
    print(f"source {args.src}; load average {os.getloadavg()[0]:.2f}")
    if not args.skip_sweep:
        with tempfile.TemporaryDirectory() as tmp:
            vary = [x for a in AXES for x in ("--vary", a)]
            example = ROOT / "certificates" / "paper-table1" / "gains.yaml"
            wall, out = run(args.src, "sweep", str(example), *vary, "-o", tmp, "-j", "2", "-q")
            m = re.search(r"(\d+) computed in ([\d.e+-]+) s", out.stdout)
            counts = out.stdout.splitlines()[1] if out.stdout else out.stderr[-300:]
            if m:
                n, secs = int(m.group(1)), float(m.group(2))
                print(
                    f"sweep --metric verdict, 300 points: {n / secs:.1f} points/s "
                    f"({secs:.1f} s computing, {wall:.1f} s wall); {counts}"
                )
            else:
                print(f"sweep failed: {out.stdout[-500:]} {out.stderr[-500:]}")
    for case in CASES:
        path = ROOT / "certificates" / case / "gains.yaml"
        wall, out = run(args.src, "check", str(path), "--format", "json", "-q")
        try:
            doc = json.loads(out.stdout)
        except json.JSONDecodeError:
            print(f"check {case}: exit {out.returncode} {out.stderr[-300:]}")
            continue
        lmi = doc["analyses"]["lmi"]
        print(
            f"check {case}: {wall:.1f} s, {doc['verdict']}, lmi {lmi.get('method')} "
            f"rate {lmi.get('decay_rate')}, local {lmi.get('local_decay_rate')}"
        )


if __name__ == "__main__":
    main()
