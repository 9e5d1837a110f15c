"""The only reader of gains.yaml: file → validated :class:`~omnicert.core.spec.Spec`.

Reading is in three steps, each of which may stop with a one-line
:class:`~omnicert.errors.InputError` (``FILE:LINE:COL: field.path: what is wrong (allowed)``):

1. **Compose** the YAML 1.2 text with ruamel.yaml into nodes, never constructing Python objects
   from tags (safe by construction: a ``!!python/object`` tag is only a string here, and is
   rejected).  The file's size, its nesting depth and the number of nodes after alias
   expansion are limited (a "billion laughs" anchor bomb stops at the node limit).
2. **Convert** nodes to plain data, keeping every node's line and column, rejecting duplicate
   keys, non-string keys and unknown tags.  Numbers become the exact rational of their decimal
   text (docs/input.md#exact-inputs).
3. **Validate** with the pydantic models of :mod:`omnicert.input.models`, the one validator,
   whose errors are mapped back to the nodes' positions.  Every error message comes from the
   models.

A valid file may still hold a unit slip (a wheel radius in millimetres, an angle in degrees):
its plausibility warnings are computed once from the validated tree, at the nodes' positions
(:mod:`omnicert.input.plausibility`, docs/input.md#plausibility); they are not errors.

``input_schema()`` returns the JSON Schema of the same models (``omnicert schema``).
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import sys
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.plant import ParameterBox
from omnicert.core.spec import InitialState, Limits, Requirements, Source, Spec
from omnicert.core.trajectory import Circle, Lemniscate, Line, Reference, Waypoints
from omnicert.errors import InputError, InputWarning
from omnicert.input.plausibility import plausibility_warnings
from omnicert.numeric.numbers import (
    MAX_MAGNITUDE,
    MAX_SIGNIFICANT_DIGITS,
    MIN_POSITIVE,
    parse_decimal,
    parse_rational,
)

__all__ = [
    "MAX_CSV_ROWS",
    "MAX_FILE_BYTES",
    "MAX_MAGNITUDE",
    "MAX_NODES",
    "MIN_POSITIVE",
    "input_schema",
    "load_spec",
    "spec_from_data",
    "spec_from_document",
]

#: Largest gains.yaml accepted [bytes] (docs/input.md#number-limits).
MAX_FILE_BYTES = 1 << 20
# MAX_MAGNITUDE and MIN_POSITIVE (the bounds on every input number): omnicert.numeric.numbers.
#: Largest waypoints CSV accepted [rows] (docs/input.md#number-limits).
MAX_CSV_ROWS = 100_000
#: Largest number of nodes after alias expansion; a real gains file has well under 200.
MAX_NODES = 10_000
#: Deepest nesting accepted; the schema itself nests four levels.
MAX_DEPTH = 16

_YAML_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:seq",
    "tag:yaml.org,2002:map",
}

Path_ = tuple[str | int, ...]


# -------------------------------------------------------------------------------------------
# Step 1-2: compose and convert, keeping positions
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Positions:
    """Line and column (1-based) of every value node, and of every mapping key, by path."""

    values: dict[Path_, tuple[int, int]]
    keys: dict[Path_, tuple[int, int]]

    def of(self, path: Path_, *, key: bool = False) -> tuple[int, int] | None:
        """Position of the node at ``path``, or of its nearest ancestor that has one."""
        table = self.keys if key else self.values
        if path in table:
            return table[path]
        for cut in range(len(path) - 1, -1, -1):
            if path[:cut] in self.values:
                return self.values[path[:cut]]
        return None


def _format_path(path: Path_) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + p
    return out


def _scalar_value(node: Any, file: str, path: Path_) -> Any:
    tag, text = node.tag, node.value
    if tag == "tag:yaml.org,2002:null":
        return None
    if tag == "tag:yaml.org,2002:bool":
        return text.lower() == "true"
    if tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float"):
        t = text.replace("_", "").lower()
        if t.lstrip("+-") in (".inf", "inf"):
            return -math.inf if t.startswith("-") else math.inf
        if t in (".nan", "nan"):
            return math.nan
        try:
            return _number_text(t)
        except ValueError as exc:
            line, col = node.start_mark.line + 1, node.start_mark.column + 1
            shown = text if len(text) <= 40 else text[:37] + "..."
            raise InputError(
                file, line, col, _format_path(path), f"the number {shown!r} {exc}"
            ) from None
    return str(text)


#: Radix prefixes of YAML integers that are read (as exact integers); binary is YAML 1.1 only.
_RADIX = {"0x": 16, "0o": 8}


def _number_text(t: str) -> Fraction:
    """The exact rational of a YAML number's text, bounded (docs/input-limits.md)."""
    sign = -1 if t.startswith("-") else 1
    body = t.lstrip("+-")
    base = _RADIX.get(body[:2])
    if base is not None:
        digits = body[2:]
        # A hexadecimal digit is worth 1.2 decimal digits: the same bound on the value's size.
        if not digits or len(digits) > MAX_SIGNIFICANT_DIGITS * 5 // 6:
            raise ValueError(
                f"is not a {'hexadecimal' if base == 16 else 'octal'} integer of at most "
                f"{MAX_SIGNIFICANT_DIGITS * 5 // 6} digits"
            )
        try:
            return Fraction(sign * int(digits, base))
        except ValueError:
            raise ValueError("is not a number (allowed: e.g. 9.58, -0.5, 1e-3)") from None
    return parse_decimal(t)


