"""Section 3 of the report, model and gains: parameters, reference, case, plant box, formulas."""

from __future__ import annotations

from collections.abc import Sequence

from omnicert.analyses.robust import RobustRecord
from omnicert.pipeline.output import CheckOutput, DeclaredInput, RobotText
from omnicert.report.content.document import _ran, min_rate, wheel_limit
from omnicert.report.content.records import Formula, Table
from omnicert.report.content.text import NOT_RUN, _vector, fmt

_ROBOT_ROWS = (
    ("M_p", "platform mass", "kg"),
    ("I_p", "platform yaw inertia (not given in the paper)", "kg m²"),
    ("Iφ", "wheel inertia (the paper's I_r)", "kg m²"),
    ("r", "wheel radius", "m"),
    ("L", "centre to wheel", "m"),
    ("δ", "wheel angle (D is constant only at 30°)", "deg"),
)


def _decimal(text: object) -> str:
    return NOT_RUN if text is None else str(text).replace("-", "−")


def _parameters(spec: DeclaredInput) -> Table:
    r = spec.robot or RobotText.from_dict({})
    values = (
        r.mass,
        r.yaw_inertia,
        r.wheel_inertia,
        r.wheel_radius,
        r.wheel_distance,
        r.wheel_angle_deg,
    )
    rows = tuple(
        (symbol, what, _decimal(value), unit)
        for (symbol, what, unit), value in zip(_ROBOT_ROWS, values, strict=True)
    )
    return Table(("symbol", "parameter", "value (as written)", "unit"), rows)


def _derived(output: CheckOutput) -> Table:
    model = output.model
    rows = (
        (
            "a",
            fmt(model.a, 6),
            "kg",
            "3Iφ/(2r²)",
            "eq. (4); docs/paper-errata.md#model",
        ),
        ("d1", fmt(model.d1, 6), "kg", "M_p + a", "paper, after eq. (4)"),
        (
            "d3",
            fmt(model.d3, 6),
            "kg m²",
            "I_p + 3IφL²/r² = I_p + 2aL²",
            "eq. (4); docs/paper-errata.md#model",
        ),
    )
    return Table(("symbol", "value", "unit", "formula", "source"), rows)


def _matrix(m: Sequence[Sequence[str]] | None) -> str:
    if not isinstance(m, list | tuple) or len(m) != 3:
        return NOT_RUN
    rows = [[_decimal(x) for x in row] for row in m]
    off = any(rows[i][j] not in ("0", "0.0") for i in range(3) for j in range(3) if i != j)
    if not off:
        return "diag(" + ", ".join(rows[i][i] for i in range(3)) + ")"
    return "[" + "; ".join(", ".join(row) for row in rows) + "]"


def _gains(spec: DeclaredInput) -> Table:
    g = spec.gains
    rows = (
        (
            "K1",
            _matrix(g.K1 if g else None),
            "N/m (x, y), N m/rad (φ)",
            "position gain; I + K1 ≻ 0",
        ),
        (
            "K2",
            _matrix(g.K2 if g else None),
            "N s/m (x, y), N m s/rad (φ)",
            "velocity gain; R + K2 ≻ 0",
        ),
        ("R", _matrix(g.R if g else None), "N s/m (x, y), N m s/rad (φ)", "damping of (19)"),
    )
    return Table(("gain", "value", "unit", "role"), rows)


def _reference(output: CheckOutput) -> Table:
    ref = output.reference
    rows = [
        ("trajectory", str(ref.description or NOT_RUN), ""),
        ("n* = sup‖x2*‖", fmt(ref.max_speed_norm), "SI (m/s and rad/s mixed)"),
        ("ρ* = sup planar speed", fmt(ref.max_planar_speed), "m/s"),
        ("sup|φ̇*|", fmt(ref.max_yaw_rate), "rad/s"),
    ]
    if ref.period is not None:
        rows.append(("period", fmt(ref.period), "s"))
    return Table(("quantity", "value", "unit"), tuple(rows))


