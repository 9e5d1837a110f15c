"""Random cases against the rules a sound verdict must keep (a wrong "certified" is the worst bug).

Draws random robots, gains (diagonal, anisotropic, full symmetric), references (circles at
either heading, lines, lemniscates), initial states, torque limits and requirements, runs the
full ``check`` of each and asserts what no sound certificate can violate, from facts the
certificate does not produce (docs/verdicts.md, docs/methods/floquet.md):

1. a certified common-P or periodic local rate is not above the true linearised (Floquet)
   rate, beyond its stated error (Floquet–Lyapunov: no quadratic V decays faster than the
   slowest mode); the corrected closed form's rate likewise;
2. a case certified overall is not refuted: neither the linearised check nor the simulation
   says ``refutes``, and the verdict is not ``refuted``;
3. no internal error (exit code 4) and no exception;
4. a sound analysis' speed margin K holds (docs/verdicts.md#speed-margin): its claim, with
   every declared requirement, holds for every speed factor k in [1, K] (K > 1), or in (0, K]
   when it fails at the declared speed (K < 1).  At a few factors k drawn from the case's seed
   (k = 1 + u·(K − 1) for u = 1, 0.5 and uniform draws; k = u·K below 1) the case is rebuilt
   with its trajectory run k times faster (``angular_rate`` or ``velocity`` times k in the
   document, not :meth:`Reference.scaled`), and

   - ``floquet``: the true linearised rate at k (the ``linearised`` analysis) is not below
     ``requirements.min_decay_rate``, nor ≤ 0, beyond its error;
   - ``feedforward``: the open-loop torque τ* = B⁻¹(φ*)[D q̈* + C(q̇*)q̇*], sampled at 4096
     points over one period of the scaled reference (:func:`feedforward_peak`, independent of
     omnicert.proofs.torque_bound), is within ``limits.wheel_torque``: every certified torque
     bound is at least the feed-forward, the torque on the reference itself;
   - ``simulation``: the nonlinear simulation from the declared initial state at k (the
     ``simulation`` analysis) does not refute (a torque above the limit, a blow-up, a failed
     integration).

Any violation is written to ``--out`` as a gains file (JSON, which is YAML 1.2), to replay with
``omnicert check``, and its reasons beside it (``.txt``); a speed-margin violation also writes
the case at the first failing factor (``-k<factor>.yaml``).  The exit code is 1 when a
violation was found.  Each case runs the whole check (periodic 6-D cases take up to about 30 s)
and, per margin, ``--margin-samples`` linearised checks and simulations, so a run of the
default 40 cases takes several minutes on 2 cores; the draw depends on ``--seed`` alone, and
the speed factors on the seed and the case.

``--torque-limits`` makes every drawn case declare ``limits.wheel_torque`` between 1.3 and 4
times its feed-forward peak at the declared speed (a line, whose feed-forward is 0, keeps its
drawn limit or draws one in [2, 60] N m), from a generator of its own: the other draws are
those of the same seed without the flag.  ``--gains FILE ...`` runs the same rules on given
gains files instead of random draws.

Usage::

    python tools/fuzz_soundness.py [--cases N] [--seed S] [--out DIR] [--torque-limits]
                                   [--margin-samples N] [--gains FILE ...]
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import random
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from omnicert.core.spec import Spec

#: Slack on rate comparisons [1/s]: the dyadic rounding of certified rates is far below it.
RATE_SLACK = 1e-9
#: Relative slack on torque comparisons: the sampled feed-forward is a float evaluation.
TORQUE_RTOL = 1e-9
#: Points of the feed-forward sampler over one period.
FEEDFORWARD_POINTS = 4096
#: Window of the feed-forward sampler for a reference that never stops nor repeats [s].
APERIODIC_WINDOW = 10.0
#: The sound analyses that report a speed margin (docs/verdicts.md#speed-margin).
MARGIN_ANALYSES = ("lmi", "closed_form_corrected")
#: The three checks at a speed factor.
FACTOR_CHECKS = ("floquet", "feedforward", "simulation")
#: Smallest u of the uniform draws below 1 (k = u·K): a nearly still reference has a very
#: long period; the claim covers (0, K], so a draw from [0.05, 1] is a sample of it.
BELOW_MIN_U = 0.05
#: Ratio of a ``--torque-limits`` limit to the feed-forward peak at the declared speed.
TORQUE_LIMIT_RATIO = (1.301, 3.999)


def _dec(x: float, digits: int = 4) -> Fraction:
    """``x`` rounded to a short decimal, exactly (what a user would type)."""
    return Fraction(f"{x:.{digits}g}")


def gain(rng: random.Random, shape: str) -> list[Any]:
    """A random gain matrix of ``shape`` (diagonal, anisotropic or full) in exact decimals."""
    if shape == "diagonal":
        v = _dec(rng.uniform(5, 300))
        return [v, v, _dec(rng.uniform(2, 200))]
    if shape == "anisotropic":
        return [_dec(rng.uniform(5, 300)) for _ in range(3)]
    # Full symmetric positive definite: B Bᵀ + c I with short decimal entries.
    b = [[rng.uniform(-8, 8) for _ in range(3)] for _ in range(3)]
    c = rng.uniform(5, 80)
    m = [
        [sum(b[i][k] * b[j][k] for k in range(3)) + (c if i == j else 0.0) for j in range(3)]
        for i in range(3)
    ]
    rows = [[_dec(m[i][j], 5) for j in range(3)] for i in range(3)]
    for i in range(3):
        for j in range(i):
            rows[i][j] = rows[j][i]
    return rows


def _trajectory(rng: random.Random) -> dict[str, Any]:
    kind = rng.choice(("circle", "circle", "line", "lemniscate"))
    if kind == "circle":
        rate = _dec(rng.choice((1, -1)) * rng.uniform(0.05, 4.0))
        heading: Any = "tangent" if rng.random() < 0.6 else _dec(rng.uniform(-3, 3))
        return {
            "type": "circle",
            "radius": _dec(rng.uniform(0.05, 2.0)),
            "center": [Fraction(0), Fraction(0)],
            "angular_rate": rate,
            "heading": heading,
        }
    if kind == "line":
        return {
            "type": "line",
            "start": [Fraction(0), Fraction(0)],
            "velocity": [_dec(rng.uniform(-1, 1)), _dec(rng.uniform(-1, 1))],
            "heading": _dec(rng.uniform(-3, 3)),
        }
    return {
        "type": "lemniscate",
        "size": _dec(rng.uniform(0.2, 2.0)),
        "angular_rate": _dec(rng.uniform(0.05, 1.0)),
        "heading": "tangent" if rng.random() < 0.7 else _dec(rng.uniform(-3, 3)),
    }


def heavy_robot(rng: random.Random) -> dict[str, Fraction]:
    """A random robot of the campaign's ranges (mass 3–25 kg ...), in exact decimals."""
    return {
        "mass": _dec(rng.uniform(3, 25)),
        "yaw_inertia": _dec(rng.uniform(0.03, 0.6)),
        "wheel_inertia": _dec(rng.uniform(0.05, 1.0)),
        "wheel_radius": _dec(rng.uniform(0.02, 0.08)),
        "wheel_distance": _dec(rng.uniform(0.1, 0.35)),
    }


