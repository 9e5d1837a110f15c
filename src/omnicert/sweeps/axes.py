"""Sweep axes: ``--vary PATH=VALUES`` parsed into exact values, and applied to a file's data."""

from __future__ import annotations

import copy
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from omnicert.core.plant import PLANT_PARAMETERS
from omnicert.errors import InputError
from omnicert.numeric.numbers import exact_text

#: Largest grid accepted [points]: each point is validated one by one before the sweep starts
#: (about 0.6 ms each), so a million points already take ten minutes of validation alone.
MAX_POINTS = 1_000_000

_VALUES_HELP = "PATH=lo:hi:n, PATH=lo:hi:n:log or PATH=a,b,c"

# -------------------------------------------------------------------------------------------
# Exact numbers
# -------------------------------------------------------------------------------------------


def _number(text: str, where: str) -> Fraction:
    t = text.strip()
    try:
        q = Fraction(t)
    except (ValueError, ZeroDivisionError):
        raise _vary_error(
            where, f"{t!r} is not a number", "decimals such as 0.25, 1e-3 or 1/3"
        ) from None
    return q


def _vary_error(where: str, problem: str, allowed: str = _VALUES_HELP) -> InputError:
    return InputError("--vary", None, None, "", f"{where!r}: {problem}", allowed)


# -------------------------------------------------------------------------------------------
# Axes: --vary PATH=VALUES
# -------------------------------------------------------------------------------------------

Key = str | int

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_GAIN_NAMES = ("K1", "K2", "R")


@dataclass(frozen=True, slots=True)
class Axis:
    """One axis of the grid.

    Attributes
    ----------
    path
        The path as written, e.g. ``gains.K2*`` or ``trajectory.angular_rate``; also the name of
        its column.
    keys
        The path's keys into the plain data (``("gains", "K2")``).
    scale
        True for ``PATH*``: every number under the path is multiplied by the axis value.
    values
        The axis' exact values, ascending and distinct [the field's SI unit, or a factor].
    text
        The values as written after ``=``.
    log
        Whether the values are log-spaced (``lo:hi:n:log``), for plots.
    """

    path: str
    keys: tuple[Key, ...]
    scale: bool
    values: tuple[Fraction, ...]
    text: str
    log: bool = False

    def describe(self) -> dict[str, Any]:
        """Plain data of the axis for sweep.json."""
        return {
            "path": self.path,
            "values_text": self.text,
            "log": self.log,
            "scale": self.scale,
            "values": [exact_text(v) for v in self.values],
        }


def parse_path(text: str) -> tuple[tuple[Key, ...], bool]:
    """Parse a dotted path ``a.b[0][1]`` with an optional trailing ``*`` (scale).

    Raises
    ------
    InputError
        When the path is not of that form.
    """
    t = text.strip()
    scale = t.endswith("*")
    if scale:
        t = t[:-1]
    if not t:
        raise _vary_error(
            text, "the path is empty", "a dotted path such as gains.K2[0] or gains.K2*"
        )
    keys: list[Key] = []
    for seg in t.split("."):
        m = _SEGMENT.fullmatch(seg)
        if m is None:
            raise _vary_error(
                text,
                f"bad path segment {seg!r}",
                "dotted names with [index] suffixes, e.g. gains.K2[0][1], gains.K2*",
            )
        keys.append(m.group(1))
        keys.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return tuple(keys), scale


def _format_keys(keys: Sequence[Key]) -> str:
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else ("." if out else "") + k
    return out


def _log_points(lo: Fraction, hi: Fraction, n: int, where: str) -> tuple[Fraction, ...]:
    """N log-spaced values from lo to hi (exact ends; short decimals between)."""
    if lo <= 0 or hi <= 0:
        raise _vary_error(where, "a log axis needs lo > 0 and hi > 0")
    flo, fhi = float(lo), float(hi)
    for digits in range(6, 18):
        inner = [
            Fraction(f"{flo * (fhi / flo) ** (i / (n - 1)):.{digits}g}") for i in range(1, n - 1)
        ]
        values = (lo, *inner, hi)
        if all(a < b for a, b in itertools.pairwise(values)):
            return values
    raise _vary_error(where, "the log-spaced values are not distinct as decimals")