def _convert(root: Any, file: str) -> tuple[Any, _Positions]:
    """Convert a composed node tree to plain data, recording positions (iteratively)."""
    values: dict[Path_, tuple[int, int]] = {}
    keys: dict[Path_, tuple[int, int]] = {}
    count = 0

    def pos(node: Any) -> tuple[int, int]:
        return node.start_mark.line + 1, node.start_mark.column + 1

    def build(node: Any, path: Path_, depth: int) -> Any:
        nonlocal count
        count += 1
        if count > MAX_NODES:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                f"the document expands to more than {MAX_NODES} nodes (YAML aliases?)",
                f"at most {MAX_NODES} nodes",
            )
        if depth > MAX_DEPTH:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                "nesting is too deep",
                f"at most {MAX_DEPTH} levels",
            )
        if node.tag not in _YAML_TAGS:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                f"the tag {node.tag!r} is not allowed",
                "plain YAML scalars, lists and mappings only",
            )
        values[path] = pos(node)
        if node.tag == "tag:yaml.org,2002:map":
            out: dict[str, Any] = {}
            first_at: dict[str, int] = {}
            for knode, vnode in node.value:
                if knode.tag != "tag:yaml.org,2002:str":
                    line, col = pos(knode)
                    raise InputError(
                        file, line, col, _format_path(path), "keys must be plain strings"
                    )
                key = str(knode.value)
                if key in out:
                    line, col = pos(knode)
                    raise InputError(
                        file,
                        line,
                        col,
                        _format_path((*path, key)),
                        f"duplicate key {key!r} (first given on line {first_at[key]})",
                        "each key once",
                    )
                first_at[key] = pos(knode)[0]
                keys[(*path, key)] = pos(knode)
                out[key] = build(vnode, (*path, key), depth + 1)
                if vnode.tag == "tag:yaml.org,2002:null" and vnode.value == "":
                    # An empty value has no text: ruamel marks it at the next token, often on
                    # the next line.  Point at its key instead.
                    values[(*path, key)] = pos(knode)
            return out
        if node.tag == "tag:yaml.org,2002:seq":
            return [build(item, (*path, i), depth + 1) for i, item in enumerate(node.value)]
        return _scalar_value(node, file, path)

    return build(root, (), 0), _Positions(values, keys)


