"""What ``omnicert tune`` maximises, read off the pipeline's results.

The objectives (docs/howto/tune.md#objectives):

- ``speed_margin``: the certified speed margin at the declared requirements (rate, torque
  limit, region), the larger of the sound analyses' ``speed_margin``
  (``lmi`` and ``closed_form_corrected``) of the full plan;
- ``decay_rate``: the best certified ``decay_rate`` [1/s] at the declared speed over the sound
  analyses that certify the case;
- ``tracking_accuracy``: the certified steady-state position bound ‖(e11, e12)‖ [m] of the
  ``robust`` analysis over the ``plant:`` box (docs/methods/robust.md); a smaller bound is a
  better accuracy, so the search maximises its negative and ``value`` is the bound itself.
  Refused with an input error on a file without ``plant:``.

Scores come from two kinds of call (:class:`Scoring`), both exact proofs:

- the **search score** of a candidate: for ``tracking_accuracy`` the robust analysis' proofs
  without its simulations (:func:`omnicert.analyses.robust.certified_bounds`); else
  ``pipeline.check(spec, ("closed_form", "lmi"), plan="full")`` (no Floquet run, no
  simulation), or, on references where the ``lmi`` entry
  would try the expensive periodic P(t), the common-P part of that entry alone
  (:func:`omnicert.analyses.lmi.analyse`, the same function the pipeline's ``lmi`` runs
  first) with the corrected closed form: a lower bound of the full check's number, because the
  periodic method can only add (docs/methods/periodic.md);
- the **result**: the full ``pipeline.check`` of the tuned file re-loaded from disk.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from omnicert.analyses.records import (
    ANALYSIS_ERRORS,
    AnalysisResult,
    ClosedFormCorrectedRecord,
    LmiRecord,
    Status,
)
from omnicert.core.spec import Spec
from omnicert.docs_ref import docs_ref
from omnicert.errors import InputError

__all__ = [
    "SOUND",
    "Objective",
    "Score",
    "Scoring",
    "choose_scoring",
    "score_of",
    "score_spec",
    "true_rate",
]

#: The sound analyses whose numbers may be an objective (docs/verdicts.md#analyses).
SOUND = ("lmi", "closed_form_corrected")

#: Search score of a candidate that is not certified: below every certified one.
_NOT_CERTIFIED = -1.0
#: The same for ``tracking_accuracy``, whose certified scores are −bound [m]: a bound of 10⁹ m.
_NOT_ACCURATE = -1e9


class Objective(enum.StrEnum):
    """``--maximize``."""

    SPEED_MARGIN = "speed_margin"
    DECAY_RATE = "decay_rate"
    TRACKING_ACCURACY = "tracking_accuracy"

    @property
    def unit(self) -> str:
        """Unit of the objective."""
        return {"speed_margin": "×", "decay_rate": "1/s", "tracking_accuracy": "m"}[self.value]

    @property
    def minimised(self) -> bool:
        """Whether a smaller value is better (the bound of ``tracking_accuracy``)."""
        return self is Objective.TRACKING_ACCURACY


def refuse_unbuilt(objective: Objective, spec: Spec, file: str) -> None:
    """Refuse ``tracking_accuracy`` on a file without ``plant:``: there is no box to bound.

    Raises
    ------
    InputError
        For ``tracking_accuracy`` without a plant box (exit 2).
    """
    if objective is Objective.TRACKING_ACCURACY and spec.plant is None:
        raise InputError(
            file,
            None,
            None,
            "--maximize",
            "tracking_accuracy needs a plant: section: it is the robust analysis' certified "
            f"bound over the box of real robots ({docs_ref('methods/robust.md')})",
            "a plant: section, or speed_margin or decay_rate",
        )


def refuse_uncovered(objective: Objective, spec: Spec, file: str) -> None:
    """Refuse an objective no certified number of this spec carries every requirement of.

    With a ``plant:`` box no nominal analysis reports a speed margin: a margin must hold for
    every robot of the box (docs/verdicts.md#speed-margin), which only the robust analysis
    covers, and it has no speed search.

    Raises
    ------
    InputError
        For ``speed_margin`` on a spec with a ``plant:`` box (exit 2).
    """
    if objective is Objective.SPEED_MARGIN and spec.plant is not None:
        raise InputError(
            file,
            None,
            None,
            "--maximize",
            "speed_margin: the file declares a plant: box, and no certified speed margin "
            "covers every robot of the box",
            "decay_rate",
        )


class Scoring(enum.StrEnum):
    """Which exact call scores a search step (the module docstring)."""

    PIPELINE = "pipeline"  # check(spec, ("closed_form", "lmi"), plan="full")
    COMMON = "common"  # the lmi entry's common P alone, and the corrected closed form
    ROBUST = "robust"  # the robust analysis' proofs (tracking_accuracy)
    FULL = "full"  # the full check (the result)


def choose_scoring(spec: Spec, objective: Objective = Objective.SPEED_MARGIN) -> Scoring:
    """The search scoring of a case: common P where the periodic P(t) would run.

    The ``lmi`` entry may try the periodic P(t) on periodic references whose velocity is not
    constant when no torque limit is declared (:func:`omnicert.analyses.lyapunov.periodic_wanted`).
    Where the planar velocity also leaves a circle at a constant yaw rate (a lemniscate with
    tangent heading) the common P falls well short of the Floquet rate, the periodic search
    runs and costs minutes per candidate: search steps score the common P there.  On circles
    the common P's velocity set is exact (docs/methods/common-lmi.md) and the pipeline scores.
    ``tracking_accuracy`` is scored by the robust proofs alone.
    """
    if objective is Objective.TRACKING_ACCURACY:
        return Scoring.ROBUST
    ref = spec.trajectory
    periodic_possible = (
        ref.period is not None and ref.constant_velocity() is None and spec.limits is None
    )
    if periodic_possible and ref.planar_velocity_circle() is None:
        return Scoring.COMMON
    return Scoring.PIPELINE


@dataclass(frozen=True, slots=True)
class Score:
    """The objective of one candidate.

    Attributes
    ----------
    value
        The certified objective [× or 1/s], or None when nothing certifies it.
    certified
        Whether a sound analysis certifies the case at its declared requirements.
    score
        What the search maximises: ``value`` when certified, else a number below every
        certified value (the speed margin below 1 still ranks slower-only candidates).
    source
        The analysis the value comes from.
    """

    value: float | None
    certified: bool
    score: float
    source: str | None


def _accuracy(bound: float | None, certified: bool) -> Score:
    """The ``tracking_accuracy`` score of a certified position bound [m] (module docstring)."""
    if bound is None or not certified:
        return Score(None, False, _NOT_ACCURATE, "robust")
    return Score(bound, True, -bound, "robust")


def score_of(objective: Objective, analyses: Mapping[str, AnalysisResult]) -> Score:
    """The objective of a set of analysis results (each a pipeline ``AnalysisResult``)."""
    if objective is Objective.TRACKING_ACCURACY:
        from omnicert.analyses.robust import RobustRecord

        r = analyses.get("robust")
        if r is None or r.status is not Status.CERTIFIED or not isinstance(r.record, RobustRecord):
            return _accuracy(None, False)
        return _accuracy(r.record.position_bound, True)
    best: tuple[float, str] | None = None
    certified = any(analyses[n].status is Status.CERTIFIED for n in SOUND if n in analyses)
    for name in SOUND:
        r = analyses.get(name)
        if r is None or r.status is Status.SKIPPED:
            continue
        rec = r.record
        if not isinstance(rec, LmiRecord | ClosedFormCorrectedRecord):
            continue
        if objective is Objective.SPEED_MARGIN:
            v = rec.speed_margin
        else:
            v = rec.decay_rate if r.status is Status.CERTIFIED else None
        if v is not None and (best is None or float(v) > best[0]):
            best = (float(v), name)
    if best is None:
        return Score(None, certified, _NOT_CERTIFIED * 2, None)
    value, source = best
    if objective is Objective.SPEED_MARGIN:
        # k < 1 is certified only at a slower speed: ranked, but not a certified result.
        ok = certified and value >= 1.0
        return Score(value if ok else None, ok, value if ok else value - 1.0, source)
    return Score(value if certified else None, certified, value if certified else -1.0, source)


def _common_analyses(spec: Spec) -> dict[str, AnalysisResult]:
    from omnicert.analyses import closed_form, lmi
    from omnicert.analyses.context import Context, Plan
    from omnicert.analyses.records import failed_result

    out: dict[str, AnalysisResult] = {}
    for name, fn, record in (
        ("lmi", lmi.analyse, LmiRecord),
        ("closed_form_corrected", closed_form.analyse_corrected, ClosedFormCorrectedRecord),
    ):
        try:
            out[name] = fn(spec, Context(plan=Plan.FULL))
        except ANALYSIS_ERRORS as exc:
            out[name] = failed_result(name, True, exc, record)
    return out


def score_spec(spec: Spec, objective: Objective, scoring: Scoring) -> tuple[Score, Any]:
    """Score ``spec`` by ``scoring``: its :class:`Score`, and the pipeline's result.

    The result is a ``CheckResult``, or the analyses of the common-P scoring by name.
    """
    if scoring is Scoring.COMMON:
        analyses = _common_analyses(spec)
        return score_of(objective, analyses), analyses
    if scoring is Scoring.ROBUST:
        from omnicert.analyses.robust import certified_bounds

        try:
            facts = certified_bounds(spec)
        except ANALYSIS_ERRORS:
            facts = None
        bound = None if facts is None else float(facts.position_error)
        return _accuracy(bound, facts is not None), facts
    from omnicert.pipeline import ANALYSES, Plan, check

    if scoring is Scoring.PIPELINE:
        result = check(spec, ("closed_form", "lmi"), plan=Plan.FULL)
    else:
        result = check(spec, ANALYSES, plan=Plan.FULL)
    by_name = {a.name: a for a in result.analyses}
    score = score_of(objective, by_name)
    if scoring is Scoring.FULL and result.verdict.kind.value != "certified":
        floor = _NOT_ACCURATE if objective.minimised else _NOT_CERTIFIED
        score = Score(None, False, min(score.score, floor), score.source)
    return score, result


def true_rate(spec: Spec) -> float:
    """The true linearised (Floquet or eigenvalue) decay rate [1/s]: the upper bound's objective.

    Not a certificate: used only to measure how much of the best true rate the certified
    search reaches (docs/howto/tune.md#upper-bound).
    """
    from omnicert.analyses.linearised import spec_rate

    return float(spec_rate(spec).decay_rate)
