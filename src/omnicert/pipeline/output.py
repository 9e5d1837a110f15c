"""A saved result, typed: :class:`CheckOutput`, parsed once from its JSON document.

The document is the JSON object of ``omnicert check --format json`` (docs/verdicts.md#json,
``schema_version`` 2; a version-1 result as :func:`omnicert.pipeline.result.upgrade_result`
reads it), with the optional ``figure_data`` of :mod:`omnicert.pipeline.figure_data`.  Its
analyses are :class:`~omnicert.analyses.records.AnalysisResult` views of their records (the
record classes the analyses build, :meth:`~omnicert.analyses.records.Part.from_dict`): what a
report reads, by attribute.  A key a newer version adds is ignored; a key an older one lacks is
None.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from omnicert.analyses.records import AnalysisResult, Part, Record, Status, key
from omnicert.analyses.records.linearised import ControlCrossCheck
from omnicert.errors import InputError

__all__ = [
    "ORIGIN_KEY",
    "CheckOutput",
    "DeclaredInput",
    "Document",
    "FigureData",
    "RegionData",
    "RobustSeries",
    "SimulationSeries",
    "SpeedCurves",
    "analyses_of",
    "as_output",
]

#: The document key that says how a report was made (``omnicert.report.ReportOrigin``).
ORIGIN_KEY = "rendered_from"

#: Rows of samples (one row per time, one column per component), null where not finite.
Rows = tuple[tuple[float | None, ...], ...]
#: One sampled series, null where not finite.
Series = tuple[float | None, ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class InputInfo(Part):
    """The checked file: ``path`` and the ``sha256`` of its bytes."""

    path: str | None
    sha256: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelInfo(Part):
    """The model's constants a [kg], d1 [kg] and d3 [kg m²]."""

    a: float | None
    d1: float | None
    d3: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ReferenceInfo(Part):
    """The reference in words, its sup norms and its period.

    Attributes
    ----------
    description
        The reference in words.
    max_speed_norm
        n* = sup‖x2*‖ [SI, m/s and rad/s mixed].
    max_planar_speed
        ρ* [m/s].
    max_yaw_rate
        sup|φ̇*| [rad/s].
    period
        T [s], or None (aperiodic).
    """

    description: str | None
    max_speed_norm: float | None
    max_planar_speed: float | None
    max_yaw_rate: float | None
    period: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class RobotText(Part):
    """The robot's parameters as written (exact decimal text) [SI; the angle in degrees]."""

    mass: str | None
    yaw_inertia: str | None
    wheel_inertia: str | None
    wheel_radius: str | None
    wheel_distance: str | None
    wheel_angle_deg: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class GainsText(Part):
    """The gains K1, K2, R as written: 3×3 matrices of exact decimal text [SI gain units]."""

    K1: tuple[tuple[str, ...], ...] | None
    K2: tuple[tuple[str, ...], ...] | None
    R: tuple[tuple[str, ...], ...] | None


@dataclass(frozen=True, slots=True, kw_only=True)
class TrajectoryText(Part):
    """The reference's ``type`` and, for a circle or lemniscate, ``angular_rate`` [rad/s]."""

    type: str | None
    angular_rate: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class InitialStateText(Part):
    """The declared initial state q(0) [m, m, rad] and q̇(0) [m/s, m/s, rad/s], as written."""

    pose: tuple[str, ...] | None
    velocity: tuple[str, ...] | None


