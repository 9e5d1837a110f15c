"""Regenerate every committed artefact, or check that they are current.

``python tools/regenerate.py`` writes, from the repository's own inputs:

- ``src/omnicert/examples/NAME/gains.yaml``: a copy of every ``certificates/NAME/gains.yaml``,
  the examples an installed omnicert ships (``omnicert examples``);
- ``certificates/NAME/certificate.json`` for every ``certificates/NAME/gains.yaml``: what
  ``omnicert check certificates/NAME/gains.yaml --certificate certificates/NAME/certificate.json``
  writes (the LMI certificate, exact; the case must certify);
- ``reports/paper-table1.json``: the result of ``check`` on ``certificates/paper-table1`` with
  the figure data (what ``omnicert check FILE --format json --output F`` writes once a report is
  asked for), and ``reports/paper-table1.html`` and ``.pdf`` rendered from that JSON as read
  back, so that ``tests/report/test_report_committed.py`` re-renders exactly the same text;
  the same for ``certificates/paper-payload`` (``reports/paper-payload.*``: the report of a spec
  with ``plant:``, with its robust figure and table).

``python tools/regenerate.py --check`` computes the same into a temporary folder and writes
nothing: it lists, in words, every committed artefact that is no longer what the code computes
(``tests/compare.py``: verdicts, statuses and words exactly, numbers within the tolerances that
have meaning for them, timings and versions aside), checks that every committed certificate
still verifies, and exits 1 when anything is stale.

Run it from anywhere, in an environment installed from the lock (``requirements/ci.lock``, see
README "Committed artefacts"): the tool says when the installed versions differ from it.  Paths
in the artefacts are relative to the repository root.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import re
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
LOCK = Path("requirements/ci.lock")
CERTIFICATES = Path("certificates")
REPORTS = Path("reports")
REPORT_CASE = "paper-table1"
#: Every case with a committed example report (the first is the one the report tests re-render).
REPORT_CASES = (REPORT_CASE, "paper-payload")

sys.path.insert(0, str(ROOT / "tests"))  # tests/compare.py: the comparison the guards use


def cases() -> list[str]:
    """The committed cases: every folder of certificates/ with a gains.yaml, sorted."""
    return sorted(p.parent.name for p in (ROOT / CERTIFICATES).glob("*/gains.yaml"))


def lock_mismatches() -> list[str]:
    """Installed distributions whose version differs from the lock's pin."""
    out = []
    for line in (ROOT / LOCK).read_text(encoding="utf-8").splitlines():
        m = re.match(r"([A-Za-z0-9_.\-]+)==([^\s\\;]+)", line)
        if not m:
            continue
        name, pinned = m.groups()
        try:
            have = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            have = "not installed"
        if have != pinned:
            out.append(f"{name} {have} (lock: {pinned})")
    return out


