"""Time ``omnicert verify`` on the committed certificates (in process, imports excluded).

For each ``certificates/*/certificate.json`` with its ``gains.yaml``: the spec is loaded and the
file read once, then :func:`omnicert.certificate.verify_document` is timed ``--repeats`` times
(best and median reported), and a whole ``python -m omnicert verify --spec`` process once.

Usage::

    python bench/bench_verify.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from omnicert.certificate import read_certificate, verify_document
from omnicert.input.load import load_spec, spec_from_document

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Print one line per committed certificate."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    header = ("certificate", "method", "best [s]", "median [s]", "process [s]")
    print(f"{header[0]:<22} {header[1]:<9} {header[2]:>9} {header[3]:>11} {header[4]:>12}")
    for folder in sorted((ROOT / "certificates").iterdir()):
        cert, gains = folder / "certificate.json", folder / "gains.yaml"
        if not cert.exists():
            continue
        spec = load_spec(gains)
        doc = read_certificate(cert)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            result = verify_document(doc, spec_from_document, spec)
            times.append(time.perf_counter() - t0)
            assert result.valid, result.reason
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "omnicert", "verify", str(cert), "--spec", str(gains)],
            check=True,
            capture_output=True,
            cwd=ROOT,
        )
        process = time.perf_counter() - t0
        print(
            f"{folder.name:<22} {doc['method']:<9} {min(times):9.3f} "
            f"{statistics.median(times):11.3f} {process:12.3f}"
        )


if __name__ == "__main__":
    main()
