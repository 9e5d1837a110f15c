"""Random cases against the rules a sound verdict must keep (a wrong "certified" is the worst bug).

Draws random robots, gains (diagonal, anisotropic, full symmetric), references (circles at
either heading, lines, lemniscates), initial states, torque limits and requirements, runs the
full ``check`` of each and asserts what no sound certificate can violate, from facts the
certificate does not produce (docs/verdicts.md, docs/methods/floquet.md):

1. a certified common-P or periodic local rate is not above the true linearised (Floquet)
   rate, beyond its stated error (Floquet–Lyapunov: no quadratic V decays faster than the
   slowest mode); the corrected closed form's rate likewise;
2. a case certified overall is not refuted: neither the linearised check nor the simulation
   says ``refutes``, and the verdict is not ``refuted``;
3. no internal error (exit code 4) and no exception.

Any violation is written to ``--out`` as a gains file (JSON, which is YAML 1.2), to replay with
``omnicert check``, and its reasons beside it (``.txt``).  The exit code is 1 when a violation
was found.  Each case runs the whole check (periodic 6-D cases take up to about 30 s), so a
run of the default 40 cases takes several minutes on 2 cores; the draw depends on ``--seed``
alone.

Usage::

    python tools/fuzz_soundness.py [--cases N] [--seed S] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

#: Slack on rate comparisons [1/s]: the dyadic rounding of certified rates is far below it.
RATE_SLACK = 1e-9


def _dec(x: float, digits: int = 4) -> Fraction:
    """``x`` rounded to a short decimal, exactly (what a user would type)."""
    return Fraction(f"{x:.{digits}g}")


def _gain(rng: random.Random, shape: str) -> list[Any]:
    if shape == "diagonal":
        v = _dec(rng.uniform(5, 300))
        return [v, v, _dec(rng.uniform(2, 200))]
    if shape == "anisotropic":
        return [_dec(rng.uniform(5, 300)) for _ in range(3)]
    # Full symmetric positive definite: B Bᵀ + c I with short decimal entries.
    b = [[rng.uniform(-8, 8) for _ in range(3)] for _ in range(3)]
    c = rng.uniform(5, 80)
    m = [
        [sum(b[i][k] * b[j][k] for k in range(3)) + (c if i == j else 0.0) for j in range(3)]
        for i in range(3)
    ]
    rows = [[_dec(m[i][j], 5) for j in range(3)] for i in range(3)]
    for i in range(3):
        for j in range(i):
            rows[i][j] = rows[j][i]
    return rows


def _trajectory(rng: random.Random) -> dict[str, Any]:
    kind = rng.choice(("circle", "circle", "line", "lemniscate"))
    if kind == "circle":
        rate = _dec(rng.choice((1, -1)) * rng.uniform(0.05, 4.0))
        heading: Any = "tangent" if rng.random() < 0.6 else _dec(rng.uniform(-3, 3))
        return {
            "type": "circle",
            "radius": _dec(rng.uniform(0.05, 2.0)),
            "center": [Fraction(0), Fraction(0)],
            "angular_rate": rate,
            "heading": heading,
        }
    if kind == "line":
        return {
            "type": "line",
            "start": [Fraction(0), Fraction(0)],
            "velocity": [_dec(rng.uniform(-1, 1)), _dec(rng.uniform(-1, 1))],
            "heading": _dec(rng.uniform(-3, 3)),
        }
    return {
        "type": "lemniscate",
        "size": _dec(rng.uniform(0.2, 2.0)),
        "angular_rate": _dec(rng.uniform(0.05, 1.0)),
        "heading": "tangent" if rng.random() < 0.7 else _dec(rng.uniform(-3, 3)),
    }


def draw(rng: random.Random, index: int) -> dict[str, Any]:
    """One random case as the data of a gains file (exact decimals)."""
    shape = rng.choice(("diagonal", "anisotropic", "full"))
    data: dict[str, Any] = {
        "name": f"fuzz-{index}",
        "robot": {
            "mass": _dec(rng.uniform(3, 25)),
            "yaw_inertia": _dec(rng.uniform(0.03, 0.6)),
            "wheel_inertia": _dec(rng.uniform(0.05, 1.0)),
            "wheel_radius": _dec(rng.uniform(0.02, 0.08)),
            "wheel_distance": _dec(rng.uniform(0.1, 0.35)),
            "wheel_angle_deg": Fraction(30),
        },
        "gains": {key: _gain(rng, shape) for key in ("K1", "K2", "R")},
        "trajectory": _trajectory(rng),
    }
    if rng.random() < 0.5:
        data["initial_state"] = {
            "pose": [_dec(rng.uniform(-0.05, 0.05)) for _ in range(2)]
            + [_dec(rng.uniform(-0.1, 0.1))],
            "velocity": [Fraction(0), Fraction(0), Fraction(0)],
        }
    if rng.random() < 0.3:
        data["limits"] = {"wheel_torque": _dec(rng.uniform(2, 60))}
    if rng.random() < 0.3:
        data["requirements"] = {"min_decay_rate": _dec(rng.uniform(0, 0.3))}
    return data


def violations(doc: dict[str, Any]) -> list[str]:
    """What the check's JSON says that no sound result may say (the module docstring)."""
    out: list[str] = []
    a = doc["analyses"]
    lin = a.get("linearised", {})
    truth = lin.get("decay_rate")
    err = lin.get("error_estimate") or 0.0
    if doc["exit_code"] == 4:
        out.append(f"internal error: {doc.get('reasons')}")
    if truth is not None and math.isfinite(truth):
        # The LMI reports a local rate only once it is proved, whatever its status; the closed
        # form's rate counts when it says it was verified exactly.
        proved = [
            ("lmi", key, a.get("lmi", {}).get(key))
            for key in ("local_decay_rate", "common_local_decay_rate", "periodic_local_decay_rate")
        ]
        corrected = a.get("closed_form_corrected", {})
        if corrected.get("verified") == "exact":
            proved.append(("closed_form_corrected", "decay_rate", corrected.get("decay_rate")))
        for name, key, rate in proved:
            if rate is not None and rate > truth + err + RATE_SLACK:
                out.append(f"{name}.{key} = {rate:.9g} above the linearised {truth:.9g}")
    if doc["verdict"] == "certified":
        for name in ("linearised", "simulation"):
            if a.get(name, {}).get("status") == "refutes":
                out.append(f"certified, but {name} refutes: {a[name].get('reason')}")
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, Fraction):
        return float(value) if value.denominator != 1 else int(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("fuzz-violations"))
    args = parser.parse_args(argv)

    from omnicert.errors import InputError
    from omnicert.load import spec_from_data
    from omnicert.pipeline import Plan, check

    rng = random.Random(args.seed)
    found = 0
    counts: dict[str, int] = {}
    for index in range(args.cases):
        data = draw(rng, index)
        t0 = time.perf_counter()
        try:
            spec = spec_from_data(json.loads(json.dumps(_jsonable(data))))
        except InputError as exc:  # a draw outside the input rules (rare): not a case
            print(f"{index:4d} skipped: {exc}")
            continue
        try:
            doc = check(spec, plan=Plan.FULL).to_json()
            problems = violations(doc)
        except Exception as exc:  # any exception is a finding
            doc = {"verdict": "exception"}
            problems = [f"exception: {type(exc).__name__}: {exc}"]
        counts[doc["verdict"]] = counts.get(doc["verdict"], 0) + 1
        lmi = doc.get("analyses", {}).get("lmi", {})
        lin = doc.get("analyses", {}).get("linearised", {})
        print(
            f"{index:4d} {doc['verdict']:>14s} lmi {lmi.get('method')!s:>8s} "
            f"local {lmi.get('local_decay_rate')!s:.8s} linearised {lin.get('decay_rate')!s:.8s} "
            f"{time.perf_counter() - t0:5.1f} s" + ("  VIOLATION" if problems else "")
        )
        if problems:
            found += 1
            args.out.mkdir(parents=True, exist_ok=True)
            stem = args.out / f"case-{args.seed}-{index}"
            stem.with_suffix(".yaml").write_text(json.dumps(_jsonable(data), indent=2) + "\n")
            stem.with_suffix(".txt").write_text("\n".join(problems) + "\n")
            for p in problems:
                print(f"      {p}")
    print(f"{args.cases} cases (seed {args.seed}): {counts}; {found} with a violation")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
