"""A tightness corpus: random robots, gains and references, with truth the certifier never made.

Issue 24 (docs/methods/common-lmi.md, docs/methods/periodic.md).  Each case is a gains file of
a random robot (light: mass 2–4 kg and wheel inertia 0.001–0.002 kg m², so a = 3I_φ/(2r²) and
D are small and A(s) has entries of about 10³; or heavy, the ranges of
``tools/fuzz_soundness.py``), diagonal, anisotropic or full symmetric gains, and a circle
(tangent or constant heading), a line or a Gerono lemniscate.  No initial state is declared,
so the ``lmi`` record's ``decay_rate`` is its local rate on its own region
(docs/methods/common-lmi.md#rate-and-region).

The truth of each case comes from pieces that are not the certifier's code:

- circles and lines: the best **common-P rate** of a plain cvxpy problem written here, over
  the frozen matrices A(s) = [[0, I], [−D⁻¹(I + K1), −D⁻¹(R + K2 − aG(s))]]
  (docs/methods/floquet.md#what, rebuilt here from the robot's numbers) at 48 reference
  velocities sampled on the velocity circle (a line has one): the largest α with a P ⪰ I and
  A(s)ᵀP + PA(s) + 2αP ⪯ 0 at every sample, by bisection.  The samples are a polygon inside
  the convex hull of the velocities, so this is an upper bound of the common-P rate of the
  whole set (by at most about (π/48)² relatively);
- lemniscates, and circles where no common P exists: the **Floquet rate**, the ``linearised``
  analysis' integration of the monodromy (docs/methods/floquet.md), which no quadratic
  certificate can beat.

``python bench/tightness.py --cases 100 --seed 24`` runs the full ``omnicert check`` of every
case in a subprocess (CPU seconds of the subprocess, so a loaded machine measures the same
work as an idle one) and prints the distribution of certified/truth (min, 5th percentile,
median) per class and the time per check.  ``--write DIR`` only writes the gains files and a
``truth.json``.  The draws depend on ``--seed`` alone.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import fuzz_soundness  # noqa: E402  (the same random draws as the soundness campaign)

#: Reference velocities sampled on a circle for the common-P truth.
CIRCLE_SAMPLES = 48
#: Bisection steps of the truth's rate (relative resolution 2⁻¹⁴ of the bracket).
TRUTH_STEPS = 14


def _dec(x: float, digits: int = 4) -> float:
    return float(f"{x:.{digits}g}")


def _floats(value: Any) -> Any:
    """Exact decimals as floats (the YAML this corpus writes)."""
    if isinstance(value, list):
        return [_floats(v) for v in value]
    return float(value)


def _gain(rng: random.Random, shape: str) -> list[Any]:
    """The soundness campaign's gain draw (tools/fuzz_soundness.py), as floats."""
    return _floats(fuzz_soundness.gain(rng, shape))


def _robot(rng: random.Random, light: bool) -> dict[str, float]:
    if light:
        return {
            "mass": _dec(rng.uniform(2, 4)),
            "yaw_inertia": _dec(rng.uniform(0.01, 0.05)),
            "wheel_inertia": _dec(rng.uniform(0.001, 0.002)),
            "wheel_radius": _dec(rng.uniform(0.03, 0.05)),
            "wheel_distance": _dec(rng.uniform(0.1, 0.2)),
        }
    return {k: float(v) for k, v in fuzz_soundness.heavy_robot(rng).items()}


def _trajectory(rng: random.Random, kind: str) -> dict[str, Any]:
    if kind == "circle":
        return {
            "type": "circle",
            "radius": _dec(rng.uniform(0.1, 1.5)),
            "angular_rate": _dec(rng.choice((1, -1)) * rng.uniform(0.1, 3.0)),
            "heading": "tangent" if rng.random() < 0.6 else _dec(rng.uniform(-3, 3)),
        }
    if kind == "line":
        return {
            "type": "line",
            "start": [0, 0],
            "velocity": [_dec(rng.uniform(-1, 1)), _dec(rng.uniform(-1, 1))],
            "heading": _dec(rng.uniform(-3, 3)),
        }
    return {
        "type": "lemniscate",
        "size": _dec(rng.uniform(0.2, 1.5)),
        "angular_rate": _dec(rng.uniform(0.1, 0.8)),
        "heading": "tangent" if rng.random() < 0.7 else _dec(rng.uniform(-3, 3)),
    }


