"""The real robot as a box of parameters beside the controller's nominal model (``plant:``).

Controller (29) is built from the nominal ``robot:`` parameters (D̂, Ĉ, B̂); the robot it
drives may differ.  ``plant:`` gives each uncertain physical parameter as an interval; a
parameter left out is exact (the nominal value).  This module holds that box and the exact
reduction of every robot in it to the three numbers that enter the error dynamics
(docs/methods/robust.md, "The mismatch dynamics"):

    B(φ) B̂⁻¹(φ) = Λ = diag(r̂/r, r̂/r, r̂L/(rL̂))   (constant, whatever φ),

so the closed loop is D′ė2 = … with the *effective* inertia D′ = Λ⁻¹D and Coriolis factor
a′ = (r/r̂)a: with e2 = q̇ − x2*,

    D′ė2 = −(I + K1)e1 − (R + K2 − a′G(x2* + e23ê3))e2 + w,
    w = (D̂ − D′)ẍ2* + (â − a′)x23*(x22*, −x21*, 0).

The effective parameters of every robot of the box lie in the polytope whose vertices are the
corners of the box of (m′, a′, d3′), m′ = d1′ − a′, taken in the coordinates (p1, g, p3) =
(1/d1′, a′/d1′, 1/d3′) in which the error matrix and the disturbance D′⁻¹w are affine
(:meth:`ParameterBox.effective_vertices`).

References
----------
[1] The paper, eq. (4) (model) and eq. (29) (law).
[2] docs/methods/robust.md: the derivation, tested in tests/test_mismatch_symbolic.py.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from omnicert.core.model import RobotParameters

__all__ = [
    "PLANT_PARAMETERS",
    "EffectiveParameters",
    "ParameterBox",
    "effective_parameters",
]

#: The robot parameters ``plant:`` may give as intervals.  δ (``wheel_angle_deg``) may not: the
#: model's D is constant only at δ = 30° (docs/paper-errata.md), so δ is exact.
PLANT_PARAMETERS = ("mass", "yaw_inertia", "wheel_inertia", "wheel_radius", "wheel_distance")


@dataclass(frozen=True, slots=True)
class EffectiveParameters:
    """The numbers of the error dynamics of one (possibly virtual) robot, exact.

    Attributes
    ----------
    d1
        d1′ = (r/r̂) d1, the effective planar inertia [kg].
    a
        a′ = (r/r̂) a = 3 I_φ / (2 r r̂) [kg].
    d3
        d3′ = (r L̂ / (r̂ L)) d3, the effective yaw inertia [kg m²].
    """

    d1: Fraction
    a: Fraction
    d3: Fraction

    def robot(self, nominal: RobotParameters) -> RobotParameters:
        """A :class:`RobotParameters` with these d1, a, d3 and the nominal r, L.

        Its ``yaw_inertia`` may be negative for a virtual vertex (only d1, a, d3 matter to
        the error dynamics, which is all it is used for).
        """
        r, L = nominal.wheel_radius, nominal.wheel_distance
        wheel_inertia = self.a * 2 * r * r / 3
        return RobotParameters(
            mass=self.d1 - self.a,
            yaw_inertia=self.d3 - 2 * self.a * L * L,
            wheel_inertia=wheel_inertia,
            wheel_radius=r,
            wheel_distance=L,
            wheel_angle_deg=nominal.wheel_angle_deg,
        )

    @property
    def coordinates(self) -> tuple[Fraction, Fraction, Fraction]:
        """(p1, g, p3) = (1/d1′, a′/d1′, 1/d3′), in which A and D′⁻¹w are affine."""
        return 1 / self.d1, self.a / self.d1, 1 / self.d3


def effective_parameters(plant: RobotParameters, nominal: RobotParameters) -> EffectiveParameters:
    """D′ = Λ⁻¹D and a′ = (r/r̂)a of a real robot driven by the nominal law (module docstring)."""
    ratio = plant.wheel_radius / nominal.wheel_radius
    arm = nominal.wheel_distance / plant.wheel_distance
    return EffectiveParameters(d1=ratio * plant.d1, a=ratio * plant.a, d3=ratio * arm * plant.d3)


@dataclass(frozen=True, slots=True)
class ParameterBox:
    """The box of real robots: an interval per physical parameter, exact.

    Attributes
    ----------
    nominal
        The controller's model (``robot:``).
    intervals
        (name, lo, hi) for each parameter ``plant:`` gives, in :data:`PLANT_PARAMETERS` order;
        lo ≤ nominal ≤ hi, lo > 0 (validated in :mod:`omnicert.load`).  A zero-width interval
        is allowed.
    """

    nominal: RobotParameters
    intervals: tuple[tuple[str, Fraction, Fraction], ...]

    def bounds(self, name: str) -> tuple[Fraction, Fraction]:
        """(lo, hi) of one parameter; a parameter not in ``plant:`` is exact."""
        for n, lo, hi in self.intervals:
            if n == name:
                return lo, hi
        value: Fraction = getattr(self.nominal, name)
        return value, value

    @property
    def uncertain(self) -> tuple[str, ...]:
        """Names of the parameters with a positive width."""
        return tuple(n for n, lo, hi in self.intervals if hi > lo)

    @property
    def is_point(self) -> bool:
        """Whether every interval has zero width (the plant is the nominal model)."""
        return not self.uncertain

    def robot(self, values: dict[str, Fraction]) -> RobotParameters:
        """The physical robot with the given values, the nominal ones elsewhere."""
        fields = {n: values.get(n, getattr(self.nominal, n)) for n in PLANT_PARAMETERS}
        return RobotParameters(**fields, wheel_angle_deg=self.nominal.wheel_angle_deg)

    def corners(self) -> list[RobotParameters]:
        """The 2^k corner robots of the box (k uncertain parameters), in a fixed order."""
        names = self.uncertain
        out = []
        for pick in itertools.product((0, 1), repeat=len(names)):
            out.append(self.robot({n: self.bounds(n)[p] for n, p in zip(names, pick, strict=True)}))
        return out

    def samples(self, count: int, seed: int) -> list[RobotParameters]:
        """``count`` robots drawn uniformly from the box (numpy's PCG64 with ``seed``)."""
        rng = np.random.default_rng(seed)
        names = self.uncertain
        out = []
        for _ in range(count):
            u = rng.random(len(names))
            values = {}
            for n, x in zip(names, u, strict=True):
                lo, hi = self.bounds(n)
                values[n] = lo + (hi - lo) * Fraction(float(x))
            out.append(self.robot(values))
        return out

    def effective_box(
        self,
    ) -> tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction], tuple[Fraction, Fraction]]:
        """Exact bounds of m′ = (r/r̂)M_p, a′ = 3I_φ/(2 r r̂) and d3′ over the box.

        d3′ = (r L̂/(r̂ L)) I_p + 3 I_φ L L̂/(r r̂) is a sum of two terms, each monotone in every
        parameter, so the sum of their bounds holds it (an enclosure; exact when r and L are).
        """
        r_hat, L_hat = self.nominal.wheel_radius, self.nominal.wheel_distance
        m_lo, m_hi = self.bounds("mass")
        ip_lo, ip_hi = self.bounds("yaw_inertia")
        i_lo, i_hi = self.bounds("wheel_inertia")
        r_lo, r_hi = self.bounds("wheel_radius")
        l_lo, l_hi = self.bounds("wheel_distance")
        mass = (r_lo * m_lo / r_hat, r_hi * m_hi / r_hat)
        a = (3 * i_lo / (2 * r_hi * r_hat), 3 * i_hi / (2 * r_lo * r_hat))
        d3 = (
            r_lo * L_hat * ip_lo / (r_hat * l_hi) + 3 * i_lo * l_lo * L_hat / (r_hi * r_hat),
            r_hi * L_hat * ip_hi / (r_hat * l_lo) + 3 * i_hi * l_hi * L_hat / (r_lo * r_hat),
        )
        return mass, a, d3

    def effective_vertices(self) -> list[EffectiveParameters]:
        """Vertices of a polytope in (p1, g, p3) holding every robot's effective parameters.

        For m′, a′ > 0 the map (m′, a′) ↦ (p1, g) = (1/(m′+a′), a′/(m′+a′)) sends the lines
        m′ = c and a′ = c to the lines g = 1 − c·p1 and g = c·p1, so the image of the box
        [m′] × [a′] is exactly the quadrilateral {a′_lo p1 ≤ g ≤ a′_hi p1, 1 − m′_hi p1 ≤ g ≤
        1 − m′_lo p1}: the convex hull of the images of its four corners.  p3 = 1/d3′ ranges over
        an interval, so the product (8 vertices, fewer when some widths are 0) holds every
        robot of the box.  A zero-width box gives the nominal model as its only vertex.
        """
        (m_lo, m_hi), (a_lo, a_hi), (d_lo, d_hi) = self.effective_box()
        out: list[EffectiveParameters] = []
        for m in sorted({m_lo, m_hi}):
            for a in sorted({a_lo, a_hi}):
                for d3 in sorted({d_lo, d_hi}):
                    out.append(EffectiveParameters(d1=m + a, a=a, d3=d3))
        return out
