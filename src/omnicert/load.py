"""The only reader of gains.yaml: file → validated :class:`~omnicert.spec.Spec`.

Reading is in three steps, each of which may stop with a one-line
:class:`~omnicert.errors.InputError` (``FILE:LINE:COL: field.path: what is wrong (allowed)``):

1. **Compose** the YAML 1.2 text with ruamel.yaml into nodes, never constructing Python objects
   from tags (safe by construction: a ``!!python/object`` tag is only a string here, and is
   rejected).  The file's size, its nesting depth and the number of nodes after alias
   expansion are limited (a "billion laughs" anchor bomb stops at the node limit).
2. **Convert** nodes to plain data, keeping every node's line and column, rejecting duplicate
   keys, non-string keys and unknown tags.  Numbers become the exact rational of their decimal
   text (docs/input.md#exact-inputs).
3. **Validate** with pydantic models whose errors are mapped back to the nodes' positions.

``input_schema()`` returns the JSON Schema of the same models (``omnicert schema``).
"""

from __future__ import annotations

import csv
import difflib
import hashlib
import io
import json
import math
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Annotated, Any, Literal, TypeAlias

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    ValidationError,
    WithJsonSchema,
    model_validator,
)
from pydantic.functional_validators import PlainValidator
from pydantic_core import PydanticCustomError

from omnicert.errors import InputError
from omnicert.files import callable_module
from omnicert.gains import Definiteness, Gains, definiteness_problem
from omnicert.model import RobotParameters
from omnicert.numbers import MAX_SIGNIFICANT_DIGITS, Matrix3, parse_decimal, parse_rational
from omnicert.plant import PLANT_PARAMETERS, ParameterBox
from omnicert.spec import InitialState, Limits, Requirements, Source, Spec, angle_warning
from omnicert.trajectory import Circle, Heading, Lemniscate, Line, Reference, Waypoints

__all__ = [
    "MAX_CSV_ROWS",
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "input_schema",
    "load_spec",
    "spec_from_data",
    "spec_from_document",
]

#: Largest gains.yaml accepted [bytes] (docs/input.md#number-limits).
MAX_FILE_BYTES = 1 << 20
#: Largest magnitude of any number in the input [SI].  Far beyond any robot, and small enough
#: that squares and products of inputs (a = 3I_φ/(2r²), (a·n*)², speed factors up to 100) stay
#: finite floats: without it, 1e400 or a radius of 1e-400 crashed the analyses with an
#: OverflowError (exit 4) instead of an input error.
MAX_MAGNITUDE = Fraction(10**9)
#: Smallest value of a quantity that must be positive [SI] (1/MAX_MAGNITUDE, same reason).
MIN_POSITIVE = Fraction(1, 10**9)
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
# Step 3: validation models
# -------------------------------------------------------------------------------------------


def _number(value: Any) -> Fraction:
    q = _parse_number(value)
    if abs(q) > MAX_MAGNITUDE:
        raise PydanticCustomError(
            "magnitude",
            "is too large in size (allowed: |x| ≤ {m} in SI units)",
            {"m": f"{float(MAX_MAGNITUDE):g}"},
        )
    return q


def _parse_number(value: Any) -> Fraction:
    if isinstance(value, bool):
        raise PydanticCustomError(
            "number", "must be a number, got {got}", {"got": str(value).lower()}
        )
    if isinstance(value, Fraction):
        return value
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise PydanticCustomError(
                "finite", "must be a finite number, got {got}", {"got": repr(value)}
            )
        return Fraction(repr(value))
    if value is None:
        raise PydanticCustomError("number", "must be a number, got null", {})
    if isinstance(value, str):
        raise PydanticCustomError(
            "number", "must be a number, got the text {got}", {"got": repr(value[:40])}
        )
    raise PydanticCustomError(
        "number", "must be a number, got a {got}", {"got": type(value).__name__}
    )


def _positive(value: Any) -> Fraction:
    q = _number(value)
    if q <= 0:
        raise PydanticCustomError("positive", "must be > 0, got {got}", {"got": f"{float(q):g}"})
    if q < MIN_POSITIVE:
        raise PydanticCustomError(
            "positive",
            "is too small (allowed: ≥ {m} in SI units)",
            {"m": f"{float(MIN_POSITIVE):g}"},
        )
    return q


