"""The planar hybrid scheme's sensing in one compiled call (seed 004 eq 1-3, 5-9; step 5).

Steps 1, 2 and 5 of :class:`~interact.control.hybrid.HybridForceMotionController` read
the encoders and the force sensor through five small estimators; called one by one from
Python, their call overhead is ~15 us a control period, many times their arithmetic.
:class:`HybridSensing` runs them as one compiled call (numba), each in the floating
operations of its readable reference, which stays the library's API and the test's
oracle (``tests/test_hybrid_sensing.py`` holds the kernel to them, bit for bit):

- the joint acceleration for eq 6: :class:`~interact.estimation.differentiation.FilteredDerivative`;
- the task ``P``, ``Pdot``, ``J``, ``Jdot qdot`` (eq 1-3): :class:`~interact.robot.PlanarTaskMap`
  (the frame kinematics of :mod:`interact.chain_kernel`, held to Pinocchio), and the
  closed-form ``J^-1`` of eq 24 with its singular-value floor (``interact._small``);
- the tip velocity of chi_2 (step 5):
  :class:`~interact.estimation.differentiation.InputObserver`;
- on a fresh force sample, the contact wrench ``fc = f - Phi theta_LS`` (eq 5-6):
  :class:`~interact.estimation.tip_dynamics.TipMotionMap` and
  :meth:`~interact.estimation.tip_dynamics.TipDynamics.compensate_values`; ``R`` and
  ``phi'`` (eq 8-9): :func:`~interact.estimation.contact.contact_values`.

The contact flag, the direction's filter and rate (eq 19-21) and the fault counting stay
in the controller: they branch, and they cost little.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from interact.chain_kernel import (
    FrameKinematics,
    _accelerations,
    _carve,
    _kinematics,
    _segment1,
    _write_frame,
    kinematics_buffers,
)
from interact.errors import ConfigurationError, check_positive
from interact.estimation.tip_dynamics import GRAVITY, TipDynamics
from interact.robot import Robot, TaskValues

__all__ = ["HybridSensing"]

_jit = numba.njit(cache=True, fastmath=False, nogil=True)

# The kernel's output, ``HybridSensing.update``'s list.
JOINTS_BAD = 0  # 1: a non-finite q or qdot (nothing else written, no state changed)
DDQ = 1  # the filtered joint acceleration (3)
POSE, VELOCITY = 4, 7  # P = [x, y, phi] and Pdot (3 each)
JACOBIAN = 10  # rows (x, y, phi) of J (3 x 3)
BIAS = 19  # Jdot qdot (3)
TIP_VELOCITY = 22  # the observer's [xdot, ydot] (or the measured one) (2)
WRENCH_BAD = 24  # 1: a non-finite force sample (its contact values not written)
MAGNITUDE, DIRECTION = 25, 26  # R (N) and phi' (rad, in the sensor frame), eq 8-9
INVERSE = 27  # J^-1 by its adjugate (3 x 3; zeros where det J = 0)
FLOOR = 36  # the floor 2 |det J| / ||J||_F^2 of its smallest singular value
SIZE = 37

# Where the frame scratch holds translation, velocity, classical acceleration, Jacobian.
_P, _V = FrameKinematics.TRANSLATION, FrameKinematics.VELOCITY
_A, _J = FrameKinematics.ACCELERATION, FrameKinematics.JACOBIAN
# Constants: period, alpha, observer on, its w, w^3, the tip's theta (6), g, d, phi_0
# (the frame kinematics take no gravity: Pinocchio's forwardKinematics accelerations).
_PERIOD, _ALPHA, _OBSERVE, _W, _W3, _THETA, _G, _D, _PITCH = 0, 1, 2, 3, 4, 5, 11, 12, 13
# State: the previous rates (3), the derivative (3), has a previous, xhat (2), vhat (2),
# bhat (2).
_PREVIOUS, _DERIVATIVE, _HAS_PREVIOUS, _X_HAT, _V_HAT, _B_HAT = 0, 3, 6, 7, 9, 11


@_jit
def _sense(ints, int_meta, floats, float_meta, q, dq, wrench, fresh, command_x, command_y, out):
    """One period's sensing: the module docstring's parts, written into ``out``."""
    for i in range(3):
        if not (np.isfinite(q[i]) and np.isfinite(dq[i])):
            out[JOINTS_BAD] = 1.0
            return
    out[JOINTS_BAD] = 0.0
    carved = _carve(ints, int_meta, floats, float_meta)
    parent, kind, axis, rot0, trans0, frames, li_rot, li_trans, o_rot, o_trans, vel, acc, zero = (
        carved
    )
    frame, constants = _segment1(floats, float_meta, 11), _segment1(floats, float_meta, 12)
    state = _segment1(floats, float_meta, 13)
    ddq = _segment1(floats, float_meta, 14)
    _filter_rates(constants, state, dq, out)
    _kinematics(parent, kind, axis, rot0, trans0, q, dq, li_rot, li_trans, o_rot, o_trans, vel)
    # step 1: the tip's task at zero joint acceleration (PlanarTaskMap.values)
    _accelerations(parent, kind, axis, li_rot, li_trans, dq, zero, vel, zero, acc)
    _write_frame(parent, kind, axis, o_rot, o_trans, vel, acc, frames[0], True, frame)
    angle = 0.0
    for i in range(3):
        angle += q[i]
    out[POSE], out[POSE + 1], out[POSE + 2] = frame[_P], frame[_P + 2], angle + constants[_PITCH]
    for r in range(3):  # world rows x, z and the pitch about y
        out[VELOCITY + r] = frame[_V + 2 * r]
        out[BIAS + r] = frame[_A + 2 * r]
        for k in range(3):
            out[JACOBIAN + 3 * r + k] = frame[_J + 6 * r + k]
    _closed_form_inverse(out)
    # step 5: the tip velocity, from last period's commanded acceleration (InputObserver)
    if constants[_OBSERVE] > 0.0:
        _observe(constants, state, out[POSE], command_x, 0, out)
        _observe(constants, state, out[POSE + 1], command_y, 1, out)
    else:
        out[TIP_VELOCITY], out[TIP_VELOCITY + 1] = out[VELOCITY], out[VELOCITY + 1]
    if not fresh:
        return
    for i in range(3):
        if not np.isfinite(wrench[i]):
            out[WRENCH_BAD] = 1.0
            return
    out[WRENCH_BAD] = 0.0
    # step 2: the sensor frame's motion (TipMotionMap.values), eq 5-6 and eq 8-9
    for i in range(3):
        ddq[i] = out[DDQ + i]
    _accelerations(parent, kind, axis, li_rot, li_trans, dq, ddq, vel, zero, acc)
    _write_frame(parent, kind, axis, o_rot, o_trans, vel, acc, frames[1], False, frame)
    lx, ly, lz = frame[_A], frame[_A + 1], frame[_A + 2]
    a_x = frame[0] * lx + frame[3] * ly + frame[6] * lz  # R^T a, its x and y
    a_y = frame[1] * lx + frame[4] * ly + frame[7] * lz
    f_x, f_y, torque = _compensate(constants, wrench, a_x, a_y, angle, frame[_V + 4], frame[_A + 4])
    _contact_values(f_x, f_y, torque, constants[_D], out)


@_jit
def _closed_form_inverse(out):
    """inverse_and_det3 and singular_value_floor3 on J's rows in ``out``."""
    j = JACOBIAN
    a, b, c, d, e, f = out[j], out[j + 1], out[j + 2], out[j + 3], out[j + 4], out[j + 5]
    g, h, i = out[j + 6], out[j + 7], out[j + 8]
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co_a + b * co_b + c * co_c
    frobenius = a * a + b * b + c * c + d * d + e * e + f * f + g * g + h * h + i * i
    if det == 0.0:
        out[INVERSE : INVERSE + 9] = 0.0
        out[FLOOR] = 0.0
        return
    scale = 1.0 / det
    row = (co_a * scale, (c * h - b * i) * scale, (b * f - c * e) * scale)
    out[INVERSE], out[INVERSE + 1], out[INVERSE + 2] = row
    row = (co_b * scale, (a * i - c * g) * scale, (c * d - a * f) * scale)
    out[INVERSE + 3], out[INVERSE + 4], out[INVERSE + 5] = row
    row = (co_c * scale, (b * g - a * h) * scale, (a * e - b * d) * scale)
    out[INVERSE + 6], out[INVERSE + 7], out[INVERSE + 8] = row
    out[FLOOR] = 2.0 * abs(det) / frobenius if frobenius > 0.0 else 0.0