def _compose(text: str, file: str) -> Any:
    from ruamel.yaml import YAML
    from ruamel.yaml.error import MarkedYAMLError, YAMLError, YAMLWarning

    yaml = YAML(typ="safe", pure=True)
    yaml.version = (1, 2)
    try:
        with warnings.catch_warnings():
            # ruamel warns (and goes on) on a reused anchor name: an ambiguous file, rejected.
            warnings.simplefilter("error", YAMLWarning)
            return yaml.compose(io.StringIO(text))
    except YAMLWarning as exc:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        first = " ".join((lines[0] if lines else type(exc).__name__).split())[:200]
        raise InputError(
            file, None, None, "", f"YAML error: {first}", "each anchor name defined once"
        ) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        col = mark.column + 1 if mark is not None else None
        problem = exc.problem or exc.context or "invalid YAML"
        start = exc.context_mark
        opened_before = start is not None and mark is not None and start.line != mark.line
        if exc.problem and exc.context and opened_before:
            # An unclosed bracket is found where parsing fails; say where it was opened.
            problem += f" ({exc.context} started on line {start.line + 1})"
        raise InputError(file, line, col, "", f"YAML syntax error: {problem}") from None
    except (YAMLError, RecursionError) as exc:
        text_ = "nesting is too deep" if isinstance(exc, RecursionError) else str(exc)
        raise InputError(file, None, None, "", f"YAML error: {text_}") from None


# -------------------------------------------------------------------------------------------
# Error mapping
# -------------------------------------------------------------------------------------------


def _error_to_input_error(
    err: Mapping[str, Any], data: Any, positions: _Positions, file: str
) -> InputError:
    from omnicert.input.models import _TRAJECTORY_KEYS, _kind

    loc: list[str | int] = list(err["loc"])
    # Discriminated unions add the tag to the location: trajectory.circle.radius.
    if len(loc) >= 2 and loc[0] == "trajectory" and loc[1] in _TRAJECTORY_KEYS:
        loc.pop(1)
    ctx = err.get("ctx") or {}
    etype = err["type"]
    message = err["msg"]
    allowed = ""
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
        import difflib  # error messages only

        close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
        if close:
            message += f"; did you mean {close[0]!r}?"
        allowed = "allowed: " + ", ".join(known)
        key_pos = True
    elif etype == "missing":
        message = "is required but missing"
        parent = path[:-1]
        known = _known_keys(parent, data)
        if known:
            allowed = f"{_format_path(parent) or 'the top level'} takes: " + ", ".join(known)
    elif etype == "union_tag_invalid":
        message = f"unknown trajectory type {ctx.get('tag')!r}"
        allowed = "allowed: " + ", ".join(_TRAJECTORY_KEYS)
        path = (*path, "type")
    elif etype == "union_tag_not_found":
        message = "trajectory.type is required"
        allowed = "allowed: " + ", ".join(_TRAJECTORY_KEYS)
    elif etype in ("model_type", "model_attributes_type", "dict_type"):
        message = f"must be a mapping, got {_kind(_lookup(data, path))}"
    elif etype == "literal_error":
        message = f"must be {ctx.get('expected', 'one of the allowed values')}"
    elif etype in ("bool_type", "bool_parsing"):
        message = f"must be true or false, got {_kind(_lookup(data, path))}"
    elif etype in ("string_type",):
        message = f"must be text, got {_kind(_lookup(data, path))}"
    if (
        etype not in ("extra_forbidden", "missing", "union_tag_invalid", "union_tag_not_found")
        and message.endswith(")")
        and " (allowed: " in message
    ):
        message, allowed = message.rsplit(" (", 1)
        allowed = allowed[:-1]
    where = positions.of(path, key=key_pos)
    line, col = where if where is not None else (None, None)
    return InputError(file, line, col, _format_path(path), message, allowed)


def _lookup(data: Any, path: Path_) -> Any:
    cur = data
    for p in path:
        try:
            cur = cur[p]
        except (KeyError, IndexError, TypeError):
            return None
    return cur


def _known_keys(parent: Path_, data: Any) -> tuple[str, ...]:
    from omnicert.input.models import _SECTION_KEYS, _TRAJECTORY_KEYS

    if parent == ("trajectory",):
        kind = _lookup(data, ("trajectory", "type"))
        return _TRAJECTORY_KEYS.get(kind, ("type",)) if isinstance(kind, str) else ("type",)
    return _SECTION_KEYS.get(parent, ())


# -------------------------------------------------------------------------------------------
# Building the spec
# -------------------------------------------------------------------------------------------


