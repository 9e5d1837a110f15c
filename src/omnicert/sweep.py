"""Design-space sweeps (issue 7): a cartesian grid of gains.yaml variants, checked point by point.

A sweep takes one gains.yaml and a few axes ``--vary PATH=VALUES``, builds every point of the
cartesian grid by editing the file's plain data (:func:`omnicert.load.read_document`), and
validates each point with :func:`omnicert.load.spec_from_data` *before any work starts*, so
every point gets exactly ``omnicert check``'s validation and an invalid one stops the sweep with
its coordinates (exit 2).  Values are exact: a linear axis ``lo:hi:n`` has the rationals
lo + i(hi − lo)/(n − 1), a log axis short decimals, a list the decimals as written; the spec of a
point is the spec ``check`` builds from the same data, number for number.

Two metrics:

``verdict`` (default; a CI-style gate: is every point certified at its declared requirement?)
    1. closed forms of the whole grid at once, vectorised with numpy (:func:`closed_form_columns`):
       the paper's printed (23), γ1–γ3 and ε interval (informational, unsound), the corrected
       (23) and, where it has a closed form, the exact pointwise test;
    2. the linearised rate by the cheapest exact method (:func:`linearised_rate_fast`); a point
       it refutes needs no LMI;
    3. ONE LMI feasibility solve at α = max(min_decay_rate, 10⁻⁶) with the stated e23 rule
       (:func:`omnicert.analyses.lmi.certify_at`), proved in exact arithmetic;
    4. only when the LMI did not certify and the closed-form pointwise test does not exclude it:
       the corrected V2 analysis (exact).
    A point certified here holds a certificate proved exactly at its requirement, as ``check``'s
    would be.  ``check`` may certify more (it also searches the e23 interval and, for periodic
    references, a periodic P(t)), and, rarely, less: its rates end on the grid α_ub·j/2¹⁰, so
    a requirement within one grid step above its best grid rate is met here, not there.
``full``
    ``pipeline.check`` with the analyses closed_form, linearised and lmi (no simulation) at every
    point, so rows hold ``check``'s own numbers: certified rate, local rate, speed margins.

Outputs in the folder (:data:`FILES`): rows journalled as JSON lines while running (appended and
flushed per batch, so an interrupt loses nothing that finished), consolidated into Parquet and
CSV sorted by point at the end or on resume; ``sweep.json`` with the inputs, versions and
summary; ``report.html`` with maps.  ``--resume`` recomputes nothing the journal holds.  The
table does not depend on the number of workers or the backend: every point is computed alone
from its own data, and rows are sorted by point index (the grid's lexicographic order of the
axes' ascending values); only the timing columns (:data:`TIMING_COLUMNS`) differ between runs.

Work is spread over local processes with joblib (loky reuses its workers across batches, so the
cvxpy problems each worker compiles once are re-solved for every later point) or over a Dask
cluster (``dask.distributed``, the optional extra ``omnicert[cluster]``).
"""

from __future__ import annotations

import contextlib
import copy
import csv
import datetime as _dt
import fcntl
import hashlib
import io
import itertools
import json
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Protocol, TextIO

import numpy as np

from omnicert import __version__
from omnicert.analyses.base import SPEED_CAP
from omnicert.errors import InputError, OmnicertError
from omnicert.files import write_atomic, write_atomic_with
from omnicert.load import read_document, spec_from_data
from omnicert.spec import Spec

__all__ = [
    "FILES",
    "FULL_ANALYSES",
    "METRICS",
    "TIMING_COLUMNS",
    "Axis",
    "ClosedFormInputs",
    "DaskExecutor",
    "Executor",
    "JoblibExecutor",
    "SweepInterrupted",
    "SweepOutcome",
    "SweepPlan",
    "closed_form_columns",
    "closed_form_inputs",
    "dask_executor",
    "exact_text",
    "interrupt_on_sigterm",
    "linearised_rate_fast",
    "parse_vary",
    "plan_sweep",
    "point_spec",
    "progress_display",
    "read_table",
    "run_sweep",
    "sweep_exit_code",
]

#: The two ways of evaluating a point (module docstring).
METRICS = ("verdict", "full")
#: The analyses ``--metric full`` runs through ``pipeline.check`` (the simulation is left out:
#: it only refutes from the declared initial state, and costs seconds per point).
FULL_ANALYSES = ("closed_form", "linearised", "lmi")
#: Files of a sweep folder.
FILES: Mapping[str, str] = {
    "journal": "rows.jsonl",
    "parquet": "rows.parquet",
    "csv": "rows.csv",
    "meta": "sweep.json",
    "report": "report.html",
    "lock": ".sweep.lock",
}
#: Version of sweep.json and of the row columns.
SWEEP_SCHEMA_VERSION = 1
#: Columns that measure time, left out when two runs' tables are compared.
TIMING_COLUMNS = ("seconds", "cpu_seconds", "lmi_seconds", "solver_seconds")
#: Largest grid accepted [points]: each point is validated one by one before the sweep starts
#: (about 0.6 ms each), so a million points already take ten minutes of validation alone.
MAX_POINTS = 1_000_000

_VALUES_HELP = "PATH=lo:hi:n, PATH=lo:hi:n:log or PATH=a,b,c"


# -------------------------------------------------------------------------------------------
# Exact numbers
# -------------------------------------------------------------------------------------------