def draw(rng: random.Random, index: int) -> dict[str, Any]:
    """One case as the data of a gains file: robot, gains and reference drawn from ``rng``."""
    light = rng.random() < 0.5
    shape = rng.choice(("diagonal", "anisotropic", "full"))
    kind = rng.choice(("circle", "circle", "line", "lemniscate", "lemniscate"))
    return {
        "name": f"tight-{index}-{'light' if light else 'heavy'}-{shape}-{kind}",
        "robot": _robot(rng, light),
        "gains": {key: _gain(rng, shape) for key in ("K1", "K2", "R")},
        "trajectory": _trajectory(rng, kind),
    }


def corpus(seed: int, cases: int) -> list[dict[str, Any]]:
    """The first ``cases`` draws of ``seed``."""
    rng = random.Random(seed)
    return [draw(rng, i) for i in range(cases)]


# ---------------------------------------------------------------------------------------------
# Truth
# ---------------------------------------------------------------------------------------------


def _gain_matrix(g: Any) -> Any:
    import numpy as np

    m = np.array(g, dtype=float)
    return np.diag(m) if m.ndim == 1 else m


def frozen_matrix(doc: dict[str, Any], s: Any) -> Any:
    """A(s) of the linearised error dynamics (docs/methods/floquet.md#what), from the document.

    D = diag(d1, d1, d3) with a = 3I_φ/(2r²), d1 = M + a, d3 = I_p + 3I_φL²/r² (paper eq. 4),
    G(s) = [[0, −s3, −s2], [s3, 0, s1], [0, 0, 0]] (paper Section 3.3).
    """
    import numpy as np

    rb = doc["robot"]
    r, L, iw = rb["wheel_radius"], rb["wheel_distance"], rb["wheel_inertia"]
    a = 3 * iw / (2 * r * r)
    d = np.array([rb["mass"] + a, rb["mass"] + a, rb["yaw_inertia"] + 3 * iw * L * L / (r * r)])
    K1, K2, R = (_gain_matrix(doc["gains"][k]) for k in ("K1", "K2", "R"))
    s1, s2, s3 = s
    G = np.array([[0.0, -s3, -s2], [s3, 0.0, s1], [0.0, 0.0, 0.0]])
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -(np.eye(3) + K1) / d[:, None]
    A[3:, 3:] = -(R + K2 - a * G) / d[:, None]
    return A


def reference_velocities(traj: dict[str, Any]) -> list[tuple[float, float, float]] | None:
    """Samples of the reference velocity x2* = (ẋ*, ẏ*, φ̇*) on circles and lines, else None."""
    if traj["type"] == "line":
        vx, vy = traj["velocity"]
        return [(vx, vy, 0.0)]
    if traj["type"] != "circle":
        return None
    r, w = traj["radius"], traj["angular_rate"]
    yaw = w if traj["heading"] == "tangent" else 0.0
    out = []
    for k in range(CIRCLE_SAMPLES):
        th = 2 * math.pi * k / CIRCLE_SAMPLES
        out.append((-r * w * math.sin(th), r * w * math.cos(th), yaw))
    return out


