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

import numpy as np
import pinocchio as pin

from interact.errors import ConfigurationError, ModelError, check_positive, check_whole_steps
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
        self._wrench6_meas: list[float] = []
        self._advance_steps: tuple[float, int] = (math.nan, 0)
        self.reset(robot.neutral() if q0 is None else q0, v0)

    # ---------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Plant time (s)."""
        return self._time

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
        self._q_meas, self._dq_meas = q_meas.tolist(), dq_meas.tolist()
        self._steps_per_encoder = self._steps_per(self.encoders.period, "encoders.period")
        self._steps_per_force = self._steps_per(self.force_sensor.period, "force_sensor.period")
        wrist = self.wrist_sensor
        self._steps_per_wrist = (
            0 if wrist is None else self._steps_per(wrist.period, "wrist_sensor.period")
        )
        # The first force sample sees the arm as held at t = 0 (brakes on): zero
        # joint acceleration, whatever torque will be applied afterwards.
        self._kernel.sample_wrenches(np.zeros(self.robot.nv))
        self._true_wrenches = self._kernel.wrenches.tolist()
        self._sample_wrench()
        self._fresh = {"q", "dq", "wrench"}
        if wrist is not None:
            self._sample_wrench6()
            self._fresh.add("wrench6")
        return self.observe()

    def _steps_per(self, period: float, name: str) -> int:
        return check_whole_steps(name, period, self.physics_dt, "physics_dt")

    # ------------------------------------------------------------ interface

    def observe(self) -> Observation:
        """Return the held sensor readings; ``fresh`` names those sampled since the last call."""
        values = np.array(self._q_meas + self._dq_meas + self._wrench_meas + self._wrench6_meas)
        observation = Observation(
            self._time, SignalRecord(self._observation_layout, values), frozenset(self._fresh)
        )
        self._fresh = set()
        return observation

    def apply(self, command: Command) -> None:
        """Hold the joint torques of ``command`` (N m), saturated at the effort limits.

        Raises:
            ControllerError: Wrong size or non-finite torques.
        """
        effort = checked_effort(command, self.robot.nv, "the arm")
        held = self._applied_torque
        if self.saturate:  # checked_effort's clip, written into the held torque in place
            limits = self.torque_limits
            np.minimum(np.maximum(effort, -limits, out=held), limits, out=held)
        else:
            held[:] = effort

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
        if self.spatial:
            return self._spatial_truth()
        fx, fz, px, pz, nx, nz, depth, x, z = self._kernel.contact.tolist()
        q = self._q.tolist()
        values = (
            q
            + self._v.tolist()
            + [x, z, sum(q) + self._pitch_offset]
            + self._applied_torque.tolist()
            + [fx, fz, px, pz, nx, nz, depth, float(depth > 0.0)]
            + self._true_wrenches
        )
        return SignalRecord(self._truth_layout, np.array(values))

    def _spatial_truth(self) -> SignalRecord:
        contact = self._kernel.contact3.tolist()
        depth = contact[9]
        values = (
            self._q.tolist()
            + self._v.tolist()
            + contact[10:13]
            + self._applied_torque.tolist()
            + contact[0:9]
            + [depth, float(depth > 0.0)]
            + self._true_wrenches6
        )
        return SignalRecord(self._truth_layout, np.array(values))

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
        per_encoder, per_force = self._steps_per_encoder, self._steps_per_force
        per_wrist = self._steps_per_wrist
        while steps > 0:
            index = self._step_index
            to_encoder = per_encoder - index % per_encoder
            to_force = per_force - index % per_force
            to_wrist = per_wrist - index % per_wrist if per_wrist else steps
            chunk = min(steps, to_encoder, to_force, to_wrist)
            sample_force = chunk == to_force
            sample_wrist = per_wrist > 0 and chunk == to_wrist
            self._kernel.advance(chunk, sample_force or sample_wrist)
            self._step_index = index = index + chunk
            self._time = index * self.physics_dt
            steps -= chunk
            if chunk == to_encoder:
                self._q_meas, self._dq_meas = self.encoders.sample_values(self._q.tolist())
                self._fresh.update(("q", "dq"))
            if sample_force:
                self._true_wrenches = self._kernel.wrenches.tolist()
                self._sample_wrench()
                self._fresh.add("wrench")
            if sample_wrist:
                self._sample_wrench6()
                self._fresh.add("wrench6")

    def _physics_step(self) -> None:
        """One physics step (with the sensor samples due at its end)."""
        self._run_steps(1)

    def _sample_wrench(self) -> None:
        w = self._true_wrenches
        true_wrench = [w[0] + w[3], w[1] + w[4], w[2] + w[5]]
        self._wrench_meas = self.force_sensor.sample_values(self._time, true_wrench)

    def _sample_wrench6(self) -> None:
        """Sample the 6-axis sensor: the tool's load plus the contact, sensor frame."""
        wrist = self.wrist_sensor
        if wrist is None:
            return
        w = self._true_wrenches6 = self._kernel.wrenches6.tolist()
        true_wrench = [a + b for a, b in zip(w[0:6], w[6:12], strict=True)]
        self._wrench6_meas = wrist.sample_values(self._time, true_wrench)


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
