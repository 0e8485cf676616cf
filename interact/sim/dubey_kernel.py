"""The Dubey rig's physics steps, compiled: one call per control period.

:class:`~interact.sim.dubey_rig.DubeyRig` steps its true state here. The equations are
those of :meth:`DubeyRig._physics_step <interact.sim.dubey_rig.DubeyRig._physics_step>`
(the finger, the Hunt-Crossley pad, the quasi-static support, the two faces'
:class:`~interact.friction.NormalLoadLuGre`, the gearhead's
:class:`~interact.friction.Karnopp`, the hand's release, the pulls, the PES and FSR),
the same operations in the same order on IEEE doubles, compiled by numba: a step of the
float path costs 10-25 us of Python and Pinocchio calls, here a step of a 10 ms control
period (20 steps a call) costs 0.6-1.4 us, the Python around the call included.

Pinocchio stays the reference for the rigid-body quantities the step needs: the
fingertip's x, the x and z entries of its ``LOCAL_WORLD_ALIGNED`` Jacobian column of
the finger joint (``pin.computeFrameJacobian``) and the generalized gravity of both
joints (``pin.computeGeneralizedGravity``). :func:`rig_geometry` reads the model's
numbers; :func:`rigid_body` spells out Pinocchio's operations for the shipped
structure (a revolute and a prismatic joint about unit axes, both on the root, the
fingertip frame on the finger), each Eigen product summed in Eigen's order.

Agreement: ``tests/test_dubey_kernel.py`` holds the kernel to the float path bit for
bit (``==``) on random states and on whole runs of the rig (a release, slips, a drop,
pulls, a moving base), and the rigid-body quantities to Pinocchio bit for bit on random
configurations and gravities; both use the C library's ``exp``, ``expm1``, ``sin``,
``cos`` and ``tanh``, and numba without fast-math contracts no multiply-add.

Packing (a numba call type-checks each argument): the coefficients are one float array
(:func:`pack_constants`), the rig's state and PES samples one buffer
(:data:`STATE_FIELDS`, then the ``pes_window`` samples), and a call's inputs one ``(4,
steps)`` array: per step the PES noise draw and the base's effective gravity.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from interact.sim.gripper_kernel import _SIGMA0, _lugre_step, _max, _min

__all__ = ["STATE_FIELDS", "dubey_steps", "pack_constants", "rig_geometry", "rigid_body"]

#: The rig's state in the buffer: the fields of ``dubey_rig._State`` (but the PES
#: samples, which follow), then the held motor torque.
STATE_FIELDS = (
    "finger_angle",
    "finger_rate",
    "slip",
    "slip_rate",
    "slip_acceleration",
    "pad_bristle",
    "support_bristle",
    "pad_force",
    "support_force",
    "pad_friction",
    "support_friction",
    "drive_friction",
    "gravity_load",
    "hand",
    "pull_tangential",
    "pull_normal",
    "slip_amplitude",
    "phase",
    "fsr_fast",
    "fsr_creep",
    "dropped",
    "pes_count",
    "torque",
)
(
    _FINGER_ANGLE,
    _FINGER_RATE,
    _SLIP,
    _SLIP_RATE,
    _SLIP_ACCELERATION,
    _PAD_BRISTLE,
    _SUPPORT_BRISTLE,
    _PAD_FORCE,
    _SUPPORT_FORCE,
    _PAD_FRICTION,
    _SUPPORT_FRICTION,
    _DRIVE_FRICTION,
    _GRAVITY_LOAD,
    _HAND,
    _PULL_TANGENTIAL,
    _PULL_NORMAL,
    _SLIP_AMPLITUDE,
    _PHASE,
    _FSR_FAST,
    _FSR_CREEP,
    _DROPPED,
    _PES_COUNT,
    _TORQUE,
) = range(len(STATE_FIELDS))
_PES = len(STATE_FIELDS)

# The layout of pack_constants: the rig's parameters,
(
    _PAD_STIFFNESS,
    _PAD_DAMPING,
    _SPRING_PRELOAD,
    _SPRING_STIFFNESS,
    _FINGER_INERTIA,
    _DRIVE_DAMPING,
    _DRIVE_FC,
    _DRIVE_FB,
    _DRIVE_V_MIN,
    _LOWER,
    _UPPER,
    _RELEASE_TIME,
    _RELEASE_DURATION,
    _GRIP_LENGTH,
    _OBJECT_MASS,
    _SENSOR_FACE_X,
    _THICKNESS,
    _HAS_OBJECT,
) = range(18)
# the two faces' LuGre coefficients (sigma0, sigma1, sigma2, mu_c, mu_s, vs),
_PAD_LUGRE, _SUPPORT_LUGRE = 18, 24
# the sensors,
(
    _PES_RANGE,
    _QUANTUM,
    _PES_NOISE,
    _SLIP_GAIN,
    _SLIP_RATE_SCALE,
    _ONSET_FREQUENCY,
    _TEXTURE_PERIOD,
    _MAX_FREQUENCY,
    _PES_WINDOW,
    _FSR_FAST_S,
    _FSR_CREEP_S,
) = range(30, 41)
# the rigid-body numbers (rig_geometry), then the pulls: their count and, for each,
# (start, duration, ramp, tangential, normal).
_GEOMETRY, _PULLS = 41, 76
# Within rig_geometry: the finger's axis, placement rotation (row-major) and translation,
# the fingertip frame's translation, the finger body's mass and centre of mass; the
# slip's axis, placement rotation and its body's mass.
_F_AXIS, _F_ROTATION, _F_TRANSLATION, _TIP, _F_MASS, _F_COM = 0, 3, 12, 15, 18, 19
_S_AXIS, _S_ROTATION, _S_MASS = 22, 25, 34


def rig_geometry(model: Any, finger: int, slip: int, tip: int) -> np.ndarray | None:
    """Return the numbers of :func:`rigid_body` from the rig's Pinocchio model.

    The kernel spells out Pinocchio's kinematics, frame Jacobian and generalized gravity
    for the shipped structure only: three joints (the universe, the finger, the slip),
    the finger a ``JointModelRevoluteUnaligned`` and the slip a
    ``JointModelPrismaticUnaligned``, both on the root, the fingertip frame on the
    finger. Returns None for any other model (the rig then steps through Pinocchio).
    """
    structure = (
        model.njoints == 3
        and model.parents[finger] == 0
        and model.parents[slip] == 0
        and model.frames[tip].parentJoint == finger
        and model.joints[finger].shortname() == "JointModelRevoluteUnaligned"
        and model.joints[slip].shortname() == "JointModelPrismaticUnaligned"
    )
    if not structure:
        return None
    finger_placement, finger_inertia = model.jointPlacements[finger], model.inertias[finger]
    return np.concatenate(
        [
            np.asarray(model.joints[finger].extract().axis, dtype=float),
            np.asarray(finger_placement.rotation, dtype=float).reshape(-1),
            np.asarray(finger_placement.translation, dtype=float),
            np.asarray(model.frames[tip].placement.translation, dtype=float),
            [finger_inertia.mass],
            np.asarray(finger_inertia.lever, dtype=float),
            np.asarray(model.joints[slip].extract().axis, dtype=float),
            np.asarray(model.jointPlacements[slip].rotation, dtype=float).reshape(-1),
            [model.inertias[slip].mass],
        ]
    )


def pack_constants(
    rig: Any, finger_limits: tuple[float, float], quantum: float, geometry: np.ndarray
) -> np.ndarray:
    """Lay out a :class:`~interact.sim.dubey_rig.DubeyRig`'s coefficients for the kernel.

    Args:
        rig: The rig (its parameters, sensors, object, pulls and the constants it derives
            from its model).
        finger_limits: The finger joint's position limits (rad).
        quantum: The PES's quantisation step (N).
        geometry: :func:`rig_geometry` of its model.
    """
    p, sensors, grasped = rig.parameters, rig.sensors, rig.grasped
    faces = (
        (0.0,) * 12
        if grasped is None
        else (*grasped.pad_friction.coefficients, *grasped.support_friction.coefficients)
    )
    pulls = [
        (item.start_s, item.duration_s, item.ramp_s, item.tangential_n, item.normal_n)
        for item in rig.perturbations
    ]
    return np.array(
        [
            p.pad_stiffness_n_per_m,
            p.pad_damping_s_per_m,
            p.spring_preload_nm,
            p.spring_stiffness_nm_per_rad,
            rig.finger_inertia,
            rig.drive_damping,
            rig.drive_friction.fc,
            rig.drive_friction.fb,
            rig.drive_friction.v_min,
            *finger_limits,
            p.release_time_s,
            p.release_duration_s,
            p.grip_length_m,
            rig.object_mass,
            rig.sensor_face_x,
            0.0 if grasped is None else grasped.thickness_m,
            0.0 if grasped is None else 1.0,
            *faces,
            sensors.pes_range_n,
            quantum,
            sensors.pes_noise_n,
            sensors.slip_gain,
            sensors.slip_rate_scale_m_per_s,
            sensors.onset_frequency_hz,
            sensors.texture_period_m,
            sensors.max_frequency_hz,
            sensors.pes_window,
            sensors.fsr_fast_s,
            sensors.fsr_creep_s,
            *geometry,
            len(pulls),
            *(value for pull in pulls for value in pull),
        ],
        dtype=float,
    )


_jit = numba.njit(cache=True, fastmath=False, nogil=True)


@_jit
def _entry(a, b, i, j):
    """Entry ``(i, j)`` of the 3x3 product ``a b`` (row-major), summed as Eigen's lazy product."""
    return a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]