def draw(rng: random.Random, index: int) -> dict[str, Any]:
    """One random case as the data of a gains file (exact decimals)."""
    shape = rng.choice(("diagonal", "anisotropic", "full"))
    data: dict[str, Any] = {
        "name": f"fuzz-{index}",
        "robot": {**heavy_robot(rng), "wheel_angle_deg": Fraction(30)},
        "gains": {key: gain(rng, shape) for key in ("K1", "K2", "R")},
        "trajectory": _trajectory(rng),
    }
    if rng.random() < 0.5:
        data["initial_state"] = {
            "pose": [_dec(rng.uniform(-0.05, 0.05)) for _ in range(2)]
            + [_dec(rng.uniform(-0.1, 0.1))],
            "velocity": [Fraction(0), Fraction(0), Fraction(0)],
        }
    if rng.random() < 0.3:
        data["limits"] = {"wheel_torque": _dec(rng.uniform(2, 60))}
    if rng.random() < 0.3:
        data["requirements"] = {"min_decay_rate": _dec(rng.uniform(0, 0.3))}
    return data


def with_torque_limit(data: dict[str, Any], seed: int, index: int) -> dict[str, Any]:
    """``data`` declaring ``limits.wheel_torque`` at 1.3–4 times its feed-forward peak.

    The ratio comes from a generator of its own (seeded by ``seed`` and ``index``), so the
    main draw is untouched.  A reference without feed-forward (a line) keeps its limit, or
    draws one in [2, 60] N m.
    """
    from omnicert.input.load import spec_from_data

    rng = random.Random(f"torque-limits:{seed}:{index}")
    ratio = rng.uniform(*TORQUE_LIMIT_RATIO)
    fallback = _dec(rng.uniform(2, 60))
    peak = feedforward_peak(spec_from_data(json.loads(json.dumps(_jsonable(data))))).peak
    out = copy.deepcopy(data)
    if peak > 1e-9:
        out["limits"] = {"wheel_torque": _dec(peak * ratio)}
    elif "limits" not in out:
        out["limits"] = {"wheel_torque": fallback}
    return out