def _decimal_text(q: Fraction) -> str:
    """Shortest exact text of a rational: a terminating decimal when there is one."""
    if q.denominator == 1:
        return str(q.numerator)
    d = q.denominator
    twos = fives = 0
    while d % 2 == 0:
        d //= 2
        twos += 1
    while d % 5 == 0:
        d //= 5
        fives += 1
    if d != 1:
        return f"{q.numerator}/{q.denominator}"
    digits = max(twos, fives)
    scaled = q * 10**digits
    sign = "-" if scaled < 0 else ""
    s = str(abs(scaled.numerator)).rjust(digits + 1, "0")
    return f"{sign}{s[:-digits]}.{s[-digits:]}".rstrip("0").rstrip(".")


def _jsonable(value: Any) -> Any:
    """Plain JSON data of a validated tree; numbers as exact decimal text.

    A field that is None (not given, and no default) is left out.
    """
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items() if v is not None}
    if isinstance(value, Fraction):
        return _decimal_text(value)
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _read_waypoints(
    spec_in: Mapping[str, Any], base_dir: Path, file: str, positions: _Positions
) -> Waypoints:
    line, col = positions.of(("trajectory", "file")) or (None, None)

    def fail(message: str, allowed: str = "") -> InputError:
        return InputError(file, line, col, "trajectory.file", message, allowed)

    raw = Path(spec_in["file"])
    if raw.is_absolute():
        raise fail(
            f"{spec_in['file']!r} is an absolute path", "a path relative to the YAML file's folder"
        )
    base = base_dir.resolve()
    target = (base / raw).resolve()
    if not target.is_relative_to(base):
        raise fail(
            f"{spec_in['file']!r} leaves the YAML file's folder", "a path inside that folder"
        )
    if not target.is_file():
        raise fail(
            f"the CSV file {spec_in['file']!r} does not exist", "an existing CSV of t,x,y,phi"
        )
    csv_name = str(Path(file).parent / raw) if file else str(target)
    data = target.read_bytes()[: MAX_FILE_BYTES * 8 + 1]
    if len(data) > MAX_FILE_BYTES * 8:
        raise fail(f"the CSV file is larger than {MAX_FILE_BYTES * 8} bytes")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(csv_name, None, None, "", "is not UTF-8 text") from None
    import csv  # waypoints only

    reader = csv.reader(io.StringIO(text))
    rows: list[list[float]] = []
    last_line: int | None = None
    header_seen = False
    for row in reader:
        lineno = reader.line_num
        if not row or all(not c.strip() for c in row):
            continue
        if not header_seen:
            header = [c.strip().lower() for c in row]
            if header != ["t", "x", "y", "phi"]:
                raise InputError(
                    csv_name, lineno, 1, "header", f"is {','.join(row)!r}", "exactly t,x,y,phi"
                )
            header_seen = True
            continue
        if len(row) != 4:
            raise InputError(
                csv_name, lineno, 1, "row", f"has {len(row)} columns", "4 columns t,x,y,phi"
            )
        vals = []
        for j, cell in enumerate(row):
            name = ("t", "x", "y", "phi")[j]
            try:
                v = float(cell)
            except ValueError:
                raise InputError(
                    csv_name, lineno, j + 1, name, f"{cell.strip()!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise InputError(
                    csv_name,
                    lineno,
                    j + 1,
                    name,
                    f"{cell.strip()!r} is not finite",
                    "finite numbers",
                )
            if abs(v) > MAX_MAGNITUDE:
                raise InputError(
                    csv_name,
                    lineno,
                    j + 1,
                    name,
                    f"{cell.strip()!r} is too large in size",
                    f"|x| ≤ {float(MAX_MAGNITUDE):g} in SI units",
                )
            vals.append(v)
        if rows and vals[0] <= rows[-1][0]:
            raise InputError(
                csv_name,
                lineno,
                1,
                "t",
                f"{vals[0]:g} does not increase",
                "strictly increasing times",
            )
        rows.append(vals)
        last_line = lineno
        if len(rows) > MAX_CSV_ROWS:
            raise InputError(
                csv_name,
                lineno,
                1,
                "",
                f"has more than {MAX_CSV_ROWS} rows",
                f"at most {MAX_CSV_ROWS}",
            )
    if not header_seen:
        raise InputError(
            csv_name, None, None, "", "is empty", "a header t,x,y,phi and at least 2 rows"
        )
    need = 3 if spec_in["periodic"] else 2
    if len(rows) < need:
        raise InputError(
            csv_name, None, None, "", f"has {len(rows)} rows", f"at least {need} waypoints"
        )
    if spec_in["periodic"] and rows[0][1:] != rows[-1][1:]:
        raise InputError(
            csv_name,
            last_line,
            1,
            "",
            "is periodic but its last row does not repeat the first",
            "with periodic: true the last x,y,phi equal the first",
        )
    cols = list(zip(*rows, strict=True))
    return Waypoints(
        times=tuple(cols[0]),
        xs=tuple(cols[1]),
        ys=tuple(cols[2]),
        phis=tuple(cols[3]),
        periodic=spec_in["periodic"],
        source=raw.name,
    )


