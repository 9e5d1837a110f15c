"""Slow simulation and waypoint paths of issue 16: whole checks, before and after, in one run.

Cases (written into a temporary folder by this script):

- ``wp2000``: a 2 000-row waypoint CSV over 100 s (0.05 s between rows), aperiodic: the Table 1
  gains on a circle of radius 0.5 m about the origin, heading φ* = θ + π/2, whose angle θ(t)
  accelerates from rest over a tenth of the span to 0.5 rad/s, runs, slows to rest by 90 % of the
  span and then holds still (so the spline ends at rest: no velocity jump), from the paper's
  initial state;
- ``wp20000``: the same path over 1 000 s in 20 000 rows;
- ``fast6``, ``fast8``, ``fast10``: the Table 1 gains on the circle of radius 0.5 m at
  w = 6, 8, 10 rad/s, tangent heading, from the paper's initial state: their Floquet
  multipliers approach 1, the error decays slowly and the simulation runs its 300 s cap.

Each case is one fresh ``python -m omnicert check FILE --format json`` process, run with
``PYTHONPATH`` set to the source tree under test, so that ``--before REV`` (a git revision of
this repository, extracted with ``git archive`` into a temporary folder) and the working tree
run one after the other on the same machine.  Reported per case: wall time of the process,
the process's CPU time (user + system, less sensitive to a shared machine's load), the
``timings`` of the JSON (linearised and simulation analyses separately, wall), the peak RSS of
the process (``os.wait4``), the verdict, and the simulation's status, final error, peak
torque and ISEs, compared between the two trees.

Usage::

    python bench/bench_simulation.py [--before REV] [--after REV] [--cases wp2000,fast8]

``--analyses`` is passed to ``check`` (default: every analysis for the waypoint cases, and
``linearised,simulation`` for the fast circles, whose LMI analyses are timed elsewhere).

Where a simulation's time goes (issue 28, ``--breakdown``), in one fresh process per case and
tree, on ``paper`` (certificates/paper-table1), ``lemniscate`` (certificates/lemniscate-table1),
``coupled`` (certificates/coupled-circle) and ``sweep`` (paper-table1 with ``gains.K2*=0.25``
and ``trajectory.angular_rate=3``, a point of the README sweep)::

    python bench/bench_simulation.py --breakdown [--before REV] [--repeat 5]

Per case: the horizon and the shared linearised rate, then CPU time (``time.process_time``,
the minimum of ``--repeat`` runs after one warm-up, so that other users of a shared machine
count little) of the ``simulation`` analysis as a whole and of its parts: the passive run
(right-hand-side evaluations, steps, pieces, CPU per evaluation), its metrics, the report's
time series, the computed-torque comparison (simulations it ran) and the rest (the record);
and the CPU of a whole ``check`` (every analysis, second check of the process) with the
simulation's share of it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

ROBOT_AND_GAINS = """\
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
  wheel_angle_deg: 30
gains:
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R:  [200, 200, 30]
"""

INITIAL = """\
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
requirements:
  min_decay_rate: 0.0
"""


def _smoothstep(u: float) -> float:
    """Quintic smoothstep 6u⁵ − 15u⁴ + 10u³ on [0, 1] (C² at both ends)."""
    u = min(1.0, max(0.0, u))
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def _smoothstep_integral(u: float) -> float:
    """∫₀ᵘ smoothstep (for the angle under a speed ramp)."""
    u = min(1.0, max(0.0, u))
    return u**4 * (2.5 + u * (-3.0 + u))


def waypoint_angle(t: float, span: float, w: float = 0.5) -> float:
    """θ(t) [rad]: θ̇ ramps 0 → w over the first tenth of the span, holds, ramps w → 0 by 0.9·span,
    then rests."""
    ramp = 0.1 * span
    stop = 0.9 * span
    if t <= ramp:
        return w * ramp * _smoothstep_integral(t / ramp)
    up = w * ramp * _smoothstep_integral(1.0)
    if t <= stop - ramp:
        return up + w * (t - ramp)
    cruise = up + w * (stop - 2.0 * ramp)
    if t <= stop:
        u = (t - (stop - ramp)) / ramp
        # ∫ w (1 − smoothstep) over the ramp down.
        return cruise + w * ramp * (u - _smoothstep_integral(u))
    return cruise + w * ramp * (1.0 - _smoothstep_integral(1.0))


def write_waypoints(folder: Path, rows: int, span: float) -> Path:
    """The waypoint case: CSV plus gains.yaml in ``folder``; returns the yaml's path."""
    lines = ["t,x,y,phi"]
    for i in range(rows):
        t = span * i / (rows - 1)
        th = waypoint_angle(t, span)
        lines.append(
            f"{t:.10g},{0.5 * math.cos(th):.15g},{0.5 * math.sin(th):.15g},{th + math.pi / 2:.15g}"
        )
    (folder / f"path{rows}.csv").write_text("\n".join(lines) + "\n")
    yaml = folder / f"wp{rows}.yaml"
    yaml.write_text(
        f"name: wp{rows}\n"
        + ROBOT_AND_GAINS
        + f"trajectory:\n  type: waypoints\n  file: path{rows}.csv\n  periodic: false\n"
        + INITIAL
    )
    return yaml