# ---- the feed-forward sampler ---------------------------------------------------------------


@dataclass(frozen=True)
class FeedforwardPeak:
    """max_t max_i |τ*_i(t)| on the sampled times: ``peak`` [N m] on ``wheel`` (1-3) at ``time``."""

    peak: float
    wheel: int
    time: float


def feedforward_times(spec: Spec, points: int = FEEDFORWARD_POINTS) -> Any:
    """``points`` times [s] covering one period of the reference (or its moving window)."""
    import numpy as np

    ref = spec.trajectory
    t0 = ref.start_time
    if ref.period is not None and math.isfinite(ref.period):
        return t0 + ref.period * np.arange(points) / points
    end = ref.moving_end
    span = end - t0 if end is not None and end > t0 else APERIODIC_WINDOW
    return np.linspace(t0, t0 + span, points)


def feedforward_peak(spec: Spec, points: int = FEEDFORWARD_POINTS) -> FeedforwardPeak:
    """The open-loop torque τ* = B⁻¹(φ*)[D q̈* + C(q̇*)q̇*] of law (29), sampled (a lower bound).

    From the model (omnicert.core.model, the feed-forward of omnicert.core.controller) and the
    reference sampler alone, not omnicert.proofs.torque_bound: every torque bound a certificate
    proves over a region holding the reference must be at least this.
    """
    import numpy as np

    from omnicert.core.controller import feedforward_torque

    t = feedforward_times(spec, points)
    s = spec.trajectory.sample(t)
    tau = np.abs(feedforward_torque(spec.robot, s.pose, s.velocity, s.acceleration))
    j, wheel = np.unravel_index(int(np.argmax(tau)), tau.shape)
    return FeedforwardPeak(float(tau[j, wheel]), int(wheel) + 1, float(t[j] - t[0]))


# ---- the rules on a check's JSON --------------------------------------------------------------


def violations(doc: dict[str, Any]) -> list[str]:
    """What the check's JSON says that no sound result may say (rules 1-3 of the docstring)."""
    out: list[str] = []
    a = doc["analyses"]
    lin = a.get("linearised", {})
    truth = lin.get("decay_rate")
    err = lin.get("error_estimate") or 0.0
    if doc["exit_code"] == 4:
        out.append(f"internal error: {doc.get('reasons')}")
    if truth is not None and math.isfinite(truth):
        # The LMI reports a local rate only once it is proved, whatever its status; the closed
        # form's rate counts when it says it was verified exactly.
        proved = [
            ("lmi", key, a.get("lmi", {}).get(key))
            for key in ("local_decay_rate", "common_local_decay_rate", "periodic_local_decay_rate")
        ]
        corrected = a.get("closed_form_corrected", {})
        if corrected.get("verified") == "exact":
            proved.append(("closed_form_corrected", "decay_rate", corrected.get("decay_rate")))
        for name, key, rate in proved:
            if rate is not None and rate > truth + err + RATE_SLACK:
                out.append(f"{name}.{key} = {rate:.9g} above the linearised {truth:.9g}")
    if doc["verdict"] == "certified":
        for name in ("linearised", "simulation"):
            if a.get(name, {}).get("status") == "refutes":
                out.append(f"certified, but {name} refutes: {a[name].get('reason')}")
    return out


