"""The sensor tip's own dynamics (seed 004 eq 2-6) and its least-squares identification.

The force sensor feels, besides the contact, the gravity and inertial load of
everything beyond its measuring plane (the paper's "sensor tip": mass ``m``, centre of
mass ``l_g`` along the tip axis, inertia ``I``) and a constant bias. In the sensor frame
(``x_s``, ``y_s`` along the tip, ``z_s = x_s x y_s``), with ``a = [a_x, a_y]`` the sensor
origin's acceleration resolved in that frame (eq 3 with ``G = P_s + l_g y_s``), the
tip's load on the sensor is, from Newton-Euler about the sensor origin (eq 5):

    f_x   = b_x   + m (g sin phi - a_x)      - (m l_g) phidd
    f_y   = b_y   - m (g cos phi + a_y)      + (m l_g) phid^2
    tau_z = b_tau + I phidd + (m l_g) (a_x - g sin phi)

with ``I`` the inertia about the sensor origin. This is linear in
``theta = [b_x, b_y, b_tau, m, I, m l_g]``: ``f0 = Phi theta`` with the 3x6 regressor
``Phi``. The signs differ from the extracted eq 5 because the extraction lost the
paper's axis orientation; these are derived for the frame documented in
``urdf/smart3s2.urdf`` and checked against Pinocchio's spatial Newton-Euler in the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from interact.chain_kernel import FrameKinematics
from interact.errors import ConfigurationError
from interact.estimation._least_squares import channel_rms, fit_scaled
from interact.robot import Robot

__all__ = [
    "THETA_NAMES",
    "TipDynamics",
    "TipMotion",
    "TipMotionMap",
    "identify_tip_dynamics",
    "tip_motion",
    "tip_regressor",
]

GRAVITY = 9.81
THETA_NAMES = ("bias_x", "bias_y", "bias_tau", "m", "I", "m_lg")
# Where FrameKinematics.out holds the sensor frame's velocity and classical acceleration.
_VX, _AX = FrameKinematics.VELOCITY, FrameKinematics.ACCELERATION


@dataclass(frozen=True)
class TipMotion:
    """The motion quantities the regressor needs, for one or many samples.

    Attributes:
        acceleration: Sensor-origin acceleration ``[a_x, a_y]`` in the sensor frame
            (m/s^2), shape ``(..., 2)``.
        phi: Tip angle (rad), ``(...)``.
        phid: Its rate (rad/s).
        phidd: Its acceleration (rad/s^2).
    """

    acceleration: np.ndarray
    phi: np.ndarray
    phid: np.ndarray
    phidd: np.ndarray


class TipMotionMap:
    """The motion quantities of eq 3-5 at the sensor frame, one sample at a time, compiled.

    One call of :class:`~interact.chain_kernel.FrameKinematics` (held to Pinocchio's
    frame kinematics in the tests); nothing is validated (a control loop calls it every
    force sample with the arrays it was given).

    Args:
        robot: The model (the controller's nominal one online).
        sensor_frame: The measuring frame.
    """

    def __init__(self, robot: Robot, sensor_frame: str = "sensor"):
        self.frame_id = robot.frame_id(sensor_frame)
        self._kinematics = FrameKinematics(robot.model, self.frame_id)

    def values(
        self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
    ) -> tuple[tuple[float, float], float, float, float]:
        """``((a_x, a_y), phi, phid, phidd)`` at one ``(q, dq, ddq)``: see :class:`TipMotion`.

        The sensor origin's classical acceleration (eq 3, so ``Jdot qdot`` is included)
        resolved in the sensor frame; ``phi = q1 + ... + qn``.
        """
        motion = self._kinematics.compute(q, dq, ddq, False).tolist()
        r00, r01, _, r10, r11, _, r20, r21, _ = motion[:9]
        lx, ly, lz = motion[_AX], motion[_AX + 1], motion[_AX + 2]
        # R^T a: the acceleration in the sensor frame (its x and y).
        a_x = r00 * lx + r10 * ly + r20 * lz
        a_y = r01 * lx + r11 * ly + r21 * lz
        return (a_x, a_y), sum(q.tolist()), motion[_VX + 4], motion[_AX + 4]


def tip_motion(
    robot: Robot,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    sensor_frame: str = "sensor",
) -> TipMotion:
    """Sensor-frame acceleration and tip angle rates from joint motion (:class:`TipMotionMap`).

    Uses the classical acceleration of the sensor frame (eq 3), so ``Jdot qdot`` is
    included. Accepts one sample (vectors) or many (arrays of shape ``(N, nv)``).

    Args:
        robot: The model (the controller's nominal one online).
        q: Joint positions (rad), one sample ``(nv,)`` or many ``(N, nv)``.
        dq: Joint velocities (rad/s), same shape.
        ddq: Joint accelerations (rad/s^2), same shape.
        sensor_frame: The measuring frame.
    """
    q2, dq2, ddq2 = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, ddq))
    motion_map = TipMotionMap(robot, sensor_frame)
    count = len(q2)
    acceleration = np.empty((count, 2))
    phi, phid, phidd = np.empty(count), np.empty(count), np.empty(count)
    for k in range(count):
        acceleration[k], phi[k], phid[k], phidd[k] = motion_map.values(q2[k], dq2[k], ddq2[k])
    if np.ndim(q) == 1:
        return TipMotion(acceleration[0], phi[0], phid[0], phidd[0])
    return TipMotion(acceleration, phi, phid, phidd)


def tip_regressor(motion: TipMotion, gravity: float = GRAVITY) -> np.ndarray:
    """Return the regressor ``Phi`` of eq 5-6: ``f0 = Phi theta``; shape ``(..., 3, 6)``."""
    a_x, a_y = motion.acceleration[..., 0], motion.acceleration[..., 1]
    phi, phid, phidd = motion.phi, motion.phid, motion.phidd
    sin, cos = np.sin(phi), np.cos(phi)
    shape = np.shape(phi)
    regressor = np.zeros(shape + (3, 6))
    regressor[..., 0, 0] = 1.0
    regressor[..., 0, 3] = gravity * sin - a_x
    regressor[..., 0, 5] = -phidd
    regressor[..., 1, 1] = 1.0
    regressor[..., 1, 3] = -(gravity * cos + a_y)
    regressor[..., 1, 5] = phid**2
    regressor[..., 2, 2] = 1.0
    regressor[..., 2, 4] = phidd
    regressor[..., 2, 5] = a_x - gravity * sin
    return regressor


@dataclass(frozen=True)
class TipDynamics:
    """Identified tip parameters ``theta_LS`` and the compensation of eq 6.

    Attributes:
        theta: ``[b_x (N), b_y (N), b_tau (N m), m (kg), I (kg m^2), m l_g (kg m)]``.
        residual_rms: RMS of the fit residual per channel (N, N, N m).
        condition: Condition number of the scaled regressor (identifiability).
    """

    theta: np.ndarray
    residual_rms: np.ndarray
    condition: float
    _theta: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        theta = np.asarray(self.theta, dtype=float)
        if theta.shape != (6,) or not np.all(np.isfinite(theta)):
            raise ConfigurationError("theta", theta, f"must be 6 finite numbers {THETA_NAMES}")
        object.__setattr__(self, "_theta", tuple(theta.tolist()))

    @property
    def parameters(self) -> dict[str, float]:
        """``theta`` by name."""
        return {name: float(value) for name, value in zip(THETA_NAMES, self.theta, strict=True)}

    def predict(self, motion: TipMotion) -> np.ndarray:
        """``f0_hat = Phi theta_LS``: the tip's own load (N, N, N m)."""
        return tip_regressor(motion) @ self.theta

    def compensate(self, wrench: np.ndarray, motion: TipMotion) -> np.ndarray:
        """``fc_hat = f - Phi theta_LS`` (eq 6): the contact part of a sensor reading."""
        return np.asarray(wrench, dtype=float) - self.predict(motion)

    def compensate_values(
        self,
        wrench: list[float],
        acceleration: tuple[float, float],
        phi: float,
        phid: float,
        phidd: float,
        gravity: float = GRAVITY,
    ) -> tuple[float, float, float]:
        """:meth:`compensate` for one sample on floats: eq 5 written out, then eq 6.

        Args:
            wrench: ``[f_x, f_y, tau_z]`` read by the sensor (N, N, N m).
            acceleration: ``(a_x, a_y)``, the sensor origin's acceleration in its frame.
            phi: The tip angle (rad).
            phid: Its rate (rad/s).
            phidd: Its acceleration (rad/s^2).
            gravity: ``g`` (m/s^2).
        """
        b_x, b_y, b_tau, m, inertia, m_lg = self._theta
        a_x, a_y = acceleration
        sin, cos = math.sin(phi), math.cos(phi)
        # eq 5: the tip's own load f0 = Phi theta
        load_x = b_x + (gravity * sin - a_x) * m - phidd * m_lg
        load_y = b_y - (gravity * cos + a_y) * m + phid * phid * m_lg
        load_tau = b_tau + phidd * inertia + (a_x - gravity * sin) * m_lg
        return wrench[0] - load_x, wrench[1] - load_y, wrench[2] - load_tau  # eq 6


def identify_tip_dynamics(wrenches: np.ndarray, motion: TipMotion) -> TipDynamics:
    """Least-squares ``theta_LS`` from free-space samples (no contact), eq 5-6.

    Stacks ``f_k = Phi_k theta`` over the samples and solves it with each column scaled
    to unit norm (so the condition number reflects the excitation, not the units).

    Args:
        wrenches: Sensor readings ``(N, 3)`` taken in free space.
        motion: The matching motion samples (arrays of length N).

    Raises:
        ConfigurationError: Too few samples, non-finite data, or an excitation too
            poor to identify every parameter (condition number above 1e6).
    """
    wrenches = np.asarray(wrenches, dtype=float)
    if wrenches.ndim != 2 or wrenches.shape[1] != 3 or len(wrenches) < 6:
        raise ConfigurationError("wrenches", wrenches.shape, "must be (N, 3) with N >= 6")
    lengths = {np.size(v) for v in (motion.phi, motion.phid, motion.phidd)}
    if np.shape(motion.acceleration) != (len(wrenches), 2) or lengths != {len(wrenches)}:
        raise ConfigurationError(
            "motion", sorted(lengths), f"needs one sample per wrench ({len(wrenches)})"
        )
    fit = fit_scaled(
        tip_regressor(motion), wrenches, THETA_NAMES, "excite phi, phidd and the acceleration"
    )
    theta, condition = fit.theta, fit.condition
    per_channel = channel_rms(fit, theta, 3)
    return TipDynamics(theta=theta, residual_rms=per_channel, condition=condition)
