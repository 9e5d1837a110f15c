"""check(spec) → CheckResult: run the analyses, combine them into a verdict.  No I/O.

One evaluation path (docs/verdicts.md#one-answer-per-input): ``omnicert check``, both sweep
metrics, ``verify``'s spec checks and the Python API all call :func:`check`.  The analyses come
from the registry (:mod:`omnicert.analyses.registry`) and share one
:class:`~omnicert.analyses.context.Context` per check: its plan, and facts such as the true
linearised rate, computed on first use from the spec alone.  So an analysis' result never
depends on which other analyses were requested, and nothing in it depends on time.

Plans:

- :attr:`Plan.FULL` runs every requested analysis in registry order and reports every number.
- :attr:`Plan.VERDICT` (``sweep --metric verdict``) reaches the same verdict with less work:
  the linearised check runs first, and a refutation ends the check; then the sound analyses,
  cheapest first, until one certifies; the simulation runs only while nothing certifies (it
  can refute, but against a certificate it could only reveal an internal contradiction).
  Analyses it did not need are reported as skipped, with the reason.
"""

from __future__ import annotations

import functools
import importlib
import os
import re
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from omnicert._version import SCHEMA_VERSION, __version__
from omnicert.analyses.context import Context, Plan
from omnicert.analyses.records import (
    ANALYSIS_ERRORS,
    AnalysisResult,
    Status,
    failed_result,
    finite_or_none,
    skipped,
)
from omnicert.analyses.registry import GROUPS, REGISTRY, AnalysisEntry, entry, resolve_names
from omnicert.core.spec import Spec, unmet_preconditions
from omnicert.errors import OmnicertError
from omnicert.pipeline.verdict import Verdict, decide
from omnicert.proofs.strength import qualifiers

__all__ = [
    "ANALYSES",
    "REPORT_SPEED_FACTORS",
    "SCHEMA_VERSION",
    "CheckResult",
    "Plan",
    "check",
    "figure_data",
    "versions",
]


#: Analysis groups of ``--analyses``, in the order they run.
ANALYSES = GROUPS

#: Order of the verdict plan: the refuting Floquet check first, then the sound analyses from
#: the cheapest, then what may only refute.
_VERDICT_ORDER = (
    "linearised",
    "closed_form_paper",
    "robust",
    "lmi:quick",
    "closed_form_corrected",
    "lmi",
    "simulation",
)

Progress = Callable[[str], None]


def versions() -> dict[str, str]:
    """Versions of omnicert and of the libraries that produce its numbers (no imports)."""
    return dict(_versions())


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    # Read once per process: package metadata costs ~5 ms a read, a sweep point ~25 ms.
    names = ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint")
    found = _dist_info_versions(names)
    out = {"omnicert": __version__}
    for dist in names:
        version = found.get(dist)
        out[dist] = version if version is not None else _metadata_version(dist)
    return tuple(out.items())


def _metadata_version(name: str) -> str:
    """``importlib.metadata.version(name)``, or ``"not installed"``; the slow, general way."""
    import importlib.metadata  # ~20 ms of imports (email, zipfile): only when needed

    try:
        return _dist_version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _dist_version(name: str) -> str:
    """``importlib.metadata.version(name)``: the dist-info header when it decides, else asked.

    Raises
    ------
    importlib.metadata.PackageNotFoundError
        When ``name`` is not installed.
    """
    found = _dist_info_versions([name])[name]
    if found is not None:
        return found
    import importlib.metadata

    dist = importlib.metadata.distribution(name)
    text = dist.read_text("METADATA") or dist.read_text("PKG-INFO") or ""
    return _header_version(text) or dist.version


def _header_version(text: str) -> str | None:
    """The ``Version:`` header of a core-metadata file, or None.

    The header is the e-mail style block before the first empty line; what follows is the
    long description (scipy's: 60 kB of licence text), never read.
    """
    for line in text.splitlines():
        if not line.strip():
            break  # the end of the header
        if line.startswith("Version:"):
            return line[len("Version:") :].strip()
    return None


def _normalized(name: str) -> str:
    # importlib.metadata's Prepared.normalize (PEP 503 with underscores).
    return re.sub(r"[-_.]+", "-", name).lower().replace("-", "_")


