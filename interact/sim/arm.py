"""The arm plant: a Pinocchio rigid-body model touching obstacles it alone knows.

Integrator (one physics step of length ``dt``), semi-implicit (symplectic) Euler over
Pinocchio's forward dynamics:

1. the contact force on the tip wheel (planar scene, `contact.py`) or ball (spatial,
   `ball_contact.py`) at the current state, an external force on the tip's joint;
2. ``a = ABA(q, v, tau - Fv v, f_ext)``, ``v_free = v + dt a``;
3. the Coulomb joint friction impulse from the box LCP of `joint_friction.py`
   (true sticking), ``v+ = v_free - dt B^-1 f``;
4. ``q+ = q (+) dt v+``, and the kinematics and contact at ``(q+, v+)`` for the next
   step and for :meth:`Simulator.truth`.

``physics_dt``: :data:`REFERENCE_PHYSICS_DT` = 0.1 ms, the default and the reference,
or :data:`FAST_PHYSICS_DT` = 1 ms, one physics step per 1 ms control period
(``tests/test_fast_mode.py`` bounds its departure from the reference). The steps run
compiled (:mod:`interact.sim.arm_kernel`); inputs are checked at the API (construction,
:meth:`Simulator.reset`, :meth:`Simulator.apply`), and one call advances the plant to
the next sensor sample.

Sensors, each sample-and-held: joint encoders (quantised, 1 kHz by default) and the
wrist force/torque sensor (2 ms), which reads the wrench the tool (everything beyond
the sensor frame: seed 004's "sensor tip") exerts on it, from the tool's spatial
Newton-Euler equation with its true inertia: ``f = f_gravity + f_contact - (Y a + v x*
Y v)``, in the sensor frame. Observation (:class:`~interact.signals.SignalRecord`):
``"q"`` (rad), ``"dq"`` (rad/s), ``"wrench"`` ``[f_x, f_y, tau_z]`` (N, N, N m) in the
sensor frame, and with a 6-axis sensor ``"wrench6"`` ``[f; tau]``. Command effort: joint
torques (N m), saturated at the model's effort limits. Why: docs/design/arm-plant.md.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import (
    ConfigurationError,
    ControllerError,
    ModelError,
    check_positive,
    check_whole_steps,
)
from interact.robot import Robot
from interact.signals import SignalLayout, SignalRecord
from interact.sim.arm_kernel import ArmKernel
from interact.sim.ball_contact import BallContact
from interact.sim.contact import PenaltyContact
from interact.sim.effort import checked_effort
from interact.sim.joint_friction import CoulombFrictionSolver
from interact.sim.obstacles import Environment
from interact.sim.obstacles3d import SpatialEnvironment
from interact.sim.sensors import (
    SMART3S2_ENCODER_RESOLUTION,
    Encoders,
    ForceTorqueSensor,
    SpatialForceTorqueSensor,
)
from interact.types import Command, Observation

__all__ = ["FAST_PHYSICS_DT", "REFERENCE_PHYSICS_DT", "Simulator"]

REFERENCE_PHYSICS_DT = 1e-4
"""The reference physics step (s): the default."""

FAST_PHYSICS_DT = 1e-3
"""The fast mode's physics step (s): one step per 1 ms control period."""

_jit = numba.njit(cache=True, fastmath=False, nogil=True)
_FLOAT = np.dtype(np.float64)
_ENCODERS, _WRENCH, _WRENCH6 = 1, 2, 4  # the sensors' bits of a fresh mask
_SIGNALS = ((_ENCODERS, ("q", "dq")), (_WRENCH, ("wrench",)), (_WRENCH6, ("wrench6",)))
_FRESH = tuple(
    frozenset(name for bit, names in _SIGNALS if mask & bit for name in names) for mask in range(8)
)
"""The observation's fresh names by mask (the sensors sampled since the last one)."""
_NEVER = 1 << 62  # the steps between samples of a sensor the plant does not have
_LOCAL = pin.ReferenceFrame.LOCAL
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# Joints whose configuration is a plain vector: q (+) dv = q + dv.
_VECTOR_JOINTS = {
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
}


