"""omnicert: stability certificates for the ETEDPOF tracking controller of a (3,0) robot.

The command line is ``omnicert`` (docs/getting-started.md); the Python API is

- :func:`omnicert.load` (a gains.yaml path or its data → a validated spec),
- :func:`omnicert.check` (→ a :class:`~omnicert.pipeline.CheckResult`),
- :func:`omnicert.verify` (a certificate → valid or not, with the reason),
- :func:`omnicert.sweep` (a design-space sweep → a pandas DataFrame),

all importable from here (docs/api.md#python-api).  They are imported on first use, so that
``import omnicert`` and the command line's start stay light.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"
#: Version of the JSON output contract (docs/verdicts.md#json).
SCHEMA_VERSION = 1

__all__ = ["SCHEMA_VERSION", "__version__", "check", "load", "sweep", "verify"]


def __getattr__(name: str) -> Any:
    # By name, not by import statement: every module imports this package for __version__, and
    # the API sits at the top of the import layers (docs/api.md#layers).  Typed imports:
    # ``from omnicert.api import check``.
    if name in ("check", "verify"):
        return getattr(importlib.import_module("omnicert.api"), name)
    if name in ("load", "sweep"):
        # The module omnicert.load (omnicert.sweep), which is also callable as the API
        # function: omnicert.load(path) is omnicert.api.load(path).
        return importlib.import_module(f"omnicert.{name}")
    raise AttributeError(f"module 'omnicert' has no attribute {name!r}")
