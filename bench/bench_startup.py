"""Start-up cost of the command line, as whole processes (closed form ≤ 0.35 s:
docs/methods/closed-forms.md#start-up).

Times, each as a fresh ``python -m omnicert`` process:

- ``omnicert --help``;
- ``omnicert check certificates/paper-table1/gains.yaml --analyses closed_form`` (text);
- the same with ``--format json``;
- an input error (a bad file), which should stop long before any analysis;
- a bare ``python -c pass``, the floor every process pays.

Usage::

    python bench/bench_startup.py [--repeats N] [--profile]
    python bench/bench_startup.py --before OTHER/src [--repeats N] [--full]

``--before SRC`` compares two source trees (``PYTHONPATH=SRC`` against this repository's
``src``) on the closed-form check, text and JSON (with ``--full`` also the full check), in
alternating fresh processes: the median and minimum wall and CPU time (user + system) of each,
their ratios, and whether both trees print the same output (JSON without its timings).

``--profile`` also prints the slowest imports (``python -X importtime``) and the functions that
dominate the closed-form check (cProfile), to see what to optimise.

By default the processes may write bytecode caches (``__pycache__``), as a user's installation
does, and the untimed warm-up run writes them; ``--no-bytecode-cache`` keeps
``PYTHONDONTWRITEBYTECODE=1`` (set in some sandboxes), so that every run compiles omnicert's
sources again, which costs about 0.1 s more.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = "certificates/paper-table1/gains.yaml"
BAD = "tests/bad_inputs/negative_mass.yaml"
TARGET_S = 0.35


def cases() -> list[tuple[str, list[str]]]:
    py = [sys.executable]
    om = [*py, "-m", "omnicert"]
    return [
        ("python -c pass", [*py, "-c", "pass"]),
        ("omnicert --help", [*om, "--help"]),
        ("check --analyses closed_form", [*om, "check", EXAMPLE, "--analyses", "closed_form"]),
        (
            "check --analyses closed_form --format json",
            [*om, "check", EXAMPLE, "--analyses", "closed_form", "--format", "json"],
        ),
        ("check <bad input> (exit 2)", [*om, "check", BAD, "--analyses", "closed_form"]),
    ]


ENV = dict(os.environ)


def time_once(cmd: list[str]) -> tuple[float, int]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, check=False)
    return time.perf_counter() - t0, proc.returncode


def bench(repeats: int) -> list[tuple[str, float, float, float, int]]:
    rows = []
    for name, cmd in cases():
        time_once(cmd)  # warm the bytecode and file caches
        times, codes = [], set()
        for _ in range(repeats):
            dt, code = time_once(cmd)
            times.append(dt)
            codes.add(code)
        rows.append(
            (
                name,
                statistics.median(times),
                min(times),
                max(times),
                codes.pop() if len(codes) == 1 else -1,
            )
        )
    return rows


def profile() -> None:
    cmd = [sys.executable, "-X", "importtime", "-m", "omnicert", "check", EXAMPLE]
    proc = subprocess.run(
        [*cmd, "--analyses", "closed_form"],
        cwd=ROOT,
        env=ENV,
        capture_output=True,
        text=True,
        check=False,
    )
    rows = []
    for line in proc.stderr.splitlines():
        # "import time:  self [us] | cumulative | name", with a header line to skip.
        parts = [p.strip() for p in line.removeprefix("import time:").split("|")]
        if len(parts) != 3 or not parts[0].isdigit():
            continue
        rows.append((int(parts[1]), int(parts[0]), parts[2]))
    print("\nslowest imports (cumulative ms, self ms):")
    for cum, own, name in sorted(rows, reverse=True)[:15]:
        print(f"  {cum / 1000:7.1f} {own / 1000:7.1f}  {name}")
    code = (
        "import cProfile, pstats, io, contextlib\n"
        "from omnicert.input.load import load_spec\n"
        "from omnicert.pipeline import check\n"
        f"spec = load_spec({EXAMPLE!r})\n"
        "pr = cProfile.Profile(); pr.enable()\n"
        "check(spec, ['closed_form'])\n"
        "pr.disable()\n"
        "pstats.Stats(pr).sort_stats('cumulative').print_stats(12)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=ENV, capture_output=True, text=True, check=False
    )
    print("\nclosed-form check, cProfile (cumulative):")
    print("\n".join(out.stdout.splitlines()[:40]))


def _timed(src: Path, args: list[str]) -> tuple[float, float, str]:
    """``python -m omnicert ARGS`` with PYTHONPATH=src: wall [s], CPU [s], stdout."""
    env = dict(ENV, PYTHONPATH=str(src))
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "omnicert", *args],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
    )
    assert proc.stdout is not None
    out = proc.stdout.read().decode()
    _, _, usage = os.wait4(proc.pid, 0)
    return time.perf_counter() - t0, usage.ru_utime + usage.ru_stime, out


def _comparable(out: str) -> str:
    """The output without what changes from run to run (timings)."""
    try:
        doc = json.loads(out)
    except json.JSONDecodeError:
        return out
    doc.pop("timings", None)

    def strip(node: object) -> object:
        if isinstance(node, dict):
            return {k: strip(v) for k, v in node.items() if not k.endswith("seconds")}
        if isinstance(node, list):
            return [strip(v) for v in node]
        return node

    return json.dumps(strip(doc), sort_keys=True)


def compare(before: Path, repeats: int, full: bool) -> None:
    """Alternating runs of both trees; medians, minima, ratios and output identity."""
    after = ROOT / "src"
    cmds = [
        ("check --analyses closed_form", ["check", EXAMPLE, "--analyses", "closed_form"]),
        (
            "check --analyses closed_form --format json",
            ["check", EXAMPLE, "--analyses", "closed_form", "--format", "json"],
        ),
    ]
    if full:
        cmds.append(("check (full) --format json", ["check", EXAMPLE, "--format", "json"]))
    print(f"before {before}\nafter  {after}\n{repeats} alternating runs each after a warm-up")
    print(f"{'command':44s} {'tree':>6s} {'wall med':>9s} {'min':>7s} {'CPU med':>8s} {'min':>7s}")
    for name, args in cmds:
        _timed(before, args), _timed(after, args)  # warm the bytecode and file caches
        times: dict[str, list[tuple[float, float]]] = {"before": [], "after": []}
        outputs: dict[str, set[str]] = {"before": set(), "after": set()}
        for _ in range(repeats):
            for label, src in (("before", before), ("after", after)):
                wall, cpu, out = _timed(src, args)
                times[label].append((wall, cpu))
                outputs[label].add(_comparable(out))
        med = {}
        for label in ("before", "after"):
            walls = [w for w, _ in times[label]]
            cpus = [c for _, c in times[label]]
            med[label] = (statistics.median(walls), statistics.median(cpus))
            print(
                f"{name:44s} {label:>6s} {med[label][0]:9.3f} {min(walls):7.3f} "
                f"{med[label][1]:8.3f} {min(cpus):7.3f}"
            )
        same = outputs["before"] == outputs["after"] and len(outputs["after"]) == 1
        print(
            f"{'':44s} ratio before/after: wall {med['before'][0] / med['after'][0]:.2f}x, "
            f"CPU {med['before'][1] / med['after'][1]:.2f}x; output "
            f"{'the same' if same else 'DIFFERENT'}"
        )
    print(f"({os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; {sys.executable})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--no-bytecode-cache", action="store_true")
    parser.add_argument("--before", type=Path, help="the src/ folder of a tree to compare with")
    parser.add_argument("--full", action="store_true", help="with --before: the full check too")
    args = parser.parse_args()
    if args.no_bytecode_cache:
        ENV["PYTHONDONTWRITEBYTECODE"] = "1"
    else:
        ENV.pop("PYTHONDONTWRITEBYTECODE", None)
    if args.before is not None:
        compare(args.before.resolve(), args.repeats, args.full)
        return 0
    rows = bench(args.repeats)
    print(f"{'command':44s} {'median':>8s} {'min':>8s} {'max':>8s}  exit")
    for name, med, lo, hi, code in rows:
        print(f"{name:44s} {med:8.3f} {lo:8.3f} {hi:8.3f}  {code}")
    check = next(r for r in rows if r[0] == "check --analyses closed_form")
    verdict = "OK" if check[1] < TARGET_S else "SLOW"
    print(
        f"\nclosed-form check: median {check[1]:.3f} s against the {TARGET_S} s target: {verdict}"
    )
    cache = "off" if args.no_bytecode_cache else "on"
    print(f"({args.repeats} repeats each after one warm-up; bytecode cache {cache}; ", end="")
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; {sys.executable})")
    if args.profile:
        profile()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
