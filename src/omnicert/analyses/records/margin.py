"""What a sound claim holds at: ``speed_margin_at`` and ``decay_rate_at``."""

from __future__ import annotations

from dataclasses import dataclass

from omnicert.analyses.records.base import Part

__all__ = ["MarginAt"]


@dataclass(frozen=True, slots=True, kw_only=True)
class MarginAt(Part):
    """What a claim holds at every speed factor it covers.

    Built by :func:`omnicert.analyses.margins.margin_at`.

    Attributes
    ----------
    factors
        The covered speed factors (lo, hi) [-]: (1, K), or (0, K) when the claim fails at 1.
    rate
        The rate proved at every covered factor [1/s].
    rate_required
        ``requirements.min_decay_rate`` [1/s]; 0: the requirement is α > 0.
    region
        ``local`` (Ω shrinks to the reference: no initial state declared) or ``region``.
    initial_error_inside
        True when Ω holds the initial error at every factor; None when none is declared.
    torque_bound
        The certified wheel-torque bound at the top factor [N m]; None without a declared limit.
    torque_limit
        ``limits.wheel_torque`` [N m], or None.
    min_region
        The radius of the ``requirements.min_region`` ball Ω holds at every factor [m], or None.
    """

    factors: tuple[float, float] | None
    rate: float | None
    rate_required: float | None
    region: str | None
    initial_error_inside: bool | None
    torque_bound: float | None
    torque_limit: float | None
    min_region: float | None
