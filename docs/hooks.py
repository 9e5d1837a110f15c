"""MkDocs hooks of the omnicert documentation (``hooks:`` in mkdocs.yml).

The gains.yaml reference, ``docs/input.md``, is generated from the loader's validation models
(:mod:`omnicert.input.schema_doc`).  A stale page is a warning, so ``mkdocs build --strict``
fails on it, with the command that regenerates it.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path
from typing import Any

log = logging.getLogger("mkdocs.hooks.omnicert")


def on_pre_build(config: Any) -> None:
    """Warn when docs/input.md is not what the loader's models generate now."""
    from omnicert.input.schema_doc import input_reference

    page = Path(config["docs_dir"]) / "input.md"
    if not page.is_file() or page.read_text(encoding="utf-8") != input_reference():
        log.warning(
            "docs/input.md is stale: run python -m omnicert.input.schema_doc --write docs/input.md"
        )


#: A docs page cited in a docstring: ``docs/``, a page's path, an optional ``#anchor``, in text (not
#: inside an attribute or a longer path).
_DOCS_PATH = re.compile(
    r"(?<![\w/\"'=])docs/((?:[A-Za-z0-9_-]+/)*[A-Za-z0-9_-]+\.md)(#[A-Za-z0-9_.:-]*[A-Za-z0-9_-])?"
)


def on_page_content(html: str, page: Any, config: Any, files: Any) -> str:
    """Turn the docs page citations of the API page's docstrings into links.

    Docstrings cite pages by their path in the repository; on the site each becomes a link to
    the page, relative to the API page, with its title as the link's tooltip.  The anchors
    exist: ``tests/test_docs_links.py`` checks every citation in the source.
    """
    if page.file.src_uri != "api.md":
        return html
    from mkdocs.utils import get_relative_url

    def link(m: re.Match[str]) -> str:
        target = files.get_file_from_path(m.group(1))
        if target is None:
            return m.group(0)
        url = get_relative_url(target.url, page.url) + (m.group(2) or "")
        return f'<a href="{url}">{m.group(0)}</a>'

    return _DOCS_PATH.sub(link, html)


#: A ``*`` that marks a reference quantity (x2*, ρ*, n*, φ̇*, J22*): right after a symbol of one
#: or two letters (a combining accent allowed) and digits, itself not inside a word.  Markdown
#: would read two of them as the ends of an italic span and drop both stars.
_SYMBOL_STAR = re.compile(
    r"(?<![\w\u0300-\u036f*\\])"
    r"((?:[A-Za-zα-ωΑ-Ω\u00c0-\u024f\u1e00-\u1eff][\u0300-\u036f]?){1,2}[0-9]*)\*(?!\*)"
)
#: What a star is left alone in: fenced and indented code blocks, code spans, maths.
_LITERAL = re.compile(
    r"^(```|~~~).*?^\1|(?<=\n\n)(?: {4}[^\n]*\n?)+|`[^`\n]+`|\$\$.*?\$\$|\$[^$\n]+\$"
    r"|\\\(.*?\\\)|\\\[.*?\\\]",
    re.MULTILINE | re.DOTALL,
)


def escape_symbol_stars(markdown: str) -> str:
    """``markdown`` with the star of every reference symbol escaped, outside code and maths."""
    out, last = [], 0
    for m in _LITERAL.finditer(markdown):
        out.append(_SYMBOL_STAR.sub(r"\1\\*", markdown[last : m.start()]))
        out.append(m.group(0))
        last = m.end()
    out.append(_SYMBOL_STAR.sub(r"\1\\*", markdown[last:]))
    return "".join(out)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Keep the ``*`` of x2*, ρ*, n* in running text (:func:`escape_symbol_stars`)."""
    return escape_symbol_stars(markdown)