def violation_kind(text: str) -> str:
    """The kind of a finding of :func:`violations` (or ``exception``), for the summary."""
    if text.startswith("internal error"):
        return "internal_error"
    if text.startswith("exception"):
        return "exception"
    if text.startswith("certified, but"):
        return "certified_refuted"
    if text.startswith("margin "):
        return "margin_" + text.split()[1].rstrip(":")
    return "rate_above_floquet"


@dataclass(frozen=True)
class MarginClaim:
    """A sound analysis' speed margin: its claim holds on [1, K] (or (0, K] when K < 1)."""

    analysis: str
    margin: float
    capped: bool
    method: str | None = None

    @property
    def below(self) -> bool:
        """Whether the claim fails at the declared speed (K < 1): it is about (0, K]."""
        return self.margin < 1.0

    def describe(self) -> str:
        """E.g. ``lmi speed margin ×100 (capped, periodic)``."""
        notes = [n for n in ("capped" if self.capped else None, self.method) if n]
        tail = f" ({', '.join(notes)})" if notes else ""
        return f"{self.analysis} speed margin ×{self.margin:.6g}{tail}"


def margin_claims(doc: dict[str, Any]) -> list[MarginClaim]:
    """The speed margins K ≠ 1 that the sound analyses of a check's JSON report (K > 0)."""
    out: list[MarginClaim] = []
    for name in MARGIN_ANALYSES:
        rec = doc.get("analyses", {}).get(name) or {}
        k = rec.get("speed_margin")
        if k is None or not math.isfinite(k) or k <= 0 or k == 1:
            continue
        out.append(
            MarginClaim(
                name,
                float(k),
                bool(rec.get("speed_margin_capped")),
                rec.get("speed_margin_method") or rec.get("method"),
            )
        )
    return out


def _short(x: float, lo: Fraction, hi: Fraction) -> Fraction:
    """``x`` as a 9-digit decimal, exactly inside [lo, hi]."""
    q = Fraction(f"{x:.9g}")
    if q > hi:
        q = Fraction(math.floor(hi * 10**8), 10**8)
    return max(q, lo)


def speed_factors(claim: MarginClaim, samples: int, rng: random.Random) -> list[Fraction]:
    """Up to ``samples`` distinct factors in the claim's range: u = 1 (K itself), 0.5, draws.

    Above 1, k = 1 + u·(K − 1); below, k = u·K.  Factors are exact decimals inside the range
    (K itself exactly, as K is a float and so a dyadic rational).
    """
    us = [1.0, 0.5][:samples]
    while len(us) < samples:
        us.append(rng.uniform(BELOW_MIN_U, 1.0) if claim.below else rng.uniform(0.0, 1.0))
    top = Fraction(claim.margin)
    out: list[Fraction] = []
    for u in us:
        if u == 1.0:
            k = top
        elif claim.below:
            k = _short(u * claim.margin, Fraction(1, 10**9), top)
        else:
            k = _short(1.0 + u * (claim.margin - 1.0), Fraction(1), top)
        if k not in out:
            out.append(k)
    return out


def _as_number(value: Any) -> Fraction:
    """A document's number (exact text, Fraction, int, or float as its shortest decimal)."""
    return Fraction(repr(value)) if isinstance(value, float) else Fraction(value)


