"""The terminal table and the progress display of ``omnicert check``, drawn by rich.

Piped (what tests and scripts see) the table is plain columns two spaces apart, the widest entry
of each column setting its width, never wrapped and with no escape codes; on a terminal it has
a ruled header and coloured results, and ``check`` shows a live progress line on stderr.  The
expected lines are laid out by hand from the column widths.
"""

from __future__ import annotations

import io
import re

import pytest

from omnicert.cli.text import analysis_table, progress_display

ANSI = re.compile(r"\x1b\[")
ROWS = [
    ("closed_form_paper", "no", "informational", "(23): ‖x2*‖ 0.559 vs 0.2422"),
    ("lmi", "yes", "certified", "α = 0.1084 1/s [local 0.2068]"),
    ("simulation", "no", "skipped", "not run"),
]


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_piped_table_is_plain_aligned_text():
    # Widths: 17 ("closed_form_paper"), 5 ("sound"), 13 ("informational").
    assert analysis_table(ROWS, io.StringIO()) == [
        "analysis           sound  result         margin",
        "closed_form_paper  no     informational  (23): ‖x2*‖ 0.559 vs 0.2422",
        "lmi                yes    certified      α = 0.1084 1/s [local 0.2068]",
        "simulation         no     skipped        not run",
    ]


def test_piped_table_never_wraps_a_long_margin():
    margin = "x" * 400
    lines = analysis_table([("lmi", "yes", "certified", margin)], io.StringIO())
    assert lines[1] == f"lmi       yes    certified  {margin}"


def test_terminal_table_has_a_ruled_header_and_coloured_results(monkeypatch):
    monkeypatch.delenv("NO_COLOR", raising=False)
    lines = analysis_table(ROWS, _Tty())
    assert any(set(line.strip()) == {"─"} for line in lines)  # the header's rule
    assert any(ANSI.search(line) for line in lines)
    assert "[local 0.2068]" in "".join(lines)  # text, never rich markup
    monkeypatch.setenv("NO_COLOR", "1")
    plain = analysis_table(ROWS, _Tty())
    assert not any(ANSI.search(line) for line in plain)
    assert any(set(line.strip()) == {"─"} for line in plain)


def test_progress_is_shown_only_on_a_terminal():
    piped = io.StringIO()
    with progress_display(True, piped) as say:
        assert say is None
    assert piped.getvalue() == ""
    with progress_display(False, _Tty()) as say:
        assert say is None
    tty = _Tty()
    with progress_display(True, tty) as say:
        assert say is not None
        say("Linearised (Floquet)")
    assert "Linearised (Floquet)" in tty.getvalue()


@pytest.mark.parametrize("quiet", [False, True])
def test_check_draws_no_progress_when_stderr_is_piped(quiet, capsys):
    from omnicert.cli import main
    from support import EXAMPLE

    args = ["check", str(EXAMPLE), "--analyses", "closed_form_paper"]
    assert main(args + (["--quiet"] if quiet else [])) == 3
    out, err = capsys.readouterr()
    assert err == "" and not ANSI.search(out)