def _dist_info_versions(names: Sequence[str]) -> dict[str, str | None]:
    """The versions that ``importlib.metadata.version`` returns for ``names``, without it.

    Looks for ``<name>-*.dist-info/METADATA`` in the folders of ``sys.path``, in order, as
    importlib.metadata's path finder does (the first folder that has the name wins), and reads
    its ``Version:`` header.  A name maps to None (the caller then asks importlib.metadata)
    whenever the answer could differ: a ``sys.path`` entry that is a file (a zip), an extra
    metadata finder on ``sys.meta_path``, an ``.egg-info`` or several ``.dist-info`` of the
    name in one folder, or no METADATA with a ``Version:`` line.
    """
    import importlib.machinery

    out: dict[str, str | None] = dict.fromkeys(names)
    if any(
        getattr(f, "find_distributions", None) is not None
        and f is not importlib.machinery.PathFinder
        for f in sys.meta_path
    ):
        return out
    wanted: dict[str, list[str]] = {}
    for n in names:
        wanted.setdefault(_normalized(n), []).append(n)
    for path_entry in sys.path:
        if not wanted:
            break
        folder = path_entry or "."
        if os.path.isfile(folder):
            return out  # a zip on the path: importlib.metadata may find names there
        try:
            children = os.listdir(folder)
        except OSError:
            continue
        hits: dict[str, list[str]] = {}
        for child in children:
            low = child.lower()
            if low.endswith((".dist-info", ".egg-info")):
                key = _normalized(low.rpartition(".")[0].partition("-")[0])
                if key in wanted:
                    hits.setdefault(key, []).append(child)
        for key, found in hits.items():
            same = wanted.pop(key)  # this folder decides, whatever it holds
            if len(found) == 1 and found[0].lower().endswith(".dist-info"):
                version = _read_version(os.path.join(folder, found[0], "METADATA"))
                out.update(dict.fromkeys(same, version))
    return out


def _read_version(path: str) -> str | None:
    try:
        with open(path, encoding="utf-8") as fh:
            return _header_version(fh.read())
    except (OSError, UnicodeDecodeError):
        return None


@dataclass(frozen=True, slots=True)
class CheckResult:
    """Everything ``omnicert check`` found for one spec."""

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

    def to_json(self) -> dict[str, Any]:
        """The JSON object of the output contract (docs/verdicts.md#json)."""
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
                f"{a.name}: {q}" for a in self.analyses for q in a.record.get("qualifiers") or ()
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
            "analyses": {a.name: a.to_json() for a in self.analyses},
            "timings": {a.name: round(a.seconds, 6) for a in self.analyses},
            "versions": dict(self.versions),
            "spec": spec.document,
        }


def entry_label(name: str) -> str:
    """The display label of the analysis with JSON key ``name``."""
    try:
        return entry(name).label
    except KeyError:
        return name


def _linearised_provider(spec: Spec) -> Callable[[], Any]:
    def compute() -> Any:
        from omnicert.analyses.linearised import spec_rate

        return spec_rate(spec)

    return compute


def _run(e: AnalysisEntry, spec: Spec, ctx: Context, function: str | None = None) -> AnalysisResult:
    t0 = time.perf_counter()
    try:
        fn = e.load(function)
    except ModuleNotFoundError as exc:
        if exc.name != e.module:
            raise
        return skipped(e.name, e.sound, "not built in this version", e.keys)
    try:
        result: AnalysisResult | None = fn(spec, ctx)
    except ANALYSIS_ERRORS as exc:
        result = failed_result(e.name, e.sound, exc)
    if result is None:  # a quick test that proved nothing
        return skipped(e.name, e.sound, "quick test inconclusive", e.keys)
    if result.status is Status.FAILED and not result.record:
        result = AnalysisResult(
            e.name, e.sound, result.status, result.reason, result.margin, dict.fromkeys(e.keys)
        )
    if e.sound and result.status is Status.CERTIFIED:
        # How strong the proof is: informs, never changes the status (docs/verdicts.md#qualifiers).
        weak = qualifiers(result.record)
        result = AnalysisResult(
            result.name,
            result.sound,
            result.status,
            result.reason,
            result.margin + "".join(f" [{q}]" for q in weak),
            {**result.record, "qualifiers": weak},
            result.data,
        )
    # Wall time is measured and reported, never used to decide anything.
    object.__setattr__(result, "seconds", time.perf_counter() - t0)
    return result