@_jit
def _times(a, v):
    """Return ``a v`` (``a`` 3x3 row-major, ``v`` a 3-vector), summed in Eigen's order."""
    return (
        a[0] * v[0] + a[1] * v[1] + a[2] * v[2],
        a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
        a[6] * v[0] + a[7] * v[1] + a[8] * v[2],
    )


@_jit
def _transpose_times(a, v):
    """Return ``a^T v`` for the 3x3 matrix ``a`` (row-major), summed in Eigen's order."""
    return (
        a[0] * v[0] + a[3] * v[1] + a[6] * v[2],
        a[1] * v[0] + a[4] * v[1] + a[7] * v[2],
        a[2] * v[0] + a[5] * v[1] + a[8] * v[2],
    )


@_jit
def _cross(a, b):
    """Return ``a x b`` as Eigen's ``cross``."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


@_jit
def _dot(a, b):
    """Return ``a . b`` of 3-vectors, summed left to right."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit
def _product(a, b):
    """Return the 3x3 product ``a b`` (row-major) as a 9-tuple."""
    return (
        _entry(a, b, 0, 0),
        _entry(a, b, 0, 1),
        _entry(a, b, 0, 2),
        _entry(a, b, 1, 0),
        _entry(a, b, 1, 1),
        _entry(a, b, 1, 2),
        _entry(a, b, 2, 0),
        _entry(a, b, 2, 1),
        _entry(a, b, 2, 2),
    )