def _reference(
    traj: Mapping[str, Any], base_dir: Path, file: str, positions: _Positions
) -> Reference:
    kind = traj["type"]
    if kind == "circle":
        return Circle(
            radius=traj["radius"],
            angular_rate=traj["angular_rate"],
            center=(traj["center"][0], traj["center"][1]),
            phase=traj["phase"],
            heading=traj["heading"],
        )
    if kind == "lemniscate":
        return Lemniscate(
            size=traj["size"],
            angular_rate=traj["angular_rate"],
            center=(traj["center"][0], traj["center"][1]),
            heading=traj["heading"],
        )
    if kind == "line":
        return Line(
            start=(traj["start"][0], traj["start"][1]),
            velocity=(traj["velocity"][0], traj["velocity"][1]),
            heading=traj["heading"],
        )
    assert kind == "waypoints"
    return _read_waypoints(traj, base_dir, file, positions)


def _warnings(
    tree: Mapping[str, Any], data: Mapping[str, Any], file: str, positions: _Positions
) -> tuple[InputWarning, ...]:
    """The plausibility warnings of a validated tree, at their nodes' positions.

    Not validation: computed once from the validated tree (docs/input.md#plausibility).
    """
    return plausibility_warnings(tree, data, file, positions.of)


# -------------------------------------------------------------------------------------------
# Step 3: validation by the models
# -------------------------------------------------------------------------------------------

#: A validated document: every field of every section, defaults filled in (:func:`_model_tree`).
_Tree = dict[str, Any]


def _model_tree(model: Any) -> Any:
    """The tree of a validated model: a mapping of every field, recursively."""
    from pydantic import BaseModel

    if isinstance(model, BaseModel):
        return {k: _model_tree(getattr(model, k)) for k in type(model).model_fields}
    return model