def write_certificate(case: str, target: Path) -> None:
    """``omnicert check`` of a case with ``--certificate target`` (the case must certify)."""
    gains = CERTIFICATES / case / "gains.yaml"
    proc = subprocess.run(
        [sys.executable, "-m", "omnicert", "check", str(gains), "--certificate", str(target)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0 or not (ROOT / target).exists():
        raise SystemExit(
            f"regenerate: {gains} did not certify (exit {proc.returncode}), so it has no "
            f"certificate:\n{proc.stdout}{proc.stderr}"
        )


def write_report(folder: Path, case: str = REPORT_CASE) -> list[Path]:
    """A case's result JSON with figure data, and its HTML and PDF, into ``folder``."""
    from omnicert.files import write_atomic
    from omnicert.input.load import load_spec
    from omnicert.pipeline import check
    from omnicert.pipeline.figure_data import figure_data
    from omnicert.report import ReportOrigin, dump_result, made_by, read_result, render_reports

    result = check(load_spec(CERTIFICATES / case / "gains.yaml"))
    document = result.to_dict() | {"figure_data": figure_data(result)}
    json_path = folder / f"{case}.json"
    write_atomic(json_path, dump_result(document))
    saved = made_by(read_result(json_path), ReportOrigin.SAVED_RESULT)  # as omnicert report does
    written = render_reports(saved, [folder / f"{case}.html", folder / f"{case}.pdf"])
    return [json_path, *written]


#: The examples shipped in the package (``omnicert examples``): copies of the cases' gains.yaml.
EXAMPLES = Path("src/omnicert/examples")


def example_copies() -> list[tuple[Path, Path]]:
    """(committed case file, packaged example) of every case."""
    return [(CERTIFICATES / c / "gains.yaml", EXAMPLES / c / "gains.yaml") for c in cases()]


def write_examples() -> list[Path]:
    """Copy every case's gains.yaml into the package's examples, and drop examples of none."""
    written = []
    keep = {packaged for _case, packaged in example_copies()}
    for old in (ROOT / EXAMPLES).glob("*/gains.yaml"):
        if old.relative_to(ROOT) not in keep:
            old.unlink()
            old.parent.rmdir()
    for case, packaged in example_copies():
        (ROOT / packaged).parent.mkdir(parents=True, exist_ok=True)
        (ROOT / packaged).write_bytes((ROOT / case).read_bytes())
        written.append(packaged)
    return written


def regenerate() -> list[Path]:
    """Write every committed artefact in place; returns the paths written."""
    written = write_examples()
    for case in cases():
        target = CERTIFICATES / case / "certificate.json"
        write_certificate(case, target)
        written.append(target)
    for case in REPORT_CASES:
        written += write_report(REPORTS, case)
    return written


def _verifies(path: Path, case: str) -> str | None:
    """None when ``omnicert verify`` proves the certificate against its gains.yaml, else why."""
    gains = CERTIFICATES / case / "gains.yaml"
    proc = subprocess.run(
        [sys.executable, "-m", "omnicert", "verify", str(path), "--spec", str(gains)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    return None if proc.returncode == 0 else (proc.stdout + proc.stderr).strip()


def stale() -> list[str]:
    """What is no longer current, one line each (empty when every artefact is current)."""
    from compare import ACROSS_RELEASES_IGNORED, RESULT_RULES, certificate_claim, differences

    def read(path: Path) -> Any:
        return json.loads((ROOT / path).read_text(encoding="utf-8"))

    problems = [
        f"{packaged}: is not a copy of {case}"
        for case, packaged in example_copies()
        if not (ROOT / packaged).is_file()
        or (ROOT / packaged).read_bytes() != (ROOT / case).read_bytes()
    ]
    with tempfile.TemporaryDirectory(prefix="omnicert-regenerate-") as tmp:
        # The fresh certificates must name their input as the committed ones do: the input's
        # path relative to the root, so they are written from the root into an absolute folder.
        for case in cases():
            committed = CERTIFICATES / case / "certificate.json"
            why = _verifies(committed, case)
            if why is not None:
                problems.append(f"{committed}: no longer verifies: {why}")
            fresh = Path(tmp) / f"{case}.json"
            write_certificate(case, fresh)
            problems += [
                f"{committed}: claim.{line}"
                for line in differences(
                    certificate_claim(read(committed)), certificate_claim(read(fresh))
                )
            ]
        for case in REPORT_CASES:
            committed_report = REPORTS / f"{case}.json"
            fresh_report = write_report(Path(tmp), case)[0]
            problems += [
                f"{committed_report}: {line}"
                for line in differences(
                    read(committed_report),
                    read(fresh_report),
                    rules=RESULT_RULES,
                    ignore=ACROSS_RELEASES_IGNORED,
                )
            ]
    return problems


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: regenerate (default) or ``--check``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--check", action="store_true", help="write nothing; list what is stale, exit 1 if any"
    )
    args = parser.parse_args(argv)
    os.chdir(ROOT)
    mismatched = lock_mismatches()
    if mismatched:
        sys.stderr.write(
            f"regenerate: warning: the installed versions are not those of {LOCK} "
            f"(pip install -r {LOCK}): " + ", ".join(mismatched) + "\n"
        )
    if args.check:
        problems = stale()
        for line in problems:
            sys.stdout.write(f"stale: {line}\n")
        sys.stdout.write(
            f"{len(problems)} differences; run `python tools/regenerate.py` if intended\n"
            if problems
            else "every committed artefact is current\n"
        )
        return 1 if problems else 0
    for path in regenerate():
        sys.stdout.write(f"wrote {path}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
