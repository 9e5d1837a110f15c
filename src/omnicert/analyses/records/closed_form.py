"""The records of the closed forms: ``closed_form_paper`` and ``closed_form_corrected``.

The analyses are :mod:`omnicert.analyses.closed_form` (docs/methods/closed-forms.md).  The
coefficients of det P = −γ1ε² + γ2ε + γ3 are in SI units with ε in 1/s and det P in kg²/s⁴
(the report's figure of det P): γ1 in kg²/s², γ2 in kg²/s³, γ3 in kg²/s⁴.  Speed bounds mix
m/s and rad/s as the paper's ‖x2*‖ does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from omnicert.analyses.records.base import Part, Record, key
from omnicert.analyses.records.margin import MarginAt

__all__ = ["ClosedFormCorrectedRecord", "ClosedFormPaperRecord", "V26Corrected"]


@dataclass(frozen=True, slots=True, kw_only=True)
class V26Corrected(Part):
    """det P of the paper's V (26) with its algebra corrected (docs/paper-errata.md#proposition-8).

    Attributes
    ----------
    gamma1, gamma2, gamma3
        γ1c [kg²/s²], γ2c [kg²/s³], γ3c = −λM(K1)²/4 ≤ 0 [kg²/s⁴].
    epsilon_interval
        The open interval of ε with det P > 0 [1/s], or None when it is empty.
    feasible
        Whether that interval is not empty.
    """

    gamma1: float | None
    gamma2: float | None
    gamma3: float | None
    epsilon_interval: tuple[float, float] | None
    feasible: bool | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ClosedFormPaperRecord(Record):
    """``analyses.closed_form_paper``: eq. (23) and the γ's of eq. (28), as printed (unsound).

    Attributes
    ----------
    eq23_bound
        (λm(R) + λm(K2))/a of eq. (23) [m/s].
    eq23_holds
        Whether ‖x2*‖ < ``eq23_bound``.
    gamma1, gamma2, gamma3
        γ1 [kg²/s²], γ2 [kg²/s³], γ3 [kg²/s⁴] of eq. (28) as printed.
    gamma2_half_restored
        γ2 with its missing ½ restored [kg²/s³].
    gamma3_holds
        Whether γ3 > 0 (Proposition 8's test).
    gamma3_bound
        The largest ‖x2*‖ with γ3 > 0 [m/s], or None when there is none.
    epsilon_interval, epsilon_interval_half_restored
        The printed ε interval with det P > 0 (with γ2 as printed, and with its ½ restored)
        [1/s], or None when empty.
    eq23_speed_margin, gamma3_speed_margin
        The speed factors at which (23), and γ3 > 0, stop holding [-].
    speed_margin
        The smaller of the two [-].
    speed_margin_capped
        Whether both reach the search cap (100).
    e1_norm
        ‖e1(0)‖ of the declared initial state [SI].
    v26_corrected
        The same V (26), derived correctly.
    why_unsound
        The counterexample that shows why the printed test certifies nothing.
    """

    eq23_bound: float | None = field(metadata=key(contract=True))
    eq23_holds: bool | None = field(metadata=key(contract=True))
    gamma1: float | None = field(metadata=key(contract=True))
    gamma2: float | None = field(metadata=key(contract=True))
    gamma2_half_restored: float | None = field(metadata=key(contract=True))
    gamma3: float | None = field(metadata=key(contract=True))
    gamma3_holds: bool | None
    gamma3_bound: float | None
    epsilon_interval: tuple[float, float] | None = field(metadata=key(contract=True))
    epsilon_interval_half_restored: tuple[float, float] | None
    eq23_speed_margin: float | None = field(metadata=key(contract=True))
    gamma3_speed_margin: float | None = field(metadata=key(contract=True))
    speed_margin: float | None = field(metadata=key(contract=True))
    speed_margin_capped: bool | None
    e1_norm: float | None
    v26_corrected: V26Corrected | None = field(metadata=key(part=V26Corrected))
    why_unsound: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class ClosedFormCorrectedRecord(Record):
    """``analyses.closed_form_corrected``: the corrected V2 certificate (sound, local).

    Attributes
    ----------
    eq23_bound
        The corrected (23): 2(λm(R) + λm(K2))/a [m/s].
    eq23_holds
        Whether ρ* < ``eq23_bound``.
    eq23_speed_margin, pointwise_speed_margin
        The speed margin of the certificate with C1 from the corrected (23), and from the
        pointwise test [-] (None with a ``plant:`` box).
    pointwise_margin
        inf_t λmin(R + K2 + (a/2)F(x2*(t))) [N s/m]: the pointwise test holds when it is > 0.
    pointwise_holds
        Whether ``pointwise_margin`` > 0.
    test
        The C1 variant of the reported certificate: ``eq23`` or ``pointwise``.
    epsilon
        The chosen ε [1/s], or None.
    epsilon_interval
        (0, hi): the ε for which C0-C2 hold at the chosen region [1/s], or None.
    epsilon_c0_limit
        The largest ε with H2(ε) ≻ 0 (C0) [1/s].
    v2_gamma1, v2_gamma2
        γ1′ [kg²/s²] and γ2′ [kg²/s³] of det P = −γ1′ε² + γ2′ε at the chosen region.
    region_radius
        ē: Ω ⊂ {‖e1‖ ≤ ē} [SI], or None.
    region_level
        c of Ω = {V2 ≤ c} [SI], or None.
    decay_rate
        The certified rate on Ω at the declared speed [1/s], or None.
    initial_error_inside
        Whether Ω holds the initial error (None: no initial state declared).
    speed_margin
        The speed margin of the reported certificate [-] (docs/verdicts.md#speed-margin).
    speed_margin_capped
        Whether it reached the search cap (100).
    speed_margin_at, decay_rate_at
        What the speed margin, and the certified rate, hold at (None: nothing covered).
    speed_margin_reason
        Why ``speed_margin`` is None, when it is.
    verified
        ``exact`` (proved in exact arithmetic) or ``none``.
    local
        Always true: the certificate is local.
    certified_peak_wheel_torque
        The certified bound of every wheel torque over Ω, per wheel [N m], or None.
    """

    #: The contract keys and sweep columns in the order of the output and the sweeps.
    CONTRACT_ORDER: ClassVar[tuple[str, ...] | None] = (
        "eq23_bound",
        "pointwise_margin",
        "epsilon",
        "epsilon_interval",
        "decay_rate",
        "region_level",
        "initial_error_inside",
        "speed_margin",
        "speed_margin_capped",
        "verified",
    )
    COLUMN_ORDER: ClassVar[tuple[str, ...] | None] = (
        "decay_rate",
        "speed_margin",
        "pointwise_margin",
    )

    eq23_bound: float | None = field(metadata=key(contract=True))
    eq23_holds: bool | None
    eq23_speed_margin: float | None
    pointwise_margin: float | None = field(metadata=key(contract=True, column="float"))
    pointwise_holds: bool | None
    pointwise_speed_margin: float | None
    test: str | None
    epsilon: float | None = field(metadata=key(contract=True))
    epsilon_interval: tuple[float, float] | None = field(metadata=key(contract=True))
    epsilon_c0_limit: float | None
    v2_gamma1: float | None
    v2_gamma2: float | None
    region_radius: float | None
    region_level: float | None = field(metadata=key(contract=True))
    decay_rate: float | None = field(metadata=key(contract=True, column="float"))
    initial_error_inside: bool | None = field(metadata=key(contract=True))
    speed_margin: float | None = field(metadata=key(contract=True, column="float"))
    speed_margin_capped: bool | None = field(metadata=key(contract=True))
    speed_margin_at: MarginAt | None = field(metadata=key(part=MarginAt))
    decay_rate_at: MarginAt | None = field(metadata=key(part=MarginAt))
    speed_margin_reason: str | None
    verified: str | None = field(metadata=key(contract=True))
    local: bool | None
    certified_peak_wheel_torque: tuple[float, ...] | None
