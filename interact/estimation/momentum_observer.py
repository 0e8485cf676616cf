"""The generalised momentum observer: external joint torques without acceleration.

De Luca & Mattone, "Actuator failure detection and isolation using generalized
momenta", ICRA 2003 (seed 003's ref [11]), and De Luca, Albu-Schaeffer, Haddadin &
Hirzinger, "Collision detection and safe reaction with the DLR-III lightweight
manipulator arm", IROS 2006. With ``p = M(q) qdot`` the generalised momentum, the robot
obeys ``pdot = tau + C(q, qdot)^T qdot - g(q) + tau_ext`` (the ``Mdot - 2 C`` skew
symmetry), so the residual, as both papers define it (we cite no equation number: the
papers' text was not available to check it),

    r(t) = K_O [ p(t) - p(0) - int_0^t (tau + C^T qdot - g + r) ds ]

obeys ``rdot = K_O (tau_ext - r)``: a first-order filter, per joint, of the unknown
torque, with time constant ``1 / K_O`` and unit gain. ``M``, ``C`` and ``g`` come from
Pinocchio (``crba``, ``computeCoriolisMatrix``, ``computeGeneralizedGravity``) on the
observer's own nominal :class:`~interact.robot.Robot` and its own ``pin.Data``.

For one joint with gravity left out of the model, ``C = 0`` and the residual is eq 9-10
of seed 003 (Borghesan & Melchiorri): ``phat_dot = f_k + L (p - phat)``,
``f_d = L (p - phat)``, which then estimates gravity along with friction (sec 3.3:
"its contribution is constant and it is automatically estimated").

The observer sees every torque its model lacks: contact, but also joint friction. Pass
the nominal friction model (``friction``) to subtract it while the joints slide; a
joint that sticks carries a friction torque no model can know (anything inside the
friction cone), which the residual then reports as external.

:func:`wrench_from_residual` and :func:`planar_wrench_from_residual` map the residual to
a wrench at a frame through the Jacobian transpose's (damped) pseudo-inverse.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from interact.errors import ConfigurationError, check_nonnegative
from interact.robot import Robot

__all__ = ["MomentumObserver", "planar_wrench_from_residual", "wrench_from_residual"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

FrictionTorque = Callable[[np.ndarray], np.ndarray]
"""``qdot (rad/s or m/s) -> friction torque (N m or N)``, positive along positive qdot."""


class MomentumObserver:
    """Residual ``r`` of the generalised momentum (De Luca & Mattone 2003).

    Discretised with the rectangle rule at the update period ``dt``: the integral
    advances by ``dt (tau_(k-1) + C_(k-1)^T qdot_(k-1) - g_(k-1) - tau_f,(k-1) + r_(k-1))``,
    then ``r_k = K_O (p_k - p_0 - I_k)``. For a constant external torque the residual
    then obeys ``r_k = (1 - K_O dt) r_(k-1) + K_O dt tau_ext``, the exact sampled form of
    ``rdot = K_O (tau_ext - r)`` to first order in ``K_O dt``; it is stable for
    ``K_O dt < 2`` and monotone for ``K_O dt <= 1``.

    Args:
        robot: The observer's nominal model (its own ``pin.Data`` is created).
        gain: ``K_O`` (1/s), a scalar or one value per joint, each > 0: the bandwidth
            (rad/s) of the estimate (seed 003's ``L``).
        gravity: Model gravity (``g(q)`` in the integrand). False estimates it as part
            of the residual, as seed 003's slider observer does (sec 3.3).
        friction: Optional nominal joint friction ``qdot -> tau_f`` subtracted from the
            applied torque, so that the residual estimates only the rest.

    Raises:
        ConfigurationError: A gain that is not finite and > 0, or of the wrong size.
    """

    def __init__(
        self,
        robot: Robot,
        gain: float | np.ndarray,
        gravity: bool = True,
        friction: FrictionTorque | None = None,
    ):
        try:
            gains = np.asarray(gain, dtype=float)
        except (TypeError, ValueError):
            raise ConfigurationError("gain", gain, "must be a number or an array (1/s)") from None
        if gains.ndim == 0:
            gains = np.full(robot.nv, float(gains))
        if gains.shape != (robot.nv,) or not np.all(np.isfinite(gains)) or np.any(gains <= 0.0):
            raise ConfigurationError(
                "gain", gain, f"must be finite and > 0, a scalar or {robot.nv} values (1/s)"
            )
        self.robot = robot
        self.model = robot.model
        self.data = robot.make_data()
        self.gain = gains
        self.gravity = bool(gravity)
        self.friction = friction
        self._checked_dt = math.nan  # the dt whose stability bound was checked last
        self._below = np.tril_indices(robot.nv, -1)  # CRBA fills the upper triangle only
        self.reset(robot.neutral(), np.zeros(robot.nv))

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Start at ``(q, qdot)``: ``p(0) = M(q) qdot``, integral and residual zero.

        Raises:
            ModelError: ``q`` or ``qd`` not numeric, of the wrong size or not finite.
        """
        q = self.robot.check_configuration(q, "q")
        qd = self.robot.check_velocity(qd, "qd")
        self._initial_momentum = self._momentum(q, qd)
        self._integral = np.zeros(self.robot.nv)
        self._residual = np.zeros(self.robot.nv)
        self._drift = self._integrand_terms(q, qd)
        self._torque = np.zeros(self.robot.nv)

    @property
    def residual(self) -> np.ndarray:
        """The latest residual ``r`` (N m per revolute joint, N per prismatic joint)."""
        return self._residual.copy()

    def _momentum(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``p = M(q) qdot`` (Pinocchio's CRBA, upper triangle mirrored)."""
        M = pin.crba(self.model, self.data, q).copy()
        M[self._below] = M.T[self._below]
        return np.asarray(M @ qd, dtype=float)

    def _integrand_terms(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``C(q, qdot)^T qdot - g(q) - tau_f(qdot)``: the model's part of ``pdot``."""
        C = pin.computeCoriolisMatrix(self.model, self.data, q, qd)
        terms = np.asarray(C.T @ qd, dtype=float)
        if self.gravity:
            terms = terms - pin.computeGeneralizedGravity(self.model, self.data, q)
        if self.friction is not None:
            terms = terms - np.asarray(self.friction(qd), dtype=float)
        return terms

    def update(self, dt: float, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Advance one period and return the residual ``r`` (N m or N per joint).

        Args:
            dt: Time since the previous update (s), with ``K_O dt < 2``.
            q: Joint positions now (rad or m).
            qd: Joint velocities now (rad/s or m/s).
            tau: The joint torques applied over the period that just ended (N m or N):
                what the actuators really gave (after saturation), plus any measured
                external torque the residual should not report.

        A sample with NaN or infinite values is not used: the integral advances with
        the previous period's terms and the residual holds, so a faulty sensor never
        turns into a NaN estimate.

        Raises:
            ConfigurationError: ``dt`` negative, or so long that ``K_O dt >= 2``.
            ModelError: ``q``, ``qd`` or ``tau`` not numeric or of the wrong size (the
                observer is then left as it was).
        """
        if dt != self._checked_dt:
            check_nonnegative("dt", dt)
            if np.any(self.gain * dt >= 2.0):
                raise ConfigurationError(
                    "dt", dt, f"makes the observer unstable: needs gain * dt < 2 (gain {self.gain})"
                )
            self._checked_dt = dt
        q = self._vector(q, "q", self.robot.nq)
        qd = self._vector(qd, "qd", self.robot.nv)
        tau = self._vector(tau, "tau", self.robot.nv)
        if _finite(tau):
            self._torque = tau.copy()
        # De Luca & Mattone 2003 / De Luca et al. IROS 2006, the residual r(t) above
        # (equation number unchecked), integral by the rectangle rule.
        self._integral = self._integral + dt * (self._torque + self._drift + self._residual)
        if _finite(q) and _finite(qd):
            self._drift = self._integrand_terms(q, qd)
            momentum = self._momentum(q, qd)
            self._residual = self.gain * (momentum - self._initial_momentum - self._integral)
        return self._residual.copy()

    def _vector(self, x: np.ndarray, name: str, size: int) -> np.ndarray:
        """``x`` as a float vector of ``size`` (NaN allowed): as given when it already is."""
        if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (size,):
            return x
        if size == self.robot.nq and name == "q":
            return self.robot.check_configuration(x, name, finite=False)
        return self.robot.check_velocity(x, name, finite=False)


def _finite(x: np.ndarray) -> bool:
    return all(map(math.isfinite, x.tolist()))


def wrench_from_residual(
    robot: Robot,
    q: np.ndarray,
    residual: np.ndarray,
    frame: str = "tip",
    reference: pin.ReferenceFrame = _LWA,
    damping: float = 1e-6,
) -> np.ndarray:
    """Return the wrench at ``frame`` whose joint torques ``J^T w`` are the residual.

    ``w = J (J^T J + damping^2 I)^-1 r``: the least-norm solution of ``J^T w = r``
    (exact when ``J`` has full column rank), damped so that a singular ``J`` gives a
    bounded answer and never NaN. ``J`` is Pinocchio's 6xN frame Jacobian in
    ``reference`` (default LOCAL_WORLD_ALIGNED: world axes, at the frame's origin).
    A force ``F`` at a point ``c`` appears as ``[F, (c - o) x F]``, ``o`` the frame's
    origin.

    Args:
        robot: The model.
        q: Configuration (rad).
        residual: The observer's residual (N m per joint).
        frame: The frame the wrench acts at.
        reference: Pinocchio reference frame of the Jacobian.
        damping: Damping of the pseudo-inverse, >= 0.

    Returns:
        ``[f_x, f_y, f_z, m_x, m_y, m_z]`` (N, N m).
    """
    check_nonnegative("damping", damping)
    jacobian = robot.frame_jacobian(q, frame, reference)
    return _damped_transpose_solve(jacobian, residual, damping)


def planar_wrench_from_residual(
    robot: Robot, q: np.ndarray, residual: np.ndarray, frame: str = "tip", damping: float = 1e-6
) -> np.ndarray:
    """Return seed 004's planar wrench ``[F_x, F_y, tau]`` at ``frame`` from the residual.

    The same least-norm map as :func:`wrench_from_residual` on the planar task
    Jacobian of :meth:`~interact.robot.Robot.task_jacobian` (rows x, y, phi; the
    paper's y is world z): ``F_x``, ``F_y`` (N) in the world plane and the moment
    ``tau`` (N m) about the frame's origin, positive like ``phi``.
    """
    check_nonnegative("damping", damping)
    return _damped_transpose_solve(robot.task_jacobian(q, frame), residual, damping)


def _damped_transpose_solve(
    jacobian: np.ndarray, residual: np.ndarray, damping: float
) -> np.ndarray:
    r = np.asarray(residual, dtype=float)
    if r.shape != (jacobian.shape[1],):
        raise ConfigurationError("residual", r.shape, f"must have shape ({jacobian.shape[1]},)")
    gram = jacobian.T @ jacobian + damping**2 * np.eye(jacobian.shape[1])
    return np.asarray(jacobian @ np.linalg.solve(gram, r), dtype=float)
