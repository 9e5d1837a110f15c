"""Everything a user sees cites the project's own docs, and every docs anchor it cites exists.

The source (terminal reasons, docstrings, the schema, report templates), the README and the
committed reports may cite ``docs/PAGE.md`` or ``docs/PAGE.md#anchor``; they may not cite files
a user of the repository does not have (the private design notes and audit this project was
built from).  Anchors are read from the Markdown headings of ``docs/`` (an explicit ``{#id}``,
else the heading's slug) and from any other ``{#id}`` attribute; the API page also has an anchor
for every object under the modules it renders (``::: omnicert.x``).

Pure text scanning: well under a second, PDF text extraction included.
"""

from __future__ import annotations

import re
import subprocess
import unicodedata
from collections.abc import Iterator
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

#: The names of files outside the repository (the private notes this project was built from),
#: assembled from pieces so that this file, which spells out what it looks for, does not cite
#: them itself.
_OUTSIDE_NAMES = (
    "shared" + "/",
    "math" + "[-_]audit",
    "DESIGN" + r"\.md",
    "DESIGN" + "'s",
    "STYLE" + r"\.md",
    r"\bseed" + "/",
)
#: Citations of files outside the repository.
OUTSIDE = re.compile("|".join(_OUTSIDE_NAMES), re.IGNORECASE)
#: A citation of a docs page, with an optional anchor.
#: Anchors may hold dots (API objects) but never end with one: "docs/x.md#a." cites "#a".
DOCS_LINK = re.compile(
    r"docs/((?:[A-Za-z0-9_-]+/)*[A-Za-z0-9_-]+\.md)(?:#([A-Za-z0-9_-]+(?:[.:][A-Za-z0-9_-]+)*))?"
)

_FENCE = re.compile(r"^\s*(```|~~~)")
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*$")
_EXPLICIT_ID = re.compile(r"\{:?\s*#([A-Za-z0-9_.:-]+)[^}]*\}")
_API_MODULE = re.compile(r"^:::\s+([A-Za-z_][\w.]*)\s*$", re.MULTILINE)


def slugify(text: str) -> str:
    """Python-Markdown's default heading slug (the ``toc`` extension's ``slugify``)."""
    text = re.sub(r"`", "", text)
    value = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    value = re.sub(r"[^\w\s-]", "", value).strip().lower()
    return re.sub(r"[-\s]+", "-", value)


def page_anchors(text: str) -> set[str]:
    """The anchors of a Markdown page: headings (explicit id or slug) and ``{#id}`` attributes."""
    anchors: set[str] = set()
    in_code = False
    for line in text.splitlines():
        if _FENCE.match(line):
            in_code = not in_code
            continue
        if in_code:
            continue
        anchors.update(_EXPLICIT_ID.findall(line))
        heading = _HEADING.match(line)
        if heading and not _EXPLICIT_ID.search(heading.group(2)):
            anchors.add(slugify(heading.group(2)))
    return anchors


@cache
def docs_pages() -> dict[str, set[str]]:
    """Every docs page (relative to docs/) with its anchors."""
    return {
        p.relative_to(DOCS).as_posix(): page_anchors(p.read_text(encoding="utf-8"))
        for p in sorted(DOCS.rglob("*.md"))
    }


@cache
def api_modules() -> tuple[str, ...]:
    """Modules the API page renders; every object under them has an anchor there."""
    return tuple(_API_MODULE.findall((DOCS / "api.md").read_text(encoding="utf-8")))


def anchor_exists(page: str, anchor: str) -> bool:
    """Whether ``docs/page#anchor`` resolves."""
    if anchor in docs_pages()[page]:
        return True
    return page == "api.md" and any(
        anchor == m or anchor.startswith(m + ".") for m in api_modules()
    )


def broken_docs_links(text: str) -> list[str]:
    """The docs citations in ``text`` whose page or anchor does not exist."""
    out = []
    for m in DOCS_LINK.finditer(text):
        page, anchor = m.group(1), m.group(2)
        if page not in docs_pages():
            out.append(f"{m.group(0)} (no such page)")
        elif anchor and not anchor_exists(page, anchor):
            out.append(f"{m.group(0)} (no such anchor)")
    return out


def outside_citations(text: str) -> list[str]:
    """Lines of ``text`` that cite a file outside the repository."""
    return [
        f"line {i}: {line.strip()[:120]}"
        for i, line in enumerate(text.splitlines(), 1)
        if OUTSIDE.search(line)
    ]


def _source_files() -> list[Path]:
    files = [p for p in (ROOT / "src").rglob("*") if p.is_file() and p.suffix != ".pyc"]
    files = [p for p in files if "egg-info" not in p.as_posix()]
    return [*sorted(files), ROOT / "README.md", ROOT / "mkdocs.yml", ROOT / "pyproject.toml"]


#: The audit's file name, built here so that this file does not contain it.
_AUDIT = "math" + "-audit"


