"""Section 3 of the report, model and gains: parameters, reference, case, plant box, formulas."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omnicert.report.content.document import _analyses, _ran, min_rate, spec_of, wheel_limit
from omnicert.report.content.records import Formula, Table
from omnicert.report.content.text import NOT_RUN, _vector, fmt

_ROBOT_ROWS = (
    ("mass", "M_p", "platform mass", "kg"),
    ("yaw_inertia", "I_p", "platform yaw inertia (not given in the paper)", "kg m²"),
    ("wheel_inertia", "Iφ", "wheel inertia (the paper's I_r)", "kg m²"),
    ("wheel_radius", "r", "wheel radius", "m"),
    ("wheel_distance", "L", "centre to wheel", "m"),
    ("wheel_angle_deg", "δ", "wheel angle (D is constant only at 30°)", "deg"),
)


def _decimal(text: Any) -> str:
    return NOT_RUN if text is None else str(text).replace("-", "−")


def _parameters(spec: Mapping[str, Any]) -> Table:
    robot = spec.get("robot") or {}
    rows = tuple(
        (symbol, what, _decimal(robot.get(key)), unit) for key, symbol, what, unit in _ROBOT_ROWS
    )
    return Table(("symbol", "parameter", "value (as written)", "unit"), rows)


def _derived(document: Mapping[str, Any]) -> Table:
    model = document.get("model") or {}
    rows = (
        (
            "a",
            fmt(model.get("a"), 6),
            "kg",
            "3Iφ/(2r²)",
            "eq. (4); docs/paper-errata.md#model",
        ),
        ("d1", fmt(model.get("d1"), 6), "kg", "M_p + a", "paper, after eq. (4)"),
        (
            "d3",
            fmt(model.get("d3"), 6),
            "kg m²",
            "I_p + 3IφL²/r² = I_p + 2aL²",
            "eq. (4); docs/paper-errata.md#model",
        ),
    )
    return Table(("symbol", "value", "unit", "formula", "source"), rows)


def _matrix(m: Any) -> str:
    if not isinstance(m, list) or len(m) != 3:
        return NOT_RUN
    rows = [[_decimal(x) for x in row] for row in m]
    off = any(rows[i][j] not in ("0", "0.0") for i in range(3) for j in range(3) if i != j)
    if not off:
        return "diag(" + ", ".join(rows[i][i] for i in range(3)) + ")"
    return "[" + "; ".join(", ".join(row) for row in rows) + "]"


def _gains(spec: Mapping[str, Any]) -> Table:
    g = spec.get("gains") or {}
    rows = (
        ("K1", _matrix(g.get("K1")), "N/m (x, y), N m/rad (φ)", "position gain; I + K1 ≻ 0"),
        ("K2", _matrix(g.get("K2")), "N s/m (x, y), N m s/rad (φ)", "velocity gain; R + K2 ≻ 0"),
        ("R", _matrix(g.get("R")), "N s/m (x, y), N m s/rad (φ)", "damping of (19)"),
    )
    return Table(("gain", "value", "unit", "role"), rows)


def _reference(document: Mapping[str, Any]) -> Table:
    ref = document.get("reference") or {}
    rows = [
        ("trajectory", str(ref.get("description") or NOT_RUN), ""),
        ("n* = sup‖x2*‖", fmt(ref.get("max_speed_norm")), "SI (m/s and rad/s mixed)"),
        ("ρ* = sup planar speed", fmt(ref.get("max_planar_speed")), "m/s"),
        ("sup|φ̇*|", fmt(ref.get("max_yaw_rate")), "rad/s"),
    ]
    if ref.get("period") is not None:
        rows.append(("period", fmt(ref.get("period")), "s"))
    return Table(("quantity", "value", "unit"), tuple(rows))


def _case(document: Mapping[str, Any]) -> Table:
    spec = spec_of(document)
    init = spec.get("initial_state")
    rows: list[tuple[str, str, str]] = []
    if isinstance(init, Mapping):
        pose = init.get("pose") or []
        vel = init.get("velocity") or []
        rows.append(("initial pose q(0)", "(" + ", ".join(map(_decimal, pose)) + ")", "m, m, rad"))
        rows.append(
            ("initial velocity q̇(0)", "(" + ", ".join(map(_decimal, vel)) + ")", "m/s, m/s, rad/s")
        )
        e0 = _initial_error(document)
        if e0 is not None:
            rows.append(("initial error e(0) = (e1, e2)", _vector(e0), "SI"))
    else:
        rows.append(("initial state", "not declared (region claims are local)", ""))
    limit = wheel_limit(document)
    rows.append(
        (
            "wheel torque limit",
            fmt(limit) if limit is not None else "none declared",
            "N m" if limit is not None else "",
        )
    )
    rows.append(("required decay rate", fmt(min_rate(document)), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _robust(document: Mapping[str, Any]) -> Table | None:
    """The robust analysis' numbers (docs/methods/robust.md), or None when it did not run."""
    r = _analyses(document).get("robust") or {}
    if not _ran(r) or not r.get("box"):
        return None
    rows: list[tuple[str, str, str]] = []
    for item in r["box"]:
        rows.append(
            (
                f"plant: {item.get('parameter')}",
                f"[{fmt(item.get('lo'), 6)}, {fmt(item.get('hi'), 6)}]",
                "SI",
            )
        )
    rows.append(("effective-parameter vertices", str(r.get("vertices")), ""))
    dxy, dz = [*(r.get("disturbance_bound") or []), None, None][:2]
    rows.append(
        ("disturbance bound ‖D′⁻¹w‖ (xy, heading)", f"{fmt(dxy)}, {fmt(dz)}", "m/s², rad/s²")
    )
    rs = r.get("robust_stability") or {}
    rows.append(
        (
            "robust rate (every robot of the box)",
            fmt(rs.get("decay_rate")) if rs.get("certified") else "not certified",
            "1/s" if rs.get("certified") else "",
        )
    )
    ub = r.get("ultimate_bound") or {}
    if ub.get("certified"):
        rows.append(("certified steady-state ‖(e11, e12)‖", fmt(ub.get("position_error_mm")), "mm"))
        rows.append(("certified steady-state |e13|", fmt(ub.get("heading_error_deg")), "deg"))
        inside = ub.get("initial_error_inside")
        rows.append(
            (
                "initial error inside the region",
                "proved" if inside else "no initial state declared" if inside is None else "no",
                "",
            )
        )
        torque = ub.get("certified_peak_wheel_torque")
        rows.append(
            (
                "certified wheel torque over the region, at the declared speed",
                fmt(max(torque)) if torque else "not asked (no limit declared)",
                "N m" if torque else "",
            )
        )
    else:
        rows.append(("certified ultimate bound", "not certified", ""))
    cc = r.get("cross_check") or {}
    if cc:
        rows.append(
            (
                f"worst simulated steady-state ‖(e11, e12)‖ ({cc.get('robots')} robots)",
                fmt(cc.get("worst_simulated_position_error_mm")),
                "mm",
            )
        )
        rows.append(
            (
                "ratio certified / simulated (conservatism)",
                fmt(cc.get("conservatism_ratio"), 3),
                "",
            )
        )
        rows.append(("smallest Floquet rate of the robots", fmt(cc.get("min_floquet_rate")), "1/s"))
    return Table(("item", "value", "unit"), tuple(rows))


def _initial_error(document: Mapping[str, Any]) -> list[float] | None:
    fd = document.get("figure_data") or {}
    region = fd.get("region") or {}
    if region.get("initial_error") is not None:
        return list(region["initial_error"])
    sim = fd.get("simulation") or {}
    if sim.get("e1") and sim.get("e2"):
        return list(sim["e1"][0]) + list(sim["e2"][0])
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
