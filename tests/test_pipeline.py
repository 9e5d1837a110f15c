"""``omnicert.pipeline.check``: the plans, the ``--analyses`` selection, the verdict it decides.

Two kinds of cases, none of which solves an LMI:

- hand-made analyses: every analysis of the registry is replaced by a function that returns a
  result written here (or raises), so that the order, the skips of the verdict plan, failure
  handling, qualifiers and the verdict follow from the rules of docs/verdicts.md alone;
- real checks of cheap specs: the paper's case with the closed forms only, and the straight
  line of ``support.LINE_YAML`` under the verdict plan (the line's error dynamics are LTI: its
  linearised rate is an exact eigenvalue, 0.366 1/s).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from omnicert.analyses.records import AnalysisResult, Status
from omnicert.analyses.registry import AnalysisEntry, entry
from omnicert.input.load import load_spec
from omnicert.pipeline import ANALYSES, Plan, check
from omnicert.pipeline.verdict import Verdict, VerdictKind, decide
from support import EXAMPLE, LINE_YAML, make_spec

#: The full plan's order, as docs/verdicts.md#analyses lists the analyses.
FULL_ORDER = [
    "closed_form_paper",
    "closed_form_corrected",
    "linearised",
    "lmi",
    "robust",
    "simulation",
]
#: The verdict plan's order (docs/verdicts.md#one-answer-per-input): the refuting Floquet
#: check, the sound analyses from the cheapest (the LMI's quick test before the corrected
#: closed form, its full search after), then what may only refute.
VERDICT_ORDER = [
    "linearised",
    "closed_form_paper",
    "robust",
    "lmi:quick_test",
    "closed_form_corrected",
    "lmi",
    "simulation",
]
SOUND = {"closed_form_corrected", "lmi", "robust"}


def result(name: str, status: Status, **record: Any) -> AnalysisResult:
    typed = entry(name).record_class.from_dict(record)  # the keys given, the others left out
    return AnalysisResult(name, name in SOUND, status, f"{name} is {status.value}", "", typed)


Outcome = Status | BaseException | None | tuple[Status, Mapping[str, Any]]

#: What a hand-made analysis concludes unless a test says otherwise: nothing decides.
DEFAULTS: dict[str, Outcome] = {
    "closed_form_paper": Status.INFORMATIONAL,
    "closed_form_corrected": Status.NOT_CERTIFIED,
    "linearised": Status.CORROBORATES,
    "lmi:quick_test": None,  # inconclusive
    "lmi": Status.NOT_CERTIFIED,
    "robust": Status.NOT_CERTIFIED,
    "simulation": Status.CORROBORATES,
}


@dataclass
class Fakes:
    """What the hand-made analyses conclude (by key: name, or name:function), and their calls."""

    outcomes: dict[str, Outcome] = field(default_factory=dict)
    calls: list[str] = field(default_factory=list)
    contexts: list[Any] = field(default_factory=list)

    def load(self, e: AnalysisEntry, function: str | None) -> Callable[..., Any]:
        key = e.name if function is None else f"{e.name}:{function}"

        def analyse(spec: Any, ctx: Any) -> AnalysisResult | None:
            self.calls.append(key)
            self.contexts.append(ctx)
            outcome = self.outcomes.get(key, DEFAULTS[key])
            if isinstance(outcome, BaseException):
                raise outcome
            if outcome is None:
                return None
            status, record = outcome if isinstance(outcome, tuple) else (outcome, {})
            return result(e.name, status, **record)

        return analyse


def install(mp: pytest.MonkeyPatch, state: Fakes) -> Fakes:
    """Replace every analysis of the registry (and the LMI's quick test) by ``state``'s."""
    mp.setattr(AnalysisEntry, "load", lambda e, function=None: state.load(e, function))
    return state


@pytest.fixture
def fakes(monkeypatch: pytest.MonkeyPatch) -> Fakes:
    return install(monkeypatch, Fakes())


@pytest.fixture(scope="module")
def paper() -> Any:
    return load_spec(EXAMPLE)


def _line(folder: Path, extra: str = "") -> Any:
    path = folder / "line.yaml"
    path.write_text(LINE_YAML + extra)
    return load_spec(path)


@pytest.fixture(scope="module")
def line(tmp_path_factory: pytest.TempPathFactory) -> Any:
    return _line(tmp_path_factory.mktemp("line"))


def statuses(out: Any) -> dict[str, str]:
    return {a.name: a.status.value for a in out.analyses}


def reasons(out: Any) -> dict[str, str]:
    return {a.name: a.reason for a in out.analyses}


# ---- the plans, with hand-made analyses ---------------------------------------------------


def test_the_full_plan_runs_every_analysis_in_the_documented_order(fakes: Fakes, paper: Any):
    out = check(paper, ANALYSES, plan=Plan.FULL)
    assert fakes.calls == FULL_ORDER  # no quick test: the full plan reports every number
    assert [a.name for a in out.analyses] == FULL_ORDER
    assert out.plan is Plan.FULL and out.to_dict()["plan"] == "full"


def test_the_verdict_plan_runs_in_its_documented_order_while_nothing_decides(
    fakes: Fakes, paper: Any
):
    out = check(paper, ANALYSES, plan="verdict")
    assert fakes.calls == VERDICT_ORDER
    # The results are still listed in registry order, one per analysis.
    assert [a.name for a in out.analyses] == FULL_ORDER
    assert out.verdict.kind is VerdictKind.NOT_CERTIFIED and out.exit_code == 3
    assert out.to_dict()["plan"] == "verdict"


def test_a_linearised_refutation_ends_the_verdict_plan(fakes: Fakes, paper: Any):
    fakes.outcomes["linearised"] = Status.REFUTED
    out = check(paper, ANALYSES, plan="verdict")
    assert fakes.calls == ["linearised"]
    assert out.verdict.kind is VerdictKind.REFUTED and out.exit_code == 1
    for name in FULL_ORDER[:2] + FULL_ORDER[3:]:
        assert statuses(out)[name] == "skipped"
        assert reasons(out)[name] == (
            "not needed for the verdict: the linearised check refutes the case"
        )


def test_a_certifying_quick_test_ends_the_sound_and_refuting_analyses(fakes: Fakes, paper: Any):
    fakes.outcomes["lmi:quick_test"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    out = check(paper, ANALYSES, plan="verdict")
    assert fakes.calls == ["linearised", "closed_form_paper", "robust", "lmi:quick_test"]
    assert statuses(out)["lmi"] == "certified"
    for name in ("closed_form_corrected", "simulation"):
        assert statuses(out)[name] == "skipped"
        assert reasons(out)[name] == "not needed for the verdict: lmi certifies the case"
    assert out.verdict.kind is VerdictKind.CERTIFIED and out.exit_code == 0


def test_a_failed_quick_test_is_noted_and_the_full_search_runs_later(fakes: Fakes, paper: Any):
    fakes.outcomes["lmi:quick_test"] = None  # inconclusive
    fakes.outcomes["lmi"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    out = check(paper, ANALYSES, plan="verdict")
    assert fakes.calls == VERDICT_ORDER[:-1]  # the simulation is not needed once lmi certifies
    lmi_ctx = fakes.contexts[fakes.calls.index("lmi")]
    assert "lmi" in lmi_ctx.quick_failed
    assert out.verdict.kind is VerdictKind.CERTIFIED


OUTCOME_SETS = {
    "certified": {"closed_form_corrected": (Status.CERTIFIED, {"decay_rate": 0.1})},
    "refuted by the simulation": {"simulation": Status.REFUTED},
    "nothing decides": {},
    "certified above the truth": {
        "linearised": (Status.CORROBORATES, {"decay_rate": 0.2, "error_estimate": 0.0}),
        "lmi": (Status.CERTIFIED, {"decay_rate": 0.3}),
    },
}
EXPECTED = {
    "certified": (VerdictKind.CERTIFIED, 0),
    "refuted by the simulation": (VerdictKind.REFUTED, 1),
    "nothing decides": (VerdictKind.NOT_CERTIFIED, 3),
    "certified above the truth": (VerdictKind.INTERNAL_ERROR, 4),
}


@pytest.mark.parametrize("case", list(OUTCOME_SETS))
def test_both_plans_reach_the_same_verdict(
    case: str, paper: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    got = {}
    for plan in Plan:
        with monkeypatch.context() as mp:
            install(mp, Fakes(outcomes=dict(OUTCOME_SETS[case])))
            out = check(paper, ANALYSES, plan=plan)
        got[plan] = (out.verdict.kind, out.exit_code)
    assert got == {Plan.FULL: EXPECTED[case], Plan.VERDICT: EXPECTED[case]}


def test_a_refuted_certificate_is_an_internal_error_of_the_full_plan(fakes: Fakes, paper: Any):
    fakes.outcomes["lmi"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    fakes.outcomes["simulation"] = Status.REFUTED
    out = check(paper, ANALYSES)
    assert out.verdict.kind is VerdictKind.INTERNAL_ERROR and out.exit_code == 4
    assert out.verdict.reasons == (
        "internal_contradiction: lmi certifies the case but simulation refutes it "
        "(simulation is refuted); a bug, please report it",
    )


# ---- failures, qualifiers, the plant rule -------------------------------------------------


def test_an_analysis_error_fails_that_analysis_only(fakes: Fakes, paper: Any):
    fakes.outcomes["lmi"] = ValueError("a NaN from the solver")
    fakes.outcomes["closed_form_corrected"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    out = check(paper, ANALYSES)
    lmi = out.analysis("lmi")
    assert lmi is not None and lmi.status is Status.FAILED
    assert "a NaN from the solver" in lmi.reason and lmi.reason.startswith("analysis failed")
    # Its record still has every key of the JSON contract, as nulls.
    assert set(entry("lmi").keys) <= set(lmi.to_dict())
    assert all(lmi.record[k] is None for k in entry("lmi").keys)
    assert fakes.calls == FULL_ORDER  # the others still ran
    assert out.verdict.kind is VerdictKind.CERTIFIED


def test_a_bug_in_an_analysis_is_not_swallowed(fakes: Fakes, paper: Any):
    fakes.outcomes["linearised"] = RuntimeError("a bug")
    with pytest.raises(RuntimeError, match="a bug"):
        check(paper, ANALYSES)


def test_a_weak_certificate_is_certified_with_its_qualifier(fakes: Fakes, paper: Any):
    # docs/verdicts.md#qualifiers: a proved rate below 1e-3 1/s is weak; it informs only.
    fakes.outcomes["lmi"] = (Status.CERTIFIED, {"decay_rate": 2e-4})
    out = check(paper, ANALYSES)
    lmi = out.analysis("lmi")
    assert lmi is not None and lmi.status is Status.CERTIFIED
    assert lmi.record["qualifiers"] == ["weak: rate α = 0.0002 1/s < 0.001 1/s"]
    assert lmi.margin.endswith(" [weak: rate α = 0.0002 1/s < 0.001 1/s]")
    assert out.to_dict()["qualifiers"] == ["lmi: weak: rate α = 0.0002 1/s < 0.001 1/s"]
    assert out.verdict.kind is VerdictKind.CERTIFIED


@pytest.fixture(scope="module")
def payload() -> Any:
    return make_spec(plant={"mass": [Fraction("9.58"), Fraction("14.58")]})


def test_with_a_plant_box_a_nominal_certificate_does_not_certify(fakes: Fakes, payload: Any):
    fakes.outcomes["lmi"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    out = check(payload, ANALYSES)
    assert out.verdict.kind is VerdictKind.NOT_CERTIFIED and out.exit_code == 3
    assert out.verdict.reasons[-1].startswith(
        "plant: the robust analysis does not certify the parameter box (robust is not_certified)"
    )
    fakes.outcomes["robust"] = (Status.CERTIFIED, {})
    assert check(payload, ANALYSES).verdict.kind is VerdictKind.CERTIFIED


def test_with_a_plant_box_the_verdict_plan_goes_on_past_a_nominal_certificate(
    fakes: Fakes, payload: Any
):
    fakes.outcomes["lmi:quick_test"] = (Status.CERTIFIED, {"decay_rate": 0.1})
    out = check(payload, ANALYSES, plan="verdict")
    # Only the robust analysis counts: the simulation still runs, and nothing certifies.
    assert fakes.calls[-1] == "simulation" and "closed_form_corrected" in fakes.calls
    assert out.verdict.kind is VerdictKind.NOT_CERTIFIED


def test_progress_names_each_analysis_before_it_runs(fakes: Fakes, paper: Any):
    said: list[str] = []
    check(paper, "closed_form,lmi", plan="verdict", progress=said.append)
    labels = {e: entry(e).label for e in FULL_ORDER}
    assert said == [
        labels["closed_form_paper"],
        f"{labels['lmi']}: quick test",
        labels["closed_form_corrected"],
        labels["lmi"],
    ]


# ---- the verdict of hand-made results (pipeline.verdict.decide) -----------------------------


def test_the_exit_codes_of_the_verdicts():
    assert {k.value: k.exit_code for k in VerdictKind} == {
        "certified": 0,
        "refuted": 1,
        "not_certified": 3,
        "internal_error": 4,
    }


def test_only_a_sound_analysis_certifies():
    # The paper's printed test is informational; the simulation corroborates only.
    results = [
        result("closed_form_paper", Status.INFORMATIONAL),
        result("simulation", Status.CORROBORATES),
    ]
    assert decide(results) == Verdict(
        VerdictKind.NOT_CERTIFIED, ("no sound analysis ran (see --analyses)",)
    )
    results.append(result("lmi", Status.CERTIFIED, decay_rate=0.1))
    assert decide(results) == Verdict(VerdictKind.CERTIFIED, ("lmi: lmi is certified",))


def test_not_certified_lists_the_sound_analyses_that_did_not_certify():
    results = [
        result("closed_form_corrected", Status.NOT_CERTIFIED),
        result("lmi", Status.FAILED),
        result("robust", Status.SKIPPED),
        result("linearised", Status.CORROBORATES, decay_rate=0.2),
    ]
    assert decide(results) == Verdict(
        VerdictKind.NOT_CERTIFIED,
        ("closed_form_corrected: closed_form_corrected is not_certified", "lmi: lmi is failed"),
    )


def test_a_rate_within_the_tolerance_of_the_truth_is_no_contradiction():
    # docs/verdicts.md#internal-error: 1e-6 relative plus the Floquet error estimate.
    truth, estimate = 0.2, 1e-4
    lin = result("linearised", Status.CORROBORATES, decay_rate=truth, error_estimate=estimate)
    inside = truth * (1 + 1e-6) + estimate * 0.99
    outside = truth * (1 + 1e-6) + estimate * 1.01
    assert decide([lin, result("lmi", Status.CERTIFIED, decay_rate=inside)]).exit_code == 0
    above = decide([lin, result("lmi", Status.CERTIFIED, local_decay_rate=outside)])
    assert above.kind is VerdictKind.INTERNAL_ERROR
    assert "lmi certifies local_decay_rate" in above.reasons[0]


def test_an_unmet_precondition_blocks_every_certificate():
    results = [result("lmi", Status.CERTIFIED, decay_rate=0.1)]
    verdict = decide(results, ["the reference velocity jumps"])
    assert verdict == Verdict(VerdictKind.NOT_CERTIFIED, ("the reference velocity jumps",))


# ---- real checks of cheap specs -----------------------------------------------------------


def test_analyses_selects_groups_and_names_and_skips_the_rest(paper: Any):
    out = check(paper, "closed_form")
    assert statuses(out) == {
        "closed_form_paper": "informational",
        "closed_form_corrected": "certified",
        "linearised": "skipped",
        "lmi": "skipped",
        "robust": "skipped",
        "simulation": "skipped",
    }
    for name in ("linearised", "lmi", "robust", "simulation"):
        assert reasons(out)[name] == "not requested"
        # A skipped analysis keeps every key of its JSON record, as null.
        record = out.to_dict()["analyses"][name]
        assert all(record[k] is None for k in entry(name).keys)
    assert out.verdict.kind is VerdictKind.CERTIFIED and out.exit_code == 0
    # One analysis of a group by its JSON key; a list and a comma-separated string alike.
    one = check(paper, ["closed_form_corrected"])
    assert statuses(one)["closed_form_paper"] == "skipped"
    assert statuses(one)["closed_form_corrected"] == "certified"
    assert statuses(check(paper, "closed_form_paper, closed_form_corrected")) == statuses(out)


def test_an_unknown_analysis_name_lists_the_allowed_ones(paper: Any):
    with pytest.raises(ValueError, match="unknown analysis 'frobnicate'") as exc:
        check(paper, "closed_form,frobnicate")
    for name in ("closed_form", "linearised", "lmi", "robust", "simulation", "closed_form_paper"):
        assert name in str(exc.value)


def test_the_line_under_the_verdict_plan(line: Any, tmp_path: Path):
    # Table 1 gains on a straight line: certified, and a required rate of 1 1/s, above the
    # line's exact eigenvalue rate 0.366 1/s, is refuted by the linearised check alone.
    out = check(line, plan="verdict")
    assert out.verdict.kind is VerdictKind.CERTIFIED and out.exit_code == 0
    lin = out.analysis("linearised")
    assert lin is not None and lin.status is Status.CORROBORATES
    assert lin.record["decay_rate"] == pytest.approx(0.366065, rel=1e-5)
    assert statuses(out)["simulation"] == "skipped"
    assert reasons(out)["simulation"].startswith("not needed for the verdict: ")
    fast = _line(tmp_path, "requirements:\n  min_decay_rate: 1\n")
    refuted = check(fast, plan="verdict")
    assert refuted.verdict.kind is VerdictKind.REFUTED and refuted.exit_code == 1
    assert statuses(refuted)["linearised"] == "refuted"
    assert {statuses(refuted)[n] for n in FULL_ORDER if n != "linearised"} == {"skipped"}


def test_analyses_lmi_alone_still_has_the_linearised_fact(
    line: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The shared fact is computed from the spec on first use, once per check, whether or not
    # the linearised analysis was asked for (docs/verdicts.md#one-answer-per-input).
    import omnicert.analyses.linearised as linearised

    real = linearised.spec_rate
    computed: list[float] = []

    def counted(spec: Any) -> Any:
        out = real(spec)
        computed.append(out.decay_rate)
        return out

    monkeypatch.setattr(linearised, "spec_rate", counted)
    seen: list[float] = []

    def lmi(spec: Any, ctx: Any) -> AnalysisResult:
        seen.extend([ctx.linearised_rate().decay_rate, ctx.linearised_rate().decay_rate])
        return result("lmi", Status.NOT_CERTIFIED)

    real_load = AnalysisEntry.load

    def load(self: AnalysisEntry, function: str | None = None) -> Any:
        return lmi if (self.name, function) == ("lmi", None) else real_load(self, function)

    monkeypatch.setattr(AnalysisEntry, "load", load)
    check(line, "lmi")
    assert len(computed) == 1 and seen == computed * 2
    assert seen[0] == pytest.approx(0.366065, 1e-5)
