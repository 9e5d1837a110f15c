"""What ``omnicert`` prints: the table of analyses, verdict lines, progress and input errors.

The table and the progress display are drawn by rich, imported only when one is drawn (so that
``omnicert --help`` stays fast).  On a terminal the table has a ruled header and coloured
results, and ``check`` shows a live progress line on stderr; piped, the table is plain aligned
text and there is no progress display.  Colour only on a terminal, and never with NO_COLOR set.
An input error is one line on stderr per problem, and under ``--format json`` also the JSON
error object on stdout (docs/verdicts.md#input-errors).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TextIO

from omnicert._version import __version__
from omnicert.analyses.records import ClosedFormPaperRecord
from omnicert.cli.exits import EXIT_INPUT
from omnicert.errors import InputError

__all__ = [
    "analysis_table",
    "error_json",
    "print_input_error",
    "progress_display",
    "text_report",
    "verdict_line",
]


@contextlib.contextmanager
def progress_display(enabled: bool, stream: TextIO) -> Iterator[Callable[[str], None] | None]:
    """A live progress line on ``stream`` (a spinner, the current step, the time elapsed).

    Yields the callback that names the current step, or None when ``enabled`` is false or
    ``stream`` is not a terminal.  The line is erased when the block ends.
    """
    if not enabled or not stream.isatty():
        yield None
        return
    from rich.console import Console  # lazy: only on a terminal
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        TimeElapsedColumn(),
        console=Console(file=stream),
        transient=True,
    ) as bar:
        task = bar.add_task("checking", total=None)

        def say(message: str) -> None:
            bar.update(task, description=message)

        yield say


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


#: Colours of an analysis' result in the table on a terminal.
_STATUS_STYLES = {
    "certified": "green",
    "refuted": "red",
    "not_certified": "yellow",
    "failed": "magenta",
    "skipped": "dim",
}


def analysis_table(rows: Sequence[Sequence[str]], stream: TextIO) -> list[str]:
    """The lines of the table of analyses (name, sound, result, margin) for ``stream``.

    On a terminal: a ruled header, the results coloured (unless NO_COLOR), at most the
    terminal's width.  Otherwise: plain columns two spaces apart, never wrapped, no escapes.
    """
    from rich import box  # lazy: the table is the first thing drawn
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    terminal = stream.isatty()
    colour = _colour_ok(stream)
    table = Table(
        box=box.SIMPLE_HEAD if terminal else None,
        show_edge=False,
        pad_edge=False,
        header_style="bold" if colour else "",
    )
    for header in ("analysis", "sound", "result"):
        table.add_column(header, no_wrap=True)
    table.add_column("margin", overflow="fold")
    for name, sound, status, margin in rows:
        style = _STATUS_STYLES.get(status, "") if colour else ""
        table.add_row(Text(name), Text(sound), Text(status, style=style), Text(margin))
    width = shutil.get_terminal_size().columns if terminal else 10_000
    console = Console(
        file=io.StringIO(),
        width=width,
        force_terminal=colour,
        color_system="standard" if colour else None,
        no_color=not colour,
        highlight=False,
    )
    console.print(table)
    text: str = console.file.getvalue()
    return [line.rstrip() for line in text.splitlines() if line.strip()]


def text_report(result: Any, verbose: bool = False, stream: TextIO | None = None) -> str:
    """The terminal report of one check: the table of analyses, their reasons, the verdict."""
    stream = stream or sys.stdout
    spec = result.spec
    ref = spec.trajectory
    lines = [
        f"omnicert {__version__}: {spec.name} ({spec.source.path})",
        f"reference: {ref.describe()}; n* = {ref.sup_speed_norm:.6g}, "
        f"ρ* = {ref.sup_planar_speed:.6g} m/s, sup|φ̇*| = {ref.sup_yaw_rate:.6g} rad/s",
        "",
    ]
    rows = [(a.name, "yes" if a.sound else "no", a.status.value, a.margin) for a in result.analyses]
    lines += analysis_table(rows, stream)
    lines.append("")
    for a in result.analyses:
        if a.status.value != "skipped" or verbose:
            lines.append(f"- {a.name}: {a.reason}")
            note = a.record.why_unsound if isinstance(a.record, ClosedFormPaperRecord) else None
            if note and verbose:
                lines.append(f"  {note}")
        for q in a.record.qualifiers or ():
            lines.append(f"  {a.name} is {q}")
    v = result.verdict
    lines += ["", verdict_line(v.kind.value, v.exit_code, stream)]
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