def parse_values(text: str, where: str) -> tuple[tuple[Fraction, ...], bool]:
    """Parse ``lo:hi:n``, ``lo:hi:n:log`` or ``a,b,c`` into exact values (ascending).

    A linear axis has the exact rationals lo + i(hi − lo)/(n − 1), i = 0 … n − 1; a log axis has
    lo and hi exactly and short decimals between (as few significant digits, at least 6, as
    keep the values distinct); a list has its decimals as written, sorted.

    Returns
    -------
    values, log

    Raises
    ------
    InputError
        On bad syntax, n < 1, repeated values or hi < lo.
    """
    t = text.strip()
    if not t:
        raise _vary_error(where, "no values after '='")
    if ":" in t:
        parts = t.split(":")
        log = len(parts) == 4 and parts[3].strip().lower() == "log"
        if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
            raise _vary_error(where, f"{t!r} is not lo:hi:n or lo:hi:n:log")
        lo, hi = _number(parts[0], where), _number(parts[1], where)
        n_text = parts[2].strip()
        if not n_text.isdigit() or int(n_text) < 1:
            raise _vary_error(where, f"the number of points {n_text!r} is not a whole number ≥ 1")
        n = int(n_text)
        if n > MAX_POINTS:
            raise _vary_error(
                where, f"{n} points on one axis", f"at most {MAX_POINTS} points in all"
            )
        if n == 1:
            if lo != hi:
                raise _vary_error(where, "one point needs lo = hi", "n ≥ 2, or a list a,b,c")
            return (lo,), False
        if hi <= lo:
            raise _vary_error(where, "hi must be greater than lo", "lo < hi")
        if log:
            return _log_points(lo, hi, n, where), True
        step = (hi - lo) / (n - 1)
        return tuple(lo + i * step for i in range(n)), False
    values = [_number(p, where) for p in t.split(",") if p.strip()]
    if not values:
        raise _vary_error(where, "no values in the list")
    if len(set(values)) != len(values):
        raise _vary_error(where, "a value is repeated", "distinct values")
    return tuple(sorted(values)), False


# Optional fields a sweep may create when the file leaves them to their defaults
# (docs/input.md#top-level): path → default value (None: no default, the axis sets it).
_CREATABLE: Mapping[tuple[Key, ...], Any] = {
    ("requirements", "min_decay_rate"): Fraction(0),
    ("limits", "wheel_torque"): None,
    ("trajectory", "phase"): Fraction(0),
    ("trajectory", "center"): [Fraction(0), Fraction(0)],
}
_CREATABLE_TYPES: Mapping[tuple[Key, ...], tuple[str, ...]] = {
    ("trajectory", "phase"): ("circle",),
    ("trajectory", "center"): ("circle", "lemniscate"),
}


#: The interval widths a sweep may set on ``plant:`` (docs/howto/sweeps.md#plant-widths):
#: ``plant.P.lo`` / ``plant.P.hi`` set one end of P's interval [SI], ``plant.P.rel`` sets the
#: relative half-width {rel: p} around robot:'s value; the entry (or ``plant:``) is created when
#: the file has none, from the exact interval [robot.P, robot.P].
_PLANT_BOUNDS = ("lo", "hi", "rel")


def _plant_bound(keys: Sequence[Key]) -> bool:
    """Whether an axis path is ``plant.P.lo|hi|rel`` (P a :data:`PLANT_PARAMETERS` name)."""
    return (
        len(keys) == 3
        and keys[0] == "plant"
        and keys[1] in PLANT_PARAMETERS
        and keys[2] in _PLANT_BOUNDS
    )


