"""The files a command writes: each path checked before any work (docs/verdicts.md#input-error)."""

from __future__ import annotations

import os
from pathlib import Path

from omnicert.errors import InputError

__all__ = ["check_output_path"]


def check_output_path(path: str, what: str) -> None:
    """Fail fast (exit 2) on an output path that cannot be written, before any work."""
    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    if target.is_dir():
        raise InputError(path, None, None, "", f"{what} is a directory", "a file path")
    if not parent.is_dir():
        raise InputError(
            path, None, None, "", f"the folder of the {what} does not exist", "an existing folder"
        )
    if not os.access(parent, os.W_OK):
        raise InputError(path, None, None, "", f"the folder of the {what} is not writable")
