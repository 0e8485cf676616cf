"""The wire haptic rig's physics steps, compiled: one call per sensor sample.

:class:`~interact.sim.haptic.HapticRig` steps its slider here. The equations are those
of its float path (``HapticRig._physics_step`` and ``_update_state``: seed 003 sec 2,
the wire of Fig. 1, the hand's minimum-jerk strokes and compliance, the cogging, the end
stops, the drive friction of :mod:`interact.friction`, semi-implicit Euler), the same
operations in the same order on IEEE doubles, compiled by numba: a step of the float
path costs ~25 us of Python calls (a ``pin.aba`` on fresh arrays among them), one call
here takes the five steps between two 1 ms samples in about a microsecond.

Pinocchio stays the reference of the dynamics: for the rig's one prismatic joint on the
root, Featherstone's ABA reduces to ``qddot = D^-1 tau - b`` (no angular velocity, so
the bias force ``v x* I v`` has no component along the axis, and the gravity the joint
sees does not depend on ``q``). :func:`aba_terms` reads ``D^-1`` and ``b`` from
Pinocchio's own ABA, once.

Agreement: ``tests/test_haptic_kernel.py`` holds the kernel to the float path bit for
bit (``==``) on random states and on whole runs of the rig (every friction model with a
float step, cogging, the end stops, a moving hand), and ``D^-1 tau - b`` to ``pin.aba``
bit for bit on random states; both use the C library's ``exp``, ``expm1`` and ``sin``,
and numba without fast-math contracts no multiply-add.

Packing (a numba call type-checks each argument): the rig's coefficients, the friction
model's and the hand's waypoints are one float array (:func:`pack_constants`); the
slider's state and what the truth reads of it one buffer (:data:`STATE_FIELDS`). The
sensors stay in Python, between calls.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
import pinocchio as pin

from interact.friction import CoulombViscous, Dahl, Karnopp, LuGre
from interact.sim.gripper_kernel import _SIGMA0, _lugre_step, _max, _min

__all__ = [
    "FRICTION_COEFFICIENTS",
    "STATE_FIELDS",
    "STATE_INPUTS",
    "aba_terms",
    "haptic_steps",
    "pack_constants",
]

#: The state buffer: what a step reads (the first :data:`STATE_INPUTS`) and writes.
STATE_FIELDS = (
    "q",
    "v",
    "motor_force",
    "friction_state",
    "wire_force",
    "cogging_force",
    "friction_force",
    "applied_cogging",
    "disturbance",
    "tension",
    "anchor_x",
    "anchor_y",
    "anchor_z",
    "direction_x",
    "direction_y",
    "direction_z",
)
(
    _Q,
    _V,
    _MOTOR_FORCE,
    _FRICTION_STATE,
    _WIRE_FORCE,
    _COGGING_FORCE,
    _FRICTION_FORCE,
    _APPLIED_COGGING,
    _DISTURBANCE,
    _TENSION,
    _ANCHOR,
    _,
    _,
    _DIRECTION,
    _,
    _,
) = range(len(STATE_FIELDS))
#: How many of :data:`STATE_FIELDS` a step reads: up to ``cogging_force``.
STATE_INPUTS = _COGGING_FORCE + 1

#: The friction models the kernel steps, by code, with their coefficients in order.
FRICTION_COEFFICIENTS: dict[type, tuple[str, ...]] = {
    CoulombViscous: ("fc", "fv"),
    Karnopp: ("fc", "fb", "v_min"),
    Dahl: ("sigma", "fc"),
    LuGre: ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs"),
}
_COULOMB_VISCOUS, _KARNOPP, _DAHL, _LUGRE = (float(k) for k in range(4))

# The layout of pack_constants: scalars, then the anchor at q = 0, the axis and the
# pulley (3 each), the friction coefficients (6), the hand's times and positions.
(
    _DT,
    _DINV,
    _ABA_BIAS,
    _GRAVITY,
    _LOWER,
    _UPPER,
    _STOP_STIFFNESS,
    _STOP_DAMPING,
    _HAND_STIFFNESS,
    _HAND_DAMPING,
    _COGGING,
    _COGGING_AMPLITUDE,
    _COGGING_PITCH,
    _COGGING_PHASE,
    _FRICTION,
    _WAYPOINTS,
) = range(16)
_ANCHOR_AT_ZERO, _AXIS, _PULLEY, _COEFFICIENTS, _TRAJECTORY = 16, 19, 22, 25, 31


def aba_terms(model: Any, data: Any) -> tuple[float, float]:
    """Return ``(D^-1, b)`` of ``pin.aba`` for a model of one prismatic joint on the root.

    ``b = -ABA(0, 0, 0)`` (``0 D^-1 - b`` is exact) and ``D^-1`` is the joint's as that
    call leaves it in ``data``.
    """
    zero = np.zeros(1)
    bias = -float(pin.aba(model, data, zero, zero, zero)[0])
    return float(data.joints[1].Dinv[0, 0]), bias


def pack_constants(
    dt: float,
    aba: tuple[float, float],
    gravity: float,
    stops: tuple[float, float, float, float],
    wire: tuple[list[float], list[float], list[float]],
    hand: Any,
    cogging: Any,
    friction: Any,
) -> np.ndarray:
    """Lay out the coefficients of a :class:`~interact.sim.haptic.HapticRig` for the kernel.

    Args:
        dt: The physics step (s).
        aba: ``(D^-1, b)`` of :func:`aba_terms`.
        gravity: The generalised gravity force (N).
        stops: The stroke's lower and upper limits (m), the stops' stiffness (N/m) and
            damping (N s/m).
        wire: The anchor at ``q = 0``, the axis of travel and the pulley (world, m).
        hand: The :class:`~interact.sim.haptic.SimulatedHand` (a
            :class:`~interact.sim.haptic.HandTrajectory`'s).
        cogging: The :class:`~interact.sim.haptic.Cogging`, or None.
        friction: A model of one of the types of :data:`FRICTION_COEFFICIENTS`.
    """
    names = FRICTION_COEFFICIENTS[type(friction)]
    coefficients = [float(getattr(friction, n)) for n in names]
    trajectory = hand.trajectory
    return np.array(
        [
            dt,
            *aba,
            gravity,
            *stops,
            hand.stiffness,
            hand.damping,
            0.0 if cogging is None else 1.0,
            0.0 if cogging is None else cogging.amplitude,
            1.0 if cogging is None else cogging.pitch,
            0.0 if cogging is None else cogging.phase,
            float(list(FRICTION_COEFFICIENTS).index(type(friction))),
            float(trajectory.times.size),
            *wire[0],
            *wire[1],
            *wire[2],
            *coefficients,
            *[0.0] * (6 - len(coefficients)),
            *trajectory.times,
            *trajectory.positions,
        ],
        dtype=float,
    )


_jit = numba.njit(cache=True, fastmath=False, nogil=True)


@_jit
def _sign(value):
    """:func:`interact.friction._sign`: 0 at 0, NaN at NaN."""
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else value * 0.0)


@_jit
def _friction_step(c, state, v, dt, applied):
    """Take the model's ``step_values`` on floats: ``(new state, mean force)`` (0: no state)."""
    kind = c[_FRICTION]
    k = c[_COEFFICIENTS : _COEFFICIENTS + 6]
    if kind == _LUGRE:
        # LuGre.step_values is the normal-load step at N = 1 (max(1, 1 nN) 1 and 1 g are
        # exact): the gripper kernel's, its coefficients read where it reads them.
        return _lugre_step(c[_COEFFICIENTS - _SIGMA0 :], state, v, dt, 1.0)
    if kind == _DAHL:
        # Seed 003 eq 3-4 over the increment v dt.
        displacement = v * dt
        limit = k[1] * _sign(displacement)
        x = k[0] * abs(displacement) / k[1]
        phi = -math.expm1(-x) / _max(x, 1e-300) if x > 0.0 else 1.0
        return limit + (state - limit) * math.exp(-x), limit + (state - limit) * phi
    if kind == _KARNOPP:
        if abs(v) < k[2]:
            return 0.0, _min(_max(applied, -k[1]), k[1])  # seed 003 eq 1, stick
        return 0.0, k[0] * _sign(v)  # eq 1, slip
    return 0.0, k[0] * _sign(v) + k[1] * v  # _COULOMB_VISCOUS: fc sgn(v) + fv v


@_jit
def _hand_sample(c, t):
    """:meth:`HandTrajectory.sample`: the hand's position (m) and velocity (m/s) at ``t``."""
    n = int(c[_WAYPOINTS])
    times = c[_TRAJECTORY : _TRAJECTORY + n]
    positions = c[_TRAJECTORY + n : _TRAJECTORY + 2 * n]
    if t <= times[0]:
        return positions[0], 0.0
    if t >= times[n - 1]:
        return positions[n - 1], 0.0
    lo, hi = 0, n  # bisect.bisect_right
    while lo < hi:
        mid = (lo + hi) // 2
        if t < times[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1
    # Minimum jerk (Flash & Hogan 1985) between waypoints i and i + 1.
    length = times[i + 1] - times[i]
    s = (t - times[i]) / length
    move = positions[i + 1] - positions[i]
    shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    rate = 30.0 * s * s * (1.0 - s) * (1.0 - s) / length
    return positions[i] + move * shape, move * rate


@_jit
def _update_state(c, s, t):
    """``HapticRig._update_state``: the wire, its tension and force, the cogging, at ``t``."""
    q, v = s[_Q], s[_V]
    anchor, direction = s[_ANCHOR : _ANCHOR + 3], s[_DIRECTION : _DIRECTION + 3]
    for j in range(3):
        anchor[j] = c[_ANCHOR_AT_ZERO + j] + q * c[_AXIS + j]
        direction[j] = c[_PULLEY + j] - anchor[j]  # towards the pulley, normalised below
    length = math.sqrt(
        direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2]
    )
    for j in range(3):
        direction[j] = direction[j] / length
    # SimulatedHand.tension: the wire only pulls.
    hand_position, hand_velocity = _hand_sample(c, t)
    stretch = hand_position - q
    tension = 0.0
    if stretch > 0.0:
        pull = c[_HAND_STIFFNESS] * stretch + c[_HAND_DAMPING] * (hand_velocity - v)
        tension = _max(0.0, pull)
    s[_TENSION] = tension
    a = _AXIS
    along = c[a] * direction[0] + c[a + 1] * direction[1] + c[a + 2] * direction[2]
    s[_WIRE_FORCE] = tension * along
    s[_COGGING_FORCE] = 0.0
    if c[_COGGING] != 0.0:
        angle = 2.0 * math.pi * q / c[_COGGING_PITCH] + c[_COGGING_PHASE]
        s[_COGGING_FORCE] = c[_COGGING_AMPLITUDE] * math.sin(angle)


@_jit
def _step(c, s, t_next):
    """``HapticRig._physics_step`` on floats, in place; ``t_next`` the time after it."""
    dt, q, v = c[_DT], s[_Q], s[_V]
    beyond = _min(q - c[_LOWER], 0.0) + _max(q - c[_UPPER], 0.0)
    stop = 0.0 if beyond == 0.0 else -(c[_STOP_STIFFNESS] * beyond + c[_STOP_DAMPING] * v)
    applied = s[_MOTOR_FORCE] + s[_WIRE_FORCE] + s[_COGGING_FORCE] + stop
    gravity = c[_GRAVITY]
    s[_FRICTION_STATE], friction = _friction_step(c, s[_FRICTION_STATE], v, dt, applied - gravity)
    s[_FRICTION_FORCE] = friction
    s[_APPLIED_COGGING] = s[_COGGING_FORCE]
    s[_DISTURBANCE] = -gravity - friction + s[_COGGING_FORCE] + stop
    # ABA of the one prismatic joint (aba_terms), semi-implicit Euler.
    acceleration = c[_DINV] * (applied - friction) - c[_ABA_BIAS]
    s[_V] = v + dt * acceleration
    s[_Q] = q + dt * s[_V]
    _update_state(c, s, t_next)


@_jit
def haptic_steps(constants, state, steps, first_step):
    """Advance the rig's ``state`` (:data:`STATE_FIELDS`) by ``steps`` physics steps.

    Step ``i`` ends at ``t = (first_step + i + 1) dt`` (s), as the rig counts time.
    """
    dt = constants[_DT]
    for i in range(steps):
        _step(constants, state, (first_step + i + 1) * dt)