def _counts(spec: Spec, r: AnalysisResult) -> bool:
    """Whether ``r`` certifies the case.

    With a ``plant:`` box only the robust analysis can: the nominal certificates are about the
    model, not about the robots of the box.
    """
    return r.sound and r.status is Status.CERTIFIED and (spec.plant is None or r.name == "robust")


def _verdict_skip(
    spec: Spec, results: Mapping[str, AnalysisResult], e: AnalysisEntry
) -> str | None:
    """Why the verdict plan does not need ``e`` given what ran before it, or None."""
    lin = results.get("linearised")
    if lin is not None and lin.status is Status.REFUTED:
        return "not needed for the verdict: the linearised check refutes the case"
    certifying = [r.name for r in results.values() if _counts(spec, r)]
    if certifying and (e.sound or e.may_refute):
        return f"not needed for the verdict: {certifying[0]} certifies the case"
    return None


def check(
    spec: Spec,
    analyses: Sequence[str] | str = ANALYSES,
    *,
    plan: Plan | str = Plan.FULL,
    progress: Progress | None = None,
    options: Mapping[str, Any] | None = None,
) -> CheckResult:
    """Run the requested analyses on ``spec`` and decide the verdict.

    Parameters
    ----------
    spec
        A validated spec.
    analyses
        Group or analysis names (:data:`ANALYSES`, or JSON keys such as
        ``closed_form_paper``); the others are reported as skipped.
    plan
        :class:`Plan` (the module docstring): the verdict is the same under every plan.
    progress
        Called with a short message before each analysis (for a progress display).
    options
        Extra keyword options for analyses that accept them (e.g. report curves).

    Raises
    ------
    ValueError
        For an unknown analysis name.
    """
    t0 = time.perf_counter()
    plan = Plan(plan)
    wanted = resolve_names(analyses)
    say = progress or (lambda _msg: None)
    ctx = Context(
        plan=plan,
        linearised_provider=_linearised_provider(spec),
        options=MappingProxyType(dict(options or {})),
    )
    steps = [e.name for e in REGISTRY] if plan is Plan.FULL else list(_VERDICT_ORDER)
    done: dict[str, AnalysisResult] = {}
    for step in steps:
        name, _, phase = step.partition(":")
        e = entry(name)
        if name in done:
            continue  # its quick test certified
        if phase == "quick":
            if e.quick is not None and name in wanted and _verdict_skip(spec, done, e) is None:
                say(f"{e.label}: quick test")
                quick = _run(e, spec, ctx, e.quick)
                if quick.status is Status.CERTIFIED:
                    done[name] = quick
                else:
                    ctx.quick_failed.add(name)
            continue
        if e.name not in wanted:
            done[e.name] = skipped(e.name, e.sound, "not requested", e.keys)
            continue
        why = _verdict_skip(spec, done, e) if plan is Plan.VERDICT else None
        if why is not None:
            done[e.name] = skipped(e.name, e.sound, why, e.keys)
            continue
        say(f"{e.label}")
        done[e.name] = _run(e, spec, ctx)
    results = tuple(done[e.name] for e in REGISTRY)
    unmet = unmet_preconditions(spec)
    robust = done.get("robust")
    if spec.plant is not None and (robust is None or robust.status is not Status.CERTIFIED):
        # The nominal certificates are about the model, not about the robots of plant: .
        why = f" ({robust.reason})" if robust is not None else ""
        unmet.append(f"plant: the robust analysis does not certify the parameter box{why}")
    verdict = decide(results, unmet)
    return CheckResult(spec, results, verdict, time.perf_counter() - t0, plan=plan)


#: Speed factors of the report's curves: 0.1 to 10 on a log grid of 25 points, plus 1;
#: :func:`figure_data` extends them past every sound speed margin (pipeline.speed_grid).
REPORT_SPEED_FACTORS = tuple(sorted({round(0.1 * 100.0 ** (i / 24), 6) for i in range(25)} | {1.0}))


