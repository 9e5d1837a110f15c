"""The validated input of one check: robot, gains, reference, initial state, limits, requirements.

A :class:`Spec` is built only by :mod:`omnicert.load` (the one YAML reader) and is immutable.
Every number in it is the exact rational of the decimal the user wrote (docs/input.md#exact-inputs),
so analyses use floats and verification rebuilds the same data exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters
from omnicert.core.plant import ParameterBox
from omnicert.core.trajectory import Reference
from omnicert.errors import InputWarning
from omnicert.numeric.display import decimal, html_table, matrix3, quantity
from omnicert.numeric.numbers import Interval, arb_bounds, arb_from_fraction

__all__ = [
    "InitialState",
    "Limits",
    "Requirements",
    "Source",
    "Spec",
    "unmet_preconditions",
]

Vector3 = tuple[Fraction, Fraction, Fraction]


@dataclass(frozen=True, slots=True)
class InitialState:
    """The robot's state when the controller starts.

    Parameters
    ----------
    pose
        q(0) = (x, y, φ) [m, m, rad].
    velocity
        q̇(0) in the world frame [m/s, m/s, rad/s] (docs/input.md#frames-and-units).
    """

    pose: Vector3
    velocity: Vector3


@dataclass(frozen=True, slots=True)
class Limits:
    """Actuator limits.

    Parameters
    ----------
    wheel_torque
        Largest admissible |τ_i| for each wheel [N m].
    """

    wheel_torque: Fraction


@dataclass(frozen=True, slots=True)
class Requirements:
    """What a certificate must also show.

    Parameters
    ----------
    min_decay_rate
        Smallest acceptable certified exponential rate of the error norm [1/s]; met when the
        certified α ≥ it and α > 0 (docs/verdicts.md#rates).
    min_region
        Radius of the ball of position errors e1 (with e2 = 0) that the certified region Ω
        must hold [m], or None (docs/verdicts.md#qualifiers).
    max_tracking_error
        Largest acceptable steady-state position error ‖(e11, e12)‖ [m], or None; checked by
        the robust analysis (docs/methods/robust.md).
    max_heading_error_deg
        Largest acceptable steady-state heading error |e13| [deg], or None.
    """

    min_decay_rate: Fraction = Fraction(0)
    min_region: Fraction | None = None
    max_tracking_error: Fraction | None = None
    max_heading_error_deg: Fraction | None = None


@dataclass(frozen=True, slots=True)
class Source:
    """Where a spec came from: the file as named, its SHA-256, and its canonical content."""

    path: str
    sha256: str


@dataclass(frozen=True, slots=True, repr=False)
class Spec:
    """One validated gains file.

    ``document`` is the validated input as plain JSON data (numbers as their exact decimal or
    rational text), the form certificates store and sweeps modify.  Its repr is one line (the
    name, the reference and the gains, as decimals); a notebook shows a table.
    """

    name: str
    robot: RobotParameters
    gains: Gains
    trajectory: Reference
    initial_state: InitialState | None
    limits: Limits | None
    requirements: Requirements
    source: Source
    document: str = field(compare=False)
    #: Plausibility warnings (docs/input.md#plausibility): a function of the document and of
    #: where its nodes are in the file, so not part of the spec's value.
    warnings: tuple[InputWarning, ...] = field(default=(), compare=False)
    #: The real robot's parameter box (``plant:``), or None: the plant is the model.
    plant: ParameterBox | None = None

    def initial_error(self, factor: float = 1.0) -> np.ndarray | None:
        """e(0) = (x1(0) − x1*(t0), x2(0) − k·x2*(t0)) for speed factor k, or None [SI].

        The heading error is not wrapped (docs/input.md#frames-and-units).
        """
        if self.initial_state is None:
            return None
        ref = self.trajectory.sample(np.array([self.trajectory.start_time]))
        pose = np.array([float(x) for x in self.initial_state.pose])
        vel = np.array([float(x) for x in self.initial_state.velocity])
        return np.concatenate([pose - ref.pose[0], vel - factor * ref.velocity[0]])

    def initial_error_enclosure(self, factor: Fraction = Fraction(1)) -> list[Interval] | None:
        """Rigorous rational intervals holding each entry of e(0) at speed factor k."""
        if self.initial_state is None:
            return None
        t0 = arb_from_fraction(Fraction(self.trajectory.start_time))
        pose = self.trajectory.pose_ball(t0)
        vel = self.trajectory.velocity_ball(t0)
        k = arb_from_fraction(factor)
        out: list[Interval] = []
        for i in range(3):
            out.append(arb_bounds(arb_from_fraction(self.initial_state.pose[i]) - pose[i]))
        for i in range(3):
            out.append(arb_bounds(arb_from_fraction(self.initial_state.velocity[i]) - k * vel[i]))
        return out

    @property
    def initial_position_error_norm(self) -> float:
        """‖e1(0)‖ [SI], or 0 without an initial state (the paper's ‖e1‖ in (28))."""
        e = self.initial_error()
        return 0.0 if e is None else float(np.linalg.norm(e[:3]))

    def __repr__(self) -> str:
        g = self.gains
        parts = [
            repr(self.name),
            self.trajectory.describe(),
            f"K1={matrix3(g.K1)}, K2={matrix3(g.K2)}, R={matrix3(g.R)}",
        ]
        if self.limits is not None:
            parts.append(f"|τ| ≤ {quantity(self.limits.wheel_torque, 'N m')}")
        if self.plant is not None:
            parts.append(f"plant box over {', '.join(n for n, _, _ in self.plant.intervals)}")
        return f"Spec({', '.join(parts)})"

    def _repr_html_(self) -> str:
        """The spec as a notebook shows it: one row per section, numbers as decimals."""
        r, g, req = self.robot, self.gains, self.requirements
        rows = [
            ("file", f"{self.source.path} (sha256 {self.source.sha256[:12]}…)"),
            (
                "robot",
                f"M_p = {quantity(r.mass, 'kg')}, I_p = {quantity(r.yaw_inertia, 'kg m²')}, "
                f"I_φ = {quantity(r.wheel_inertia, 'kg m²')}, r = {quantity(r.wheel_radius, 'm')}, "
                f"L = {quantity(r.wheel_distance, 'm')}",
            ),
            ("K1", matrix3(g.K1)),
            ("K2", matrix3(g.K2)),
            ("R", matrix3(g.R)),
            ("reference", self.trajectory.describe()),
        ]
        if self.initial_state is not None:
            pose = ", ".join(decimal(x) for x in self.initial_state.pose)
            vel = ", ".join(decimal(x) for x in self.initial_state.velocity)
            rows.append(("initial state", f"q(0) = ({pose}), q̇(0) = ({vel})"))
        if self.limits is not None:
            rows.append(("wheel torque", f"≤ {quantity(self.limits.wheel_torque, 'N m')}"))
        wanted = [f"decay rate ≥ {quantity(req.min_decay_rate, '1/s')}"]
        for label, value, unit in (
            ("region radius ≥", req.min_region, "m"),
            ("tracking error ≤", req.max_tracking_error, "m"),
            ("heading error ≤", req.max_heading_error_deg, "deg"),
        ):
            if value is not None:
                wanted.append(f"{label} {quantity(value, unit)}")
        rows.append(("requirements", "; ".join(wanted)))
        if self.plant is not None:
            rows.append(
                (
                    "plant",
                    "; ".join(
                        f"{n} ∈ [{decimal(lo)}, {decimal(hi)}]"
                        for n, lo, hi in self.plant.intervals
                    ),
                )
            )
        return html_table(rows, title=f"Spec {self.name}")


def unmet_preconditions(spec: Spec) -> list[str]:
    """What every certificate assumes of the case and this case does not give."""
    jump = spec.trajectory.velocity_jump()
    if jump is None:
        return []
    when, size = jump
    return [
        f"the reference velocity jumps by {size:.4g} (SI) at t = {when:g} s, where the aperiodic "
        "waypoint spline stops: the certificates cover the error dynamics while x2* is "
        "continuous, not the jump of e2 there (end the waypoints at rest to certify)"
    ]
