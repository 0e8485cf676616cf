"""The O'Toole gripper's physics steps, compiled: one call per control period.

:class:`~interact.sim.gripper_plant.GripperPlant` steps its true state here. The
equations are those of :func:`~interact.sim.gripper_plant.gripper_physics_step` (seed
000 eq 1-4, the backlash, the output delay, :class:`~interact.friction.NormalLoadLuGre`
and the palm), the same operations in the same order on IEEE doubles, compiled by
numba: a step of the float path costs ~5 us of Python calls on a few dozen numbers, one
call here takes the two steps of a 0.1 ms control period in ~0.5 us. After the steps
the kernel writes the plant's truth too (:func:`gripper_truth`), the fingertip's
position included: Pinocchio's forward kinematics of the one revolute finger, spelled
out in Pinocchio's and Eigen's order of operations.

Agreement: ``tests/test_gripper_kernel.py`` holds the kernel to the float path bit for
bit (``==``) on random states and on runs of the plant, and the fingertip to
``pin.updateFramePlacement`` bit for bit; both use the C library's ``exp``, ``expm1``,
``sin`` and ``cos``, and numba without fast-math contracts no multiply-add.
``tests/test_recorded_gripper_trials.py`` holds whole trials to the ones recorded before
the kernel, at 1e-12 (they agree exactly on the machine that recorded them).

Packing (a numba call type-checks each argument, ~0.1 us an array): the coefficients
are one float array (:func:`pack_constants`), the plant's state and truth one buffer
(:data:`STATE_FIELDS`, the fields of
:class:`~interact.sim.gripper_plant.GripperState` in order, then the truth from
:data:`TRUTH_START`), and the inputs of a call one ``(2, steps)`` array. The delayed
torque queue stays in Python: the plant hands the kernel, for each step, the command
that becomes due at its start (NaN for none) and the slip's drive force.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from interact.friction import _MIN_NORMAL_FORCE, _SERIES_BELOW

__all__ = [
    "STATE_FIELDS",
    "TRUTH_START",
    "fingertip_geometry",
    "gripper_batch_steps",
    "gripper_steps",
    "gripper_truth",
    "pack_constants",
]

#: The fields of :class:`~interact.sim.gripper_plant.GripperState`, in the state array.
STATE_FIELDS = (
    "drive_angle",
    "drive_rate",
    "finger_angle",
    "finger_rate",
    "slip",
    "slip_rate",
    "slip_acceleration",
    "bristle",
    "friction_force",
    "torque",
    "drive_force",
)
(
    _DRIVE_ANGLE,
    _DRIVE_RATE,
    _FINGER_ANGLE,
    _FINGER_RATE,
    _SLIP,
    _SLIP_RATE,
    _SLIP_ACCELERATION,
    _BRISTLE,
    _FRICTION_FORCE,
    _TORQUE,
    _DRIVE_FORCE,
) = range(len(STATE_FIELDS))

# The layout of pack_constants.
(
    _INERTIA,
    _DAMPING,
    _TRANSMISSION,
    _STIFFNESS,
    _RADIUS,
    _CONTACT_ANGLE,
    _HALF_GAP,
    _MASS,
    _SIGMA0,
    _SIGMA1,
    _SIGMA2,
    _MU_C,
    _MU_S,
    _VS,
    _TORQUE_LIMIT,
    _RELEASE_TIME,
    _PALM_GAP,
    _TIME_EPS,
    _FLANK_EPS,
    _Q_FINGER,
    _Q_SLIP,
    _AFTER_Q,
) = range(22)
# Then the fingertip's geometry (fingertip_geometry): the finger joint's unit axis, its
# placement's rotation (row-major) and translation, the fingertip frame's translation.
_AXIS, _PLACEMENT_ROTATION, _PLACEMENT_TRANSLATION, _TIP = 22, 25, 34, 37
_SIZE = 40
#: Where the truth starts in the plant's buffer (after the state).
TRUTH_START = len(STATE_FIELDS)


def fingertip_geometry(model: Any, joint: int, frame: int) -> np.ndarray | None:
    """Return the numbers of :func:`gripper_truth`'s fingertip position, from Pinocchio.

    The kernel spells out ``pin.forwardKinematics`` and ``pin.updateFramePlacement`` of
    the fingertip frame for the one case of the shipped gripper: the frame on the
    finger joint, a ``JointModelRevoluteUnaligned`` on the model's root. Returns None
    for any other structure (the plant then asks Pinocchio).
    """
    joint_model = model.joints[joint]
    on_root = model.parents[joint] == 0 and model.frames[frame].parentJoint == joint
    if not on_root or joint_model.shortname() != "JointModelRevoluteUnaligned":
        return None
    placement = model.jointPlacements[joint]
    return np.concatenate(
        [
            np.asarray(joint_model.extract().axis, dtype=float),
            np.asarray(placement.rotation, dtype=float).reshape(-1),
            np.asarray(placement.translation, dtype=float),
            np.asarray(model.frames[frame].placement.translation, dtype=float),
        ]
    )


def pack_constants(
    c: Any,
    time_eps: float,
    flank_eps: float,
    q_slots: tuple[int, int, int],
    fingertip: np.ndarray | None = None,
) -> np.ndarray:
    """Lay out a float :class:`~interact.sim.gripper_plant.GripperConstants` for the kernel.

    Args:
        c: The gripper's coefficients (floats).
        time_eps: The tolerance (s) of "a command is due" and "the object is released".
        flank_eps: The tolerance (rad) of "the drive is on the closing flank".
        q_slots: Where, in the truth vector, ``q`` has the finger angle and the slip,
            and the index of the first entry after ``q`` (:func:`gripper_truth`).
        fingertip: :func:`fingertip_geometry`, or None to leave the contact point to the
            caller.
    """
    tip = np.full(_SIZE - _AXIS, np.nan) if fingertip is None else fingertip
    return np.array(
        [
            c.finger_inertia,
            c.finger_damping,
            c.transmission,
            c.stiffness,
            c.contact_radius,
            c.contact_angle,
            c.half_gap,
            c.object_mass,
            *c.friction,
            c.torque_limit,
            c.release_time,
            c.palm_gap,
            time_eps,
            flank_eps,
            *q_slots,
            *tip,
        ],
        dtype=float,
    )


_jit = numba.njit(cache=True, fastmath=False, nogil=True)


@_jit
def _max(a: float, b: float) -> float:
    """Python's ``max(a, b)`` (the first of equals, no NaN propagation)."""
    return b if b > a else a