def _nonnegative(value: Any) -> Fraction:
    q = _number(value)
    if q < 0:
        raise PydanticCustomError("nonnegative", "must be ≥ 0, got {got}", {"got": f"{float(q):g}"})
    return q


_NUMBER_SCHEMA = {
    "type": "number",
    "minimum": -float(MAX_MAGNITUDE),
    "maximum": float(MAX_MAGNITUDE),
}
Real = Annotated[Fraction, PlainValidator(_number), WithJsonSchema(_NUMBER_SCHEMA)]
Positive = Annotated[
    Fraction,
    PlainValidator(_positive),
    WithJsonSchema({**_NUMBER_SCHEMA, "minimum": float(MIN_POSITIVE)}),
]
NonNegative = Annotated[
    Fraction, PlainValidator(_nonnegative), WithJsonSchema({**_NUMBER_SCHEMA, "minimum": 0})
]


def _vector_validator(n: int) -> Callable[[Any], tuple[Fraction, ...]]:
    def check(value: Any) -> tuple[Fraction, ...]:
        if not isinstance(value, list) or len(value) != n:
            got = f"a list of {len(value)}" if isinstance(value, list) else _kind(value)
            raise PydanticCustomError(
                "vector", "must be a list of {n} numbers, got {got}", {"n": n, "got": got}
            )
        out = []
        for i, v in enumerate(value):
            try:
                out.append(_number(v))
            except PydanticCustomError as exc:
                raise PydanticCustomError(
                    "entry", "{message}", {"message": exc.message(), "index": [i]}
                ) from None
        return tuple(out)

    return check


def _vector_schema(n: int) -> dict[str, Any]:
    return {"type": "array", "items": _NUMBER_SCHEMA, "minItems": n, "maxItems": n}


Vec2: TypeAlias = Annotated[
    tuple[Fraction, ...], PlainValidator(_vector_validator(2)), WithJsonSchema(_vector_schema(2))
]
Vec3: TypeAlias = Annotated[
    tuple[Fraction, ...], PlainValidator(_vector_validator(3)), WithJsonSchema(_vector_schema(3))
]


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, Fraction | int | float):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return "null" if value is None else type(value).__name__


def _gain(value: Any) -> Matrix3:
    allowed = "a list of 3 numbers (diagonal) or a symmetric 3x3 list of lists"
    if not isinstance(value, list) or len(value) != 3:
        raise PydanticCustomError(
            "gain", "must be {allowed}, got {got}", {"allowed": allowed, "got": _kind(value)}
        )
    if all(not isinstance(v, list) for v in value):
        diag = []
        for i, v in enumerate(value):
            try:
                diag.append(_number(v))
            except PydanticCustomError as exc:
                raise PydanticCustomError(
                    "entry", "{message}", {"message": exc.message(), "index": [i]}
                ) from None
        z = Fraction(0)
        return ((diag[0], z, z), (z, diag[1], z), (z, z, diag[2]))
    rows: list[tuple[Fraction, Fraction, Fraction]] = []
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != 3:
            raise PydanticCustomError(
                "entry",
                "row must be a list of 3 numbers, got {got} ({allowed})",
                {"got": _kind(row), "allowed": allowed, "index": [i]},
            )
        entries = []
        for j, v in enumerate(row):
            try:
                entries.append(_number(v))
            except PydanticCustomError as exc:
                raise PydanticCustomError(
                    "entry", "{message}", {"message": exc.message(), "index": [i, j]}
                ) from None
        rows.append((entries[0], entries[1], entries[2]))
    for i in range(3):
        for j in range(i + 1, 3):
            if rows[i][j] != rows[j][i]:
                raise PydanticCustomError(
                    "entry",
                    "is not symmetric: [{i}][{j}] = {a} but [{j}][{i}] = {b} "
                    "(a full gain must be symmetric)",
                    {
                        "i": i,
                        "j": j,
                        "a": f"{float(rows[i][j]):g}",
                        "b": f"{float(rows[j][i]):g}",
                        "index": [j, i],
                    },
                )
    return tuple(rows)


