"""Benchmark of `omnicert tune` on the three cases of docs/howto/tune.md#results (long: minutes).

For each case: the tuned certified objective (CMA-ES, then the full check from disk), the
start's (Table 1 gains) objective from the full check, a random-search baseline with the same
budget and the same search scoring, `omnicert check` and `omnicert verify` of the tuned file,
and the wall time.  For the decay-rate case also the upper bound: the same optimiser on the
true (linearised) rate, which no certificate can beat.

    python bench/bench_tune.py                 # all cases
    python bench/bench_tune.py --case circle   # one case
    python bench/bench_tune.py --json out.json # also write the numbers

Wall time is measured and printed, never used to decide anything.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
import time
from pathlib import Path
from typing import Any

ROBOT = """robot:
  mass: 9.58              # M_p [kg]
  yaw_inertia: 0.17       # I_p [kg m^2]
  wheel_inertia: 0.52     # I_phi [kg m^2]
  wheel_radius: 0.03812   # r [m]
  wheel_distance: 0.1877  # L [m]
"""
TABLE1 = """gains:                    # Table 1
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R:  [200, 200, 30]
"""

CASES: dict[str, dict[str, Any]] = {
    "circle": {
        "objective": "speed_margin",
        "budget": 40,
        "yaml": "# The paper's circle with a 10 N m wheel-torque limit and a required rate.\n"
        "name: circle-torque\n"
        + ROBOT
        + TABLE1
        + """trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
  heading: tangent
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
limits:
  wheel_torque: 10        # [N m]
requirements:
  min_decay_rate: 0.1     # [1/s]
""",
    },
    "lemniscate": {
        # The full check's speed margin is capped (×100, periodic P(t)) at Table 1 already, so
        # the objective here is the decay rate; search steps score the common P only.
        "objective": "decay_rate",
        "budget": 20,
        "yaml": "# Table 1 gains on the Gerono lemniscate (size 0.8 m, 0.7 rad/s, tangent).\n"
        "name: lemniscate-table1\n"
        + ROBOT
        + TABLE1
        + """trajectory:
  type: lemniscate
  size: 0.8
  angular_rate: 0.7
  heading: tangent
""",
    },
    "light": {
        "objective": "decay_rate",
        "budget": 60,
        "upper_bound": True,
        "yaml": """# A light robot on a circle at 1 rad/s.
name: light-circle
robot:
  mass: 2.5
  yaw_inertia: 0.03
  wheel_inertia: 0.05
  wheel_radius: 0.03
  wheel_distance: 0.12
"""
        + TABLE1
        + """trajectory:
  type: circle
  radius: 0.5
  angular_rate: 1.0
  heading: tangent
""",
    },
}


def _quiet_main(argv: list[str]) -> tuple[int, str]:
    from omnicert.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = main(argv)
    return code, out.getvalue()


def _baseline(path: Path, objective: str, budget: int, seed: int, true: bool) -> dict[str, Any]:
    """Random search (or CMA-ES on the true rate) with tune's own space and scoring."""
    from omnicert.input.load import load_spec, read_document, spec_from_data
    from omnicert.tune.objective import Objective, choose_scoring, score_spec, true_rate
    from omnicert.tune.run import _gains_data, _gains_text_of
    from omnicert.tune.search import Method, gains_text, run_search
    from omnicert.tune.space import GainSpace, Structure, read_bounds

    spec = load_spec(path)
    data, _pos, file, _raw = read_document(path)
    space = GainSpace(Structure.DIAGONAL, read_bounds(None))
    scoring = choose_scoring(spec)

    def score(gains: Any) -> tuple[float, float | None, bool, str | None, float]:
        d = dict(data)
        d["gains"] = _gains_data(gains_text(gains))
        s = spec_from_data(d, file=file, base_dir=path.parent)
        t = time.perf_counter()
        if true:
            rate = true_rate(s)
            return rate, rate, True, "linearised", time.perf_counter() - t
        sc, _ = score_spec(s, Objective(objective), scoring)
        return sc.score, sc.value, sc.certified, sc.source, time.perf_counter() - t

    t0 = time.perf_counter()
    method = Method.CMA if true else Method.RANDOM
    x0 = space.from_gains(_gains_text_of(spec))
    outcome = run_search(method, space, x0, budget, seed, score)
    best = outcome.best()
    return {
        "best": None if best is None else best.value,
        "evaluations": len(outcome.history),
        "seconds": time.perf_counter() - t0,
    }


def run_case(name: str, seed: int, budget: int | None) -> dict[str, Any]:
    from omnicert.tune import Objective, TuneOptions, tune

    case = CASES[name]
    n = budget or case["budget"]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gains.yaml"
        path.write_text(case["yaml"], "utf-8")
        out = Path(tmp) / "tuned"
        t0 = time.perf_counter()
        outcome = tune(
            TuneOptions(
                str(path),
                str(out),
                Objective(case["objective"]),
                budget=n,
                seed=seed,
                progress=False,
            )
        )
        tune_seconds = time.perf_counter() - t0
        journal = json.loads((out / "tune.json").read_text("utf-8"))
        search_best = max(
            (e["value"] for e in journal["history"] if e["certified"] and e["value"] is not None),
            default=None,
        )
        row: dict[str, Any] = {
            "case": name,
            "objective": case["objective"],
            "budget": n,
            "scoring": journal["settings"]["scoring"],
            "exit_code": outcome.exit_code,
            "start": outcome.start_value,
            "tuned": outcome.claimed,
            "tuned_search": search_best,
            "tune_seconds": round(tune_seconds, 1),
            "tuned_gains": (journal.get("tuned") or {}).get("gains"),
        }
        if outcome.claimed is not None:
            code, text = _quiet_main(["check", str(out / "gains.yaml"), "--format", "json"])
            doc = json.loads(text)
            from omnicert.tune.output import summary

            s = summary(doc)
            row["check_exit"] = code
            row["check_value"] = (
                s["speed_margin"] if case["objective"] == "speed_margin" else s["certified_rate"]
            )
            row["verify_exit"], _ = _quiet_main(
                ["verify", str(out / "certificate.json"), "--spec", str(out / "gains.yaml")]
            )
        rnd = _baseline(path, case["objective"], n, seed, true=False)
        row["random"] = rnd["best"]
        row["random_seconds"] = round(rnd["seconds"], 1)
        if case.get("upper_bound"):
            ub = _baseline(path, case["objective"], n, seed, true=True)
            row["true_best"] = ub["best"]
            row["true_seconds"] = round(ub["seconds"], 1)
            if ub["best"] and outcome.claimed is not None:
                row["fraction_of_true"] = outcome.claimed / ub["best"]
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--case", choices=sorted(CASES), action="append")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=int, default=None)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    for name in args.case or list(CASES):
        row = run_case(name, args.seed, args.budget)
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "tuned_gains"}), flush=True)
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=1), "utf-8")
    print(
        "| case | objective | budget | Table 1 | random | tuned (full check) | check | verify "
        "| tune time [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:

        def f(x: Any) -> str:
            return "–" if x is None else f"{x:.4g}"

        print(
            f"| {r['case']} | {r['objective']} | {r['budget']} | {f(r['start'])} | "
            f"{f(r['random'])} | {f(r['tuned'])} | {r.get('check_exit')} | "
            f"{r.get('verify_exit')} | {r['tune_seconds']} |"
        )


if __name__ == "__main__":
    main()