def _case(output: CheckOutput) -> Table:
    init = output.spec.initial_state
    rows: list[tuple[str, str, str]] = []
    if init is not None:
        pose = init.pose or ()
        vel = init.velocity or ()
        rows.append(("initial pose q(0)", "(" + ", ".join(map(_decimal, pose)) + ")", "m, m, rad"))
        rows.append(
            ("initial velocity q̇(0)", "(" + ", ".join(map(_decimal, vel)) + ")", "m/s, m/s, rad/s")
        )
        e0 = _initial_error(output)
        if e0 is not None:
            rows.append(("initial error e(0) = (e1, e2)", _vector(e0), "SI"))
    else:
        rows.append(("initial state", "not declared (region claims are local)", ""))
    limit = wheel_limit(output)
    rows.append(
        (
            "wheel torque limit",
            fmt(limit) if limit is not None else "none declared",
            "N m" if limit is not None else "",
        )
    )
    rows.append(("required decay rate", fmt(min_rate(output)), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _robust(output: CheckOutput) -> Table | None:
    """The robust analysis' numbers (docs/methods/robust.md), or None when it did not run."""
    a = output.analysis("robust")
    r = a.record if a is not None else None
    if not _ran(a) or not isinstance(r, RobustRecord) or not r.box:
        return None
    rows: list[tuple[str, str, str]] = []
    for name, lo, hi in r.box:
        rows.append((f"plant: {name}", f"[{fmt(lo, 6)}, {fmt(hi, 6)}]", "SI"))
    rows.append(("effective-parameter vertices", str(r.vertices), ""))
    dxy, dz = r.disturbance if r.disturbance is not None else (None, None)
    rows.append(
        ("disturbance bound ‖D′⁻¹w‖ (xy, heading)", f"{fmt(dxy)}, {fmt(dz)}", "m/s², rad/s²")
    )
    certified = r.robust_rate is not None
    rows.append(
        (
            "robust rate (every robot of the box)",
            fmt(r.robust_rate) if certified else "not certified",
            "1/s" if certified else "",
        )
    )
    if r.position_bound is not None:
        rows.append(("certified steady-state ‖(e11, e12)‖", fmt(r.position_error_mm), "mm"))
        rows.append(("certified steady-state |e13|", fmt(r.heading_error_deg), "deg"))
        inside = r.initial_error_inside
        rows.append(
            (
                "initial error inside the region",
                "proved" if inside else "no initial state declared" if inside is None else "no",
                "",
            )
        )
        torque = r.torque_bound
        rows.append(
            (
                "certified wheel torque over the region, at the declared speed",
                fmt(torque) if torque is not None else "not asked (no limit declared)",
                "N m" if torque is not None else "",
            )
        )
    else:
        rows.append(("certified ultimate bound", "not certified", ""))
    cc = r.cross_check
    if cc is not None:
        rows.append(
            (
                f"worst simulated steady-state ‖(e11, e12)‖ ({cc.robots} robots)",
                fmt(1e3 * cc.worst_position_error),
                "mm",
            )
        )
        rows.append(
            (
                "ratio certified / simulated (conservatism)",
                fmt(r.conservatism_ratio, 3),
                "",
            )
        )
        rows.append(("smallest Floquet rate of the robots", fmt(cc.min_floquet_rate), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _initial_error(output: CheckOutput) -> list[float | None] | None:
    fd = output.figure_data
    region = fd.region if fd is not None else None
    if region is not None and region.initial_error is not None:
        return list(region.initial_error)
    sim = fd.simulation if fd is not None else None
    if sim is not None and sim.e1 and sim.e2:
        return list(sim.e1[0]) + list(sim.e2[0])
    return None


_FORMULAS = (
    Formula(
        "Model",
        "D q̈ + C(q̇) q̇ = B(φ) τ,  D = diag(d1, d1, d3),  C(q̇) = a [[0, φ̇, 0], [−φ̇, 0, 0], "
        "[0, 0, 0]]",
        "paper eq. (4); docs/paper-errata.md#model (C takes φ̇, not φ; D constant only at δ = 30°)",
    ),
    Formula(
        "Controller",
        "τ = B⁻¹(φ) [D q̈* + C(q̇*) q̇* − (I + K1) e1 − (R + K2) e2],  e1 = q − q*, e2 = q̇ − q̇*",
        "paper eq. (29), simplified as in docs/paper-errata.md#controller-29",
    ),
    Formula(
        "Error dynamics",
        "ė1 = e2,  D ė2 = −(I + K1) e1 − (R + K2 − a G(x2*)) e2 − C(e2) e2",
        "paper eq. (25) with the corrected J22*, R22* "
        "(docs/paper-errata.md#section-3-1: factor a/2, sign)",
    ),
    Formula(
        "Printed speed condition",
        "λm(K2) + λm(R) − a ‖x2*‖ > 0",
        "paper eq. (23); sufficient but twice too conservative (docs/paper-errata.md#corrected-23)",
    ),
    Formula(
        "Corrected speed condition",
        "β = λm(K2) + λm(R) − (a/2) ρ* > 0",
        "docs/paper-errata.md#corrected-23 (‖F(x2*)‖ = ρ*)",
    ),
    Formula(
        "Printed Proposition 8 test",
        "det P = −γ1 ε² + γ2 ε + γ3 > 0, claimed to reduce to γ3 > 0 as ε → 0",
        "paper eq. (28); not a valid certificate (docs/paper-errata.md#proposition-8); "
        "γ2 printed without its ½",
    ),
    Formula(
        "Corrected Lyapunov function",
        "V2 = ½ e2ᵀDe2 + ½ e1ᵀ(I + K1)e1 + ε e1ᵀDe2 + ½ ε e1ᵀK2e1;  det P = −γ1′ε² + γ2′ε, "
        "γ1′ = (1 + λm(K1))(λM(D) + (a/2)ē) + ¼(λM(R) + a n*)²,  γ2′ = (1 + λm(K1)) β",
        "docs/paper-errata.md#v2-conditions (conditions C0–C2)",
    ),
    Formula(
        "Pointwise test",
        "inf over t of λmin(R + K2 + (a/2) F(x2*(t))) > 0",
        "docs/paper-errata.md#pointwise-test (not in the paper); replaces β in C1 when sharper",
    ),
    Formula(
        "LMI certificate",
        "V = eᵀPe,  A(s)ᵀP + P A(s) + 2αP ⪯ −mI for every vertex s of S ⊕ [−b, b]ê3, "
        "Ω = {eᵀPe ≤ c} ⊂ {|e23| ≤ b}; re-proved in exact rationals",
        "docs/methods/common-lmi.md#nonlinear-term",
    ),
)
