"""The ``omnicert`` command line: the parser, the dispatch to each command, and the exit code.

Exit codes (docs/verdicts.md#exit-codes): 0 certified / valid / done, 1 refuted / invalid,
2 input error, 3 not certified, 4 internal error.  Every exception is caught here: an input
problem is one line on stderr with exit 2, anything unexpected is one line with exit 4, and
no traceback reaches the user (set OMNICERT_DEBUG=1 to see it).  Each command's module
(:mod:`omnicert.cli.check`, ...) is imported only when it runs, so that ``omnicert --help``
imports nothing heavy (docs/methods/closed-forms.md#start-up).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from omnicert.cli.exits import EXIT_INPUT, EXIT_INTERNAL
from omnicert.cli.text import error_json, print_input_error
from omnicert.errors import InputError, exception_summary

__all__ = ["main"]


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
    """``--version``: omnicert's version and those of the solver stack (importlib.metadata)."""

    def __call__(self, parser: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> NoReturn:
        from omnicert.pipeline.versions import versions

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
        help="the certified objective (tracking_accuracy: the robust bound over plant:, minimised)",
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

    from omnicert.cli import examples

    examples.add_parser(sub)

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


#: The commands; each is the module ``omnicert.cli.<command>`` with a ``run(args) -> int``.
_COMMANDS = ("check", "verify", "report", "schema", "sweep", "tune", "examples")


def _command(name: str) -> Callable[[argparse.Namespace], int]:
    """The ``run`` of command ``name``, imported now (module docstring)."""
    if name not in _COMMANDS:
        raise ValueError(f"unknown command {name!r}")
    run: Callable[[argparse.Namespace], int] = importlib.import_module(f"omnicert.cli.{name}").run
    return run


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
        return _command(args.command)(args)
    except InputError as exc:
        print_input_error(exc)
        if getattr(args, "format", "text") == "json":
            sys.stdout.write(json.dumps(error_json(exc), indent=2) + "\n")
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