def write_fast_circle(folder: Path, w: int) -> Path:
    """Table 1 gains, circle r = 0.5 m at w rad/s, tangent heading, paper's initial state."""
    yaml = folder / f"fast{w}.yaml"
    yaml.write_text(
        f"name: fast{w}\n"
        + ROBOT_AND_GAINS
        + "trajectory:\n  type: circle\n  radius: 0.5\n  center: [0, 0]\n"
        + f"  angular_rate: {w}\n  heading: tangent\n"
        + INITIAL
    )
    return yaml


CASES: dict[str, tuple[Callable[[Path], Path], str]] = {
    "wp2000": (lambda d: write_waypoints(d, 2000, 100.0), "all"),
    "wp20000": (lambda d: write_waypoints(d, 20000, 1000.0), "all"),
    "fast6": (lambda d: write_fast_circle(d, 6), "linearised,simulation"),
    "fast8": (lambda d: write_fast_circle(d, 8), "linearised,simulation"),
    "fast10": (lambda d: write_fast_circle(d, 10), "linearised,simulation"),
}


def run_check(src: Path, yaml: Path, analyses: str) -> dict[str, Any]:
    """One ``check`` process on the tree ``src``: wall [s], peak RSS [MiB], the JSON."""
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, "-m", "omnicert", "check", str(yaml), "--format", "json", "-q"]
    if analyses != "all":
        cmd += ["--analyses", analyses]
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=yaml.parent, env=env, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        text, errors = out.read().decode(), err.read().decode()
    try:
        doc = json.loads(text)
    except json.JSONDecodeError:
        doc = {"error": errors.strip().splitlines()[-1:] or ["no output"]}
    # ru_maxrss is in KiB on Linux.
    return {
        "wall": wall,
        "cpu": usage.ru_utime + usage.ru_stime,
        "rss": usage.ru_maxrss / 1024.0,
        "exit": proc.returncode,
        "doc": doc,
    }


def summary(res: dict[str, Any]) -> dict[str, Any]:
    doc = res["doc"]
    an = doc.get("analyses", {})
    sim = an.get("simulation", {})
    lin = an.get("linearised", {})
    timings = doc.get("timings", {})
    peak = sim.get("peak_wheel_torque")
    return {
        "wall": res["wall"],
        "cpu": res["cpu"],
        "rss": res["rss"],
        "exit": res["exit"],
        "verdict": doc.get("verdict"),
        "sim_s": timings.get("simulation"),
        "lin_s": timings.get("linearised"),
        "sim_status": sim.get("status"),
        "lin_status": lin.get("status"),
        "alpha": lin.get("decay_rate"),
        "horizon": sim.get("horizon"),
        "final_error": sim.get("final_error"),
        "peak": max(peak) if peak else None,
        "ise_position": sim.get("ise_position"),
        "ise_heading": sim.get("ise_heading"),
        "kp": (sim.get("comparison") or {}).get("kp"),
        "error": doc.get("error"),
    }