def _is_downstream(model: pin.Model, index: int, ancestor: int) -> bool:
    """Return True if frame ``index`` hangs (through fixed frames) below frame ``ancestor``.

    The walk up ``parentFrame`` stops at the root and at a frame that is its own parent
    (Pinocchio 4.1's reduced models have such frames).
    """
    while index != 0:
        parent = model.frames[index].parentFrame
        if parent == ancestor:
            return True
        if parent == index:
            return False
        index = parent
    return False


def _downstream_inertia(model: pin.Model, sensor_id: int) -> pin.Inertia:
    """Sum of the inertias of the frames fixed beyond ``sensor_id``, in its frame."""
    sensor = model.frames[sensor_id]
    total = pin.Inertia.Zero()
    for index, frame in enumerate(model.frames):
        if frame.parentJoint == sensor.parentJoint and _is_downstream(model, index, sensor_id):
            total += (sensor.placement.inverse() * frame.placement).act(frame.inertia)
    return total


class Simulator:
    """The true plant of a fixed-base arm with a tip wheel or ball and a wrist force sensor.

    A planar :class:`~interact.sim.obstacles.Environment` touches a wheel in the world
    x-z plane (:class:`PenaltyContact`); a
    :class:`~interact.sim.obstacles3d.SpatialEnvironment` a ball tip in space
    (:class:`~interact.sim.ball_contact.BallContact`), and the observation adds the
    6-axis sensor's ``"wrench6"``. An example-robot-data arm names its frames: e.g.
    ``contact_frame="panda_hand_tcp", sensor_frame="panda_link8"`` (Panda's flange:
    the hand and fingers are the tool) or ``contact_frame=sensor_frame="tool0"`` (UR5).

    Args:
        robot: The true model. The simulator owns its own ``pin.Data``.
        environment: Obstacles (only the simulator knows them), planar or spatial.
        q0: Initial configuration (rad).
        v0: Initial velocity (rad/s); zero by default.
        physics_dt: Physics step (s): :data:`REFERENCE_PHYSICS_DT` (0.1 ms, default) or
            :data:`FAST_PHYSICS_DT` (1 ms, the fast mode), or any step whose multiples
            make the sensor periods.
        contact: Penalty contact law: :class:`PenaltyContact` at the wheel (planar
            scene, the default) or :class:`BallContact` at the ball (spatial scene).
        contact_frame: Frame at the wheel's (or ball's) centre.
        sensor_frame: The force sensor's measuring frame (its y axis along the tool).
        encoders: Joint encoders; default: the SMART3-S2 resolvers (see sensors.py) if
            the robot has 3 joints, else 1e-5 rad counts, at 1 kHz.
        force_sensor: The planar wrist sensor; default ``ForceTorqueSensor()``.
        wrist_sensor: A 6-axis wrist sensor at ``sensor_frame`` (signal ``"wrench6"``);
            default ``SpatialForceTorqueSensor()`` in a spatial scene, none in a planar one.
        viscous_friction: Apply the model's viscous joint friction ``Fv qdot``.
        coulomb_friction: Apply the model's Coulomb joint friction (with sticking).
        saturate: Clip commanded torques at the model's effort limits (a joint whose
            URDF declares 0 has none).
        joint_stops: Mechanical end stops at the position limits: a stiff spring and
            damper (``stop_stiffness`` N m/rad, ``stop_damping`` N m s/rad) acting only
            beyond a limit (none on a joint whose URDF range has zero width).

    Raises:
        ModelError: A frame is missing or q0 has the wrong size.
        ConfigurationError: A sensor period is not a whole multiple of ``physics_dt``, or
            the contact law does not fit the scene.
    """

    def __init__(
        self,
        robot: Robot,
        environment: Environment | SpatialEnvironment | None = None,
        q0: np.ndarray | None = None,
        v0: np.ndarray | None = None,
        physics_dt: float = REFERENCE_PHYSICS_DT,
        contact: PenaltyContact | BallContact | None = None,
        contact_frame: str = "tip",
        sensor_frame: str = "sensor",
        encoders: Encoders | None = None,
        force_sensor: ForceTorqueSensor | None = None,
        wrist_sensor: SpatialForceTorqueSensor | None = None,
        viscous_friction: bool = True,
        coulomb_friction: bool = True,
        saturate: bool = True,
        joint_stops: bool = True,
        stop_stiffness: float = 2.0e4,
        stop_damping: float = 200.0,
    ):
        self.robot = robot
        self.model = robot.model
        self.environment = environment or Environment()
        self.spatial = isinstance(self.environment, SpatialEnvironment)
        self.physics_dt = check_positive("physics_dt", physics_dt)
        self.contact_law = _contact_law(contact, self.spatial)
        self.contact_id = robot.frame_id(contact_frame)
        self.sensor_id = robot.frame_id(sensor_frame)
        self.contact_joint = self.model.frames[self.contact_id].parentJoint
        self.tool_inertia = _downstream_inertia(self.model, self.sensor_id)
        if encoders is None:
            resolution = SMART3S2_ENCODER_RESOLUTION if robot.nv == 3 else np.full(robot.nv, 1e-5)
            encoders = Encoders(resolution)
        if len(encoders.resolution) != robot.nv:
            raise ModelError(
                f"encoders have {len(encoders.resolution)} channels, robot has {robot.nv} joints",
                len(encoders.resolution),
            )
        self.encoders = encoders
        self.force_sensor = force_sensor or ForceTorqueSensor()
        if wrist_sensor is None and self.spatial:
            wrist_sensor = SpatialForceTorqueSensor()
        self.wrist_sensor = wrist_sensor
        self.viscous = robot.viscous_friction if viscous_friction else np.zeros(robot.nv)
        self.coulomb = CoulombFrictionSolver(
            robot.coulomb_friction if coulomb_friction else np.zeros(robot.nv)
        )
        self.saturate = saturate
        # A joint whose URDF declares no limit gets no saturation and no end stops.
        self.torque_limits = robot.declared_torque_limits
        self._shape = (robot.nv,)  # of a command's effort
        self.joint_stops = joint_stops
        self.stop_stiffness = check_positive("stop_stiffness", stop_stiffness)
        self.stop_damping = check_positive("stop_damping", stop_damping)
        self._lower, self._upper = robot.declared_position_limits
        self._pitch_offset = _pitch_offset(robot, contact_frame)
        self._kernel = ArmKernel(
            self.model,
            self.contact_id,
            self.sensor_id,
            self.tool_inertia,
            self.environment,
            self.contact_law.law(),
            self.viscous,
            self.coulomb.coulomb,
            (self._lower, self._upper),
            self.physics_dt,
            (self.stop_stiffness, self.stop_damping) if joint_stops else None,
            self.coulomb.tolerance,
            self.coulomb.max_sweeps,
        )
        # The plant's state lives in the kernel's buffers (advanced in place).
        self._q, self._v = self._kernel.q, self._kernel.v
        self._applied_torque = self._kernel.applied
        nv = robot.nv
        signals = [("q", nv), ("dq", nv), ("wrench", 3)]
        self._observation_layout = SignalLayout(
            signals + ([("wrench6", 6)] if wrist_sensor is not None else [])
        )
        # The held readings, written by the sensors as they sample (observation order).
        self._readings = np.zeros(self._observation_layout.size)
        self._wrench_at = 2 * nv
        d, w = (3, 6) if self.spatial else (2, 3)
        self._truth_layout = SignalLayout(
            [
                ("q", robot.nq),
                ("dq", nv),
                ("tip_position" if self.spatial else "tip_pose", 3),
                ("torque", nv),
                ("contact_force", d),
                ("contact_point", d),
                ("contact_normal", d),
                ("penetration", ()),
                ("in_contact", ()),
                ("tool_wrench", w),
                ("contact_wrench", w),
            ]
        )
        self._advance_steps: tuple[float, int] = (math.nan, 0)
        self.reset(robot.neutral() if q0 is None else q0, v0)

    # ---------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Plant time (s)."""
        return self._time

    @property
    def torque_limits(self) -> np.ndarray:
        """The effort limits (N m) :meth:`apply` saturates at, ``inf`` for none; settable."""
        return self._torque_limits

    @torque_limits.setter
    def torque_limits(self, limits: ArrayLike) -> None:
        array = np.array(limits, dtype=float)
        if array.shape != (self.robot.nv,) or not np.all(array >= 0.0):
            raise ConfigurationError(
                "torque_limits", limits, f"needs {self.robot.nv} limits >= 0 (inf for none)"
            )
        self._torque_limits = array

    @property
    def q(self) -> np.ndarray:
        """True joint positions (rad). For tests and metrics; controllers never see it."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """True joint velocities (rad/s)."""
        return self._v.copy()

    @property
    def contact_state(self) -> list[float]:
        """The contact now: ``(fx, fz, px, pz, nx, nz, depth, x, z)`` (world x-z plane; N, m).

        The force on the contact frame's body, where it acts, the surface normal, the
        penetration and the contact frame's origin (as :meth:`truth`'s contact signals).
        In a spatial scene, the same in 3-D: ``(f, p, n, depth, centre)``, 13 floats.
        """
        return (self._kernel.contact3 if self.spatial else self._kernel.contact).tolist()

    @property
    def external_wrenches(self) -> np.ndarray:
        """``(nv, 6)`` wrenches on the joints besides the contact, held over the steps.

        Each row is the wrench on that joint's body in the joint's local frame, ``[f;
        n]`` (N, N m), as ``pin.aba``'s ``f_ext``; write into it (a carried end
        effector's load, :class:`~interact.sim.mounted.MountedPlant`). One on the force
        sensor's joint acts on the tool: the sensor reads it. Zero unless written;
        :meth:`reset` leaves it as it is.
        """
        return self._kernel.external

    def reset(self, q0: np.ndarray, v0: np.ndarray | None = None) -> Observation:
        """Put the arm at ``(q0, v0)``, time 0, and take a first sample of every sensor."""
        q = self.robot.check_configuration(q0, "q0")
        v = np.zeros(self.robot.nv) if v0 is None else self.robot.check_velocity(v0, "v0")
        self._time = 0.0
        self._step_index = 0
        self._applied_torque[:] = 0.0
        self._kernel.reset(q, v)
        q_meas, dq_meas = self.encoders.reset(self._q, self._v)
        nv = self.robot.nv
        self._readings[:nv], self._readings[nv : 2 * nv] = q_meas, dq_meas
        wrist = self.wrist_sensor
        self._sample_steps = (
            self._steps_per(self.encoders.period, "encoders.period"),
            self._steps_per(self.force_sensor.period, "force_sensor.period"),
            _NEVER if wrist is None else self._steps_per(wrist.period, "wrist_sensor.period"),
        )
        # The first force sample sees the arm as held at t = 0 (brakes on): zero
        # joint acceleration, whatever torque will be applied afterwards.
        self._kernel.sample_wrenches(np.zeros(nv))
        self._fresh = _ENCODERS
        self._sample_wrench()
        self._sample_wrench6()
        return self.observe()

    def _steps_per(self, period: float, name: str) -> int:
        return check_whole_steps(name, period, self.physics_dt, "physics_dt")

    # ------------------------------------------------------------ interface

    def observe(self) -> Observation:
        """Return the held sensor readings; ``fresh`` names those sampled since the last call."""
        fresh, self._fresh = self._fresh, 0
        record = SignalRecord(self._observation_layout, self._readings.copy())
        return Observation(self._time, record, _FRESH[fresh])

    def apply(self, command: Command) -> None:
        """Hold the joint torques of ``command`` (N m), saturated at the effort limits.

        Raises:
            ControllerError: Wrong size or non-finite torques.
        """
        effort = command.effort
        if not (
            type(effort) is np.ndarray and effort.dtype is _FLOAT and effort.shape == self._shape
        ):
            effort = checked_effort(command, self.robot.nv, "the arm")
        if not _hold(effort, self._torque_limits, self.saturate, self._applied_torque):
            raise ControllerError(f"command effort is not finite: {effort}", effort)

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` s (the control period: a whole number of physics steps).

        Raises:
            ConfigurationError: ``duration`` is not a whole multiple (>= 1) of ``physics_dt``.
        """
        last, steps = self._advance_steps
        if duration != last:
            steps = check_whole_steps("duration", duration, self.physics_dt, "physics_dt")
            self._advance_steps = (duration, steps)
        self._run_steps(steps)

    def truth(self) -> SignalRecord:
        """Return the true state for logs and metrics: joints, tip, contact, wrenches.

        Signals: ``q`` (rad), ``dq`` (rad/s), ``tip_pose`` ``[x, y, phi]`` of the contact
        frame (m, m, rad; seed 004 eq 1, ``phi`` NaN for a non-planar arm), ``torque``
        (the applied, saturated joint torques, N m), ``contact_force``,
        ``contact_point``, ``contact_normal`` (world x-z plane, N and m),
        ``penetration`` (m), ``in_contact`` (0 or 1), ``tool_wrench`` and
        ``contact_wrench`` (the true sensor-frame parts of the last force sample). In
        a spatial scene: ``tip_position`` (the ball's centre, world, m) for
        ``tip_pose``, the contact signals in 3-D (world) and the wrenches 6-axis.
        """
        values = np.empty(self._truth_layout.size)
        q, v, torque = self._q, self._v, self._applied_torque
        if self.spatial:
            _spatial_truth(q, v, torque, self._kernel.contact3, self._true_wrenches6, values)
        else:
            contact, wrenches = self._kernel.contact, self._true_wrenches
            _planar_truth(q, v, torque, contact, wrenches, self._pitch_offset, values)
        return SignalRecord(self._truth_layout, values)

    def energy(self) -> float:
        """Kinetic + gravitational potential + contact and end-stop spring energy (J)."""
        kinetic = self.robot.kinetic_energy(self._q, self._v)
        potential = self.robot.potential_energy(self._q)
        depth = self._kernel.contact3[9] if self.spatial else self._kernel.contact[6]
        spring = 0.5 * self.contact_law.stiffness * float(depth) ** 2
        if self.joint_stops:
            beyond = np.minimum(self._q - self._lower, 0.0) + np.maximum(self._q - self._upper, 0.0)
            spring += 0.5 * self.stop_stiffness * float(beyond @ beyond)
        return kinetic + potential + spring

    # --------------------------------------------------------------- physics

    def _run_steps(self, steps: int) -> None:
        """Advance ``steps`` physics steps, stopping at each sensor sample to take it."""
        per_encoder, per_force, per_wrist = self._sample_steps
        index = self._step_index
        while steps > 0:
            chunk = 1  # one step needs no search (the fast mode's period)
            if steps > 1:  # up to the next sample of any sensor
                chunk = min(
                    steps,
                    per_encoder - index % per_encoder,
                    per_force - index % per_force,
                    per_wrist - index % per_wrist,
                )
            index += chunk
            steps -= chunk
            self._step_index = index
            sample_force, sample_wrist = index % per_force == 0, index % per_wrist == 0
            self._kernel.advance(chunk, sample_force or sample_wrist)
            self._time = index * self.physics_dt
            if index % per_encoder == 0:
                self.encoders.sample_into(self._q, self._readings)
                self._fresh |= _ENCODERS
            if sample_force:
                self._sample_wrench()
            if sample_wrist:
                self._sample_wrench6()

    def _physics_step(self) -> None:
        """One physics step (with the sensor samples due at its end)."""
        self._run_steps(1)

    def _sample_wrench(self) -> None:
        """Sample the planar sensor: the tool's load plus the contact, sensor frame."""
        wrenches = self._true_wrenches = self._kernel.wrenches  # for truth(), as sampled
        if self.wrist_sensor is not None:  # whose samples rewrite them: a copy
            self._true_wrenches = wrenches.copy()
        start = self._wrench_at
        self.force_sensor.sample_into(self._time, wrenches, self._readings[start : start + 3])
        self._fresh |= _WRENCH

    def _sample_wrench6(self) -> None:
        """Sample the 6-axis sensor: the tool's load plus the contact, sensor frame."""
        wrist = self.wrist_sensor
        if wrist is None:
            return
        wrenches = self._kernel.wrenches6
        self._true_wrenches6 = wrenches.copy()  # for truth() until the next wrist sample
        start = self._wrench_at + 3
        wrist.sample_into(self._time, wrenches, self._readings[start : start + 6])
        self._fresh |= _WRENCH6