@dataclass(frozen=True, slots=True, kw_only=True)
class LimitsText(Part):
    """``limits``: the wheel-torque limit [N m], as written."""

    wheel_torque: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class RequirementsText(Part):
    """``requirements``: the required decay rate [1/s], as written."""

    min_decay_rate: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class DeclaredInput(Part):
    """What a report shows of the validated input (the document's ``spec``)."""

    name: str | None
    robot: RobotText | None = field(metadata=key(part=RobotText))
    gains: GainsText | None = field(metadata=key(part=GainsText))
    trajectory: TrajectoryText | None = field(metadata=key(part=TrajectoryText))
    initial_state: InitialStateText | None = field(metadata=key(part=InitialStateText))
    limits: LimitsText | None = field(metadata=key(part=LimitsText))
    requirements: RequirementsText | None = field(metadata=key(part=RequirementsText))

    @property
    def wheel_limit(self) -> float | None:
        """The declared wheel-torque limit [N m], or None."""
        value = self.limits.wheel_torque if self.limits is not None else None
        return float(value) if value is not None else None

    @property
    def min_rate(self) -> float:
        """The required decay rate [1/s] (0 when none is declared)."""
        value = self.requirements.min_decay_rate if self.requirements is not None else None
        return float(value) if value is not None else 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedCurves(Part):
    """Rates on the figure data's speed factors [1/s], null where none was found."""

    linearised_decay_rate: Series | None
    lmi_local_decay_rate: Series | None


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationSeries(Part):
    """The simulated time series [s, SI]: the passive law's, and computed torque's (``ct_*``)."""

    t: Series | None
    pose: Rows | None
    velocity: Rows | None
    pose_ref: Rows | None
    velocity_ref: Rows | None
    e1: Rows | None
    e2: Rows | None
    torque: Rows | None
    ct_t: Series | None = None
    ct_pose: Rows | None = None
    ct_velocity: Rows | None = None
    ct_pose_ref: Rows | None = None
    ct_velocity_ref: Rows | None = None
    ct_e1: Rows | None = None
    ct_e2: Rows | None = None
    ct_torque: Rows | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class RegionData(Part):
    """Ω = {eᵀPe ≤ c} of the LMI record: P [SI], the level c, b [rad/s] and e(0) [SI]."""

    P: Rows | None
    level: float | None
    e23_bound: float | None
    initial_error: Series | None


@dataclass(frozen=True, slots=True, kw_only=True)
class RobustSeries(Part):
    """The robust figure's series (docs/methods/robust.md#report).

    Attributes
    ----------
    t
        The simulated times [s].
    corners
        ‖(e11, e12)‖ of each corner robot [m].
    samples_max
        Its maximum over the sampled robots [m].
    t_certified, certified
        The certified envelope's times [s] and values [m] (null: not finite).
    ultimate
        The certified ultimate bound [m], or None.
    simulated_worst
        The worst simulated steady-state error [m].
    window
        The steady-state window [s].
    robots
        How many robots were simulated.
    """

    t: Series | None
    corners: Rows | None
    samples_max: Series | None
    t_certified: Series | None
    certified: Series | None
    ultimate: float | None
    simulated_worst: float | None
    window: float | None
    robots: int | None


@dataclass(frozen=True, slots=True, kw_only=True)
class FigureData(Part):
    """What only report figures need (:func:`omnicert.pipeline.figure_data.figure_data`)."""

    speed_factors: Series | None
    speed_curves: SpeedCurves | None = field(metadata=key(part=SpeedCurves))
    python_control: ControlCrossCheck | None = field(metadata=key(part=ControlCrossCheck))
    simulation: SimulationSeries | None = field(metadata=key(part=SimulationSeries))
    region: RegionData | None = field(metadata=key(part=RegionData))
    robust: RobustSeries | None = field(default=None, metadata=key(part=RobustSeries))


