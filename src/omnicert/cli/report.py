"""``omnicert report``: re-render a saved result as HTML or PDF, without solving.

A result written with ``--figure-data`` draws every figure (docs/verdicts.md#speed-margin).  A
result of an earlier output schema (version 1: ``spec`` as JSON text) is read in its current
form (:func:`omnicert.pipeline.result.upgrade_result`).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from omnicert.cli.outputs import check_output_path
from omnicert.errors import InputError

__all__ = ["run"]


def _read(path: str) -> dict[str, Any]:
    """The saved result at ``path``, a version-1 one in its version-2 form."""
    from omnicert.report import read_result

    try:
        return read_result(path)
    except InputError as exc:
        if exc.field != "schema_version":
            raise
        import json
        from pathlib import Path

        from omnicert.pipeline.result import upgrade_result

        # read_result got as far as the version: the file is readable JSON.
        document = json.loads(Path(path).read_text(encoding="utf-8"))
        if document.get("schema_version") != 1:
            raise
        return upgrade_result(document)


def run(args: argparse.Namespace) -> int:
    """Render ``args.result`` to every ``args.output``; 0 when written."""
    from omnicert.report import ReportOrigin, made_by, render_reports, report_format

    document = _read(args.result)
    for out in args.output:
        check_output_path(out, "report")
        report_format(out)
    if not document.get("figure_data"):
        sys.stderr.write(
            f"omnicert: {args.result} has no figure data: only the det P and speed-margin "
            "figures are drawn (write it with omnicert check --output R.json --figure-data)\n"
        )
    render_reports(made_by(document, ReportOrigin.SAVED_RESULT), args.output)
    for out in args.output:
        sys.stderr.write(f"omnicert: wrote {out}\n")
    return 0
