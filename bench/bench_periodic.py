"""Benchmark of the periodic certificate (issues 6 and 13): tightness and full `check` time.

For every case: the Floquet rate (stated here, computed by the linearised analysis at its
tight tolerance), then a full `omnicert check` of the file, run as a subprocess with the
source tree given by ``--src`` (default: this checkout's).  The table shows the ``lmi``
entry's method and local rate, the fraction of the Floquet rate it certifies, the periodic
grid, the wall and CPU time of the check (CPU: user + system of the child, which a loaded
machine distorts least), and the share of the CPU time spent in the exact proof of the
periodic certificate (when the source records it: the proof that ends the local search,
which without an initial state is the region's and implies the local claim; the other region
and speed-margin proofs are not in it).  ``--before SRC`` also runs a second source
tree (e.g. a checkout of an older commit), case by case right before this one's, so that both
rows of a case see the same load.

Run: nice -n 10 python bench/bench_periodic.py [--before /path/to/old/src] [--cases a,b]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CASES_DIR = ROOT / "tests" / "analyses" / "periodic_cases"
#: (name, file, Floquet rate [1/s]); the rates are tests/analyses/test_periodic_tight.py's
#: (the two lemniscate certificates and coupled-circle-start share the rates of the cases whose
#: robot, gains and reference they repeat).
CASES = [
    ("coupled-circle", ROOT / "certificates" / "coupled-circle" / "gains.yaml", 0.0627262),
    ("coupled-circle-tangent", CASES_DIR / "coupled-circle-tangent.yaml", 0.1252469),
    ("coupled-circle-fast", CASES_DIR / "coupled-circle-fast.yaml", 0.0910511),
    ("anisotropic-lemniscate", CASES_DIR / "anisotropic-lemniscate.yaml", 0.0781427),
    ("coupled-lemniscate", CASES_DIR / "coupled-lemniscate.yaml", 0.0416306),
    ("lemniscate-table1", ROOT / "certificates" / "lemniscate-table1" / "gains.yaml", 0.15328),
    ("lemniscate-torque", ROOT / "certificates" / "lemniscate-torque" / "gains.yaml", 0.15328),
    ("coupled-circle-start", CASES_DIR / "coupled-circle-start.yaml", 0.0627262),
    ("paper-table1", ROOT / "certificates" / "paper-table1" / "gains.yaml", None),
    ("coupled-resonance", CASES_DIR / "coupled-resonance.yaml", -0.0543402),
]


def run_case(src: Path, path: Path) -> tuple[float, float, dict[str, object]]:
    """Wall and CPU time [s] and the JSON result of `omnicert check` with the given source.

    The CPU time (user + system of the child) is what a loaded machine distorts least.
    """
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, "-m", "omnicert", "check", str(path), "--format", "json", "-q"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    try:
        doc: dict[str, object] = json.loads(out.stdout)
    except json.JSONDecodeError:
        doc = {"verdict": f"error: {out.stderr.strip()[-200:]}"}
    doc["exit"] = out.returncode
    return wall, cpu, doc


def table(sources: list[tuple[str, Path]], names: set[str] | None) -> None:
    """Print one row per case and source tree."""
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    head: list[object] = ["case", "source", "verdict", "exit", "method", "rate", "/Floquet"]
    head += ["N", "wall [s]", "cpu [s]", "exact"]
    line = "{:<24} {:<7} {:<14} {:>4} {:<9} {:>9} {:>9} {:>5} {:>9} {:>8} {:>6}"
    print(line.format(*head))
    for name, path, floquet in CASES:
        if names and name not in names:
            continue
        for label, src in sources:
            wall, cpu, doc = run_case(src, path)
            analyses: Any = doc.get("analyses") or {}
            lmi: dict[str, Any] = dict(analyses.get("lmi") or {})
            rate = lmi.get("local_decay_rate")
            frac = "-" if not isinstance(rate, float) or not floquet else f"{rate / floquet:.3f}"
            shown = "-" if not isinstance(rate, float) else f"{rate:.5f}"
            verify = lmi.get("periodic_verify_seconds")
            share = f"{verify / cpu:.0%}" if isinstance(verify, float) and verify > 0 else "n/a"
            row: list[object] = [name, label, str(doc.get("verdict")), doc.get("exit")]
            row += [str(lmi.get("method")), shown, frac, str(lmi.get("grid_intervals") or "-")]
            row += [f"{wall:.1f}", f"{cpu:.1f}", share]
            print(line.format(*row), flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--before", type=Path, help="a second source tree, run first")
    parser.add_argument("--src", type=Path, default=ROOT / "src")
    parser.add_argument("--cases", help="comma-separated case names (default: all)")
    args = parser.parse_args()
    names = set(args.cases.split(",")) if args.cases else None
    sources = [("before", args.before)] if args.before is not None else []
    table([*sources, ("after", args.src)], names)


if __name__ == "__main__":
    main()
