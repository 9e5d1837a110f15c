"""The ``omnicert`` command: argument parsing, exit codes and printing; nothing else.

Exit codes (docs/verdicts.md#exit-codes): 0 certified / valid / done, 1 refuted / invalid,
2 input error, 3 not certified, 4 internal error.  Every exception is caught here: an input
problem is one line on stderr with exit 2, anything unexpected is one line with exit 4, and
no traceback reaches the user (set OMNICERT_DEBUG=1 to see it).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

from omnicert import __version__
from omnicert.errors import InputError

__all__ = ["main"]

EXIT_INPUT = 2
EXIT_INTERNAL = 4


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as exit 2 and one line (as for any input error)."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_INPUT)


def _analyses_arg(text: str) -> list[str]:
    from omnicert.pipeline import ANALYSES  # light: no heavy imports at module level

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"no analysis named (allowed: {', '.join(ANALYSES)})")
    for n in names:
        if n not in ANALYSES:
            raise argparse.ArgumentTypeError(
                f"unknown analysis {n!r} (allowed: {', '.join(ANALYSES)})"
            )
    return names


def _check_output_path(path: str, what: str) -> None:
    """Fail fast (exit 2) on an output path that cannot be written, before any work."""
    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    if target.is_dir():
        raise InputError(path, None, None, "", f"{what} is a directory", "a file path")
    if not parent.is_dir():
        raise InputError(
            path, None, None, "", f"the folder of the {what} does not exist", "an existing folder"
        )
    if not os.access(parent, os.W_OK):
        raise InputError(path, None, None, "", f"the folder of the {what} is not writable")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="omnicert",
        description=(
            "Stability certificates for the passivity-based (ETEDPOF, eq. 29) tracking "
            "controller of a (3,0) omnidirectional robot."
        ),
    )
    parser.add_argument("--version", action="version", version=f"omnicert {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("check", help="certify, refute or fail to certify a gains.yaml")
    p.add_argument("file", help="the gains.yaml to check")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument(
        "--analyses",
        type=_analyses_arg,
        default=None,
        help="comma-separated: closed_form, linearised, lmi, simulation (default: all)",
    )
    p.add_argument("--output", "-o", help="write the JSON result to this file as well")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress messages")
    p.add_argument(
        "--certificate", metavar="FILE", help="write the LMI certificate (exact rationals) here"
    )
    p.add_argument(
        "--report",
        metavar="OUT",
        action="append",
        default=[],
        help="write the stability report to OUT (.html or .pdf; may be repeated)",
    )
    p.add_argument(
        "--figure-data",
        action="store_true",
        help="compute the report's figure data and include it in --output (for omnicert report)",
    )

    r = sub.add_parser("report", help="re-render a saved result as HTML or PDF, without solving")
    r.add_argument(
        "result", help="a result written by `omnicert check --output R.json --report ...`"
    )
    r.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        action="append",
        required=True,
        help="the report to write (.html or .pdf; may be repeated)",
    )

    v = sub.add_parser("verify", help="re-prove a certificate file in exact arithmetic")
    v.add_argument("certificate", help="a certificate written by `omnicert check --certificate`")
    v.add_argument("--spec", help="the gains.yaml it must be about (default: the one it stores)")
    v.add_argument("--format", choices=("text", "json"), default="text")

    w = sub.add_parser(
        "sweep",
        help="check a grid of variants of a gains.yaml (maps of verdict, rate, speed margin)",
        description=(
            "Vary numeric fields of FILE over a cartesian grid and check every point. "
            "PATH is a dotted path into the file: gains.K2[0] (one entry of a diagonal gain), "
            "gains.K2[0][1] (both symmetric entries of a full gain), gains.K2* (scale the whole "
            "gain), trajectory.angular_rate, robot.mass, requirements.min_decay_rate, ... "
            "VALUES is lo:hi:n (n exact rationals lo + i(hi-lo)/(n-1)), lo:hi:n:log, or a list "
            "a,b,c. Every point is validated before any work starts. Writes rows.jsonl (the "
            "journal), rows.parquet, rows.csv, sweep.json and report.html into the folder. "
            "Exit: 0 every point certified, 1 some point refuted, 2 input error, 3 otherwise, "
            "4 internal error; 130 when interrupted (continue with --resume)."
        ),
    )
    w.add_argument("file", help="the gains.yaml to vary")
    w.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="PATH=VALUES",
        help="an axis of the grid (repeat for more axes; the first varies slowest)",
    )
    w.add_argument("--output", "-o", required=True, metavar="DIR", help="the output folder")
    w.add_argument(
        "--metric",
        choices=("verdict", "full"),
        default="verdict",
        help="verdict: one exactly verified LMI solve at the required rate per point "
        "(default); full: omnicert check's certified rate and speed margin",
    )
    w.add_argument(
        "--jobs", "-j", type=int, default=None, help="local worker processes (default: all cores)"
    )
    w.add_argument(
        "--dask",
        metavar="ADDRESS",
        default=None,
        help="run on a Dask cluster: tcp://host:port, or 'local' for a local cluster "
        "(needs the omnicert[cluster] extra)",
    )
    w.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep in DIR; recompute nothing it holds",
    )
    w.add_argument("--quiet", "-q", action="store_true", help="no progress bar")

    sub.add_parser("schema", help="print the JSON Schema of gains.yaml")
    return parser


def _progress(enabled: bool, stream: TextIO) -> Any:
    if not enabled or not stream.isatty():
        return None

    def say(message: str) -> None:
        stream.write(f"\r\033[K… {message}")
        stream.flush()

    return say


def _text_report(result: Any) -> str:
    spec = result.spec
    ref = spec.trajectory
    lines = [
        f"omnicert {__version__}: {spec.name} ({spec.source.path})",
        f"reference: {ref.describe()}; n* = {ref.sup_speed_norm:.6g}, "
        f"ρ* = {ref.sup_planar_speed:.6g} m/s, sup|φ̇*| = {ref.sup_yaw_rate:.6g} rad/s",
        "",
    ]
    rows = [("analysis", "sound", "result", "margin")]
    for a in result.analyses:
        rows.append((a.name, "yes" if a.sound else "no", a.status.value, a.margin))
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        lines.append("  ".join(r[i].ljust(widths[i]) for i in range(3)) + "  " + r[3])
    lines.append("")
    for a in result.analyses:
        if a.status.value != "skipped":
            lines.append(f"- {a.name}: {a.reason}")
    for w in spec.warnings:
        lines.append(f"warning: {w}")
    v = result.verdict
    lines += ["", f"VERDICT: {v.kind.value.replace('_', ' ').upper()} (exit {v.exit_code})"]
    lines += [f"  {r}" for r in v.reasons]
    return "\n".join(lines) + "\n"


def _cmd_check(args: argparse.Namespace) -> int:
    from omnicert.files import write_atomic
    from omnicert.load import load_spec
    from omnicert.pipeline import ANALYSES, check

    for path, what in [(args.output, "--output"), (args.certificate, "--certificate")] + [
        (out, "--report") for out in args.report
    ]:
        if path:
            _check_output_path(path, what)
    if args.report:
        from omnicert.report import report_format

        for out in args.report:
            report_format(out)  # a bad suffix fails before any solving
    spec = load_spec(args.file)
    say = _progress(not args.quiet, sys.stderr)
    result = check(spec, args.analyses or ANALYSES, progress=say)
    document = result.to_json()
    if args.certificate:
        _write_certificate(result, args.certificate, document)
    full = document
    # Figure data costs a Floquet run and LMI solves per speed factor: only for a consumer.
    if args.report or (args.figure_data and args.output):
        from omnicert.pipeline import figure_data

        full = dict(document)
        full["figure_data"] = figure_data(result, progress=say)
    if say is not None:
        sys.stderr.write("\r\033[K")
    if args.report:
        from omnicert.report import render_reports

        render_reports(full, args.report)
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
        sys.stdout.write(_text_report(result))
    return int(result.verdict.exit_code)


def _write_certificate(result: Any, path: str, document: dict[str, Any]) -> None:
    from omnicert.certificate import (
        certificate_document,
        periodic_certificate_document,
        write_certificate,
    )

    lmi = result.analysis("lmi")
    if lmi is None:
        return
    periodic = lmi.data.get("periodic_certificate")
    common = lmi.data.get("certificate")
    if lmi.record.get("method") == "periodic" and periodic is not None:
        doc = periodic_certificate_document(result.spec, periodic, result.versions)
    elif common is not None:
        doc = certificate_document(result.spec, common, result.versions)
    else:
        sys.stderr.write(
            f"omnicert: no LMI certificate to write to {path} (the LMI did not certify)\n"
        )
        return
    write_certificate(path, doc)
    document["analyses"]["lmi"]["certificate"] = path


def _cmd_verify(args: argparse.Namespace) -> int:
    from omnicert.certificate import read_certificate, verify_document
    from omnicert.load import load_spec, spec_from_document

    document = read_certificate(args.certificate)
    spec = load_spec(args.spec) if args.spec else None
    result = verify_document(
        document,
        lambda doc: spec_from_document(doc, file="<certificate spec>"),
        spec,
        file=args.certificate,
    )
    if args.format == "json":
        out = {"valid": result.valid, "reason": result.reason, "checks": list(result.checks)}
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    else:
        for c in result.checks:
            sys.stdout.write(f"ok: {c}\n")
        if result.valid:
            sys.stdout.write(f"VALID: {args.certificate}\n")
        else:
            sys.stdout.write(f"INVALID: {result.reason}\n")
    return 0 if result.valid else 1


def _cmd_report(args: argparse.Namespace) -> int:
    from omnicert.report import read_result, render_reports, report_format

    document = read_result(args.result)
    for out in args.output:
        _check_output_path(out, "report")
        report_format(out)
    if not document.get("figure_data"):
        sys.stderr.write(
            f"omnicert: {args.result} has no figure data: only the det P and speed-margin "
            "figures are drawn (write it with omnicert check --output R.json --figure-data)\n"
        )
    render_reports(document, args.output)
    for out in args.output:
        sys.stderr.write(f"omnicert: wrote {out}\n")
    return 0


def _cmd_schema(args: argparse.Namespace) -> int:
    from omnicert.load import input_schema

    sys.stdout.write(json.dumps(input_schema(), indent=2) + "\n")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from omnicert import sweep

    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs", None, None, "", f"{args.jobs} workers", "a whole number ≥ 1")
    plan = sweep.plan_sweep(args.file, args.vary, args.metric)
    workers = args.jobs or os.cpu_count() or 1
    if args.dask:
        executor: sweep.Executor = sweep.dask_executor(args.dask, workers)
    else:
        executor = sweep.JoblibExecutor(workers)
    try:
        with sweep.interrupt_on_sigterm(), sweep.progress_display(not args.quiet) as bar:
            outcome = sweep.run_sweep(
                plan, args.output, executor=executor, resume=args.resume, progress=bar
            )
    except sweep.SweepInterrupted as exc:
        sys.stderr.write(
            f"omnicert: sweep interrupted after {exc.done} of {exc.total} points; "
            f"continue with: omnicert sweep ... -o {exc.folder} --resume\n"
        )
        return 130
    finally:
        executor.close()
    counts = ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in outcome.counts.items() if n)
    shape = " x ".join(str(n) for n in plan.shape)
    sys.stdout.write(
        f"omnicert {__version__}: sweep of {plan.size} points ({shape}) of {plan.file}, "
        f"metric {plan.metric}\n"
        f"{counts}; {outcome.computed} computed in {outcome.seconds:.3g} s\n"
        f"wrote {os.path.join(outcome.folder, sweep.FILES['parquet'])}, "
        f"{sweep.FILES['csv']}, {sweep.FILES['meta']}, {sweep.FILES['report']}\n"
        f"EXIT {outcome.exit_code}\n"
    )
    return outcome.exit_code


_COMMANDS = {
    "check": _cmd_check,
    "verify": _cmd_verify,
    "report": _cmd_report,
    "schema": _cmd_schema,
    "sweep": _cmd_sweep,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (never raises, except SystemExit of --help)."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else EXIT_INPUT
    try:
        return _COMMANDS[args.command](args)
    except InputError as exc:
        sys.stderr.write(exc.one_line() + "\n")
        return EXIT_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("omnicert: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:
        if os.environ.get("OMNICERT_DEBUG"):
            traceback.print_exc()
        summary = " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
        sys.stderr.write(f"omnicert: internal error: {summary}\n")
        return EXIT_INTERNAL
