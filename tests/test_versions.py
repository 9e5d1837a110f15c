"""The version strings of the JSON output are importlib.metadata's (docs/verdicts.md#json-top).

``pipeline.versions`` asks importlib.metadata once per process; ``omnicert --help`` never asks
(tests/test_startup.py), and a check has imported importlib.metadata already (pydantic does).
"""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys

import pytest

from omnicert import __version__
from omnicert.pipeline import versions as versions_module
from omnicert.pipeline.versions import LIBRARIES, versions

STACK = ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint")


def test_the_stack_is_the_libraries_that_produce_the_numbers():
    assert LIBRARIES == STACK


def test_versions_agree_with_importlib_metadata():
    expected = {"omnicert": __version__}
    expected.update({n: importlib.metadata.version(n) for n in STACK})
    assert versions() == expected
    assert list(versions()) == ["omnicert", *STACK]  # the order of the JSON object


def test_a_missing_library_is_not_installed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(versions_module, "LIBRARIES", ("numpy", "no-such-distribution-xyz"))
    versions_module._versions.cache_clear()
    try:
        assert versions() == {
            "omnicert": __version__,
            "numpy": importlib.metadata.version("numpy"),
            "no-such-distribution-xyz": "not installed",
        }
    finally:
        versions_module._versions.cache_clear()


def test_versions_is_a_copy_read_once(monkeypatch: pytest.MonkeyPatch) -> None:
    first = versions()
    first["numpy"] = "edited"
    calls: list[str] = []
    monkeypatch.setattr(importlib.metadata, "version", lambda n: calls.append(n) or "0")
    assert versions()["numpy"] == importlib.metadata.distribution("numpy").version
    assert calls == []  # cached: importlib.metadata is not asked again


def test_version_flag_prints_the_same_strings():
    proc = subprocess.run(
        [sys.executable, "-m", "omnicert", "--version"],
        capture_output=True, text=True, timeout=60, check=True,
    )  # fmt: skip
    stack = versions()
    others = ", ".join(f"{k} {v}" for k, v in stack.items() if k != "omnicert")
    assert proc.stdout == f"omnicert {__version__} ({others})\n"