@_jit
def _filter_rates(constants, state, dq, out):
    """FilteredDerivative.update_values on the joint rates."""
    period, alpha = constants[_PERIOD], constants[_ALPHA]
    if state[_HAS_PREVIOUS] > 0.0:
        for i in range(3):
            d = state[_DERIVATIVE + i]
            state[_DERIVATIVE + i] = d + alpha * ((dq[i] - state[_PREVIOUS + i]) / period - d)
    for i in range(3):
        state[_PREVIOUS + i] = dq[i]
        out[DDQ + i] = state[_DERIVATIVE + i]
    state[_HAS_PREVIOUS] = 1.0


@_jit
def _observe(constants, state, x, a, i, out):
    """InputObserver.update_values on channel ``i``: one Euler step of its three states."""
    period, w, w3 = constants[_PERIOD], constants[_W], constants[_W3]
    x_hat, v_hat, b_hat = state[_X_HAT + i], state[_V_HAT + i], state[_B_HAT + i]
    residual = x - x_hat
    if not np.isfinite(residual):
        residual = 0.0
    state[_X_HAT + i] = x_hat + period * (v_hat + 3.0 * w * residual)
    state[_V_HAT + i] = v_hat + period * ((a + b_hat) + 3.0 * w * w * residual)
    state[_B_HAT + i] = b_hat + period * w3 * residual
    out[TIP_VELOCITY + i] = state[_V_HAT + i]


