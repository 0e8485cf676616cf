"""Task-space inverse dynamics on the controller's nominal model (seed 004 eq 22-24).

Given the auxiliary task acceleration ``y`` (eq 25: ``Pddot = y``), the joint
acceleration is ``qddot = J^-1 (y - Jdot qdot)`` (eq 24) and the torque

    tau = B(q) qddot + C(q, qdot) qdot + g(q) + Fs sign(qdot) + Fv qdot + p J^T f_cd   (eq 23)

with ``B, C, g`` from Pinocchio's RNEA on the nominal model and the friction identified
for it. The Coulomb term is evaluated on the joint velocity the controller asks for,
``J^-1 Pdot_ref``, when one is given (a standard choice: the measured velocity is
quantised and crosses zero noisily, and at start-up it lags the reference, so a sign of
the measured velocity leaves stiction uncompensated exactly when it matters); ``sign``
is smoothed as ``tanh(qdot / v_s)`` (``v_s`` documented below). Near a
singularity the inverse becomes the damped least-squares inverse
``J^T (J J^T + lambda^2 I)^-1`` with ``lambda`` growing as the smallest singular value
falls below ``singular_threshold`` (Nakamura & Hanafusa 1986), reported in the result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from interact._small import (
    inverse3,
    inverse_and_det3,
    matmul3,
    matvec3,
    singular_value_floor3,
    smallest_singular_value3,
)
from interact.errors import check_positive
from interact.robot import Robot, TaskState, TaskValues

__all__ = ["InverseDynamicsResult", "TaskInverseDynamics"]


@dataclass(frozen=True)
class InverseDynamicsResult:
    """The torque and what it took.

    Attributes:
        torque: ``tau`` (N m).
        joint_acceleration: ``qddot`` (rad/s^2) of eq 24.
        damping: The damped-inverse ``lambda`` (0 away from singularities).
    """

    torque: np.ndarray
    joint_acceleration: np.ndarray
    damping: float


class TaskInverseDynamics:
    """Eq 23-24 on a nominal Robot with the planar task of eq 1.

    Args:
        robot: The controller's nominal model (its own; never the plant's).
        singular_threshold: Smallest singular value of ``J`` below which damping starts.
        max_damping: ``lambda`` at a singularity.
        friction_velocity: ``v_s`` (rad/s) of the smoothed sign. 2e-3 rad/s suits the
            noise-free reference velocity; on the measured velocity use ten times its
            noise (about 2e-3 rad/s on the SMART3-S2, sim/sensors.py), i.e. 0.02. With
            an error term (``ContactSettings.friction_error_rate`` k) one encoder count
            of the SMART3-S2 moves the sign's argument by about k x 1e-5 rad/s, 4e-4 at
            k = 40: a fifth of ``v_s``, a Coulomb dither the experiment's torque-step
            measure does not see (0.027-0.049 of the limits, against 0.036-0.043 with
            k = 0).
    """

    def __init__(
        self,
        robot: Robot,
        singular_threshold: float = 0.05,
        max_damping: float = 0.05,
        friction_velocity: float = 0.002,
    ):
        self.robot = robot
        self.data = robot.make_data()
        self.singular_threshold = check_positive("singular_threshold", singular_threshold)
        self.max_damping = check_positive("max_damping", max_damping)
        self.friction_velocity = check_positive("friction_velocity", friction_velocity)
        self.viscous = robot.viscous_friction
        self.coulomb = robot.coulomb_friction
        self._friction = list(zip(self.coulomb.tolist(), self.viscous.tolist(), strict=True))

    def inverse_map(self, task: TaskState) -> tuple[np.ndarray, float]:
        """``J^-1`` at ``task`` (damped least squares near singularities) and its ``lambda``."""
        inverse, damping = self.inverse_values(task.jacobian.tolist())
        return np.array(inverse), damping

    def inverse_values(
        self,
        jacobian: Sequence[Sequence[float]],
        closed_form: tuple[list[list[float]], float] | None = None,
    ) -> tuple[list[list[float]], float]:
        """:meth:`inverse_map` of the 3x3 ``J`` given as rows of floats (closed forms).

        The smallest singular value is computed only when the cheap floor
        ``2 |det J| / ||J||_F^2`` (a lower bound of it) is below the threshold.

        Args:
            jacobian: ``J``'s rows.
            closed_form: ``J^-1`` by its adjugate and that floor, if the caller has them
                already (:class:`~interact.control.hybrid_sensing.HybridSensing` computes
                them with ``J``, in the same operations); None computes them here.
        """
        threshold = self.singular_threshold
        if closed_form is not None:
            inverse, floor = closed_form
        else:
            try:
                inverse, det = inverse_and_det3(jacobian)
            except ZeroDivisionError:
                inverse, det = [], 0.0
            floor = singular_value_floor3(jacobian, det)
        if floor >= threshold:
            return inverse, 0.0
        sigma_min = smallest_singular_value3(jacobian)
        if sigma_min >= threshold:
            return inverse, 0.0
        damping = self.max_damping * (1.0 - (sigma_min / threshold) ** 2)
        # J^T (J J^T + lambda^2 I)^-1
        transpose = [[jacobian[k][i] for k in range(3)] for i in range(3)]
        jjt = matmul3(jacobian, transpose)
        for i in range(3):
            jjt[i][i] += damping * damping
        return matmul3(transpose, inverse3(jjt)), damping

    def joint_acceleration(self, task: TaskState, y: np.ndarray) -> tuple[np.ndarray, float]:
        """Eq 24: ``qddot = J^-1 (y - Jdot qdot)``, damped near singularities."""
        inverse, damping = self.inverse_map(task)
        return inverse @ (y - task.jdot_qdot), damping

    def __call__(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: TaskState,
        y: np.ndarray,
        contact_force: np.ndarray | None = None,
        reference_velocity: np.ndarray | None = None,
        inverse: tuple[np.ndarray, float] | None = None,
    ) -> InverseDynamicsResult:
        """Eq 23: the torque for task acceleration ``y``.

        Args:
            q: Measured joint positions (rad).
            dq: Measured joint velocities (rad/s).
            task: The nominal task state at (q, dq).
            y: The auxiliary input ``y`` (m/s^2, m/s^2, rad/s^2).
            contact_force: ``f_cd`` ``[Fx, Fy]`` (N): the force the tip is to apply on
                the environment; ``None`` when ``p = 0``.
            reference_velocity: The task velocity the controller asks for (m/s, m/s,
                rad/s); the Coulomb term's sign follows ``J^-1`` of it. None: measured.
            inverse: ``inverse_map(task)`` if the caller has it already (saves an SVD).
        """
        inverse_jacobian, damping = (
            (inverse[0].tolist(), inverse[1])
            if inverse is not None
            else self.inverse_values(task.jacobian.tolist())
        )
        task_values = TaskValues(
            tuple(task.pose.tolist()),
            tuple(task.velocity.tolist()),
            task.jacobian.tolist(),
            task.jdot_qdot.tolist(),
        )
        wanted = (
            None
            if reference_velocity is None
            else matvec3(inverse_jacobian, np.asarray(reference_velocity, dtype=float).tolist())
        )
        force = (
            None if contact_force is None else (float(contact_force[0]), float(contact_force[1]))
        )
        torque, ddq = self.torque_values(
            q, dq, task_values, np.asarray(y, dtype=float).tolist(), inverse_jacobian, force, wanted
        )
        return InverseDynamicsResult(np.array(torque), np.array(ddq), damping)

    def torque_values(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: TaskValues,
        y: Sequence[float],
        inverse_jacobian: Sequence[Sequence[float]],
        contact_force: tuple[float, float] | None = None,
        friction_velocity: Sequence[float] | None = None,
    ) -> tuple[list[float], list[float]]:
        """Eq 23-24 on floats: the torque (N m) and ``qddot`` (rad/s^2) as lists.

        Args:
            q: Measured joint positions (rad), an array (Pinocchio's input).
            dq: Measured joint velocities (rad/s), an array.
            task: The nominal task values at (q, dq).
            y: The auxiliary input ``y``.
            inverse_jacobian: ``J^-1`` (or its damped form) as rows.
            contact_force: ``f_cd`` ``(Fx, Fy)`` (N), or None when ``p = 0``.
            friction_velocity: The joint velocity the Coulomb term's sign follows
                (``J^-1 Pdot_ref``); None: the measured ``dq``.
        """
        b0, b1, b2 = task.jdot_qdot
        ddq = matvec3(inverse_jacobian, [y[0] - b0, y[1] - b1, y[2] - b2])  # eq 24
        t0, t1, t2 = pin.rnea(self.robot.model, self.data, q, dq, np.array(ddq)).tolist()
        r0, r1, r2 = rates = dq.tolist()
        s0, s1, s2 = rates if friction_velocity is None else friction_velocity
        v_s, tanh = self.friction_velocity, math.tanh
        (c0, f0), (c1, f1), (c2, f2) = self._friction  # Coulomb Fs and viscous Fv
        t0, t1, t2 = t0 + c0 * tanh(s0 / v_s), t1 + c1 * tanh(s1 / v_s), t2 + c2 * tanh(s2 / v_s)
        t0, t1, t2 = t0 + f0 * r0, t1 + f1 * r1, t2 + f2 * r2
        if contact_force is not None:
            # p J^T f_cd: the feed-forward of the force the tip exerts on the obstacle.
            fx, fy = contact_force
            (jx0, jx1, jx2), (jy0, jy1, jy2) = task.jacobian[0], task.jacobian[1]
            t0, t1, t2 = (
                t0 + (jx0 * fx + jy0 * fy),
                t1 + (jx1 * fx + jy1 * fy),
                t2 + (jx2 * fx + jy2 * fy),
            )
        return [t0, t1, t2], ddq
