"""Inverse dynamics as a QP with torque, torque-rate and joint limits (qpsolvers).

:class:`QPInverseDynamics` has the interface of
:class:`~interact.control.inverse_dynamics.TaskInverseDynamics`, and
:class:`~interact.control.hybrid.HybridForceMotionController` takes either one
(``inverse_dynamics=``). It starts from the analytic solution of eq 23-24, the joint
acceleration ``qddot_a`` and torque ``tau_a``. The torque is affine in the joint
acceleration, ``tau = B(q) qddot + b`` with ``b = tau_a - B qddot_a`` (the Coriolis,
gravity, friction and ``p J^T f_cd`` terms of eq 23 at the present state). The QP then
looks for the acceleration closest to the analytic one in the task's metric:

    min  (qddot - qddot_a)^T (J^T J + mu I) (qddot - qddot_a)
    s.t. tau_min <= B qddot + b <= tau_max                  torque limits
         |B qddot + b - tau_prev| <= rate_limit * period     torque-rate limit
         q + qdot T + qddot T^2 / 2 within [q_min, q_max]    position limits, horizon T
         |qdot + qddot period| <= qdot_max                   velocity limits

With no bound active the optimum is ``qddot_a``, so the torque is eq 23's (tested to
the solver's tolerance); with bounds active the task-space error is the smallest they
allow, where clipping would distort the task acceleration's direction. ``mu`` (small)
keeps the cost positive definite at a singularity. Contradictory bounds or a failed
solve give the analytic torque clipped to the torque limits (the safe command), counted
in ``fallbacks`` with the reason in ``last_status``. The solver is any qpsolvers backend
(``solver=``); OSQP, the default, keeps its workspace over the run and warm-starts each
period (``warm_start=False``: a fresh ``qpsolvers.solve_qp`` setup each period).
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin
import qpsolvers
from scipy import sparse

from interact.control._osqp_workspace import OSQPWorkspace
from interact.control.inverse_dynamics import TaskInverseDynamics
from interact.errors import ConfigurationError, check_positive, check_positive_vector
from interact.robot import Robot, TaskValues

__all__ = ["QPInverseDynamics", "acceleration_bounds", "torque_bounds", "within_bounds"]

_FREE = 1e9  # rad, rad/s: the stand-in for a limit the URDF does not declare
_OSQP_SETTINGS = {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": False, "max_iter": 20000}


class QPInverseDynamics:
    """Eq 23-24 under torque, torque-rate, joint position and velocity limits.

    Args:
        robot: The controller's nominal model.
        analytic: The analytic inverse dynamics it starts from (default: a fresh
            :class:`TaskInverseDynamics` of ``robot``).
        torque_limits: |tau| bound per joint (N m); default the model's effort limits.
        rate_limit: |dtau/dt| bound per joint (N m/s), or None.
        period: The control period (s), for the rate and velocity limits.
        horizon: ``T`` (s) over which the position limits must hold.
        use_joint_limits: Bound the acceleration by the model's position and velocity
            limits (a joint whose URDF declares none is left free).
        regularisation: ``mu`` (1/s^4 scale of the cost), > 0.
        solver: A qpsolvers backend name (``qpsolvers.available_solvers``).
        warm_start: With OSQP, keep its workspace over the run and start each period
            from the last solution (the default); False calls ``qpsolvers.solve_qp``,
            which sets the problem up afresh each period.

    Raises:
        ConfigurationError: An unknown solver or non-positive limits.
    """

    def __init__(
        self,
        robot: Robot,
        analytic: TaskInverseDynamics | None = None,
        torque_limits: Sequence[float] | np.ndarray | None = None,
        rate_limit: Sequence[float] | np.ndarray | None = None,
        period: float = 1e-3,
        horizon: float = 0.05,
        use_joint_limits: bool = True,
        regularisation: float = 1e-6,
        solver: str = "osqp",
        warm_start: bool = True,
    ):
        if solver not in qpsolvers.available_solvers:
            raise ConfigurationError(
                "solver", solver, f"is not installed (available: {qpsolvers.available_solvers})"
            )
        self.robot = robot
        self.analytic = analytic if analytic is not None else TaskInverseDynamics(robot)
        self.torque_limits, self.rate_limit = check_limits(robot, torque_limits, rate_limit)
        self.period = check_positive("period", period)
        self.horizon = check_positive("horizon", horizon)
        self.use_joint_limits = use_joint_limits
        self.regularisation = check_positive("regularisation", regularisation)
        self.solver = solver
        # A joint without a declared limit gets one no torque reaches, so that the
        # bounds stay finite without a per-step clean-up (qpsolvers wants them finite).
        lower, upper = robot.declared_position_limits
        self._lower = np.maximum(lower, -_FREE)
        self._upper = np.minimum(upper, _FREE)
        self._velocity = np.minimum(robot.declared_velocity_limits, _FREE)
        self._data = robot.make_data()
        self._previous: np.ndarray | None = None
        self._workspace = (
            OSQPWorkspace(robot.nv, 2 * robot.nv, _OSQP_SETTINGS)
            if solver == "osqp" and warm_start
            else None
        )
        self.fallbacks = 0
        self.last_status = "not run"

    @property
    def friction_velocity(self) -> float:
        """Return the analytic layer's ``v_s`` (rad/s)."""
        return self.analytic.friction_velocity

    def reset(self) -> None:
        """Forget the previous torque (the rate limit starts afresh) and the warm start."""
        self._previous = None
        if self._workspace is not None:
            self._workspace.reset()
        self.fallbacks = 0
        self.last_status = "not run"

    def inverse_values(
        self,
        jacobian: Sequence[Sequence[float]],
        closed_form: tuple[list[list[float]], float] | None = None,
    ) -> tuple[list[list[float]], float]:
        """Return ``J^-1`` (damped near singularities), as the analytic layer gives it."""
        return self.analytic.inverse_values(jacobian, closed_form)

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
        """Return the QP's torque (N m) and ``qddot`` (rad/s^2) as lists (see the module)."""
        torque_a, ddq_a = self.analytic.torque_values(
            q, dq, task, y, inverse_jacobian, contact_force, friction_velocity
        )
        tau_a, qdd_a = np.array(torque_a), np.array(ddq_a)
        if not (np.all(np.isfinite(tau_a)) and np.all(np.isfinite(qdd_a))):
            self.last_status = "non-finite analytic solution"
            return torque_a, ddq_a  # the caller's own fallback handles it
        mass = mass_matrix(self.robot.model, self._data, q)
        bias = tau_a - mass @ qdd_a
        low, high = self._torque_bounds()
        lb, ub = self._acceleration_bounds(q, dq)
        jacobian = np.array(task.jacobian)
        cost = jacobian.T @ jacobian + self.regularisation * np.eye(len(qdd_a))
        linear = -cost @ qdd_a
        solution = self._solve(cost, linear, mass, bias, low, high, lb, ub)
        if (
            solution is None
            or not np.all(np.isfinite(solution))
            or not self._feasible(solution, mass, bias, low, high, lb, ub)
        ):
            self.fallbacks += 1
            self.last_status = "infeasible or failed: the analytic torque, clipped"
            return self._accept(np.clip(tau_a, low, high), qdd_a)
        self.last_status = "solved"
        return self._accept(mass @ solution + bias, solution)

    # ------------------------------------------------------------------ parts

    def _solve(
        self,
        cost: np.ndarray,
        linear: np.ndarray,
        mass: np.ndarray,
        bias: np.ndarray,
        low: np.ndarray,
        high: np.ndarray,
        lb: np.ndarray,
        ub: np.ndarray,
    ) -> np.ndarray | None:
        """Return the QP's ``qddot`` (rows ``low <= B qddot + b <= high``, bounds ``lb, ub``)."""
        if self._workspace is not None:
            rows = np.vstack([mass, np.eye(len(bias))])
            return self._workspace.solve(
                cost,
                linear,
                rows,
                np.concatenate([low - bias, lb]),
                np.concatenate([high - bias, ub]),
            )
        with warnings.catch_warnings():
            # OSQP 1.0 announces a change of its raise_error default on every solve;
            # a failure is handled by the caller either way.
            warnings.filterwarnings("ignore", "The default value of raise_error")
            solution: np.ndarray | None = qpsolvers.solve_qp(
                sparse.csc_matrix(cost),
                linear,
                sparse.csc_matrix(np.vstack([mass, -mass])),
                np.concatenate([high - bias, bias - low]),
                lb=lb,
                ub=ub,
                solver=self.solver,
                **self._settings(),
            )
        return solution

    def _torque_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return torque_bounds(self.torque_limits, self.rate_limit, self._previous, self.period)

    def _acceleration_bounds(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not self.use_joint_limits:
            free = np.full(len(dq), 1e12)
            return -free, free
        limits = (self._lower, self._upper, self._velocity)
        return acceleration_bounds(limits, q, dq, self.horizon, self.period)

    def _feasible(
        self,
        qdd: np.ndarray,
        mass: np.ndarray,
        bias: np.ndarray,
        low: np.ndarray,
        high: np.ndarray,
        lb: np.ndarray,
        ub: np.ndarray,
    ) -> bool:
        """Whether the solver's answer meets the bounds (to its tolerance)."""
        return within_bounds(qdd, mass @ qdd + bias, self.torque_limits, (low, high), (lb, ub))

    def _accept(self, torque: np.ndarray, qdd: np.ndarray) -> tuple[list[float], list[float]]:
        self._previous = torque.copy()
        return torque.tolist(), qdd.tolist()

    def _settings(self) -> dict[str, Any]:
        return dict(_OSQP_SETTINGS) if self.solver == "osqp" else {}


def check_limits(
    robot: Robot,
    torque_limits: Sequence[float] | np.ndarray | None,
    rate_limit: Sequence[float] | np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Return a QP layer's ``|tau|`` limits (N m; default the robot's) and rate limit.

    The rate limit (N m/s per joint) stays None when none is given.

    Raises:
        ConfigurationError: Either is not ``nv`` positive numbers.
    """
    limits = robot.torque_limits if torque_limits is None else torque_limits
    checked = check_positive_vector("torque_limits", limits, robot.nv)
    if rate_limit is None:
        return checked, None
    return checked, check_positive_vector("rate_limit", rate_limit, robot.nv)


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """``B(q)`` from ``pin.crba`` (its upper triangle) mirrored below the diagonal; unchecked.

    The control loops' form of :meth:`interact.robot.Robot.mass_matrix`, which checks ``q``.
    """
    mass = pin.crba(model, data, q)
    below = _below_diagonal(model.nv)
    mass[below] = mass.T[below]
    return mass


@functools.cache
def _below_diagonal(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.tril_indices(n, -1)


def torque_bounds(
    limits: np.ndarray, rate_limit: np.ndarray | None, previous: np.ndarray | None, period: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return the bounds ``|tau| <= limits``, ``|tau - previous| <= rate_limit period``."""
    low, high = -limits, limits.copy()
    if rate_limit is not None and previous is not None:
        step = rate_limit * period
        low = np.maximum(low, previous - step)
        high = np.minimum(high, previous + step)
    return low, high


def acceleration_bounds(
    limits: tuple[np.ndarray, np.ndarray, np.ndarray],
    q: np.ndarray,
    dq: np.ndarray,
    horizon: float,
    period: float,
) -> tuple[np.ndarray, np.ndarray]:
    """``qddot`` bounds from ``(q_min, q_max, qdot_max)`` over ``horizon`` and one period."""
    lower, upper, velocity = limits
    t, h = horizon, period
    lb = np.maximum(2.0 * (lower - q - dq * t) / (t * t), (-velocity - dq) / h)
    ub = np.minimum(2.0 * (upper - q - dq * t) / (t * t), (velocity - dq) / h)
    return lb, ub


def within_bounds(
    qdd: np.ndarray,
    tau: np.ndarray,
    torque_limits: np.ndarray,
    torque_range: tuple[np.ndarray, np.ndarray],
    acceleration_range: tuple[np.ndarray, np.ndarray],
) -> bool:
    """Whether ``tau`` and ``qdd`` meet their bounds to the solver's tolerance.

    Per joint on floats (a NaN meets no bound): a tenth of the time of the array form.
    """
    (low, high), (lb, ub) = torque_range, acceleration_range
    for t, a, limit, t_low, t_high, a_low, a_high in zip(
        tau.tolist(),
        qdd.tolist(),
        torque_limits.tolist(),
        low.tolist(),
        high.tolist(),
        lb.tolist(),
        ub.tolist(),
        strict=True,
    ):
        slack = 1e-6 * (1.0 + abs(limit))
        if not (
            t_low - slack <= t <= t_high + slack
            and a_low - 1e-6 * (1.0 + abs(a_low)) <= a <= a_high + 1e-6 * (1.0 + abs(a_high))
        ):
            return False
    return True
