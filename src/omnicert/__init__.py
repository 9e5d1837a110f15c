"""omnicert: stability certificates for the ETEDPOF tracking controller of a (3,0) robot.

The command line is ``omnicert`` (docs/getting-started.md); the Python API is

- :func:`omnicert.load` (a gains.yaml path or its data → a validated spec),
- :func:`omnicert.check` (→ a :class:`~omnicert.api.CheckResult`),
- :func:`omnicert.verify` (a certificate → valid or not, with the reason),
- :func:`omnicert.sweep` (a design-space sweep → a pandas DataFrame),

all importable from here, and from :mod:`omnicert.api` with their types (docs/api.md#python-api).
They are imported on first use, so that ``import omnicert`` and the command line's start stay
light.
"""

from __future__ import annotations

from typing import Any

from omnicert._version import SCHEMA_VERSION, __version__

__all__ = ["SCHEMA_VERSION", "__version__", "check", "load", "sweep", "verify"]

_API = ("check", "load", "sweep", "verify")


def __getattr__(name: str) -> Any:
    # The API sits at the top of the import layers (docs/api.md#layers): imported on first use.
    if name in _API:
        from omnicert import api

        return getattr(api, name)
    raise AttributeError(f"module 'omnicert' has no attribute {name!r}")
