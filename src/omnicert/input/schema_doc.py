"""The gains.yaml reference page (``docs/input.md``), generated from the input's validation models.

Every table comes from :func:`omnicert.input.load.input_schema` (the JSON Schema that
``omnicert schema`` prints), and every rule's example message is the message the loader gives
today, obtained by validating a small bad input at generation time.  So the page cannot say
something the loader does not do; a test (``tests/test_docs_input.py``) and the MkDocs hook
(``docs/hooks.py``) fail when the committed page is stale.

Regenerate with::

    python -m omnicert.input.schema_doc --write docs/input.md
"""

from __future__ import annotations

import argparse
import copy
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["input_reference", "main"]

#: The example of the page: the paper's Section 4 case.  It is validated when the page is made.
EXAMPLE = """\
name: paper-table1            # optional; defaults to the file's stem
robot:
  mass: 9.58                  # M_p [kg]
  yaw_inertia: 0.17           # I_p [kg m^2]; required (the paper does not give it)
  wheel_inertia: 0.52         # I_phi [kg m^2], the paper's I_r
  wheel_radius: 0.03812       # r [m]
  wheel_distance: 0.1877      # L [m], centre to wheel
  wheel_angle_deg: 30         # delta [deg]; only 30 is allowed
gains:                        # a list of 3 (diagonal) or a symmetric 3x3 list
  K1: [200, 200, 200]         # K1 ⪰ 0 (K1 = 0 is the paper's Proposition 6)
  K2: [200, 200, 100]         # K2 ≻ 0
  R:  [200, 200, 30]          # R ≻ 0
trajectory:
  type: circle                # circle | lemniscate | line | waypoints
  radius: 0.5                 # [m]
  center: [0, 0]              # [m]
  angular_rate: 0.5           # w [rad/s]
  heading: tangent            # 'tangent' or a constant [rad]
initial_state:                # optional; both fields or neither
  pose: [0, 0, 1.5]           # q(0) [m, m, rad]
  velocity: [0, 0, 0]         # world-frame q̇(0) [m/s, m/s, rad/s]
limits:                       # optional
  wheel_torque: 20            # [N m], each wheel
requirements:                 # optional
  min_decay_rate: 0.0         # [1/s]
"""

#: Sections of the page: (JSON key, schema definition, anchor, what the section is for).
_SECTIONS = (
    ("robot", "RobotIn", "robot", "The robot's physical parameters, in SI units."),
    ("gains", "GainsIn", "gains", "The gains of controller (29)."),
    (
        "initial_state",
        "InitialStateIn",
        "initial-state",
        "Optional. The robot's state when the controller starts.",
    ),
    ("limits", "LimitsIn", "limits", "Optional. Actuator limits."),
    ("requirements", "RequirementsIn", "requirements", "Optional. What a certificate must show."),
    (
        "plant",
        "PlantIn",
        "plant",
        "Optional. The real robot's parameters as intervals, for the "
        "[robust analysis](methods/robust.md): the controller keeps the model of `robot:`, "
        "and the robust certificates hold for every robot whose parameters lie in the box.",
    ),
)

#: The ``plant:`` section's example: a payload of up to 5 kg, the wheel inertia known to 15 %.
_PLANT_EXAMPLE = """\
plant:                        # optional; a parameter left out is exact
  mass: [9.58, 14.58]         # [lo, hi] in the parameter's unit (here kg)
  wheel_inertia: {rel: 0.15}  # robot.wheel_inertia ± 15 %
"""

_TRAJECTORIES = (
    ("circle", "CircleIn"),
    ("lemniscate", "LemniscateIn"),
    ("line", "LineIn"),
    ("waypoints", "WaypointsIn"),
)

#: A short CSV of a path that is still moving at its last row.
_MOVING_CSV = "t,x,y,phi\n0,0,0,0\n1,1,0,0\n2,2,0,0\n3,3,0,0\n"