@_jit
def _compensate(constants, wrench, a_x, a_y, phi, phid, phidd):
    """TipDynamics.compensate_values: eq 5 (the tip's own load), then eq 6."""
    b_x, b_y, b_tau = constants[_THETA], constants[_THETA + 1], constants[_THETA + 2]
    m, inertia, m_lg = constants[_THETA + 3], constants[_THETA + 4], constants[_THETA + 5]
    gravity = constants[_G]
    sin, cos = math.sin(phi), math.cos(phi)
    load_x = b_x + (gravity * sin - a_x) * m - phidd * m_lg
    load_y = b_y - (gravity * cos + a_y) * m + phid * phid * m_lg
    load_tau = b_tau + phidd * inertia + (a_x - gravity * sin) * m_lg
    return wrench[0] - load_x, wrench[1] - load_y, wrench[2] - load_tau


@_jit
def _contact_values(f_x, f_y, torque, d, out):
    """contact_values: ``phi'`` (eq 8) and ``R`` (eq 9)."""
    direction = math.atan2(-(f_x - torque * d), -f_y * (1.0 + d * d))
    sin, cos = math.sin(direction), math.cos(direction)
    out[MAGNITUDE] = abs(((torque * d - f_x) * sin - f_y * cos) / (1.0 + d * d * sin * sin))
    out[DIRECTION] = direction


