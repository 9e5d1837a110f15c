"""Regenerate the committed example reports: ``python tests/report/regenerate.py``.

Writes, from ``certificates/paper-table1/gains.yaml``:

- ``reports/paper-table1.json``: the result of ``check`` with the figure data (what
  ``omnicert check FILE --format json --output F`` writes once a report is asked for);
- ``reports/paper-table1.html`` and ``reports/paper-table1.pdf``, rendered from that JSON as
  read back, as ``omnicert report`` renders it (the footer says so), so that
  ``test_report_committed.py`` re-renders exactly the same text from it.

Run it from anywhere; paths in the result are relative to the repository root.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = Path("certificates/paper-table1/gains.yaml")
REPORTS = Path("reports")
STEM = "paper-table1"


def regenerate() -> list[Path]:
    from omnicert.files import write_atomic
    from omnicert.load import load_spec
    from omnicert.pipeline import check, figure_data
    from omnicert.report import ReportOrigin, dump_result, made_by, read_result, render_reports

    os.chdir(ROOT)
    result = check(load_spec(EXAMPLE))
    document = result.to_json() | {"figure_data": figure_data(result)}
    json_path = REPORTS / f"{STEM}.json"
    write_atomic(json_path, dump_result(document))
    saved = made_by(read_result(json_path), ReportOrigin.SAVED_RESULT)  # as omnicert report does
    written = render_reports(saved, [REPORTS / f"{STEM}.html", REPORTS / f"{STEM}.pdf"])
    return [json_path, *written]


if __name__ == "__main__":
    for path in regenerate():
        sys.stdout.write(f"wrote {path}\n")