@_jit
def _min(a: float, b: float) -> float:
    """Python's ``min(a, b)``."""
    return b if b < a else a


@_jit
def _lugre_step(c, z, v, h, normal):
    """:func:`~interact.friction.normal_load_lugre_step` on floats: ``(z+, mean force)``."""
    load = _max(normal, _MIN_NORMAL_FORCE)
    u = v / c[_VS]
    g = load * (c[_MU_C] + (c[_MU_S] - c[_MU_C]) * math.exp(-(u * u)))
    # The exact bristle step of LuGre.step with v and g held (Canudas de Wit et al. 1995).
    sigma0 = c[_SIGMA0]
    rate = sigma0 * abs(v) / g
    x = rate * h
    minus_x = -x
    phi = -math.expm1(minus_x) / _max(x, 1e-300) if x > 0.0 else 1.0
    if x < _SERIES_BELOW:
        s = _min(x, _SERIES_BELOW)
        psi = 0.5 + s * (-1.0 / 6.0 + s * (1.0 / 24.0 - s / 120.0))
    else:
        psi = (1.0 - phi) / _max(x, _SERIES_BELOW)
    held = v * h
    new_z = z * math.exp(minus_x) + held * phi
    mean_z = z * phi + held * psi
    mean_force = sigma0 * mean_z + c[_SIGMA1] * phi * (v - rate * z) + c[_SIGMA2] * v
    return new_z, mean_force


