"""Start-up cost of the command line, as whole processes (closed form well under 0.5 s:
docs/methods/closed-forms.md#start-up).

Times, each as a fresh ``python -m omnicert`` process:

- ``omnicert --help``;
- ``omnicert check certificates/paper-table1/gains.yaml --analyses closed_form`` (text);
- the same with ``--format json``;
- an input error (a bad file), which should stop long before any analysis;
- a bare ``python -c pass``, the floor every process pays.

Usage::

    python bench/bench_startup.py [--repeats N] [--profile]

``--profile`` also prints the slowest imports (``python -X importtime``) and the functions that
dominate the closed-form check (cProfile), to see what to optimise.

By default the processes may write bytecode caches (``__pycache__``), as a user's installation
does, and the untimed warm-up run writes them; ``--no-bytecode-cache`` keeps
``PYTHONDONTWRITEBYTECODE=1`` (set in some sandboxes), so that every run compiles omnicert's
sources again, which costs about 0.1 s more.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = "certificates/paper-table1/gains.yaml"
BAD = "tests/bad_inputs/negative_mass.yaml"
TARGET_S = 0.5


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
        "from omnicert.load import load_spec\n"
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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--no-bytecode-cache", action="store_true")
    args = parser.parse_args()
    if args.no_bytecode_cache:
        ENV["PYTHONDONTWRITEBYTECODE"] = "1"
    else:
        ENV.pop("PYTHONDONTWRITEBYTECODE", None)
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
