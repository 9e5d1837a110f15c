"""The searches of ``omnicert tune``: CMA-ES over log-gains, and the random-search baseline.

Both spend a budget counted in evaluations (pipeline calls), never in seconds, and both are
functions of the seed: the same seed, budget and case give the same candidates and the same
result on any machine (docs/howto/tune.md#method).  A candidate is identified by its rounded
decimal gains (:meth:`~omnicert.tune.space.GainSpace.to_gains`); a candidate met again is read
from the history instead of being scored again, so a run resumed from ``tune.json`` replays the
interrupted run exactly and then goes on.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

from omnicert.tune.space import GAIN_NAMES, GainSpace, decimal_text

__all__ = ["Evaluation", "Method", "SearchOutcome", "candidate_key", "run_search"]

#: Initial step of CMA-ES in log-gain units: one standard deviation is a factor e^0.5 ≈ 1.65.
SIGMA0 = 0.5
#: A search stops after this many proposals per unit of budget even if it keeps meeting
#: candidates it already scored (a converged CMA-ES rounds to the same decimals).
_PROPOSALS_PER_EVALUATION = 20

Gains = dict[str, list[list[Decimal]]]
Key = tuple[str, ...]


class Method(enum.StrEnum):
    """Search method."""

    CMA = "cma"
    RANDOM = "random"


@dataclass(frozen=True, slots=True)
class Evaluation:
    """One scored candidate.

    Attributes
    ----------
    index
        0-based evaluation count when it was scored (the start point is 0).
    gains
        The candidate's gains as exact decimal text (3x3 per gain).
    score
        What the search maximises (:class:`~omnicert.tune.objective.Score`).
    value
        The certified objective, or None.
    certified
        Whether the search scoring certified it.
    source
        The analysis the value came from.
    seconds
        Wall time of the scoring [s]: reported, never used to decide.
    """

    index: int
    gains: dict[str, list[list[str]]]
    score: float
    value: float | None
    certified: bool
    source: str | None
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The entry of ``tune.json``'s history."""
        return {
            "index": self.index,
            "gains": self.gains,
            "score": self.score,
            "value": self.value,
            "certified": self.certified,
            "source": self.source,
            "seconds": round(self.seconds, 3),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Evaluation:
        """Inverse of :meth:`to_dict`."""
        return cls(
            int(d["index"]),
            {k: [[str(v) for v in row] for row in d["gains"][k]] for k in GAIN_NAMES},
            float(d["score"]),
            None if d["value"] is None else float(d["value"]),
            bool(d["certified"]),
            d.get("source"),
            float(d.get("seconds", 0.0)),
        )


def gains_text(gains: Gains) -> dict[str, list[list[str]]]:
    """Decimal text of rounded gains."""
    return {k: [[decimal_text(v) for v in row] for row in gains[k]] for k in GAIN_NAMES}


def candidate_key(gains: Mapping[str, list[list[str]]]) -> Key:
    """The identity of a candidate: its gains' decimal text, in a fixed order."""
    return tuple(v for k in GAIN_NAMES for row in gains[k] for v in row)


@dataclass(frozen=True, slots=True)
class SearchOutcome:
    """The history of a search (every distinct candidate scored) and whether it was cut short."""

    history: tuple[Evaluation, ...]
    interrupted: bool

    def best(self) -> Evaluation | None:
        """The best certified candidate (the earliest among equals), or None."""
        ok = [e for e in self.history if e.certified and e.value is not None]
        return max(ok, key=lambda e: (e.score, -e.index)) if ok else None

    def ranked(self) -> list[Evaluation]:
        """Certified candidates, best first."""
        ok = [e for e in self.history if e.certified and e.value is not None]
        return sorted(ok, key=lambda e: (-e.score, e.index))


Scorer = Callable[[Gains], tuple[float, float | None, bool, str | None, float]]


class _Budget(Exception):
    """The evaluation budget is spent."""


class _Run:
    def __init__(
        self,
        score: Scorer,
        budget: int,
        known: Mapping[Key, Evaluation],
        on_eval: Callable[[Evaluation, bool], None],
    ) -> None:
        self.score, self.budget, self.on_eval = score, budget, on_eval
        self.known = dict(known)
        self.history: list[Evaluation] = []
        self.seen: set[Key] = set()
        self.proposals = 0

    def __call__(self, gains: Gains) -> float:
        self.proposals += 1
        if self.proposals > _PROPOSALS_PER_EVALUATION * self.budget:
            raise _Budget
        text = gains_text(gains)
        key = candidate_key(text)
        if key in self.seen:
            return next(e.score for e in self.history if candidate_key(e.gains) == key)
        if len(self.history) >= self.budget:
            raise _Budget
        replay = self.known.get(key)
        if replay is not None:
            ev = Evaluation(
                len(self.history),
                text,
                replay.score,
                replay.value,
                replay.certified,
                replay.source,
                replay.seconds,
            )
        else:
            s, v, ok, src, sec = _keep_numpy_state(self.score, gains)
            ev = Evaluation(len(self.history), text, s, v, ok, src, sec)
        self.history.append(ev)
        self.seen.add(key)
        self.on_eval(ev, replay is not None)
        return ev.score


def _keep_numpy_state(score: Scorer, gains: Gains) -> Any:
    """Score with numpy's global random state restored afterwards.

    CMA-ES draws from it; a pipeline call that also drew would make a resumed run (which
    replays scores from the history without calling the pipeline) take other steps.
    """
    import numpy as np

    state = np.random.get_state()
    try:
        return score(gains)
    finally:
        np.random.set_state(state)


def run_search(
    method: Method,
    space: GainSpace,
    x0: list[float],
    budget: int,
    seed: int,
    score: Scorer,
    known: Mapping[Key, Evaluation] | None = None,
    on_eval: Callable[[Evaluation, bool], None] | None = None,
) -> SearchOutcome:
    """Run ``method`` for ``budget`` evaluations from the start point ``x0``.

    The start point is always evaluation 0.  ``known`` holds scores of an earlier run
    (``--resume``): met again, they are replayed, not recomputed.  Ctrl-C ends the search;
    the outcome then holds every candidate scored so far.
    """
    run = _Run(score, budget, known or {}, on_eval or (lambda _e, _r: None))
    interrupted = False
    try:
        run(space.to_gains(x0))
        if method is Method.CMA:
            _cma(space, x0, seed, run)
        else:
            _random(space, seed, run)
    except _Budget:
        pass
    except KeyboardInterrupt:
        interrupted = True
    return SearchOutcome(tuple(run.history), interrupted)


def _cma(space: GainSpace, x0: list[float], seed: int, run: _Run) -> None:
    """CMA-ES (package ``cma``) maximising the score over x within the box.

    The population is cma's default 4 + ⌊3 ln n⌋ (10 for diagonal gains, 12 for symmetric),
    independent of the budget, so that a longer budget continues the same run.
    """
    import cma
    import numpy as np

    lo, hi = space.box()
    popsize = 4 + int(3 * math.log(space.dimension))
    # cma seeds numpy's global generator with this; seed 0 would mean "from the clock".
    np.random.seed(seed + 1)
    es = cma.CMAEvolutionStrategy(
        x0,
        SIGMA0,
        {"seed": seed + 1, "popsize": popsize, "bounds": [lo, hi], "verbose": -9},
    )
    while True:
        xs = es.ask()
        fs = [-run(space.to_gains(list(x))) for x in xs]
        es.tell(xs, fs)


def _random(space: GainSpace, seed: int, run: _Run) -> None:
    """Uniform random search in the box of x (log-uniform gains): the baseline."""
    import numpy as np

    rng = np.random.default_rng(seed)
    lo, hi = space.box()
    while True:
        run(space.to_gains(list(rng.uniform(lo, hi))))