_GAIN_SCHEMA = {
    "description": "a list of 3 numbers (diagonal) or a symmetric 3x3 list of lists",
    "oneOf": [
        {"type": "array", "items": _NUMBER_SCHEMA, "minItems": 3, "maxItems": 3},
        {
            "type": "array",
            "minItems": 3,
            "maxItems": 3,
            "items": {"type": "array", "items": _NUMBER_SCHEMA, "minItems": 3, "maxItems": 3},
        },
    ],
}
GainMatrix = Annotated[Matrix3, PlainValidator(_gain), WithJsonSchema(_GAIN_SCHEMA)]


def _heading(value: Any) -> Heading:
    if value == "tangent":
        return "tangent"
    if isinstance(value, str):
        raise PydanticCustomError(
            "heading", "must be 'tangent' or a number [rad], got {got}", {"got": repr(value[:40])}
        )
    try:
        return _number(value)
    except PydanticCustomError as exc:
        raise PydanticCustomError(
            "heading", "{message} (or 'tangent')", {"message": exc.message()}
        ) from None


HeadingField = Annotated[
    Fraction | Literal["tangent"],
    PlainValidator(_heading),
    WithJsonSchema({"oneOf": [{"const": "tangent"}, {"type": "number"}]}),
]


class _Model(BaseModel):
    model_config = ConfigDict(
        extra="forbid", frozen=True, arbitrary_types_allowed=True, defer_build=True
    )


class RobotIn(_Model):
    """robot: physical parameters (SI)."""

    mass: Positive = Field(description="M_p [kg]")
    yaw_inertia: Positive = Field(description="I_p [kg m^2]; not given in the paper")
    wheel_inertia: Positive = Field(description="I_phi [kg m^2], the paper's I_r")
    wheel_radius: Positive = Field(description="r [m]")
    wheel_distance: Positive = Field(description="L [m], centre to wheel")
    wheel_angle_deg: Real = Field(
        default=Fraction(30), description="delta [deg]; the model's D is constant only at 30"
    )

    @model_validator(mode="after")
    def _thirty(self) -> RobotIn:
        if self.wheel_angle_deg != 30:
            raise PydanticCustomError(
                "field:wheel_angle_deg",
                "is {got}, but the model (4) has a constant D only at δ = 30° "
                "(docs/paper-errata.md#model) (allowed: 30)",
                {"got": f"{float(self.wheel_angle_deg):g}"},
            )
        return self


class GainsIn(_Model):
    """gains: K1 ⪰ 0, K2 ≻ 0, R ≻ 0 (eq. 29)."""

    K1: GainMatrix = Field(description="position-error gain, positive semidefinite")
    K2: GainMatrix = Field(description="velocity-error gain, positive definite")
    R: GainMatrix = Field(description="damping of eq. (18), positive definite")

    @model_validator(mode="after")
    def _definite(self) -> GainsIn:
        for name, required in (
            ("K1", Definiteness.POSITIVE_SEMIDEFINITE),
            ("K2", Definiteness.POSITIVE_DEFINITE),
            ("R", Definiteness.POSITIVE_DEFINITE),
        ):
            problem = definiteness_problem(getattr(self, name), required)
            if problem:
                allowed = "K1 ⪰ 0" if name == "K1" else f"{name} ≻ 0"
                raise PydanticCustomError(
                    f"field:{name}", "{p} (allowed: {a})", {"p": problem, "a": allowed}
                )
        return self


def _check_tangent(heading: Heading, rate: Fraction) -> None:
    if heading == "tangent" and rate == 0:
        raise PydanticCustomError(
            "field:heading",
            "is 'tangent' but angular_rate is 0, so the path has no direction "
            "(allowed: a nonzero angular_rate, or a constant heading)",
            {},
        )


class CircleIn(_Model):
    """A circle run at a constant angular rate."""

    type: Literal["circle"]
    radius: Positive = Field(description="[m]")
    angular_rate: Real = Field(description="w [rad/s]")
    center: Vec2 = Field(default=(Fraction(0), Fraction(0)), description="[m]")
    phase: Real = Field(default=Fraction(0), description="theta0 [rad]")
    heading: HeadingField = Field(default="tangent", description="'tangent' or a constant [rad]")

    @model_validator(mode="after")
    def _tangent(self) -> CircleIn:
        _check_tangent(self.heading, self.angular_rate)
        return self


