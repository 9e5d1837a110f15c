"""``omnicert check``: one file (the table, ``--output``, ``--certificate``, ``--report``), or more.

Several files give one line each and a summary; the exit code is the worst of theirs
(:func:`omnicert.cli.exits.worst_exit_code`, docs/verdicts.md#exit-codes).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING, Any

from omnicert._version import SCHEMA_VERSION
from omnicert.cli.exits import EXIT_INPUT, exit_summary, worst_exit_code
from omnicert.cli.outputs import check_output_path
from omnicert.cli.text import (
    error_json,
    print_input_error,
    progress_display,
    text_report,
    verdict_line,
)
from omnicert.errors import InputError

if TYPE_CHECKING:
    from omnicert.core.spec import Spec

__all__ = ["run"]


def _loaded(path: str, strict: bool) -> Spec:
    """The spec of ``path``; its warnings on stderr, or with ``strict`` as an input error."""
    from omnicert.errors import warnings_error
    from omnicert.input.load import load_spec

    spec = load_spec(path)
    if strict and spec.warnings:
        raise warnings_error(spec.warnings)
    for w in spec.warnings:
        sys.stderr.write(w.one_line("warning") + "\n")
    return spec


def run(args: argparse.Namespace) -> int:
    """Check every file of ``args.file``; the exit code (of several files, the worst)."""
    if len(args.file) == 1:
        return _check_one(args, args.file[0])
    for flag in ("output", "certificate"):
        if getattr(args, flag):
            raise InputError(
                f"--{flag}", None, None, "", "names one file", "one gains.yaml with --" + flag
            )
    if args.report:
        raise InputError("--report", None, None, "", "names one file", "one gains.yaml")
    from omnicert.pipeline import ANALYSES, check

    codes: list[int] = []
    documents: list[dict[str, Any]] = []
    for path in args.file:
        try:
            spec = _loaded(path, args.strict)
        except InputError as exc:
            print_input_error(exc)
            codes.append(EXIT_INPUT)
            documents.append({"input": {"path": path}, **error_json(exc)})
            if args.format != "json":
                sys.stdout.write(f"{path}: INPUT ERROR (exit 2): {exc.one_line()}\n")
            continue
        result = check(spec, args.analyses or ANALYSES)
        codes.append(result.verdict.exit_code)
        documents.append(result.to_dict())
        if args.format != "json":
            v = result.verdict
            line = verdict_line(v.kind.value, v.exit_code, sys.stdout).replace("VERDICT: ", "")
            sys.stdout.write(f"{path}: {line}: {v.reasons[0] if v.reasons else ''}\n")
    worst = worst_exit_code(codes)
    if args.format == "json":
        out = {"schema_version": SCHEMA_VERSION, "exit_code": worst, "results": documents}
        sys.stdout.write(json.dumps(out, indent=2, allow_nan=False) + "\n")
    else:
        sys.stdout.write(exit_summary(codes) + "\n")
    return worst


def _check_one(args: argparse.Namespace, path: str) -> int:
    from omnicert.files import write_atomic
    from omnicert.pipeline import ANALYSES, check

    for out, what in [(args.output, "--output"), (args.certificate, "--certificate")] + [
        (out, "--report") for out in args.report
    ]:
        if out:
            check_output_path(out, what)
    if args.report:
        from omnicert.report import report_format

        for out in args.report:
            report_format(out)  # a bad suffix fails before any solving
    spec = _loaded(path, args.strict)
    figures = None
    with progress_display(not args.quiet, sys.stderr) as say:
        result = check(spec, args.analyses or ANALYSES, progress=say)
        # Figure data costs a Floquet run and LMI solves per speed factor: only for a consumer.
        if args.report or (args.figure_data and args.output):
            from omnicert.pipeline.figure_data import figure_data

            figures = figure_data(result, progress=say)
    document = result.to_dict()
    if args.certificate:
        _write_certificate(result, args.certificate, document)
    full = document if figures is None else {**document, "figure_data": figures}
    if args.report:
        from omnicert.report import ReportOrigin, made_by, render_reports

        render_reports(made_by(full, ReportOrigin.CHECK), args.report)
        for out in args.report:
            sys.stderr.write(f"omnicert: wrote {out}\n")
    payload = json.dumps(document, indent=2, sort_keys=False, allow_nan=False) + "\n"
    if args.output:
        if full is document:
            write_atomic(args.output, payload)
        else:
            from omnicert.report import dump_result

            write_atomic(args.output, dump_result(full))
    if args.format == "json":
        sys.stdout.write(payload)
    else:
        sys.stdout.write(text_report(result, args.verbose, sys.stdout))
    return int(result.verdict.exit_code)


def _write_certificate(result: Any, path: str, document: dict[str, Any]) -> None:
    """``--certificate``: the file, the record that names it, and what the user should know."""
    from omnicert.api import write_certificate

    made = write_certificate(result, path)
    if made.note:
        sys.stderr.write(f"omnicert: {path}: {made.note}\n")
    if made.analysis is not None:
        document["analyses"][made.analysis]["certificate"] = path