def _apply_plant(data: dict[str, Any], name: str, bound: str, value: Fraction) -> None:
    """Set one end (or the relative width) of ``plant.name`` in place (see :data:`_PLANT_BOUNDS`).

    An entry {rel: p} becomes [v(1 − p), v(1 + p)] before one of its ends is set, v = robot.name.
    """
    plant = data.get("plant")
    if not isinstance(plant, dict):
        plant = data["plant"] = {}
    if bound == "rel":
        plant[name] = {"rel": value}
        return
    nominal = Fraction(data["robot"][name])
    entry = plant.get(name)
    if isinstance(entry, list) and len(entry) == 2:
        lo, hi = Fraction(entry[0]), Fraction(entry[1])
    elif isinstance(entry, dict) and "rel" in entry:
        rel = Fraction(entry["rel"])
        lo, hi = nominal * (1 - rel), nominal * (1 + rel)
    else:
        lo = hi = nominal
    plant[name] = [value, hi] if bound == "lo" else [lo, value]


def _is_number(x: Any) -> bool:
    return isinstance(x, Fraction | int) and not isinstance(x, bool)


def _numeric_tree(x: Any) -> bool:
    if _is_number(x):
        return True
    return isinstance(x, list) and bool(x) and all(_numeric_tree(v) for v in x)


def allowed_paths(data: Mapping[str, Any]) -> list[str]:
    """The paths ``--vary`` accepts for this document (for error messages)."""
    out: list[str] = []

    def walk(node: Any, keys: tuple[Key, ...]) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, (*keys, k))
            return
        if isinstance(node, list) and _numeric_tree(node):
            path = _format_keys(keys)
            if all(_is_number(v) for v in node):
                out.append(f"{path}[0..{len(node) - 1}]")
                if keys[:1] == ("gains",):
                    out.append(f"{path}[i][j]")
            else:
                out.append(f"{path}[i][j]")
            out.append(f"{path}*")
            return
        if _is_number(node):
            out.append(_format_keys(keys))

    walk(data, ())
    out.append("plant.P.lo, plant.P.hi, plant.P.rel (P: " + ", ".join(PLANT_PARAMETERS) + ")")
    traj_type = (
        data.get("trajectory", {}).get("type") if isinstance(data.get("trajectory"), dict) else None
    )
    for keys in _CREATABLE:
        if _lookup(data, keys) is not None:
            continue
        if keys in _CREATABLE_TYPES and traj_type not in _CREATABLE_TYPES[keys]:
            continue
        path = _format_keys(keys)
        out.append(f"{path}[0..1]" if keys[-1] == "center" else path)
    return out


def _lookup(data: Any, keys: Sequence[Key]) -> Any:
    cur = data
    for k in keys:
        try:
            cur = cur[k]
        except (KeyError, IndexError, TypeError):
            return None
    return cur


def _resolve(data: Mapping[str, Any], keys: tuple[Key, ...], scale: bool, where: str) -> None:
    """Check that an axis path names a number (or, with ``*``, numbers) of this document."""

    def unknown(problem: str) -> InputError:
        return _vary_error(
            where,
            problem,
            "allowed: " + ", ".join(allowed_paths(data)) + "; add * to scale a whole gain or list",
        )

    if _plant_bound(keys):
        if scale:
            raise unknown(f"{_format_keys(keys)} is one number; scale (*) does not apply")
        if _lookup(data, ("robot", keys[1])) is None:
            raise unknown(f"robot.{keys[1]} is not in the file")
        return
    if keys[:1] == ("plant",) and len(keys) >= 2 and keys[1] in PLANT_PARAMETERS:
        raise unknown(
            f"{_format_keys(keys)}: vary a plant: interval as plant.{keys[1]}.lo, .hi or .rel"
        )
    gain = len(keys) >= 2 and keys[0] == "gains" and keys[1] in _GAIN_NAMES
    if gain and len(keys) == 4 and all(isinstance(k, int) for k in keys[2:]):
        i, j = keys[2], keys[3]
        assert isinstance(i, int) and isinstance(j, int)
        if scale:
            raise unknown("scale (*) applies to a whole gain, e.g. gains.K2*")
        if i > 2 or j > 2:
            raise unknown(f"gain index [{i}][{j}] is out of range [0..2][0..2]")
        return
    node = _lookup(data, keys)
    if node is None:
        for ck in _CREATABLE:
            if keys[: len(ck)] != ck or len(keys) > len(ck) + 1:
                continue
            traj_type = _lookup(data, ("trajectory", "type"))
            if ck in _CREATABLE_TYPES and traj_type not in _CREATABLE_TYPES[ck]:
                break
            default = _CREATABLE[ck]
            if len(keys) == len(ck) + 1:
                if not (
                    isinstance(default, list)
                    and isinstance(keys[-1], int)
                    and keys[-1] < len(default)
                ):
                    break
            elif isinstance(default, list):
                if not scale:
                    raise unknown(
                        f"{_format_keys(keys)} is a list; vary one entry, or scale it with *"
                    )
            elif scale and default is None:
                raise unknown(
                    f"{_format_keys(keys)} is not in the file, so there is nothing to scale"
                )
            return
        raise unknown(f"unknown path {_format_keys(keys)!r}")
    if scale:
        if not _numeric_tree(node):
            raise unknown(
                f"{_format_keys(keys)} does not hold numbers only, so it cannot be scaled"
            )
        return
    if _is_number(node):
        return
    if gain and len(keys) == 3 and isinstance(node, list):
        raise unknown(
            f"{_format_keys(keys)} is a row of a full gain; "
            f"vary an entry as {_format_keys(keys)}[j]"
        )
    if isinstance(node, list):
        raise unknown(f"{_format_keys(keys)} is a list; vary one entry, or scale it with *")
    raise unknown(f"{_format_keys(keys)} is not a number")