def scaled_document(document: dict[str, Any], k: Fraction) -> dict[str, Any]:
    """The stored document (``Spec.document``, or gains data) with its trajectory k times faster.

    A circle's and a lemniscate's ``angular_rate``, a line's ``velocity``, times k: the
    reference x*(k t), so x2* becomes k·x2*(k t) (docs/verdicts.md#speed-margin), built as a new
    input rather than with :meth:`Reference.scaled`.  The initial state stays as declared, so
    the initial error at k is (q(0) − q*(0), q̇(0) − k·q̇*(0)).

    Raises
    ------
    ValueError
        For a waypoints reference (its speed is in a CSV file).
    """
    out = copy.deepcopy(document)
    traj = out["trajectory"]
    kind = traj["type"]
    if kind in ("circle", "lemniscate"):
        traj["angular_rate"] = _as_number(traj["angular_rate"]) * k
    elif kind == "line":
        traj["velocity"] = [_as_number(v) * k for v in traj["velocity"]]
    else:
        raise ValueError(f"cannot scale a {kind} reference in its document")
    return out


_TEXT_KEYS = {"name", "type", "file"}


def _plain_data(value: Any, key: str = "") -> Any:
    """Gains data for a file: a stored document's text numbers as numbers, nulls left out.

    Numbers become floats (:func:`_jsonable`); a short decimal survives, as a float's shortest
    text is read back as that decimal.
    """
    if isinstance(value, dict):
        return {k: _plain_data(v, k) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_plain_data(v, key) for v in value]
    if isinstance(value, str) and key not in _TEXT_KEYS and value != "tangent":
        try:
            return _jsonable(Fraction(value))
        except ValueError:
            return value
    return _jsonable(value)


@dataclass
class FactorOutcome:
    """The three checks at one speed factor: findings as (check, detail), what was inconclusive."""

    factor: Fraction
    findings: list[tuple[str, str]] = field(default_factory=list)
    inconclusive: list[str] = field(default_factory=list)
    linearised_rate: float | None = None
    feedforward: float | None = None
    simulated_peak: float | None = None


def check_factor(
    document: dict[str, Any], k: Fraction, checks: tuple[str, ...] = FACTOR_CHECKS
) -> FactorOutcome:
    """The checks (:data:`FACTOR_CHECKS`) of the case ``document`` run k times faster."""
    from omnicert.errors import InputError
    from omnicert.input.load import spec_from_document
    from omnicert.pipeline import check

    out = FactorOutcome(k)
    try:
        spec = spec_from_document(scaled_document(document, k))
    except (InputError, ValueError) as exc:
        out.inconclusive.append(f"not built at k = {float(k):g}: {exc}")
        return out
    required = float(spec.requirements.min_decay_rate)
    limit = float(spec.limits.wheel_torque) if spec.limits is not None else None
    if "feedforward" in checks and limit is not None:
        ff = feedforward_peak(spec)
        out.feedforward = ff.peak
        if ff.peak > limit * (1 + TORQUE_RTOL):
            out.findings.append(
                (
                    "feedforward",
                    f"the feed-forward torque reaches |τ{ff.wheel}*| = {ff.peak:.6g} N m at "
                    f"t = {ff.time:.6g} s, above the limit {limit:.6g} N m",
                )
            )
    names = [n for n, c in (("linearised", "floquet"), ("simulation", "simulation")) if c in checks]
    if not names:
        return out
    result = check(spec, names).to_dict()["analyses"]
    if "floquet" in checks:
        lin = result["linearised"]
        rate, err = lin.get("decay_rate"), lin.get("error_estimate") or 0.0
        out.linearised_rate = rate
        if rate is None or lin.get("status") == "failed":
            out.inconclusive.append(f"linearised: {lin.get('reason')}")
        elif rate + err + RATE_SLACK < required or rate + err + RATE_SLACK <= 0.0:
            need = f"the required {required:.6g} 1/s" if required > 0 else "0"
            out.findings.append(
                (
                    "floquet",
                    f"the true linearised rate is {rate:.6g} 1/s ({lin.get('method')}, error "
                    f"{err:.2g}), not above {need}",
                )
            )
    if "simulation" in checks:
        sim = result["simulation"]
        peaks = [p for p in sim.get("peak_wheel_torque") or () if p is not None]
        out.simulated_peak = max(peaks) if peaks else None
        if sim.get("status") == "refuted":
            out.findings.append(("simulation", f"the simulation refutes: {sim.get('reason')}"))
        elif sim.get("status") == "failed":
            out.inconclusive.append(f"simulation: {sim.get('reason')}")
    return out