def _number(x: float) -> str:
    text = f"{x:g}"
    if "e" in text:  # 1e+09 -> 1e9, 1e-09 -> 1e-9
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _describe(node: dict[str, Any]) -> str:
    """The type and range of a schema node, in words."""
    if "anyOf" in node:
        parts = [_describe(n) for n in node["anyOf"] if n.get("type") != "null"]
        return " or ".join(parts)
    if "discriminator" in node:
        return "a mapping: one of the shapes below, chosen by `type`"
    if "oneOf" in node:
        kinds = node["oneOf"]
        if any(k.get("const") == "tangent" for k in kinds):
            return "`tangent` or a number [rad]"
        if len(kinds) == 2 and all(k.get("type") == "array" for k in kinds):
            return "a list of 3 numbers (diagonal) or a symmetric 3×3 list of lists"
        return " or ".join(_describe(k) for k in kinds)
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        anchor = next((a for _, ref, a, _ in _SECTIONS if ref == name), "")
        return f"a mapping, [below](#{anchor})" if anchor else "a mapping"
    if "const" in node:
        value = node["const"]
        return f"`{value}`" if isinstance(value, str) else f"exactly {_number(value)}"
    kind = node.get("type")
    if kind == "number":
        lo, hi = node.get("minimum"), node.get("maximum")
        if lo is None or hi is None:
            return "a number"
        if lo == -hi:
            return f"a number, |x| ≤ {_number(hi)}"
        if lo > 0:
            return f"a number > 0, {_number(lo)} ≤ x ≤ {_number(hi)}"
        return f"a number, {_number(lo)} ≤ x ≤ {_number(hi)}"
    if kind == "array":
        n = node.get("minItems")
        item = node.get("items", {})
        if n is not None and n == node.get("maxItems") and item.get("type") == "number":
            return f"a list of {n} numbers, each |x| ≤ {_number(item['maximum'])}"
        return "a list"
    if kind == "string":
        if "maxLength" in node:
            return f"text, 1 to {node['maxLength']} printable characters"
        return "text"
    if kind == "boolean":
        return "`true` or `false`"
    return str(kind)


def _default(node: dict[str, Any], required: bool) -> str:
    if required:
        return "**required**"
    if "default" not in node or node["default"] is None:
        return "optional"
    value = node["default"]
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, list):
        return "`[" + ", ".join(_number(v) for v in value) + "]`"
    if isinstance(value, int | float):
        return f"`{_number(value)}`"
    return f"`{value}`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _table(schema: dict[str, Any], prefix: str) -> Iterator[str]:
    required = set(schema.get("required", ()))
    yield "| key | value | default | meaning |"
    yield "|---|---|---|---|"
    for key, node in schema["properties"].items():
        yield (
            f"| `{prefix}{key}` | {_cell(_describe(node))} | {_default(node, key in required)} "
            f"| {_cell(node.get('description', ''))} |"
        )


def _message(mutate: Callable[[dict[str, Any]], None], csv: str | None = None) -> str:
    """The loader's message for the example changed by ``mutate``."""
    from omnicert.errors import InputError
    from omnicert.input.load import spec_from_data

    data = _example_data()
    mutate(data)
    with tempfile.TemporaryDirectory() as folder:
        if csv is not None:
            (Path(folder) / "route.csv").write_text(csv)
        try:
            spec_from_data(data, file="gains.yaml", base_dir=Path(folder))
        except InputError as exc:
            return exc.one_line()
    raise AssertionError(f"the loader accepted a bad example: {data}")


def _example_data() -> dict[str, Any]:
    from omnicert.input.load import read_document

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "gains.yaml"
        path.write_text(EXAMPLE, encoding="utf-8")
        data = read_document(path)[0]
    return copy.deepcopy(data)


