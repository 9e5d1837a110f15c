"""CheckResult: everything one ``omnicert check`` found, and its JSON (docs/verdicts.md#json)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from omnicert._version import SCHEMA_VERSION, __version__
from omnicert.analyses.context import Plan
from omnicert.analyses.records import AnalysisResult, finite_or_none
from omnicert.analyses.registry import entry
from omnicert.core.spec import Spec
from omnicert.pipeline.verdict import Verdict
from omnicert.pipeline.versions import versions

__all__ = ["CheckResult", "entry_label", "upgrade_result"]


@dataclass(frozen=True, slots=True, repr=False)
class CheckResult:
    """Everything ``omnicert check`` found for one spec.

    Its repr is one line (the case, the verdict, the analyses run); a notebook shows it as a
    verdict card (:meth:`_repr_html_`).
    """

    spec: Spec
    analyses: tuple[AnalysisResult, ...]
    verdict: Verdict
    seconds: float
    versions: Mapping[str, str] = field(default_factory=lambda: MappingProxyType(versions()))
    plan: Plan = Plan.FULL

    def analysis(self, name: str) -> AnalysisResult | None:
        """The result of the analysis with JSON key ``name``, if it is there."""
        return next((a for a in self.analyses if a.name == name), None)

    @property
    def exit_code(self) -> int:
        """The exit code of ``omnicert check`` for this result."""
        return self.verdict.exit_code

    def __repr__(self) -> str:
        ran = sum(a.status.value != "skipped" for a in self.analyses)
        return (
            f"{type(self).__name__}({self.spec.name!r}: {self.verdict.kind.value.upper()} "
            f"(exit {self.exit_code}), {ran} of {len(self.analyses)} analyses run, "
            f"{self.seconds:.3g} s)"
        )

    def _repr_html_(self) -> str:
        """The verdict card a notebook shows: verdict, reasons, one row per analysis."""
        from html import escape

        colour = {
            "certified": "#1a7f37",
            "refuted": "#cf222e",
            "not_certified": "#9a6700",
            "internal_error": "#8250df",
        }[self.verdict.kind.value]
        rows = "".join(
            f"<tr><td>{escape(entry_label(a.name))}</td><td>{'sound' if a.sound else '–'}</td>"
            f"<td>{escape(a.status.value)}</td><td>{escape(a.margin)}</td></tr>"
            for a in self.analyses
        )
        reasons = "".join(f"<li>{escape(r)}</li>" for r in self.verdict.reasons)
        return (
            f'<div style="border-left:6px solid {colour};padding:0.4em 0.8em">'
            f"<b>{escape(self.spec.name)}</b>: "
            f'<b style="color:{colour}">{escape(self.verdict.kind.value.upper())}</b> '
            f"(exit {self.exit_code})<ul>{reasons}</ul>"
            "<table><tr><th>analysis</th><th>sound</th><th>status</th><th>margin</th></tr>"
            f"{rows}</table></div>"
        )

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`.

        With ``indent=2`` it is what ``omnicert check --format json`` prints; the object itself
        is :meth:`to_dict` (docs/howto/notebook.md#json).
        """
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of the output contract (docs/verdicts.md#json), as plain data."""
        spec = self.spec
        ref = spec.trajectory
        return {
            "schema_version": SCHEMA_VERSION,
            "omnicert_version": __version__,
            "name": spec.name,
            "input": {"path": spec.source.path, "sha256": spec.source.sha256},
            "plan": self.plan.value,
            "verdict": self.verdict.kind.value,
            "exit_code": self.verdict.exit_code,
            "reasons": list(self.verdict.reasons),
            "qualifiers": [
                f"{a.name}: {q}" for a in self.analyses for q in a.record.qualifiers or ()
            ],
            "warnings": [w.one_line() for w in spec.warnings],
            "model": {
                "a": float(spec.robot.a),
                "d1": float(spec.robot.d1),
                "d3": float(spec.robot.d3),
            },
            "reference": {
                "description": ref.describe(),
                "max_speed_norm": finite_or_none(ref.sup_speed_norm),
                "max_planar_speed": finite_or_none(ref.sup_planar_speed),
                "max_yaw_rate": finite_or_none(ref.sup_yaw_rate),
                "period": finite_or_none(ref.period),
            },
            "analyses": {a.name: a.to_dict() for a in self.analyses},
            "timings": {a.name: round(a.seconds, 6) for a in self.analyses},
            "versions": dict(self.versions),
            "spec": json.loads(spec.document),
        }


def upgrade_result(document: Mapping[str, Any]) -> dict[str, Any]:
    """A saved result of an earlier ``schema_version`` in the current form (docs/verdicts.md#json).

    Version 1 held ``spec`` as the JSON text of the validated input; version 2 holds the object
    that text encodes.  Nothing else differs, so a version-1 result re-renders (``omnicert
    report``) as the version-2 result of the same check.  A document of any other version is
    returned as it is, for the reader to judge.
    """
    out = dict(document)
    if out.get("schema_version") == 1:
        text = out.get("spec")
        if isinstance(text, str):
            try:
                out["spec"] = json.loads(text)
            except json.JSONDecodeError:
                out.pop("spec")  # unreadable: the report reads a result without a spec
        out["schema_version"] = 2
    return out


def entry_label(name: str) -> str:
    """The display label of the analysis with JSON key ``name``."""
    try:
        return entry(name).label
    except KeyError:
        return name