@_jit
def _hold(effort, limits, saturate, held):
    """Write ``effort`` into ``held``, clipped to ``[-limits, limits]`` if ``saturate``.

    Returns False, writing nothing, if an entry is not finite. The clip picks as
    ``np.minimum(np.maximum(effort, -limits), limits)``.
    """
    for value in effort:
        if not math.isfinite(value):
            return False
    for i in range(len(effort)):
        value = effort[i]
        if saturate:
            low, high = -limits[i], limits[i]
            value = value if value >= low else low
            value = value if value <= high else high
        held[i] = value
    return True


@_jit
def _put(out, start, values):
    """Copy ``values`` into ``out`` from index ``start``; return the index after them."""
    for k in range(len(values)):
        out[start + k] = values[k]
    return start + len(values)


@_jit
def _planar_truth(q, v, torque, contact, wrenches, pitch_offset, out):
    """:meth:`Simulator.truth` of a planar scene into ``out``, in its layout's order.

    ``contact`` is the kernel's ``(fx, fz, px, pz, nx, nz, depth, x, z)``; the tip
    pose ``[x, z, phi]`` with ``phi = q1 + ... + qn + pitch_offset`` (rad).
    """
    i = _put(out, _put(out, 0, q), v)
    pitch = 0.0
    for angle in q:
        pitch += angle
    out[i], out[i + 1], out[i + 2] = contact[7], contact[8], pitch + pitch_offset
    i = _put(out, _put(out, i + 3, torque), contact[0:7])
    out[i] = 1.0 if contact[6] > 0.0 else 0.0
    _put(out, i + 1, wrenches)