class LemniscateIn(_Model):
    """A Gerono lemniscate x = cx + A sin(wt), y = cy + (A/2) sin(2wt)."""

    type: Literal["lemniscate"]
    size: Positive = Field(description="A [m]")
    angular_rate: Real = Field(description="w [rad/s]")
    center: Vec2 = Field(default=(Fraction(0), Fraction(0)), description="[m]")
    heading: HeadingField = Field(default="tangent", description="'tangent' or a constant [rad]")

    @model_validator(mode="after")
    def _tangent(self) -> LemniscateIn:
        _check_tangent(self.heading, self.angular_rate)
        return self


class LineIn(_Model):
    """A straight line at constant velocity."""

    type: Literal["line"]
    start: Vec2 = Field(description="[m]")
    velocity: Vec2 = Field(description="[m/s]")
    heading: Real = Field(description="constant heading [rad] (a number only)")


class WaypointsIn(_Model):
    """A cubic spline through a CSV of t,x,y,phi rows."""

    type: Literal["waypoints"]
    file: str = Field(description="CSV path relative to the YAML file's folder")
    # Strict: YAML 1.2 booleans are true/false only; pydantic's lax mode would take "yes", 1.
    periodic: StrictBool = Field(default=False, description="the last row repeats the first")


TrajectoryIn = Annotated[
    CircleIn | LemniscateIn | LineIn | WaypointsIn, Field(discriminator="type")
]


class InitialStateIn(_Model):
    """The robot's state at the start."""

    pose: Vec3 = Field(description="q(0) = (x, y, phi) [m, m, rad]")
    velocity: Vec3 = Field(description="world-frame qdot(0) [m/s, m/s, rad/s]")


class LimitsIn(_Model):
    """Actuator limits."""

    wheel_torque: Positive = Field(description="[N m], each wheel")


class RequirementsIn(_Model):
    """What a certificate must also show."""

    min_decay_rate: NonNegative = Field(default=Fraction(0), description="[1/s]")
    min_region: Positive | None = Field(
        default=None,
        description="[m] radius of the ball of position errors e1 (with e2 = 0) that the "
        "certified region must hold; unset: any region (docs/verdicts.md#qualifiers)",
    )
    max_tracking_error: Positive | None = Field(
        default=None, description="steady-state position error ||(e11, e12)|| [m] (plant:)"
    )
    max_heading_error_deg: Positive | None = Field(
        default=None, description="steady-state heading error |e13| [deg] (plant:)"
    )


_RANGE_ALLOWED = "a list [lo, hi] with 0 < lo ≤ hi, or a mapping {rel: p} with 0 ≤ p < 1"


def _parameter_range(value: Any) -> tuple[Fraction, Fraction] | RelativeRangeIn:
    """One ``plant:`` entry: ``[lo, hi]`` or ``{nominal: x, rel: p}`` (nominal optional)."""
    if isinstance(value, list):
        if len(value) != 2:
            raise PydanticCustomError(
                "range",
                "must be a list of 2 numbers, got a list of {n} (allowed: {a})",
                {"n": len(value), "a": _RANGE_ALLOWED},
            )
        bounds = []
        for i, v in enumerate(value):
            try:
                bounds.append(_positive(v))
            except PydanticCustomError as exc:
                raise PydanticCustomError(
                    "entry", "{message}", {"message": exc.message(), "index": [i]}
                ) from None
        if bounds[0] > bounds[1]:
            raise PydanticCustomError("range", "has lo > hi (allowed: {a})", {"a": _RANGE_ALLOWED})
        return bounds[0], bounds[1]
    if isinstance(value, dict):
        for key in value:
            if key not in ("nominal", "rel"):
                raise PydanticCustomError(
                    "range",
                    "unknown key '{k}' (allowed: nominal, rel)",
                    {"k": str(key), "index": [str(key)]},
                )
        if "rel" not in value:
            raise PydanticCustomError("range", "needs rel (allowed: {a})", {"a": _RANGE_ALLOWED})
        try:
            rel = _nonnegative(value["rel"])
        except PydanticCustomError as exc:
            raise PydanticCustomError(
                "entry", "{message}", {"message": exc.message(), "index": ["rel"]}
            ) from None
        if rel >= 1:
            raise PydanticCustomError(
                "range",
                "rel must be < 1, got {got} (allowed: 0 ≤ rel < 1)",
                {"got": f"{float(rel):g}", "index": ["rel"]},
            )
        nominal = None
        if "nominal" in value:
            try:
                nominal = _positive(value["nominal"])
            except PydanticCustomError as exc:
                raise PydanticCustomError(
                    "entry", "{message}", {"message": exc.message(), "index": ["nominal"]}
                ) from None
        return RelativeRangeIn.model_construct(nominal=nominal, rel=rel)
    raise PydanticCustomError(
        "range",
        "must be a list or a mapping, got {got} (allowed: {a})",
        {"got": _kind(value), "a": _RANGE_ALLOWED},
    )


