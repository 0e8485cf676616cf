"""The base of the one-motor rigs: fixed physics steps, a checked torque, held sensor readings.

The gripper of seed 000 (:class:`~interact.sim.gripper_plant.GripperPlant`), the grasp
rig of seed 001 (:class:`~interact.sim.dubey_rig.DubeyRig`) and the MARS finger of seed
002 (:class:`~interact.sim.underactuated_finger.UnderactuatedFinger`) each take one
motor torque (N m) and follow the :class:`~interact.types.Plant` protocol through
:class:`RigPlant`, which owns what they share:

* time in whole physics steps of a fixed length ``h`` (after ``k`` steps it is ``k h``);
  :meth:`RigPlant.advance` refuses any duration that is not a whole number of steps
  (:func:`interact.errors.check_whole_steps`);
* :meth:`RigPlant.apply` checks the command (one finite torque, else
  :class:`~interact.errors.ControllerError`) and hands it to the rig;
* sensors sample and hold: every ``n`` physics steps (from ``t = 0``), or at each
  :meth:`RigPlant.observe`; ``fresh`` names those read since the previous observation;
  held readings are read-only arrays;
* :meth:`RigPlant.set_base_motion` keeps the effective gravity of the rig's base in
  the rig's own Pinocchio model (:class:`~interact.sim.base_motion.ModelGravity`);
* for a carrier (:class:`~interact.sim.mounted.MountedPlant`),
  :meth:`RigPlant.payload_model` (the rig without its object, every joint locked) and
  :meth:`RigPlant.held_object` (the object's mass, centre, slip axis, slip
  acceleration, and whether it is still in the grip).

A rig implements ``_reset_state()``, ``_physics_step(t, h)`` (one step from time ``t``),
``_read_sensors()``, ``truth()``, ``configuration()`` and ``held_object()``; one whose
step is compiled overrides ``_physics_steps(n)`` too (the steps between two sensor
samples in one call). Why whole steps: docs/design/rigs.md.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import ConfigurationError, check_positive, check_whole_steps
from interact.robot import Robot
from interact.signals import SignalRecord
from interact.sim.base_motion import BaseAcceleration, BaseMotion, ModelGravity
from interact.sim.effort import checked_effort
from interact.types import Command, Observation

__all__ = ["HeldObject", "RigPlant", "body_centre", "check_rig_model", "prismatic_axis"]

_NOTHING_FRESH: frozenset[str] = frozenset()


def check_rig_model(robot: Robot, joints: Iterable[str], frames: Iterable[str], urdf: str) -> None:
    """Raise ConfigurationError naming ``robot`` if it lacks one of ``joints`` or ``frames``.

    Args:
        robot: The model a rig was given.
        joints: Joint names the rig needs.
        frames: Frame names the rig needs.
        urdf: The shipped URDF that has them (for the message).
    """
    model = robot.model
    for joint in joints:
        if not model.existJointName(joint):
            raise ConfigurationError("robot", robot.name, f"needs a joint named {joint!r} ({urdf})")
    for frame in frames:
        if not model.existFrame(frame):
            raise ConfigurationError("robot", robot.name, f"needs a frame {frame!r} ({urdf})")


def body_centre(model: pin.Model, joint: str) -> np.ndarray:
    """Return the centre of mass (m, base frame) of ``joint``'s body at the neutral pose."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    index = model.getJointId(joint)
    return np.asarray(data.oMi[index].act(model.inertias[index].lever), dtype=float)