@_jit
def _axis_rotation(a, angle):
    """Pinocchio's ``toRotationMatrix(axis, angle)``: the rotation by ``angle`` about ``a``."""
    sin, cos = math.sin(angle), math.cos(angle)
    sx, sy, sz = sin * a[0], sin * a[1], sin * a[2]
    cos1 = 1.0 - cos
    cx, cy, cz = cos1 * a[0], cos1 * a[1], cos1 * a[2]
    xy, xz, yz = cx * a[1], cx * a[2], cy * a[2]
    return (
        cx * a[0] + cos,
        xy - sz,
        xz + sy,
        xy + sz,
        cy * a[1] + cos,
        yz - sx,
        xz - sy,
        yz + sx,
        cz * a[2] + cos,
    )


@_jit
def rigid_body(constants, angle, gravity):
    """Return Pinocchio's quantities of the rig's step at finger ``angle`` (rad).

    Returns ``(tip_x, J_x, J_z, g_finger, g_slip)``: the fingertip's x (m,
    ``data.oMf[tip]`` after ``pin.computeFrameJacobian``), the x and z entries of the
    finger's column of its ``LOCAL_WORLD_ALIGNED`` Jacobian (m/rad), and the generalized
    gravity of the finger (N m) and the slip (N) (``pin.computeGeneralizedGravity``)
    under the effective ``gravity`` (m/s^2, 3 values). Pinocchio's steps: ``liMi =
    jointPlacement * M_joint(q)`` (``oMi``: both joints are on the root), ``oMf = oMi *
    framePlacement``, the Jacobian column ``(oMi.R, oMi.t - oMf.t).act(S)`` =
    ``[t x (R a); R a]``; gravity's ``f = I (liMi.actInv(-g))`` and ``S^T f``, whose
    terms in the (zero) angular part of gravity vanish and are left out: so the slip's
    gravity depends on neither the slip nor its body's centre, the finger's on its
    angle only.
    """
    g = constants[_GEOMETRY:_PULLS]
    origin = (0.0, 0.0, 0.0)
    minus_gravity = (-gravity[0], -gravity[1], -gravity[2])
    # The finger: a revolute joint about its unit axis a.
    axis = g[_F_AXIS : _F_AXIS + 3]
    placement = g[_F_ROTATION : _F_ROTATION + 9]
    rotation = _product(placement, _axis_rotation(axis, angle))
    moved = _times(placement, origin)
    shift = g[_F_TRANSLATION : _F_TRANSLATION + 3]
    translation = (shift[0] + moved[0], shift[1] + moved[1], shift[2] + moved[2])
    lever = _times(rotation, g[_TIP : _TIP + 3])
    tip = (translation[0] + lever[0], translation[1] + lever[1], translation[2] + lever[2])
    offset = (translation[0] - tip[0], translation[1] - tip[1], translation[2] - tip[2])
    linear = _cross(offset, _times(rotation, axis))
    mass = g[_F_MASS]
    force = _transpose_times(rotation, minus_gravity)
    force = (mass * force[0], mass * force[1], mass * force[2])
    g_finger = _dot(axis, _cross(g[_F_COM : _F_COM + 3], force))
    # The slip: a prismatic joint along its unit axis (rotation I; its translation and
    # its body's centre meet only the zero angular part of gravity).
    identity = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    rotation = _product(g[_S_ROTATION : _S_ROTATION + 9], identity)
    force = _transpose_times(rotation, minus_gravity)
    mass = g[_S_MASS]
    force = (mass * force[0], mass * force[1], mass * force[2])
    g_slip = _dot(g[_S_AXIS : _S_AXIS + 3], force)
    return tip[0], linear[0], linear[2], g_finger, g_slip