def _plain(x: Any) -> Any:
    """JSON-ready copy of figure data: arrays to lists, floats to 7 significant digits.

    Reports show at most 4; fewer digits keep files small and renders reproducible.
    """
    import numpy as np

    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(f"{float(x):.7g}") if np.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def figure_data(
    result: CheckResult,
    factors: Sequence[float] = REPORT_SPEED_FACTORS,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """The data only report figures need (issue 5), computed when a report is asked for.

    - ``speed_factors``: ``factors`` extended on the same log step to 1.25 times the largest
      speed margin of a sound analysis, at most 100
      (:func:`omnicert.pipeline.speed_grid.speed_grid`, a function of the records alone), so
      that the truth the speed-margin figure draws beside each certified margin is never cut
      short by the grid;
    - ``speed_curves``: on those speed factors k, the true linearised decay rate and the proved
      local LMI rate of the declared trajectory run k times faster;
    - ``simulation``: the time series of the simulation (pose, reference, errors, torques of the
      passive law and of the computed-torque comparison), downsampled;
    - ``region``: P, the level c, b and the initial error, to draw projections of Ω.

    Missing analyses give missing entries (the report says "not run").
    """
    from fractions import Fraction

    from omnicert.pipeline.speed_grid import speed_grid

    spec = result.spec
    say = progress or (lambda _m: None)
    factors = speed_grid({a.name: a.to_json() for a in result.analyses}, factors)
    out: dict[str, Any] = {"speed_factors": list(factors)}
    lin_rates: list[float | None] = []
    lmi_rates: list[float | None] = []

    def ran(name: str) -> bool:
        r = result.analysis(name)
        return r is not None and r.status is not Status.SKIPPED

    want_lin, want_lmi = ran("linearised"), ran("lmi")
    lin_mod = importlib.import_module("omnicert.analyses.linearised") if want_lin else None
    lmi_mod = importlib.import_module("omnicert.analyses.lmi") if want_lmi else None
    for i, k in enumerate(factors):
        say(f"report curves: speed factor {k:g} ({i + 1}/{len(factors)})")
        kq = Fraction(k).limit_denominator(10**6)
        try:
            lin_rates.append(finite_or_none(lin_mod.decay_rate(spec, kq)) if lin_mod else None)
        except OmnicertError:
            lin_rates.append(None)
        lmi_rates.append(lmi_mod.local_decay_rate(spec, kq) if lmi_mod else None)
    out["speed_curves"] = {
        "linearised_decay_rate": lin_rates if want_lin else None,
        "lmi_local_decay_rate": lmi_rates if want_lmi else None,
    }
    # python-control's own damp on the frozen-time systems, against the check's numpy values
    # (docs/methods/floquet.md#frozen-time-poles): a report can afford its import.
    out["python_control"] = None
    if lin_mod is not None:
        from numpy.linalg import LinAlgError

        say("report: frozen-time poles cross-checked with python-control")
        try:
            out["python_control"] = lin_mod.python_control_crosscheck(
                spec.robot, spec.gains, spec.trajectory
            )
        except (ImportError, ArithmeticError, ValueError, LinAlgError):
            out["python_control"] = None
    sim = result.analysis("simulation")
    out["simulation"] = _plain(dict(sim.data)) if sim is not None and sim.data else None
    lmi = result.analysis("lmi")
    if lmi is not None and lmi.record.get("lyapunov_matrix") is not None:
        e0 = spec.initial_error()
        out["region"] = _plain(
            {
                "P": lmi.record["lyapunov_matrix"],
                "level": lmi.record.get("region_level"),
                "e23_bound": lmi.record.get("e23_bound"),
                "initial_error": e0,
            }
        )
    else:
        out["region"] = None
    rob = result.analysis("robust")
    if rob is not None and rob.data.get("record") is not None:
        envelope = importlib.import_module("omnicert.analyses.robust.envelope")
        out["robust"] = _plain(envelope.figure_series(spec, dict(rob.data)))
    return out
