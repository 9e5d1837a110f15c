"""Building the :class:`~omnicert.core.spec.Spec` from a validated tree.

The reference of its ``trajectory`` (a waypoint CSV is read here,
docs/input.md#trajectory-waypoints), the plausibility warnings (docs/input.md#plausibility), and
the stored document: the validated input with every number as its exact decimal text, and back
(docs/input.md#exact-inputs).
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Mapping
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
from omnicert.input.yaml import MAX_FILE_BYTES, _Positions
from omnicert.numeric.numbers import MAX_MAGNITUDE, parse_decimal, parse_rational

__all__ = ["MAX_CSV_ROWS", "build_spec"]

#: Largest waypoints CSV accepted [rows] (docs/input.md#number-limits).
MAX_CSV_ROWS = 100_000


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
            f"{spec_in['file']!r} is an absolute path",
            "allowed: a path relative to the YAML file's folder",
        )
    base = base_dir.resolve()
    target = (base / raw).resolve()
    if not target.is_relative_to(base):
        raise fail(
            f"{spec_in['file']!r} leaves the YAML file's folder",
            "allowed: a path inside that folder",
        )
    if not target.is_file():
        raise fail(
            f"the CSV file {spec_in['file']!r} does not exist",
            "allowed: an existing CSV of t,x,y,phi",
        )
    csv_name = str(Path(file).parent / raw) if file else str(target)
    data = target.read_bytes()[: MAX_FILE_BYTES * 8 + 1]
    if len(data) > MAX_FILE_BYTES * 8:
        raise fail(
            f"the CSV file is larger than {MAX_FILE_BYTES * 8} bytes",
            f"allowed: at most {MAX_FILE_BYTES * 8 // 2**20} MiB",
        )
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(
            csv_name, None, None, "", "is not UTF-8 text", "allowed: UTF-8 text"
        ) from None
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
                    csv_name,
                    lineno,
                    1,
                    "header",
                    f"is {','.join(row)!r}",
                    "allowed: exactly t,x,y,phi",
                )
            header_seen = True
            continue
        if len(row) != 4:
            raise InputError(
                csv_name,
                lineno,
                1,
                "row",
                f"has {len(row)} columns",
                "allowed: 4 columns t,x,y,phi",
            )
        vals = []
        for j, cell in enumerate(row):
            name = ("t", "x", "y", "phi")[j]
            try:
                v = float(cell)
            except ValueError:
                raise InputError(
                    csv_name,
                    lineno,
                    j + 1,
                    name,
                    f"{cell.strip()!r} is not a number",
                    "allowed: a number, e.g. 9.58, -0.5 or 1e-3",
                ) from None
            if not math.isfinite(v):
                raise InputError(
                    csv_name,
                    lineno,
                    j + 1,
                    name,
                    f"{cell.strip()!r} is not finite",
                    "allowed: finite numbers",
                )
            if abs(v) > MAX_MAGNITUDE:
                raise InputError(
                    csv_name,
                    lineno,
                    j + 1,
                    name,
                    f"{cell.strip()!r} is too large in size",
                    f"allowed: |x| ≤ {float(MAX_MAGNITUDE):g} in SI units",
                )
            vals.append(v)
        if rows and vals[0] <= rows[-1][0]:
            raise InputError(
                csv_name,
                lineno,
                1,
                "t",
                f"{vals[0]:g} does not increase",
                "allowed: strictly increasing times",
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
                f"allowed: at most {MAX_CSV_ROWS}",
            )
    if not header_seen:
        raise InputError(
            csv_name, None, None, "", "is empty", "allowed: a header t,x,y,phi and at least 2 rows"
        )
    need = 3 if spec_in["periodic"] else 2
    if len(rows) < need:
        raise InputError(
            csv_name, None, None, "", f"has {len(rows)} rows", f"allowed: at least {need} waypoints"
        )
    if spec_in["periodic"] and rows[0][1:] != rows[-1][1:]:
        raise InputError(
            csv_name,
            last_line,
            1,
            "",
            "is periodic but its last row does not repeat the first",
            "allowed: with periodic: true, a last row whose x,y,phi equal the first",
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


def build_spec(
    tree: Mapping[str, Any],
    box: tuple[tuple[str, Fraction, Fraction], ...] | None,
    data: Mapping[str, Any],
    *,
    file: str,
    sha256: str,
    base_dir: Path,
    positions: _Positions,
) -> Spec:
    """The spec of a validated tree (:func:`omnicert.input.validate._validated_tree`).

    Parameters
    ----------
    tree, box
        The validated tree and the plant box of its ``plant:`` section (None without one).
    data
        The plain data it was validated from (the plausibility warnings read the gains' form).
    file, sha256
        The file's name as given and the SHA-256 of its bytes, for the spec's source.
    base_dir
        The folder a waypoint CSV's path is relative to.
    positions
        The nodes' positions, for the errors of a waypoint CSV and the warnings.
    """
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
