"""The sweep plan: the axes and every point validated as ``check`` validates it.

The vectorised closed forms of the whole grid live here too, for now.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from omnicert._version import __version__
from omnicert.analyses import closed_form
from omnicert.core.spec import Spec
from omnicert.errors import InputError, warnings_error
from omnicert.input.load import read_document, spec_from_data
from omnicert.numeric.numbers import exact_text
from omnicert.sweeps.axes import (
    _VALUES_HELP,
    MAX_POINTS,
    Axis,
    _vary_error,
    apply_axis,
    parse_vary,
)
from omnicert.sweeps.evaluate import keep_specs

#: The two ways of evaluating a point (module docstring).
METRICS = ("verdict", "full")
#: Grids of at most this many points keep their validated specs in the planning process
#: (a few kB a point), so that the points evaluated there or in workers forked from it are not
#: validated twice (:func:`omnicert.sweeps.evaluate.keep_specs`).
KEPT_SPECS = 20_000
_PLAN_NUMBERS = itertools.count()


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


def closed_form_columns(x: ClosedFormInputs) -> dict[str, np.ndarray]:
    """The closed-form quantities of every point at once (numpy, no per-point loop).

    The paper's printed quantities come from the very functions of
    :func:`omnicert.analyses.closed_form.analyse_paper`, applied to arrays
    (:func:`omnicert.analyses.closed_form.paper_columns`); they are informational: the printed
    test is unsound (docs/paper-errata.md#proposition-8).  The corrected bounds, drawn on the
    maps as boundaries, are

    - corrected (23) on ρ*: ρ* < 2(λm(R) + λm(K2))/a (docs/paper-errata.md#corrected-23);
    - the exact pointwise test λmin(M + (a/2)F(v)) > 0 with M = R + K2
      (docs/paper-errata.md#pointwise-test), in closed form where it has one.  For a planar
      velocity on a circle of radius ρ and gains without x–φ or y–φ coupling (M02 = M12 = 0)
      the Schur complement gives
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
    g = closed_form.GainEigenvalues.of_matrices(x.K1, x.K2, x.R)
    a, rho = x.a, x.planar_speed
    paper = closed_form.paper_columns(g, a, x.d_max, x.speed_norm, x.e1_norm)

    # Corrected bounds.
    corrected23 = closed_form.corrected_speed_bound_eq23(g.r_min, g.k2_min, a)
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
        "max_speed_norm": x.speed_norm,
        "max_planar_speed": rho,
        **paper,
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
    specs_key
        The key under which this process holds the validated specs of the points
        (:func:`omnicert.sweeps.evaluate.keep_specs`; at most :data:`KEPT_SPECS` points), or "".
    """

    file: str
    sha256: str
    base_dir: str
    data: Mapping[str, Any]
    axes: tuple[Axis, ...]
    metric: str
    closed_forms: Mapping[str, np.ndarray] = field(repr=False)
    specs_key: str = ""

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


def _at_point(exc: InputError, at: str, *, every: bool) -> InputError:
    """``exc`` with ``at`` (the sweep point) after each message: its first problem, or every."""
    first, *others = (
        InputError(
            e.file, e.line, e.column, e.field, e.message + at, e.allowed, suggestion=e.suggestion
        )
        for e in (exc.problems if every else exc.problems[:1])
    )
    first.others = tuple(others)
    return first


def plan_sweep(
    path: str | Path,
    vary: Sequence[str],
    metric: str = "verdict",
    progress: Callable[[int, int], None] | None = None,
    *,
    strict: bool = False,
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
    strict
        Make a plausibility warning (docs/input.md#plausibility) of the file, or of a point,
        an input error (``omnicert sweep --strict``).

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
    own = spec_from_data(
        copy.deepcopy(data), file=file, sha256=sha256, base_dir=base_dir, positions=positions
    )
    if strict and own.warnings:
        raise warnings_error(own.warnings)
    if not vary:
        raise _vary_error("", "no axis given", "at least one --vary " + _VALUES_HELP)
    axes = [parse_vary(v, data) for v in vary]
    for a, b in itertools.combinations(axes, 2):
        short, long_ = sorted((a.keys, b.keys), key=len)
        same_plant = a.keys[:2] == b.keys[:2] == ("plant", a.keys[1]) and "rel" in (
            a.keys[-1],
            b.keys[-1],
        )
        if long_[: len(short)] == short or same_plant:
            raise _vary_error(
                f"{a.path} / {b.path}", "two axes vary the same field", "each field on one axis"
            )
    size = math.prod(len(a.values) for a in axes)
    if size > MAX_POINTS:
        raise _vary_error(
            ", ".join(a.path for a in axes), f"the grid has {size} points", f"at most {MAX_POINTS}"
        )

    kept: list[Spec] = []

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
                at = f" at sweep point {i} ({_label(axes, coordinates)})"
                raise _at_point(exc, at, every=False) from None
            if strict and spec.warnings:
                at = f" at sweep point {i} ({_label(axes, coordinates)})"
                raise _at_point(warnings_error(spec.warnings), at, every=True)
            key = json.dumps(
                [point.get("robot"), point.get("trajectory"), point.get("initial_state")],
                sort_keys=True,
                default=str,
            )
            if size <= KEPT_SPECS:
                kept.append(spec)
            yield spec, key
            if progress is not None and (i % 256 == 255 or i == size - 1):
                progress(i + 1, size)

    inputs = closed_form_inputs(validated(), size)
    # One key per plan made (never the same for two plans, even of the same file and axes: a
    # waypoint CSV may change in between), so a forked worker holds only the specs of the plan
    # whose data its tasks carry.
    specs_key = f"{os.getpid()}-{next(_PLAN_NUMBERS)}" if kept else ""
    keep_specs(specs_key, tuple(kept))  # none for a large grid: then the last plan's are dropped
    return SweepPlan(
        file,
        sha256,
        str(base_dir),
        data,
        tuple(axes),
        metric,
        closed_form_columns(inputs),
        specs_key,
    )
