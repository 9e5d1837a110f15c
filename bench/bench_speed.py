"""Issue 16's table, before and after, in one run on the same machine, as ratios.

Every row is timed on two source trees, one after the other, each in fresh processes
(``PYTHONPATH=<tree>``): ``--before`` (default /work/main/src, which stays at ac2c7fb until the
lead merges; any tree with ``src/omnicert`` works) and ``--after`` (default this repository's
``src``).  Rows:

- ``check_full``: ``omnicert check certificates/paper-table1/gains.yaml`` (cold process; median
  of ``--repeats``), with the LMI analysis's wall time of its solve calls over Clarabel's own
  time (the record's ``cvxpy_seconds`` / ``solver_seconds``);
- ``check_closed_form``: the same with ``--analyses closed_form`` (median of 2·``--repeats``);
- ``wp2000``, ``wp20000``: the waypoint files of bench/bench_simulation.py (2 000 rows over
  100 s, 20 000 rows over 1 000 s), full check, with the peak RSS of the process;
- ``fast10``: the circle at 10 rad/s, ``--analyses linearised,simulation`` (the simulation runs
  its whole horizon);
- ``sweep_verdict_j1``, ``sweep_verdict_j2``: the README's 15 × 20 sweep, ``--metric verdict``,
  on 1 and 2 workers, points per second as the sweep reports it (its own compute time);
- ``sweep_full_j2``: a 4 × 3 corner of it (``gains.K2*=0.25:2:4``,
  ``trajectory.angular_rate=0.1:3:3``), ``--metric full``, on 2 workers;
- ``sweep_1e4_j2`` (``--memory``): a 100 × 100 grid of the README's axes, ``--metric verdict`` on
  2 workers: points per second and the peak RSS of the whole process tree (sampled from
  /proc every 0.2 s: the sum over the sweep and its workers, and the largest process).

Each row prints both trees' figures, the ratio before/after, and whether the answers agree
(verdicts, and the LMI's certified rate and speed margin; the sweep's verdict counts).  Wall
clock on a shared 2-core machine: the load average is printed before each row; CPU time (user +
system of the process and its children) is printed beside the wall time.

Usage::

    nice -n 10 python bench/bench_speed.py [--before DIR] [--after DIR] [--rows a,b] [--memory]
        [--repeats N] [--after-only]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from bench_simulation import write_fast_circle, write_waypoints  # noqa: E402

PAPER = ROOT / "certificates" / "paper-table1" / "gains.yaml"
README_AXES = ("gains.K2*=0.25:2:15", "trajectory.angular_rate=0.1:3:20")
FULL_AXES = ("gains.K2*=0.25:2:4", "trajectory.angular_rate=0.1:3:3")
MEMORY_AXES = ("gains.K2*=0.25:2:100", "trajectory.angular_rate=0.1:3:100")


@dataclass
class Run:
    """One process: wall [s], CPU [s] (with children), peak RSS [MiB], output."""

    wall: float
    cpu: float
    rss_tree: float
    rss_max: float
    exit: int
    stdout: str
    stderr: str
    extra: dict[str, Any] = field(default_factory=dict)


def _tree_rss(root: int) -> tuple[float, float]:
    """(sum, max) of VmRSS [MiB] over ``root`` and its descendants, from /proc."""
    parents: dict[int, int] = {}
    rss: dict[int, float] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as f:
                text = f.read()
        except OSError:
            continue
        pid = int(entry)
        m = re.search(r"^PPid:\s+(\d+)", text, re.M)
        r = re.search(r"^VmRSS:\s+(\d+) kB", text, re.M)
        parents[pid] = int(m.group(1)) if m else 0
        rss[pid] = int(r.group(1)) / 1024.0 if r else 0.0
    tree = {root}
    grew = True
    while grew:
        grew = False
        for pid, ppid in parents.items():
            if ppid in tree and pid not in tree:
                tree.add(pid)
                grew = True
    values = [rss.get(p, 0.0) for p in tree]
    return sum(values), max(values, default=0.0)


def run(src: Path, args: list[str], cwd: Path = ROOT, sample: bool = False) -> Run:
    """``python -m omnicert ARGS`` with PYTHONPATH=src in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(src))
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # an installation has its bytecode cached
    peak = [0.0, 0.0]
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "omnicert", *args], cwd=cwd, env=env, stdout=out, stderr=err
        )
        stop = threading.Event()

        def sampler() -> None:
            while not stop.is_set():
                total, largest = _tree_rss(proc.pid)
                peak[0], peak[1] = max(peak[0], total), max(peak[1], largest)
                stop.wait(0.2)

        thread = threading.Thread(target=sampler, daemon=True)
        if sample:
            thread.start()
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        stop.set()
        if sample:
            thread.join()
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read().decode(), err.read().decode()
    # ru_maxrss is in KiB on Linux; rusage of wait4 covers the process and its waited children.
    own = usage.ru_maxrss / 1024.0
    return Run(
        wall,
        usage.ru_utime + usage.ru_stime,
        max(peak[0], own),
        max(peak[1], own),
        os.waitstatus_to_exitcode(status),
        stdout,
        stderr,
    )