@_jit
def _spatial_truth(q, v, torque, contact3, wrenches6, out):
    """:meth:`Simulator.truth` of a spatial scene into ``out``, in its layout's order.

    ``contact3`` is the kernel's ``(f, p, n, depth, centre)`` (13 floats, world).
    """
    i = _put(out, _put(out, _put(out, 0, q), v), contact3[10:13])
    i = _put(out, _put(out, i, torque), contact3[0:10])
    out[i] = 1.0 if contact3[9] > 0.0 else 0.0
    _put(out, i + 1, wrenches6)


def _contact_law(
    contact: PenaltyContact | BallContact | None, spatial: bool
) -> PenaltyContact | BallContact:
    """Return the contact law that fits the scene: a wheel in a planar one, a ball in space."""
    wanted = BallContact if spatial else PenaltyContact
    if contact is None:
        return wanted()
    if not isinstance(contact, wanted):
        scene = "a SpatialEnvironment" if spatial else "a planar Environment"
        raise ConfigurationError(
            "contact", type(contact).__name__, f"{scene} takes a {wanted.__name__}"
        )
    return contact


def _pitch_offset(robot: Robot, frame: str) -> float:
    """``phi - (q1 + ... + qn)`` of ``frame`` for a planar arm (constant), NaN otherwise."""
    try:
        q = robot.neutral()
        return float(robot.task_pose(q, frame)[2] - sum(q.tolist()))
    except ModelError:
        return math.nan