def _tracked_text_files() -> list[Path]:
    """Every file git tracks, except PDFs (binary; the committed reports are read below)."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=60
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    names = [n for n in out.decode("utf-8").split("\0") if n]
    return [ROOT / n for n in names if not n.lower().endswith(".pdf") and (ROOT / n).is_file()]


def _rel(p: Path) -> str:
    return p.relative_to(ROOT).as_posix()


# ---- the scanners themselves, on hand-made text --------------------------------------------


def test_slugify_matches_python_markdown() -> None:
    markdown = pytest.importorskip("markdown.extensions.toc")
    for heading in ("Proposition 8 certifies nothing", "The `lmi` record", "C0–C2, and (23)!"):
        assert slugify(heading) == markdown.slugify(heading, "-")


def test_scanners_find_what_they_must() -> None:
    text = (
        "see docs/paper-errata.md#proposition-8. and docs/verdicts.md\n"
        "but not docs/paper-errata.md#no-such-anchor nor docs/nowhere.md\n"
        f"nor {_AUDIT} §5\n"
    )
    assert broken_docs_links(text) == [
        "docs/paper-errata.md#no-such-anchor (no such anchor)",
        "docs/nowhere.md (no such page)",
    ]
    assert outside_citations(text) == [f"line 3: nor {_AUDIT} §5"]
    for name in (
        _AUDIT,
        "math" + "_audit.py",
        "DESIGN" + ".md",
        "STYLE" + ".md",
        "/work/" + "shared" + "/x",
    ):
        assert outside_citations(f"see {name} here") == [f"line 1: see {name} here"], name
    assert outside_citations("docs/paper-errata.md#table-1, a design, a style sheet") == []
    assert page_anchors("## A b {#x}\n```\n## not a heading\n```\n### C d\n") == {"x", "c-d"}


def test_api_page_anchors_cover_rendered_modules() -> None:
    assert "omnicert.pipeline" in api_modules()
    assert anchor_exists("api.md", "omnicert.pipeline.check")
    assert not anchor_exists("api.md", "omnicert.nowhere.check")


# ---- the repository -------------------------------------------------------------------------


@pytest.mark.parametrize("path", _source_files(), ids=_rel)
def test_source_cites_only_the_docs(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    problems = outside_citations(text) + broken_docs_links(text)
    assert not problems, f"{_rel(path)} cites what a user does not have:\n" + "\n".join(problems)


def test_docs_pages_cite_no_outside_files() -> None:
    problems = [
        f"docs/{page}: {p}"
        for page in docs_pages()
        for p in outside_citations((DOCS / page).read_text(encoding="utf-8"))
    ]
    assert not problems, "\n".join(problems)


def _report_text(path: Path) -> str:
    if path.suffix == ".pdf":
        pypdf = pytest.importorskip("pypdf")
        text = "\n".join(page.extract_text() for page in pypdf.PdfReader(path).pages)
        return re.sub(r"-\s*\n\s*", "-", text)  # words hyphenated across lines
    return path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", sorted((ROOT / "reports").glob("*.*")), ids=lambda p: p.name)
def test_committed_reports_cite_only_the_docs(path: Path) -> None:
    text = _report_text(path)
    problems = outside_citations(text) + broken_docs_links(text)
    assert not problems, (
        f"{_rel(path)} cites what a user does not have (regenerate the reports):\n"
        + "\n".join(problems[:20])
    )


def _texts(files: list[Path]) -> Iterator[tuple[Path, str]]:
    """(path, text) of each file that is not binary (no NUL byte)."""
    for path in files:
        data = path.read_bytes()
        if b"\0" not in data:
            yield path, data.decode("utf-8", errors="replace")


def test_no_tracked_file_cites_outside_files() -> None:
    # The repository stands alone: no tracked text file (source, tests, bench, tools, docs,
    # certificates, data, CI files) cites the private notes it was built from; cite the docs
    # pages (docs/paper-errata.md#table-1, ...) instead.
    files = _tracked_text_files()
    if not files:
        pytest.skip("not a git checkout")
    assert ROOT / "tests" / "test_docs_links.py" in files
    problems = [
        f"{_rel(path)}: {p}" for path, text in _texts(files) for p in outside_citations(text)
    ]
    assert not problems, "cite docs/ pages instead:\n" + "\n".join(problems)


def test_every_tracked_file_cites_existing_docs_anchors() -> None:
    # Tests' comments, bench scripts and certificates cite docs/PAGE.md#anchor for the facts
    # they rely on: each citation must resolve (this file cites broken ones on purpose).
    me = ROOT / "tests" / "test_docs_links.py"
    files = [p for p in _tracked_text_files() if p != me]
    if not files:
        pytest.skip("not a git checkout")
    problems = [
        f"{_rel(path)}: {p}" for path, text in _texts(files) for p in broken_docs_links(text)
    ]
    assert not problems, "\n".join(problems)
