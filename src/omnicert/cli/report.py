"""``omnicert report``: re-render a saved result as HTML or PDF, without solving.

A result written with ``--figure-data`` draws every figure (docs/verdicts.md#speed-margin).
"""

from __future__ import annotations

import argparse
import sys

from omnicert.cli.outputs import check_output_path

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    """Render ``args.result`` to every ``args.output``; 0 when written."""
    from omnicert.report import ReportOrigin, made_by, read_result, render_reports, report_format

    document = read_result(args.result)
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
