"""The only reader of gains.yaml: file → validated :class:`~omnicert.core.spec.Spec`.

Reading is in three steps, each of which may stop with a one-line
:class:`~omnicert.errors.InputError` (``FILE:LINE:COL: field.path: what is wrong (allowed)``):

1. **Compose** the YAML 1.2 text with ruamel.yaml into nodes, never constructing Python objects
   from tags (safe by construction: a ``!!python/object`` tag is only a string here, and is
   rejected).  The file's size, its nesting depth and the number of nodes after alias
   expansion are limited (a "billion laughs" anchor bomb stops at the node limit).
2. **Convert** nodes to plain data, keeping every node's line and column, rejecting duplicate
   keys, non-string keys and unknown tags.  Numbers become the exact rational of their decimal
   text (docs/input.md#exact-inputs).  Steps 1-2: :mod:`omnicert.input.yaml`.
3. **Validate** with the pydantic models of :mod:`omnicert.input.models`, the one validator,
   whose errors are mapped back to the nodes' positions (:mod:`omnicert.input.validate`); the
   spec is built from the validated tree (:mod:`omnicert.input.build`).

A valid file may still hold a unit slip (a wheel radius in millimetres, an angle in degrees):
its plausibility warnings are computed once from the validated tree, at the nodes' positions
(:mod:`omnicert.input.plausibility`, docs/input.md#plausibility); they are not errors.

``input_schema()`` returns the JSON Schema of the same models (``omnicert schema``).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omnicert.core.spec import Spec
from omnicert.errors import InputError
from omnicert.input.build import MAX_CSV_ROWS, _numbers_from_text, build_spec
from omnicert.input.yaml import MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES, _Positions, read_document
from omnicert.numeric.numbers import MAX_MAGNITUDE, MIN_POSITIVE

__all__ = [
    "MAX_CSV_ROWS",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_MAGNITUDE",
    "MAX_NODES",
    "MIN_POSITIVE",
    "input_schema",
    "load_spec",
    "read_document",
    "spec_from_data",
    "spec_from_document",
]


def spec_from_data(
    data: Any,
    *,
    file: str = "<data>",
    sha256: str = "",
    base_dir: Path | None = None,
    positions: _Positions | None = None,
) -> Spec:
    """Validate plain data (as read from YAML, or built by a sweep) into a :class:`Spec`.

    Raises
    ------
    InputError
        For the first problem found, with its position when ``positions`` are known.
    """
    positions = positions or _Positions({}, {})
    if not isinstance(data, dict):
        from omnicert.input.models import _kind

        line, col = positions.of(()) or (None, None)
        raise InputError(
            file,
            line,
            col,
            "",
            f"the document must be a mapping, got {_kind(data)}",
            "allowed: a mapping with robot, gains, trajectory",
        )
    from omnicert.input.validate import _validated_tree  # imports pydantic: only to validate

    tree, box = _validated_tree(data, positions, file)
    return build_spec(
        tree,
        box,
        data,
        file=file,
        sha256=sha256,
        base_dir=base_dir or Path.cwd(),
        positions=positions,
    )


def spec_from_document(
    document: str | Mapping[str, Any],
    *,
    file: str = "<document>",
    sha256: str = "",
    base_dir: Path | None = None,
) -> Spec:
    """Rebuild a :class:`Spec` from its stored document (``Spec.document``), exactly.

    Certificates and sweeps store the validated input with every number as its exact decimal
    text; this is the inverse of that serialisation.
    """
    data = json.loads(document) if isinstance(document, str) else dict(document)
    return spec_from_data(_numbers_from_text(data), file=file, sha256=sha256, base_dir=base_dir)


def load_spec(path: str | Path) -> Spec:
    """Read, convert and validate a gains.yaml file.

    Raises
    ------
    InputError
        On the first problem, as ``FILE:LINE:COL: field.path: what is wrong (what is allowed)``.
    """
    data, positions, file, raw = read_document(path)
    return spec_from_data(
        data,
        file=file,
        sha256=hashlib.sha256(raw).hexdigest(),
        base_dir=Path.cwd() if str(path) == "-" else Path(path).parent,
        positions=positions,
    )


def input_schema() -> dict[str, Any]:
    """Return the JSON Schema of gains.yaml (``omnicert schema``)."""
    from omnicert.input import models as input_models

    return input_models.input_schema()
