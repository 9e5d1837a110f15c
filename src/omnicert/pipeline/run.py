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

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from types import MappingProxyType
from typing import Any

from omnicert.analyses.context import Context, Plan
from omnicert.analyses.records import (
    ANALYSIS_ERRORS,
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LmiRecord,
    Record,
    Status,
    failed_result,
    skipped,
)
from omnicert.analyses.registry import GROUPS, REGISTRY, AnalysisEntry, entry, resolve_names
from omnicert.core.spec import Spec, unmet_preconditions
from omnicert.pipeline.result import CheckResult
from omnicert.pipeline.verdict import decide
from omnicert.proofs.strength import qualifiers

__all__ = ["ANALYSES", "Progress", "check"]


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
        return skipped(e.name, e.sound, "not built in this version", e.record_class)
    try:
        result: AnalysisResult | None = fn(spec, ctx)
    except ANALYSIS_ERRORS as exc:
        result = failed_result(e.name, e.sound, exc, e.record_class)
    if result is None:  # a quick test that proved nothing
        return skipped(e.name, e.sound, "quick test inconclusive", e.record_class)
    if e.sound and result.status is Status.CERTIFIED:
        # How strong the proof is: informs, never changes the status (docs/verdicts.md#qualifiers).
        weak = _weak(result.record)
        result = replace(
            result,
            margin=result.margin + "".join(f" [{q}]" for q in weak),
            record=replace(result.record, qualifiers=weak),
        )
    # Wall time is measured and reported, never used to decide anything.
    object.__setattr__(result, "seconds", time.perf_counter() - t0)
    return result


def _weak(record: Record) -> tuple[str, ...]:
    """The ``weak: …`` qualifiers of a certified record (docs/verdicts.md#qualifiers)."""
    if isinstance(record, LmiRecord):
        return qualifiers(
            decay_rate=record.decay_rate,
            proved_rate=record.proved_rate,
            e23_bound=record.e23_bound,
            region_e1_radius=record.region_e1_radius,
        )
    if isinstance(record, ClosedFormCorrectedRecord):
        return qualifiers(decay_rate=record.decay_rate)
    return qualifiers()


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
            done[e.name] = skipped(e.name, e.sound, "not requested", e.record_class)
            continue
        why = _verdict_skip(spec, done, e) if plan is Plan.VERDICT else None
        if why is not None:
            done[e.name] = skipped(e.name, e.sound, why, e.record_class)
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