class RelativeRangeIn(_Model):
    """{nominal: x, rel: p}: the interval [x(1 − p), x(1 + p)]; x defaults to robot:'s value."""

    nominal: Fraction | None = None
    rel: Fraction


ParameterRange: TypeAlias = Annotated[
    tuple[Fraction, ...] | RelativeRangeIn,
    PlainValidator(_parameter_range),
    WithJsonSchema(
        {
            "oneOf": [
                {**_vector_schema(2), "items": {**_NUMBER_SCHEMA, "minimum": float(MIN_POSITIVE)}},
                {
                    "type": "object",
                    "properties": {
                        "nominal": {**_NUMBER_SCHEMA, "minimum": float(MIN_POSITIVE)},
                        "rel": {"type": "number", "minimum": 0, "exclusiveMaximum": 1},
                    },
                    "required": ["rel"],
                    "additionalProperties": False,
                },
            ]
        }
    ),
]


class PlantIn(_Model):
    """plant: the real robot's parameters as intervals; a parameter left out is exact."""

    mass: ParameterRange | None = Field(default=None, description="M_p [kg]")
    yaw_inertia: ParameterRange | None = Field(default=None, description="I_p [kg m^2]")
    wheel_inertia: ParameterRange | None = Field(default=None, description="I_phi [kg m^2]")
    wheel_radius: ParameterRange | None = Field(default=None, description="r [m]")
    wheel_distance: ParameterRange | None = Field(default=None, description="L [m]")


def _name(value: Any) -> str:
    if not isinstance(value, str):
        raise PydanticCustomError("name", "must be text, got {got}", {"got": _kind(value)})
    if not value or len(value) > 80 or not value.isprintable():
        raise PydanticCustomError(
            "name", "must be 1 to 80 printable characters, got {n} characters", {"n": len(value)}
        )
    return value


class SpecIn(_Model):
    """gains.yaml (docs/input.md)."""

    name: (
        Annotated[str, PlainValidator(_name), WithJsonSchema({"type": "string", "maxLength": 80})]
        | None
    ) = Field(default=None, description="case name; defaults to the file's stem")
    robot: RobotIn
    gains: GainsIn
    trajectory: TrajectoryIn
    initial_state: InitialStateIn | None = None
    limits: LimitsIn | None = None
    requirements: RequirementsIn = Field(default_factory=RequirementsIn)
    plant: PlantIn | None = Field(
        default=None, description="the real robot's parameter intervals (robust analysis)"
    )

    @model_validator(mode="after")
    def _plant_holds_model(self) -> SpecIn:
        if self.plant is not None:
            _parameter_box(self.plant, self.robot)
        return self


