"""JSON Schemas of what omnicert writes: ``check --format json`` and its input errors.

Generated from typed models (pydantic), so that the contract of docs/verdicts.md#json can be
checked by a machine, and printed by ``omnicert schema --output`` / ``--errors``.  The analysis
records are open objects: their keys are documented per analysis (docs/verdicts.md#json), and
new keys may be added, never renamed.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["error_schema", "output_schema"]

Status = Literal[
    "certified", "not_certified", "refuted", "corroborates", "informational", "failed", "skipped"
]


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow")


class AnalysisRecord(_Open):
    """One analysis' record: ``sound``, ``status`` and ``reason``, then its own keys."""

    sound: bool
    status: Status
    reason: str


class InputInfo(BaseModel):
    """The checked file."""

    path: str
    sha256: str


class ModelInfo(BaseModel):
    """The model's constants [kg, kg, kg m²]."""

    a: float
    d1: float
    d3: float


class ReferenceInfo(BaseModel):
    """The reference's sup norms (SI) and period [s] (null: aperiodic)."""

    description: str
    max_speed_norm: float | None
    max_planar_speed: float | None
    max_yaw_rate: float | None
    period: float | None


class CheckOutput(BaseModel):
    """The JSON object of ``omnicert check --format json`` (schema_version 2)."""

    model_config = ConfigDict(extra="allow")

    schema_version: Literal[2]
    omnicert_version: str
    name: str
    input: InputInfo
    plan: Literal["full", "verdict"]
    verdict: Literal["certified", "not_certified", "refuted", "internal_error"]
    exit_code: Literal[0, 1, 3, 4]
    reasons: list[str]
    qualifiers: list[str] = Field(description="weak: … notes on certified claims too small to use")
    warnings: list[str]
    model: ModelInfo
    reference: ReferenceInfo
    analyses: dict[str, AnalysisRecord]
    timings: dict[str, float] = Field(description="wall time per analysis [s]; never decides")
    versions: dict[str, str]
    spec: dict[str, Any] = Field(
        description="the validated input with its defaults filled in, every number as its "
        'exact text ("0.03812", or "p/q" when it has no terminating decimal), as certificates '
        "store it; schema_version 1 held the JSON text of this object"
    )


class Problem(BaseModel):
    """One problem of an input (docs/verdicts.md#input-errors)."""

    file: str
    line: int | None
    column: int | None
    field: str = Field(description="dotted path of the field; empty for the whole file")
    message: str
    allowed: str | None = Field(
        description="what is allowed instead, as the line shows it in parentheses "
        '("allowed: a number > 0", "robot takes: mass, ..."); null only for a problem that '
        "breaks no rule of the input (a YAML syntax error, an unreadable file)"
    )
    suggestion: str | None = Field(
        description="the allowed name probably meant, for a misspelt key or value (k2 → K2, "
        "cirlce → circle, tangnet → tangent), or the value probably meant by a plausibility "
        "warning made an error by --strict"
    )


class InputErrorOutput(BaseModel):
    """What ``--format json`` writes to stdout on exit 2: every problem found."""

    schema_version: Literal[1]
    error: Literal["input_error"]
    exit_code: Literal[2]
    problems: list[Problem]


def output_schema() -> dict[str, Any]:
    """The JSON Schema of ``check --format json``."""
    return CheckOutput.model_json_schema()


def error_schema() -> dict[str, Any]:
    """The JSON Schema of the input-error object of ``--format json``."""
    return InputErrorOutput.model_json_schema()
