"""The versions of omnicert and of the libraries that produce its numbers (importlib.metadata).

Every result and certificate records them (docs/verdicts.md#json-top).  They are read once per
process, when the first result is made: ``omnicert --help`` never reads them, and a check has
imported importlib.metadata already (pydantic's plugin loader does, to validate the input).
"""

from __future__ import annotations

import functools

from omnicert._version import __version__

__all__ = ["LIBRARIES", "versions"]

#: The distributions whose versions a result records, after omnicert's own.
LIBRARIES = ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint")


def versions() -> dict[str, str]:
    """Versions of omnicert and of :data:`LIBRARIES`; ``"not installed"`` for one missing."""
    return dict(_versions())


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    # Read once per process: package metadata costs ~5 ms a read, a sweep point ~25 ms.
    import importlib.metadata

    out = {"omnicert": __version__}
    for dist in LIBRARIES:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return tuple(out.items())