def _parameter_box(plant: PlantIn, robot: RobotIn) -> tuple[tuple[str, Fraction, Fraction], ...]:
    """The (name, lo, hi) of each plant: entry; each interval must hold robot:'s value."""
    out = []
    for name in PLANT_PARAMETERS:
        entry = getattr(plant, name)
        if entry is None:
            continue
        value: Fraction = getattr(robot, name)
        if isinstance(entry, RelativeRangeIn):
            if entry.nominal is not None and entry.nominal != value:
                raise PydanticCustomError(
                    "field:plant",
                    "nominal {n} differs from robot.{f} = {v}, the controller's model "
                    "(allowed: the robot's value, or leave nominal out)",
                    {
                        "n": f"{float(entry.nominal):g}",
                        "f": name,
                        "v": f"{float(value):g}",
                        "index": [name, "nominal"],
                    },
                )
            lo, hi = value * (1 - entry.rel), value * (1 + entry.rel)
        else:
            lo, hi = entry[0], entry[1]
        if not lo <= value <= hi:
            raise PydanticCustomError(
                "field:plant",
                "[{lo}, {hi}] does not hold robot.{f} = {v} (allowed: an interval that holds "
                "the controller's model value)",
                {
                    "lo": f"{float(lo):g}",
                    "hi": f"{float(hi):g}",
                    "f": name,
                    "v": f"{float(value):g}",
                    "index": [name],
                },
            )
        out.append((name, lo, hi))
    return tuple(out)


_SECTION_KEYS: dict[Path_, tuple[str, ...]] = {
    (): tuple(SpecIn.model_fields),
    ("robot",): tuple(RobotIn.model_fields),
    ("gains",): tuple(GainsIn.model_fields),
    ("initial_state",): tuple(InitialStateIn.model_fields),
    ("limits",): tuple(LimitsIn.model_fields),
    ("requirements",): tuple(RequirementsIn.model_fields),
    ("plant",): tuple(PlantIn.model_fields),
}
_TRAJECTORY_KEYS: dict[str, tuple[str, ...]] = {
    "circle": tuple(CircleIn.model_fields),
    "lemniscate": tuple(LemniscateIn.model_fields),
    "line": tuple(LineIn.model_fields),
    "waypoints": tuple(WaypointsIn.model_fields),
}


def _json_number(value: Any) -> Any:
    """Turn a default as pydantic prints it (a Fraction's text, "0") back into a JSON number."""
    if isinstance(value, list):
        return [_json_number(v) for v in value]
    if isinstance(value, str):
        try:
            q = Fraction(value)
        except (ValueError, ZeroDivisionError):
            return value
        return int(q) if q.denominator == 1 else float(q)
    return value


def _numeric_defaults(node: Any) -> None:
    """Make every default of a number or list-of-numbers field a number, in place."""
    if isinstance(node, dict):
        if "default" in node and node.get("type") in ("number", "array"):
            node["default"] = _json_number(node["default"])
        for v in node.values():
            _numeric_defaults(v)
    elif isinstance(node, list):
        for v in node:
            _numeric_defaults(v)


def input_schema() -> dict[str, Any]:
    """Return the JSON Schema of gains.yaml (``omnicert schema``)."""
    schema = SpecIn.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "omnicert gains.yaml"
    # Fractions print as text ("0"), which would make a default invalid under its own type.
    _numeric_defaults(schema)
    # The validator admits δ = 30° only (model (4) has a constant D only there).
    angle = schema["$defs"]["RobotIn"]["properties"]["wheel_angle_deg"]
    angle.pop("minimum", None)
    angle.pop("maximum", None)
    angle["const"] = 30
    return schema


# -------------------------------------------------------------------------------------------
# Error mapping
# -------------------------------------------------------------------------------------------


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
    """Plain JSON data of a validated model; numbers as their exact decimal text."""
    if isinstance(value, BaseModel):
        return {
            k: _jsonable(getattr(value, k))
            for k in type(value).model_fields
            if getattr(value, k) is not None
        }
    if isinstance(value, Fraction):
        return _decimal_text(value)
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _read_waypoints(
    spec_in: WaypointsIn, base_dir: Path, file: str, positions: _Positions
) -> Waypoints:
    line, col = positions.of(("trajectory", "file")) or (None, None)

    def fail(message: str, allowed: str = "") -> InputError:
        return InputError(file, line, col, "trajectory.file", message, allowed)

    raw = Path(spec_in.file)
    if raw.is_absolute():
        raise fail(
            f"{spec_in.file!r} is an absolute path", "a path relative to the YAML file's folder"
        )
    base = base_dir.resolve()
    target = (base / raw).resolve()
    if not target.is_relative_to(base):
        raise fail(f"{spec_in.file!r} leaves the YAML file's folder", "a path inside that folder")
    if not target.is_file():
        raise fail(f"the CSV file {spec_in.file!r} does not exist", "an existing CSV of t,x,y,phi")
    csv_name = str(Path(file).parent / raw) if file else str(target)
    data = target.read_bytes()[: MAX_FILE_BYTES * 8 + 1]
    if len(data) > MAX_FILE_BYTES * 8:
        raise fail(f"the CSV file is larger than {MAX_FILE_BYTES * 8} bytes")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(csv_name, None, None, "", "is not UTF-8 text") from None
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
    need = 3 if spec_in.periodic else 2
    if len(rows) < need:
        raise InputError(
            csv_name, None, None, "", f"has {len(rows)} rows", f"at least {need} waypoints"
        )
    if spec_in.periodic and rows[0][1:] != rows[-1][1:]:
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
        periodic=spec_in.periodic,
        source=raw.name,
    )


