"""The right-hand side of one simulation: model (4) under a control law, in error coordinates.

docs/methods/simulation.md#model.  The state is y = (e1, e2, ∫‖e1,xy‖², ∫e13²) with
e1 = q − q_d(t), e2 = q̇ − q̇_d(t); its derivative is

    ė1 = e2,   ė2 = q̈ − q̈_d,   q̈ = D⁻¹ (B(φ)τ − C(q̇) q̇)   (model (4)),

with q = q_d + e1, q̇ = q̇_d + e2, the generalised force B(φ)τ of the law, and
C(q̇) q̇ = a φ̇ (ẏ, −ẋ, 0) (docs/paper-errata.md#model).  The model's D and a are the simulated
robot's; the law's own constants are the law's (they differ when the plant is not the model,
docs/methods/robust.md).

A :data:`Field` is one function ``field(e, pose, vel, acc)`` for two callers: the integrator's
stages, with Python lists (one state, e of 8 floats, the reference's rows of 3), and the dense
output's extra stages (:mod:`~omnicert.analyses.simulation.dop853`), with arrays of shape
(8, n) and (3, n) (n states at once).  It returns the 8 components of ẏ (floats, or arrays of
shape (n,)).  For law (29) and the classical computed-torque law with the robot's own wheels the
law and the model are written out in plain arithmetic (:func:`_passive`,
:func:`_computed_torque`: the laws' ``force`` of :mod:`omnicert.core.controller`, term for
term), which serves both callers without any array set-up (about 1 µs a call, against 20 µs
through the laws' array code); any other law goes through its own ``force`` or ``torque``
(:func:`_through_law`).  Only the error e1 enters law (29) and model (4), never q itself, so
the fused forms use e1 where the laws compute (q_d + e1) − q_d: the same number to within
eps·|q_d|, far below the integration's atol.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from omnicert.core.controller import ComputedTorqueLaw, PassivityLaw, TorqueLaw
from omnicert.core.model import RobotParameters, input_matrix

__all__ = ["Field", "field_for"]

#: ẏ = field(e, pose, vel, acc) (module docstring): the 8 components of ẏ.
Field = Callable[[Any, Any, Any, Any], Sequence[Any]]


def _same_wheels(model: RobotParameters, robot: RobotParameters) -> bool:
    """Whether B(φ) of the law's model and of the simulated robot are the same matrix."""
    return bool(
        model.wheel_radius == robot.wheel_radius and model.wheel_distance == robot.wheel_distance
    )


def _robot_constants(robot: RobotParameters) -> tuple[float, float, float, float]:
    """(d1, d2, d3, a) of model (4) as floats [kg, kg, kg m², kg]."""
    d1, d2, d3 = np.diag(robot.inertia).tolist()
    return d1, d2, d3, float(robot.a)


def _passive(robot: RobotParameters, law: PassivityLaw) -> Field:
    """Model (4) under law (29), the law's force B(φ)τ written out (its :meth:`force`)."""
    p11, p12, p13, p21, p22, p23, p31, p32, p33 = law.position_gain.ravel().tolist()
    k11, k12, k13, k21, k22, k23, k31, k32, k33 = law.velocity_gain.ravel().tolist()
    l1, l2, l3 = law.inertia.tolist()
    la = float(law.a)
    d1, d2, d3, a = _robot_constants(robot)

    def field(e: Any, pose: Any, vel: Any, acc: Any) -> tuple[Any, ...]:
        del pose  # law (29) and model (4) depend on q only through e1
        e11, e12, e13, e21, e22, e23 = e[0], e[1], e[2], e[3], e[4], e[5]
        vx, vy, vw = vel[0], vel[1], vel[2]
        ax, ay, aw = acc[0], acc[1], acc[2]
        # Law (29): B(φ)τ = D q̈_d + C(q̇_d) q̇_d − (I + K1) e1 − (R + K2) e2.
        f1 = (
            l1 * ax
            + la * vw * vy
            - (p11 * e11 + p12 * e12 + p13 * e13)
            - (k11 * e21 + k12 * e22 + k13 * e23)
        )
        f2 = (
            l2 * ay
            - la * vw * vx
            - (p21 * e11 + p22 * e12 + p23 * e13)
            - (k21 * e21 + k22 * e22 + k23 * e23)
        )
        f3 = l3 * aw - (p31 * e11 + p32 * e12 + p33 * e13) - (k31 * e21 + k32 * e22 + k33 * e23)
        # Model (4): q̈ = D⁻¹ (B(φ)τ − C(q̇) q̇), C(q̇) q̇ = a φ̇ (ẏ, −ẋ, 0); ė2 = q̈ − q̈_d.
        spin = a * (vw + e23)
        return (
            e21,
            e22,
            e23,
            (f1 - spin * (vy + e22)) / d1 - ax,
            (f2 + spin * (vx + e21)) / d2 - ay,
            f3 / d3 - aw,
            e11 * e11 + e12 * e12,
            e13 * e13,
        )

    return field


