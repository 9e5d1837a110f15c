"""Control laws of the (3,0) omnidirectional robot as pure functions.

Three laws, each giving the wheel torques τ [N m] from the pose q = (x, y, φ), its rate q̇
(world frame) and the reference q_d, q̇_d, q̈_d (all arrays of shape (..., 3), vectorised over
the leading axes):

- :func:`passivity_torque`: the ETEDPOF controller (29) in the corrected form
  (docs/paper-errata.md#controller-29)

      τ = B⁻¹(φ) [D q̈_d + C(q̇_d) q̇_d − (I + K1) e1 − (R + K2) e2],

  with e1 = q − q_d, e2 = q̇ − q̇_d;
- :func:`corrected_computed_torque`: the computed-torque law (6) with its four
  corrections (docs/paper-errata.md#law-6)

      τ = B⁻¹(φ) [D q̈_d + C(q̇_d) q̇_d − K_p e1 − K_d e2 + C_r(q̇_d) q̇];

- :func:`classical_computed_torque`: the textbook computed torque
  (docs/methods/simulation.md#computed-torque)

      τ = B⁻¹(φ) [D (q̈_d − K_p e1 − K_d e2) + C(q̇) q̇],

  whose closed loop with model (4) is exactly ë1 = −K_p e1 − K_d e2.

For loops that call a law many times (simulation), :class:`PassivityLaw` and
:class:`ComputedTorqueLaw` hold the constants as floats once; the functions build them and call
them.  The heading enters e1 unwrapped (docs/paper-errata.md#controller-29): a wrapped
measurement must be unwrapped before it reaches these functions.

References
----------
[1] The paper, eqs. (4), (6), (29).
[2] docs/paper-errata.md, sections #model, #law-6 and #controller-29.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from omnicert.core.gains import Gains
from omnicert.core.model import RobotParameters, coriolis, input_matrix_inverse

__all__ = [
    "ComputedTorqueLaw",
    "PassivityLaw",
    "TorqueLaw",
    "classical_computed_torque",
    "coriolis_correction",
    "corrected_computed_torque",
    "feedforward_torque",
    "passivity_torque",
    "wheel_torques",
]

FloatArray = npt.NDArray[np.float64]


class TorqueLaw(Protocol):
    """A control law τ(q, q̇, q_d, q̇_d, q̈_d) [N m], vectorised over leading axes."""

    def torque(
        self,
        q: FloatArray,
        qdot: FloatArray,
        pose_ref: FloatArray,
        vel_ref: FloatArray,
        acc_ref: FloatArray,
    ) -> FloatArray:
        """Wheel torques (τ1, τ2, τ3) [N m], shape (..., 3)."""
        ...


def wheel_torques(robot: RobotParameters, q: FloatArray, force: FloatArray) -> FloatArray:
    """τ = B⁻¹(φ)·f: the wheel torques [N m] that produce the generalised force f (eq. 4)."""
    return _matvec(input_matrix_inverse(robot, np.asarray(q)[..., 2]), force)


def _matvec(m: FloatArray, v: FloatArray) -> FloatArray:
    """Batched m @ v for m of shape (..., 3, 3) and v of shape (..., 3)."""
    if m.ndim == 2 and v.ndim == 1:  # one state: a plain product is 5x faster than einsum
        single: FloatArray = m @ v
        return single
    out: FloatArray = np.einsum("...ij,...j->...i", m, v)
    return out


def coriolis_correction(a: float, vel_ref: npt.ArrayLike) -> FloatArray:
    """C_r(q̇_d) = a [[0, 0, 0], [0, 0, 0], [ẏ_d, −ẋ_d, 0]] of law (6), corrected [kg].

    Parameters
    ----------
    a
        a = 3 I_φ / (2 r²) [kg] (eq. (4)).
    vel_ref
        q̇_d [m/s, m/s, rad/s], shape (..., 3).

    Returns
    -------
    numpy.ndarray
        Shape (..., 3, 3).

    Notes
    -----
    The paper prints C_r(q_d) = (a/2)[[0, 0, 0], [0, 0, 0], [2y_d, −2x_d, 0]] with positions;
    docs/paper-errata.md#law-6 shows velocities are meant.  C_r(q̇_d) q̇_d = 0, so C_r(q̇_d) q̇ =
    C_r(q̇_d) e2: it cancels the non-skew part of the Coriolis linearisation.
    """
    v = np.asarray(vel_ref, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 2, 0] = a * v[..., 1]
    out[..., 2, 1] = -a * v[..., 0]
    return out


def _feedforward_force(
    inertia: FloatArray, a: float, vel_ref: FloatArray, acc_ref: FloatArray
) -> FloatArray:
    """D q̈_d + C(q̇_d)q̇_d: the generalised force that keeps model (4) on the reference."""
    return inertia * acc_ref + _matvec(coriolis(a, vel_ref), vel_ref)


class _WheelTorques:
    """τ = B⁻¹(φ)·force of a law with ``robot`` and ``force`` (eq. (4): D q̈ + C q̇ = B τ)."""

    __slots__ = ()
    robot: RobotParameters

    def force(
        self,
        q: FloatArray,
        qdot: FloatArray,
        pose_ref: FloatArray,
        vel_ref: FloatArray,
        acc_ref: FloatArray,
    ) -> FloatArray:
        """Generalised force B(φ)τ of the law [N, N, N m]."""
        raise NotImplementedError

    def torque(
        self,
        q: FloatArray,
        qdot: FloatArray,
        pose_ref: FloatArray,
        vel_ref: FloatArray,
        acc_ref: FloatArray,
    ) -> FloatArray:
        """τ = B⁻¹(φ) · :meth:`force` [N m]."""
        return wheel_torques(self.robot, q, self.force(q, qdot, pose_ref, vel_ref, acc_ref))


@dataclass(frozen=True, slots=True)
class PassivityLaw(_WheelTorques):
    """ETEDPOF controller (29) with its constants as floats (docs/paper-errata.md#controller-29).

    Attributes
    ----------
    robot
        The robot, for B⁻¹(φ) (docs/paper-errata.md#model, closed form).
    inertia
        Diagonal (d1, d1, d3) of D [kg, kg, kg m²].
    a
        a = 3 I_φ / (2 r²) [kg].
    position_gain
        I + K1, shape (3, 3) [N/m; N m/rad].
    velocity_gain
        R + K2, shape (3, 3) [N s/m; N m s/rad].
    """

    robot: RobotParameters
    inertia: FloatArray
    a: float
    position_gain: FloatArray
    velocity_gain: FloatArray

    @classmethod
    def from_gains(cls, robot: RobotParameters, gains: Gains) -> PassivityLaw:
        """Build the law from exact robot parameters and gains (converted to floats once)."""
        K1, K2, R = gains.as_float()
        return cls(
            robot=robot,
            inertia=np.diag(robot.inertia).copy(),
            a=float(robot.a),
            position_gain=np.eye(3) + K1,
            velocity_gain=R + K2,
        )

    def force(
        self,
        q: FloatArray,
        qdot: FloatArray,
        pose_ref: FloatArray,
        vel_ref: FloatArray,
        acc_ref: FloatArray,
    ) -> FloatArray:
        """Generalised force B(φ)τ = D q̈_d + C(q̇_d)q̇_d − (I+K1)e1 − (R+K2)e2 [N, N, N m]."""
        e1 = np.asarray(q, dtype=float) - pose_ref
        e2 = np.asarray(qdot, dtype=float) - vel_ref
        # v* − x1 − R x2 − K1 e1 − K2 e2 with v* = D q̈_d + C(q̇_d)q̇_d + q_d + R q̇_d
        # (docs/paper-errata.md#controller-29) collapses to this PD form.
        feedforward = _feedforward_force(self.inertia, self.a, vel_ref, acc_ref)
        return feedforward - e1 @ self.position_gain.T - e2 @ self.velocity_gain.T


@dataclass(frozen=True, slots=True)
class ComputedTorqueLaw(_WheelTorques):
    """Computed-torque laws with gains K_p, K_d as floats: classical or corrected (6).

    Attributes
    ----------
    robot
        The robot, for B⁻¹(φ).
    inertia
        Diagonal (d1, d1, d3) of D [kg, kg, kg m²].
    a
        a = 3 I_φ / (2 r²) [kg].
    kp
        K_p, shape (3, 3): [1/s²] for the classical law (it multiplies D), [N/m; N m/rad] for
        law (6).
    kd
        K_d, shape (3, 3): [1/s] for the classical law, [N s/m; N m s/rad] for law (6).
    classical
        True: τ = B⁻¹[D(q̈_d − K_p e1 − K_d e2) + C(q̇)q̇]
        (docs/methods/simulation.md#computed-torque);
        False: law (6) corrected (docs/paper-errata.md#law-6).
    """

    robot: RobotParameters
    inertia: FloatArray
    a: float
    kp: FloatArray
    kd: FloatArray
    classical: bool = True

    @classmethod
    def from_gains(
        cls,
        robot: RobotParameters,
        kp: npt.ArrayLike,
        kd: npt.ArrayLike,
        *,
        classical: bool = True,
    ) -> ComputedTorqueLaw:
        """Build the law; scalar ``kp``/``kd`` mean K_p = kp·I, K_d = kd·I."""
        return cls(
            robot=robot,
            inertia=np.diag(robot.inertia).copy(),
            a=float(robot.a),
            kp=_gain_matrix(kp),
            kd=_gain_matrix(kd),
            classical=classical,
        )

    @classmethod
    def critically_damped(cls, robot: RobotParameters, kp: float) -> ComputedTorqueLaw:
        """Classical law with K_p = kp·I [1/s²] and K_d = 2√kp·I [1/s].

        See docs/methods/simulation.md#computed-torque.  The closed loop ë1 + 2√kp ė1 + kp e1 = 0
        is critically damped in every channel, with the double pole −√kp [1/s].
        """
        return cls.from_gains(robot, kp, 2.0 * np.sqrt(kp), classical=True)

    def force(
        self,
        q: FloatArray,
        qdot: FloatArray,
        pose_ref: FloatArray,
        vel_ref: FloatArray,
        acc_ref: FloatArray,
    ) -> FloatArray:
        """Generalised force B(φ)τ of the law [N, N, N m]."""
        q = np.asarray(q, dtype=float)
        qdot = np.asarray(qdot, dtype=float)
        e1 = q - pose_ref
        e2 = qdot - vel_ref
        pd = e1 @ self.kp.T + e2 @ self.kd.T
        if self.classical:
            # D(q̈_d − K_p e1 − K_d e2) + C(q̇)q̇ (docs/methods/simulation.md#computed-torque).
            return self.inertia * (acc_ref - pd) + _matvec(coriolis(self.a, qdot), qdot)
        # Law (6) corrected: D q̈_d + C(q̇_d)q̇_d − K_p e1 − K_d e2 + C_r(q̇_d)q̇
        # (docs/paper-errata.md#law-6; the printed D q̇_d, C(q_d), C_r(q_d) are typos).
        return (
            _feedforward_force(self.inertia, self.a, vel_ref, acc_ref)
            - pd
            + _matvec(coriolis_correction(self.a, vel_ref), qdot)
        )


def _gain_matrix(k: npt.ArrayLike) -> FloatArray:
    m = np.asarray(k, dtype=float)
    if m.ndim == 0:
        return float(m) * np.eye(3)
    if m.shape == (3,):
        return np.diag(m)
    if m.shape == (3, 3):
        return m.copy()
    raise ValueError(
        f"a gain must be a scalar, a diagonal of 3 or a 3x3 matrix, got shape {m.shape}"
    )


def passivity_torque(
    robot: RobotParameters,
    gains: Gains,
    q: npt.ArrayLike,
    qdot: npt.ArrayLike,
    pose_ref: npt.ArrayLike,
    vel_ref: npt.ArrayLike,
    acc_ref: npt.ArrayLike,
) -> FloatArray:
    """Wheel torques of the ETEDPOF controller, eq. (29) [N m].

    τ = B⁻¹(φ) [D q̈_d + C(q̇_d) q̇_d − (I + K1) e1 − (R + K2) e2], e1 = q − q_d, e2 = q̇ − q̇_d.

    Parameters
    ----------
    robot
        Robot parameters (D, a, B(φ) of eq. (4)).
    gains
        K1, K2, R of eq. (29).
    q
        Pose (x, y, φ) [m, m, rad], φ unwrapped, shape (..., 3).
    qdot
        World-frame rate q̇ [m/s, m/s, rad/s], shape (..., 3).
    pose_ref, vel_ref, acc_ref
        q_d [m, m, rad], q̇_d [m/s, m/s, rad/s], q̈_d [m/s², m/s², rad/s²], shape (..., 3).

    Returns
    -------
    numpy.ndarray
        (τ1, τ2, τ3) [N m], shape (..., 3).

    Notes
    -----
    The paper writes (29) as τ = B⁻¹[−x1 − R x2 + v* − K1 e1 − K2 e2]; with the feed-forward
    v* = D q̈_d + C(q̇_d)q̇_d + q_d + R q̇_d it is the PD-plus-feed-forward form above
    (docs/paper-errata.md#controller-29).  The paper's "B_a⁻¹" is B⁻¹
    (docs/paper-errata.md#notation).
    """
    law = PassivityLaw.from_gains(robot, gains)
    return law.torque(*_arrays(q, qdot, pose_ref, vel_ref, acc_ref))


def feedforward_torque(
    robot: RobotParameters,
    q: npt.ArrayLike,
    vel_ref: npt.ArrayLike,
    acc_ref: npt.ArrayLike,
) -> FloatArray:
    """Open-loop torque τ* = B⁻¹(φ) [D q̈_d + C(q̇_d) q̇_d] (docs/paper-errata.md#controller-29) [N m].

    The torque every law above applies on the reference (zero error); ``q`` supplies φ.
    """
    qa = np.asarray(q, dtype=float)
    f = _feedforward_force(
        np.diag(robot.inertia),
        float(robot.a),
        np.asarray(vel_ref, dtype=float),
        np.asarray(acc_ref, dtype=float),
    )
    return _matvec(input_matrix_inverse(robot, qa[..., 2]), f)


def corrected_computed_torque(
    robot: RobotParameters,
    kp: npt.ArrayLike,
    kd: npt.ArrayLike,
    q: npt.ArrayLike,
    qdot: npt.ArrayLike,
    pose_ref: npt.ArrayLike,
    vel_ref: npt.ArrayLike,
    acc_ref: npt.ArrayLike,
) -> FloatArray:
    """Wheel torques of the computed-torque law (6), corrected (docs/paper-errata.md#law-6) [N m].

    τ = B⁻¹(φ) [D q̈_d + C(q̇_d) q̇_d − K_p e1 − K_d e2 + C_r(q̇_d) q̇].

    Parameters
    ----------
    robot
        Robot parameters.
    kp, kd
        K_p [N/m; N m/rad] and K_d [N s/m; N m s/rad]: scalars (times I), diagonals of 3, or
        3x3 matrices.
    q, qdot, pose_ref, vel_ref, acc_ref
        As in :func:`passivity_torque`.

    Returns
    -------
    numpy.ndarray
        (τ1, τ2, τ3) [N m], shape (..., 3).

    Notes
    -----
    Four slips of the printed (6) are corrected (docs/paper-errata.md#law-6): D q̇_d → D q̈_d,
    C(q_d) → C(q̇_d), C_r(q_d) → C_r(q̇_d) with velocities.  The closed loop is then
    D ë1 + [2C_a(q̇_d) + C_a(e2)] e2 + K_d e2 + K_p e1 = 0 with a skew bracket, so
    V_CT = ½e2ᵀDe2 + ½e1ᵀK_p e1 has V̇_CT = −e2ᵀK_d e2.  With K_p = I + K1 and K_d = R + K2
    it is (29) plus B⁻¹C_r(q̇_d)q̇ (docs/paper-errata.md#controller-29).
    """
    law = ComputedTorqueLaw.from_gains(robot, kp, kd, classical=False)
    return law.torque(*_arrays(q, qdot, pose_ref, vel_ref, acc_ref))


def classical_computed_torque(
    robot: RobotParameters,
    kp: npt.ArrayLike,
    kd: npt.ArrayLike,
    q: npt.ArrayLike,
    qdot: npt.ArrayLike,
    pose_ref: npt.ArrayLike,
    vel_ref: npt.ArrayLike,
    acc_ref: npt.ArrayLike,
) -> FloatArray:
    """Wheel torques of the classical computed-torque law [N m].

    τ = B⁻¹(φ) [D (q̈_d − K_p e1 − K_d e2) + C(q̇) q̇] (docs/methods/simulation.md#computed-torque).

    Parameters
    ----------
    robot
        Robot parameters.
    kp, kd
        K_p [1/s²] and K_d [1/s] (they multiply D): scalars (times I), diagonals of 3, or
        3x3 matrices.
    q, qdot, pose_ref, vel_ref, acc_ref
        As in :func:`passivity_torque`.

    Returns
    -------
    numpy.ndarray
        (τ1, τ2, τ3) [N m], shape (..., 3).

    Notes
    -----
    Exact feedback linearisation of model (4): with it, D q̈ + C(q̇)q̇ = B(φ)τ gives
    ë1 = −K_p e1 − K_d e2 for any reference (docs/methods/simulation.md#computed-torque).
    """
    law = ComputedTorqueLaw.from_gains(robot, kp, kd, classical=True)
    return law.torque(*_arrays(q, qdot, pose_ref, vel_ref, acc_ref))


def _arrays(*xs: npt.ArrayLike) -> tuple[FloatArray, ...]:
    return tuple(np.asarray(x, dtype=float) for x in xs)