def _reference(traj: Any, base_dir: Path, file: str, positions: _Positions) -> Reference:
    if isinstance(traj, CircleIn):
        return Circle(
            radius=traj.radius,
            angular_rate=traj.angular_rate,
            center=(traj.center[0], traj.center[1]),
            phase=traj.phase,
            heading=traj.heading,
        )
    if isinstance(traj, LemniscateIn):
        return Lemniscate(
            size=traj.size,
            angular_rate=traj.angular_rate,
            center=(traj.center[0], traj.center[1]),
            heading=traj.heading,
        )
    if isinstance(traj, LineIn):
        return Line(
            start=(traj.start[0], traj.start[1]),
            velocity=(traj.velocity[0], traj.velocity[1]),
            heading=traj.heading,
        )
    assert isinstance(traj, WaypointsIn)
    return _read_waypoints(traj, base_dir, file, positions)


def _warnings(model: SpecIn) -> Iterator[str]:
    candidates: list[tuple[str, Fraction]] = []
    traj = model.trajectory
    if isinstance(traj, CircleIn):
        candidates.append(("trajectory.phase", traj.phase))
    if isinstance(traj, CircleIn | LemniscateIn | LineIn) and traj.heading != "tangent":
        candidates.append(("trajectory.heading", Fraction(traj.heading)))
    if model.initial_state is not None:
        candidates.append(("initial_state.pose[2]", model.initial_state.pose[2]))
    for path, value in candidates:
        w = angle_warning(path, value)
        if w:
            yield w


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
        line, col = positions.of(()) or (None, None)
        raise InputError(
            file,
            line,
            col,
            "",
            f"the document must be a mapping, got {_kind(data)}",
            "a mapping with robot, gains, trajectory",
        )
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
    base_dir = base_dir or Path.cwd()
    reference = _reference(model.trajectory, base_dir, file, positions)
    robot = RobotParameters(
        mass=model.robot.mass,
        yaw_inertia=model.robot.yaw_inertia,
        wheel_inertia=model.robot.wheel_inertia,
        wheel_radius=model.robot.wheel_radius,
        wheel_distance=model.robot.wheel_distance,
        wheel_angle_deg=model.robot.wheel_angle_deg,
    )
    gains = Gains(K1=model.gains.K1, K2=model.gains.K2, R=model.gains.R)
    init = None
    if model.initial_state is not None:
        p, v = model.initial_state.pose, model.initial_state.velocity
        init = InitialState(pose=(p[0], p[1], p[2]), velocity=(v[0], v[1], v[2]))
    limits = Limits(model.limits.wheel_torque) if model.limits is not None else None
    requirements = Requirements(
        min_decay_rate=model.requirements.min_decay_rate,
        min_region=model.requirements.min_region,
        max_tracking_error=model.requirements.max_tracking_error,
        max_heading_error_deg=model.requirements.max_heading_error_deg,
    )
    plant = (
        ParameterBox(robot, _parameter_box(model.plant, model.robot))
        if model.plant is not None
        else None
    )
    name = model.name or (Path(file).stem if file and not file.startswith("<") else "unnamed")
    document = json.dumps(_jsonable(model), sort_keys=True)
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
        warnings=tuple(_warnings(model)),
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


# ``omnicert.load(...)`` is the API function omnicert.api.load (docs/api.md#python-api).
sys.modules[__name__].__class__ = callable_module("load")