def _validated_tree(
    data: Any, positions: _Positions, file: str
) -> tuple[_Tree, tuple[tuple[str, Fraction, Fraction], ...] | None]:
    """Validate with the pydantic models: the tree and the plant box, or the first error."""
    from omnicert.input.models import SpecIn, ValidationError, _parameter_box

    try:
        model = SpecIn.model_validate(data)
    except ValidationError as exc:
        # A misspelt key is also a missing one: report the unknown key first (it carries the
        # "did you mean" suggestion), then the other problems in file order.
        ranked = sorted(
            (
                (e["type"] != "extra_forbidden", _error_to_input_error(e, data, positions, file))
                for e in exc.errors()
            ),
            key=lambda pe: (pe[0], pe[1].line or 0, pe[1].column or 0),
        )
        errors = [e for _, e in ranked]
        first = errors[0]
        first.others = tuple(errors[1:])  # every problem is reported (InputError.problems)
        raise first from None
    box = _parameter_box(model.plant, model.robot) if model.plant is not None else None
    return _model_tree(model), box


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
            "a mapping with robot, gains, trajectory",
        )
    tree, box = _validated_tree(data, positions, file)
    base_dir = base_dir or Path.cwd()
    reference = _reference(tree["trajectory"], base_dir, file, positions)
    r = tree["robot"]
    robot = RobotParameters(
        mass=r["mass"],
        yaw_inertia=r["yaw_inertia"],
        wheel_inertia=r["wheel_inertia"],
        wheel_radius=r["wheel_radius"],
        wheel_distance=r["wheel_distance"],
        wheel_angle_deg=r["wheel_angle_deg"],
    )
    g = tree["gains"]
    gains = Gains(K1=g["K1"], K2=g["K2"], R=g["R"])
    init = None
    if tree["initial_state"] is not None:
        p, v = tree["initial_state"]["pose"], tree["initial_state"]["velocity"]
        init = InitialState(pose=(p[0], p[1], p[2]), velocity=(v[0], v[1], v[2]))
    limits = Limits(tree["limits"]["wheel_torque"]) if tree["limits"] is not None else None
    q = tree["requirements"]
    requirements = Requirements(
        min_decay_rate=q["min_decay_rate"],
        min_region=q["min_region"],
        max_tracking_error=q["max_tracking_error"],
        max_heading_error_deg=q["max_heading_error_deg"],
    )
    plant = ParameterBox(robot, box) if box is not None else None
    name = tree["name"] or (Path(file).stem if file and not file.startswith("<") else "unnamed")
    document = json.dumps(_jsonable(tree), sort_keys=True)
    return Spec(
        name=name[:80],
        robot=robot,
        gains=gains,
        trajectory=reference,
        initial_state=init,
        limits=limits,
        requirements=requirements,
        source=Source(file, sha256),
        document=document,
        warnings=_warnings(tree, data, file, positions),
        plant=plant,
    )


_TEXT_KEYS = {"name", "type", "file"}


def _numbers_from_text(value: Any, key: str = "") -> Any:
    """Turn the exact decimal/rational strings of a stored document back into Fractions."""
    if isinstance(value, dict):
        return {k: _numbers_from_text(v, k) for k, v in value.items()}
    if isinstance(value, list):
        return [_numbers_from_text(v, key) for v in value]
    if isinstance(value, str) and key not in _TEXT_KEYS and value != "tangent":
        # Bounded like a YAML number (docs/input-limits.md): a stored document is as hostile
        # as a gains.yaml (it travels inside certificate files).
        try:
            return parse_rational(value) if "/" in value else parse_decimal(value)
        except ValueError:
            return value
    return value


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


def read_document(path: str | Path) -> tuple[Any, _Positions, str, bytes]:
    """Read and convert a gains.yaml to plain data with positions (steps 1-2).

    Returns
    -------
    data, positions, file, raw
        The plain data, the node positions, the file name as given, and its bytes.
    """
    file = str(path)
    p = Path(path)
    try:
        if file == "-":  # standard input (a pre-commit hook or a pipe); paths are relative to .
            file = "<stdin>"
            raw = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
        else:
            with p.open("rb") as fh:
                raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError(file, None, None, "", "no such file", "the path of a gains.yaml") from None
    except IsADirectoryError:
        raise InputError(
            file, None, None, "", "is a directory", "the path of a gains.yaml"
        ) from None
    except OSError as exc:
        raise InputError(file, None, None, "", f"cannot be read: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(
            file, None, None, "", f"is larger than {MAX_FILE_BYTES} bytes", "at most 1 MiB"
        )
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line, col = before.count(b"\n") + 1, exc.start - (before.rfind(b"\n") + 1) + 1
        raise InputError(
            file, line, col, "", f"is not UTF-8 text (byte {exc.start})", "UTF-8 text"
        ) from None
    if "\x00" in text:
        raise InputError(file, None, None, "", "contains a NUL character", "UTF-8 text")
    root = _compose(text, file)
    if root is None:
        raise InputError(
            file, None, None, "", "is empty", "a mapping with robot, gains, trajectory"
        )
    data, positions = _convert(root, file)
    return data, positions, file, raw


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


def __getattr__(name: str) -> Any:
    # The pydantic models (load.SpecIn, load.RobotIn, ...) are in omnicert.input.models, imported
    # on first use (the module docstring).
    if name.endswith("In") and not name.startswith("_"):
        from omnicert.input import models as input_models

        if name in input_models.__all__:
            return getattr(input_models, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