def exact_text(q: Fraction) -> str:
    """Shortest exact text of a rational: a terminating decimal when there is one, else p/q."""
    if q.denominator == 1:
        return str(q.numerator)
    d, twos, fives = q.denominator, 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1:
        return f"{q.numerator}/{q.denominator}"
    digits = max(twos, fives)
    scaled = abs(q.numerator * 10**digits // q.denominator)
    s = str(scaled).rjust(digits + 1, "0")
    sign = "-" if q < 0 else ""
    return f"{sign}{s[:-digits]}.{s[-digits:]}".rstrip("0").rstrip(".")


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
    symmetric form first (the same matrix); a missing optional field is created from its
    default (:data:`_CREATABLE`).
    """
    keys = axis.keys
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


# -------------------------------------------------------------------------------------------
# The plan: axes, validated points, vectorised closed forms
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ClosedFormInputs:
    """Per-point inputs of the closed forms, one entry (or matrix) per point.

    Attributes
    ----------
    K1, K2, R
        The gains, shape (n, 3, 3) [N/m, N s/m; N m/rad, N m s/rad].
    a, d_max
        a = 3I_φ/(2r²) and λM(D) = max(d1, d3), shape (n,) [kg].
    speed_norm, planar_speed
        n* = sup‖x2*‖ and ρ* = sup‖(x21*, x22*)‖, shape (n,) [SI mixed; m/s].
    e1_norm
        ‖e1(0)‖ (0 without an initial state), shape (n,) [SI mixed].
    circle_speed
        ρ of a planar velocity that runs on a whole circle of radius ρ (circles), else NaN [m/s].
    line_velocity
        (vx, vy) of a constant planar velocity (lines, standstill), else NaN, shape (n, 2) [m/s].
    """

    K1: np.ndarray
    K2: np.ndarray
    R: np.ndarray
    a: np.ndarray
    d_max: np.ndarray
    speed_norm: np.ndarray
    planar_speed: np.ndarray
    e1_norm: np.ndarray
    circle_speed: np.ndarray
    line_velocity: np.ndarray

    @property
    def size(self) -> int:
        """Number of points."""
        return int(self.a.shape[0])


def _margin_from_bound(limit: np.ndarray, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Speed margin of the tests 'value·k < limit', vectorised.

    As ``closed_form._margin_from_bound``: limit/value, capped at 100, and 0 where there is no
    positive limit (a NaN limit is none).  Returns the margins and whether each is capped.
    """
    no_limit = ~(limit > 0)  # NaN or ≤ 0
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = limit / value
    capped = ~no_limit & ((value <= 0) | (ratio >= SPEED_CAP))
    margin = np.where(no_limit, 0.0, np.where(capped, SPEED_CAP, ratio))
    return margin, capped


def closed_form_columns(x: ClosedFormInputs) -> dict[str, np.ndarray]:
    """The closed-form quantities of every point at once (numpy, no per-point loop).

    The paper's printed quantities are those of
    :func:`omnicert.analyses.closed_form.analyse_paper` (eq. 23, γ1–γ3 of eq. 28 with λm(R22)
    read as λm(R), the ε interval, the two speed margins) in the same floating-point operations,
    so the numbers are equal to the last bit; they are informational: the printed test is
    unsound (docs/paper-errata.md#proposition-8).  The corrected bounds are

    - corrected (23) on ρ*: ρ* < 2(λm(R) + λm(K2))/a (docs/paper-errata.md#corrected-23);
    - the exact pointwise test λmin(M + (a/2)F(v)) > 0 with M = R + K2
      (docs/paper-errata.md#pointwise-test), in
      closed form where it has one.  For a planar velocity on a circle of radius ρ and gains
      without x–φ or y–φ coupling (M02 = M12 = 0) the Schur complement gives
      M ≻ 0 on the circle ⇔ M_xy ≻ 0 and M22 − (aρ/2)²/λmin(M_xy) > 0, so the speed bound is
      ρ < 2√(λmin(M_xy)·M22)/a (0.849655 m/s for Table 1).  For a constant velocity v it is
      M22 − cᵀM_xy⁻¹c > 0 with c = (M02 + (a/2)v2, M12 − (a/2)v1).  Elsewhere: NaN (unknown).

    Parameters
    ----------
    x
        The per-point inputs.

    Returns
    -------
    dict
        Arrays of shape (n,) by column name; NaN where a value does not exist (an empty ε
        interval, no γ3 bound, no closed form); boolean "holds" columns as 1.0/0.0/NaN.
    """
    eig = [np.linalg.eigvalsh(m) for m in (x.K1, x.K2, x.R)]
    k1_min, k1_max = eig[0][:, 0], eig[0][:, -1]
    k2_min = eig[1][:, 0]
    r_min, r_max = eig[2][:, 0], eig[2][:, -1]
    a, d_max, n, rho, e1 = x.a, x.d_max, x.speed_norm, x.planar_speed, x.e1_norm

    # Paper, as printed (closed_form.speed_bound_eq23 and gamma_coefficients_printed).
    bound23 = (r_min + k2_min) / a
    gamma1 = d_max + a * e1 + 0.25 * (r_max + a * n) ** 2
    head = k2_min + r_min - a * n - k1_min * (d_max + a * e1)
    tail = k1_max * (r_max + a * n)
    gamma3 = k1_min * (k2_min + r_min - a * n) - 0.25 * k1_max**2
    gamma2 = head - tail
    # ε interval of −γ1ε² + γ2ε + γ3 > 0 on ε > 0 (closed_form.epsilon_interval).
    disc = gamma2 * gamma2 + 4.0 * gamma1 * gamma3
    ok = (gamma1 > 0) & (disc > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.where(ok, disc, np.nan))
        lo = np.maximum((gamma2 - root) / (2.0 * gamma1), 0.0)
        hi = (gamma2 + root) / (2.0 * gamma1)
    ok &= hi > lo
    eps_lo, eps_hi = np.where(ok, lo, np.nan), np.where(ok, hi, np.nan)
    m23, _ = _margin_from_bound(bound23, n)
    with np.errstate(invalid="ignore", divide="ignore"):
        g3b = (k2_min + r_min - k1_max**2 / (4.0 * k1_min)) / a
    g3_bound = np.where((k1_min > 0) & (g3b > 0), g3b, np.nan)
    mg3, _ = _margin_from_bound(g3_bound, n)

    # Corrected bounds.
    corrected23 = 2.0 * (r_min + k2_min) / a
    M = x.R + x.K2
    m00, m01, m11 = M[:, 0, 0], M[:, 0, 1], M[:, 1, 1]
    m02, m12, m22 = M[:, 0, 2], M[:, 1, 2], M[:, 2, 2]
    det_xy = m00 * m11 - m01 * m01
    xy_pd = (m00 > 0) & (det_xy > 0)
    lam_xy = 0.5 * (m00 + m11) - np.sqrt((0.5 * (m00 - m11)) ** 2 + m01 * m01)
    decoupled = (m02 == 0) & (m12 == 0)
    circle = np.isfinite(x.circle_speed) & decoupled
    with np.errstate(invalid="ignore", divide="ignore"):
        pw_bound = np.where(
            circle & xy_pd, 2.0 * np.sqrt(np.maximum(lam_xy * m22, 0.0)) / a, np.nan
        )
        circle_holds = xy_pd & (m22 - (0.5 * a * x.circle_speed) ** 2 / lam_xy > 0)
        vx, vy = x.line_velocity[:, 0], x.line_velocity[:, 1]
        c0, c1 = m02 + 0.5 * a * vy, m12 - 0.5 * a * vx
        # cᵀM_xy⁻¹c with the 2×2 inverse written out.
        quad = (m11 * c0 * c0 - 2.0 * m01 * c0 * c1 + m00 * c1 * c1) / det_xy
        line_holds = xy_pd & (m22 - quad > 0)
    line = np.isfinite(vx)
    pointwise = np.where(circle, circle_holds, np.where(line, line_holds, np.nan)).astype(float)
    pointwise = np.where(circle | line, pointwise, np.nan)
    return {
        "max_speed_norm": n,
        "max_planar_speed": rho,
        "paper_eq23_bound": bound23,
        "paper_eq23_holds": (n < bound23).astype(float),
        "paper_gamma1": gamma1,
        "paper_gamma2": gamma2,
        "paper_gamma2_half_restored": head - 0.5 * tail,
        "paper_gamma3": gamma3,
        "paper_epsilon_lo": eps_lo,
        "paper_epsilon_hi": eps_hi,
        "paper_eq23_speed_margin": m23,
        "paper_gamma3_speed_margin": mg3,
        "paper_speed_margin": np.minimum(m23, mg3),
        "corrected_eq23_bound": corrected23,
        "corrected_eq23_holds": (rho < corrected23).astype(float),
        "pointwise_speed_bound": pw_bound,
        "pointwise_holds": pointwise,
    }


@dataclass(frozen=True, slots=True)
class SweepPlan:
    """A validated sweep: the base document, its axes and the closed forms of every point.

    Attributes
    ----------
    file, sha256, base_dir
        The gains.yaml as named, its SHA-256, and its folder (waypoint CSVs are relative to it).
    data
        The file's plain data (exact numbers); points are deep copies with the axes applied.
    axes
        The axes, in the order given (the first varies slowest in the point index).
    metric
        ``"verdict"`` or ``"full"``.
    closed_forms
        :func:`closed_form_columns` of every point, by column.
    """

    file: str
    sha256: str
    base_dir: str
    data: Mapping[str, Any]
    axes: tuple[Axis, ...]
    metric: str
    closed_forms: Mapping[str, np.ndarray] = field(repr=False)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values on each axis."""
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        """Number of points."""
        return math.prod(self.shape)

    def coordinates(self, index: int) -> tuple[Fraction, ...]:
        """The axis values of point ``index`` (row-major over the axes)."""
        idx = np.unravel_index(index, self.shape)
        return tuple(a.values[int(i)] for a, i in zip(self.axes, idx, strict=True))

    def point_data(self, index: int) -> dict[str, Any]:
        """The plain data of point ``index``: a deep copy of the file's with the axes applied."""
        return _point_data(self.data, self.axes, self.coordinates(index))

    def label(self, index: int) -> str:
        """``gains.K2*=0.25, trajectory.angular_rate=0.1``: the point's coordinates as text."""
        return _label(self.axes, self.coordinates(index))

    def identity(self) -> dict[str, Any]:
        """What makes two sweeps the same (``--resume`` refuses a folder of another sweep)."""
        return {
            "input_sha256": self.sha256,
            "metric": self.metric,
            "axes": [
                {"path": a.path, "values": [exact_text(v) for v in a.values]} for a in self.axes
            ],
            "omnicert_version": __version__,
        }


def _point_data(
    data: Mapping[str, Any], axes: Sequence[Axis], coordinates: Sequence[Fraction]
) -> dict[str, Any]:
    out = copy.deepcopy(dict(data))
    for axis, value in zip(axes, coordinates, strict=True):
        apply_axis(out, axis, value)
    return out


def _label(axes: Sequence[Axis], coordinates: Sequence[Fraction]) -> str:
    return ", ".join(f"{a.path}={exact_text(v)}" for a, v in zip(axes, coordinates, strict=True))


def point_spec(plan: SweepPlan, index: int) -> Spec:
    """The validated spec of point ``index``, exactly as ``check`` would build it."""
    return spec_from_data(
        plan.point_data(index), file=plan.file, sha256=plan.sha256, base_dir=Path(plan.base_dir)
    )


def _reference_inputs(spec: Spec) -> tuple[float, float, float, float, float, float]:
    """(n*, ρ*, ‖e1(0)‖, circle ρ, vx, vy) of a spec's reference (see :class:`ClosedFormInputs`)."""
    ref = spec.trajectory
    nan = math.nan
    constant = ref.constant_velocity()
    circle = ref.planar_velocity_circle()
    rho_c = float(circle[0]) if circle is not None and constant is None else nan
    vx, vy = (float(constant[0]), float(constant[1])) if constant is not None else (nan, nan)
    return ref.sup_speed_norm, ref.sup_planar_speed, spec.initial_position_error_norm, rho_c, vx, vy


def closed_form_inputs(points: Iterable[tuple[Spec, Hashable]], size: int) -> ClosedFormInputs:
    """The inputs of :func:`closed_form_columns` for ``size`` points, read from their specs.

    Parameters
    ----------
    points
        ``(spec, key)`` for each point, in point order; points with equal keys must have equal
        references and initial states: their n*, ρ*, ‖e1(0)‖, circle ρ and constant velocity
        are computed once per key (a key per point computes them every time).
    size
        The number of points.
    """
    K = np.empty((3, size, 3, 3))
    scal = np.empty((size, 8))
    cache: dict[Hashable, tuple[float, ...]] = {}
    for i, (spec, key) in enumerate(points):
        K[0, i], K[1, i], K[2, i] = spec.gains.as_float()
        if key not in cache:
            cache[key] = _reference_inputs(spec)
        scal[i] = (
            float(spec.robot.a),
            max(float(spec.robot.d1), float(spec.robot.d3)),
            *cache[key],
        )
    return ClosedFormInputs(
        K1=K[0],
        K2=K[1],
        R=K[2],
        a=scal[:, 0],
        d_max=scal[:, 1],
        speed_norm=scal[:, 2],
        planar_speed=scal[:, 3],
        e1_norm=scal[:, 4],
        circle_speed=scal[:, 5],
        line_velocity=scal[:, 6:8],
    )


def plan_sweep(
    path: str | Path,
    vary: Sequence[str],
    metric: str = "verdict",
    progress: Callable[[int, int], None] | None = None,
) -> SweepPlan:
    """Read the file, parse the axes and validate every point of the grid.

    Parameters
    ----------
    path
        The gains.yaml.
    vary
        The ``--vary`` texts, one per axis.
    metric
        ``"verdict"`` or ``"full"``.
    progress
        Called as ``progress(done, total)`` while points are validated.

    Raises
    ------
    InputError
        For an unreadable or invalid file, a bad ``--vary``, or the first invalid point, named
        by its coordinates (nothing has been computed then).
    """
    if metric not in METRICS:
        raise InputError(
            "--metric", None, None, "", f"unknown metric {metric!r}", "allowed: verdict, full"
        )
    data, positions, file, raw = read_document(path)
    sha256 = hashlib.sha256(raw).hexdigest()
    base_dir = Path(path).parent
    # The file itself must be valid: its errors are reported with their positions first.
    spec_from_data(
        copy.deepcopy(data), file=file, sha256=sha256, base_dir=base_dir, positions=positions
    )
    if not vary:
        raise _vary_error("", "no axis given", "at least one --vary " + _VALUES_HELP)
    axes = [parse_vary(v, data) for v in vary]
    for a, b in itertools.combinations(axes, 2):
        short, long_ = sorted((a.keys, b.keys), key=len)
        if long_[: len(short)] == short:
            raise _vary_error(
                f"{a.path} / {b.path}", "two axes vary the same field", "each field on one axis"
            )
    size = math.prod(len(a.values) for a in axes)
    if size > MAX_POINTS:
        raise _vary_error(
            ", ".join(a.path for a in axes), f"the grid has {size} points", f"at most {MAX_POINTS}"
        )

    def validated() -> Iterator[tuple[Spec, str]]:
        # Row-major over the axes, as SweepPlan.coordinates: the last axis varies fastest.
        grid = itertools.product(*(a.values for a in axes))
        for i, coordinates in enumerate(grid):
            point = _point_data(data, axes, coordinates)
            try:
                spec = spec_from_data(
                    point, file=file, sha256=sha256, base_dir=base_dir, positions=positions
                )
            except InputError as exc:
                raise InputError(
                    exc.file,
                    exc.line,
                    exc.column,
                    exc.field,
                    f"{exc.message} at sweep point {i} ({_label(axes, coordinates)})",
                    exc.allowed,
                ) from None
            key = json.dumps(
                [point.get("robot"), point.get("trajectory"), point.get("initial_state")],
                sort_keys=True,
                default=str,
            )
            yield spec, key
            if progress is not None and (i % 256 == 255 or i == size - 1):
                progress(i + 1, size)

    inputs = closed_form_inputs(validated(), size)
    return SweepPlan(
        file, sha256, str(base_dir), data, tuple(axes), metric, closed_form_columns(inputs)
    )


# -------------------------------------------------------------------------------------------
# Evaluating one point (runs in the workers)
# -------------------------------------------------------------------------------------------


def linearised_rate_fast(spec: Spec) -> tuple[float, float | None, str]:
    """The true linearised decay rate by the cheapest exact method: (α [1/s], error, method).

    For a planar velocity running on a circle at a constant yaw rate w (circles, with tangent or
    constant heading) and gains without x–φ or y–φ coupling, the linearisation is
    block-triangular with constant diagonal blocks: the (e13, e23) rows do not see x2* (row 3 of
    G is zero) and the (e11, e12, e21, e22) block sees only x23* = w (through a·w·J), while x21*,
    x22* enter only the column of e23.  The monodromy matrix is then block-triangular with
    blocks exp(T·Aᵢ), so the Floquet multipliers are exactly e^(λT) for the eigenvalues λ of
    A(0, 0, w), whose diagonal blocks are the same: the Floquet rate is −max Re λ(A(0, 0, w)),
    with no integration (method ``"block_eigenvalues"``).  Constant velocities use the exact
    eigenvalues too; everything else :func:`omnicert.analyses.linearised.linearised_rate` (the
    Floquet or rest-state rate that ``check`` computes, with its error estimate).

    Raises
    ------
    SolverFailure
        When an integration fails.
    """
    from omnicert.analyses import linearised
    from omnicert.error_dynamics import error_matrix

    ref = spec.trajectory
    circle = ref.planar_velocity_circle()
    if circle is not None and ref.constant_velocity() is None and spec.gains.phi_decoupled:
        A = error_matrix(spec.robot, spec.gains, np.array([0.0, 0.0, float(circle[1])]))
        rate, err, _ = linearised.eigenvalue_rate(A)
        return rate, err, "block_eigenvalues"
    lr = linearised.linearised_rate(spec.robot, spec.gains, ref, error_estimate=True)
    return lr.decay_rate, lr.error_estimate, lr.method


def _summary(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:300]


def _linearised_result(spec: Spec) -> Any:
    """The ``linearised`` AnalysisResult of the verdict metric.

    The status rule is that of :func:`omnicert.analyses.linearised.analyse`: refuted when
    α + error < 0 or α + error < the requirement; the frozen-time poles (insight only) are
    not computed.
    """
    from omnicert.analyses.base import AnalysisResult, Status
    from omnicert.errors import SolverFailure

    required = float(spec.requirements.min_decay_rate)
    try:
        rate, err_, method = linearised_rate_fast(spec)
    except (SolverFailure, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        return AnalysisResult(
            name="linearised",
            sound=False,
            status=Status.FAILED,
            reason=f"linearised check could not be computed: {_summary(exc)}",
            margin="failed",
            record={"decay_rate": None, "method": None, "error_estimate": None},
        )
    err = err_ or 0.0
    if rate + err < 0.0 or (rate + err <= 0.0 and rate < 0.0):
        status, reason = (
            Status.REFUTED,
            f"the linearised error dynamics are unstable: decay rate {rate:.6g} 1/s < 0",
        )
    elif rate + err < required:
        status = Status.REFUTED
        reason = (
            f"the true linearised decay rate {rate:.6g} 1/s is below the required "
            f"min_decay_rate {required:.6g} 1/s, so no certificate can meet it"
        )
    else:
        status, reason = (
            Status.CORROBORATES,
            f"the linearised error dynamics decay at {rate:.6g} 1/s ({method})",
        )
    rec = {
        "decay_rate": rate if math.isfinite(rate) else None,
        "method": method,
        "error_estimate": err_,
    }
    return AnalysisResult(
        name="linearised", sound=False, status=status, reason=reason, margin="", record=rec
    )


def _evaluate_verdict(spec: Spec, pointwise_hint: bool | None) -> dict[str, Any]:
    """The verdict metric of one point (module docstring); returns the row's result columns."""
    from omnicert.analyses import lmi
    from omnicert.analyses.base import AnalysisResult, Status, skipped
    from omnicert.analyses.closed_form import analyse_corrected
    from omnicert.verdict import decide

    lin = _linearised_result(spec)
    row: dict[str, Any] = {
        "closed_form_paper_status": Status.INFORMATIONAL.value,
        "linearised_decay_rate": lin.record.get("decay_rate"),
        "linearised_method": lin.record.get("method"),
        "linearised_error_estimate": lin.record.get("error_estimate"),
        "solves": 0,
    }
    results = [lin]
    if lin.status is Status.REFUTED:
        why = "not run: the linearised check refutes the point"
        results.append(skipped("lmi", True, why, ()))
        results.append(skipped("closed_form_corrected", True, why, ()))
    else:
        t0 = time.perf_counter()
        try:
            cert = lmi.certify_at(spec)
        except OmnicertError as exc:
            cert = f"analysis failed ({_summary(exc)})"
            status = Status.FAILED
        else:
            status = Status.NOT_CERTIFIED if isinstance(cert, str) else Status.CERTIFIED
        row["lmi_seconds"] = time.perf_counter() - t0
        row["solves"] = 1
        rec: dict[str, Any] = {}
        if isinstance(cert, lmi.CommonCertificate):
            rec = {
                "decay_rate": float(cert.alpha),
                "region_level": float(cert.level) if cert.level is not None else None,
                "e23_bound": float(cert.e23_bound),
            }
            reason = f"common P proved exactly at α = {float(cert.alpha):.6g} 1/s (one solve)"
        else:
            reason = f"no certificate at the required rate from one solve: {cert}"
        results.append(AnalysisResult("lmi", True, status, reason, "", rec))
        if status is Status.CERTIFIED:
            results.append(skipped("closed_form_corrected", True, "not run: the LMI certifies", ()))
        elif pointwise_hint is False:
            results.append(
                AnalysisResult(
                    "closed_form_corrected",
                    True,
                    Status.NOT_CERTIFIED,
                    "V2 pointwise test fails (closed form), so neither C1 test can hold",
                    "",
                    {},
                )
            )
        else:
            try:
                results.append(analyse_corrected(spec))
            except OmnicertError as exc:
                results.append(
                    AnalysisResult(
                        "closed_form_corrected",
                        True,
                        Status.FAILED,
                        f"analysis failed ({_summary(exc)})",
                        "",
                        {},
                    )
                )
    from omnicert.pipeline import unmet_preconditions

    verdict = decide(results, unmet_preconditions(spec))
    by = {r.name: r for r in results}
    lmi_r, cfc = by["lmi"], by["closed_form_corrected"]
    row.update(
        verdict=verdict.kind.value,
        exit_code=verdict.exit_code,
        reason=" | ".join(verdict.reasons)[:1000],
        linearised_status=lin.status.value,
        lmi_status=lmi_r.status.value,
        lmi_decay_rate=lmi_r.record.get("decay_rate"),
        lmi_region_level=lmi_r.record.get("region_level"),
        lmi_e23_bound=lmi_r.record.get("e23_bound"),
        lmi_method="common" if lmi_r.status is not Status.SKIPPED else None,
        closed_form_corrected_status=cfc.status.value,
        closed_form_corrected_decay_rate=cfc.record.get("decay_rate"),
        closed_form_corrected_speed_margin=cfc.record.get("speed_margin"),
        pointwise_margin=cfc.record.get("pointwise_margin"),
    )
    return row


def _evaluate_full(spec: Spec) -> dict[str, Any]:
    """``pipeline.check`` with :data:`FULL_ANALYSES`; the row's result columns."""
    from omnicert.pipeline import check

    result = check(spec, FULL_ANALYSES)
    by = {a.name: a for a in result.analyses}
    lmi_r, lin, cfc = by["lmi"], by["linearised"], by["closed_form_corrected"]
    L, C, N = lmi_r.record, cfc.record, lin.record
    return {
        "verdict": result.verdict.kind.value,
        "exit_code": result.verdict.exit_code,
        "reason": " | ".join(result.verdict.reasons)[:1000],
        "closed_form_paper_status": by["closed_form_paper"].status.value,
        "closed_form_corrected_status": cfc.status.value,
        "closed_form_corrected_decay_rate": C.get("decay_rate"),
        "closed_form_corrected_speed_margin": C.get("speed_margin"),
        "pointwise_margin": C.get("pointwise_margin"),
        "linearised_status": lin.status.value,
        "linearised_decay_rate": N.get("decay_rate"),
        "linearised_method": N.get("method"),
        "linearised_error_estimate": N.get("error_estimate"),
        "lmi_status": lmi_r.status.value,
        "lmi_method": L.get("method"),
        "lmi_decay_rate": L.get("decay_rate"),
        "lmi_local_decay_rate": L.get("local_decay_rate"),
        "lmi_speed_margin": L.get("speed_margin"),
        "lmi_speed_margin_capped": L.get("speed_margin_capped"),
        "lmi_region_level": L.get("region_level"),
        "lmi_e23_bound": L.get("e23_bound"),
        "solves": L.get("solves") or 0,
        "solver_seconds": L.get("solver_seconds"),
        "lmi_seconds": lmi_r.seconds,
    }


def _finish_row(row: dict[str, Any], metric: str) -> dict[str, Any]:
    """Add the derived columns to a row.

    The best certified rate and speed margin over the sound analyses, and (``full`` only,
    where the certified rate is maximised) the rate's ratio to the linearised rate.
    """
    rates = [
        float(r)
        for name in ("lmi", "closed_form_corrected")
        if row.get(f"{name}_status") == "certified"
        and (r := row.get(f"{name}_decay_rate")) is not None
    ]
    best = max(rates) if rates else None
    row["certified_decay_rate"] = best
    margins = [
        float(m)
        for k in ("lmi_speed_margin", "closed_form_corrected_speed_margin")
        if (m := row.get(k)) is not None
    ]
    row["speed_margin"] = max(margins) if margins else None
    lin = row.get("linearised_decay_rate")
    if metric == "full" and best is not None and lin is not None and lin > 0:
        row["rate_ratio"] = best / float(lin)
    else:
        row["rate_ratio"] = None
    return row


#: Serialises point evaluations within one process: the compiled cvxpy problems are shared
#: (lru_cache in analyses/_sdp.py) and their Parameters are set before each solve, so two
#: threads of one process (a threaded Dask worker) must not solve at the same time.
_EVAL_LOCK = threading.Lock()


@dataclass(frozen=True, slots=True)
class _Task:
    """A batch of points for one worker call (plain, picklable data)."""

    metric: str
    file: str
    sha256: str
    base_dir: str
    points: tuple[tuple[int, dict[str, Any], bool | None], ...]


@dataclass(frozen=True, slots=True)
class _TaskResult:
    version: str
    rows: tuple[dict[str, Any], ...]


def _evaluate_point(
    task: _Task, index: int, data: dict[str, Any], hint: bool | None
) -> dict[str, Any]:
    t0, c0 = time.perf_counter(), time.process_time()
    row: dict[str, Any]
    try:
        spec = spec_from_data(
            data, file=task.file, sha256=task.sha256, base_dir=Path(task.base_dir)
        )
        row = _evaluate_verdict(spec, hint) if task.metric == "verdict" else _evaluate_full(spec)
        row["failure"] = None
    except Exception as exc:
        row = {
            "verdict": "internal_error",
            "exit_code": 4,
            "reason": f"the point could not be evaluated: {_summary(exc)}",
            "failure": _summary(exc),
        }
    row["point"] = index
    row["seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return _finish_row(row, task.metric)


def evaluate_task(task: _Task) -> _TaskResult:
    """Evaluate a batch of points (the function workers run)."""
    rows = []
    for index, data, hint in task.points:
        with _EVAL_LOCK:
            rows.append(_evaluate_point(task, index, data, hint))
    return _TaskResult(__version__, tuple(rows))


# -------------------------------------------------------------------------------------------
# Executors
# -------------------------------------------------------------------------------------------


class Executor(Protocol):
    """Runs tasks somewhere and yields their results as they finish (any order)."""

    name: str
    workers: int

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order."""
        ...

    def close(self) -> None:
        """Release what the executor started."""
        ...


@dataclass(slots=True)
class JoblibExecutor:
    """Local processes through joblib's loky backend (workers are reused across calls).

    ``workers = 1`` evaluates in this process, one task after the other.
    """

    workers: int
    name: str = "joblib"

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order."""
        if self.workers <= 1:
            for t in tasks:
                yield fn(t)
            return
        from joblib import Parallel, delayed

        parallel = Parallel(
            n_jobs=self.workers,
            backend="loky",
            return_as="generator_unordered",
            batch_size=1,
            pre_dispatch="2*n_jobs",
        )
        yield from parallel(delayed(fn)(t) for t in tasks)

    def close(self) -> None:
        """Nothing to release: loky keeps its workers for the next sweep of this process."""


@dataclass(slots=True)
class DaskExecutor:
    """A Dask cluster through ``dask.distributed`` (the same task function as joblib)."""

    client: Any
    owned: Sequence[Any] = ()
    name: str = "dask"
    workers: int = 0

    def __post_init__(self) -> None:
        if not self.workers:
            self.workers = max(
                1,
                sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()),
            )

    def run(
        self, fn: Callable[[_Task], _TaskResult], tasks: Sequence[_Task]
    ) -> Iterator[_TaskResult]:
        """Yield ``fn(task)`` for every task, in completion order; cancel the rest on exit."""
        from distributed import as_completed

        futures = [self.client.submit(fn, t, pure=False) for t in tasks]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self) -> None:
        """Close the client and any cluster this executor started."""
        for thing in (self.client, *self.owned):
            with contextlib.suppress(Exception):
                thing.close()


def dask_executor(address: str, workers: int) -> DaskExecutor:
    """Connect to ``tcp://host:port``, or start a local cluster for ``local``.

    Raises
    ------
    InputError
        When dask.distributed is not installed (the ``cluster`` extra), or the address is bad.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError(
            "--dask",
            None,
            None,
            "",
            "dask.distributed is not installed",
            "pip install 'omnicert[cluster]'",
        ) from None
    if address == "local":
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        return DaskExecutor(Client(cluster), owned=(cluster,))
    if not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s]+", address):
        raise InputError(
            "--dask",
            None,
            None,
            "",
            f"{address!r} is not a scheduler address",
            "tcp://host:port or local",
        )
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise InputError(
            "--dask", None, None, "", f"cannot reach the scheduler {address}: {_summary(exc)}"
        ) from None
    return DaskExecutor(client)


# -------------------------------------------------------------------------------------------
# Rows, journal and tables
# -------------------------------------------------------------------------------------------

#: Result columns after the coordinates: (name, type) with type float, int, bool or str.
RESULT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("verdict", "str"),
    ("exit_code", "int"),
    ("reason", "str"),
    ("failure", "str"),
    ("certified_decay_rate", "float"),
    ("speed_margin", "float"),
    ("rate_ratio", "float"),
    ("linearised_status", "str"),
    ("linearised_decay_rate", "float"),
    ("linearised_method", "str"),
    ("linearised_error_estimate", "float"),
    ("lmi_status", "str"),
    ("lmi_method", "str"),
    ("lmi_decay_rate", "float"),
    ("lmi_local_decay_rate", "float"),
    ("lmi_speed_margin", "float"),
    ("lmi_speed_margin_capped", "bool"),
    ("lmi_region_level", "float"),
    ("lmi_e23_bound", "float"),
    ("closed_form_corrected_status", "str"),
    ("closed_form_corrected_decay_rate", "float"),
    ("closed_form_corrected_speed_margin", "float"),
    ("pointwise_margin", "float"),
    ("closed_form_paper_status", "str"),
    ("max_speed_norm", "float"),
    ("max_planar_speed", "float"),
    ("paper_eq23_bound", "float"),
    ("paper_eq23_holds", "bool"),
    ("paper_gamma1", "float"),
    ("paper_gamma2", "float"),
    ("paper_gamma2_half_restored", "float"),
    ("paper_gamma3", "float"),
    ("paper_epsilon_lo", "float"),
    ("paper_epsilon_hi", "float"),
    ("paper_eq23_speed_margin", "float"),
    ("paper_gamma3_speed_margin", "float"),
    ("paper_speed_margin", "float"),
    ("corrected_eq23_bound", "float"),
    ("corrected_eq23_holds", "bool"),
    ("pointwise_speed_bound", "float"),
    ("pointwise_holds", "bool"),
    ("solves", "int"),
    ("seconds", "float"),
    ("cpu_seconds", "float"),
    ("lmi_seconds", "float"),
    ("solver_seconds", "float"),
)


def columns_of(plan: SweepPlan) -> list[tuple[str, str]]:
    """All columns of a sweep's table, in order: point, the coordinates, the results."""
    cols: list[tuple[str, str]] = [("point", "int")]
    for a in plan.axes:
        cols += [(a.path, "float"), (f"{a.path}_exact", "str")]
    return cols + list(RESULT_COLUMNS)


def _plain(value: Any, kind: str) -> Any:
    if value is None:
        return None
    if kind == "float":
        f = float(value)
        return f if math.isfinite(f) else None
    if kind == "int":
        return int(value)
    if kind == "bool":
        if isinstance(value, float) and math.isnan(value):
            return None
        return bool(value)
    return str(value)


def _base_row(plan: SweepPlan, index: int) -> dict[str, Any]:
    row: dict[str, Any] = {"point": index}
    for a, v in zip(plan.axes, plan.coordinates(index), strict=True):
        row[a.path] = float(v)
        row[f"{a.path}_exact"] = exact_text(v)
    for name, values in plan.closed_forms.items():
        row[name] = values[index]
    return row


def _complete_row(plan: SweepPlan, result: Mapping[str, Any]) -> dict[str, Any]:
    row = _base_row(plan, int(result["point"]))
    row.update({k: v for k, v in result.items() if k != "point"})
    return {name: _plain(row.get(name), kind) for name, kind in columns_of(plan)}


def _read_journal(plan: SweepPlan, path: Path) -> dict[int, dict[str, Any]]:
    """Rows of the journal by point (the first row of a point wins).

    Rows are written whole, each ending with a newline, so only an interrupted write can leave
    a tail without one: that tail is dropped and cut off the file.  A complete line that is
    not a row of this sweep is an error (the folder holds something else).
    """
    rows: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return rows
    raw = path.read_bytes()
    complete = raw[: raw.rfind(b"\n") + 1]
    for lineno, line in enumerate(complete.split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except ValueError:
            row = None
        if not isinstance(row, dict) or not isinstance(row.get("point"), int):
            raise InputError(
                str(path),
                lineno,
                1,
                "",
                "is not a JSON row of this sweep",
                "one JSON object per line",
            )
        i = row["point"]
        if not 0 <= i < plan.size:
            raise InputError(
                str(path), lineno, 1, "point", f"{i} is outside the grid", f"0 to {plan.size - 1}"
            )
        for a, v in zip(plan.axes, plan.coordinates(i), strict=True):
            if row.get(f"{a.path}_exact") != exact_text(v):
                raise InputError(
                    str(path),
                    lineno,
                    1,
                    a.path,
                    f"point {i} has {row.get(f'{a.path}_exact')!r} "
                    f"but the grid has {exact_text(v)!r}",
                    "the journal of this sweep",
                )
        rows.setdefault(i, row)
    if len(complete) < len(raw):
        with path.open("r+b") as fh:
            fh.truncate(len(complete))
    return rows


def _arrow_table(
    plan: SweepPlan, rows: Iterable[Mapping[str, Any]], meta: Mapping[str, Any]
) -> Any:
    import pyarrow as pa

    types = {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}
    cols = columns_of(plan)
    ordered = sorted(rows, key=lambda r: int(r["point"]))
    arrays = [pa.array([r.get(n) for r in ordered], type=types[k]) for n, k in cols]
    schema = pa.schema([pa.field(n, types[k]) for n, k in cols]).with_metadata(
        {"omnicert.sweep": json.dumps(meta, sort_keys=True)}
    )
    return pa.Table.from_arrays(arrays, schema=schema)


def _csv_text(plan: SweepPlan, rows: Iterable[Mapping[str, Any]]) -> str:
    cols = columns_of(plan)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([n for n, _ in cols])
    for r in sorted(rows, key=lambda r: int(r["point"])):
        out = []
        for n, k in cols:
            v = r.get(n)
            out.append(
                ""
                if v is None
                else ("true" if v else "false")
                if k == "bool"
                else repr(v)
                if k == "float"
                else str(v)
            )
        w.writerow(out)
    return buf.getvalue()


def read_table(folder: str | Path) -> Any:
    """The consolidated table of a sweep folder (a pyarrow Table, sorted by point)."""
    import pyarrow.parquet as pq

    return pq.read_table(Path(folder) / FILES["parquet"])


# -------------------------------------------------------------------------------------------
# Running
# -------------------------------------------------------------------------------------------


class SweepInterrupted(KeyboardInterrupt):
    """The sweep stopped on an interrupt; the journal holds every row that finished."""

    def __init__(self, done: int, total: int, folder: str) -> None:
        self.done, self.total, self.folder = done, total, folder
        super().__init__(f"interrupted after {done} of {total} points")


@dataclass(frozen=True, slots=True)
class SweepOutcome:
    """What a finished sweep produced.

    Attributes
    ----------
    folder
        The output folder.
    counts
        Points per verdict.
    exit_code
        :func:`sweep_exit_code` of the rows.
    computed
        Points computed by this run (the others came from the journal).
    seconds
        Wall time of this run's evaluation [s] (plan and consolidation excluded).
    meta
        The content of sweep.json.
    """

    folder: str
    counts: Mapping[str, int]
    exit_code: int
    computed: int
    seconds: float
    meta: Mapping[str, Any]


def sweep_exit_code(verdicts: Iterable[str]) -> int:
    """Exit code of a sweep (docs/verdicts.md#exit-codes).

    4 if a point is an internal error, else 1 if a point is refuted, else 0 if every point is
    certified, else 3.
    """
    seen = set(verdicts)
    if "internal_error" in seen:
        return 4
    if "refuted" in seen:
        return 1
    if seen == {"certified"}:
        return 0
    return 3


def _batches(plan: SweepPlan, pending: Sequence[int], workers: int) -> list[_Task]:
    """Split the pending points into tasks.

    About 8 tasks per worker of 1 to 16 points each, so that rows reach the journal steadily
    and the load balances.
    """
    size = max(1, min(16, math.ceil(len(pending) / max(1, 8 * workers))))
    hints = plan.closed_forms.get("pointwise_holds")
    tasks = []
    for start in range(0, len(pending), size):
        chunk = pending[start : start + size]
        points = []
        for i in chunk:
            h = None if hints is None or math.isnan(float(hints[i])) else bool(hints[i])
            points.append((i, plan.point_data(i), h))
        tasks.append(_Task(plan.metric, plan.file, plan.sha256, plan.base_dir, tuple(points)))
    return tasks


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()


def _load_note() -> str:
    try:
        one, five, _ = os.getloadavg()
    except OSError:
        return ""
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def _summary_of(rows: Sequence[Mapping[str, Any]], total: int) -> dict[str, Any]:
    counts = {v: 0 for v in ("certified", "not_certified", "refuted", "internal_error")}
    for r in rows:
        counts[str(r["verdict"])] = counts.get(str(r["verdict"]), 0) + 1
    solves = [int(r.get("solves") or 0) for r in rows]
    secs = [float(r.get("seconds") or 0.0) for r in rows]
    return {
        "points": total,
        "done": len(rows),
        "counts": counts,
        "failed": sum(1 for r in rows if r.get("failure")),
        "exit_code": sweep_exit_code(str(r["verdict"]) for r in rows)
        if len(rows) == total
        else None,
        "solves_per_point": (sum(solves) / len(rows)) if rows else None,
        "mean_point_seconds": (sum(secs) / len(rows)) if rows else None,
    }


@contextlib.contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / FILES["lock"]).open("a") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError(
                str(folder), None, None, "", "is in use by another running sweep"
            ) from None
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def run_sweep(
    plan: SweepPlan,
    folder: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    report: bool = True,
) -> SweepOutcome:
    """Run (or continue) a sweep into ``folder``.

    Parameters
    ----------
    plan
        The validated sweep (:func:`plan_sweep`).
    folder
        The output folder (created if needed).
    executor
        Where points run (default: joblib over every core).  The caller closes it.
    resume
        Continue the sweep this folder holds, computing only the points its journal lacks.
        Without it, a folder that already holds a sweep is an error.
    progress
        Called as ``progress(done, total)`` after each batch of rows is journalled (also once at
        the start); a KeyboardInterrupt it raises stops the sweep like Ctrl-C.
    report
        Write ``report.html`` at the end.

    Raises
    ------
    InputError
        When the folder holds another sweep, or a sweep and ``resume`` is false.
    SweepInterrupted
        On KeyboardInterrupt (also SIGTERM under :func:`interrupt_on_sigterm`); the journal keeps
        every finished row and sweep.json says ``"state": "interrupted"``.
    """
    out = Path(folder)
    executor = executor or JoblibExecutor(os.cpu_count() or 1)
    with _folder_lock(out):
        return _run_locked(plan, out, executor, resume, progress, report)


def _run_locked(
    plan: SweepPlan,
    out: Path,
    executor: Executor,
    resume: bool,
    progress: Callable[[int, int], None] | None,
    report: bool,
) -> SweepOutcome:
    journal = out / FILES["journal"]
    meta_path = out / FILES["meta"]
    identity = plan.identity()
    previous: dict[str, Any] | None = None
    if meta_path.exists() or journal.exists():
        if not resume:
            raise InputError(
                str(out),
                None,
                None,
                "",
                "already holds a sweep",
                "--resume to continue it, or another folder",
            )
        try:
            previous = json.loads(meta_path.read_text("utf-8"))
        except (OSError, ValueError):
            raise InputError(
                str(meta_path),
                None,
                None,
                "",
                "is missing or not JSON",
                "the sweep.json of this sweep",
            ) from None
        assert previous is not None
        if previous.get("identity") != identity:
            raise InputError(
                str(out),
                None,
                None,
                "",
                "holds a different sweep (input file, axes, metric or version differ)",
                "--resume with the same file and --vary options, or another folder",
            )
    done_rows = _read_journal(plan, journal)
    pending = [i for i in range(plan.size) if i not in done_rows]
    meta: dict[str, Any] = {
        "schema_version": SWEEP_SCHEMA_VERSION,
        "kind": "omnicert-sweep",
        "identity": identity,
        "name": str(plan.data.get("name") or Path(plan.file).stem),
        "input": {"path": plan.file, "sha256": plan.sha256},
        "metric": plan.metric,
        "analyses": list(FULL_ANALYSES)
        if plan.metric == "full"
        else ["closed_form", "linearised", "lmi"],
        "axes": [a.describe() for a in plan.axes],
        "points": plan.size,
        "columns": [{"name": n, "type": k} for n, k in columns_of(plan)],
        "timing_columns": list(TIMING_COLUMNS),
        "files": dict(FILES),
        "versions": _versions(),
        "started": (previous or {}).get("started") or _now(),
        "runs": [*((previous or {}).get("runs") or [])],
        "state": "running",
    }
    run_info: dict[str, Any] = {
        "started": _now(),
        "backend": executor.name,
        "workers": executor.workers,
        "resumed_with": len(done_rows),
        "computed": 0,
    }
    meta["runs"].append(run_info)
    write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
    say = progress or (lambda _d, _t: None)
    t0 = time.perf_counter()
    computed = 0
    try:
        say(len(done_rows), plan.size)
        if pending:
            tasks = _batches(plan, pending, executor.workers)
            last_sync = time.monotonic()
            with journal.open("a", encoding="utf-8", newline="\n") as fh:
                for result in executor.run(evaluate_task, tasks):
                    if result.version != __version__:
                        raise OmnicertError(
                            f"a worker runs omnicert {result.version}, this process {__version__}"
                        )
                    lines = []
                    for r in result.rows:
                        row = _complete_row(plan, r)
                        done_rows[int(row["point"])] = row
                        lines.append(json.dumps(row, allow_nan=False) + "\n")
                    fh.write("".join(lines))
                    fh.flush()
                    if time.monotonic() - last_sync > 1.0:
                        os.fsync(fh.fileno())
                        last_sync = time.monotonic()
                    computed += len(lines)
                    say(len(done_rows), plan.size)
                os.fsync(fh.fileno())
    except KeyboardInterrupt:
        run_info.update(computed=computed, seconds=time.perf_counter() - t0, finished=_now())
        meta["state"] = "interrupted"
        meta["summary"] = _summary_of(list(done_rows.values()), plan.size)
        write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
        raise SweepInterrupted(len(done_rows), plan.size, str(out)) from None
    seconds = time.perf_counter() - t0
    rows = [done_rows[i] for i in range(plan.size)]
    summary = _summary_of(rows, plan.size)
    run_info.update(
        computed=computed,
        seconds=seconds,
        finished=_now(),
        points_per_second=(computed / seconds) if computed and seconds > 0 else None,
        machine=_load_note(),
    )
    meta.update(state="complete", summary=summary, finished=_now())
    table_meta = {k: meta[k] for k in ("identity", "input", "metric", "axes")}
    write_atomic_with(
        out / FILES["parquet"],
        lambda tmp: _write_parquet(tmp, _arrow_table(plan, rows, table_meta)),
    )
    write_atomic(out / FILES["csv"], _csv_text(plan, rows))
    if report:
        from omnicert.report.sweep import write_sweep_report

        write_sweep_report(out / FILES["report"], meta, rows)
    write_atomic(meta_path, json.dumps(meta, indent=2) + "\n")
    return SweepOutcome(
        str(out), summary["counts"], int(summary["exit_code"]), computed, seconds, meta
    )


def _write_parquet(tmp: Path, table: Any) -> None:
    import pyarrow.parquet as pq

    pq.write_table(table, tmp)


def _versions() -> dict[str, str]:
    from omnicert.pipeline import versions

    out = versions()
    for dist in ("joblib", "pyarrow", "dask", "distributed"):
        try:
            import importlib.metadata

            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


# -------------------------------------------------------------------------------------------
# Terminal helpers for the CLI
# -------------------------------------------------------------------------------------------


@contextlib.contextmanager
def interrupt_on_sigterm() -> Iterator[None]:
    """Within the block, SIGTERM stops the sweep like Ctrl-C (the journal is kept)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def progress_display(
    enabled: bool, stream: TextIO = sys.stderr
) -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar (points, rate, time left) on a terminal; silent otherwise.

    Yields ``update(done, total)``.  Disabled when ``enabled`` is false or ``stream`` is not a
    terminal; the rate counts only the points computed since the bar started.
    """
    if not enabled or not stream.isatty():
        yield lambda _d, _t: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=Console(file=stream),
        transient=False,
    ) as bar:
        task = bar.add_task("sweep", total=None, rate="")
        start: list[float] = []

        def update(done: int, total: int) -> None:
            now = time.perf_counter()
            if not start:
                start.extend((now, float(done)))
            rate = (done - start[1]) / (now - start[0]) if now > start[0] else 0.0
            bar.update(
                task, completed=done, total=total, rate=f"{rate:.1f} points/s" if rate else ""
            )

        yield update
