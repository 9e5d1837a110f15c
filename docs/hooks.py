"""MkDocs hooks of the omnicert documentation (``hooks:`` in mkdocs.yml).

The gains.yaml reference, ``docs/input.md``, is generated from the loader's validation models
(:mod:`omnicert.input.schema_doc`).  A stale page is a warning, so ``mkdocs build --strict`` fails on
it, with the command that regenerates it.
"""

from __future__ import annotations

import logging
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