def prismatic_axis(model: pin.Model, joint: str) -> np.ndarray:
    """Return the unit direction (base frame) a prismatic ``joint`` moves its body at neutral."""
    data = model.createData()
    index = model.getJointId(joint)
    pin.computeJointJacobians(model, data, pin.neutral(model))
    column = model.joints[index].idx_v
    jacobian = pin.getJointJacobian(model, data, index, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    linear = np.asarray(jacobian[:3, column], dtype=float)
    return linear / float(np.linalg.norm(linear))


class HeldObject(NamedTuple):
    """The grasped object as a carrier sees it: the load it puts on whatever holds the rig.

    Attributes:
        mass: ``m_o`` (kg).
        centre: Its centre of mass now (m, the rig's base frame).
        axis: The unit direction along which its slip moves it (base frame).
        slip_acceleration: Its acceleration along ``axis`` relative to the rig (m/s^2).
        held: False once it has left the grip (it then loads nothing).
    """

    mass: float
    centre: np.ndarray
    axis: np.ndarray
    slip_acceleration: float
    held: bool


class RigPlant(ABC):
    """A rig driven by one motor torque: the :class:`~interact.types.Plant` of the grippers.

    Args:
        model: The rig's own Pinocchio model (a copy nobody else holds); its gravity is
            the base's effective gravity.
        physics_step_s: ``h`` (s), > 0.
        step_name: The name of ``h`` among the rig's parameters (for messages).
        sample_steps: Physics steps between sensor samples, or None to sample at each
            observation.
        label: How messages name the rig (``"the gripper"``).
        reference_point: Where the base's rotation terms are evaluated (m, base frame):
            the grasped object's centre; None for the base's origin.
        object_joint: The joint that carries the grasped object in ``model`` (left out
            of :meth:`payload_model`), or None if the object is not in the model.

    Attributes:
        torque_limit: Motor saturation (N m), set by the rig.
    """

    torque_limit: float

    def __init__(
        self,
        model: pin.Model,
        physics_step_s: float,
        step_name: str,
        sample_steps: int | None,
        label: str,
        reference_point: np.ndarray | None = None,
        object_joint: str | None = None,
    ):
        self._model = model
        self._object_joint = object_joint
        self._h = check_positive(step_name, physics_step_s)
        self._step_name = step_name
        self._sample_steps = sample_steps
        self._label = label
        self._gravity = ModelGravity(model, reference_point)
        self._last_duration = math.nan
        self._last_steps = 0
        self._time = 0.0
        self._step_index = 0
        self._torque = 0.0
        self._readings: Mapping[str, np.ndarray] = {}
        self._fresh = _NOTHING_FRESH

    # ------------------------------------------------------------- configuration

    def set_base_motion(
        self,
        acceleration: BaseAcceleration,
        rotation: ArrayLike | None = None,
        angular_velocity: ArrayLike | None = None,
        angular_acceleration: ArrayLike | None = None,
    ) -> None:
        """Set the base's motion: world linear acceleration, orientation, angular rates.

        Call it between control periods (or physics steps) to feed the motion of
        whatever carries the rig; a function of time is evaluated at every physics step.

        Args:
            acceleration: The base origin's world acceleration (m/s^2): 3 values, or a
                function of time returning them.
            rotation: The base frame's 3x3 rotation in the world; None keeps it.
            angular_velocity: The base's angular velocity (rad/s, base frame); None keeps it.
            angular_acceleration: Its angular acceleration (rad/s^2, base frame); None
                keeps it.

        Raises:
            ConfigurationError: Wrong shapes, non-finite values, a non-rotation.
        """
        self._gravity.set(acceleration, rotation, angular_velocity, angular_acceleration)
        self._base_motion_changed()

    def carry(
        self,
        acceleration: np.ndarray,
        rotation: np.ndarray,
        angular_velocity: np.ndarray,
        angular_acceleration: np.ndarray,
    ) -> None:
        """:meth:`set_base_motion` for a carrier with Pinocchio's values: unchecked, constant.

        The carrier (:class:`~interact.sim.mounted.MountedPlant`) calls it every step
        with finite values and a rotation matrix from its kinematics; the motion holds
        until the next call.
        """
        self._gravity.carry(acceleration, rotation, angular_velocity, angular_acceleration)
        self._base_motion_changed()

    def _base_motion_changed(self) -> None:  # noqa: B027 (a hook; most rigs need none)
        """Update whatever the rig derives from the base motion (nothing by default)."""

    @property
    def physics_step_s(self) -> float:
        """``h`` (s): :meth:`advance` takes whole numbers of it."""
        return self._h

    @property
    def model(self) -> pin.Model:
        """The rig's own Pinocchio model, its gravity the base's effective gravity (read only)."""
        return self._model

    @property
    def base_motion(self) -> BaseMotion:
        """The base's acceleration, orientation and rates (:meth:`set_base_motion`)."""
        return self._gravity.motion

    @property
    def effective_gravity(self) -> np.ndarray:
        """The effective gravity at the reference point last written (m/s^2, base frame)."""
        return self._gravity.effective.copy()

    @property
    def reference_point(self) -> np.ndarray | None:
        """Where the base's rotation terms are evaluated (m, base frame); None: the origin."""
        return self._gravity.point

    def payload_model(self) -> pin.Model:
        """Return the rig as one rigid payload: joints locked now, no grasped object.

        Every joint is locked at :meth:`configuration` (``pin.buildReducedModel``); the
        grasped object's inertia is taken out of the joint and of its body frame (a
        carrier feels the object through :meth:`held_object`). The model has no joints:
        ``pin.appendModel`` fixes it onto a carrier's frame.
        """
        model = self._model.copy()
        model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0]))
        if self._object_joint is not None:
            index = model.getJointId(self._object_joint)
            model.inertias[index] = pin.Inertia.Zero()
            for frame in model.frames:
                if frame.parentJoint == index:
                    frame.inertia = pin.Inertia.Zero()
        locked = list(range(1, model.njoints))
        return pin.buildReducedModel(model, locked, self.configuration())

    takes_object_force = False
    """Whether :meth:`set_object_force` reaches the rig's slip dynamics."""

    def set_object_force(self, force: np.ndarray) -> None:
        """Apply an external force to the grasped object (N, base frame) until changed.

        A carrier pressing the held object on a surface calls it with the contact force;
        its part along the slip axis drives the slip, the rest the jaws carry.

        Raises:
            ConfigurationError: The rig does not model forces on its object
                (:attr:`takes_object_force` is False).
        """
        raise ConfigurationError(
            "end_effector", self._label, "does not model external forces on its object"
        )

    @abstractmethod
    def configuration(self) -> np.ndarray:
        """Return the rig's true Pinocchio configuration now (rad, m), for a carrier and replays."""

    @abstractmethod
    def held_object(self) -> HeldObject:
        """Return the grasped object's mass, centre, slip axis, slip acceleration, grip."""

    # ------------------------------------------------------------- Plant protocol

    @property
    def time(self) -> float:
        """Plant time (s): the number of physics steps taken times ``h``."""
        return self._time

    def reset(self) -> None:
        """Back to time 0 and the rig's initial state; sample the sensors if they are periodic."""
        self._time = 0.0
        self._step_index = 0
        self._torque = 0.0
        self._readings = {}
        self._fresh = _NOTHING_FRESH
        self._reset_state()
        if self._sample_steps is not None:
            self._sample()

    def observe(self) -> Observation:
        """Return the held sensor readings; ``fresh`` names those sampled since the last call."""
        if self._sample_steps is None:
            self._sample()
        readings = self._readings
        signals = readings if isinstance(readings, SignalRecord) else dict(readings)
        observation = Observation(self._time, signals, self._fresh)
        self._fresh = _NOTHING_FRESH
        return observation

    def apply(self, command: Command) -> None:
        """Hand the motor torque ``[tau]`` (N m) to the rig.

        Raises:
            ControllerError: Wrong size or a non-finite torque.
        """
        effort = command.effort
        if type(effort) is np.ndarray and effort.size == 1 and effort.dtype.kind == "f":
            torque = float(effort.item())
            if math.isfinite(torque):
                self._hold_torque(torque)
                return
        self._hold_torque(float(checked_effort(command, 1, self._label, flatten=True)[0]))

    def _hold_torque(self, torque: float) -> None:
        """Hold ``torque`` (N m, finite) saturated at :attr:`torque_limit` (the default)."""
        limit = self.torque_limit
        self._torque = min(max(torque, -limit), limit)

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` s, a whole number of physics steps.

        Raises:
            ConfigurationError: ``duration`` is not a positive whole multiple of the
                physics step.
        """
        if duration != self._last_duration:
            self._last_steps = check_whole_steps("duration", duration, self._h, self._step_name)
            self._last_duration = duration
        every = self._sample_steps
        remaining = self._last_steps
        while remaining:
            # Up to the next sample instant (or the end), in one go.
            steps = remaining if every is None else min(remaining, every - self._step_index % every)
            self._physics_steps(steps)
            remaining -= steps
            if every is not None and self._step_index % every == 0:
                self._sample()

    @abstractmethod
    def truth(self) -> Mapping[str, Any]:
        """Return the true signals for logs and metrics (never shown to a controller)."""

    # ------------------------------------------------------------------ the rig

    def _sample(self) -> None:
        """Read the sensors now and hold the readings until the next sample.

        Held readings (a sample period) are shared by the observations until the next
        sample, so they are made read-only; readings taken at each observation belong to
        that observation alone.
        """
        readings = self._read_sensors()
        if isinstance(readings, SignalRecord):  # read-only already
            self._readings, self._fresh = readings, readings.layout.name_set
            return
        if self._sample_steps is not None:
            for value in readings.values():
                value.setflags(write=False)
        self._readings = readings
        self._fresh = frozenset(readings)

    @abstractmethod
    def _reset_state(self) -> None:
        """Put the rig's state back to its start (time and torque are already reset)."""

    @abstractmethod
    def _physics_step(self, t: float, h: float) -> None:
        """Advance the rig's state by one physics step of ``h`` s from time ``t``."""

    def _physics_steps(self, steps: int) -> None:
        """Take ``steps`` physics steps from now, no sensor sample among them.

        The default calls :meth:`_physics_step` for each; a rig with a compiled step
        takes them in one call. Either way time is ``k h`` after the ``k``-th step.
        """
        h = self._h
        for _ in range(steps):
            self._physics_step(self._time, h)
            self._step_index += 1
            self._time = self._step_index * h

    @abstractmethod
    def _read_sensors(self) -> Mapping[str, np.ndarray]:
        """Return one sample of every sensor at the present time, as new arrays.

        A dict of arrays, or an :class:`~interact.signals.ArrayRecord` (one flat vector:
        held and logged without a copy per signal).
        """
