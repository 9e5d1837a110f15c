"""How user-facing text cites the documentation: a page's title and a section's heading.

An installed omnicert has no ``docs/`` folder, so a reason, a report or a message that says
``docs/paper-errata.md#proposition-8`` points at nothing.  They say instead "What the paper
gets wrong, § Proposition 8 certifies nothing": the page's title in the documentation site's
navigation and the heading of the section.  :func:`docs_ref` is the one place that spells
citations out, so that pointing them at a published address later is one edit here.

Titles and headings are written out below (the package ships no docs to read them from);
``tests/test_docs_ref.py`` checks them against ``mkdocs.yml`` and the pages' headings.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

__all__ = ["DOCS_CITATION", "PAGE_TITLES", "SECTION_TITLES", "cite_docs", "docs_ref"]

#: Each page's title in the site's navigation (``nav:`` of mkdocs.yml), by its path under docs/.
PAGE_TITLES: Mapping[str, str] = {
    "index.md": "Home",
    "getting-started.md": "Getting started",
    "tutorial.md": "Tutorial",
    "input.md": "Input (gains.yaml)",
    "verdicts.md": "Verdicts and JSON",
    "paper-errata.md": "What the paper gets wrong",
    "methods/closed-forms.md": "Closed forms",
    "methods/common-lmi.md": "Common-P LMI",
    "methods/periodic.md": "Periodic P(t)",
    "methods/floquet.md": "Floquet cross-check",
    "methods/simulation.md": "Simulation",
    "methods/robust.md": "Robust accuracy",
    "howto/ci.md": "Gate gain files in CI",
    "howto/pre-commit.md": "pre-commit hook",
    "howto/sweeps.md": "Design-space sweeps",
    "howto/notebook.md": "From a notebook",
    "howto/tune.md": "Tune gains",
    "threat-model.md": "Threat model",
    "input-limits.md": "Input limits",
    "api.md": "API reference",
}

#: The heading of each section that user-facing text cites, by ``page#anchor``.
SECTION_TITLES: Mapping[str, str] = {
    "paper-errata.md#model": "The model (4)",
    "paper-errata.md#section-3-1": "Section 3.1: a factor a/2 and a sign",
    "paper-errata.md#controller-29": "Controller (29) is PD plus feed-forward",
    "paper-errata.md#proposition-8": "Proposition 8 certifies nothing",
    "paper-errata.md#reading-r22": "Reading R22",
    "paper-errata.md#v2": "The corrected test: V2",
    "paper-errata.md#v2-conditions": "Conditions C0–C2",
    "paper-errata.md#corrected-23": "Corrected (23)",
    "paper-errata.md#pointwise-test": "The exact pointwise test",
    "verdicts.md#analyses": "The analyses",
    "verdicts.md#qualifiers": "How strong a certificate is",
    "verdicts.md#speed-margin": "Speed margin",
    "verdicts.md#json": "JSON output",
    "methods/closed-forms.md#corrected": "The corrected V2 test",
    "methods/common-lmi.md#nonlinear-term": "The nonlinear term",
    "methods/periodic.md#torque-bound": "Torque bound",
}

#: A citation of a docs page in a text: ``docs/``, the page's path, an optional ``#anchor``.
DOCS_CITATION = re.compile(r"\bdocs/((?:[A-Za-z0-9_-]+/)*[A-Za-z0-9_-]+\.md)(?:#([A-Za-z0-9_-]+))?")


def docs_ref(ref: str) -> str:
    """The user text that cites ``ref``, a page of docs/ with an optional section anchor.

    ``docs_ref("paper-errata.md#proposition-8")`` is "What the paper gets wrong, § Proposition 8
    certifies nothing"; ``docs_ref("methods/robust.md")`` is "Robust accuracy".  A leading
    ``docs/`` is allowed.

    Raises
    ------
    KeyError
        For a page or section that is not in :data:`PAGE_TITLES` / :data:`SECTION_TITLES`.
    """
    ref = ref.removeprefix("docs/")
    page, _sep, anchor = ref.partition("#")
    title = PAGE_TITLES[page]
    return f"{title}, § {SECTION_TITLES[ref]}" if anchor else title


def cite_docs(text: str) -> str:
    """``text`` with every citation of a docs page replaced by :func:`docs_ref`'s words.

    A citation of a page or section not in the tables is left as written.
    """

    def words(m: re.Match[str]) -> str:
        try:
            return docs_ref(m.group(0))
        except KeyError:
            return m.group(0)

    return DOCS_CITATION.sub(words, text)