def _computed_torque(robot: RobotParameters, law: ComputedTorqueLaw) -> Field:
    """Model (4) under the classical computed-torque law, its force written out (its ``force``)."""
    p11, p12, p13, p21, p22, p23, p31, p32, p33 = law.kp.ravel().tolist()
    k11, k12, k13, k21, k22, k23, k31, k32, k33 = law.kd.ravel().tolist()
    l1, l2, l3 = law.inertia.tolist()
    la = float(law.a)
    d1, d2, d3, a = _robot_constants(robot)

    def field(e: Any, pose: Any, vel: Any, acc: Any) -> tuple[Any, ...]:
        del pose
        e11, e12, e13, e21, e22, e23 = e[0], e[1], e[2], e[3], e[4], e[5]
        vx, vy, vw = vel[0], vel[1], vel[2]
        ax, ay, aw = acc[0], acc[1], acc[2]
        x, y, w = vx + e21, vy + e22, vw + e23
        # B(φ)τ = D (q̈_d − K_p e1 − K_d e2) + C(q̇) q̇ (docs/methods/simulation.md#computed-torque).
        lw = la * w
        f1 = l1 * (ax - (p11 * e11 + p12 * e12 + p13 * e13) - (k11 * e21 + k12 * e22 + k13 * e23))
        f2 = l2 * (ay - (p21 * e11 + p22 * e12 + p23 * e13) - (k21 * e21 + k22 * e22 + k23 * e23))
        f3 = l3 * (aw - (p31 * e11 + p32 * e12 + p33 * e13) - (k31 * e21 + k32 * e22 + k33 * e23))
        f1 = f1 + lw * y
        f2 = f2 - lw * x
        # Model (4), as in _passive.
        spin = a * w
        return (
            e21,
            e22,
            e23,
            (f1 - spin * y) / d1 - ax,
            (f2 + spin * x) / d2 - ay,
            f3 / d3 - aw,
            e11 * e11 + e12 * e12,
            e13 * e13,
        )

    return field


def _through_law(robot: RobotParameters, law: TorqueLaw) -> Field:
    """Model (4) under any law, through its generalised force (or its torques and B(φ)).

    The two laws of :mod:`omnicert.core.controller` state their generalised force, of which
    their torque is τ = B⁻¹(φ)·force (eq. (4); B⁻¹ in the closed form of the paper-errata page,
    tested against B(φ) in tests/test_model.py), so B(φ)τ is that force when the law's wheel
    geometry is the robot's; a plant with other wheels (r, L) scales it
    (docs/methods/robust.md), and then, as for any other law, B(φ)τ is B(φ) of eq. (4) times
    the law's torques.
    """
    d1, d2, d3, a = _robot_constants(robot)
    inertia = np.array([d1, d2, d3])
    own = isinstance(law, PassivityLaw | ComputedTorqueLaw) and _same_wheels(law.robot, robot)

    def force(q: Any, qd: Any, pose: Any, vel: Any, acc: Any) -> Any:
        if own:
            return law.force(q, qd, pose, vel, acc)  # type: ignore[attr-defined]
        tau = np.asarray(law.torque(q, qd, pose, vel, acc), dtype=float)
        return np.einsum("...ij,...j->...i", input_matrix(robot, q[..., 2]), tau)

    def field(e: Any, pose: Any, vel: Any, acc: Any) -> Sequence[Any]:
        y = np.asarray(e, dtype=float)
        # Rows → the law's layout: states along the leading axis, (x, y, φ) along the last.
        p, v, c = (np.asarray(x, dtype=float).T for x in (pose, vel, acc))
        e1, e2 = y[:3].T, y[3:6].T
        q, qd = p + e1, v + e2
        f = np.asarray(force(q, qd, p, v, c), dtype=float)
        spin = a * qd[..., 2]
        qdd = np.stack(
            [
                (f[..., 0] - spin * qd[..., 1]) / inertia[0],
                (f[..., 1] + spin * qd[..., 0]) / inertia[1],
                f[..., 2] / inertia[2],
            ],
            axis=-1,
        )
        de2 = qdd - c
        return (
            y[3],
            y[4],
            y[5],
            de2[..., 0],
            de2[..., 1],
            de2[..., 2],
            y[0] * y[0] + y[1] * y[1],
            y[2] * y[2],
        )

    return field


def field_for(robot: RobotParameters, law: TorqueLaw) -> Field:
    """The right-hand side of model (4) under ``law`` (module docstring)."""
    if isinstance(law, PassivityLaw) and _same_wheels(law.robot, robot):
        return _passive(robot, law)
    if isinstance(law, ComputedTorqueLaw) and law.classical and _same_wheels(law.robot, robot):
        return _computed_torque(robot, law)
    return _through_law(robot, law)
