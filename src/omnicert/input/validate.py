"""Validation of plain data by the pydantic models, their errors mapped to YAML positions.

Step 3 of :mod:`omnicert.input.load`: the one validator is :class:`omnicert.input.models.SpecIn`
(the rules of docs/input.md#rules); every error it reports becomes an
:class:`~omnicert.errors.InputError` at the position of its node
(docs/verdicts.md#input-errors).
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from pydantic import BaseModel

from omnicert.errors import InputError
from omnicert.input.models import (
    _SECTION_KEYS,
    _TRAJECTORY_KEYS,
    SpecIn,
    ValidationError,
    _kind,
    _parameter_box,
    did_you_mean,
)
from omnicert.input.yaml import Path_, _format_path, _Positions

#: A validated document: every field of every section, defaults filled in (:func:`_model_tree`).
_Tree = dict[str, Any]


def _error_to_input_error(
    err: Mapping[str, Any], data: Any, positions: _Positions, file: str
) -> InputError:
    loc: list[str | int] = list(err["loc"])
    # Discriminated unions add the tag to the location: trajectory.circle.radius.
    if len(loc) >= 2 and loc[0] == "trajectory" and loc[1] in _TRAJECTORY_KEYS:
        loc.pop(1)
    ctx = err.get("ctx") or {}
    etype = err["type"]
    message = err["msg"]
    allowed = ""
    suggestion = None
    if etype.startswith("field:"):
        loc.append(etype.split(":", 1)[1])
    if "index" in ctx:
        loc.extend(ctx["index"])
    path: Path_ = tuple(loc)
    key_pos = False
    if etype == "extra_forbidden":
        parent, key = path[:-1], str(path[-1])
        known = _known_keys(parent, data)
        section = _format_path(parent) or "the top level"
        message = f"unknown key {key!r} in {section}"
        suggestion = did_you_mean(key, known)
        if suggestion:
            message += f"; did you mean {suggestion!r}?"
        allowed = "allowed: " + ", ".join(known)
        key_pos = True
    elif etype == "missing":
        message = "is required but missing"
        parent = path[:-1]
        known = _known_keys(parent, data)
        if known:
            allowed = f"{_format_path(parent) or 'the top level'} takes: " + ", ".join(known)
    elif etype == "union_tag_invalid":
        tag = str(ctx.get("tag"))
        message = f"unknown trajectory type {tag!r}"
        suggestion = did_you_mean(tag, tuple(_TRAJECTORY_KEYS))
        if suggestion:
            message += f"; did you mean {suggestion!r}?"
        allowed = "allowed: " + ", ".join(_TRAJECTORY_KEYS)
        path = (*path, "type")
    elif etype == "union_tag_not_found":
        message = "trajectory.type is required"
        allowed = "allowed: " + ", ".join(_TRAJECTORY_KEYS)
    elif etype in ("model_type", "model_attributes_type", "dict_type"):
        message = f"must be a mapping, got {_kind(_lookup(data, path))}"
        keys = _known_keys(path, data)
        allowed = "allowed: a mapping" + (f" of {', '.join(keys)}" if keys else "")
    elif etype == "literal_error":
        expected = ctx.get("expected", "one of the allowed values")
        message = f"must be {expected}"
        allowed = f"allowed: {expected}"
    elif etype in ("bool_type", "bool_parsing"):
        message = f"must be true or false, got {_kind(_lookup(data, path))}"
        allowed = "allowed: true or false"
    elif etype in ("string_type",):
        message = f"must be text, got {_kind(_lookup(data, path))}"
        allowed = "allowed: text"
    where = positions.of(path, key=key_pos)
    line, col = where if where is not None else (None, None)
    # A message's own trailing "(allowed: …)" becomes the allowed part (InputError).
    return InputError(file, line, col, _format_path(path), message, allowed, suggestion=suggestion)


def _sibling(field: str, key: str | None) -> str | None:
    """The dotted path of ``key`` beside the field ``field`` (``gains.k2``, K2 → ``gains.K2``)."""
    if key is None:
        return None
    parent = field.rpartition(".")[0]
    return f"{parent}.{key}" if parent else key


def _lookup(data: Any, path: Path_) -> Any:
    cur = data
    for p in path:
        try:
            cur = cur[p]
        except (KeyError, IndexError, TypeError):
            return None
    return cur


def _known_keys(parent: Path_, data: Any) -> tuple[str, ...]:
    if parent == ("trajectory",):
        kind = _lookup(data, ("trajectory", "type"))
        return _TRAJECTORY_KEYS.get(kind, ("type",)) if isinstance(kind, str) else ("type",)
    return _SECTION_KEYS.get(parent, ())


def _model_tree(model: Any) -> Any:
    """The tree of a validated model: a mapping of every field, recursively."""
    if isinstance(model, BaseModel):
        return {k: _model_tree(getattr(model, k)) for k in type(model).model_fields}
    return model


def _validated_tree(
    data: Any, positions: _Positions, file: str
) -> tuple[_Tree, tuple[tuple[str, Fraction, Fraction], ...] | None]:
    """Validate with the pydantic models: the tree and the plant box, or the first error."""
    try:
        model = SpecIn.model_validate(data)
    except ValidationError as exc:
        mapped = [
            (e["type"], _error_to_input_error(e, data, positions, file)) for e in exc.errors()
        ]
        # A misspelt key is also a missing one: its line, with the "did you mean", stands for
        # both.  Unknown keys come first, then the other problems in file order.
        meant = {_sibling(e.field, e.suggestion) for t, e in mapped if t == "extra_forbidden"}
        kept = [(t, e) for t, e in mapped if t != "missing" or e.field not in meant]
        ranked = sorted(
            ((t != "extra_forbidden", e) for t, e in kept),
            key=lambda pe: (pe[0], pe[1].line or 0, pe[1].column or 0),
        )
        errors = [e for _, e in ranked]
        first = errors[0]
        first.others = tuple(errors[1:])  # every problem is reported (InputError.problems)
        raise first from None
    box = _parameter_box(model.plant, model.robot) if model.plant is not None else None
    return _model_tree(model), box