def _check_summary(r: Run) -> dict[str, Any]:
    try:
        doc = json.loads(r.stdout)
    except json.JSONDecodeError:
        return {"error": (r.stderr.strip().splitlines() or ["no output"])[-1]}
    lmi = doc["analyses"].get("lmi", {})
    solver, wall = lmi.get("solver_seconds"), lmi.get("cvxpy_seconds")
    return {
        "verdict": doc["verdict"],
        "lmi_rate": lmi.get("decay_rate"),
        "lmi_margin": lmi.get("speed_margin"),
        "sim": doc["analyses"].get("simulation", {}).get("status"),
        "solves": lmi.get("solves"),
        "wall/solver": (wall / solver) if solver and wall else None,
    }


def _sweep_summary(r: Run) -> dict[str, Any]:
    m = re.search(r"(\d+) computed in ([\d.e+-]+) s", r.stdout)
    if not m:
        return {"error": (r.stdout + r.stderr)[-300:]}
    n, secs = int(m.group(1)), float(m.group(2))
    return {"points/s": n / secs, "counts": r.stdout.splitlines()[1].split(";")[0]}


def _check_row(
    yaml: Callable[[Path], Path], extra: list[str], repeats: int
) -> Callable[[Path, Path], tuple[Run, dict[str, Any]]]:
    def go(src: Path, tmp: Path) -> tuple[Run, dict[str, Any]]:
        path = yaml(tmp)
        runs = [
            run(src, ["check", str(path), "--format", "json", "-q", *extra], cwd=path.parent)
            for _ in range(repeats)
        ]
        runs.sort(key=lambda r: r.wall)
        median = runs[len(runs) // 2]
        return median, _check_summary(median)

    return go


def _sweep_row(
    axes: tuple[str, ...], metric: str, jobs: int, sample: bool = False
) -> Callable[[Path, Path], tuple[Run, dict[str, Any]]]:
    def go(src: Path, tmp: Path) -> tuple[Run, dict[str, Any]]:
        # One folder per grid as well: the 10⁴-point row shares metric and workers with the
        # README row, and a sweep folder holds one sweep.
        size = "x".join(a.rsplit(":", 1)[-1] for a in axes)  # 15x20, 100x100, ...
        folder = tmp / f"sweep-{metric}-{jobs}-{size}-{src.parent.name}"
        vary = [x for a in axes for x in ("--vary", a)]
        args = ["sweep", str(PAPER), *vary, "-o", str(folder), "-j", str(jobs), "-q"]
        r = run(src, [*args, "--metric", metric], sample=sample)
        return r, _sweep_summary(r)

    return go


def rows(repeats: int) -> dict[str, Callable[[Path, Path], tuple[Run, dict[str, Any]]]]:
    """The table's rows by name."""
    return {
        "check_full": _check_row(lambda _t: PAPER, [], repeats),
        "check_closed_form": _check_row(
            lambda _t: PAPER, ["--analyses", "closed_form"], 2 * repeats
        ),
        "wp2000": _check_row(lambda t: write_waypoints(t, 2000, 100.0), [], 1),
        "wp20000": _check_row(lambda t: write_waypoints(t, 20000, 1000.0), [], 1),
        "fast10": _check_row(
            lambda t: write_fast_circle(t, 10), ["--analyses", "linearised,simulation"], 1
        ),
        "sweep_verdict_j1": _sweep_row(README_AXES, "verdict", 1),
        "sweep_verdict_j2": _sweep_row(README_AXES, "verdict", 2),
        "sweep_full_j2": _sweep_row(FULL_AXES, "full", 2),
        "sweep_1e4_j2": _sweep_row(MEMORY_AXES, "verdict", 2, sample=True),
    }


def _fmt(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--before",
        type=Path,
        help="the src/ folder of the tree to compare with (e.g. a worktree of an older commit)",
    )
    ap.add_argument("--after", type=Path, default=ROOT / "src")
    ap.add_argument("--rows", help="comma-separated row names (default: all but sweep_1e4_j2)")
    ap.add_argument("--memory", action="store_true", help="also the 10⁴-point sweep")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--after-only", action="store_true", help="time the after tree alone")
    args = ap.parse_args()
    if args.before is None and not args.after_only:
        ap.error("--before SRC is required (or --after-only)")
    table = rows(args.repeats)
    names = args.rows.split(",") if args.rows else [n for n in table if n != "sweep_1e4_j2"]
    if args.memory and "sweep_1e4_j2" not in names:
        names.append("sweep_1e4_j2")
    print(f"before {args.before}\nafter  {args.after}\n{os.cpu_count()} cores")
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            results = {}
            trees = (("before", args.before), ("after", args.after))
            for label, src in trees[1:] if args.after_only else trees:
                load = os.getloadavg()[0]
                sub = Path(tmp) / label
                sub.mkdir(exist_ok=True)
                r, summary = table[name](src, sub)
                results[label] = (r, summary)
                print(
                    f"{name:>18} {label:>6} (load {load:.1f}): wall {r.wall:.2f} s, CPU "
                    f"{r.cpu:.2f} s, RSS {r.rss_tree:.0f} MiB (largest process "
                    f"{r.rss_max:.0f}), exit {r.exit}; "
                    + ", ".join(f"{k} {_fmt(v)}" for k, v in summary.items()),
                    flush=True,
                )
            if "before" not in results:
                continue
            (rb, sb), (ra, sa) = results["before"], results["after"]
            answers = {
                k: v for k, v in sb.items() if k not in ("solves", "wall/solver", "points/s")
            }
            same = answers == {k: v for k, v in sa.items() if k in answers}
            if name.startswith("sweep"):
                pb, pa = sb.get("points/s"), sa.get("points/s")
                ratio = f"{pa / pb:.2f}× points/s" if pb and pa else "-"
                cells = f"{_fmt(pb)} points/s | {_fmt(pa)} points/s"
            else:
                ratio = f"{rb.wall / ra.wall:.2f}× wall, {rb.cpu / ra.cpu:.2f}× CPU"
                cells = f"{rb.wall:.2f} s ({rb.cpu:.2f} CPU) | {ra.wall:.2f} s ({ra.cpu:.2f} CPU)"
            extra = ""
            if sb.get("wall/solver") or sa.get("wall/solver"):
                wb, wa = _fmt(sb.get("wall/solver")), _fmt(sa.get("wall/solver"))
                extra = f"; LMI wall/solver {wb} → {wa}"
            if name in ("wp20000", "sweep_1e4_j2"):
                extra += f"; peak RSS {rb.rss_tree:.0f} → {ra.rss_tree:.0f} MiB"
            lines.append(
                f"| {name} | {cells} | {ratio}{extra} | {'same' if same else 'DIFFERENT'} |"
            )
    print("\n| row | before | after | ratio | answers |\n|---|---|---|---|---|")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
