"""Robust analysis (issues 14, 25): timings and the certified-vs-simulated table of the two cases.

Run: python bench/bench_robust.py [--samples 50] [--limits]

For each case: the time of the nominal ``check`` and of the same check with the ``plant:``
section (the robust analysis' own time beside it, wall and CPU), the certified steady-state
bounds and the proof each rests on (docs/methods/robust.md#tube), both proofs' own bounds
(the invariant ellipsoids and the tube around the forced response, with the tube's radius and
the forced response at the box's centre), the worst steady-state error simulated over the box's
corners plus N seeded samples (default 50, against the check's 8), their ratio, and the time
``verify`` takes to re-prove the robust section of the certificate file.

``--limits`` adds what limits the lemniscate's bound (docs/methods/robust.md): the peak-to-peak
floor of any peak-bounded-disturbance method (the L1 norm of the planar channel's impulse
response times δ_xy), and the cascade's planar bound with heading sets 2, 5 and 20 times tighter
than the proved one (not proofs: sensitivities).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import replace
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
from scipy.linalg import expm

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from omnicert.analyses import robust
from omnicert.analyses.robust import search
from omnicert.certificate.robust import robust_document, verify_robust_section
from omnicert.input.load import spec_from_data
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
    parser.add_argument("--limits", action="store_true")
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
        rec = rob.record
        assert isinstance(rec, robust.RobustRecord)
        tube = rec.tube
        assert spec.plant is not None
        c0 = time.process_time()
        robust.analyse(spec)
        cpu = time.process_time() - c0
        t0 = time.perf_counter()
        cc = robust.cross_check(spec, spec.plant, samples=args.samples)
        t_cc = time.perf_counter() - t0
        bound = rec.position_bound
        ratio = bound / cc.worst_position_error if bound and cc.worst_position_error else None
        print(f"== {name}")
        print(f"  verdict                      {result.verdict.kind.value} ({rob.status.value})")
        print(f"  nominal check                {t_nominal:.2f} s")
        print(
            f"  check with plant:            {t_robust_check:.2f} s "
            f"(+{t_robust_check - t_nominal:.2f} s; robust analysis {rob.seconds:.2f} s wall, "
            f"{cpu:.2f} s CPU)"
        )
        print(f"  robust rate                  {rec.robust_rate}")
        if bound is not None:
            print(f"  certified ‖e1,xy‖∞           {1e3 * bound:.6g} mm ({rec.position_method})")
            print(
                f"  certified |e13|∞             {rec.heading_error_deg:.4g} deg "
                f"({rec.heading_method})"
            )
        if rec.ellipsoid_position is not None and rec.ellipsoid_heading is not None:
            print(
                f"  invariant ellipsoids         {1e3 * rec.ellipsoid_position:.4g} mm, "
                f"{math.degrees(rec.ellipsoid_heading):.4g} deg"
            )
        if tube is not None and tube.certified:
            print(
                f"  tube                         {tube.position_error_mm:.6g} mm, "
                f"{tube.heading_error_deg:.4g} deg (radius {tube.radius_mm:.3g} mm, "
                f"centre response {tube.centre_response_mm:.4g} mm, defect ≤ "
                f"{tube.max_force_defect:.3g} N, {tube.seconds:.2f} s)"
            )
        else:
            print(f"  tube                         not certified: {tube and tube.reason}")
        print(
            f"  simulated worst ‖e1,xy‖      {1e3 * cc.worst_position_error:.6g} mm over "
            f"{cc.robots} robots ({t_cc:.2f} s; worst {cc.worst_robot})"
        )
        print(f"  simulated worst |e13|        {math.degrees(cc.worst_heading_error):.4g} deg")
        print(f"  ratio certified/simulated    {ratio:.7g}" if ratio else "  ratio  n/a")
        print(f"  min Floquet rate             {cc.min_floquet_rate:.6g} 1/s")
        proofs = rob.data
        if proofs.certificate is not None and proofs.facts is not None:
            section = {"robust": robust_document(spec, proofs.certificate, proofs.facts)}
            t0 = time.perf_counter()
            verify_robust_section(spec, section)
            print(f"  verify of the robust section {time.perf_counter() - t0:.2f} s")
        if args.limits and spec.trajectory.period is not None:
            limits(spec)


def limits(spec: Any) -> None:
    """What limits the bound: the peak-to-peak floor and the heading set's share."""
    assert spec.plant is not None
    problem = robust.problem_of(spec, spec.plant)
    delta = robust.disturbance_bounds(spec, problem.thetas)
    d1 = float(spec.robot.d1)
    k = 1 + float(spec.gains.K1[0][0])
    c = float(spec.gains.R[0][0] + spec.gains.K2[0][0])
    # L1 norm of the impulse response of d1 ë + c ė + k e = d1 d (x channel) [s²].
    A = np.array([[0.0, 1.0], [-k / d1, -c / d1]])
    dt, horizon = 1e-3, 40.0 * d1 / c
    step = expm(A * dt)
    x, l1 = np.array([0.0, 1.0]), 0.0
    for _ in range(int(horizon / dt)):
        l1 += abs(x[0]) * dt
        x = step @ x
    print(
        f"  L1 gain of the planar channel {l1:.4g} s²: "
        f"floor L1·δ_xy = {1e3 * l1 * float(delta[0]):.4g} mm"
    )
    if not robust.heading_decoupled(spec) or delta[1] == 0:
        return
    heading = search.heading_stage(problem, delta[1])
    rate = robust.robust_rate(problem)
    if heading is None or isinstance(rate, str):
        return
    alpha = float(rate[0].alpha / 2)
    for shrink in (1, 2, 5, 20):
        s = Fraction(1, shrink)
        hs = replace(heading, level=heading.level * s * s, e23=heading.e23 * s, e13=heading.e13 * s)
        best = None
        for fa in search._CASCADE_RATES:
            res = search._stage2_cascade(problem, delta, fa * alpha, hs, max(delta))
            if not isinstance(res, str):
                pos = float(max(delta)) * math.sqrt(float(res[2]))
                best = pos if best is None else min(best, pos)
        where = "proved" if shrink == 1 else f"{shrink}x tighter, not proved"
        shown = "none" if best is None else f"{1e3 * best:.4g} mm"
        print(f"  heading set {where}: b2 = {float(hs.e23):.4g} rad/s, planar bound {shown}")


if __name__ == "__main__":
    main()
