"""Inverse dynamics of a redundant arm as a QP: task, posture, limits (seed 004 eq 23-24).

With the task map of :mod:`interact.control.spatial_task` (``J`` 6 x nv, bias ``a_b``) and
the auxiliary task acceleration ``y`` (eq 25), the joint acceleration solves

    min  |J qddot + a_b - y|^2 + w |N (qddot - qddot_post)|^2 + |N qddot|^2 + mu |qddot|^2
    s.t. tau_min <= B qddot + b <= tau_max, the torque-rate and joint limits

(the bounds of :class:`~interact.control.qp_inverse_dynamics.QPInverseDynamics`), and
the torque is eq 23, ``tau = B qddot + C qdot + g + Fv qdot + J_p^T f_cd`` (Pinocchio's
``crba`` and ``nonLinearEffects``; ``J_p`` the position rows, ``f_cd`` the force the tip
is to apply). ``N = I - J^+ J`` is the null-space projector and ``qddot_post = K_p (q_post
- q) - K_d qdot`` the posture task; ``|N qddot|^2`` is the pseudo-inverse's minimum-norm
choice given a unit weight, so that ``w`` trades against it and the null-space block
stays well conditioned. Since ``|qddot|^2`` splits into its row-space and null-space
parts, the cost splits too: the posture task never changes ``J qddot``, and with no bound
active the optimum is

    qddot = J^T (J J^T + mu I)^-1 (y - a_b) + w / (w + 1 + mu) N qddot_post

(the damped pseudo-inverse solution, eq 24 for a redundant arm, at ``w = 0``), given by
:meth:`SpatialQPInverseDynamics.analytic_values`. Failed solves or contradictory bounds
give that torque clipped to the torque limits, counted in ``fallbacks``. Coulomb joint
friction is not compensated. OSQP, warm-started.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from interact._small import pseudo_inverse
from interact.control._osqp_workspace import OSQPWorkspace
from interact.control.qp_inverse_dynamics import (
    acceleration_bounds,
    check_limits,
    mass_matrix,
    torque_bounds,
    within_bounds,
)
from interact.control.spatial_task import SpatialTaskValues
from interact.errors import (
    ConfigurationError,
    check_nonnegative,
    check_positive,
)
from interact.robot import Robot

__all__ = ["SpatialQPInverseDynamics"]

_FREE = 1e9  # rad, rad/s: the stand-in for a limit the URDF does not declare
_OSQP_SETTINGS = {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": False, "max_iter": 20000}


class SpatialQPInverseDynamics:
    """Eq 23-24 for a redundant arm: a 6-D task, a null-space posture task, limits.

    Args:
        robot: The controller's nominal model.
        torque_limits: |tau| bound per joint (N m); default the model's effort limits.
        rate_limit: |dtau/dt| bound per joint (N m/s), or None.
        period: The control period (s), for the rate and velocity limits.
        horizon: ``T`` (s) over which the position limits must hold.
        use_joint_limits: Bound ``qddot`` by the model's position and velocity limits.
        posture_weight: ``w`` (dimensionless, >= 0) of the posture task.
        q_posture: ``q_post`` (rad); default the neutral configuration.
        posture_gains: ``(K_p, K_d)`` of the posture task (1/s^2, 1/s), > 0.
        regularisation: ``mu`` (> 0), keeps the cost positive definite.

    Raises:
        ConfigurationError: Non-positive limits, gains or ``mu``, a negative weight, a
            posture of the wrong size.
    """

    def __init__(
        self,
        robot: Robot,
        torque_limits: Sequence[float] | np.ndarray | None = None,
        rate_limit: Sequence[float] | np.ndarray | None = None,
        period: float = 1e-3,
        horizon: float = 0.05,
        use_joint_limits: bool = True,
        posture_weight: float = 0.0,
        q_posture: Sequence[float] | np.ndarray | None = None,
        posture_gains: tuple[float, float] = (25.0, 10.0),
        regularisation: float = 1e-6,
    ):
        self.robot = robot
        self.torque_limits, self.rate_limit = check_limits(robot, torque_limits, rate_limit)
        self.period = check_positive("period", period)
        self.horizon = check_positive("horizon", horizon)
        self.use_joint_limits = use_joint_limits
        self.posture_weight = check_nonnegative("posture_weight", posture_weight)
        posture = np.asarray(robot.neutral() if q_posture is None else q_posture, dtype=float)
        if posture.shape != (robot.nq,) or not np.all(np.isfinite(posture)):
            raise ConfigurationError(
                "q_posture", q_posture, f"must be {robot.nq} finite joint positions (rad)"
            )
        self.q_posture = posture
        self.posture_gains = (
            check_positive("posture_gains[0]", posture_gains[0]),
            check_positive("posture_gains[1]", posture_gains[1]),
        )
        self.regularisation = check_positive("regularisation", regularisation)
        lower, upper = robot.declared_position_limits
        self._limits = (
            np.maximum(lower, -_FREE),
            np.minimum(upper, _FREE),
            np.minimum(robot.declared_velocity_limits, _FREE),
        )
        if robot.nq != robot.nv:
            raise ConfigurationError("robot", robot.name, "needs nq == nv (revolute joints)")
        self._data = robot.make_data()
        self._workspace = OSQPWorkspace(robot.nv, 2 * robot.nv, _OSQP_SETTINGS)
        nv = robot.nv
        self._identity = np.eye(nv)
        self._friction = robot.viscous_friction  # Fv (N m s/rad)
        self._damping = self.regularisation * np.eye(nv)  # mu I
        self._task_damping = self.regularisation * np.eye(6)  # mu I of the 6 x 6 gram
        self._free = (np.full(nv, -1e12), np.full(nv, 1e12))
        self._rows = np.vstack([np.zeros((nv, nv)), np.eye(nv)])  # [B; I], B set per solve
        self._previous: np.ndarray | None = None
        self.fallbacks = 0
        self.last_status = "not run"

    def reset(self) -> None:
        """Forget the previous torque (the rate limit starts afresh) and the warm start."""
        self._previous = None
        self._workspace.reset()
        self.fallbacks = 0
        self.last_status = "not run"

    def _terms(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: SpatialTaskValues,
        contact_force: np.ndarray | None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``B``, ``b = C qdot + g + Fv qdot + J_p^T f_cd`` (eq 23), ``N``, ``N qddot_post``."""
        model, data = self.robot.model, self._data
        mass = mass_matrix(model, data, q)
        bias = pin.nonLinearEffects(model, data, q, dq) + self._friction * dq
        if contact_force is not None:
            bias = bias + task.jacobian[:3].T @ contact_force  # seed 004 eq 23: p J^T f_cd
        jacobian = task.jacobian
        null = self._identity - pseudo_inverse(jacobian, 1e-10) @ jacobian
        kp, kd = self.posture_gains
        posture = null @ (kp * (self.q_posture - q) - kd * dq)
        return mass, bias, null, posture

    def analytic_values(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: SpatialTaskValues,
        y: np.ndarray,
        contact_force: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the unbounded optimum (module docstring): torque (N m) and ``qddot``."""
        mass, bias, _, posture = self._terms(q, dq, task, contact_force)
        return self._unbounded(mass, bias, posture, task, y)

    def _unbounded(
        self,
        mass: np.ndarray,
        bias: np.ndarray,
        posture: np.ndarray,
        task: SpatialTaskValues,
        y: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        jacobian, mu, w = task.jacobian, self.regularisation, self.posture_weight
        gram = jacobian @ jacobian.T + self._task_damping  # J J^T + mu I
        # seed 004 eq 24, redundant arm: the damped pseudo-inverse plus the posture's null part
        qdd = jacobian.T @ np.linalg.solve(gram, y - task.bias) + (w / (w + 1.0 + mu)) * posture
        return mass @ qdd + bias, qdd

    def torque_values(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: SpatialTaskValues,
        y: np.ndarray,
        contact_force: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the QP's torque (N m) and ``qddot`` (rad/s^2) for task acceleration ``y``.

        Args:
            q: Joint positions (rad).
            dq: Joint velocities (rad/s).
            task: The task map's values at ``(q, dq)``.
            y: ``[Pddot; omegadot]`` wanted (m/s^2, rad/s^2, world axes).
            contact_force: ``f_cd`` (N, world), the force the tip is to apply, or None.
        """
        mass, bias, null, posture = self._terms(q, dq, task, contact_force)
        jacobian, w = task.jacobian, self.posture_weight
        # the module's cost: N^T N = N (an orthogonal projector), N^T N qddot_post = posture
        cost = jacobian.T @ jacobian + (w + 1.0) * null + self._damping
        linear = -(jacobian.T @ (y - task.bias) + w * posture)
        low, high = torque_bounds(self.torque_limits, self.rate_limit, self._previous, self.period)
        if self.use_joint_limits:
            lb, ub = acceleration_bounds(self._limits, q, dq, self.horizon, self.period)
        else:
            lb, ub = self._free
        rows = self._rows
        rows[: len(dq)] = mass
        solution = self._workspace.solve(
            cost, linear, rows, np.concatenate([low - bias, lb]), np.concatenate([high - bias, ub])
        )
        if (
            solution is None
            or not np.isfinite(solution).all()
            or not within_bounds(
                solution, mass @ solution + bias, self.torque_limits, (low, high), (lb, ub)
            )
        ):
            self.fallbacks += 1
            self.last_status = "infeasible or failed: the unbounded torque, clipped"
            torque, qdd = self._unbounded(mass, bias, posture, task, y)
            return self._accept(np.clip(torque, low, high), qdd)
        self.last_status = "solved"
        return self._accept(mass @ solution + bias, solution)

    def _accept(self, torque: np.ndarray, qdd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._previous = torque.copy()
        return torque, qdd
