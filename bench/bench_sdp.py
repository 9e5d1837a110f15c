"""Benchmark of the LMIs in cvxpy (omnicert.numeric.sdp): compile, re-solve, cold checks.

1. The structure cache's cost: the compile of the periodic problems (cvxpy's canonicalisation,
   once per grid size) for 32, 128 and 512 intervals, and of a common-P problem.
2. The re-solve path: wall time of one common-P solve over Clarabel's own time, through
   ``problem.solve`` (what the module does) and through ``get_problem_data`` and the solver
   call with cvxpy's data (the alternative).
3. Cold ``omnicert check`` of certificates/paper-table1 and certificates/lemniscate-table1 (a
   fresh process each), with the LMI analysis' wall time over Clarabel's time from its record;
   ``--before SRC`` runs another source tree (e.g. a checkout of an older commit) case by case
   right before this one, so both rows of a case see the same load.

Run: nice -n 10 python bench/bench_sdp.py [--before /path/to/old/src] [--repeat 3]
[--checks-only]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper-table1", "lemniscate-table1")
GRIDS = (32, 128, 512)


def _timed(make: Any) -> float:
    t0 = time.perf_counter()
    make()
    return time.perf_counter() - t0


def compile_times() -> list[tuple[str, float]]:
    """Seconds to compile each periodic structure and one common-P structure (fresh caches)."""
    import cvxpy  # noqa: F401  (its import is not the compile's)

    from omnicert.numeric import sdp

    rows = []
    for n in GRIDS:
        sdp._reduced.cache_clear()
        name = f"cascade periodic LMI, {n} intervals ({7 * n} 4×4 blocks)"
        rows.append((name, _timed(lambda n=n: sdp._reduced(n, 1, 1e-5))))
    for n in GRIDS:
        sdp._full.cache_clear()
        name = f"6-D periodic LMI, {n} intervals ({3 * n} 6×6 + {4 * n} 8×8 blocks)"
        rows.append((name, _timed(lambda n=n: sdp._full(n, 1e-5))))
    sdp._common.cache_clear()
    name = "common-P region LMI, 16 points and 4 discs"
    rows.append((name, _timed(lambda: sdp._common("region", 16, 4, 1, False))))
    return rows


def resolve_paths(repeat: int = 40) -> list[tuple[str, float, float]]:
    """(path, median wall / Clarabel time, median wall [ms]) of a common-P rate solve."""
    import cvxpy as cp

    from omnicert.analyses import lmi
    from omnicert.input.load import load_spec
    from omnicert.numeric import sdp

    spec = load_spec(ROOT / "certificates" / "paper-table1" / "gains.yaml")
    search = lmi._Search(spec, lmi.velocity_set(spec.trajectory))
    pieces = search.pieces((Fraction(1),), Fraction(1, 2))
    compiled = sdp._common("rate", *pieces.shape, 0, False)
    values = sdp._common_values(pieces, 0.05, None)
    for name, param in compiled.params.items():
        param.value = values[name]
    problem = compiled.problem
    out = []
    labels = (
        "problem.solve (cached DPP)",
        "get_problem_data + solve_via_data",
        "the same, primal values only",
    )
    for label in labels:
        ratios, walls = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            if label.startswith("problem.solve"):
                problem.solve(solver=cp.CLARABEL, warm_start=False, canon_backend="COO")
                clarabel = problem.solver_stats.solve_time
            else:
                data, chain, inverse = problem.get_problem_data(cp.CLARABEL, solver_opts={})
                raw = chain.solver.solve_via_data(data, False, False, {})
                if label.startswith("get_problem_data"):
                    problem.unpack_results(raw, chain, inverse)  # duals recovered too
                else:
                    data[cp.settings.PARAM_PROB].split_solution(np.array(raw.x))
                clarabel = raw.solve_time
            wall = time.perf_counter() - t0
            ratios.append(wall / clarabel)
            walls.append(wall)
        out.append((label, statistics.median(ratios), 1e3 * statistics.median(walls)))
    return out


def analysis_ratios(case: str) -> list[tuple[str, float, float, float]]:
    """The LMI analysis of a case twice in this process: (run, wall, Clarabel, wall/Clarabel).

    The wall is the sum of the solves' ``wall_seconds`` (the compiles of the first run
    included; cvxpy is imported by then); the second run finds every structure compiled.
    """
    from omnicert.analyses import lmi
    from omnicert.input.load import load_spec

    spec = load_spec(ROOT / "certificates" / case / "gains.yaml")
    out = []
    for label in ("first (compiles)", "second (compiled)"):
        rec = lmi.analyse(spec).record
        wall, clarabel = rec["cvxpy_seconds"], rec["solver_seconds"]
        out.append((label, wall, clarabel, wall / clarabel))
    return out


def run_check(src: Path, case: str) -> tuple[float, float, dict[str, Any]]:
    """Wall and CPU time [s] and the JSON of a cold ``omnicert check`` with a source tree.

    The CPU time (user + system of the child) is what a loaded machine distorts least.
    """
    env = dict(os.environ, PYTHONPATH=str(src))
    path = ROOT / "certificates" / case / "gains.yaml"
    cmd = [sys.executable, "-m", "omnicert", "check", str(path), "--format", "json", "-q"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    doc: dict[str, Any] = json.loads(done.stdout)
    return wall, cpu, doc


def main() -> None:
    """Print the three tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, help="another source tree to time first")
    parser.add_argument("--repeat", type=int, default=3, help="cold checks per case and tree")
    parser.add_argument("--checks-only", action="store_true", help="only the cold checks")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if not args.checks_only:
        print("compile (once per structure)")
        for name, seconds in compile_times():
            print(f"  {name:<58} {seconds:7.2f} s")
        print("re-solve of a common-P rate problem (paper-table1, 2 discs)")
        for label, ratio, wall in resolve_paths():
            print(f"  {label:<40} wall/Clarabel {ratio:5.2f}   wall {wall:6.1f} ms")
        print("LMI analysis of paper-table1 in this process (sum of solve walls / Clarabel)")
        for label, wall, clarabel, ratio in analysis_ratios("paper-table1"):
            times = f"wall {wall:5.2f} s  Clarabel {clarabel:5.2f} s"
            print(f"  {label:<26} {times}  ratio {ratio:.2f}")
    sources = [("after", ROOT / "src")]
    if args.before is not None:
        sources.insert(0, ("before", args.before))
    print("cold omnicert check (median of runs; LMI analysis: wall / Clarabel time)")
    for case in CASES:
        for label, src in sources:
            walls, cpus, ratios, verdict, rate = [], [], [], "", 0.0
            for _ in range(args.repeat):
                wall, cpu, doc = run_check(src, case)
                walls.append(wall)
                cpus.append(cpu)
                rec = doc["analyses"]["lmi"]
                ratios.append(rec["cvxpy_seconds"] / rec["solver_seconds"])
                verdict, rate = doc["verdict"], rec["decay_rate"]
            print(
                f"  {case:<18} {label:<6} {verdict:<10} rate {rate:.6g}  "
                f"check {statistics.median(walls):5.2f} s (min {min(walls):.2f}), "
                f"cpu {statistics.median(cpus):5.2f} s  "
                f"lmi wall/Clarabel {statistics.median(ratios):.2f}"
            )


if __name__ == "__main__":
    main()