def common_p_truth(mats: list[Any]) -> float | None:
    """The largest α with P ⪰ I, AᵀP + PA + 2αP ⪯ 0 for every A given (cvxpy), or None.

    Time is rescaled by σ = max ‖A‖ (the condition holds for A/σ at α/σ) so that the solver
    meets data of size 1; a small margin 10⁻⁷ (in the rescaled units, relative to P ⪰ I) keeps
    the bisection from accepting a borderline answer of the solver.
    """
    import cvxpy as cp
    import numpy as np

    sigma = max(float(np.linalg.norm(A, 2)) for A in mats)
    scaled = [A / sigma for A in mats]
    upper = min(-float(np.max(np.linalg.eigvals(A).real)) for A in scaled)
    if upper <= 0:
        return None
    P = cp.Variable((6, 6), symmetric=True)
    alpha = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(6)]
    cons += [A.T @ P + P @ A + 2 * alpha * P << -1e-7 * np.eye(6) for A in scaled]
    prob = cp.Problem(cp.Minimize(cp.trace(P) * 1e-6), cons)

    def feasible(a: float) -> bool:
        alpha.value = a
        try:
            with warnings.catch_warnings():
                # "Solution may be inaccurate": its status is not OPTIMAL, a failed probe.
                warnings.simplefilter("ignore")
                prob.solve(solver=cp.CLARABEL)
        except cp.SolverError:
            return False
        return prob.status == cp.OPTIMAL

    if not feasible(0.0):
        return None
    lo, hi = 0.0, upper
    for _ in range(TRUTH_STEPS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo * sigma


def floquet_truth(doc: dict[str, Any]) -> float | None:
    """The ``linearised`` analysis' true rate of the case (docs/methods/floquet.md)."""
    from omnicert.analyses.linearised import analysis as linearised
    from omnicert.input.load import spec_from_data

    spec = spec_from_data(doc)
    rate = linearised.analyse(spec).record.decay_rate
    return None if rate is None else float(rate)


def truth(doc: dict[str, Any]) -> dict[str, Any]:
    """{"floquet": …, "common_p": … (circles and lines), "truth": the comparison, "kind": …}."""
    floquet = floquet_truth(doc)
    samples = reference_velocities(doc["trajectory"])
    common = None
    if samples is not None:
        common = common_p_truth([frozen_matrix(doc, s) for s in samples])
    # Circles and lines: the common P is the comparison (the certifier's own method); where no
    # common P exists, the periodic method's, the Floquet rate.
    use_common = common is not None and common > 0
    return {
        "floquet": floquet,
        "common_p": common,
        "truth": common if use_common else floquet,
        "kind": "common_p" if use_common else "floquet",
    }


# ---------------------------------------------------------------------------------------------
# Running the checks
# ---------------------------------------------------------------------------------------------


#: Runs ``python -m omnicert ARGS`` and writes its own CPU seconds (user + system) to the file
#: named by the first argument, when the check exits.
_LAUNCH = """
import atexit, resource, runpy, sys
out = sys.argv.pop(1)
def _cpu():
    u = resource.getrusage(resource.RUSAGE_SELF)
    open(out, "w").write(str(u.ru_utime + u.ru_stime))
atexit.register(_cpu)
sys.argv[0] = "omnicert"
runpy.run_module("omnicert", run_name="__main__", alter_sys=True)
"""


def run_check(path: Path, python: str, src: Path) -> dict[str, Any]:
    """The full ``omnicert check`` of one gains file: its lmi record and CPU seconds."""
    env = dict(os.environ, PYTHONPATH=str(src))
    cpu_file = path.with_suffix(".cpu")
    cmd = [python, "-c", _LAUNCH, str(cpu_file), "check", str(path), "--format", "json"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, check=False)
    wall = time.perf_counter() - t0
    cpu = float(cpu_file.read_text()) if cpu_file.exists() else None
    try:
        doc = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"error": proc.stderr.decode()[-400:], "wall": wall, "cpu": cpu}
    lmi = doc["analyses"]["lmi"]
    return {
        "status": lmi.get("status"),
        "reason": lmi.get("reason"),
        "decay_rate": lmi.get("decay_rate") if lmi.get("status") == "certified" else None,
        "local_decay_rate": lmi.get("local_decay_rate"),
        "method": lmi.get("method"),
        "exit_code": doc.get("exit_code"),
        "verdict": doc.get("verdict"),
        "failed": [a.get("reason") for a in _analyses(doc) if a.get("status") == "failed"],
        "wall": wall,
        "cpu": cpu,
    }


def _analyses(doc: dict[str, Any]) -> list[dict[str, Any]]:
    return [dict(v, name=k) for k, v in doc["analyses"].items()]


def _quantile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    k = q * (len(xs) - 1)
    i = math.floor(k)
    j = min(i + 1, len(xs) - 1)
    return xs[i] + (xs[j] - xs[i]) * (k - i)


