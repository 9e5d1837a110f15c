"""Getting started shows what ``omnicert check`` prints, at the precision that has meaning.

The page's sample table must be the table ``check`` prints for the paper's case: analysis
names, soundness, statuses, methods and every word exactly; each number to the digits printed
(the last digit may differ by one, as the page says).  The verdict line is exact, and every
number the page's "Reading the verdict" quotes must be a number of the output rounded to the
digits the page gives.  One check of the paper case (about ten seconds).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from omnicert.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "getting-started.md"
NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:e[+-]?\d+)?")


@pytest.fixture(scope="module")
def printed() -> str:
    import contextlib
    import io
    import os

    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out):
            code = main(["check", "certificates/paper-table1/gains.yaml"])
    finally:
        os.chdir(cwd)
    assert code == 0
    return out.getvalue()


def _blocks(text: str) -> list[str]:
    return re.findall(r"```text\n(.*?)```", text, re.S)


def _same_number(doc: str, tool: str) -> bool:
    a, b = float(doc.replace("−", "-")), float(tool.replace("−", "-"))
    digits = doc.split("e")[0]
    step = 10.0 ** -len(digits.split(".")[1]) if "." in digits else 1.0
    if "e" in doc:
        step *= 10.0 ** int(doc.split("e")[1])
    return math.isclose(a, b, abs_tol=1.01 * step)


def _compare_lines(doc: str, tool: str) -> None:
    words_doc, words_tool = NUMBER.split(doc), NUMBER.split(tool)
    assert words_doc == words_tool, f"page: {doc!r}\ntool: {tool!r}"
    for d, t in zip(NUMBER.findall(doc), NUMBER.findall(tool), strict=True):
        assert _same_number(d, t), f"{d} against {t} in {tool!r}"


def test_the_sample_table_is_what_check_prints(printed):
    table = _blocks(PAGE.read_text(encoding="utf-8"))[0].splitlines()
    lines = printed.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("analysis "))
    tool = lines[start : lines.index("", start)]
    assert [line.split()[0] for line in table] == [line.split()[0] for line in tool]
    for doc, out in zip(table, tool, strict=True):
        _compare_lines(doc, out)


def test_the_verdict_line_is_what_check_prints(printed):
    verdict = _blocks(PAGE.read_text(encoding="utf-8"))[1].strip()
    assert verdict in printed.splitlines()


def test_the_numbers_the_page_quotes_are_in_the_output(printed):
    text = PAGE.read_text(encoding="utf-8")
    section = text.split("## Reading the verdict", 1)[1].split("\n## ", 1)[0]
    section = re.sub(r"\[[^\]]*\]\([^)]*\)", "", section)  # links: no numbers of ours
    quoted = [n for n in re.findall(r"(?<![\w(])\d+\.\d+(?! %)", section)]
    tool = NUMBER.findall(printed)
    assert len(quoted) >= 6
    for q in quoted:
        assert any(_same_number(q, t) for t in tool), f"the page quotes {q}: not in the output"
