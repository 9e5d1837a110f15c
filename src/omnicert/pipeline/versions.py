"""The versions of omnicert and of the libraries that produce its numbers, read without imports.

Every result and certificate records them (docs/verdicts.md#json-top).  They are read from the
``dist-info`` headers on ``sys.path`` directly, as importlib.metadata would find them: importing
importlib.metadata costs about 20 ms of the start-up (docs/methods/closed-forms.md#start-up).
"""

from __future__ import annotations

import functools
import os
import re
import sys
from collections.abc import Sequence

from omnicert._version import __version__

__all__ = ["versions"]


def versions() -> dict[str, str]:
    """Versions of omnicert and of the libraries that produce its numbers (no imports)."""
    return dict(_versions())


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    # Read once per process: package metadata costs ~5 ms a read, a sweep point ~25 ms.
    names = ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint")
    found = _dist_info_versions(names)
    out = {"omnicert": __version__}
    for dist in names:
        version = found.get(dist)
        out[dist] = version if version is not None else _metadata_version(dist)
    return tuple(out.items())


def _metadata_version(name: str) -> str:
    """``importlib.metadata.version(name)``, or ``"not installed"``; the slow, general way."""
    import importlib.metadata  # ~20 ms of imports (email, zipfile): only when needed

    try:
        return _dist_version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _dist_version(name: str) -> str:
    """``importlib.metadata.version(name)``: the dist-info header when it decides, else asked.

    Raises
    ------
    importlib.metadata.PackageNotFoundError
        When ``name`` is not installed.
    """
    found = _dist_info_versions([name])[name]
    if found is not None:
        return found
    import importlib.metadata

    dist = importlib.metadata.distribution(name)
    text = dist.read_text("METADATA") or dist.read_text("PKG-INFO") or ""
    return _header_version(text) or dist.version


def _header_version(text: str) -> str | None:
    """The ``Version:`` header of a core-metadata file, or None.

    The header is the e-mail style block before the first empty line; what follows is the
    long description (scipy's: 60 kB of licence text), never read.
    """
    for line in text.splitlines():
        if not line.strip():
            break  # the end of the header
        if line.startswith("Version:"):
            return line[len("Version:") :].strip()
    return None


def _normalized(name: str) -> str:
    # importlib.metadata's Prepared.normalize (PEP 503 with underscores).
    return re.sub(r"[-_.]+", "-", name).lower().replace("-", "_")


def _dist_info_versions(names: Sequence[str]) -> dict[str, str | None]:
    """The versions that ``importlib.metadata.version`` returns for ``names``, without it.

    Looks for ``<name>-*.dist-info/METADATA`` in the folders of ``sys.path``, in order, as
    importlib.metadata's path finder does (the first folder that has the name wins), and reads
    its ``Version:`` header.  A name maps to None (the caller then asks importlib.metadata)
    whenever the answer could differ: a ``sys.path`` entry that is a file (a zip), an extra
    metadata finder on ``sys.meta_path``, an ``.egg-info`` or several ``.dist-info`` of the
    name in one folder, or no METADATA with a ``Version:`` line.
    """
    import importlib.machinery

    out: dict[str, str | None] = dict.fromkeys(names)
    if any(
        getattr(f, "find_distributions", None) is not None
        and f is not importlib.machinery.PathFinder
        for f in sys.meta_path
    ):
        return out
    wanted: dict[str, list[str]] = {}
    for n in names:
        wanted.setdefault(_normalized(n), []).append(n)
    for path_entry in sys.path:
        if not wanted:
            break
        folder = path_entry or "."
        if os.path.isfile(folder):
            return out  # a zip on the path: importlib.metadata may find names there
        try:
            children = os.listdir(folder)
        except OSError:
            continue
        hits: dict[str, list[str]] = {}
        for child in children:
            low = child.lower()
            if low.endswith((".dist-info", ".egg-info")):
                key = _normalized(low.rpartition(".")[0].partition("-")[0])
                if key in wanted:
                    hits.setdefault(key, []).append(child)
        for key, found in hits.items():
            same = wanted.pop(key)  # this folder decides, whatever it holds
            if len(found) == 1 and found[0].lower().endswith(".dist-info"):
                version = _read_version(os.path.join(folder, found[0], "METADATA"))
                out.update(dict.fromkeys(same, version))
    return out


def _read_version(path: str) -> str | None:
    try:
        with open(path, encoding="utf-8") as fh:
            return _header_version(fh.read())
    except (OSError, UnicodeDecodeError):
        return None