@_jit
def _pull(c, t):
    """``DubeyRig._pull``: the pulls' (tangential, normal) force at ``t`` (N).

    Each a plateau with raised-cosine edges (:meth:`Perturbation.profile`).
    """
    tangential = normal = 0.0
    for k in range(int(c[_PULLS])):
        start, duration, ramp = c[_PULLS + 1 + 5 * k : _PULLS + 4 + 5 * k]
        u = t - start
        if u <= 0.0 or u >= duration:
            share = 0.0
        else:
            edge = _min(u, duration - u)
            share = 1.0 if edge >= ramp else 0.5 * (1.0 - math.cos(math.pi * edge / ramp))
        tangential += share * c[_PULLS + 4 + 5 * k]
        normal += share * c[_PULLS + 5 + 5 * k]
    return tangential, normal


@_jit
def _hand_share(c, t):
    """``DubeyRig._hand_share``: the weight's share the letting-go hand carries at ``t``."""
    if c[_RELEASE_DURATION] <= 0.0:
        return 0.0
    u = (t - c[_RELEASE_TIME]) / c[_RELEASE_DURATION]
    return 0.0 if u >= 1.0 else 0.5 * (1.0 + math.cos(math.pi * _max(u, 0.0)))


@_jit
def _step(c, s, noise_draw, gravity, t, h):
    """One physics step of ``h`` s from ``t`` (``DubeyRig._physics_step``), in place."""
    noise = c[_PES_NOISE] * noise_draw
    tip_x, jacobian_x, jacobian_z, g_finger, g_slip = rigid_body(c, s[_FINGER_ANGLE], gravity)
    tip_rate_x = jacobian_x * s[_FINGER_RATE]
    tip_rate_z = jacobian_z * s[_FINGER_RATE]
    # Pad contact: Hunt-Crossley foam, unilateral.
    present = c[_HAS_OBJECT] != 0.0 and s[_DROPPED] == 0.0
    face_x = c[_SENSOR_FACE_X] - c[_THICKNESS] if present else c[_SENSOR_FACE_X]
    penetration = tip_x - face_x
    pad = 0.0
    if penetration > 0.0:
        spring = c[_PAD_STIFFNESS] * penetration
        pad = _max(spring * (1.0 + c[_PAD_DAMPING] * tip_rate_x), 0.0)
    if present:
        s[_PULL_TANGENTIAL], s[_PULL_NORMAL] = _pull(c, t)
    else:
        s[_PULL_TANGENTIAL], s[_PULL_NORMAL] = 0.0, 0.0
    s[_GRAVITY_LOAD] = -g_slip if present else 0.0
    pad_friction = 0.0
    if present:
        # Support, quasi-static: N_s = max(N_f + P_n + m g_x, 0).
        mass_normal = c[_OBJECT_MASS] * gravity[0]
        support = _max(pad + s[_PULL_NORMAL] + mass_normal, 0.0)
        slip_speed = s[_SLIP_RATE]
        if t >= c[_RELEASE_TIME]:
            # Slip: m sddot = f_gravity - H + P_t - F_pad - F_support, each face a LuGre.
            # (The gripper's LuGre step reads its coefficients from _SIGMA0 on.)
            s[_PAD_BRISTLE], pad_friction = _lugre_step(
                c[_PAD_LUGRE - _SIGMA0 :], s[_PAD_BRISTLE], slip_speed + tip_rate_z, h, pad
            )
            s[_SUPPORT_BRISTLE], support_friction = _lugre_step(
                c[_SUPPORT_LUGRE - _SIGMA0 :], s[_SUPPORT_BRISTLE], slip_speed, h, support
            )
            s[_HAND] = s[_GRAVITY_LOAD] * _hand_share(c, t)
            acceleration = (
                s[_GRAVITY_LOAD] - s[_HAND] + s[_PULL_TANGENTIAL] - pad_friction - support_friction
            ) / c[_OBJECT_MASS]
            s[_SLIP_RATE] += h * acceleration
            s[_SLIP] += h * s[_SLIP_RATE]
            s[_SLIP_ACCELERATION] = acceleration
            if s[_SLIP] > c[_GRIP_LENGTH]:
                s[_DROPPED] = 1.0
        else:
            s[_HAND] = s[_GRAVITY_LOAD] + s[_PULL_TANGENTIAL]
            support_friction = 0.0
            s[_SLIP_ACCELERATION] = 0.0
        s[_PAD_FRICTION], s[_SUPPORT_FRICTION] = pad_friction, support_friction
    else:
        support = pad
        s[_PAD_FRICTION] = s[_SUPPORT_FRICTION] = 0.0
        s[_SLIP_ACCELERATION] = 0.0
    s[_PAD_FORCE], s[_SUPPORT_FORCE] = pad, support
    # Finger: motor, return spring, gearhead friction, the pad's push and drag.
    spring = c[_SPRING_PRELOAD] + c[_SPRING_STIFFNESS] * s[_FINGER_ANGLE]
    contact = -jacobian_x * pad - jacobian_z * pad_friction
    applied = s[_TORQUE] - spring + contact - g_finger
    # Karnopp (seed 003 eq 1): stick below v_min, Coulomb above.
    finger_rate = s[_FINGER_RATE]
    if abs(finger_rate) < c[_DRIVE_V_MIN]:
        s[_DRIVE_FRICTION] = _min(_max(applied, -c[_DRIVE_FB]), c[_DRIVE_FB])
    else:
        sign = 1.0 if finger_rate > 0.0 else (-1.0 if finger_rate < 0.0 else finger_rate * 0.0)
        s[_DRIVE_FRICTION] = c[_DRIVE_FC] * sign
    rate = (
        finger_rate
        + h
        * (applied - s[_DRIVE_FRICTION] - c[_DRIVE_DAMPING] * finger_rate)
        / (c[_FINGER_INERTIA])
    )
    if rate * finger_rate < 0.0 and abs(applied) <= c[_DRIVE_FB]:
        rate = 0.0  # the velocity crosses zero inside the stick band: the gearhead sticks
    s[_FINGER_RATE] = rate
    angle = s[_FINGER_ANGLE] + h * s[_FINGER_RATE]
    if not c[_LOWER] <= angle <= c[_UPPER]:
        angle = _min(_max(angle, c[_LOWER]), c[_UPPER])
        s[_FINGER_RATE] = 0.0
    s[_FINGER_ANGLE] = angle
    # Sensors: one PES sample (DC load + slip signal + noise), the FSR's lags.
    sliding = present and t >= c[_RELEASE_TIME]
    rate = s[_SLIP_RATE] if sliding else 0.0
    if sliding:
        # A = a N_s (1 - exp(-|v| / v_a)).
        s[_SLIP_AMPLITUDE] = (
            c[_SLIP_GAIN] * _max(support, 0.0) * -math.expm1(-abs(rate) / c[_SLIP_RATE_SCALE])
        )
    else:
        s[_SLIP_AMPLITUDE] = 0.0
    # phi' = 2 pi min(f_0 + |v| / lambda, f_max).
    frequency = _min(c[_ONSET_FREQUENCY] + abs(rate) / c[_TEXTURE_PERIOD], c[_MAX_FREQUENCY])
    s[_PHASE] = (s[_PHASE] + 2.0 * math.pi * frequency * h) % (2.0 * math.pi)
    stress = support + s[_SLIP_AMPLITUDE] * math.sin(s[_PHASE])
    # R tanh(x / R), noise, clipped to [0, R] and quantised (half to even).
    raw = c[_PES_RANGE] * math.tanh(stress / c[_PES_RANGE]) + noise
    raw = _min(_max(raw, 0.0), c[_PES_RANGE])
    window = int(c[_PES_WINDOW])
    count = int(s[_PES_COUNT])
    s[_PES + count % window] = c[_QUANTUM] * round(raw / c[_QUANTUM])
    s[_PES_COUNT] = count + 1
    # The FSR: LP(N_f, tau_fast) and LP(N_f, tau_creep), exact for a held input.
    s[_FSR_FAST] += (pad - s[_FSR_FAST]) * -math.expm1(-h / c[_FSR_FAST_S])
    s[_FSR_CREEP] += (pad - s[_FSR_CREEP]) * -math.expm1(-h / c[_FSR_CREEP_S])


@_jit
def dubey_steps(constants, buffer, inputs, first_step, h):
    """Advance the rig's state by ``inputs.shape[1]`` physics steps of ``h`` s.

    Step ``i`` starts at ``t = (first_step + i) h`` (s), as the rig counts time.

    Args:
        constants: :func:`pack_constants`.
        buffer: :data:`STATE_FIELDS` then the PES samples, changed in place.
        inputs: ``(4, steps)``: per step, the standard normal draw of the PES noise and
            the base's effective gravity (m/s^2, 3 values, the rig frame).
        first_step: The index of the first step.
        h: The physics step (s).
    """
    for i in range(inputs.shape[1]):
        _step(constants, buffer, inputs[0, i], inputs[1:, i], (first_step + i) * h, h)