class HybridSensing:
    """Steps 1, 2 and 5 of the planar hybrid scheme, one compiled call a period.

    Args:
        robot: The controller's nominal planar 3-joint arm.
        frame: The tip frame (``P`` of eq 1).
        sensor_frame: The force sensor's frame.
        tip: The identified tip dynamics ``theta_LS`` (read once).
        period: The control period ``T`` (s).
        acceleration_cutoff_hz: The joint acceleration's filter (Hz).
        observer_bandwidth: The tip-velocity observer's ``w`` (rad/s); None: the
            measured ``J qdot``.
        tip_length: ``d`` of eq 8-9 (m).

    Raises:
        ConfigurationError: ``acceleration_cutoff_hz`` not positive; an observer too
            fast for its Euler step (``w T >= 2``).
    """

    def __init__(
        self,
        robot: Robot,
        frame: str,
        sensor_frame: str,
        tip: TipDynamics,
        period: float,
        acceleration_cutoff_hz: float,
        observer_bandwidth: float | None,
        tip_length: float,
    ):
        check_positive("acceleration_cutoff_hz", acceleration_cutoff_hz)
        if observer_bandwidth is not None and observer_bandwidth * period >= 2.0:
            raise ConfigurationError(
                "rate_observer_hz",
                observer_bandwidth / (2.0 * math.pi),
                f"w T must be < 2 (T = {period} s) for the observer's Euler step",
            )
        self.task_map = robot.planar_task_map(frame)  # the reference, and reset's task
        w = 0.0 if observer_bandwidth is None else float(observer_bandwidth)
        alpha = 1.0 - math.exp(-2.0 * math.pi * acceleration_cutoff_hz * period)
        constants = [period, alpha, float(observer_bandwidth is not None), w, w**3]
        constants += [*tip.theta.tolist(), GRAVITY, float(tip_length), self.task_map.pitch_offset]
        extra = {  # carved from index 11 on by _sense
            "frame": np.zeros(_J + 6 * 3),
            "constants": np.array(constants),
            "state": np.zeros(13),
            "ddq": np.zeros(3),
        }
        frames = (robot.frame_id(frame), robot.frame_id(sensor_frame))
        self._ints, self._floats = kinematics_buffers(robot.model, frames, extra)
        self._state = self._floats.views["state"]
        self._out = np.zeros(SIZE)
        self._no_wrench = np.zeros(3)
        self._arguments = (self._ints.array, self._ints.meta, self._floats.array, self._floats.meta)

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Restart the filters at ``(q, qdot)``, with no bias.

        As ``FilteredDerivative.reset(dq)`` and ``InputObserver.reset(P[:2], Pdot[:2])``.
        """
        task = self.task_map.values(q, dq)
        state = self._state
        state[:] = 0.0
        state[_PREVIOUS : _PREVIOUS + 3] = dq
        state[_HAS_PREVIOUS] = 1.0
        state[_X_HAT : _X_HAT + 2] = task.pose[:2]
        state[_V_HAT : _V_HAT + 2] = task.velocity[:2]

    def update(
        self, q: np.ndarray, dq: np.ndarray, wrench: np.ndarray | None, command: list[float]
    ) -> list[float]:
        """One period's sensing; the list is laid out as this module's constants say.

        Args:
            q: The encoders' joint positions (rad), float64 ``(3,)``.
            dq: Their rates (rad/s), float64 ``(3,)``.
            wrench: A fresh force sample ``[f_x, f_y, tau]`` (N, N, N m), float64
                ``(3,)``; None when none is fresh.
            command: Last period's commanded task acceleration ``[y_x, y_y]`` (m/s^2).
        """
        fresh = wrench is not None
        sample = wrench if wrench is not None else self._no_wrench
        out = self._out
        _sense(*self._arguments, q, dq, sample, fresh, command[0], command[1], out)
        return out.tolist()


def closed_form_inverse(values: list[float]) -> tuple[list[list[float]], float]:
    """Return ``J^-1`` (rows) and its singular-value floor in the sensing's list."""
    i = INVERSE
    return [values[i : i + 3], values[i + 3 : i + 6], values[i + 6 : i + 9]], values[FLOOR]


def task_values(values: list[float]) -> TaskValues:
    """Return the :class:`~interact.robot.TaskValues` in the sensing's list."""
    j = JACOBIAN
    return TaskValues(
        (values[POSE], values[POSE + 1], values[POSE + 2]),
        (values[VELOCITY], values[VELOCITY + 1], values[VELOCITY + 2]),
        [values[j : j + 3], values[j + 3 : j + 6], values[j + 6 : j + 9]],
        values[BIAS : BIAS + 3],
    )
