"""Citations of the documentation in user-facing text name pages and sections that exist.

:mod:`omnicert.docs_ref` spells the titles out (an installed package ships no docs): each page
title must be the page's title in mkdocs.yml's navigation, each section title the heading of
that anchor on that page.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from ruamel.yaml import YAML

from omnicert.docs_ref import PAGE_TITLES, SECTION_TITLES, cite_docs, docs_ref

ROOT = Path(__file__).resolve().parents[1]


def _nav() -> dict[str, str]:
    config = YAML(typ="safe", pure=True).load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    out: dict[str, str] = {}

    def walk(items: list) -> None:
        for item in items:
            for title, value in item.items():
                if isinstance(value, list):
                    walk(value)
                else:
                    out[value] = title

    walk(config["nav"])
    return out


def test_page_titles_are_the_navigation_titles():
    assert dict(PAGE_TITLES) == _nav()


@pytest.mark.parametrize("ref", sorted(SECTION_TITLES))
def test_each_section_title_is_the_heading_of_its_anchor(ref):
    page, anchor = ref.split("#")
    text = (ROOT / "docs" / page).read_text(encoding="utf-8")
    heading = re.search(rf"^#+\s+(.*?)\s*\{{#{re.escape(anchor)}\}}\s*$", text, re.MULTILINE)
    assert heading is not None, f"docs/{page} has no heading {{#{anchor}}}"
    assert heading.group(1) == SECTION_TITLES[ref]


def test_a_citation_in_words():
    assert docs_ref("paper-errata.md#proposition-8") == (
        "What the paper gets wrong, § Proposition 8 certifies nothing"
    )
    assert docs_ref("docs/methods/robust.md") == "Robust accuracy"
    assert cite_docs("see docs/verdicts.md#speed-margin.") == (
        "see Verdicts and JSON, § Speed margin."
    )
    unknown = "docs/" + "nowhere.md stays"  # assembled: the docs link test reads this file
    assert cite_docs(unknown) == unknown


def test_the_paper_test_reason_cites_by_title():
    from omnicert.analyses.closed_form import analyse_paper
    from omnicert.input.load import load_spec

    result = analyse_paper(load_spec(ROOT / "certificates" / "paper-table1" / "gains.yaml"))
    assert "docs/" not in result.reason
    assert "What the paper gets wrong, § Proposition 8 certifies nothing" in result.reason
    assert "docs/" not in result.record["why_unsound"]
