"""The pydantic models of gains.yaml: the one validator of the input, and its JSON Schema.

Every document is validated by :class:`SpecIn` (:mod:`omnicert.input.validate` maps its errors
to the file's positions), whose rules docs/input.md is generated from; ``omnicert schema`` prints
:func:`input_schema`.  Importing pydantic and building the models is most of the input's share
of a closed-form check (docs/methods/closed-forms.md#start-up).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from fractions import Fraction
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

from omnicert.core.gains import Definiteness, definiteness_problem
from omnicert.core.plant import PLANT_PARAMETERS
from omnicert.core.trajectory import Heading
from omnicert.numeric.numbers import MAX_MAGNITUDE, MIN_POSITIVE, Matrix3

__all__ = [
    "CircleIn",
    "GainsIn",
    "InitialStateIn",
    "LemniscateIn",
    "LimitsIn",
    "LineIn",
    "PlantIn",
    "RelativeRangeIn",
    "RequirementsIn",
    "RobotIn",
    "SpecIn",
    "ValidationError",
    "WaypointsIn",
    "did_you_mean",
    "input_schema",
]

Path_ = tuple[str | int, ...]


#: What a number may be, in the "(allowed: …)" of a message about one.
_A_NUMBER = "a number, e.g. 9.58, -0.5 or 1e-3"


def did_you_mean(word: str, choices: Sequence[str]) -> str | None:
    """The allowed name ``word`` probably meant, case-insensitively (``k2`` → ``K2``), or None."""
    import difflib  # error messages only

    lower = {c.lower(): c for c in choices}
    if word.lower() in lower:
        return lower[word.lower()]
    close = difflib.get_close_matches(word.lower(), list(lower), n=1, cutoff=0.6)
    return lower[close[0]] if close else None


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
            "number",
            "must be a number, got {got} (allowed: {a})",
            {"got": str(value).lower(), "a": _A_NUMBER},
        )
    if isinstance(value, Fraction):
        return value
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise PydanticCustomError(
                "finite",
                "must be a finite number, got {got} (allowed: a finite number)",
                {"got": repr(value)},
            )
        return Fraction(repr(value))
    if value is None:
        raise PydanticCustomError(
            "number", "must be a number, got null (allowed: {a})", {"a": _A_NUMBER}
        )
    if isinstance(value, str):
        raise PydanticCustomError(
            "number",
            "must be a number, got the text {got} (allowed: {a})",
            {"got": repr(value[:40]), "a": _A_NUMBER},
        )
    raise PydanticCustomError(
        "number",
        "must be a number, got a {got} (allowed: {a})",
        {"got": type(value).__name__, "a": _A_NUMBER},
    )


def _positive(value: Any) -> Fraction:
    q = _number(value)
    if q <= 0:
        raise PydanticCustomError(
            "positive", "must be > 0, got {got} (allowed: a number > 0)", {"got": f"{float(q):g}"}
        )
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
        raise PydanticCustomError(
            "nonnegative",
            "must be ≥ 0, got {got} (allowed: a number ≥ 0)",
            {"got": f"{float(q):g}"},
        )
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
                "vector",
                "must be a list of {n} numbers, got {got} (allowed: [{a}])",
                {"n": n, "got": got, "a": ", ".join(["number"] * n)},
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
            "gain",
            "must be a 3×3 gain, got {got} (allowed: {allowed})",
            {"allowed": allowed, "got": _kind(value)},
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
                "row must be a list of 3 numbers, got {got} (allowed: {allowed})",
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
                    "(allowed: a symmetric gain, [{i}][{j}] = [{j}][{i}])",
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
        close = did_you_mean(value, ("tangent",))
        hint = f"; did you mean {close!r}?" if close else ""
        raise PydanticCustomError(
            "heading",
            "must be 'tangent' or a number [rad], got {got}{hint} "
            "(allowed: 'tangent' or a number [rad])",
            {"got": repr(value[:40]), "hint": hint},
        )
    try:
        return _number(value)
    except PydanticCustomError as exc:
        message, _, allowed = exc.message().partition(" (allowed: ")
        raise PydanticCustomError(
            "heading",
            "{message} (allowed: 'tangent', or {allowed})",
            {"message": message, "allowed": allowed.removesuffix(")") or "a number [rad]"},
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
    allowed = "1 to 80 printable characters"
    if not isinstance(value, str):
        raise PydanticCustomError(
            "name", "must be text, got {got} (allowed: {a})", {"got": _kind(value), "a": allowed}
        )
    if not value or len(value) > 80 or not value.isprintable():
        raise PydanticCustomError(
            "name",
            "must be {a}, got {n} characters (allowed: {a})",
            {"n": len(value), "a": allowed},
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