@_jit
def _step(c, s, command, t, h):
    """One physics step of ``h`` s from ``t`` (gripper_physics_step on floats), in place."""
    # Seed 000 Table 2's output delay T_d: a command due now acts, saturated.
    if not math.isnan(command):
        s[_TORQUE] = _min(_max(command, -c[_TORQUE_LIMIT]), c[_TORQUE_LIMIT])
    # Seed 000 eq 2: contact deflection dl = L (theta - theta0), normal load N = K max(dl, 0).
    deflection = c[_RADIUS] * (s[_FINGER_ANGLE] - c[_CONTACT_ANGLE])
    normal = c[_STIFFNESS] * _max(deflection, 0.0)
    # Backlash (seed 000 Table 2): the contact torque n K dl of eq 1 reaches the drive only
    # on the closing flank.
    loaded = s[_DRIVE_ANGLE] - s[_FINGER_ANGLE] >= c[_HALF_GAP] - c[_FLANK_EPS]
    load = c[_TRANSMISSION] * normal * (1.0 if loaded else 0.0)
    # Seed 000 eq 1: Je thetaddot_m = tau(t - T_d) - De thetadot_m - n K dl (semi-implicit Euler).
    acceleration = (s[_TORQUE] - c[_DAMPING] * s[_DRIVE_RATE] - load) / c[_INERTIA]
    s[_DRIVE_RATE] = s[_DRIVE_RATE] + h * acceleration
    s[_DRIVE_ANGLE] = s[_DRIVE_ANGLE] + h * s[_DRIVE_RATE]
    # Backlash: the play operator of Simulink's Backlash block, total width b.
    drive = s[_DRIVE_ANGLE]
    finger = _min(_max(s[_FINGER_ANGLE], drive - c[_HALF_GAP]), drive + c[_HALF_GAP])
    s[_FINGER_RATE] = (finger - s[_FINGER_ANGLE]) / h
    s[_FINGER_ANGLE] = finger
    if t + c[_TIME_EPS] >= c[_RELEASE_TIME]:
        # Seed 000 eq 3-4: Mobj xddot = Mobj (alpha g + xddot_g) - F_LuGre(z, xdot; N), the
        # LuGre friction under the load N at the step's start (its sigma2 xdot is Ds xdot).
        s[_BRISTLE], s[_FRICTION_FORCE] = _lugre_step(c, s[_BRISTLE], s[_SLIP_RATE], h, normal)
        s[_SLIP_ACCELERATION] = (s[_DRIVE_FORCE] - s[_FRICTION_FORCE]) / c[_MASS]
        s[_SLIP_RATE] = s[_SLIP_RATE] + h * s[_SLIP_ACCELERATION]
        s[_SLIP] = s[_SLIP] + h * s[_SLIP_RATE]
        palm = c[_PALM_GAP]
        if palm != math.inf:
            # The palm: a rigid stop the object meets after sliding palm_gap into the hand
            # (an inelastic contact; it carries whatever pushes the object further).
            stopped = s[_SLIP] <= -palm
            s[_SLIP] = _max(s[_SLIP], -palm)
            if stopped:
                s[_SLIP_RATE] = _max(s[_SLIP_RATE], 0.0)
                s[_SLIP_ACCELERATION] = _max(s[_SLIP_ACCELERATION], 0.0)
    else:
        s[_FRICTION_FORCE] = s[_DRIVE_FORCE]  # the held object: the hand takes the drive force


@_jit
def _fingertip(c, angle, truth, slot):
    """Write the fingertip's x and z (m) at finger ``angle`` (rad) into ``truth[slot:]``.

    Pinocchio's forward kinematics of a revolute joint about a unit axis on the root:
    ``R(angle)`` as ``toRotationMatrix`` builds it, ``oMi = placement * (R, 0)`` and the
    frame's position ``oMi.R p + oMi.t``, each product summed in Eigen's order.
    """
    a = c[_AXIS : _AXIS + 3]
    sin, cos = math.sin(angle), math.cos(angle)
    sx, sy, sz = sin * a[0], sin * a[1], sin * a[2]
    cx, cy, cz = (1.0 - cos) * a[0], (1.0 - cos) * a[1], (1.0 - cos) * a[2]
    joint = np.empty((3, 3))
    joint[0, 1], joint[1, 0] = cx * a[1] - sz, cx * a[1] + sz
    joint[0, 2], joint[2, 0] = cx * a[2] + sy, cx * a[2] - sy
    joint[1, 2], joint[2, 1] = cy * a[2] - sx, cy * a[2] + sx
    joint[0, 0], joint[1, 1], joint[2, 2] = cx * a[0] + cos, cy * a[1] + cos, cz * a[2] + cos
    placement = c[_PLACEMENT_ROTATION : _PLACEMENT_ROTATION + 9]
    origin = c[_PLACEMENT_TRANSLATION : _PLACEMENT_TRANSLATION + 3]
    tip = c[_TIP : _TIP + 3]
    for row, k in ((0, 0), (2, 1)):  # x and z
        position = 0.0
        for j in range(3):
            rotation = (
                placement[3 * row] * joint[0, j]
                + placement[3 * row + 1] * joint[1, j]
                + placement[3 * row + 2] * joint[2, j]
            )
            position = rotation * tip[j] if j == 0 else position + rotation * tip[j]
        truth[slot + k] = position + origin[row]


