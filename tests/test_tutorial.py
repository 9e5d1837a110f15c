"""docs/tutorial.md runs: every ``>>>`` line of the page, with Python's doctest.

The page loads the example, checks it (closed forms and the linearised check only), shows the
verdict, runs a 3 × 3 sweep with the verdict metric in this process and plots it with the Agg
canvas: a few seconds.  Its expected outputs are verdict strings, names, shapes and exact
decimal coordinates, never a float a solver happens to print.
"""

from __future__ import annotations

import doctest
import io

import pytest

from support import ROOT

TUTORIAL = ROOT / "docs" / "tutorial.md"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def test_the_tutorial_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)  # the page's paths are relative to the repository root
    text = TUTORIAL.read_text(encoding="utf-8")
    test = doctest.DocTestParser().get_doctest(text, {}, "tutorial", str(TUTORIAL), 0)
    out = io.StringIO()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    result = runner.run(test, out=out.write)
    assert result.failed == 0, out.getvalue()
    assert result.attempted >= 25  # the page was read: every step ran


def test_the_tutorial_is_in_the_site_navigation() -> None:
    assert "tutorial.md" in (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
