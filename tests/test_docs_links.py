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
import unicodedata
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

#: Citations of files outside the repository.
OUTSIDE = re.compile(r"shared/|math-audit|DESIGN\.md|DESIGN's|\bseed/", re.IGNORECASE)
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
        "nor math-audit §5\n"
    )
    assert broken_docs_links(text) == [
        "docs/paper-errata.md#no-such-anchor (no such anchor)",
        "docs/nowhere.md (no such page)",
    ]
    assert outside_citations(text) == ["line 3: nor math-audit §5"]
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