@_jit
def gripper_truth(constants, buffer):
    """Write the plant's truth for its state: ``buffer = [state | truth]``.

    The state is :data:`STATE_FIELDS`; the truth, from :data:`TRUTH_START` on, has the
    layout of :meth:`GripperPlant.truth`: ``finger_angle``, ``finger_rate``, ``slip``,
    ``slip_rate``, the normal load ``K max(dl, 0)`` (N), ``q``, then ``drive_angle``,
    ``slip_acceleration``, the bristle deflection, the friction, the drive force, the
    applied torque, whether it is saturated (1.0 or 0.0), the contact point (the
    fingertip's x and z, when the constants carry its geometry, else left to the plant)
    and the contact force (normal, friction). Of ``q`` only the finger angle and the
    slip are written (the constants' ``q_slots``).
    """
    c, s, truth = constants, buffer, buffer[TRUTH_START:]
    normal = c[_STIFFNESS] * _max(c[_RADIUS] * (s[_FINGER_ANGLE] - c[_CONTACT_ANGLE]), 0.0)
    truth[0] = s[_FINGER_ANGLE]
    truth[1] = s[_FINGER_RATE]
    truth[2] = s[_SLIP]
    truth[3] = s[_SLIP_RATE]
    truth[4] = normal
    truth[int(c[_Q_FINGER])] = s[_FINGER_ANGLE]
    truth[int(c[_Q_SLIP])] = s[_SLIP]
    k = int(c[_AFTER_Q])
    truth[k] = s[_DRIVE_ANGLE]
    truth[k + 1] = s[_SLIP_ACCELERATION]
    truth[k + 2] = s[_BRISTLE]
    truth[k + 3] = s[_FRICTION_FORCE]
    truth[k + 4] = s[_DRIVE_FORCE]
    truth[k + 5] = s[_TORQUE]
    truth[k + 6] = 1.0 if abs(s[_TORQUE]) >= c[_TORQUE_LIMIT] else 0.0
    truth[k + 9] = normal
    truth[k + 10] = s[_FRICTION_FORCE]
    if not math.isnan(c[_AXIS]):
        _fingertip(c, s[_FINGER_ANGLE], truth, k + 7)


@_jit
def gripper_steps(constants, buffer, inputs, first_step, h):
    """Advance the plant's state by ``inputs.shape[1]`` physics steps of ``h`` s.

    Step ``i`` starts at ``t = (first_step + i) h`` (s), as the plant counts time.
    Then the truth of the new state is written (:func:`gripper_truth`).

    Args:
        constants: :func:`pack_constants`.
        buffer: ``[state | truth]`` (:func:`gripper_truth`), changed in place.
        inputs: ``(2, steps)``: per step, the commanded torque that becomes due at its
            start (N m, finite; NaN when none does), and the slip's drive force ``Mobj
            (alpha g + xddot_g)`` during it (N).
        first_step: The index of the first step.
        h: The physics step (s).
    """
    state = buffer[:TRUTH_START]
    for i in range(inputs.shape[1]):
        state[_DRIVE_FORCE] = inputs[1, i]
        _step(constants, state, inputs[0, i], (first_step + i) * h, h)
    gripper_truth(constants, buffer)


@_jit
def gripper_batch_steps(constants, states, commands, first_step, h):
    """Advance every trial of a batch by ``commands.shape[0]`` physics steps of ``h`` s.

    Trial ``k`` takes the steps of :func:`gripper_steps` on its own coefficients and
    state (no truth is written). Step ``i`` starts at ``t = (first_step + i) h`` (s).

    Args:
        constants: ``(trials, size)``: :func:`pack_constants` of each trial's coefficients.
        states: ``(len(STATE_FIELDS), trials)``: each trial's state, a column, changed in
            place; its drive force row holds the trial's slip drive force (N).
        commands: ``(steps, trials)``: the torque that becomes due at each step's start
            (N m; NaN where none does).
        first_step: The index of the first step.
        h: The physics step (s).
    """
    state = np.empty(states.shape[0])
    for k in range(states.shape[1]):
        state[:] = states[:, k]
        for i in range(commands.shape[0]):
            _step(constants[k], state, commands[i, k], (first_step + i) * h, h)
        states[:, k] = state