def extract(rev: str, into: Path) -> Path:
    """``git archive REV src`` into ``into``; returns the folder to put on PYTHONPATH."""
    archive = subprocess.run(
        ["git", "archive", rev, "src"], cwd=ROOT, capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "src"


def fmt(x: Any, spec: str = ".4g") -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return format(x, spec)
    return str(x)


BREAKDOWN_CASES = {
    "paper": ("certificates/paper-table1/gains.yaml", []),
    "lemniscate": ("certificates/lemniscate-table1/gains.yaml", []),
    "coupled": ("certificates/coupled-circle/gains.yaml", []),
    "sweep": (
        "certificates/paper-table1/gains.yaml",
        ["gains.K2*=0.25", "trajectory.angular_rate=3"],
    ),
}


def breakdown_child(name: str, repeat: int) -> dict[str, Any]:
    """The breakdown of one case in this process (the tree on ``sys.path``), as a dict."""
    import numpy as np

    from omnicert import sweeps
    from omnicert.analyses import simulation as sim_pkg
    from omnicert.analyses.context import Context
    from omnicert.analyses.simulation import analysis as sim_analysis
    from omnicert.analyses.simulation import computed_torque, integrate, metrics
    from omnicert.core.controller import PassivityLaw
    from omnicert.input.load import load_spec
    from omnicert.pipeline import check
    from omnicert.pipeline.run import _linearised_provider
    from omnicert.sweeps.plan import point_spec

    path, vary = BREAKDOWN_CASES[name]
    spec = point_spec(sweeps.plan_sweep(ROOT / path, vary), 0) if vary else load_spec(ROOT / path)
    ctx = Context(linearised_provider=_linearised_provider(spec))
    rate = ctx.linearised_decay_rate()

    def cpu(f: Callable[[], Any]) -> tuple[float, Any]:
        out = f()  # warm-up
        best = math.inf
        for _ in range(repeat):
            c = time.process_time()
            out = f()
            best = min(best, time.process_time() - c)
        return best, out

    robot, ref = spec.robot, spec.trajectory
    start = ref.sample(np.array([ref.start_time]))
    if spec.initial_state is None:
        q0, qd0 = start.pose[0].copy(), start.velocity[0].copy()
    else:
        q0 = np.array([float(x) for x in spec.initial_state.pose])
        qd0 = np.array([float(x) for x in spec.initial_state.velocity])
    e0 = float(np.linalg.norm(np.concatenate([q0 - start.pose[0], qd0 - start.velocity[0]])))
    bound = integrate.BLOWUP_FACTOR * max(1.0, e0)
    horizon = integrate.simulation_horizon(
        ref, rate, 0.0 if spec.initial_state is None else max(e0, 1e-12)
    )
    law = PassivityLaw.from_gains(robot, spec.gains)
    total, result = cpu(lambda: sim_analysis.analyse(spec, ctx))
    t_run, run = cpu(
        lambda: integrate.simulate(robot, ref, law, q0, qd0, horizon, blowup_bound=bound)
    )
    t_metrics, m = cpu(lambda: metrics.run_metrics(run))
    t_series, _ = cpu(lambda: sim_analysis._series(run, 2001))
    t_ct, sims, n_series = 0.0, None, 1
    if spec.initial_state is not None:
        t_ct, cmp = cpu(
            lambda: computed_torque.compare_computed_torque(
                robot, ref, q0, qd0, horizon, max(m.peak_wheel_torque), blowup_bound=bound
            )
        )
        sims = cmp.evaluations
        n_series += cmp.run is not None  # the computed-torque run's series
    # The share of a whole check: the simulation's CPU inside the second check of the process.
    spent: list[float] = []
    original = sim_pkg.analyse

    def timed(spec_: Any, ctx_: Any = None) -> Any:
        c = time.process_time()
        out = original(spec_, ctx_)
        spent.append(time.process_time() - c)
        return out

    sim_pkg.analyse = timed  # type: ignore[assignment]
    try:
        check(spec)
        c = time.process_time()
        check(spec)
        t_check = time.process_time() - c
    finally:
        sim_pkg.analyse = original  # type: ignore[assignment]
    return {
        "case": name,
        "alpha": rate,
        "horizon": horizon,
        "status": str(result.status),
        "analysis": total,
        "run": t_run,
        "evaluations": run.evaluations,
        "steps": int(run.t.size - 1),
        "pieces": run.pieces,
        "per_evaluation": t_run / max(run.evaluations, 1),
        "metrics": t_metrics,
        "series": t_series,
        "comparison": t_ct,
        "comparison_runs": sims,
        "series_runs": n_series,
        "rest": total - t_run - t_metrics - n_series * t_series - t_ct,
        "check": t_check,
        "check_simulation": spent[-1],
    }


def breakdown(trees: dict[str, Path], cases: list[str], repeat: int) -> None:
    """Print the breakdown table of every case on every tree (one child process each)."""
    rows = []
    for name in cases:
        for label, src in trees.items():
            env = dict(os.environ, PYTHONPATH=str(src))
            cmd = [sys.executable, str(Path(__file__).resolve()), "--child", name]
            cmd += ["--repeat", str(repeat)]
            out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
            rows.append((label, json.loads(out.stdout.strip().splitlines()[-1])))
            print(f"{name} {label}: {rows[-1][1]}", flush=True)
    ms = 1e3
    print()
    print(
        "| case | tree | T [s] | evaluations | steps | µs/eval | run | metrics | series | "
        "comparison (runs) | rest | simulation | whole check | share |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, r in rows:
        ct = (
            f"{r['comparison'] * ms:.1f} ({r['comparison_runs']})"
            if r["comparison_runs"] is not None
            else "-"
        )
        print(
            f"| {r['case']} | {label} | {r['horizon']:.1f} | {r['evaluations']} | {r['steps']} | "
            f"{r['per_evaluation'] * 1e6:.1f} | {r['run'] * ms:.1f} | {r['metrics'] * ms:.1f} | "
            f"{r['series_runs'] * r['series'] * ms:.1f} | {ct} | {r['rest'] * ms:.1f} | "
            f"{r['analysis'] * ms:.1f} | {r['check']:.2f} s | "
            f"{r['check_simulation'] / r['check']:.0%} |"
        )
    print("\nTimes in ms of CPU (process_time, minimum of the repeats) unless stated.")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--before", help="git revision to time first (e.g. HEAD~3)")
    parser.add_argument("--after", help="git revision to time second (default: the working tree)")
    parser.add_argument("--cases", help="comma-separated cases (default: all of the mode's)")
    parser.add_argument("--analyses", help="passed to check (default: per case)")
    parser.add_argument("--breakdown", action="store_true", help="where a simulation's time goes")
    parser.add_argument("--repeat", type=int, default=5, help="repetitions (--breakdown)")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(breakdown_child(args.child, args.repeat)))
        return
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        tmpdir = Path(tmp)
        trees = {}
        if args.before:
            (tmpdir / "before").mkdir()
            trees["before"] = extract(args.before, tmpdir / "before")
        if args.after:
            (tmpdir / "after").mkdir()
            trees["after"] = extract(args.after, tmpdir / "after")
        else:
            trees["after"] = ROOT / "src"
        if args.breakdown:
            breakdown(trees, (args.cases or ",".join(BREAKDOWN_CASES)).split(","), args.repeat)
            return
        rows = []
        for name in (args.cases or ",".join(CASES)).split(","):
            make, analyses = CASES[name]
            yaml = make(tmpdir)
            results = {}
            for label, src in trees.items():
                res = summary(run_check(src, yaml, args.analyses or analyses))
                results[label] = res
                keys = ("wall", "cpu", "sim_s", "lin_s", "rss", "exit", "verdict", "sim_status")
                print(
                    f"{name:>8} {label:>6}: "
                    + " ".join(f"{k}={fmt(res[k])}" for k in keys)
                    + f" | α={fmt(res['alpha'])} T={fmt(res['horizon'])}"
                    f" final={fmt(res['final_error'], '.6e')} peak={fmt(res['peak'], '.9g')}"
                    f" ise=({fmt(res['ise_position'], '.9g')}, {fmt(res['ise_heading'], '.9g')})"
                    f" kp={fmt(res['kp'], '.7g')}"
                    + (f" error={res['error']}" if res["error"] else ""),
                    flush=True,
                )
            rows.append((name, results))
        print()
        print(
            "| case | tree | check wall [s] | check CPU [s] | simulation [s] | linearised [s] "
            "| RSS [MiB] | verdict |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for name, results in rows:
            for label, r in results.items():
                print(
                    f"| {name} | {label} | {fmt(r['wall'], '.1f')} | {fmt(r['cpu'], '.1f')} | "
                    f"{fmt(r['sim_s'], '.1f')} | "
                    f"{fmt(r['lin_s'], '.2f')} | {fmt(r['rss'], '.0f')} | {r['verdict']} "
                    f"({r['sim_status']}) |"
                )
            if "before" in results:
                b, a = results["before"], results["after"]
                ratio = b["wall"] / a["wall"] if a["wall"] else math.nan
                cpu = b["cpu"] / a["cpu"] if a["cpu"] else math.nan
                sim = (b["sim_s"] or math.nan) / (a["sim_s"] or math.nan)
                print(f"| {name} | ratio | {ratio:.1f}× | {cpu:.1f}× | {sim:.1f}× | | | |")


if __name__ == "__main__":
    main()
