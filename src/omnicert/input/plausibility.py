"""Plausibility warnings: valid inputs that are probably slips (docs/input.md#plausibility).

A gains file can be valid and still not say what its author meant: a wheel radius of 38.12 m
(millimetres typed as metres), a heading of 90 rad (degrees typed into a radian field), a yaw
inertia fifty times what the base's mass and size allow, a gain a billion times the robot's
scale.  Each check compares a value with a broad band that every robot omnicert is for lies in,
from lab robots to industrial (3,0) bases, and gives an :class:`~omnicert.errors.InputWarning`
naming the field, the band and, when a unit slip explains the value, the value meant.  A warning
changes nothing that is computed (the file is checked as written) unless ``omnicert check
--strict`` makes it an input error.

The checks read the validated tree of :mod:`omnicert.load` (every field, defaults filled in),
never the raw text, and compute in floats: every band is several orders of magnitude wide, so
rounding cannot move a value across one.  Every band, with its reason, is listed on
docs/input.md#plausibility, generated from the constants here (:func:`bands`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from omnicert.errors import InputWarning
from omnicert.numeric.numbers import Matrix3

__all__ = [
    "ANGLE_LIMIT",
    "DAMPING_RATIO",
    "GAIN_SPREAD",
    "LENGTHS",
    "NATURAL_FREQUENCY",
    "WHEEL_INERTIA",
    "YAW_INERTIA",
    "Band",
    "plausibility_warnings",
]

Path_ = tuple[str | int, ...]
#: The position (line, column) of the node at a path, or None (no positions known).
Where = Callable[[Path_], tuple[int, int] | None]


@dataclass(frozen=True, slots=True)
class Band:
    """A plausible range [low, high] of one quantity, and why (docs/input.md#plausibility)."""

    low: float
    high: float
    unit: str
    what: str
    why: str

    def holds(self, x: float) -> bool:
        """Whether ``x`` is inside the band (the bounds included)."""
        return self.low <= x <= self.high

    def text(self) -> str:
        """``0.005–0.5 m``."""
        unit = f" {self.unit}" if self.unit else ""
        return f"{_g(self.low)}–{_g(self.high)}{unit}"


#: Lengths of the robot and of the reference, by path, for a (3,0) base (lab to industrial).
LENGTHS: Mapping[Path_, Band] = {
    ("robot", "wheel_radius"): Band(
        0.005,
        0.5,
        "m",
        "a wheel radius",
        "omni wheels from 10 mm across (small lab and swarm robots) to 1 m across "
        "(heavy-load industrial bases); the paper's is 0.03812 m",
    ),
    ("robot", "wheel_distance"): Band(
        0.02,
        5.0,
        "m",
        "a wheel distance (centre to wheel)",
        "bases from 4 cm across (small lab robots) to 10 m across (heavy-load platforms); "
        "the paper's is 0.1877 m",
    ),
    ("trajectory", "radius"): Band(
        0.01,
        100.0,
        "m",
        "a circle's radius",
        "paths from 1 cm (near the scale of the smallest robot) to 100 m (a factory hall); "
        "the paper's circle is 0.5 m",
    ),
    ("trajectory", "size"): Band(
        0.01,
        100.0,
        "m",
        "a lemniscate's size",
        "as a circle's radius",
    ),
}

#: Length slips tried, in order, on a length above its band: (divisor, what happened).
_LENGTH_SLIPS = ((1000, "millimetres typed as metres"), (100, "centimetres typed as metres"))

#: |angle| above which a value in radians is probably in degrees.
ANGLE_LIMIT = 2.0 * math.pi

#: I_p / (M L²): the base's yaw inertia relative to its mass at the wheels' distance.
YAW_INERTIA = Band(
    0.05,
    2.0,
    "M·L²",
    "a base's yaw inertia",
    "I_p = k M L² with k = 1/2 for a uniform disc of radius L, 1 for all the mass at the wheels, "
    "1.3 for a square box reaching 1.4 L beyond the wheels, 2 for a ring at 1.4 L; k = 0.05 is "
    "all the mass within 0.3 L of the centre (a disc of radius 0.32 L); the paper's 0.17 kg m² "
    "is k = 0.50",
)

#: I_φ / (M r²): a wheel's inertia relative to the robot's mass at the wheel's radius.
WHEEL_INERTIA = Band(
    1e-4,
    1e3,
    "M·r²",
    "a wheel's inertia about its axle",
    "a bare wheel is I_φ = k m r² with k = 1/2 (disc) to 1 (rim and rollers) and a wheel "
    "mass m of 0.3 % to 10 % of M, so 1.5e-3 to 0.1 M r²; the gearbox adds N² times its "
    "motor's rotor inertia, which can dominate: the paper's 0.52 kg m² on a 3.8 cm wheel is "
    "37 M r², 1e-4 kg m² of rotor behind a 72:1 gear.  The band leaves a factor 15 "
    "below the lightest bare wheel and 27 above the paper's wheel",
)

#: Inertia slips tried, in order, on an inertia above its band: (divisor, what happened).
_INERTIA_SLIPS = (
    (10**6, "kg mm² typed as kg m²"),
    (10**7, "g cm² typed as kg m²"),
    (10**9, "g mm² typed as kg m²"),
    (10**4, "kg cm² typed as kg m²"),
)

#: ω_n = √((1 + k1)/d) of each channel of the closed loop [rad/s].
NATURAL_FREQUENCY = Band(
    1e-3,
    1e4,
    "rad/s",
    "a closed-loop natural frequency",
    "1e-3 rad/s takes an hour to settle (no tracking controller is that slow); 1e4 rad/s "
    "(1.6 kHz) is above the torque bandwidth of wheel motors and the Nyquist rate of a 1 kHz "
    "control loop; the paper's channels are at 0.61 (x, y) and 2.3 rad/s (φ)",
)

#: ζ = (r + k2) / (2 √((1 + k1) d)) of each channel of the closed loop.
DAMPING_RATIO = Band(
    1e-3,
    1e4,
    "",
    "a closed-loop damping ratio",
    "1e-3 rings for hundreds of periods (less damping than a bare structure has); an "
    "overdamped loop is plausible (with K1 = 0, Proposition 6, ζ = (r + k2)/(2√d) reaches "
    "hundreds on heavy bases), 1e4 is far beyond it; the paper's channels are at 0.60 (x, y) "
    "and 0.74 (φ)",
)

#: Largest plausible ratio of a gain's largest to smallest eigenvalue (I + K1 for K1).
GAIN_SPREAD = 1e6

_CHANNELS = ("x", "y", "φ")


def bands() -> Iterator[tuple[tuple[str, ...], str, str]]:
    """(fields, plausible range, reason) of every check, for docs/input.md#plausibility."""
    for path, band in LENGTHS.items():
        yield (_path_text(path),), band.text(), band.why
    yield (
        ("trajectory.heading", "trajectory.phase", "initial_state.pose[2]"),
        "|angle| ≤ 2π rad",
        "an angle in radians is rarely more than a turn, so 90 or 180 are degrees",
    )
    yield ("robot.yaw_inertia",), YAW_INERTIA.text(), YAW_INERTIA.why
    yield ("robot.wheel_inertia",), WHEEL_INERTIA.text(), WHEEL_INERTIA.why
    yield ("gains.K1",), f"ω_n {NATURAL_FREQUENCY.text()}", NATURAL_FREQUENCY.why
    yield ("gains.K2", "gains.R"), f"ζ {DAMPING_RATIO.text()}", DAMPING_RATIO.why
    yield (
        ("gains.K1", "gains.K2", "gains.R"),
        f"largest/smallest eigenvalue ≤ {_g(GAIN_SPREAD)}",
        "the channels' inertias differ by far less (d3/d1 is 0.07 on the paper's robot), so a "
        "spread of a million is an entry typed with the wrong exponent; for K1 the ratio is "
        "that of I + K1, as K1 = 0 is allowed",
    )


def plausibility_warnings(
    tree: Mapping[str, Any], data: Mapping[str, Any], file: str, where: Where
) -> tuple[InputWarning, ...]:
    """Every plausibility warning of a validated tree, in file order.

    Parameters
    ----------
    tree
        The validated input (:func:`omnicert.input.validate._validated_tree`'s form).
    data
        The plain data it was validated from (for the form of each gain: list or matrix).
    file
        The file's name, as the user gave it.
    where
        The position of a path's node, or None.
    """
    found = [*_lengths(tree, file, where), *_angles(tree, file, where)]
    robot = tree["robot"]
    # One warning per slip: a quantity compared with a slipped one is not warned about again.
    slipped = {w.field for w in found}
    if "robot.wheel_distance" not in slipped:
        found += _yaw_inertia(robot, file, where)
    if "robot.wheel_radius" not in slipped:
        found += _wheel_inertia(robot, file, where)
    robot_slipped = any(w.field.startswith("robot.") for w in found)
    found += _gains(tree, data, file, where, against_robot=not robot_slipped)

    def order(w: InputWarning) -> tuple[bool, int, int]:
        return (w.line is None, w.line or 0, w.column or 0)

    return tuple(sorted(found, key=order))


# -------------------------------------------------------------------------------------------


def _g(x: float, digits: int = 3) -> str:
    """A number in a message: 3 significant digits, exponents as 1e-4 and 2e11."""
    text = f"{x:.{digits}g}"
    if x != 0 and abs(x) < 1e-3 and "e" not in text:
        text = f"{x:.{digits - 1}e}"
        mantissa, exponent = text.split("e")
        if "." in mantissa:
            mantissa = mantissa.rstrip("0").rstrip(".")
        text = f"{mantissa}e{exponent}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _shown(q: Fraction) -> str:
    """An input value as written: its exact decimal when short, else 6 significant digits."""
    d, places = q.denominator, 0
    for p in (2, 5):
        n = 0
        while d % p == 0:
            d //= p
            n += 1
        places = max(places, n)
    if d == 1:
        scaled = abs(q.numerator * 10**places // q.denominator)
        digits = str(scaled).rjust(places + 1, "0")
        text = digits[: len(digits) - places] + ("." + digits[-places:] if places else "")
        text = ("-" if q < 0 else "") + (text.rstrip("0").rstrip(".") if places else text)
        if len(text) <= 12:
            return text
    return _g(float(q), 6)


def _path_text(path: Path_) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + p
    return out


def _warning(
    file: str,
    where: Where,
    path: Path_,
    message: str,
    allowed: str,
    suggestion: str | None = None,
    slip: str = "",
) -> InputWarning:
    if suggestion is not None:
        message += f"; did you mean {suggestion}" + (f" ({slip})?" if slip else "?")
    line, column = where(path) or (None, None)
    return InputWarning(file, line, column, _path_text(path), message, allowed, suggestion)


def _lengths(tree: Mapping[str, Any], file: str, where: Where) -> Iterator[InputWarning]:
    for path, band in LENGTHS.items():
        section, key = str(path[0]), str(path[1])
        value = tree[section].get(key)
        if not isinstance(value, Fraction) or band.holds(float(value)):
            continue
        suggestion = slip = None
        if float(value) > band.high:
            for divisor, what in _LENGTH_SLIPS:
                if band.holds(float(value / divisor)):
                    suggestion, slip = f"{_shown(value / divisor)} {band.unit}", what
                    break
        yield _warning(
            file,
            where,
            path,
            f"{_shown(value)} {band.unit} is outside the plausible range for {band.what}",
            f"plausible: {band.text()}",
            suggestion,
            slip or "",
        )


def _angles(tree: Mapping[str, Any], file: str, where: Where) -> Iterator[InputWarning]:
    candidates: list[tuple[Path_, Fraction]] = []
    traj = tree["trajectory"]
    if traj["type"] == "circle":
        candidates.append((("trajectory", "phase"), traj["phase"]))
    if traj["type"] in ("circle", "lemniscate", "line") and traj["heading"] != "tangent":
        candidates.append((("trajectory", "heading"), traj["heading"]))
    if tree["initial_state"] is not None:
        candidates.append((("initial_state", "pose", 2), tree["initial_state"]["pose"][2]))
    for path, value in candidates:
        if abs(float(value)) > ANGLE_LIMIT:
            yield _warning(
                file,
                where,
                path,
                f"{_shown(value)} rad is more than 2π in size",
                "plausible: |angle| ≤ 2π rad; angles are in radians",
                f"{math.radians(float(value)):.6g} rad",
                f"{_shown(value)}° typed as radians",
            )


def _inertia(
    value: Fraction,
    scale: float,
    band: Band,
    path: Path_,
    named: Callable[[], str],
    file: str,
    where: Where,
) -> Iterator[InputWarning]:
    ratio = float(value) / scale
    if band.holds(ratio):
        return
    suggestion = slip = None
    if ratio > band.high:
        for divisor, what in _INERTIA_SLIPS:
            if band.holds(ratio / divisor):
                suggestion, slip = f"{_shown(value / divisor)} kg m²", what
                break
    yield _warning(
        file,
        where,
        path,
        f"{_shown(value)} kg m² is {_g(ratio)} {band.unit}, outside the plausible "
        f"{_g(band.low)}–{_g(band.high)} {band.unit} of {band.what} ({named()})",
        f"plausible: {_g(band.low * scale)}–{_g(band.high * scale)} kg m²",
        suggestion,
        slip or "",
    )


def _yaw_inertia(robot: Mapping[str, Any], file: str, where: Where) -> Iterator[InputWarning]:
    mass, length = float(robot["mass"]), float(robot["wheel_distance"])
    yield from _inertia(
        robot["yaw_inertia"],
        mass * length**2,
        YAW_INERTIA,
        ("robot", "yaw_inertia"),
        lambda: f"M = {_shown(robot['mass'])} kg, L = {_shown(robot['wheel_distance'])} m",
        file,
        where,
    )


def _wheel_inertia(robot: Mapping[str, Any], file: str, where: Where) -> Iterator[InputWarning]:
    mass, radius = float(robot["mass"]), float(robot["wheel_radius"])
    yield from _inertia(
        robot["wheel_inertia"],
        mass * radius**2,
        WHEEL_INERTIA,
        ("robot", "wheel_inertia"),
        lambda: f"M = {_shown(robot['mass'])} kg, r = {_shown(robot['wheel_radius'])} m",
        file,
        where,
    )


def _floats(m: Matrix3) -> list[list[float]]:
    """A gain in floats (the zeros of a diagonal gain without converting them)."""
    return [[float(x) if x else 0.0 for x in row] for row in m]


def _eigenvalues(f: list[list[float]], shift: float) -> tuple[float, float]:
    """The smallest and largest eigenvalue of the symmetric ``f + shift·I``.

    In closed form (the trigonometric solution of the characteristic cubic, O. K. Smith,
    Comm. ACM 4(4), 1961): its error is below 1e-8 of the largest eigenvalue (the arc cosine
    near ±1), far below a spread of 1e6, and it is several times faster than numpy on a 3×3.
    """
    f = [[x + (shift if i == j else 0.0) for j, x in enumerate(row)] for i, row in enumerate(f)]
    p1 = f[0][1] ** 2 + f[0][2] ** 2 + f[1][2] ** 2
    if p1 == 0:
        diagonal = (f[0][0], f[1][1], f[2][2])
        return min(diagonal), max(diagonal)
    q = (f[0][0] + f[1][1] + f[2][2]) / 3.0
    p = math.sqrt(((f[0][0] - q) ** 2 + (f[1][1] - q) ** 2 + (f[2][2] - q) ** 2 + 2 * p1) / 6)
    b = [[(f[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    det = (
        b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0])
    )
    phi = math.acos(min(1.0, max(-1.0, det / 2))) / 3
    return q + 2 * p * math.cos(phi + 2 * math.pi / 3), q + 2 * p * math.cos(phi)


def _gains(
    tree: Mapping[str, Any],
    data: Mapping[str, Any],
    file: str,
    where: Where,
    *,
    against_robot: bool = True,
) -> Iterator[InputWarning]:
    """The channels' ω_n and ζ (when ``against_robot``), then each gain's spread."""
    r = {k: float(v) for k, v in tree["robot"].items()}
    # D = diag(d1, d1, d3) of model (4) (omnicert.core.model.RobotParameters), in floats.
    a = 3.0 * r["wheel_inertia"] / (2.0 * r["wheel_radius"] ** 2)
    d1 = r["mass"] + a
    d3 = r["yaw_inertia"] + 2.0 * a * r["wheel_distance"] ** 2
    d = (d1, d1, d3)
    d_names = ("d1", "d1", "d3")
    g = tree["gains"]
    fg = {name: _floats(g[name]) for name in ("K1", "K2", "R")}
    full = {name: _is_matrix(data, name) for name in ("K1", "K2", "R")}

    def entry(name: str, i: int) -> Path_:
        return ("gains", name, i, i) if full[name] else ("gains", name, i)

    def short(name: str, i: int) -> str:
        return f"{name}[{i}][{i}]" if full[name] else f"{name}[{i}]"

    blamed: set[str] = set()
    for i, channel in enumerate(_CHANNELS if against_robot else ()):
        k1, k2, rr = fg["K1"][i][i], fg["K2"][i][i], fg["R"][i][i]
        stiffness = 1.0 + k1
        omega = math.sqrt(stiffness / d[i])
        if not NATURAL_FREQUENCY.holds(omega):
            blamed.add("K1")
            lo = NATURAL_FREQUENCY.low**2 * d[i] - 1.0
            hi = NATURAL_FREQUENCY.high**2 * d[i] - 1.0
            span = (
                f"{_g(lo)} ≤ {short('K1', i)} ≤ {_g(hi)}"
                if lo > 0
                else (f"{short('K1', i)} ≤ {_g(hi)}")
            )
            yield _warning(
                file,
                where,
                entry("K1", i),
                f"{_shown(g['K1'][i][i])} gives the {channel} channel a natural frequency "
                f"√((1 + K1)/{d_names[i]}) = {_g(omega)} rad/s with {d_names[i]} = "
                f"{_g(d[i])} {'kg' if i < 2 else 'kg m²'}, outside the plausible "
                f"{NATURAL_FREQUENCY.text()}",
                f"plausible: {span}",
            )
            continue  # its damping ratio is out for the same reason
        damping = rr + k2
        zeta = damping / (2.0 * math.sqrt(stiffness * d[i]))
        if DAMPING_RATIO.holds(zeta):
            continue
        formula = f"(R + K2)/(2√((1 + K1) {d_names[i]})) = {_g(zeta)}"
        stiffnesses = [1.0 + fg["K1"][j][j] for j in range(3)]
        dampings = [fg["R"][j][j] + fg["K2"][j][j] for j in range(3)]
        # ζ is out through K1 or through R + K2: blame the one that stands out from the gain's
        # other channels (K1 under a square root).
        if 0.5 * _stands_out(stiffnesses, i) > _stands_out(dampings, i):
            blamed.add("K1")
            bound = (damping / (2.0 * DAMPING_RATIO.low)) ** 2 / d[i] - 1.0
            low = (damping / (2.0 * DAMPING_RATIO.high)) ** 2 / d[i] - 1.0
            too_big = zeta < DAMPING_RATIO.low
            yield _warning(
                file,
                where,
                entry("K1", i),
                f"{_shown(g['K1'][i][i])} gives the {channel} channel a damping ratio "
                f"{formula}, outside the plausible {DAMPING_RATIO.text()}",
                f"plausible: {short('K1', i)} ≤ {_g(bound)}"
                if too_big
                else f"plausible: {short('K1', i)} ≥ {_g(low)}",
            )
            continue
        name, other = ("K2", "R") if k2 >= rr else ("R", "K2")
        blamed.add(name)
        scale = 2.0 * math.sqrt(stiffness * d[i])
        yield _warning(
            file,
            where,
            entry(name, i),
            f"{_shown(g[name][i][i])} (with {short(other, i)} = {_shown(g[other][i][i])}) gives "
            f"the {channel} channel a damping ratio {formula}, outside the plausible "
            f"{DAMPING_RATIO.text()}",
            f"plausible: {_g(DAMPING_RATIO.low * scale)} ≤ {short('R', i)} + "
            f"{short('K2', i)} ≤ {_g(DAMPING_RATIO.high * scale)}",
        )
    for name in ("K1", "K2", "R"):
        if name in blamed:
            continue  # one warning per slip: the channel's already names it
        low, high = _eigenvalues(fg[name], 1.0 if name == "K1" else 0.0)
        if low > 0 and high <= GAIN_SPREAD * low:
            continue
        what = "I + K1 has" if name == "K1" else "has"
        ratio = f"{_g(high / low)}" if low > 0 else "more than 1e16"
        yield _warning(
            file,
            where,
            ("gains", name),
            f"{what} eigenvalues from {_g(max(low, 0.0))} to {_g(high)}, a ratio of {ratio}",
            f"plausible: a ratio ≤ {_g(GAIN_SPREAD)}",
        )


def _stands_out(values: list[float], i: int) -> float:
    """How far (in log) ``values[i]`` is from the geometric mean of the others (all > 0)."""
    others = [math.log(v) for j, v in enumerate(values) if j != i]
    return abs(math.log(values[i]) - sum(others) / len(others))


def _is_matrix(data: Mapping[str, Any], name: str) -> bool:
    """Whether the gain was written as a 3×3 list of lists (else a diagonal of 3)."""
    gains = data.get("gains") if isinstance(data, Mapping) else None
    value = gains.get(name) if isinstance(gains, Mapping) else None
    return isinstance(value, list) and bool(value) and isinstance(value[0], list)
