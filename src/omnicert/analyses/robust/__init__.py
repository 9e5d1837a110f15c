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

from omnicert.analyses.records import AnalysisResult, Record, Status, finite_or_none, key, skipped
from omnicert.analyses.robust.crosscheck import (
    SAMPLES,
    SEED,
    CrossCheck,
    Envelope,
    cross_check,
    floquet_screen,
    simulate_mismatch,
)
from omnicert.analyses.robust.search import (
    Heading,
    heading_stage,
    robust_rate,
    ultimate_bound,
)
from omnicert.core.plant import ParameterBox
from omnicert.core.spec import Spec
from omnicert.numeric.numbers import to_fmpq
from omnicert.proofs.robust import (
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
    "analyse",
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

#: Keys of ``analyses.robust`` in the JSON output of a spec without ``plant:`` (all null).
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
            },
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
            seconds=data.get("seconds"),
            qualifiers=tuple(quals) if quals is not None else None,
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
    torque: Fraction | None = None
    if ult is not None and spec.limits is not None:
        if ult.Q is not None and spec.initial_state is not None:
            torque = certified_torque_bound(spec, ult.Q, Fraction(1))
        else:
            s2 = ult.scale * ult.scale
            torque = certified_torque_bound(spec, ult.P * to_fmpq(1 / s2), ult.level2)
    certificate: tuple[RobustCertificate, RobustFacts] | None = None
    if ult is not None and rate_cert is not None:
        # The whole certificate, proved once more from the spec as ``omnicert verify`` does
        # (proofs.robust.prove_robust): what the analysis reports is what a file can re-prove.
        cert = RobustCertificate(
            problem.S,
            delta,
            rate_cert,
            ult.region,
            ult.heading_set,
            ult.steady,
            ult.scale,
            ult.level2,
            ult.position,
            ult.heading,
            torque,
        )
        try:
            certificate = (cert, prove_robust(spec, cert))
        except RobustRejected as exc:
            reasons.append(f"the assembled robust certificate is not proved: {exc}")
            ult = None
    cc = cross_check(spec, box)
    record = RobustRecord(
        box=tuple((n, float(lo), float(hi)) for n, lo, hi in box.intervals),
        vertices=len(problem.thetas),
        disturbance=(float(delta[0]), float(delta[1])),
        robust_rate=None if rate_value is None else float(rate_value),
        robust_rate_min_pivot=None if rate_pivot is None else float(rate_pivot),
        position_bound=None if ult is None else float(ult.position),
        heading_bound=None if ult is None else float(ult.heading),
        region_b1=None if ult is None or ult.b1 is None else float(ult.b1),
        region_b2=None if ult is None else float(ult.b2),
        level1=None if ult is None or ult.level1 is None else float(ult.level1),
        level2=None if ult is None else float(ult.level2),
        initial_error_inside=None if ult is None or spec.initial_state is None else True,
        torque_bound=None if torque is None else float(torque),
        ultimate_min_pivot=None if ult is None else float(ult.min_pivot),
        cross_check=cc,
        solves=solves,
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
    elif reasons or ult is None or rate_value is None:
        status, reason = Status.NOT_CERTIFIED, "; ".join(reasons) or "not proved"
    else:
        status = Status.CERTIFIED
        reason = (
            f"for every robot of the box: linear part exponentially stable at ≥ "
            f"{float(rate_value):.4g} 1/s, steady-state ‖e1,xy‖ ≤ "
            f"{1e3 * float(ult.position):.4g} mm "
            f"and |e13| ≤ {math.degrees(float(ult.heading)):.4g}° (proved exactly)"
        )
    if ult is not None:
        ratio = record.conservatism_ratio
        margin = (
            f"‖e1,xy‖∞ ≤ {1e3 * float(ult.position):.4g} mm (simulated "
            f"{1e3 * cc.worst_position_error:.4g} mm, ratio {ratio:.3g})"
            if ratio is not None
            else f"‖e1,xy‖∞ ≤ {1e3 * float(ult.position):.4g} mm"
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