def _set(path: tuple[str | int, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    def mutate(data: dict[str, Any]) -> None:
        cur: Any = data
        for p in path[:-1]:
            cur = cur[p]
        cur[path[-1]] = value

    return mutate


def _drop(path: tuple[str, ...]) -> Callable[[dict[str, Any]], None]:
    def mutate(data: dict[str, Any]) -> None:
        cur: Any = data
        for p in path[:-1]:
            cur = cur[p]
        del cur[path[-1]]

    return mutate


def _waypoints(periodic: bool = False) -> Callable[[dict[str, Any]], None]:
    def mutate(data: dict[str, Any]) -> None:
        data["trajectory"] = {"type": "waypoints", "file": "route.csv", "periodic": periodic}

    return mutate


def _rules() -> Iterator[tuple[str, str, str, str]]:
    """(anchor, title, rule, the loader's message) for every rule beyond a field's type."""
    from fractions import Fraction

    yield (
        "rule-unknown-key",
        "Unknown keys",
        "Unknown keys are errors, with the known key probably meant suggested, compared "
        "without case (`k2` for `K2`, `wheel_raduis` for `wheel_radius`).  A misspelt required "
        "key is one error, the unknown key, not also a missing one.",
        _message(lambda d: d["gains"].update(k2=d["gains"].pop("K2"))),
    )
    yield (
        "rule-misspelt-value",
        "Misspelt names",
        "A trajectory `type` or a `heading` that is not one of the allowed names is an error, "
        "with the name probably meant suggested the same way (`cirlce` for `circle`, "
        "`Tangent` for `tangent`).",
        _message(_set(("trajectory", "type"), "cirlce")),
    )
    yield (
        "rule-wheel-angle",
        "Wheel angle",
        "`robot.wheel_angle_deg` must be 30: the inertia matrix D of model (4) is constant "
        "only there ([errata](paper-errata.md#model)).",
        _message(_set(("robot", "wheel_angle_deg"), Fraction(45))),
    )
    yield (
        "rule-gain-definiteness",
        "Definite gains",
        "K1 ⪰ 0, K2 ≻ 0 and R ≻ 0, checked exactly (a full gain by its exact LDLᵀ pivots).",
        _message(_set(("gains", "K2"), [Fraction(200), Fraction(0), Fraction(100)])),
    )
    yield (
        "rule-gain-symmetry",
        "Symmetric gains",
        "A full 3×3 gain must be symmetric.",
        _message(
            _set(
                ("gains", "R"),
                [
                    [Fraction(200), Fraction(1), Fraction(0)],
                    [Fraction(0), Fraction(200), Fraction(0)],
                    [Fraction(0), Fraction(0), Fraction(30)],
                ],
            )
        ),
    )
    yield (
        "rule-tangent-heading",
        "Tangent heading",
        "`heading: tangent` needs a path with a direction: a circle or lemniscate with a "
        "nonzero `angular_rate`.  A `line` takes a number only.",
        _message(_set(("trajectory", "angular_rate"), Fraction(0))),
    )
    yield (
        "rule-initial-state",
        "Initial state: both fields",
        "`initial_state` is all or nothing: with it, both `pose` and `velocity` are required.",
        _message(_drop(("initial_state", "velocity"))),
    )
    yield (
        "rule-positive",
        "Positive sizes",
        "Physical sizes (masses, inertias, lengths, the torque limit) must be > 0.",
        _message(_set(("robot", "mass"), Fraction(0))),
    )
    yield (
        "rule-magnitude",
        "Size of numbers",
        "Every number is bounded in size, so that products of inputs stay finite.",
        _message(_set(("robot", "mass"), Fraction(10**12))),
    )
    yield (
        "rule-waypoints-periodic",
        "Periodic waypoints",
        "With `periodic: true`, the last row of the CSV must repeat the first.",
        _message(_waypoints(periodic=True), _MOVING_CSV),
    )
    yield (
        "rule-waypoints-time",
        "Waypoint times",
        "CSV times must increase strictly.",
        _message(_waypoints(), "t,x,y,phi\n0,0,0,0\n2,1,0,0\n1,2,0,0\n"),
    )
    yield (
        "rule-waypoints-header",
        "Waypoint header",
        "The CSV header is exactly `t,x,y,phi`.",
        _message(_waypoints(), "time,x,y,heading\n0,0,0,0\n1,1,0,0\n"),
    )
    yield (
        "rule-waypoints-folder",
        "Waypoint file location",
        "The CSV path is relative to the YAML file's folder and may not leave it.",
        _message(lambda d: d.update(trajectory={"type": "waypoints", "file": "../route.csv"})),
    )


#: Slips of the example shown on the page: (what, the example's text, the slipped text).
_SLIPS = (
    ("a wheel radius in millimetres", "wheel_radius: 0.03812 ", "wheel_radius: 38.12   "),
    ("an angle in degrees", "heading: tangent ", "heading: 90      "),
    ("a yaw inertia in kg cm²", "yaw_inertia: 0.17 ", "yaw_inertia: 1700 "),
    ("a gain entry a million times too large", "K1: [200, 200, 200]", "K1: [2e8, 200, 200]"),
    ("a damping 10⁹ times too small", "K2: [200, 200, 100]", "K2: [200, 200, 1e-7]"),
)


def _warning_lines(old: str, new: str) -> list[str]:
    """The loader's warnings, as ``omnicert check`` prints them, for the example slipped."""
    from omnicert.input.load import load_spec

    assert old in EXAMPLE, old
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "gains.yaml"
        path.write_text(EXAMPLE.replace(old, new, 1), encoding="utf-8")
        spec = load_spec(path)
    lines = [w.one_line("warning").replace(str(path), "gains.yaml", 1) for w in spec.warnings]
    assert lines, f"the example with {new!r} gives no warning"
    return lines


def _plausibility() -> Iterator[str]:
    """The section on plausibility warnings (docs/input.md#plausibility)."""
    from omnicert.input import plausibility as p

    yield from (
        "## Plausibility warnings {#plausibility}",
        "",
        "A file can be valid and still not say what its author meant: a wheel radius typed in "
        "millimetres, an angle in degrees, an inertia or a gain several orders of magnitude "
        "from the robot's scale. omnicert compares each such value with a broad band that "
        "every (3,0) robot it is for lies in, from lab robots to industrial bases, and warns "
        "when it is outside: one line on stderr per warning, `FILE:LINE:COL: warning: "
        "field.path: what looks wrong; did you mean ...? (plausible: ...)`, and the same line "
        "without `warning:` in the result's `warnings` list ([JSON](verdicts.md#json)). The "
        '"did you mean" is given when a unit slip puts the value inside its band. A warning '
        "changes nothing else: the file is checked as written.",
        "",
        "With `omnicert check --strict` (and `omnicert sweep --strict`, for the file and every "
        "point of the grid) each warning is an [input error](verdicts.md#input-error) "
        "instead: the same lines on stderr, exit 2, nothing solved and nothing written; with "
        "`--format json` they are the `problems` of the [input-error object]"
        "(verdicts.md#input-errors), each with its `suggestion`. CI can gate on them "
        "([howto](howto/ci.md#strict)).",
        "",
        "Every file under `certificates/` (the paper's Table 1 among them) is inside every band.",
        "",
        "| field | plausible | why |",
        "|---|---|---|",
    )
    for fields, band, why in p.bands():
        names = ", ".join(f"`{f}`" for f in fields)
        yield f"| {names} | {_cell(band)} | {_cell(why)} |"
    yield from (
        "",
        "How they are checked:",
        "",
        "- **Lengths** are compared with their band as given. Above it, the value divided by "
        "1000 (millimetres typed as metres), then by 100 (centimetres), is suggested when it "
        "lands inside.",
        f"- **Angles** in radians (`trajectory.heading`, `trajectory.phase`, "
        f"`initial_state.pose[2]`) above 2π = {p.ANGLE_LIMIT:.4f} in size are probably "
        "degrees; the value in radians is suggested.",
        "- **Inertias** are compared with the robot's mass and size: `robot.yaw_inertia` as "
        "a multiple k of M·L², `robot.wheel_inertia` as a multiple of M·r². Above the band, "
        "the value in kg m² read as kg mm², g cm², g mm² or kg cm² (in that order) is "
        "suggested when it lands inside. An inertia compared with a length that is itself "
        "out of its band is not warned about again.",
        "- **Gains** are compared with the robot's scale D = diag(d1, d1, d3) of model (4), "
        "d1 = M + 3I_φ/(2r²), d3 = I_p + 3I_φL²/r², channel by channel (x, y, φ, with each "
        "gain's diagonal entries k1, k2, r): the closed loop D ë = −(I + K1)e − (R + K2)ė "
        "has the natural frequency ω_n = √((1 + k1)/d) and the damping ratio "
        "ζ = (r + k2)/(2√((1 + k1)d)). An ω_n out of its band names the K1 entry; a ζ out of "
        "its band names the K1 entry when it stands out more from the gain's other channels "
        "(under the square root) than R + K2 does, else the larger of the K2 and R entries. "
        "A gain named by no channel is then checked for the spread of its eigenvalues. The "
        "channel checks are skipped when a robot value is out of its band (the scale D would "
        "be wrong with it).",
        "",
        "The warnings of the example above, slipped in one place each:",
        "",
    )
    for what, old, new in _SLIPS:
        yield f"{what.capitalize()} (`{new.strip()}`):"
        yield ""
        yield "```text"
        yield from _warning_lines(old, new)
        yield "```"
        yield ""


def _plant_notes() -> list[str]:
    """What the ``plant:`` table does not say: the two forms of an entry, and their rules."""
    from omnicert.input.load import spec_from_data

    data = _example_data()
    data["plant"] = {"mass": [9.58, 14.58], "wheel_inertia": {"rel": 0.15}}  # _PLANT_EXAMPLE
    spec_from_data(data, file="gains.yaml")  # the example is valid input
    bad = _message(_set(("plant",), {"mass": [10, 12]}))
    nominal = _message(_set(("plant",), {"mass": {"nominal": 10, "rel": 0.1}}))
    return [
        "Each entry is `[lo, hi]` with 0 < lo ≤ hi, or `{rel: p}` with 0 ≤ p < 1 for "
        "robot's value × (1 ± p) (`nominal:` may repeat robot's value). The interval must "
        "hold the value of `robot:`, the model the controller is built from:",
        "",
        "```yaml",
        _PLANT_EXAMPLE.rstrip("\n"),
        "```",
        "",
        "```text",
        bad,
        nominal,
        "```",
        "",
        "With `plant:`, `check` also runs the robust analysis (rate over the box, ultimate "
        "error bound) and a nominal speed margin is not reported: a margin must hold for "
        "every robot of the box. `requirements.max_tracking_error` and "
        "`requirements.max_heading_error_deg` are about the robust bound.",
        "",
    ]


def _moving_end_reason() -> str:
    """The reason ``check`` gives for an aperiodic waypoint path that ends in motion."""
    from omnicert.core.spec import unmet_preconditions
    from omnicert.input.load import spec_from_data

    data = _example_data()
    _waypoints()(data)
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "route.csv").write_text(_MOVING_CSV)
        spec = spec_from_data(data, file="gains.yaml", base_dir=Path(folder))
    reasons = unmet_preconditions(spec)
    assert reasons, "a path that ends in motion must leave a precondition unmet"
    return reasons[0]


def input_reference() -> str:
    """The Markdown of ``docs/input.md``."""
    from omnicert.input import load

    schema = load.input_schema()
    defs = schema["$defs"]
    with tempfile.TemporaryDirectory() as folder:
        example = Path(folder) / "gains.yaml"
        example.write_text(EXAMPLE, encoding="utf-8")
        load.load_spec(example)  # the example must stay valid
    out: list[str] = [
        "# Input reference: gains.yaml {#input}",
        "",
        "<!-- Generated by `python -m omnicert.input.schema_doc --write docs/input.md` from the "
        "validation models of omnicert.input.load. Do not edit by hand: tests fail when it is "
        "stale. -->",
        "",
        "A gains file describes one case: a robot, the gains of controller (29), a reference "
        "trajectory and, optionally, an initial state, actuator limits and requirements. "
        "`omnicert schema` prints the same rules as a JSON Schema.",
        "",
        "## Conventions {#conventions}",
        "",
        "### Units and frames {#frames-and-units}",
        "",
        "- All units are SI. Angles are in radians, except where a key ends in `_deg`. "
        "An angle above 2π in size draws a warning (radians were probably meant as degrees), "
        "as do lengths, inertias and gains far from a robot's ([plausibility warnings]"
        "(#plausibility)).",
        "- `initial_state.velocity` is the world-frame q̇ = (ẋ, ẏ, φ̇), not body-frame velocities.",
        "- The heading error e13 = φ − φ* is never wrapped: a heading of 2π + 0.1 is 2π away from "
        "0.1.",
        "",
        "### Exact inputs {#exact-inputs}",
        "",
        "Every number is kept as the exact rational of the decimal you wrote (`0.03812` is "
        "1906/50000, not the nearest float). Exact verification starts from these rationals, so "
        "a certificate is about the numbers in your file.",
        "",
        "### File format {#file-format}",
        "",
        "- Unknown keys are errors; omnicert suggests the closest known key.",
        f"- A file may be at most {load.MAX_FILE_BYTES} bytes (1 MiB). It is read as YAML 1.2 "
        "without constructing objects: tags other than plain scalars, lists and mappings are "
        f"rejected, as are duplicate keys; it may expand to at most {load.MAX_NODES} nodes "
        "(YAML aliases count after expansion).",
        "- Every problem is reported on one line, `FILE:LINE:COL: field.path: what is wrong "
        "(what is allowed)`, with exit code 2.",
        "",
        "## Example {#example}",
        "",
        "```yaml",
        EXAMPLE.rstrip("\n"),
        "```",
        "",
        "## Top level {#top-level}",
        "",
    ]
    out += _table(schema, "")
    out.append("")
    for key, ref, anchor, what in _SECTIONS:
        out += [f"## `{key}` {{#{anchor}}}", "", what, ""]
        out += _table(defs[ref], f"{key}.")
        out.append("")
        if key == "plant":
            out += _plant_notes()
        if key == "initial_state":
            out += [
                "Without `initial_state` the certificates still describe their region Ω, with "
                "`initial_error_inside: null`; the simulation starts on the reference (zero "
                "error) to measure the feed-forward torques, and the computed-torque "
                "comparison is skipped.",
                "",
            ]
    out += [
        "## `trajectory` {#trajectory}",
        "",
        "The reference the robot must track. `trajectory.type` selects one of four shapes, "
        "and each shape has its own keys. Only the reference velocity enters the tracking-"
        "error dynamics; its acceleration is fed forward exactly by (29).",
        "",
    ]
    shapes = {
        "circle": "x = cx + ρ cos(θ0 + w t), y = cy + ρ sin(θ0 + w t). With `heading: tangent`, "
        "φ*(t) = θ0 + w t + sign(w)·π/2; a number gives a constant heading.",
        "lemniscate": "Gerono's lemniscate x = cx + A sin(w t), y = cy + (A/2) sin(2 w t). With "
        "`heading: tangent`, the continuous (unwrapped) angle of the velocity.",
        "line": "x = x0 + vx t, y = y0 + vy t, at a constant heading.",
        "waypoints": "A not-a-knot cubic spline through the rows of a CSV file with the header "
        f"`t,x,y,phi` (phi in radians), 2 to {load.MAX_CSV_ROWS} rows (3 when periodic), "
        "times strictly increasing. The path is relative to the YAML file's folder and may "
        "not leave it. With `periodic: true` the spline is periodic and the last row must "
        "repeat the first; otherwise the reference holds still after the last row.",
    }
    for kind, ref in _TRAJECTORIES:
        out += [f"### `{kind}` {{#trajectory-{kind}}}", "", shapes[kind], ""]
        out += _table(defs[ref], "trajectory.")
        out.append("")
    out += [
        "### Heading `tangent` {#heading-tangent}",
        "",
        "`heading: tangent` is the continuous angle of the reference velocity, "
        "atan2(ẏ*, ẋ*), starting at its principal value at t = 0 and unwrapped from there (a "
        "circle gets θ0 + w t + sign(w)·π/2). It needs a path with a direction, so it is an "
        "input error with `angular_rate: 0`; a `line` takes a number only.",
        "",
    ]
    out += [
        "### A waypoint path that ends in motion {#waypoints-ending-in-motion}",
        "",
        "An aperiodic waypoint reference holds still after its last row. If the spline is "
        "still moving there, the reference velocity jumps to zero, and the tracking error e2 "
        "jumps with it: no certificate covers that jump. Such a file loads, and the analyses "
        "run, but the verdict is *not certified* (exit 3) with this reason:",
        "",
        f"> {_moving_end_reason()}",
        "",
        "To certify, use `periodic: true` for a closed path, or let the path come to rest: "
        "the not-a-knot spline does not stop exactly at a repeated point (repeating the last "
        "point a few times leaves a small end velocity), so hold the last point for enough "
        "rows that the end velocity falls below 1e-9 in SI units. The reason above states "
        "the size of the jump.",
        "",
        "## Rules beyond a field's type {#rules}",
        "",
        "Each rule below is shown with the message the loader gives for a file that breaks it "
        "(the example above, changed in one place).",
        "",
    ]
    for anchor, title, rule, message in _rules():
        out += [f"### {title} {{#{anchor}}}", ""]
        out += [rule, "", "```text", message, "```", ""]
    out += _plausibility()
    out += [
        "## Limits on numbers and files {#number-limits}",
        "",
        "| what | limit |",
        "|---|---|",
        f"| size of any number [SI] | \\|x\\| ≤ {_number(float(load.MAX_MAGNITUDE))} |",
        f"| smallest positive size [SI] | {_number(float(load.MIN_POSITIVE))} |",
        f"| gains.yaml | {load.MAX_FILE_BYTES} bytes |",
        f"| nodes after alias expansion | {load.MAX_NODES} |",
        f"| nesting depth | {load.MAX_DEPTH} levels |",
        f"| waypoint CSV | {load.MAX_CSV_ROWS} rows, {load.MAX_FILE_BYTES * 8} bytes |",
        "| `name` | 1 to 80 printable characters |",
        "",
        "See also [the input limits](input-limits.md) for how the loader defends itself "
        "against hostile files.",
        "",
    ]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Print the page, write it (``--write PATH``) or check it is current (``--check PATH``)."""
    parser = argparse.ArgumentParser(
        prog="python -m omnicert.input.schema_doc", description=__doc__
    )
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="PATH", help="write the page to PATH")
    group.add_argument("--check", metavar="PATH", help="exit 1 when PATH is not the page")
    args = parser.parse_args(argv)
    text = input_reference()
    if args.write:
        Path(args.write).write_text(text, encoding="utf-8")
        return 0
    if args.check:
        current = Path(args.check).read_text(encoding="utf-8")
        if current != text:
            sys.stderr.write(
                f"{args.check} is stale: run python -m omnicert.input.schema_doc "
                f"--write {args.check}\n"
            )
            return 1
        return 0
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