def summary(rows: list[dict[str, Any]]) -> str:
    """Distribution of certified/truth per class and the time per check."""
    lines = []
    groups: dict[str, list[float]] = {}
    for row in rows:
        if row.get("ratio") is None:
            continue
        groups.setdefault(row["class"], []).append(row["ratio"])
        groups.setdefault("all", []).append(row["ratio"])
    for name, ratios in sorted(groups.items()):
        lines.append(
            f"{name:10s} n={len(ratios):3d}  min {min(ratios):.3f}"
            f"  p5 {_quantile(ratios, 0.05):.3f}  median {statistics.median(ratios):.3f}"
        )
    cpus = [r["cpu"] for r in rows if r.get("cpu") is not None]
    walls = [r["wall"] for r in rows if r.get("wall") is not None]
    if cpus:
        lines.append(
            f"cpu s/check: median {statistics.median(cpus):.2f}  p95 {_quantile(cpus, 0.95):.2f}"
            f"  max {max(cpus):.2f};  wall max {max(walls):.2f}"
        )
    failures = [r["name"] for r in rows if r.get("failed") or r.get("error")]
    lines.append(f"analysis failures: {len(failures)} {failures}")
    skipped = [r["name"] for r in rows if r.get("truth") is None or r["truth"] <= 0]
    lines.append(f"no positive truth (not a tightness case): {len(skipped)}")
    return "\n".join(lines)


def _short(x: float | None) -> str:
    return f"{'-' if x is None else f'{x:.4g}':8s}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100)
    parser.add_argument("--seed", type=int, default=24)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--src", type=Path, default=ROOT / "src", help="omnicert's source to check")
    parser.add_argument("--python", default=sys.executable)
    parser.add_argument("--out", type=Path, default=None, help="rows as JSON lines")
    parser.add_argument("--truth", type=Path, default=None, help="cache of the truth (JSON)")
    parser.add_argument("--only", default=None, help="comma-separated case indices")
    args = parser.parse_args(argv)
    docs = corpus(args.seed, args.cases)
    if args.only:
        keep = {int(x) for x in args.only.split(",")}
        docs = [d for i, d in enumerate(docs) if i in keep]
    cache: dict[str, Any] = {}
    if args.truth is not None and args.truth.exists():
        cache = json.loads(args.truth.read_text())
    tmp = Path(tempfile.mkdtemp(prefix="tightness-"))

    def one(doc: dict[str, Any]) -> dict[str, Any]:
        path = tmp / f"{doc['name']}.yaml"
        path.write_text(json.dumps(doc))
        row = run_check(path, args.python, args.src)
        if doc["name"] not in cache:
            cache[doc["name"]] = truth(doc)
            if args.truth is not None:
                args.truth.write_text(json.dumps(cache, indent=1))
        t = cache[doc["name"]]
        row.update(name=doc["name"], truth=t["truth"], truth_kind=t["kind"])
        row["class"] = doc["trajectory"]["type"]
        rate = row.get("decay_rate")
        if t["truth"] is not None and t["truth"] > 0:
            row["ratio"] = (rate or 0.0) / t["truth"]
        return row

    done: dict[str, dict[str, Any]] = {}
    if args.out is not None and args.out.exists():  # resume: rows already written are kept
        for line in args.out.read_text().splitlines():
            row = json.loads(line)
            done[row["name"]] = row
    todo = [d for d in docs if d["name"] not in done]

    def one_written(doc: dict[str, Any]) -> dict[str, Any]:
        row = one(doc)
        if args.out is not None:
            with args.out.open("a") as fh:
                fh.write(json.dumps(row) + "\n")
        return row

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        fresh = {r["name"]: r for r in pool.map(one_written, todo)}
    rows = [done.get(d["name"]) or fresh[d["name"]] for d in docs]
    for row in rows:
        ratio = row.get("ratio")
        print(
            f"{row['name']:45s} truth {_short(row['truth'])}"
            f" ({row['truth_kind'][:6]}) cert {row.get('decay_rate')!s:.8s} "
            f"ratio {'-' if ratio is None else f'{ratio:.3f}'} cpu {row.get('cpu') or 0:.1f}"
        )
    print(f"seed {args.seed}, {len(rows)} cases")
    print(summary(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