@dataclass
class MarginReport:
    """Rule 4 on one check: the claims, the factors checked, and the findings (texts)."""

    claims: list[MarginClaim] = field(default_factory=list)
    factors: int = 0
    problems: list[str] = field(default_factory=list)
    #: The first failing (factor, scaled document), to write a replay of.
    first_failure: tuple[Fraction, dict[str, Any]] | None = None
    inconclusive: list[str] = field(default_factory=list)


def margin_violations(
    doc: dict[str, Any],
    *,
    samples: int = 3,
    key: str = "",
    checks: tuple[str, ...] = FACTOR_CHECKS,
) -> MarginReport:
    """Rule 4 of the docstring on a check's JSON (its ``spec`` document and speed margins).

    ``key`` seeds the draws of the factors (with the analysis' name).  Each violation reads
    ``margin <check>: <analysis> speed margin ×K ...: at k = ...: <what failed>``.
    """
    report = MarginReport(claims=margin_claims(doc))
    if not report.claims:
        return report
    document = json.loads(doc["spec"]) if isinstance(doc["spec"], str) else doc["spec"]
    done: dict[Fraction, FactorOutcome] = {}
    for claim in report.claims:
        rng = random.Random(f"speed-factors:{key}:{claim.analysis}")
        for k in speed_factors(claim, samples, rng):
            if k not in done:
                done[k] = check_factor(document, k, checks)
                report.factors += 1
                report.inconclusive += [f"k = {float(k):.6g}: {t}" for t in done[k].inconclusive]
            for check_name, detail in done[k].findings:
                report.problems.append(
                    f"margin {check_name}: {claim.describe()} claims every factor in "
                    f"{'(0' if claim.below else '[1'}, {claim.margin:.6g}], but at k = "
                    f"{float(k):.9g}: {detail}"
                )
                if report.first_failure is None:
                    report.first_failure = (k, scaled_document(document, k))
    return report