@dataclass(frozen=True, slots=True)
class CheckOutput:
    """A saved result of ``omnicert check`` (docs/verdicts.md#json), typed (module docstring).

    Attributes
    ----------
    schema_version, omnicert_version, name, plan, verdict, exit_code
        As the document has them (None where it lacks one).
    input, model, reference
        The checked file, the model's constants, the reference.
    reasons, warnings
        One sentence each.
    qualifiers
        The top-level ``weak: …`` qualifiers, each named by its analysis; None for a document
        without the key.
    analyses
        One view per analysis record, in the document's order (``margin`` empty, ``data`` none).
    timings, versions
        Wall time per analysis [s]; the versions of the solver stack.
    spec
        The validated input, as the document holds it.
    figure_data
        The figure data, or None.
    rendered_from
        How a report of it is made (``omnicert.report.ReportOrigin``), or None.
    """

    schema_version: int | None
    omnicert_version: str | None
    name: str | None
    input: InputInfo
    plan: str | None
    verdict: str
    exit_code: int | None
    reasons: tuple[str, ...]
    qualifiers: tuple[str, ...] | None
    warnings: tuple[str, ...]
    model: ModelInfo
    reference: ReferenceInfo
    analyses: tuple[AnalysisResult, ...]
    timings: Mapping[str, float]
    versions: Mapping[str, str]
    spec: DeclaredInput
    figure_data: FigureData | None
    rendered_from: str | None = None

    @classmethod
    def from_dict(cls, document: Mapping[str, Any], file: str = "<result>") -> CheckOutput:
        """The typed output of a result document (checked by ``omnicert.report``).

        Raises
        ------
        InputError
            For an analysis whose ``status`` is not one of docs/verdicts.md#status.
        """
        timings = document.get("timings") or {}
        quals = document.get("qualifiers")
        fd = document.get("figure_data")
        return cls(
            schema_version=document.get("schema_version"),
            omnicert_version=document.get("omnicert_version"),
            name=document.get("name"),
            input=InputInfo.from_dict(document.get("input") or {}),
            plan=document.get("plan"),
            verdict=str(document.get("verdict") or "internal_error"),
            exit_code=document.get("exit_code"),
            reasons=tuple(str(x) for x in document.get("reasons") or ()),
            qualifiers=tuple(str(q) for q in quals) if isinstance(quals, list | tuple) else None,
            warnings=tuple(str(w) for w in document.get("warnings") or ()),
            model=ModelInfo.from_dict(document.get("model") or {}),
            reference=ReferenceInfo.from_dict(document.get("reference") or {}),
            analyses=analyses_of(document.get("analyses") or {}, timings, file),
            timings=MappingProxyType(dict(timings)),
            versions=MappingProxyType(
                {str(k): str(v) for k, v in (document.get("versions") or {}).items()}
            ),
            spec=DeclaredInput.from_dict(_spec_object(document.get("spec"))),
            figure_data=FigureData.from_dict(fd) if isinstance(fd, Mapping) else None,
            rendered_from=document.get(ORIGIN_KEY),
        )

    def analysis(self, name: str) -> AnalysisResult | None:
        """The view of analysis ``name``, or None when the document has none."""
        return next((a for a in self.analyses if a.name == name), None)


#: A result: parsed, or the JSON document it is parsed from.
Document = CheckOutput | Mapping[str, Any]


def as_output(document: Document) -> CheckOutput:
    """``document`` parsed (:meth:`CheckOutput.from_dict`), or itself when it is parsed."""
    return document if isinstance(document, CheckOutput) else CheckOutput.from_dict(document)


def analyses_of(
    records: Mapping[str, Any], timings: Mapping[str, Any] | None = None, file: str = "<result>"
) -> tuple[AnalysisResult, ...]:
    """The views of a document's ``analyses`` object, by the registry's record classes.

    A record of an analysis this version does not know keeps its status, reason and
    qualifiers.  A missing ``status`` reads as ``skipped``.
    """
    from omnicert.analyses.registry import entry

    out = []
    for name, raw in records.items():
        rec = raw if isinstance(raw, Mapping) else {}
        try:
            kind: type[Record] = entry(name).record_class
        except KeyError:
            kind = Record
        value = rec.get("status") or "skipped"
        try:
            status = Status(value)
        except ValueError:
            raise InputError(
                file, None, None, f"analyses.{name}.status", f"unknown value {value!r}"
            ) from None
        seconds = (timings or {}).get(name)
        out.append(
            AnalysisResult(
                name=str(name),
                sound=bool(rec.get("sound")),
                status=status,
                reason=str(rec.get("reason") or ""),
                margin="",
                record=kind.from_dict(rec),
                seconds=float(seconds) if isinstance(seconds, int | float) else 0.0,
            )
        )
    return tuple(out)


def _spec_object(spec: object) -> Mapping[str, Any]:
    """The document's ``spec`` as an object (a version-1 document's JSON text is parsed)."""
    if isinstance(spec, str):
        import json

        try:
            spec = json.loads(spec)
        except json.JSONDecodeError:
            return {}
    return spec if isinstance(spec, Mapping) else {}
