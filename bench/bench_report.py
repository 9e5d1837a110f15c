"""Wall time of rendering the example's stability report, HTML and PDF (issue 5).

The result and its figure data are computed first and are not timed (``check`` and
``figure_data`` solve; a report only draws).  Timed, several repeats each (min and median):

- ``figures``: the seven matplotlib figures as SVG (shared by both formats);
- ``html`` and ``pdf``: one format each, figures included (``render_bytes``);
- ``both``: ``render_reports`` to an .html and a .pdf, figures drawn once, files written
  atomically (the target: under 2 s);
- ``cold both``: the same in a fresh interpreter from the saved result, so the lazy imports of
  matplotlib, Jinja2 and Typst and Typst's font scan are included.

Run:  /work/venv/bin/python bench/bench_report.py [--repeats N] [--from-json]
(``--from-json`` reads reports/paper-table1.json instead of solving the example.)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "certificates" / "paper-table1" / "gains.yaml"
COMMITTED = ROOT / "reports" / "paper-table1.json"
TARGET = 2.0


def timed(fn: Callable[[], Any], repeats: int) -> tuple[float, float]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def document(from_json: bool) -> dict[str, Any]:
    from omnicert.report import read_result

    if from_json:
        return read_result(COMMITTED)
    from omnicert.input.load import load_spec
    from omnicert.pipeline import check
    from omnicert.pipeline.figure_data import figure_data

    t0 = time.perf_counter()
    result = check(load_spec(EXAMPLE))
    doc = result.to_dict() | {"figure_data": figure_data(result)}
    sys.stdout.write(f"(untimed: check + figure_data took {time.perf_counter() - t0:.1f} s)\n")
    return doc


_COLD = """
import sys, time, tempfile
from omnicert.report import read_result, render_reports
doc = read_result(sys.argv[1])
d = tempfile.mkdtemp()
t0 = time.perf_counter()
render_reports(doc, [d + "/r.html", d + "/r.pdf"])
print(time.perf_counter() - t0)
"""


def cold_both(doc: dict[str, Any]) -> float:
    from omnicert.report import dump_result

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "result.json"
        path.write_text(dump_result(doc), encoding="utf-8")
        out = subprocess.run(
            [sys.executable, "-c", _COLD, str(path)],
            check=True,
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--from-json", action="store_true")
    args = parser.parse_args()

    from omnicert.report import render_bytes, render_reports
    from omnicert.report.figures import render_figures

    doc = document(args.from_json)
    load = os.getloadavg()
    sys.stdout.write(
        f"python {sys.version.split()[0]}, {os.cpu_count()} cores, load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (other work slows every figure)\n"
    )
    render_bytes(doc, "html")  # warm the lazy imports before the warm timings
    render_bytes(doc, "pdf")
    with tempfile.TemporaryDirectory() as d:
        rows = [
            ("figures (7 SVG)", timed(lambda: render_figures(doc), args.repeats)),
            ("html, figures included", timed(lambda: render_bytes(doc, "html"), args.repeats)),
            ("pdf, figures included", timed(lambda: render_bytes(doc, "pdf"), args.repeats)),
            (
                "both (render_reports)",
                timed(lambda: render_reports(doc, [f"{d}/r.html", f"{d}/r.pdf"]), args.repeats),
            ),
        ]
        sizes = {p.suffix: p.stat().st_size for p in Path(d).iterdir()}
    cold = cold_both(doc)
    sys.stdout.write(f"\n{'step':<26}{'min [s]':>9}{'median [s]':>12}\n")
    for name, (lo, med) in rows:
        sys.stdout.write(f"{name:<26}{lo:>9.3f}{med:>12.3f}\n")
    sys.stdout.write(f"{'cold both (fresh python)':<26}{cold:>9.3f}{'':>12}\n")
    both = rows[-1][1][1]
    verdict = "meets" if max(both, cold) < TARGET else "MISSES"
    sys.stdout.write(
        f"\nboth formats: {both:.2f} s warm (median), {cold:.2f} s cold: {verdict} the "
        f"{TARGET:g} s target\n"
        f"sizes: html {sizes.get('.html', 0) / 1e3:.0f} kB, "
        f"pdf {sizes.get('.pdf', 0) / 1e3:.0f} kB; "
        f"result JSON {len(json.dumps(doc)) / 1e3:.0f} kB\n"
    )


if __name__ == "__main__":
    main()
