"""``omnicert tune``: search, then prove, write and re-check the result (docs/howto/tune.md).

1. The input is validated as ``check`` validates it; its robot, trajectory, limits and
   requirements are the constraints, its gains the start point.
2. The search (:mod:`omnicert.tune.search`) scores candidates with an exact but cheaper call
   (:class:`~omnicert.tune.objective.Scoring`); ``tune.json`` is rewritten after every
   evaluation, so ``--resume`` (and Ctrl-C) lose nothing.
3. The best candidates, best first, are written as ``gains.yaml``, re-loaded from disk and
   checked from scratch by the full pipeline.  The first one that the full check certifies,
   with an objective above the start's, is the result; its claimed objective *is* that
   check's number.  A candidate the full check rejects is never the result.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

from omnicert._version import __version__
from omnicert.api import write_certificate
from omnicert.errors import InputError
from omnicert.files import write_atomic
from omnicert.tune.objective import (
    Objective,
    Score,
    Scoring,
    choose_scoring,
    refuse_unbuilt,
    refuse_uncovered,
)
from omnicert.tune.search import Evaluation, Method, SearchOutcome, candidate_key, run_search
from omnicert.tune.space import GAIN_NAMES, GainSpace, Structure, read_bounds

__all__ = ["FILES", "TuneOptions", "TuneOutcome", "tune"]

#: The files of the output folder.
FILES = {
    "gains": "gains.yaml",
    "certificate": "certificate.json",
    "report": "report.html",
    "plot": "convergence.svg",
    "journal": "tune.json",
}
#: How many of the best search candidates the full check may try, best first.
FINAL_TRIES = 3
TUNE_SCHEMA_VERSION = 1


@dataclass(frozen=True, slots=True)
class TuneOptions:
    """What ``omnicert tune`` was asked (the command line's options)."""

    file: str
    output: str
    objective: Objective = Objective.SPEED_MARGIN
    structure: Structure = Structure.DIAGONAL
    bounds: str | None = None
    budget: int = 60
    seed: int = 0
    resume: bool = False
    method: Method = Method.CMA
    scoring: Scoring | None = None
    progress: bool = True


@dataclass(frozen=True, slots=True)
class TuneOutcome:
    """What ``omnicert tune`` found.

    Attributes
    ----------
    exit_code
        0 tuned gains certified above the start; 3 no certified improvement; 130 interrupted
        (the best proved point so far was still written).
    message
        One line for the terminal.
    start_value, claimed
        The start's and the tuned file's objective from the full check, or None.
    evaluations
        Search evaluations spent (pipeline calls).
    """

    exit_code: int
    message: str
    start_value: float | None
    claimed: float | None
    evaluations: int
    history: tuple[Evaluation, ...]


def _decimal(q: Fraction) -> str:
    from omnicert.tune.space import decimal_text

    d = Decimal(q.numerator) / Decimal(q.denominator)
    if Fraction(d) != q:
        raise InputError("gains", None, None, "", f"{q} has no exact decimal", "decimal gains")
    return decimal_text(d)


def _gains_text_of(spec: Any) -> dict[str, list[list[str]]]:
    return {n: [[_decimal(v) for v in row] for row in getattr(spec.gains, n)] for n in GAIN_NAMES}


def _gains_data(gains: Mapping[str, list[list[str]]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for n in GAIN_NAMES:
        m = [[Fraction(v) for v in row] for row in gains[n]]
        diagonal = all(m[i][j] == 0 for i in range(3) for j in range(3) if i != j)
        out[n] = [m[i][i] for i in range(3)] if diagonal else m
    return out


def _settings(o: TuneOptions, sha: str, scoring: Scoring, bounds: Any) -> dict[str, Any]:
    return {
        "input_sha256": sha,
        "objective": o.objective.value,
        "structure": o.structure.value,
        "method": o.method.value,
        "seed": o.seed,
        "scoring": scoring.value,
        "bounds": {k: [[str(a), str(b)] for a, b in v] for k, v in bounds.items()},
    }


def _known(o: TuneOptions, journal: Path, settings: dict[str, Any]) -> dict[Any, Evaluation]:
    if not o.resume:
        if journal.exists():
            raise InputError(
                str(journal), None, None, "", "already exists", "--resume, or another folder"
            )
        return {}
    if not journal.exists():
        raise InputError(str(journal), None, None, "", "no such file to resume", "a tune folder")
    doc = json.loads(journal.read_text("utf-8"))
    for key, value in settings.items():
        if doc.get("settings", {}).get(key) != value:
            raise InputError(
                str(journal),
                None,
                None,
                f"settings.{key}",
                "differs from this run",
                "the same input file and options as the run it continues",
            )
    return {candidate_key(e.gains): e for e in map(Evaluation.from_dict, doc["history"])}


@contextmanager
def _progress(enabled: bool, budget: int, objective: Objective) -> Iterator[Any]:
    if not enabled or not sys.stderr.isatty():
        yield lambda _e, _b: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    with Progress(
        TextColumn("[bold]tune"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("best certified {task.fields[best]}"),
        console=Console(file=sys.stderr),
    ) as bar:
        task = bar.add_task("tune", total=budget, best="none")

        def update(ev: Evaluation, best: float | None) -> None:
            text = "none" if best is None else f"{objective.value} {best:.5g} {objective.unit}"
            bar.update(task, completed=ev.index + 1, best=text)

        yield update


def tune(options: TuneOptions) -> TuneOutcome:
    """Run ``omnicert tune`` (the module docstring).

    Raises
    ------
    InputError
        For a bad input file, bounds file, budget or output folder (exit 2).
    """
    from omnicert.input.load import load_spec, read_document, spec_from_data

    t0 = time.perf_counter()
    o = options
    if o.budget < 1:
        raise InputError(
            "--budget", None, None, "", f"{o.budget} evaluations", "a whole number ≥ 1"
        )
    spec = load_spec(o.file)
    refuse_unbuilt(o.objective, spec, o.file)
    refuse_uncovered(o.objective, spec, o.file)
    data, _positions, file, raw = read_document(o.file)
    original = raw.decode("utf-8-sig")
    sha = hashlib.sha256(raw).hexdigest()
    base_dir = Path(o.file).parent
    bounds = read_bounds(o.bounds)
    space = GainSpace(o.structure, bounds)
    scoring = o.scoring or choose_scoring(spec, o.objective)
    out = Path(o.output)
    out.mkdir(parents=True, exist_ok=True)
    journal = out / FILES["journal"]
    settings = _settings(o, sha, scoring, bounds)
    known = _known(o, journal, settings)
    start_gains = _gains_text_of(spec)
    x0 = space.from_gains(start_gains)

    def candidate_spec(gains: Mapping[str, list[list[str]]]) -> Any:
        d = dict(data)
        d["gains"] = _gains_data(gains)
        return spec_from_data(d, file=file, sha256=sha, base_dir=base_dir)

    def score(gains: Any) -> tuple[float, float | None, bool, str | None, float]:
        from omnicert.tune.objective import score_spec
        from omnicert.tune.search import gains_text

        t = time.perf_counter()
        s, _result = score_spec(candidate_spec(gains_text(gains)), o.objective, scoring)
        return s.score, s.value, s.certified, s.source, time.perf_counter() - t

    history: list[Evaluation] = []

    def save(extra: Mapping[str, Any] | None = None) -> None:
        doc = {
            "schema_version": TUNE_SCHEMA_VERSION,
            "omnicert_version": __version__,
            "input": {"path": file, "sha256": sha},
            "settings": settings,
            "budget": o.budget,
            "history": [e.to_dict() for e in history],
            **(extra or {}),
        }
        write_atomic(journal, json.dumps(doc, indent=1, allow_nan=False) + "\n")

    best_value: list[float | None] = [None]
    with _progress(o.progress, o.budget, o.objective) as bar:

        def on_eval(ev: Evaluation, _replayed: bool) -> None:
            history.append(ev)
            value = ev.value or 0.0
            best = best_value[0]
            better = best is None or (value < best if o.objective.minimised else value > best)
            if ev.certified and ev.value is not None and better:
                best_value[0] = ev.value
            save({"state": "searching"})
            bar(ev, best_value[0])

        outcome = run_search(o.method, space, x0, o.budget, o.seed, score, known, on_eval)
    return _finish(o, outcome, spec, start_gains, original, out, scoring, save, t0)


def _objective_of(result: Any, objective: Objective) -> Score:
    from omnicert.tune.objective import _NOT_ACCURATE, _NOT_CERTIFIED, score_of

    s = score_of(objective, {a.name: a for a in result.analyses})
    if result.verdict.kind.value != "certified":
        floor = _NOT_ACCURATE if objective.minimised else _NOT_CERTIFIED
        return Score(None, False, min(s.score, floor), s.source)
    return s


def _finish(
    o: TuneOptions,
    outcome: SearchOutcome,
    spec: Any,
    start_gains: dict[str, list[list[str]]],
    original: str,
    out: Path,
    scoring: Scoring,
    save: Callable[[Mapping[str, Any] | None], None],
    t0: float,
) -> TuneOutcome:
    """Steps 3 of the module docstring: full checks from disk, then the files."""
    from omnicert.input.load import load_spec
    from omnicert.pipeline import ANALYSES, Plan, check
    from omnicert.tune.output import convergence_svg, render_html, summary, tuned_yaml

    start_result = check(spec, ANALYSES, plan=Plan.FULL)
    start_score = _objective_of(start_result, o.objective)
    target = out / FILES["gains"]
    rejected: list[dict[str, Any]] = []
    accepted: tuple[Evaluation, Any, Score] | None = None
    for cand in outcome.ranked()[:FINAL_TRIES]:
        # The pipeline scoring is the full check's number for the sound analyses: a candidate
        # at or below the start cannot beat it.  The common-P scoring is only a lower bound
        # (the periodic P(t) can only add), so its candidates are all tried.
        lower_bound_only = scoring is Scoring.COMMON
        # Scores are maximised (the bound of tracking_accuracy enters as its negative).
        at_or_below = start_score.value is not None and cand.score <= start_score.score
        if at_or_below and not lower_bound_only:
            break  # ranked: no later candidate can beat the start either
        write_atomic(target, tuned_yaml(original, cand.gains))
        reloaded = load_spec(target)
        if _gains_text_of(reloaded) != cand.gains:
            raise AssertionError(f"{target} does not hold the gains that were scored")
        result = check(reloaded, ANALYSES, plan=Plan.FULL)
        full = _objective_of(result, o.objective)
        better = start_score.value is None or (
            full.value is not None and full.score > start_score.score
        )
        if full.certified and full.value is not None and better:
            accepted = (cand, result, full)
            break
        rejected.append(
            {"index": cand.index, "verdict": result.verdict.kind.value, "value": full.value}
        )
        target.unlink()
    base = {
        "state": "interrupted" if outcome.interrupted else "done",
        "evaluations": len(outcome.history),
        "start": {"gains": start_gains, "objective": start_score.value, **summary(start_result)},
        "rejected": rejected,
    }
    n = len(outcome.history)
    if accepted is None:
        save({**base, "tuned": None, "seconds": round(time.perf_counter() - t0, 3)})
        return TuneOutcome(
            130 if outcome.interrupted else 3,
            f"no certified improvement over the start after {n} evaluations",
            start_score.value,
            None,
            n,
            outcome.history,
        )
    cand, result, full = accepted
    document = result.to_dict()
    cert_path = str(out / FILES["certificate"])
    made = write_certificate(result, cert_path)
    if made.analysis is not None:
        document["analyses"][made.analysis]["certificate"] = cert_path
    has_cert = Path(cert_path).exists()
    tuned_summary = summary(result)
    svg = convergence_svg(
        outcome.history, o.objective.value, full.value, minimise=o.objective.minimised
    )
    write_atomic(out / FILES["plot"], svg)
    context = {
        "name": spec.name,
        "objective": o.objective.value,
        "unit": o.objective.unit,
        "structure": o.structure.value,
        "method": o.method.value,
        "seed": o.seed,
        "evaluations": n,
        "scoring": scoring.value,
        "start_path": o.file,
        "certificate": FILES["certificate"] if has_cert else None,
    }
    html = render_html(context, summary(start_result), tuned_summary, start_gains, cand.gains, svg)
    write_atomic(out / FILES["report"], html)
    save(
        {
            **base,
            "tuned": {
                "file": FILES["gains"],
                "gains": cand.gains,
                "search_index": cand.index,
                "search_value": cand.value,
                "claimed_objective": full.value,
                "objective_source": full.source,
                "certificate": FILES["certificate"] if has_cert else None,
                **tuned_summary,
            },
            "seconds": round(time.perf_counter() - t0, 3),
        }
    )
    start_text = "none" if start_score.value is None else f"{start_score.value:.5g}"
    return TuneOutcome(
        130 if outcome.interrupted else 0,
        f"{o.objective.value}: {start_text} → {full.value:.5g} {o.objective.unit} "
        f"(certified by the full check of {target}, {n} evaluations)",
        start_score.value,
        full.value,
        n,
        outcome.history,
    )
