"""Benchmark of the certified wheel-torque bounds and of certificate files with every claim.

Issue 13:

1. the common LMI's torque bound on the paper's case (the region search, then the solve of least
   torque), with and without a declared limit, against the simulated peak (8.08 N m);
2. the periodic certificate of ``certificates/lemniscate-torque`` (a torque limit declared):
   ``omnicert check --certificate`` then ``omnicert verify``, with the claims verify covered.

Run: nice -n 10 python bench/bench_torque.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "certificates" / "paper-table1" / "gains.yaml"
LEMNISCATE = ROOT / "certificates" / "lemniscate-torque" / "gains.yaml"


def _omnicert(*args: str) -> tuple[int, str, float]:
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "omnicert", *args], capture_output=True, text=True, check=False
    )
    return out.returncode, out.stdout, time.perf_counter() - t0


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print("\n1. common LMI, paper case (simulated peak 8.08 N m)")
        print(
            f"{'limit [N m]':>12} {'verdict':>14} {'bound [N m]':>12} {'rate [1/s]':>11} {'s':>6}"
        )
        for limit in (None, 20, 12, 10):
            spec = PAPER
            if limit is not None:
                spec = folder / f"paper-{limit}.yaml"
                spec.write_text(PAPER.read_text() + f"limits:\n  wheel_torque: {limit}\n")
            code, out, took = _omnicert("check", str(spec), "--analyses", "lmi", "--format", "json")
            rec = json.loads(out)["analyses"]["lmi"]
            bound = (rec.get("certified_peak_wheel_torque") or [float("nan")])[0]
            rate = rec.get("decay_rate") or float("nan")
            print(
                f"{limit if limit is not None else '-':>12} {rec['status']:>14} {bound:>12.4g} "
                f"{rate:>11.4g} {took:>6.1f}"
            )
        print("\n2. periodic certificate with a torque limit (certificates/lemniscate-torque)")
        cert = folder / "lemniscate-torque.json"
        code, out, took = _omnicert("check", str(LEMNISCATE), "--certificate", str(cert), "-q")
        print(f"check --certificate: exit {code} in {took:.1f} s")
        code, out, took = _omnicert("verify", str(cert), "--spec", str(LEMNISCATE))
        print(f"verify: exit {code} in {took:.1f} s")
        for line in out.splitlines():
            if line.startswith(("covered:", "VALID", "INVALID")):
                print("  " + line)


if __name__ == "__main__":
    main()
