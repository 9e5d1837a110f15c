"""The ``omnicert`` command: argument parsing, exit codes and printing; nothing else.

:func:`main` (:mod:`omnicert.cli.main`) parses and dispatches to one module per command
(:mod:`~omnicert.cli.check`, :mod:`~omnicert.cli.verify`, :mod:`~omnicert.cli.report`,
:mod:`~omnicert.cli.schema`, :mod:`~omnicert.cli.sweep`, :mod:`~omnicert.cli.tune`);
:mod:`~omnicert.cli.text` prints, :mod:`~omnicert.cli.exits` holds the exit codes
(docs/verdicts.md#exit-codes) and :mod:`~omnicert.cli.outputs` checks output paths before any
work.  ``omnicert.cli:main`` is the console entry point.
"""

from __future__ import annotations

from omnicert.cli.main import main

__all__ = ["main"]
