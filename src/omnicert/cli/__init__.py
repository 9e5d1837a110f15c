"""The ``omnicert`` command: argument parsing, exit codes and printing; nothing else.

Exit codes (docs/verdicts.md#exit-codes): 0 certified / valid / done, 1 refuted / invalid,
2 input error, 3 not certified, 4 internal error.  Every exception is caught here: an input
problem is one line on stderr with exit 2, anything unexpected is one line with exit 4, and
no traceback reaches the user (set OMNICERT_DEBUG=1 to see it).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TextIO

from omnicert._version import __version__
from omnicert.cli import examples as _examples
from omnicert.errors import InputError, exception_summary

if TYPE_CHECKING:
    from omnicert.core.spec import Spec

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
    from omnicert.analyses.registry import resolve_names  # light: no heavy imports

    names = [n.strip() for n in text.split(",") if n.strip()]
    try:
        resolve_names(names or [""])
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("''", "nothing")) from None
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


_EXAMPLES = {
    "omnicert": """examples:
  omnicert check certificates/paper-table1/gains.yaml
  omnicert check certificates/*/gains.yaml            # one line per file, the worst exit code
  omnicert check gains.yaml --format json --report review.pdf --certificate cert.json
  omnicert verify cert.json --spec gains.yaml
  omnicert sweep gains.yaml --vary trajectory.angular_rate=0.1:3:20 -o results/

documentation: docs/getting-started.md (exit codes: docs/verdicts.md#exit-codes)""",
    "check": """examples:
  omnicert check gains.yaml                          # the verdict and a table of analyses
  omnicert check a.yaml b.yaml                       # several files: one line each, a summary
  cat gains.yaml | omnicert check -                  # '-' reads the file from stdin
  omnicert check gains.yaml --analyses closed_form   # cheap: closed forms only
  omnicert check gains.yaml --strict                 # unit-slip warnings are input errors
  omnicert check gains.yaml --format json -o result.json --report report.html

exit: 0 certified, 1 refuted, 2 input error, 3 not certified, 4 internal error
(several files: the worst of them, in the order 4, 2, 1, 3, 0)""",
    "verify": """examples:
  omnicert verify certificates/paper-table1/certificate.json
  omnicert verify cert.json --spec gains.yaml        # VALID also means: every requirement proved

exit: 0 valid, 1 invalid (the failing element named), 2 unreadable file, 4 internal error""",
    "report": """examples:
  omnicert check gains.yaml --output r.json --figure-data
  omnicert report r.json -o report.pdf -o report.html""",
    "sweep": """examples:
  omnicert sweep gains.yaml --vary 'gains.K2*=0.25:2:15' --vary trajectory.angular_rate=0.1:3:20 \\
      -o results/
  omnicert sweep gains.yaml --vary robot.mass=5:15:11 --metric full -o mass/ --jobs 2""",
    "schema": """examples:
  omnicert schema > gains.schema.json                # the JSON Schema of gains.yaml
  omnicert schema --output > result.schema.json      # the JSON Schema of check's JSON output""",
}


class _VersionAction(argparse.Action):
    """``--version``: omnicert's version and those of the solver stack (no heavy imports)."""

    def __call__(self, parser: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> NoReturn:
        from omnicert.pipeline import versions

        stack = versions()
        others = ", ".join(f"{k} {v}" for k, v in stack.items() if k != "omnicert")
        sys.stdout.write(f"omnicert {stack['omnicert']} ({others})\n")
        raise SystemExit(0)


def _build_parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    parser = _Parser(
        prog="omnicert",
        description=(
            "Stability certificates for the passivity-based (ETEDPOF, eq. 29) tracking "
            "controller of a (3,0) omnidirectional robot."
        ),
        epilog=_EXAMPLES["omnicert"],
        formatter_class=raw,
    )
    parser.add_argument(
        "--version", action=_VersionAction, nargs=0, help="versions of omnicert and its solvers"
    )
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)

    p = sub.add_parser(
        "check",
        help="certify, refute or fail to certify gains.yaml files",
        epilog=_EXAMPLES["check"],
        formatter_class=raw,
    )
    p.add_argument("file", nargs="+", help="the gains.yaml files to check ('-': stdin)")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument(
        "--analyses",
        type=_analyses_arg,
        default=None,
        help="comma-separated groups or analyses: closed_form (closed_form_paper, "
        "closed_form_corrected), linearised, lmi, simulation (default: all)",
    )
    p.add_argument(
        "--verbose", "-v", action="store_true", help="every reason in full, with the paper's note"
    )
    p.add_argument(
        "--strict",
        action="store_true",
        help="treat plausibility warnings (unit slips, docs/input.md#plausibility) as input "
        "errors: exit 2, nothing solved or written",
    )
    p.add_argument("--output", "-o", help="write the JSON result to this file as well")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress messages")
    p.add_argument(
        "--certificate",
        metavar="FILE",
        help="write the LMI certificate file here: every proof made (rate, region, speed "
        "margins, torque bound), in exact rationals",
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

    r = sub.add_parser(
        "report",
        help="re-render a saved result as HTML or PDF, without solving",
        epilog=_EXAMPLES["report"],
        formatter_class=raw,
    )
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

    v = sub.add_parser(
        "verify",
        help="re-prove a certificate file in exact arithmetic",
        epilog=_EXAMPLES["verify"],
        formatter_class=raw,
    )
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
        epilog=_EXAMPLES["sweep"],
        formatter_class=raw,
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
        help="verdict: check's verdict with the least work (default); full: every number "
        "omnicert check reports (certified rate, speed margin)",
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
    w.add_argument(
        "--strict",
        action="store_true",
        help="treat a plausibility warning of the file or of any point as an input error "
        "(exit 2 before any work)",
    )

    t = sub.add_parser(
        "tune",
        help="search gains with the largest certified speed margin or decay rate, proved exactly",
        description=(
            "Tune the gains of FILE within bounds; its robot, trajectory, limits and "
            "requirements are the constraints (docs/howto/tune.md). Writes gains.yaml, "
            "certificate.json, report.html, convergence.svg and tune.json into DIR. The result "
            "is re-loaded from disk and checked from scratch before tune reports success. "
            "Exit: 0 tuned and certified, 2 input error, 3 no certified improvement, "
            "130 interrupted (the best proved point is kept; continue with --resume)."
        ),
        epilog="example:\n  omnicert tune gains.yaml --maximize speed_margin --budget 40 -o tuned/",
        formatter_class=raw,
    )
    t.add_argument("file", help="the gains.yaml to tune")
    t.add_argument(
        "--maximize",
        choices=("speed_margin", "decay_rate", "tracking_accuracy"),
        default="speed_margin",
        help="the certified objective (tracking_accuracy: not yet, omnicert check bounds it)",
    )
    t.add_argument("--structure", choices=("diagonal", "symmetric"), default="diagonal")
    t.add_argument("--bounds", metavar="FILE", help="per-gain [lo, hi] ranges (YAML)")
    t.add_argument("--budget", type=int, default=60, help="search evaluations (pipeline calls)")
    t.add_argument("--seed", type=int, default=0, help="seed of the search (reproducible)")
    t.add_argument(
        "--method",
        choices=("cma", "random"),
        default="cma",
        help="cma: CMA-ES over log-gains (default); random: the random-search baseline",
    )
    t.add_argument("--resume", action="store_true", help="continue from DIR/tune.json")
    t.add_argument("--output", "-o", required=True, metavar="DIR", help="the output folder")
    t.add_argument("--quiet", "-q", action="store_true", help="no progress bar")

    _examples.add_parser(sub)

    sc = sub.add_parser(
        "schema",
        help="print the JSON Schema of gains.yaml (or of check's output, or of input errors)",
        epilog=_EXAMPLES["schema"],
        formatter_class=raw,
    )
    sc.add_argument(
        "--output",
        dest="which",
        action="store_const",
        const="output",
        default="input",
        help="the JSON Schema of `check --format json` instead (docs/verdicts.md#json)",
    )
    sc.add_argument(
        "--errors",
        dest="which",
        action="store_const",
        const="errors",
        help="the JSON Schema of input errors under --format json",
    )
    return parser


def _progress(enabled: bool, stream: TextIO) -> Any:
    if not enabled or not stream.isatty():
        return None

    def say(message: str) -> None:
        stream.write(f"\r\033[K… {message}")
        stream.flush()

    return say


_COLOURS = {"certified": "green", "refuted": "red", "not_certified": "yellow"}


def _colour_ok(stream: TextIO) -> bool:
    """Colour only on a terminal, and never when NO_COLOR is set (no-color.org)."""
    return stream.isatty() and not os.environ.get("NO_COLOR")


def _verdict_line(kind: str, exit_code: int, stream: TextIO) -> str:
    text = f"VERDICT: {kind.replace('_', ' ').upper()} (exit {exit_code})"
    if not _colour_ok(stream):
        return text
    from rich.console import Console  # lazy: only on a terminal

    console = Console(file=io.StringIO(), force_terminal=True, color_system="standard")
    console.print(text, style=f"bold {_COLOURS.get(kind, 'magenta')}", end="")
    return console.file.getvalue()  # type: ignore[no-any-return]


def _text_report(result: Any, verbose: bool = False, stream: TextIO | None = None) -> str:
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
        if a.status.value != "skipped" or verbose:
            lines.append(f"- {a.name}: {a.reason}")
            note = a.record.get("why_unsound") if verbose else None
            if note:
                lines.append(f"  {note}")
        for q in a.record.get("qualifiers") or ():
            lines.append(f"  {a.name} is {q}")
    v = result.verdict
    lines += ["", _verdict_line(v.kind.value, v.exit_code, stream or sys.stdout)]
    lines += [f"  {r}" for r in v.reasons]
    return "\n".join(lines) + "\n"


#: Severity of exit codes when several files are checked: the worst one is the exit code.
_SEVERITY = {4: 4, 2: 3, 1: 2, 3: 1, 0: 0}


def _worst(codes: Sequence[int]) -> int:
    return max(codes, key=lambda c: _SEVERITY.get(c, 5)) if codes else 0


def _error_json(exc: InputError) -> dict[str, Any]:
    """The JSON error object of ``--format json`` (``omnicert schema --errors``)."""
    return {
        "schema_version": 1,
        "error": "input_error",
        "exit_code": EXIT_INPUT,
        "problems": [p.to_json() for p in exc.problems],
    }


def _report_input_error(exc: InputError) -> None:
    for problem in exc.problems:
        sys.stderr.write(problem.one_line() + "\n")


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


def _cmd_check(args: argparse.Namespace) -> int:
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
            _report_input_error(exc)
            codes.append(EXIT_INPUT)
            documents.append({"input": {"path": path}, **_error_json(exc)})
            if args.format != "json":
                sys.stdout.write(f"{path}: INPUT ERROR (exit 2): {exc.one_line()}\n")
            continue
        result = check(spec, args.analyses or ANALYSES)
        codes.append(result.verdict.exit_code)
        documents.append(result.to_json())
        if args.format != "json":
            v = result.verdict
            line = _verdict_line(v.kind.value, v.exit_code, sys.stdout).replace("VERDICT: ", "")
            sys.stdout.write(f"{path}: {line}: {v.reasons[0] if v.reasons else ''}\n")
    worst = _worst(codes)
    if args.format == "json":
        out = {"schema_version": 1, "exit_code": worst, "results": documents}
        sys.stdout.write(json.dumps(out, indent=2, allow_nan=False) + "\n")
    else:
        counts: dict[int, int] = {}
        for c in codes:
            counts[c] = counts.get(c, 0) + 1
        names = {0: "certified", 1: "refuted", 2: "input error", 3: "not certified", 4: "internal"}
        summary = ", ".join(f"{n} {names[c]}" for c, n in sorted(counts.items()))
        sys.stdout.write(f"{len(codes)} files: {summary}; exit {worst}\n")
    return worst


def _check_one(args: argparse.Namespace, path: str) -> int:
    from omnicert.files import write_atomic
    from omnicert.pipeline import ANALYSES, check

    for out, what in [(args.output, "--output"), (args.certificate, "--certificate")] + [
        (out, "--report") for out in args.report
    ]:
        if out:
            _check_output_path(out, what)
    if args.report:
        from omnicert.report import report_format

        for out in args.report:
            report_format(out)  # a bad suffix fails before any solving
    spec = _loaded(path, args.strict)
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
        sys.stdout.write(_text_report(result, args.verbose))
    return int(result.verdict.exit_code)


def _write_certificate(result: Any, path: str, document: dict[str, Any]) -> None:
    """``--certificate``: the file, the record that names it, and what the user should know."""
    from omnicert.api import write_certificate

    made = write_certificate(result, path)
    if made.note:
        sys.stderr.write(f"omnicert: {path}: {made.note}\n")
    if made.analysis is not None:
        document["analyses"][made.analysis]["certificate"] = path


def _cmd_verify(args: argparse.Namespace) -> int:
    from omnicert.certificate import read_certificate, verify_document
    from omnicert.input.load import load_spec, spec_from_document

    document = read_certificate(args.certificate)
    spec = load_spec(args.spec) if args.spec else None
    result = verify_document(
        document,
        lambda doc: spec_from_document(doc, file="<certificate spec>"),
        spec,
        file=args.certificate,
    )
    if args.format == "json":
        out = {
            "valid": result.valid,
            "reason": result.reason,
            "checks": list(result.checks),
            "covered": [c.to_json() for c in result.covered],
        }
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    else:
        for c in result.checks:
            sys.stdout.write(f"ok: {c}\n")
        for cov in result.covered:
            sys.stdout.write(f"covered: {cov.kind.value}: {cov.text} ({cov.proof}, {cov.method})\n")
        if result.valid:
            sys.stdout.write(f"VALID: {args.certificate}\n")
        else:
            sys.stdout.write(f"INVALID: {result.reason}\n")
    return 0 if result.valid else 1


def _cmd_report(args: argparse.Namespace) -> int:
    from omnicert.report import ReportOrigin, made_by, read_result, render_reports, report_format

    document = read_result(args.result)
    for out in args.output:
        _check_output_path(out, "report")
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


def _cmd_schema(args: argparse.Namespace) -> int:
    if args.which == "input":
        from omnicert.input.load import input_schema

        schema = input_schema()
    else:
        from omnicert.pipeline.schemas import error_schema, output_schema

        schema = output_schema() if args.which == "output" else error_schema()
    sys.stdout.write(json.dumps(schema, indent=2) + "\n")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from omnicert import sweeps as sweep

    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs", None, None, "", f"{args.jobs} workers", "a whole number ≥ 1")
    plan = sweep.plan_sweep(args.file, args.vary, args.metric, strict=args.strict)
    workers = args.jobs or os.cpu_count() or 1
    if args.dask:
        executor: sweep.Executor = sweep.dask_executor(args.dask, workers)
    else:
        executor = sweep.local_executor(workers)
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


def _cmd_tune(args: argparse.Namespace) -> int:
    from omnicert import tune

    options = tune.TuneOptions(
        file=args.file,
        output=args.output,
        objective=tune.Objective(args.maximize),
        structure=tune.Structure(args.structure),
        bounds=args.bounds,
        budget=args.budget,
        seed=args.seed,
        resume=args.resume,
        method=tune.Method(args.method),
        progress=not args.quiet,
    )
    outcome = tune.tune(options)
    sys.stdout.write(f"omnicert {__version__}: tune {args.file}: {outcome.message}\n")
    if outcome.exit_code == 130:
        sys.stderr.write(f"omnicert: tune interrupted; continue with --resume -o {args.output}\n")
    return outcome.exit_code


_COMMANDS = {
    "check": _cmd_check,
    "verify": _cmd_verify,
    "report": _cmd_report,
    "schema": _cmd_schema,
    "sweep": _cmd_sweep,
    "tune": _cmd_tune,
    "examples": _examples.run,
}


def _one_blas_thread_for_closed_forms(args: argparse.Namespace) -> None:
    """Start OpenBLAS with one thread on a check that runs only closed forms.

    numpy's OpenBLAS starts its thread pool when numpy is imported: about 45 ms of CPU time on
    2 cores, a seventh of ``omnicert check --analyses closed_form``
    (docs/methods/closed-forms.md#start-up).  The closed forms' linear algebra is on 3x3
    matrices, far below the sizes OpenBLAS splits between threads, so their results are the
    same.  A value the user set is kept; nothing changes once numpy is imported (an in-process
    caller) or for the other analyses.
    """
    if args.command != "check" or args.analyses is None or "numpy" in sys.modules:
        return
    from omnicert.analyses.registry import resolve_names

    if resolve_names(args.analyses) <= resolve_names("closed_form"):
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (never raises, except SystemExit of --help)."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else EXIT_INPUT
    if args.command is None:  # bare `omnicert`: help, as ruff and pytest do
        parser.print_help()
        return 0
    _one_blas_thread_for_closed_forms(args)
    try:
        return _COMMANDS[args.command](args)
    except InputError as exc:
        _report_input_error(exc)
        if getattr(args, "format", "text") == "json":
            sys.stdout.write(json.dumps(_error_json(exc), indent=2) + "\n")
        return EXIT_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("omnicert: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:
        if os.environ.get("OMNICERT_DEBUG"):
            traceback.print_exc()
        summary = exception_summary(exc, 500)
        sys.stderr.write(f"omnicert: internal error: {summary}\n")
        return EXIT_INTERNAL
