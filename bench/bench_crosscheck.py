"""Wall time of the linearised cross-check and of the simulation (issue 4).

Whole-function timings, several repeats each (min and median), on:

- the paper's case (Table 1 gains, circle r = 0.5 m at w = 0.5 rad/s, tangent heading);
- the same circle at w = 5 rad/s;
- the Gerono lemniscate of size 0.8 m at w = 0.7 rad/s, tangent heading;
- a full-symmetric-gain design on a constant-heading circle inside its parametric-resonance band.

``decay_rate`` is one Floquet integration of one period (the target is < 1 s); ``analyse`` adds
the error estimate (a second, looser integration) and the frozen-time poles of python-control.
The cold first call (imports of scipy and python-control) is measured in a fresh interpreter.

Run:  /work/venv/bin/python bench/bench_crosscheck.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"


def timed(fn: Callable[[], Any], repeats: int) -> tuple[float, float, Any]:
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def cold(code: str) -> float:
    """Seconds of ``code`` in a fresh interpreter (it must print its own timing)."""
    res = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=ROOT
    )
    return float(res.stdout.strip().splitlines()[-1])


def cases() -> dict[str, Any]:
    from omnicert.input.load import load_spec, spec_from_data

    paper = load_spec(EXAMPLE)
    robot = {
        "mass": Fraction("9.58"),
        "yaw_inertia": Fraction("0.17"),
        "wheel_inertia": Fraction("0.52"),
        "wheel_radius": Fraction("0.03812"),
        "wheel_distance": Fraction("0.1877"),
    }
    t1 = {"K1": [200, 200, 200], "K2": [200, 200, 100], "R": [200, 200, 30]}
    fast = spec_from_data(
        {
            "robot": robot,
            "gains": t1,
            "trajectory": {
                "type": "circle",
                "radius": Fraction("0.5"),
                "angular_rate": 5,
                "heading": "tangent",
            },
            "initial_state": {"pose": [0, 0, Fraction("1.5")], "velocity": [0, 0, 0]},
        }
    )
    lem = spec_from_data(
        {
            "robot": robot,
            "gains": t1,
            "trajectory": {
                "type": "lemniscate",
                "size": Fraction("0.8"),
                "angular_rate": Fraction("0.7"),
                "heading": "tangent",
            },
            "initial_state": {"pose": [0, 0, Fraction("0.7")], "velocity": [0, 0, 0]},
        }
    )
    res = spec_from_data(
        {
            "robot": robot,
            "gains": {
                "K1": [[8, 0, Fraction("0.9")], [0, 190, 0], [Fraction("0.9"), 0, 37]],
                "K2": [
                    [Fraction("2.2"), 0, Fraction("1.3")],
                    [0, 34, 0],
                    [Fraction("1.3"), 0, Fraction("1.1")],
                ],
                "R": [[55, 0, Fraction("9.7")], [0, Fraction("5.6"), 0], [Fraction("9.7"), 0, 2]],
            },
            "trajectory": {"type": "circle", "radius": 1, "angular_rate": 2, "heading": 0},
        }
    )
    return {
        "paper circle w=0.5": paper,
        "circle w=5": fast,
        "lemniscate 0.8, w=0.7": lem,
        "resonant full gains w=2": res,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    n = args.repeats

    from omnicert.analyses import linearised, simulation

    rows: list[tuple[str, str, float, float, str]] = []
    specs = cases()
    linearised.decay_rate(specs["paper circle w=0.5"])  # warm scipy
    linearised.analyse(specs["paper circle w=0.5"])  # warm python-control
    rates: dict[str, float] = {}
    for name, spec in specs.items():
        lo, med, rate = timed(lambda s=spec: linearised.decay_rate(s), n)
        rates[name] = rate
        rows.append(("linearised.decay_rate", name, lo, med, f"α = {rate:.6g} 1/s"))
        lo, med, res = timed(lambda s=spec: linearised.analyse(s), n)
        rows.append(
            (
                "linearised.analyse",
                name,
                lo,
                med,
                f"{res.record.method}, err {res.record.error_estimate:.1e}",
            )
        )
    for name in ("paper circle w=0.5", "circle w=5", "lemniscate 0.8, w=0.7"):
        spec = specs[name]
        ctx = {"linearised_decay_rate": rates[name]}
        lo, med, res = timed(lambda s=spec, c=ctx: simulation.analyse(s, c), max(1, n // 2))
        cmp = res.record.comparison
        rows.append(
            (
                "simulation.analyse",
                name,
                lo,
                med,
                f"T = {res.record.horizon:.4g} s, CT runs {cmp.evaluations if cmp else None}",
            )
        )
        from omnicert.core.controller import PassivityLaw

        law = PassivityLaw.from_gains(spec.robot, spec.gains)
        q0 = [float(x) for x in spec.initial_state.pose]
        v0 = [float(x) for x in spec.initial_state.velocity]
        T = res.record.horizon
        lo, med, run = timed(
            lambda s=spec, l=law, q=q0, v=v0, T=T: simulation.simulate(
                s.robot, s.trajectory, l, q, v, T
            ),
            n,
        )
        rows.append(("simulation.simulate (29 only)", name, lo, med, f"{run.t.size} steps"))

    cold_rate = cold(
        "import time; t = time.perf_counter()\n"
        "from omnicert.input.load import load_spec\n"
        "from omnicert.analyses.linearised import decay_rate\n"
        f"decay_rate(load_spec({str(EXAMPLE)!r}))\n"
        "print(time.perf_counter() - t)"
    )
    cold_analyse = cold(
        "import time; t = time.perf_counter()\n"
        "from omnicert.input.load import load_spec\n"
        "from omnicert.analyses.linearised import analyse\n"
        f"analyse(load_spec({str(EXAMPLE)!r}))\n"
        "print(time.perf_counter() - t)"
    )
    rows.append(("cold decay_rate (imports)", "paper circle w=0.5", cold_rate, cold_rate, ""))
    rows.append(
        ("cold analyse (imports control)", "paper circle w=0.5", cold_analyse, cold_analyse, "")
    )

    w1 = max(len(r[0]) for r in rows)
    w2 = max(len(r[1]) for r in rows)
    print(f"{'function':<{w1}}  {'case':<{w2}}  {'min [s]':>9}  {'median [s]':>10}  notes")
    for fn, case, lo, med, note in rows:
        print(f"{fn:<{w1}}  {case:<{w2}}  {lo:9.4f}  {med:10.4f}  {note}")


if __name__ == "__main__":
    main()
