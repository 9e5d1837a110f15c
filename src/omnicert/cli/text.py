"""What ``omnicert`` prints: the table of analyses, verdict lines, progress and input errors.

Colour only on a terminal, and never with NO_COLOR set; an input error is one line on stderr
per problem, and under ``--format json`` also the JSON error object on stdout
(docs/verdicts.md#input-errors).
"""

from __future__ import annotations

import io
import os
import sys
from typing import Any, TextIO

from omnicert._version import __version__
from omnicert.cli.exits import EXIT_INPUT
from omnicert.errors import InputError

__all__ = ["error_json", "print_input_error", "progress_printer", "text_report", "verdict_line"]


def progress_printer(enabled: bool, stream: TextIO) -> Any:
    """A progress callback that rewrites one line of ``stream``; None if disabled or not a tty."""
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


def verdict_line(kind: str, exit_code: int, stream: TextIO) -> str:
    """``VERDICT: CERTIFIED (exit 0)``, coloured when ``stream`` takes colour."""
    text = f"VERDICT: {kind.replace('_', ' ').upper()} (exit {exit_code})"
    if not _colour_ok(stream):
        return text
    from rich.console import Console  # lazy: only on a terminal

    console = Console(file=io.StringIO(), force_terminal=True, color_system="standard")
    console.print(text, style=f"bold {_COLOURS.get(kind, 'magenta')}", end="")
    return console.file.getvalue()  # type: ignore[no-any-return]


def text_report(result: Any, verbose: bool = False, stream: TextIO | None = None) -> str:
    """The terminal report of one check: the table of analyses, their reasons, the verdict."""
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
    lines += ["", verdict_line(v.kind.value, v.exit_code, stream or sys.stdout)]
    lines += [f"  {r}" for r in v.reasons]
    return "\n".join(lines) + "\n"


def error_json(exc: InputError) -> dict[str, Any]:
    """The JSON error object of ``--format json`` (``omnicert schema --errors``)."""
    return {
        "schema_version": 1,
        "error": "input_error",
        "exit_code": EXIT_INPUT,
        "problems": [p.to_dict() for p in exc.problems],
    }


def print_input_error(exc: InputError) -> None:
    """Every problem of an input error on stderr, one line each."""
    for problem in exc.problems:
        sys.stderr.write(problem.one_line() + "\n")
