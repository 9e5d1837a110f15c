"""Benchmark of the LMI analysis (issue 3): cold and warm analysis, re-solve overhead, exact
verification time.  Run: python bench/bench_lmi.py"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"

COLD = """
import time
t0 = time.perf_counter()
from omnicert.input.load import load_spec
from omnicert.analyses import lmi
r = lmi.analyse(load_spec({path!r}))
print(time.perf_counter() - t0, r.record.solves)
"""


def main() -> None:
    from omnicert.analyses import lmi
    from omnicert.analyses.lmi.search import _Search
    from omnicert.input.load import load_spec
    from omnicert.numeric import sdp as _sdp

    cold = []
    for _ in range(3):
        out = subprocess.run(
            [sys.executable, "-c", COLD.format(path=str(EXAMPLE))],
            capture_output=True,
            text=True,
            check=True,
        )
        cold.append(float(out.stdout.split()[0]))
    spec = load_spec(EXAMPLE)
    lmi.analyse(spec)  # warm up: imports, compiled problems
    warm = []
    solves = 0
    for _ in range(3):
        t0 = time.perf_counter()
        r = lmi.analyse(spec)
        warm.append(time.perf_counter() - t0)
        solves = r.record.solves
    # Re-solve overhead: wall time of a DPP re-solve over Clarabel's own solve time.
    search = _Search(spec, lmi.velocity_set(spec.trajectory))
    pieces = search.pieces((Fraction(1),), Fraction(1, 2))
    ratios, walls = [], []
    for i in range(40):
        outc = _sdp.solve_rate(pieces, 0.05 + 0.001 * (i % 10))
        if outc.ok and outc.solve_seconds > 0:
            ratios.append(outc.wall_seconds / outc.solve_seconds)
            walls.append(outc.wall_seconds)
    # Exact verification of the paper certificate (P, 4 discs, region and initial error).
    cert = r.data.certificate
    ver = []
    for _ in range(20):
        t0 = time.perf_counter()
        check = lmi.verify_common(
            spec,
            cert.P,
            cert.multipliers,
            cert.alpha,
            cert.velocities,
            cert.factors,
            cert.e23_bound,
            cert.level,
        )
        ver.append(time.perf_counter() - t0)
        assert check.ok
    med = statistics.median
    n_discs = len(cert.velocities.pieces(cert.factors, cert.e23_bound)[1])
    rows = [
        (
            "cold analysis (new process, imports included)",
            f"median {med(cold):.2f} s, min {min(cold):.2f} s",
        ),
        (
            "warm analysis (same process)",
            f"median {med(warm):.2f} s, min {min(warm):.2f} s, {solves} solves",
        ),
        (
            "re-solve wall / Clarabel solve time",
            f"median {med(ratios):.2f} (wall {1e3 * med(walls):.1f} ms)",
        ),
        (f"exact verification (P, {n_discs} discs, Ω, e0)", f"median {1e3 * med(ver):.1f} ms"),
    ]
    print("LMI analysis of certificates/paper-table1 (local rate, region holding e0, speed margin)")
    for name, value in rows:
        print(f"  {name:<48} {value}")


if __name__ == "__main__":
    main()
