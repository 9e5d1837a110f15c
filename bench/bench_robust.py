"""Robust analysis (issue 14): timings and the certified-vs-simulated table of the two cases.

Run: python bench/bench_robust.py [--samples 50]

For each case: the time of the nominal ``check`` and of the same check with the ``plant:``
section (the robust analysis' own time beside it), the certified steady-state bounds, the worst
steady-state error simulated over the box's corners plus N seeded samples, and their ratio.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from fractions import Fraction
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from omnicert.analyses import robust
from omnicert.load import spec_from_data
from omnicert.pipeline import check
from support import DROP, make_data

F = Fraction
CASES = {
    "paper circle, mass [9.58, 14.58]": (make_data(), {"mass": [F("9.58"), F("14.58")]}),
    "lemniscate, wheel_inertia ±15 %": (
        make_data(
            trajectory={
                "type": "lemniscate",
                "size": F("0.8"),
                "angular_rate": F("0.7"),
                "heading": "tangent",
            },
            initial_state=DROP,
        ),
        {"wheel_inertia": {"rel": F("0.15")}},
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=50)
    args = parser.parse_args()
    for name, (data, plant) in CASES.items():
        nominal = spec_from_data(data)
        t0 = time.perf_counter()
        check(nominal)
        t_nominal = time.perf_counter() - t0
        spec = spec_from_data({**data, "plant": plant})
        t0 = time.perf_counter()
        result = check(spec)
        t_robust_check = time.perf_counter() - t0
        rob = result.analysis("robust")
        assert rob is not None
        ub = rob.record["ultimate_bound"]
        assert spec.plant is not None
        t0 = time.perf_counter()
        cc = robust.cross_check(spec, spec.plant, samples=args.samples)
        t_cc = time.perf_counter() - t0
        bound = ub["position_error"]
        ratio = bound / cc.worst_position_error if bound and cc.worst_position_error else None
        print(f"== {name}")
        print(f"  verdict                      {result.verdict.kind.value} ({rob.status.value})")
        print(f"  nominal check                {t_nominal:.2f} s")
        print(
            f"  check with plant:            {t_robust_check:.2f} s "
            f"(+{t_robust_check - t_nominal:.2f} s; robust analysis {rob.seconds:.2f} s)"
        )
        print(f"  robust rate                  {rob.record['robust_stability']['decay_rate']}")
        if bound is not None:
            print(f"  certified ‖e1,xy‖∞           {1e3 * bound:.4g} mm")
            print(f"  certified |e13|∞             {ub['heading_error_deg']:.4g} deg")
        print(
            f"  simulated worst ‖e1,xy‖      {1e3 * cc.worst_position_error:.4g} mm over "
            f"{cc.robots} robots ({t_cc:.2f} s; worst {cc.worst_robot})"
        )
        print(f"  simulated worst |e13|        {math.degrees(cc.worst_heading_error):.4g} deg")
        print(f"  ratio certified/simulated    {ratio:.3g}" if ratio else "  ratio  n/a")
        print(f"  min Floquet rate             {cc.min_floquet_rate:.6g} 1/s")


if __name__ == "__main__":
    main()