def parse_vary(text: str, data: Mapping[str, Any]) -> Axis:
    """Parse one ``--vary PATH=VALUES`` against the document's plain data.

    Raises
    ------
    InputError
        On bad syntax (naming what is allowed) or a path that names no number of the document
        (listing the allowed paths).
    """
    if "=" not in text:
        raise _vary_error(text, "missing '='")
    path_text, values_text = text.split("=", 1)
    keys, scale = parse_path(path_text)
    _resolve(data, keys, scale, text)
    values, log = parse_values(values_text, text)
    canonical = _format_keys(keys) + ("*" if scale else "")
    return Axis(canonical, keys, scale, values, values_text.strip(), log)


def _scaled(node: Any, factor: Fraction) -> Any:
    if isinstance(node, list):
        return [_scaled(v, factor) for v in node]
    return Fraction(node) * factor


def apply_axis(data: dict[str, Any], axis: Axis, value: Fraction) -> None:
    """Set (or scale) the axis' field of ``data`` to ``value``, in place.

    ``gains.X[i][j]`` sets both symmetric entries, turning a diagonal gain into its full
    symmetric form first (the same matrix); ``plant.P.lo|hi|rel`` sets one end or the relative
    width of a ``plant:`` interval (:func:`_apply_plant`); a missing optional field is created
    from its default (:data:`_CREATABLE`).
    """
    keys = axis.keys
    if _plant_bound(keys):
        name, bound = keys[1], keys[2]
        assert isinstance(name, str) and isinstance(bound, str)
        _apply_plant(data, name, bound, value)
        return
    if len(keys) == 4 and keys[0] == "gains" and all(isinstance(k, int) for k in keys[2:]):
        gains = data["gains"]
        name = keys[1]
        assert isinstance(name, str)
        m = gains[name]
        if all(not isinstance(v, list) for v in m):
            z = Fraction(0)
            m = [[m[r] if r == c else z for c in range(3)] for r in range(3)]
            gains[name] = m
        i, j = keys[2], keys[3]
        assert isinstance(i, int) and isinstance(j, int)
        m[i][j] = value
        m[j][i] = value
        return
    parent: Any = data
    for depth, k in enumerate(keys[:-1]):
        if isinstance(parent, dict) and k not in parent:
            default = _CREATABLE.get(keys[: depth + 1])
            parent[k] = copy.deepcopy(default) if isinstance(default, list) else {}
        parent = parent[k]
    last = keys[-1]
    if isinstance(parent, dict) and last not in parent:
        default = _CREATABLE.get(keys)
        parent[last] = copy.deepcopy(default) if default is not None else value
    if axis.scale:
        parent[last] = _scaled(parent[last], value)
    else:
        parent[last] = value