def _jsonable(value: Any) -> Any:
    if isinstance(value, Fraction):
        return float(value) if value.denominator != 1 else int(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


# ---- the campaign ------------------------------------------------------------------------------


@dataclass
class Campaign:
    """Counts for the closing summary."""

    cases: int = 0
    skipped: int = 0
    verdicts: Counter[str] = field(default_factory=Counter)
    margins: int = 0
    factors: int = 0
    inconclusive: int = 0
    kinds: Counter[str] = field(default_factory=Counter)
    with_violation: int = 0

    def summary(self, what: str) -> str:
        """The closing lines."""
        verdicts = ", ".join(f"{v} {n}" for v, n in sorted(self.verdicts.items())) or "none"
        kinds = ", ".join(f"{v} {n}" for v, n in sorted(self.kinds.items())) or "none"
        return (
            f"{self.cases} cases ({what}; {self.skipped} skipped): verdicts {verdicts}\n"
            f"speed margins checked {self.margins}, factors sampled {self.factors} "
            f"({self.inconclusive} checks inconclusive)\n"
            f"violations by kind: {kinds}; {self.with_violation} cases with a violation"
        )


def run_case(
    label: str,
    spec: Spec,
    data: dict[str, Any],
    *,
    out_dir: Path,
    samples: int,
    key: str,
    campaign: Campaign,
) -> None:
    """The full check of one case, every rule, the printed line and the files of a violation."""
    from omnicert.pipeline import Plan, check

    t0 = time.perf_counter()
    margins = MarginReport()
    try:
        doc = check(spec, plan=Plan.FULL).to_dict()
        problems = violations(doc)
    except Exception as exc:  # any exception is a finding
        doc = {"verdict": "exception"}
        problems = [f"exception: {type(exc).__name__}: {exc}"]
    if "analyses" in doc and samples > 0:
        try:
            margins = margin_violations(doc, samples=samples, key=key)
            problems += margins.problems
        except Exception as exc:  # an exception of an analysis at a speed factor, too
            problems.append(f"exception: in the speed-margin checks: {type(exc).__name__}: {exc}")
    campaign.cases += 1
    campaign.verdicts[doc["verdict"]] += 1
    campaign.margins += len(margins.claims)
    campaign.factors += margins.factors
    campaign.inconclusive += len(margins.inconclusive)
    lmi = doc.get("analyses", {}).get("lmi", {})
    lin = doc.get("analyses", {}).get("linearised", {})
    shown = " ".join(f"{c.analysis}×{c.margin:.4g}" for c in margins.claims) or "-"
    print(
        f"{label:>4s} {doc['verdict']:>14s} lmi {lmi.get('method')!s:>8s} "
        f"local {lmi.get('local_decay_rate')!s:.8s} linearised {lin.get('decay_rate')!s:.8s} "
        f"margins {shown} ({margins.factors} k) "
        f"{time.perf_counter() - t0:5.1f} s" + ("  VIOLATION" if problems else "")
    )
    for note in margins.inconclusive:
        print(f"      inconclusive: {note}")
    if not problems:
        return
    campaign.with_violation += 1
    campaign.kinds.update(violation_kind(p) for p in problems)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = out_dir / f"case-{label}"
    stem.with_suffix(".yaml").write_text(json.dumps(_jsonable(data), indent=2) + "\n")
    lines = list(problems)
    if margins.first_failure is not None:
        k, scaled = margins.first_failure
        path = out_dir / f"case-{label}-k{float(k):.6g}.yaml"
        path.write_text(json.dumps(_plain_data(scaled), indent=2) + "\n")
        lines.append(f"the case at k = {float(k):.9g}: {path.name}")
    stem.with_suffix(".txt").write_text("\n".join(lines) + "\n")
    for p in problems:
        print(f"      {p}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("fuzz-violations"))
    parser.add_argument(
        "--torque-limits",
        action="store_true",
        help="every drawn case declares a wheel-torque limit 1.3-4x its feed-forward peak",
    )
    parser.add_argument(
        "--margin-samples",
        type=int,
        default=3,
        help="speed factors checked per speed margin (u = 1, 0.5, then draws); 0: none",
    )
    parser.add_argument(
        "--gains", type=Path, nargs="+", help="check these gains files instead of random draws"
    )
    args = parser.parse_args(argv)

    from omnicert.errors import InputError
    from omnicert.input.load import load_spec, read_document, spec_from_data

    campaign = Campaign()
    common = {"out_dir": args.out, "samples": args.margin_samples, "campaign": campaign}
    if args.gains:
        for index, path in enumerate(args.gains):
            spec = load_spec(path)
            data = read_document(path)[0]
            print(f"{index:4d} {path}")
            run_case(f"file-{index}", spec, data, key=str(path), **common)
        print(campaign.summary(f"{len(args.gains)} files"))
        return 1 if campaign.with_violation else 0

    rng = random.Random(args.seed)
    for index in range(args.cases):
        data = draw(rng, index)
        try:
            if args.torque_limits:
                data = with_torque_limit(data, args.seed, index)
            spec = spec_from_data(json.loads(json.dumps(_jsonable(data))))
        except InputError as exc:  # a draw outside the input rules (rare): not a case
            print(f"{index:4d} skipped: {exc}")
            campaign.skipped += 1
            continue
        run_case(f"{args.seed}-{index}", spec, data, key=f"{args.seed}:{index}", **common)
    limits = ", torque limits" if args.torque_limits else ""
    print(campaign.summary(f"seed {args.seed}{limits}"))
    return 1 if campaign.with_violation else 0


if __name__ == "__main__":
    sys.exit(main())
