"""Robust analysis: certified tracking accuracy when the robot is not the model (``plant:``).

The controller (29) uses the nominal D̂, Ĉ, B̂; the real robot's parameters lie in the box of
``plant:`` (:mod:`omnicert.core.plant`).  For a real robot with effective parameters θ (D′ = Λ⁻¹D,
a′ = (r/r̂)a, Λ = B B̂⁻¹ constant; derived in docs/methods/robust.md and checked entry for entry
in tests/test_mismatch_symbolic.py) the error dynamics are

    ė = A(θ, x2*(t) + e23ê3) e + E d(t),   E = [0; I],
    A(θ, s) = [[0, I], [−D′⁻¹(I + K1), −D′⁻¹(R + K2 − a′G(s))]],
    d = D′⁻¹w = ((p1 d̂1 − 1)ẍ*_xy + (p1 â − g)φ̇*(ẏ*, −ẋ*), (p3 d̂3 − 1)φ̈*),

with (p1, g, p3) = (1/d1′, a′/d1′, 1/d3′).  A is affine in (p1, g, p3) for fixed s and affine in
s for fixed θ, so a quadratic form eᵀ(AᵀP + PA)e is bi-affine; over the product of the
θ-polytope (vertices :meth:`~omnicert.core.plant.ParameterBox.effective_vertices`) and the velocity
set S ⊕ [−b, b]ê3 its maximum is reached at a pair of vertices (fix one factor: an affine
function of the other is maximal at a vertex).  So the vertex pairs suffice, for every LMI
below (they are affine in A for fixed P and multipliers; the disc S-procedure of
:mod:`omnicert.numeric.sdp` is jointly affine in θ and its multiplier, so a convex combination
of the vertices' multipliers serves in between).

The package: :mod:`~omnicert.analyses.robust.search` (the LMIs), :mod:`omnicert.proofs.robust`
(every exact proof, shared with ``omnicert verify``), :mod:`~omnicert.analyses.robust.crosscheck`
(Floquet screens and simulations) and this module (the analysis and its record).  Claims, each
proved in exact rational arithmetic (:func:`omnicert.proofs.robust.prove_robust`) before it is
called certified:

``robust_stability``
    One P with A(θ, s)ᵀP + PA(θ, s) + 2αP ≺ 0 at every vertex pair (b = 0): the linear part is
    exponentially stable at rate ≥ α for every robot of the box and every reference velocity
    in S (the common-P argument of :mod:`omnicert.analyses.lmi`, with the box's vertices).
``ultimate_bound``
    Invariant ellipsoids for a peak-bounded disturbance (Boyd, El Ghaoui, Feron,
    Balakrishnan, *LMIs in System and Control Theory*, SIAM 1994, §6.1.3): with
    M = diag(μ_xy, μ_xy, μ_z) and ‖d_xy‖ ≤ δ_xy, |d_z| ≤ δ_z,

        [[AᵀP + PA + αP, PE], [EᵀP, −M]] ≺ 0  ⇒  V̇ ≤ −αV + dᵀMd ≤ −α(V − ρ),
        ρ = (μ_xyδ_xy² + μ_zδ_z²)/α,

    so {V ≤ c} is invariant for every c ≥ ρ on which |e23| ≤ b holds, and V(t) − ρ decays like
    e^(−αt).  Two stages: Ω1 = {eᵀQe ≤ 1} holds e0 (the region, |e23| ≤ b1) with level ρ1 < 1;
    then P (|e23| ≤ b2, b2 small) with ρ2 = 1, Ω2 = {eᵀPe ≤ c2} ⊂ {|e23| ≤ b2}, c2 ≥ 1 and
    c2·Q − ρ1·P ≻ 0, i.e. {V1 ≤ ρ1(1 + ε)} ⊂ Ω2 for some ε > 0: every trajectory stays in Ω1,
    enters Ω2 in finite time, stays there and V2 → [0, 1]: Ω∞ = {eᵀPe ≤ 1}.  The steady-state
    bounds are max over Ω∞ of ‖(e11, e12)‖ = √λmax((P⁻¹)_xy) and of |e13| = √((P⁻¹)₃₃).

δ_xy, δ_z are rigorous: ‖d_xy(t, θ)‖² is convex in θ (a square of an affine function), so its
maximum over the θ-polytope is at a vertex, where it is bounded by ball-arithmetic branch and
bound over the reference's time cover (:func:`omnicert.core.trajectory.rigorous_sup`).

Cross-checks (never certify, :mod:`~omnicert.analyses.robust.crosscheck`): Floquet at the box's
corners and seeded samples refutes ``robust_stability``; simulations there give the worst
steady-state error observed, a lower bound of the truth beside the certified upper bound, and
their ratio (the conservatism).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any, Self

import numpy as np

from omnicert.analyses.records import (
    AnalysisResult,
    Part,
    Record,
    Status,
    finite_or_none,
    key,
    skipped,
)
from omnicert.analyses.robust.crosscheck import (
    SAMPLES,
    SEED,
    CrossCheck,
    Envelope,
    cross_check,
    floquet_screen,
    simulate_mismatch,
)
from omnicert.analyses.robust.response import build_candidate
from omnicert.analyses.robust.search import (
    Heading,
    heading_stage,
    robust_rate,
    ultimate_bound,
)
from omnicert.analyses.robust.tube import GRID as TUBE_GRID
from omnicert.analyses.robust.tube import TubeOutcome, search_tube, unit_heading
from omnicert.core.plant import ParameterBox
from omnicert.core.spec import Spec
from omnicert.numeric.numbers import to_fmpq
from omnicert.proofs.robust import (
    Decrease,
    RobustCertificate,
    RobustFacts,
    RobustProblem,
    RobustRejected,
    disturbance_bounds,
    heading_decoupled,
    prove_robust,
    robust_problem,
    robust_unmet,
    verify_decrease,
)
from omnicert.proofs.robust_response import ANALYTIC_REFERENCES, MAX_PARAMETERS
from omnicert.proofs.robust_tube import GridBounds, TubeCertificate, grid_bounds
from omnicert.proofs.torque_bound import certified_torque_bound
from omnicert.proofs.velocity_set import velocity_set

__all__ = [
    "ROBUST_KEYS",
    "SAMPLES",
    "SEED",
    "CrossCheck",
    "Envelope",
    "Heading",
    "RobustProofs",
    "RobustRecord",
    "RobustTube",
    "analyse",
    "certified_bounds",
    "cross_check",
    "disturbance_bounds",
    "floquet_screen",
    "heading_decoupled",
    "heading_stage",
    "problem_of",
    "robust_rate",
    "simulate_mismatch",
    "ultimate_bound",
    "verify_decrease",
]

#: Keys of ``analyses.robust`` in the JSON output of a spec without ``plant:`` (all null).  A
#: record of an analysis that ran also has ``tube`` (docs/methods/robust.md#tube) and
#: ``disturbance_bound``.
ROBUST_KEYS = (
    "box",
    "vertices",
    "robust_stability",
    "ultimate_bound",
    "cross_check",
)
#: The contract keys (docs/verdicts.md#json-analyses): null in the record of an analysis that
#: was not requested or failed.
CONTRACT_KEYS = ("robust_stability", "ultimate_bound")

# -------------------------------------------------------------------------------------------
# Records
# -------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class RobustTube(Part):
    """``analyses.robust.tube``: the tube around the forced response (docs/methods/robust.md#tube).

    A tube not certified (not tried, or not proved) has ``certified``, ``reason`` and
    ``seconds`` only (:meth:`not_certified`); a certified one every key but ``reason``.

    Attributes
    ----------
    certified
        Whether the tube is proved.
    reason
        Why not, for a tube not certified.
    position_error_mm, heading_error_deg
        The tube's bounds on ‖(e11, e12)‖ [mm] and |e13| [deg].
    radius_mm
        The tube's radius around the candidate response [mm].
    centre_response_mm
        The largest ‖(e11, e12)‖ of the forced response at the box's centre [mm].
    degree
        The degree of the candidate in the parameters.
    parameters
        The uncertain parameters the candidate depends on.
    candidate_intervals, grid_intervals
        The candidate's time intervals and the proof's grid intervals.
    decay_rate
        The rate α of the tube's proof [1/s].
    max_force_defect
        The largest planar force defect of the candidate [N], or None.
    seconds
        The wall time of the tube's search and proof [s].
    """

    certified: bool | None
    reason: str | None
    position_error_mm: float | None
    heading_error_deg: float | None
    radius_mm: float | None
    centre_response_mm: float | None
    degree: int | None
    parameters: tuple[str, ...] | None
    candidate_intervals: int | None
    grid_intervals: int | None
    decay_rate: float | None
    max_force_defect: float | None
    seconds: float | None

    @classmethod
    def not_certified(cls, reason: str, seconds: float) -> RobustTube:
        """The tube of an analysis that did not prove one, and why."""
        return cls(
            certified=False,
            reason=reason,
            position_error_mm=None,
            heading_error_deg=None,
            radius_mm=None,
            centre_response_mm=None,
            degree=None,
            parameters=None,
            candidate_intervals=None,
            grid_intervals=None,
            decay_rate=None,
            max_force_defect=None,
            seconds=seconds,
            omitted=frozenset(_CERTIFIED_TUBE_KEYS),
        )


#: The keys only a certified tube has.
_CERTIFIED_TUBE_KEYS = (
    "position_error_mm",
    "heading_error_deg",
    "radius_mm",
    "centre_response_mm",
    "degree",
    "parameters",
    "candidate_intervals",
    "grid_intervals",
    "decay_rate",
    "max_force_defect",
)


@dataclass(frozen=True, slots=True, kw_only=True)
class RobustRecord(Record):
    """The numbers of ``analyses.robust`` (converted to the JSON object by :meth:`to_dict`).

    Every field is None in the record of an analysis that did not run (:meth:`null`).

    Attributes
    ----------
    box
        (name, lo, hi) of each ``plant:`` interval [SI].
    vertices
        Number of vertices of the effective-parameter polytope.
    disturbance
        (δ_xy [m/s²], δ_z [rad/s²]) rigorous bounds of D′⁻¹w.
    robust_rate
        Certified rate of the linear part over the box [1/s], or None.
    robust_rate_min_pivot
        Smallest exact LDLᵀ pivot of its proof, or None.
    position_bound
        Certified steady-state ‖(e11, e12)‖ bound [m], or None.
    heading_bound
        Certified steady-state |e13| bound [rad], or None.
    region_b1, region_b2
        The e23 intervals of Ω1 and Ω2 [rad/s].
    level1
        ρ1: trajectories end in {eᵀQe ≤ ρ1} ⊂ Ω1 = {eᵀQe ≤ 1}.
    level2
        c2: Ω2 = {ẽᵀPẽ ≤ c2}, ẽ = e/σ; Ω∞ = {ẽᵀPẽ ≤ ρ2}, ρ2 = Σμ/α ≈ 1 ≤ c2.
    initial_error_inside
        e0 ∈ Ω1 proved (None without an initial state).
    torque_bound
        Certified |τ_i| bound over Ω1 (with an initial state) or Ω2 [N m], or None.
    ultimate_min_pivot
        Smallest exact pivot of the ultimate-bound proof, or None.
    cross_check
        The simulations and Floquet screens.
    solves
        SDP solves spent.
    tube
        The tube around the forced response (``tube`` of the JSON), or None when not tried.
    position_method, heading_method
        Which proof each certified bound rests on: ``tube`` or ``invariant_ellipsoid``.
    ellipsoid_position, ellipsoid_heading
        The invariant ellipsoids' own bounds [m], [rad] (proved; the claim is the better of
        them and the tube's), or None.
    seconds
        Wall time of the analysis [s].
    """

    box: tuple[tuple[str, float, float], ...] | None
    vertices: int | None
    disturbance: tuple[float, float] | None
    robust_rate: float | None
    robust_rate_min_pivot: float | None
    position_bound: float | None
    heading_bound: float | None
    region_b1: float | None
    region_b2: float | None
    level1: float | None
    level2: float | None
    initial_error_inside: bool | None
    torque_bound: float | None
    ultimate_min_pivot: float | None
    cross_check: CrossCheck | None
    solves: int | None = field(metadata=key(column="int"))
    tube: RobustTube | None = None
    position_method: str | None = None
    heading_method: str | None = None
    ellipsoid_position: float | None = None
    ellipsoid_heading: float | None = None
    seconds: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``analyses.robust`` (SI; the bounds also in mm and degrees)."""
        if self.box is None or self.disturbance is None:
            return dict.fromkeys(k for k in ROBUST_KEYS if k not in self.omitted)
        cc = self.cross_check
        ratio = self.conservatism_ratio
        out: dict[str, Any] = {
            "box": [{"parameter": n, "lo": lo, "hi": hi} for n, lo, hi in self.box],
            "vertices": self.vertices,
            "disturbance_bound": list(self.disturbance),
            "robust_stability": {
                "certified": self.robust_rate is not None,
                "decay_rate": self.robust_rate,
                "verified": "exact" if self.robust_rate is not None else "none",
                "min_pivot": self.robust_rate_min_pivot,
            },
            "ultimate_bound": {
                "certified": self.position_bound is not None,
                "position_error": self.position_bound,
                "position_error_mm": None
                if self.position_bound is None
                else 1e3 * self.position_bound,
                "heading_error": self.heading_bound,
                "heading_error_deg": None
                if self.heading_bound is None
                else math.degrees(self.heading_bound),
                "e23_bound_region": self.region_b1,
                "e23_bound_steady": self.region_b2,
                "level_region": self.level1,
                "level_steady": self.level2,
                "initial_error_inside": self.initial_error_inside,
                "certified_peak_wheel_torque": None
                if self.torque_bound is None
                else [self.torque_bound] * 3,
                "verified": "exact" if self.position_bound is not None else "none",
                "min_pivot": self.ultimate_min_pivot,
                "position_method": self.position_method,
                "heading_method": self.heading_method,
                "ellipsoid_position_error": self.ellipsoid_position,
                "ellipsoid_heading_error": self.ellipsoid_heading,
            },
            "tube": None if self.tube is None else self.tube.to_dict(),
            "cross_check": None
            if cc is None
            else {
                "robots": cc.robots,
                "worst_simulated_position_error": cc.worst_position_error,
                "worst_simulated_position_error_mm": 1e3 * cc.worst_position_error,
                "worst_simulated_heading_error_deg": math.degrees(cc.worst_heading_error),
                "worst_robot": cc.worst_robot,
                "conservatism_ratio": ratio,
                "min_floquet_rate": cc.min_floquet_rate,
                "unstable_robot": cc.unstable_robot,
                "diverged": cc.diverged,
                "horizon": cc.horizon,
                "steady_window": cc.window,
            },
            "solves": self.solves,
        }
        if "tube" in self.omitted:
            del out["tube"]  # a saved result from before the tube
        if self.seconds is not None:
            out["seconds"] = self.seconds
        if self.qualifiers is not None:
            out["qualifiers"] = list(self.qualifiers)
        return out

    @property
    def position_error_mm(self) -> float | None:
        """The certified steady-state ‖(e11, e12)‖ bound [mm], or None."""
        return None if self.position_bound is None else 1e3 * self.position_bound

    @property
    def heading_error_deg(self) -> float | None:
        """The certified steady-state |e13| bound [deg], or None."""
        return None if self.heading_bound is None else math.degrees(self.heading_bound)

    @property
    def conservatism_ratio(self) -> float | None:
        """The certified position bound over the worst simulated error [-], or None."""
        cc = self.cross_check
        if cc is None or self.position_bound is None or not cc.worst_position_error > 0:
            return None
        return finite_or_none(self.position_bound / cc.worst_position_error)

    @classmethod
    def json_keys(cls) -> tuple[str, ...]:
        """Every key of the JSON object, in order."""
        return (
            "box",
            "vertices",
            "disturbance_bound",
            "robust_stability",
            "ultimate_bound",
            "tube",
            "cross_check",
            "solves",
            "seconds",
            "qualifiers",
        )

    @classmethod
    def contract_keys(cls) -> tuple[str, ...]:
        """The keys of the record of an analysis that did not run: :data:`CONTRACT_KEYS`."""
        return CONTRACT_KEYS

    @classmethod
    def unplanted(cls) -> Self:
        """The record of a spec without ``plant:``: the keys of :data:`ROBUST_KEYS`, null."""
        return replace(cls.null(), omitted=frozenset(cls.json_keys()) - frozenset(ROBUST_KEYS))

    @classmethod
    def sweep_columns(cls) -> tuple[tuple[str, str], ...]:
        """The sweep columns, by their dotted path in the JSON object."""
        return tuple((path, "float") for path in _COLUMNS)

    def column(self, name: str) -> object:
        """The value of the sweep column at dotted path ``name``."""
        return _COLUMNS[name](self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Self:
        """The record of a saved ``analyses.robust`` object (a null one without its box)."""
        if not data.get("box") or not data.get("disturbance_bound"):
            return replace(cls.null(), omitted=frozenset(cls.json_keys()) - frozenset(data))
        rs = data.get("robust_stability") or {}
        ub = data.get("ultimate_bound") or {}
        cc = data.get("cross_check")
        torque = ub.get("certified_peak_wheel_torque")
        quals = data.get("qualifiers")
        dxy, dz = data["disturbance_bound"]
        heading = (cc or {}).get("worst_simulated_heading_error_deg")
        tube = data.get("tube")
        return cls(
            box=tuple((b["parameter"], b["lo"], b["hi"]) for b in data["box"]),
            vertices=data.get("vertices"),
            disturbance=(dxy, dz),
            robust_rate=rs.get("decay_rate"),
            robust_rate_min_pivot=rs.get("min_pivot"),
            position_bound=ub.get("position_error"),
            heading_bound=ub.get("heading_error"),
            region_b1=ub.get("e23_bound_region"),
            region_b2=ub.get("e23_bound_steady"),
            level1=ub.get("level_region"),
            level2=ub.get("level_steady"),
            initial_error_inside=ub.get("initial_error_inside"),
            torque_bound=torque[0] if torque else None,
            ultimate_min_pivot=ub.get("min_pivot"),
            cross_check=None
            if cc is None
            else CrossCheck(
                robots=cc.get("robots"),
                worst_position_error=cc.get("worst_simulated_position_error"),
                worst_heading_error=math.radians(heading) if heading is not None else math.nan,
                worst_robot=cc.get("worst_robot"),
                min_floquet_rate=cc.get("min_floquet_rate"),
                unstable_robot=cc.get("unstable_robot"),
                diverged=cc.get("diverged"),
                horizon=cc.get("horizon"),
                window=cc.get("steady_window"),
            ),
            solves=data.get("solves"),
            tube=RobustTube.from_dict(tube) if isinstance(tube, Mapping) else None,
            position_method=ub.get("position_method"),
            heading_method=ub.get("heading_method"),
            ellipsoid_position=ub.get("ellipsoid_position_error"),
            ellipsoid_heading=ub.get("ellipsoid_heading_error"),
            seconds=data.get("seconds"),
            qualifiers=tuple(quals) if quals is not None else None,
            omitted=frozenset() if "tube" in data else frozenset({"tube"}),
        )


#: The sweep columns of the robust record, by their dotted path in its JSON object.
_COLUMNS: Mapping[str, Callable[[RobustRecord], float | None]] = {
    "robust_stability.decay_rate": lambda r: r.robust_rate,
    "ultimate_bound.position_error_mm": lambda r: r.position_error_mm,
    "ultimate_bound.heading_error_deg": lambda r: r.heading_error_deg,
    "cross_check.conservatism_ratio": lambda r: r.conservatism_ratio,
}


@dataclass(frozen=True, slots=True)
class RobustProofs:
    """The proofs of the robust analysis (its ``AnalysisResult.data``).

    Attributes
    ----------
    certificate
        The assembled robust certificate, proved once more from the spec, or None.
    facts
        What its proof establishes (:func:`omnicert.proofs.robust.prove_robust`), or None.
    """

    certificate: RobustCertificate | None = None
    facts: RobustFacts | None = None


# -------------------------------------------------------------------------------------------
# The analysis
# -------------------------------------------------------------------------------------------


def problem_of(spec: Spec, box: ParameterBox) -> RobustProblem:
    """``box``'s vertex data, S of :func:`~omnicert.analyses.lmi.velocity_set`."""
    return robust_problem(spec, box, velocity_set(spec.trajectory))


#: The proofs each bound may rest on, in words.
_METHOD = {"tube": "tube around the forced response", "invariant_ellipsoid": "invariant ellipsoid"}


def _assemble(
    problem: RobustProblem,
    delta: tuple[Fraction, Fraction],
    rate_cert: Decrease,
    ult: Any,
    tube: TubeCertificate | None,
    torque: Fraction | None,
) -> RobustCertificate:
    """The robust certificate; each claimed bound the better of the two proved ones."""
    positions: list[Fraction] = []
    headings: list[Fraction] = []
    if ult is not None:
        positions.append(ult.position)
        headings.append(ult.heading)
    if tube is not None:
        positions.append(tube.position_error)
        headings.append(tube.heading_error)
    return RobustCertificate(
        problem.S,
        delta,
        rate_cert,
        None if ult is None else ult.region,
        None if ult is None else ult.heading_set,
        None if ult is None else ult.steady,
        Fraction(1) if ult is None else ult.scale,
        Fraction(0) if ult is None else ult.level2,
        min(positions),
        min(headings),
        torque,
        tube,
    )


def _tube(
    spec: Spec, problem: RobustProblem, delta: tuple[Fraction, Fraction]
) -> tuple[TubeOutcome | None, GridBounds | None, str]:
    """The tube around the forced response (docs/methods/robust.md#tube), or why not tried."""
    if delta[0] == 0 and delta[1] == 0:
        return None, None, "no disturbance"
    if not heading_decoupled(spec):
        return None, None, "the heading channel is coupled"
    if spec.trajectory.period_ball() is None:
        return None, None, "the reference is not periodic"
    if spec.trajectory.kind not in ANALYTIC_REFERENCES:
        return None, None, f"a {spec.trajectory.kind} reference has no Taylor series enclosure"
    if len(problem.box.uncertain) > MAX_PARAMETERS:
        return None, None, f"more than {MAX_PARAMETERS} uncertain parameters"
    cand = build_candidate(spec, problem.box)
    if isinstance(cand, str):
        return None, None, cand
    try:
        gb = grid_bounds(spec, cand, TUBE_GRID)
    except (ValueError, TypeError, AttributeError, AssertionError) as exc:
        # A reference whose enclosures do not take Taylor series, or whose enclosure blows up.
        return None, None, f"the defect of the candidate is not enclosed ({exc})"
    base = unit_heading(problem)
    if base is None:
        return None, gb, "no invariant ellipsoid of the heading channel"
    rates = floquet_screen(spec, problem.robots())
    rate = float(np.min(rates)) if rates is not None else -1.0
    if not rate > 0:
        return None, gb, "a vertex robot's linearisation is not stable"
    out = search_tube(problem, cand, gb, base, rate)
    if isinstance(out, str):
        return None, gb, out
    return out, gb, ""


def _tube_record(
    out: TubeOutcome | None, gb: GridBounds | None, why: str, seconds: float
) -> RobustTube:
    if out is None:
        return RobustTube.not_certified(why, seconds)
    c = out.certificate
    centre = [row[0] for row in c.candidate.nodes]  # the u⁰ coefficient: ẽ at the box centre
    centre_xy = max(math.hypot(float(r[0]), float(r[1])) for r in centre)
    return RobustTube(
        certified=True,
        reason=None,
        position_error_mm=1e3 * float(c.position_error),
        heading_error_deg=math.degrees(float(c.heading_error)),
        radius_mm=1e3 * float(out.radius),
        centre_response_mm=1e3 * centre_xy,
        degree=c.candidate.degree,
        parameters=tuple(c.candidate.names),
        candidate_intervals=c.candidate.intervals,
        grid_intervals=c.intervals,
        decay_rate=float(c.alpha),
        max_force_defect=None if gb is None else float(max(gb.force_xy)),
        seconds=seconds,
        omitted=frozenset({"reason"}),
    )


@dataclass(slots=True)
class _Proofs:
    """What the proofs of the analysis established (before the cross-checks)."""

    problem: RobustProblem
    delta: tuple[Fraction, Fraction]
    rate_value: Fraction | None
    rate_pivot: Fraction | None
    ult: Any
    tube: RobustTube
    torque: Fraction | None
    certificate: tuple[RobustCertificate, RobustFacts] | None
    reasons: list[str]
    solves: int

    @property
    def facts(self) -> RobustFacts | None:
        """The proved facts, or None."""
        return None if self.certificate is None else self.certificate[1]


def _proofs(spec: Spec, box: ParameterBox) -> _Proofs:
    """Every proof of the analysis (module docstring), proved once more as ``verify`` does."""
    problem = problem_of(spec, box)
    delta = disturbance_bounds(spec, problem.thetas)
    rate = robust_rate(problem)
    solves = 0
    reasons: list[str] = []
    ult = None
    rate_cert = None
    rate_value: Fraction | None = None
    rate_pivot: Fraction | None = None
    if isinstance(rate, str):
        reasons.append(f"robust stability not proved: {rate}")
    else:
        rate_cert, rate_pivot, solves = rate
        rate_value = rate_cert.alpha / 2
        ult, why, n = ultimate_bound(problem, delta, float(rate_value))
        solves += n
        if ult is None:
            reasons.append(f"ultimate bound not proved: {why}")
    t_tube = time.perf_counter()
    tube_out: TubeOutcome | None = None
    tube_gb: GridBounds | None = None
    tube_why = ""
    if rate_cert is not None:
        tube_out, tube_gb, tube_why = _tube(spec, problem, delta)
        if tube_out is not None:
            solves += tube_out.solves
    tube = _tube_record(tube_out, tube_gb, tube_why, time.perf_counter() - t_tube)
    torque: Fraction | None = None
    if ult is not None and spec.limits is not None:
        if ult.Q is not None and spec.initial_state is not None:
            torque = certified_torque_bound(spec, ult.Q, Fraction(1))
        else:
            s2 = ult.scale * ult.scale
            torque = certified_torque_bound(spec, ult.P * to_fmpq(1 / s2), ult.level2)
    certificate: tuple[RobustCertificate, RobustFacts] | None = None
    tube_cert = None if tube_out is None else tube_out.certificate
    if rate_cert is not None and (ult is not None or tube_cert is not None):
        if ult is None:
            reasons.clear()  # the tube proves the ultimate bound without the ellipsoids
        for tube_used in (
            (tube_cert, None) if tube_cert is not None and ult is not None else (tube_cert,)
        ):
            cert = _assemble(problem, delta, rate_cert, ult, tube_used, torque)
            try:
                # The whole certificate, proved once more from the spec as ``omnicert verify``
                # does: what the analysis reports is what a file can re-prove.
                certificate = (cert, prove_robust(spec, cert, tube_bounds=tube_gb))
                break
            except RobustRejected as exc:
                if tube_used is not None and ult is not None:
                    tube = RobustTube.not_certified(f"not proved: {exc}", tube.seconds or 0.0)
                    continue
                reasons.append(f"the assembled robust certificate is not proved: {exc}")
    return _Proofs(
        problem, delta, rate_value, rate_pivot, ult, tube, torque, certificate, reasons, solves
    )


def certified_bounds(spec: Spec) -> RobustFacts | None:
    """The proved robust facts when they meet every declared requirement, else None.

    The proofs of :func:`analyse` without its simulations (which refute, never certify): what
    ``omnicert tune --maximize tracking_accuracy`` scores a candidate by.
    """
    if spec.plant is None:
        return None
    proofs = _proofs(spec, spec.plant)
    facts = proofs.facts
    if facts is None or proofs.rate_value is None or robust_unmet(spec, facts):
        return None
    return facts


def analyse(spec: Spec, ctx: Any = None) -> AnalysisResult:
    """The robust analysis (module docstring); skipped without ``plant:``."""
    del ctx  # its Floquet screen is of the box's robots, not the nominal shared rate
    box = spec.plant
    if box is None:
        result = skipped(
            "robust", True, "the spec has no plant: section (the robot is the model)", RobustRecord
        )
        return replace(result, record=RobustRecord.unplanted())
    t0 = time.perf_counter()
    proofs = _proofs(spec, box)
    problem, delta, ult, torque = proofs.problem, proofs.delta, proofs.ult, proofs.torque
    rate_value, rate_pivot, reasons = proofs.rate_value, proofs.rate_pivot, proofs.reasons
    certificate, facts, solves = proofs.certificate, proofs.facts, proofs.solves
    cc = cross_check(spec, box)
    record = RobustRecord(
        box=tuple((n, float(lo), float(hi)) for n, lo, hi in box.intervals),
        vertices=len(problem.thetas),
        disturbance=(float(delta[0]), float(delta[1])),
        robust_rate=None if rate_value is None else float(rate_value),
        robust_rate_min_pivot=None if rate_pivot is None else float(rate_pivot),
        position_bound=None if facts is None else float(facts.position_error),
        heading_bound=None if facts is None else float(facts.heading_error),
        region_b1=None if ult is None or ult.b1 is None else float(ult.b1),
        region_b2=None if ult is None else float(ult.b2),
        level1=None if ult is None or ult.level1 is None else float(ult.level1),
        level2=None if ult is None else float(ult.level2),
        initial_error_inside=None
        if facts is None or spec.initial_state is None
        else facts.initial_error_inside,
        torque_bound=None if torque is None else float(torque),
        ultimate_min_pivot=None if ult is None else float(ult.min_pivot),
        cross_check=cc,
        solves=solves,
        tube=proofs.tube,
        position_method=None if facts is None else facts.position_method,
        heading_method=None if facts is None else facts.heading_method,
        ellipsoid_position=None if ult is None or facts is None else float(ult.position),
        ellipsoid_heading=None if ult is None or facts is None else float(ult.heading),
        seconds=time.perf_counter() - t0,
    )
    req = spec.requirements
    refuted: list[str] = []
    if cc.unstable_robot is not None:
        refuted.append(f"the linearisation of the robot {cc.unstable_robot} is unstable (Floquet)")
    if cc.diverged:
        refuted.append("a simulated robot of the box diverges")
    if req.max_tracking_error is not None and cc.worst_position_error > float(
        req.max_tracking_error
    ):
        refuted.append(
            f"a simulated robot's steady-state position error "
            f"{1e3 * cc.worst_position_error:.4g} mm "
            f"exceeds requirements.max_tracking_error {1e3 * float(req.max_tracking_error):g} mm"
        )
    if req.max_heading_error_deg is not None and math.degrees(cc.worst_heading_error) > float(
        req.max_heading_error_deg
    ):
        refuted.append(
            f"a simulated robot's steady-state heading error "
            f"{math.degrees(cc.worst_heading_error):.4g}° "
            f"exceeds requirements.max_heading_error_deg {float(req.max_heading_error_deg):g}°"
        )
    if certificate is not None:
        # The requirements are judged on the proved facts, by the rule verify applies.
        reasons.extend(robust_unmet(spec, certificate[1]))
    if refuted:
        status, reason = Status.REFUTED, "; ".join(refuted)
    elif reasons or facts is None or rate_value is None:
        status, reason = Status.NOT_CERTIFIED, "; ".join(reasons) or "not proved"
    else:
        status = Status.CERTIFIED
        reason = (
            f"for every robot of the box: linear part exponentially stable at ≥ "
            f"{float(rate_value):.4g} 1/s, steady-state ‖e1,xy‖ ≤ "
            f"{1e3 * float(facts.position_error):.4g} mm ({_METHOD[facts.position_method]}) "
            f"and |e13| ≤ {math.degrees(float(facts.heading_error)):.4g}° "
            f"({_METHOD[facts.heading_method]}) (proved exactly)"
        )
    if facts is not None:
        ratio = record.conservatism_ratio
        margin = (
            f"‖e1,xy‖∞ ≤ {1e3 * float(facts.position_error):.4g} mm (simulated "
            f"{1e3 * cc.worst_position_error:.4g} mm, ratio {ratio:.3g})"
            if ratio is not None
            else f"‖e1,xy‖∞ ≤ {1e3 * float(facts.position_error):.4g} mm"
        )
    elif rate_value is not None:
        margin = f"robust α = {float(rate_value):.4g} 1/s; no ultimate bound"
    else:
        margin = "not proved"
    return AnalysisResult(
        name="robust",
        sound=True,
        status=status,
        reason=reason,
        margin=margin,
        record=record,
        data=RobustProofs(*certificate) if certificate is not None else RobustProofs(),
    )
