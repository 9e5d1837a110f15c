"""Benchmark of the periodic certificate (issue 6) on the Table 1 lemniscate.

Certified local rate and wall time against the grid size N (a single uniform grid per row, α
bisected from scratch), then the adaptive search as `omnicert check` runs it.
Run: python bench/bench_periodic.py [--max-n 256]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "certificates" / "lemniscate-table1" / "gains.yaml"
FLOQUET = 0.15328


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--max-n", type=int, default=256)
    args = parser.parse_args()
    from omnicert.analyses import lmi, periodic
    from omnicert.load import load_spec

    spec = load_spec(SPEC)
    print(f"Table 1 gains, Gerono lemniscate 0.8 m at 0.7 rad/s; Floquet rate {FLOQUET} 1/s")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    t0 = time.perf_counter()
    common = lmi.local_decay_rate(spec) or float("nan")
    took = time.perf_counter() - t0
    print(f"common P: {common:.5f} 1/s ({common / FLOQUET:.3f} of Floquet) in {took:.2f} s")
    header = ("N", "rate [1/s]", "/Floquet", "wall [s]", "solves", "solver [s]")
    print("{:>5} {:>11} {:>9} {:>9} {:>7} {:>11}".format(*header))
    n = 16
    while n <= args.max_n:
        t0 = time.perf_counter()
        cert, log, _ = periodic.search_local_rate(
            spec, FLOQUET, start_intervals=n, max_intervals=n, time_budget=600.0
        )
        wall = time.perf_counter() - t0
        rate = float(cert.alpha) if cert else float("nan")
        row = (n, rate, rate / FLOQUET, wall, log.solves, log.solver_seconds)
        print("{:>5} {:>11.5f} {:>9.3f} {:>9.2f} {:>7} {:>11.2f}".format(*row))
        n *= 2
    t0 = time.perf_counter()
    cert, log, _ = periodic.search_local_rate(spec, FLOQUET)
    wall = time.perf_counter() - t0
    print("adaptive search (check's defaults: 32 intervals, refine, budget 25 s):")
    for stage in log.stages:
        rate = stage["rate"]
        shown = "none" if rate is None else f"{rate:.5f}"
        print(f"  N = {stage['intervals']:>4}: rate {shown} at {stage['seconds']:.1f} s")
    if cert is None:
        return
    alpha = float(cert.alpha)
    print(
        f"  result {alpha:.5f} 1/s = {alpha / FLOQUET:.3f} of Floquet, N = {cert.chord.n}, "
        f"{wall:.1f} s, {log.solves} solves"
    )
    t0 = time.perf_counter()
    check = periodic.verify_periodic(
        spec, cert.chord, cert.P, cert.Y, cert.alpha, cert.e23_bound, cert.level
    )
    took = time.perf_counter() - t0
    state = "ok" if check.ok else check.reason
    print(f"  exact verification of the N = {cert.chord.n} certificate: {took:.2f} s ({state})")


if __name__ == "__main__":
    main()
