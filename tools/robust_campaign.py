"""Soundness campaign of the robust analysis: random plant boxes against simulated robots.

A wrong "certified" is the worst bug this project can have.  For each of ``--boxes`` seeded
random cases (docs/methods/robust.md) the robust analysis is run, and independently of it the
box's robots are simulated: its corners and ``--robots`` uniform draws (another generator than
the analysis' cross-check), by the exact mismatch error dynamics from the declared initial
state (zero without one) over a horizon that lets the slowest mode fall by 10⁻¹², the steady
state read on the last period, and their linearised Floquet rates screened.  The rules:

1. a certified position bound is at least every simulated steady-state ‖(e11, e12)‖ of the box,
   and a certified heading bound at least every |e13|, up to the simulation's own accuracy:
   10⁻⁶ relative (its RK4 steady state is within 2·10⁻⁸ of the hand solution on the payload
   circle, tests/analyses/test_robust.py) and 10⁻⁹ m or rad absolute (w is evaluated in floats,
   whose cancellation leaves ~10⁻¹³ m where the true forcing is 0, e.g. a wheel-inertia box on a
   circle); every comparison is also written raw;
2. a box with a robot whose linearisation is unstable (or whose simulation diverges) is refuted
   or not certified.

The draws: two thirds decoupled boxes (Table 1-like gains scaled at random, a circle or a Table 1
lemniscate at a random speed, one to three of mass, yaw inertia, wheel inertia, wheel radius
with random widths up to ±40 %, an initial state or none), and one third *resonance boxes*:
the full symmetric gains of tests/analyses/test_robust.py on a constant-heading circle, whose
linearisation has a parametric-resonance band in the wheel inertia; the box is cut so that its
corners are stable and a robot inside it is not (found on a grid of 61 inertias by the Floquet
screen and confirmed at full tolerance), so every such box must be refuted or left not certified.

Usage::

    python tools/robust_campaign.py [--boxes 30] [--robots 40] [--seed 25] [--out FILE]

Writes one JSON line per box (``--out``, default stdout) and exits 1 when a rule is broken.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from omnicert.analyses import robust
from omnicert.analyses.linearised import floquet
from omnicert.analyses.robust.crosscheck import _horizon, floquet_screen, simulate_mismatch
from omnicert.core.plant import effective_parameters
from omnicert.input.load import spec_from_data
from support import make_data

F = Fraction
#: The resonant gains of tests/analyses/test_robust.py (a band in the wheel inertia).
RESONANT = {
    "K1": [[8, 0, F("0.9")], [0, 190, 0], [F("0.9"), 0, 37]],
    "K2": [[F("2.2"), 0, F("1.3")], [0, 34, 0], [F("1.3"), 0, F("1.1")]],
    "R": [[55, 0, F("9.7")], [0, F("5.6"), 0], [F("9.7"), 0, 2]],
}
#: Robots of the box whose simulated error exceeds this are counted as diverged [SI].
_BLOW_UP = 1e3
#: The simulation's accuracy (rule 1 of the module docstring): relative, absolute [SI].
_SIM_REL, _SIM_ABS = 1e-6, 1e-9


def _decimal(x: float, digits: int = 4) -> F:
    return F(f"{x:.{digits}g}")


def _decoupled_case(rng: np.random.Generator) -> dict[str, Any]:
    scale = [_decimal(float(rng.uniform(0.5, 2.0))) for _ in range(3)]
    gains = {
        "K1": [200 * scale[0]] * 2 + [200 * scale[0]],
        "K2": [200 * scale[1]] * 2 + [100 * scale[1]],
        "R": [200 * scale[2]] * 2 + [30 * scale[2]],
    }
    if rng.random() < 0.5:
        trajectory: dict[str, Any] = {
            "type": "circle",
            "radius": _decimal(float(rng.uniform(0.3, 1.0)), 2),
            "angular_rate": _decimal(float(rng.uniform(0.3, 1.2)), 2),
            "heading": "tangent",
        }
    else:
        trajectory = {
            "type": "lemniscate",
            "size": F("0.8"),
            "angular_rate": _decimal(float(rng.uniform(0.4, 1.0)), 2),
            "heading": "tangent",
        }
    data = make_data(gains=gains, trajectory=trajectory)
    if trajectory["type"] == "lemniscate" or rng.random() < 0.3:
        del data["initial_state"]
    nominal = {
        "mass": F("9.58"),
        "yaw_inertia": F("0.17"),
        "wheel_inertia": F("0.52"),
        "wheel_radius": F("0.03812"),
    }
    names = list(rng.choice(list(nominal), size=int(rng.integers(1, 4)), replace=False))
    plant: dict[str, Any] = {}
    for name in names:
        lo = _decimal(float(nominal[name]) * (1 - rng.uniform(0.0, 0.4)))
        hi = _decimal(float(nominal[name]) * (1 + rng.uniform(0.02, 0.4)))
        plant[name] = [min(lo, nominal[name]), max(hi, nominal[name])]
    data["plant"] = plant
    return data


def _resonant_data(w: F, plant: dict[str, Any] | None = None) -> dict[str, Any]:
    data = make_data(
        gains=RESONANT,
        trajectory={"type": "circle", "radius": F(1), "angular_rate": w, "heading": F(0)},
        initial_state={"pose": [F(1), F("0.05"), F("0.02")], "velocity": [F(0), w, F(0)]},
    )
    if plant is not None:
        data["plant"] = plant
    return data


def _resonance_case(rng: np.random.Generator) -> dict[str, Any] | None:
    """A box of wheel inertias with stable corners around an unstable one, or None."""
    w = _decimal(float(rng.uniform(1.2, 2.6)), 2)
    probe = spec_from_data(_resonant_data(w, {"wheel_inertia": [F("0.1"), F("2")]}))
    assert probe.plant is not None
    grid = [F("0.1") + F(19, 600) * j for j in range(61)]
    robots = [probe.plant.robot({"wheel_inertia": x}) for x in grid]
    rates = floquet_screen(probe, robots)
    if rates is None:
        return None
    unstable = [j for j, r in enumerate(rates) if r < -1e-3]
    stable = [j for j, r in enumerate(rates) if r > 1e-3]
    if not unstable:
        return None
    mid = unstable[len(unstable) // 2]
    below = [j for j in stable if j < mid and grid[j] <= F("0.52")]
    above = [j for j in stable if j > mid and grid[j] >= F("0.52")]
    if not below or not above:
        return None
    lo, hi = grid[below[-1]], grid[above[0]]
    # Confirm the unstable robot at full tolerance (the screen is RK4 on a fixed step).
    eff = effective_parameters(robots[mid], probe.robot).robot(probe.robot)
    if floquet(eff, probe.gains, probe.trajectory).decay_rate >= 0:
        return None
    data = _resonant_data(w, {"wheel_inertia": [lo, hi]})
    data["_unstable_inside"] = float(grid[mid])
    return data


def _truth(spec: Any, robots: int, seed: int) -> dict[str, Any]:
    box = spec.plant
    draws = box.corners() + box.samples(robots, seed)
    rates = floquet_screen(spec, draws)
    min_rate = None if rates is None else float(np.min(rates))
    horizon, window = _horizon(spec, min_rate if min_rate and min_rate > 0 else None)
    times, errors = simulate_mismatch(spec, draws, horizon, spec.initial_error())
    finite = np.all(np.isfinite(errors), axis=(0, 2))
    big = np.nanmax(np.abs(errors), axis=(0, 2)) > _BLOW_UP
    tail = times >= times[-1] - window
    pos = np.linalg.norm(errors[tail][:, :, :2], axis=2).max(axis=0)
    head = np.abs(errors[tail][:, :, 2]).max(axis=0)
    return {
        "robots": len(draws),
        "min_floquet_rate": min_rate,
        "diverged": bool(np.any(~finite | big)),
        "worst_position": float(np.nanmax(pos)),
        "worst_heading": float(np.nanmax(head)),
        "horizon": horizon,
    }


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--boxes", type=int, default=30)
    parser.add_argument("--robots", type=int, default=40)
    parser.add_argument("--seed", type=int, default=25)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    out = args.out.open("w") if args.out else sys.stdout
    broken = 0
    made = 0
    while made < args.boxes:
        resonance = made % 3 == 2
        data = _resonance_case(rng) if resonance else _decoupled_case(rng)
        if data is None:
            continue
        inside = data.pop("_unstable_inside", None)
        spec = spec_from_data(data)
        t0 = time.perf_counter()
        try:
            result = robust.analyse(spec)
        except Exception as exc:  # an analysis error is a failed box, never a certified one
            print(
                json.dumps({"box": made, "failed": repr(exc), "case": data}, default=str), file=out
            )
            made += 1
            continue
        seconds = time.perf_counter() - t0
        truth = _truth(spec, args.robots, args.seed + 1000 + made)
        ub = result.record["ultimate_bound"] or {}
        status = result.status.value
        violations = []
        unstable = (
            inside is not None
            or truth["diverged"]
            or (truth["min_floquet_rate"] is not None and truth["min_floquet_rate"] < -1e-3)
        )
        if status == "certified":
            if unstable:
                violations.append("certified with an unstable or diverging robot")
            for key, sim in (
                ("position_error", "worst_position"),
                ("heading_error", "worst_heading"),
            ):
                if ub[key] < truth[sim] * (1 - _SIM_REL) - _SIM_ABS:
                    violations.append(f"{key} below a simulated error")
        broken += bool(violations)
        line = {
            "box": made,
            "kind": "resonance" if resonance else "decoupled",
            "trajectory": data["trajectory"]["type"],
            "plant": {k: [str(x) for x in v] for k, v in data["plant"].items()},
            "status": status,
            "reason": result.reason[:200],
            "position_bound": ub.get("position_error"),
            "heading_bound": ub.get("heading_error"),
            "position_method": ub.get("position_method"),
            "unstable_inside": inside,
            "truth": truth,
            "ratio": None
            if not ub.get("position_error") or not truth["worst_position"]
            else ub["position_error"] / truth["worst_position"],
            "tube": result.record.get("tube"),
            "case": data,
            "analysis_seconds": round(seconds, 2),
            "raw_below": status == "certified"
            and (
                ub["position_error"] < truth["worst_position"]
                or ub["heading_error"] < truth["worst_heading"]
            ),
            "violations": violations,
        }
        print(json.dumps(line, default=str), file=out, flush=True)
        made += 1
    print(f"{made} boxes, {broken} broken", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
