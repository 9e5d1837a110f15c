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

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

__all__ = ["__version__", "check", "load", "sweep", "verify"]

if TYPE_CHECKING:
    from omnicert.api import check, verify


def __getattr__(name: str) -> Any:
    if name in ("check", "verify"):
        from omnicert import api

        return getattr(api, name)
    if name in ("load", "sweep"):
        # The module omnicert.load (omnicert.sweep), which is also callable as the API
        # function: omnicert.load(path) is omnicert.api.load(path).
        import importlib

        return importlib.import_module(f"omnicert.{name}")
    raise AttributeError(f"module 'omnicert' has no attribute {name!r}")
