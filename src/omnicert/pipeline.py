"""check(spec) → CheckResult: run the analyses, combine them into a verdict.  No I/O.

Analyses run in a fixed order so that the linearised decay rate can set the simulation's horizon
(DESIGN.md, "Simulation metrics": passed in by the pipeline so that siblings stay independent).
Each analysis module is imported only when it is asked for, which keeps cvxpy and python-control
off the start-up path of ``--analyses closed_form``.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from omnicert import __version__
from omnicert.analyses.base import AnalysisResult, Status, finite_or_none, skipped
from omnicert.analyses.closed_form import (
    CORRECTED_KEYS,
    PAPER_KEYS,
    analyse_corrected,
    analyse_paper,
)
from omnicert.errors import OmnicertError
from omnicert.spec import Spec
from omnicert.verdict import Verdict, decide

__all__ = [
    "ANALYSES",
    "REPORT_SPEED_FACTORS",
    "SCHEMA_VERSION",
    "CheckResult",
    "check",
    "figure_data",
    "merge_periodic",
    "versions",
]

#: Version of the JSON output contract (README, "JSON output").
SCHEMA_VERSION = 1

#: Analysis groups of ``--analyses``, in the order they run.
ANALYSES = ("closed_form", "linearised", "lmi", "simulation")

LMI_KEYS = (
    "method",
    "local_decay_rate",
    "decay_rate",
    "speed_margin",
    "speed_margin_capped",
    "region_level",
    "initial_error_inside",
    "certified_peak_wheel_torque",
    "verified",
    "min_pivot",
    "certificate",
)
LINEARISED_KEYS = ("decay_rate", "method")
SIMULATION_KEYS = (
    "converged",
    "final_error",
    "peak_wheel_torque",
    "peak_wheel",
    "peak_time",
    "comparison",
)

_MODULES = {
    "lmi": ("omnicert.analyses.lmi", True, LMI_KEYS),
    "linearised": ("omnicert.analyses.linearised", False, LINEARISED_KEYS),
    "simulation": ("omnicert.analyses.simulation", False, SIMULATION_KEYS),
}

Progress = Callable[[str], None]


def versions() -> dict[str, str]:
    """Versions of omnicert and of the libraries that produce its numbers (no imports)."""
    out = {"omnicert": __version__}
    for dist in ("numpy", "scipy", "cvxpy", "clarabel", "control", "python-flint"):
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


@dataclass(frozen=True, slots=True)
class CheckResult:
    """Everything ``omnicert check`` found for one spec."""

    spec: Spec
    analyses: tuple[AnalysisResult, ...]
    verdict: Verdict
    seconds: float
    versions: Mapping[str, str] = field(default_factory=lambda: MappingProxyType(versions()))

    def analysis(self, name: str) -> AnalysisResult | None:
        """The result of the analysis with JSON key ``name``, if it is there."""
        return next((a for a in self.analyses if a.name == name), None)

    def to_json(self) -> dict[str, Any]:
        """The JSON object of DESIGN.md's output contract (``--format json``)."""
        spec = self.spec
        ref = spec.trajectory
        return {
            "schema_version": SCHEMA_VERSION,
            "omnicert_version": __version__,
            "name": spec.name,
            "input": {"path": spec.source.path, "sha256": spec.source.sha256},
            "verdict": self.verdict.kind.value,
            "exit_code": self.verdict.exit_code,
            "reasons": list(self.verdict.reasons),
            "warnings": list(spec.warnings),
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


def _timed(fn: Callable[[], AnalysisResult]) -> AnalysisResult:
    t0 = time.perf_counter()
    result = fn()
    object.__setattr__(result, "seconds", time.perf_counter() - t0)
    return result


def _failed(name: str, sound: bool, keys: Sequence[str], exc: Exception) -> AnalysisResult:
    """An analysis that raised: recorded as failed with the exception's one-line summary."""
    summary = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
    return AnalysisResult(
        name=name,
        sound=sound,
        status=Status.FAILED,
        reason=f"analysis failed ({summary})",
        margin="failed",
        record={k: None for k in keys},
    )


#: The periodic method runs when the common P's local rate is below this fraction of the
#: linearised truth (or fails, or misses the requirement) on a periodic reference.
PERIODIC_TRIGGER = 0.9


def _periodic_wanted(spec: Spec, common: AnalysisResult, context: Mapping[str, Any]) -> bool:
    """Issue 6: common P first (cheaper); the periodic P(t) when it falls short.

    It runs on periodic references whose common-P certificate fails, misses the requirement, or
    certifies less than :data:`PERIODIC_TRIGGER` of the linearised truth, when no initial state
    and no torque limit are declared; never when the requirement exceeds the truth.
    """
    ref = spec.trajectory
    if ref.period is None or ref.constant_velocity() is not None or common.status is Status.SKIPPED:
        return False
    # It proves no torque bound yet, so with a declared limit it could not change the verdict;
    # with a declared initial state it needs the cascade path (periodic.search_region_rate).
    if spec.limits is not None:
        return False
    if spec.initial_state is not None and not spec.gains.phi_decoupled:
        return False
    truth = context.get("linearised_decay_rate")
    if truth is not None and truth < float(spec.requirements.min_decay_rate):
        return False  # no certificate can beat the true rate: the requirement is out of reach
    if common.status is not Status.CERTIFIED:
        return True
    local = common.record.get("local_decay_rate")
    return truth is not None and local is not None and local < PERIODIC_TRIGGER * truth


def merge_periodic(spec: Spec, common: AnalysisResult, periodic: AnalysisResult) -> AnalysisResult:
    """The ``lmi`` entry with the best sound method that succeeds (DESIGN.md, issue 6).

    Both methods' local rates are reported, with the periodic grid size.  The periodic
    certificate replaces the common one when it certifies what the spec asks (a rate ≥ the
    requirement on a region holding the declared initial error, no torque limit: it proves no
    torque bound) at a better rate than the common one's.
    """
    rec = dict(common.record)
    c_rate = rec.get("local_decay_rate")
    p_rate = periodic.record.get("local_decay_rate")
    rec.update(
        common_local_decay_rate=c_rate,
        periodic_local_decay_rate=p_rate,
        grid_intervals=periodic.record.get("grid_intervals"),
        periodic_stages=periodic.record.get("stages"),
        periodic_seconds=periodic.record.get("seconds"),
        periodic_decay_rate=periodic.record.get("decay_rate"),
    )
    data = dict(common.data)
    data["periodic_certificate"] = periodic.data.get("certificate")
    if p_rate is not None and (c_rate is None or p_rate > c_rate):
        rec["method"] = "periodic"
        rec["local_decay_rate"] = p_rate
    status, reason, margin = common.status, common.reason, common.margin
    if periodic.status is not Status.CERTIFIED or p_rate is None:
        return _lmi_result(rec, data, status, reason, margin, common, periodic)
    # The rate the periodic certificate proves on its region (local without an initial state).
    proved = periodic.record.get("decay_rate") if spec.initial_state is not None else p_rate
    needs = []
    if spec.initial_state is not None and not periodic.record.get("initial_error_inside"):
        needs.append("a region holding the declared initial error")
    if spec.limits is not None:
        needs.append("a certified torque bound")
    if proved is not None and proved < float(spec.requirements.min_decay_rate):
        needs.append(f"a rate ≥ {float(spec.requirements.min_decay_rate):g} 1/s")
    common_rate = rec.get("decay_rate") if common.status is Status.CERTIFIED else None
    if needs or proved is None or (common_rate is not None and proved <= common_rate):
        what = f" but not {', '.join(needs)}" if needs else ""
        reason = (
            f"{common.reason}; the periodic method proves a local rate {p_rate:.4g} 1/s "
            f"(N = {rec['grid_intervals']}){what}"
        )
        margin = f"{common.margin}; periodic local α = {p_rate:.4g}"
        return _lmi_result(rec, data, status, reason, margin, common, periodic)
    rec.update(
        method="periodic",
        decay_rate=proved,
        initial_error_inside=periodic.record.get("initial_error_inside"),
        region_level=periodic.record.get("region_level"),
        e23_bound=periodic.record.get("e23_bound"),
        verified="exact",
        min_pivot=periodic.record.get("min_pivot"),
        lyapunov_matrix=periodic.record.get("lyapunov_matrix"),
    )
    # The speed margin of the best method: each proves the claim on its own range of factors,
    # so the larger one holds.  Without its own margin search (an initial state is declared)
    # the periodic certificate proves exactly the declared speed.
    p_margin = periodic.record.get("speed_margin")
    c_margin = rec.get("speed_margin") if common.status is Status.CERTIFIED else None
    if p_margin is None:
        p_margin = 1.0
    if c_margin is None or p_margin > c_margin:
        rec.update(
            speed_margin=p_margin,
            speed_margin_capped=bool(periodic.record.get("speed_margin_capped")),
            speed_margin_method="periodic",
        )
    tail = f"; the common P certifies {c_rate:.4g} 1/s locally" if c_rate is not None else ""
    return _lmi_result(
        rec, data, Status.CERTIFIED, periodic.reason + tail, periodic.margin, common, periodic
    )


def _lmi_result(
    rec: dict[str, Any],
    data: dict[str, Any],
    status: Status,
    reason: str,
    margin: str,
    common: AnalysisResult,
    periodic: AnalysisResult,
) -> AnalysisResult:
    return AnalysisResult(
        name="lmi",
        sound=True,
        status=status,
        reason=reason,
        margin=margin,
        record=rec,
        data=data,
        seconds=common.seconds + periodic.seconds,
    )


def check(
    spec: Spec,
    analyses: Sequence[str] = ANALYSES,
    *,
    progress: Progress | None = None,
    options: Mapping[str, Any] | None = None,
) -> CheckResult:
    """Run the requested analyses on ``spec`` and decide the verdict.

    Parameters
    ----------
    spec
        A validated spec.
    analyses
        Names from :data:`ANALYSES`; the others are reported as skipped.
    progress
        Called with a short message before each analysis (for a progress display).
    options
        Extra keyword options passed to analyses that accept them (e.g. report curves).
    """
    t0 = time.perf_counter()
    wanted = set(analyses)
    say = progress or (lambda _msg: None)
    results: list[AnalysisResult] = []
    context: dict[str, Any] = dict(options or {})
    for group in ANALYSES:
        if group == "closed_form":
            if group in wanted:
                say("closed-form analyses")
                for fn, name, sound, cf_keys in (
                    (analyse_paper, "closed_form_paper", False, PAPER_KEYS),
                    (analyse_corrected, "closed_form_corrected", True, CORRECTED_KEYS),
                ):
                    try:
                        results.append(_timed(lambda fn=fn: fn(spec)))  # type: ignore[misc]
                    except Exception as exc:
                        results.append(_failed(name, sound, cf_keys, exc))
            else:
                results.append(skipped("closed_form_paper", False, "not requested", PAPER_KEYS))
                results.append(
                    skipped("closed_form_corrected", True, "not requested", CORRECTED_KEYS)
                )
            continue
        module_name, sound, keys = _MODULES[group]
        if group not in wanted:
            results.append(skipped(group, sound, "not requested", keys))
            continue
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            results.append(skipped(group, sound, "not built in this version", keys))
            continue
        say(f"{group} analysis")
        try:
            result = _timed(lambda m=module: m.analyse(spec, context))  # type: ignore[misc]
        except Exception as exc:
            # Whatever one analysis raises (an OmnicertError, or a bug such as a solver's NaN
            # reaching arithmetic) is that analysis's `failed`; the others keep their results.
            result = _failed(group, sound, keys, exc)
        if group == "lmi" and _periodic_wanted(spec, result, context):
            say("periodic LMI analysis")
            periodic = importlib.import_module("omnicert.analyses.periodic")
            try:
                extra = _timed(lambda m=periodic: m.analyse(spec, context))  # type: ignore[misc]
            except Exception as exc:
                extra = _failed("periodic", True, keys, exc)
            result = merge_periodic(spec, result, extra)
        results.append(result)
        if group == "linearised" and result.status is not Status.FAILED:
            context["linearised_decay_rate"] = result.record.get("decay_rate")
    verdict = decide(results, unmet_preconditions(spec))
    return CheckResult(spec, tuple(results), verdict, time.perf_counter() - t0)


def unmet_preconditions(spec: Spec) -> list[str]:
    """What every certificate assumes of the case and this case does not give."""
    jump = spec.trajectory.velocity_jump()
    if jump is None:
        return []
    when, size = jump
    return [
        f"the reference velocity jumps by {size:.4g} (SI) at t = {when:g} s, where the aperiodic "
        "waypoint spline stops: the certificates cover the error dynamics while x2* is "
        "continuous, not the jump of e2 there (end the waypoints at rest to certify)"
    ]


#: Speed factors of the report's curves: 0.1 to 10 on a log grid of 25 points, plus 1.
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

    - ``speed_curves``: on the stated grid of speed factors k, the true linearised decay rate
      and the proved local LMI rate of the declared trajectory run k times faster;
    - ``simulation``: the time series of the simulation (pose, reference, errors, torques of the
      passive law and of the computed-torque comparison), downsampled;
    - ``region``: P, the level c, b and the initial error, to draw projections of Ω.

    Missing analyses give missing entries (the report says "not run").
    """
    from fractions import Fraction

    spec = result.spec
    say = progress or (lambda _m: None)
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
    return out
