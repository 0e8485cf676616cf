"""An end effector riding on an arm frame: one plant, one loop (DESIGN.md, seed 000 eq 4).

:class:`MountedPlant` composes the arm's :class:`~interact.sim.arm.Simulator` and a
one-motor rig (:class:`~interact.sim.rig.RigPlant`: the O'Toole gripper, the Dubey
finger rig, the MARS finger) fixed at an arm frame.

Arm to end effector: over each step of length ``H`` (the longer of the two physics
steps; the shorter must divide it) the arm advances first; its mean joint acceleration
``(v+ - v) / H`` and the step's start state give, through Pinocchio's
``getFrameClassicalAcceleration``, the mount frame's world orientation ``R``, its
origin's classical acceleration ``a`` (world), angular velocity ``w`` and angular
acceleration ``wdot`` (base frame), which drive the rig over the same interval
(:meth:`RigPlant.set_base_motion`): its bodies feel ``R^T (g - a) - wdot x r - w x (w x
r)`` at the grasped object's centre ``r``.

End effector to arm: the rig without its object is a rigid payload appended to the arm
at the mount (``pin.appendModel`` of :meth:`RigPlant.payload_model`, so in the arm's mass
matrix and gravity, and beyond the wrist sensor); the object loads the arm through the
grip, ``m_o (g - a_o)`` at its centre as an external wrench on the mount's joint, one
step late (explicit coupling), zero once it has left the grip.

Signals: the arm's as ``"arm.q"``, ``"arm.dq"``, ``"arm.wrench"``, the rig's as
``"<name>.<signal>"`` (``"gripper.slip"``, ...), ``fresh`` alike. Command effort: the
arm's joint torques, then the rig's motor torque. The truth adds
``"mount.acceleration"`` (world, m/s^2), ``"mount.angular_velocity"`` (base frame,
rad/s), ``"mount.position"`` (world, m), ``"mount.rotation"`` (3x3, world),
``"object.load"`` (the object's force on the rig, world, N) and ``"object.held"`` (0 or
1). Why the coupling is built so: docs/design/mounted-plant.md.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from interact._small import cross3, matvec3
from interact.errors import ConfigurationError, ControllerError, check_whole_steps
from interact.robot import Robot
from interact.signals import SignalLayout, SignalRecord
from interact.sim.arm import REFERENCE_PHYSICS_DT, Simulator
from interact.sim.base_motion import GRAVITY_WORLD, rotation_terms
from interact.sim.rig import RigPlant
from interact.types import Command, Observation

__all__ = [
    "HELD_OBJECT_FRAME",
    "MOUNT_BASE_FRAME",
    "FrameMotion",
    "MountedPlant",
    "carrying_robot",
    "frame_motion",
    "placement_for",
]

MOUNT_BASE_FRAME = "end_effector_base"
"""The frame the carrying model adds at the rig's base (its placement on the mount)."""
HELD_OBJECT_FRAME = "held_object"
"""The frame the carrying model adds at the grasped object's centre (where it is held at
construction; its axes the rig base's): a contact frame for pressing the held object."""

_LOCAL = pin.ReferenceFrame.LOCAL


class FrameMotion(NamedTuple):
    """A frame's placement and motion, as a carried rig's base needs them.

    Attributes:
        rotation: The frame's axes in the world (3x3).
        position: Its origin in the world (m).
        acceleration: Its origin's classical acceleration, world axes (m/s^2).
        angular_velocity: Its angular velocity, frame axes (rad/s).
        angular_acceleration: Its angular acceleration, frame axes (rad/s^2).
    """

    rotation: np.ndarray
    position: np.ndarray
    acceleration: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray


def frame_motion(
    model: pin.Model, data: pin.Data, frame: int, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> FrameMotion:
    """Return frame ``frame``'s placement and motion at ``(q, v, a)`` (Pinocchio, no differences).

    The linear acceleration is Pinocchio's classical frame acceleration (the second
    derivative of the origin's position), not the spatial one.
    """
    pin.forwardKinematics(model, data, q, v, a)
    placement = pin.updateFramePlacement(model, data, frame)
    velocity = pin.getFrameVelocity(model, data, frame, _LOCAL)
    classical = pin.getFrameClassicalAcceleration(model, data, frame, _LOCAL)
    rotation = np.array(placement.rotation)
    return FrameMotion(
        rotation,
        np.array(placement.translation),
        rotation @ classical.linear,
        np.array(velocity.angular),
        np.array(classical.angular),
    )


def placement_for(
    arm: Robot,
    mount_frame: str,
    q: np.ndarray,
    rotation: np.ndarray | None = None,
    offset: np.ndarray | None = None,
) -> pin.SE3:
    """Return the rig placement on ``mount_frame`` that gives its base ``rotation`` at ``q``.

    Args:
        arm: The arm.
        mount_frame: The frame the rig is fixed to.
        q: The arm configuration (rad) at which the rig's base has ``rotation``.
        rotation: The wanted world orientation of the rig's base (3x3); None: upright
            (the rig's axes along the world's).
        offset: The rig base's origin in the mount frame (m); None for the mount's origin.
    """
    data = arm.make_data()
    pin.framesForwardKinematics(arm.model, data, arm.check_configuration(q, "q"))
    mount = np.asarray(data.oMf[arm.frame_id(mount_frame)].rotation)
    wanted = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    return pin.SE3(mount.T @ wanted, np.zeros(3) if offset is None else np.asarray(offset))


def carrying_robot(
    arm: Robot,
    end_effector: RigPlant,
    mount_frame: str,
    placement: pin.SE3,
    prefix: str = "gripper",
) -> Robot:
    """Return ``arm`` carrying the rig's rigid payload at ``mount_frame`` (a new model).

    The payload (:meth:`RigPlant.payload_model`) is fixed with ``pin.appendModel`` at
    ``placement`` (the rig base frame in the mount frame), its frames named
    ``"<prefix>.<name>"`` (a rig's ``sensor`` is not the arm's); frames
    :data:`MOUNT_BASE_FRAME` and :data:`HELD_OBJECT_FRAME` mark the rig's base and the
    object's centre. The joints are the arm's.

    Raises:
        ModelError: ``arm`` has no frame ``mount_frame``.
    """
    mount = arm.frame_id(mount_frame)
    payload = end_effector.payload_model()
    for frame in payload.frames:
        if frame.name != "universe":
            frame.name = f"{prefix}.{frame.name}"
    model = pin.appendModel(arm.model, payload, mount, placement)
    frame = model.frames[mount]
    base = frame.placement * placement
    model.addFrame(
        pin.Frame(MOUNT_BASE_FRAME, frame.parentJoint, mount, base, pin.FrameType.OP_FRAME)
    )
    centre = pin.SE3(np.eye(3), np.asarray(end_effector.held_object().centre, dtype=float))
    model.addFrame(
        pin.Frame(
            HELD_OBJECT_FRAME, frame.parentJoint, mount, base * centre, pin.FrameType.OP_FRAME
        )
    )
    return Robot(model, arm.urdf_path, f"{arm.name}+payload", arm.package_dirs)


class _Joined:
    """Signals from several mappings under prefixes, packed as one :class:`SignalRecord`.

    The layout is built from the first call's names and shapes and reused while they
    stay the same (the plants report the same signals every period), so that a call
    costs one concatenation; a record part is copied as its vector in one piece.
    """

    def __init__(self) -> None:
        self._key: tuple[tuple[str, tuple[str, ...]], ...] | None = None
        self._layout = SignalLayout([])

    def record(self, parts: list[tuple[str, Any]]) -> SignalRecord:
        key = tuple((prefix, tuple(part)) for prefix, part in parts)
        if key != self._key:
            self._layout = SignalLayout(
                [
                    (prefix + name, np.shape(value))
                    for prefix, part in parts
                    for name, value in part.items()
                ]
            )
            self._key = key
        pieces = [
            part.vector
            if isinstance(part, SignalRecord)
            else np.concatenate([np.ravel(value) for value in part.values()])
            for _, part in parts
        ]
        return SignalRecord(self._layout, np.concatenate(pieces).astype(float, copy=False))


class MountedPlant:
    """An arm with an end effector at one of its frames, stepped as one plant.

    Args:
        arm: The arm's true model (e.g. ``load_robot("smart3s2")``), without the rig.
        end_effector: The rig, built as for a stand-alone run; the mounted plant drives
            its base motion and owns it from now on.
        mount_frame: The arm frame the rig is fixed to.
        placement: The rig's base frame in the mount frame; None for identity.
        effector_name: The rig's namespace in the signals (``"gripper"``).
        q0: The arm's initial configuration (rad).
        physics_dt: The arm's physics step (s); the rig's step and it must divide one
            another.
        **simulator: Further :class:`~interact.sim.arm.Simulator` arguments (the
            environment, sensors, friction, ...).

    Attributes:
        arm: The arm's :class:`~interact.sim.arm.Simulator` (its model carries the payload).
        end_effector: The rig.

    Raises:
        ConfigurationError: Steps that do not divide one another, a namespace that is
            empty, holds a dot, or is ``"arm"``, ``"mount"`` or ``"object"``.
    """

    def __init__(
        self,
        arm: Robot,
        end_effector: RigPlant,
        mount_frame: str = "tip",
        placement: pin.SE3 | None = None,
        effector_name: str = "gripper",
        q0: np.ndarray | None = None,
        physics_dt: float = REFERENCE_PHYSICS_DT,
        **simulator: Any,
    ):
        if not effector_name or "." in effector_name or effector_name in _RESERVED:
            raise ConfigurationError(
                "effector_name", effector_name, "must be a plain name other than arm/mount/object"
            )
        self.placement = pin.SE3.Identity() if placement is None else placement
        self.end_effector = end_effector
        self.effector_name = effector_name
        self.mount_frame = mount_frame
        robot = carrying_robot(arm, end_effector, mount_frame, self.placement, effector_name)
        self.arm = Simulator(robot, q0=q0, physics_dt=physics_dt, **simulator)
        rig_step = end_effector.physics_step_s
        self.step_s = max(physics_dt, rig_step)
        self._arm_steps = check_whole_steps("step", self.step_s, physics_dt, "physics_dt")
        self._rig_steps = check_whole_steps("step", self.step_s, rig_step, "rig physics_step_s")
        model = robot.model
        self._model = model
        self._data = model.createData()
        self._base_id = model.getFrameId(MOUNT_BASE_FRAME)
        joint = model.frames[self._base_id].parentJoint
        self._joint_row = joint - 1
        base_in_joint = model.frames[self._base_id].placement
        self._base_rotation = base_in_joint.rotation.tolist()
        self._base_translation = base_in_joint.translation.tolist()
        self._nv = robot.nv
        self._last_duration = float("nan")
        self._last_steps = 0
        self._prefix = effector_name + "."
        self._observed, self._true = _Joined(), _Joined()
        # A held object that touches the environment: its contact force reaches the rig.
        self._object_contact = simulator.get("contact_frame") == HELD_OBJECT_FRAME
        if self._object_contact and not end_effector.takes_object_force:
            raise ConfigurationError(
                "contact_frame",
                HELD_OBJECT_FRAME,
                f"needs a rig that models forces on its object; {type(end_effector).__name__} "
                "does not",
            )
        self._couple_at_rest()

    # ---------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Plant time (s)."""
        return self.arm.time

    @property
    def base_frame(self) -> int:
        """The index of :data:`MOUNT_BASE_FRAME` (the rig's base) in :attr:`robot`'s model."""
        return self._base_id

    @property
    def robot(self) -> Robot:
        """The arm's true model with the rig's payload fixed at the mount."""
        return self.arm.robot

    def reset(self, q0: np.ndarray, v0: np.ndarray | None = None) -> Observation:
        """Put the arm at ``(q0, v0)`` and the rig at its start, time 0; return the observation."""
        self.arm.reset(q0, v0)
        self.end_effector.reset()
        self._couple_at_rest()
        return self.observe()

    # ------------------------------------------------------------ interface

    def observe(self) -> Observation:
        """Return the arm's and the rig's held readings, namespaced (``arm.q``, ``gripper.x``)."""
        arm = self.arm.observe()
        rig = self.end_effector.observe()
        prefix = self._prefix
        signals = self._observed.record([("arm.", arm.signals), (prefix, rig.signals)])
        fresh = frozenset(f"arm.{name}" for name in arm.fresh) | frozenset(
            prefix + name for name in rig.fresh
        )
        return Observation(arm.time, signals, fresh)

    def apply(self, command: Command) -> None:
        """Hold the arm's joint torques and the rig's motor torque: ``[tau_arm..., tau_rig]``.

        Raises:
            ControllerError: An effort of the wrong size (the arm's and the rig's checks
                follow: non-finite values).
        """
        effort = np.asarray(command.effort, dtype=float).reshape(-1)
        if effort.size != self._nv + 1:
            raise ControllerError(
                f"the mounted plant takes {self._nv} arm torques and 1 end-effector torque, "
                f"got {effort.size} values"
            )
        self.arm.apply(Command(effort[: self._nv]))
        self.end_effector.apply(Command(effort[self._nv :]))

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` s, a whole number of steps :attr:`step_s`.

        Raises:
            ConfigurationError: ``duration`` is not a positive whole multiple of :attr:`step_s`.
        """
        if duration != self._last_duration:
            self._last_steps = check_whole_steps("duration", duration, self.step_s, "step_s")
            self._last_duration = duration
        arm, rig, h = self.arm, self.end_effector, self.step_s
        for _ in range(self._last_steps):
            q, v = arm.q, arm.v
            arm.advance(h)
            self._update_mount(q, v, (arm.v - v) / h)
            self._drive_rig()
            if self._object_contact:
                self._push_object()
            rig.advance(h)
            self._load_arm()

    def truth(self) -> SignalRecord:
        """Return the arm's and the rig's truths, namespaced, and the mount's motion and load.

        One :class:`~interact.signals.SignalRecord` (logged in one write).
        """
        mount = {
            "acceleration": self._acceleration,
            "angular_velocity": self._angular_velocity,
            "position": self._position,
            "rotation": self._rotation,
        }
        held = {"load": self._object_load, "held": float(self._held)}
        return self._true.record(
            [
                ("arm.", self.arm.truth()),
                (self._prefix, self.end_effector.truth()),
                ("mount.", mount),
                ("object.", held),
            ]
        )

    # --------------------------------------------------------------- coupling

    def _reset_motion(self) -> None:
        self._acceleration = np.zeros(3)
        self._angular_velocity = np.zeros(3)
        self._angular_acc = np.zeros(3)
        self._rotation = np.eye(3)
        self._position = np.zeros(3)
        self._object_load = np.zeros(3)
        self._held = True

    def _update_mount(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        """Compute the rig base's placement and motion at ``(q, v, a)`` with Pinocchio."""
        motion = frame_motion(self._model, self._data, self._base_id, q, v, a)
        self._rotation, self._position, self._acceleration = motion[:3]
        self._angular_velocity, self._angular_acc = motion[3:]

    def _couple_at_rest(self) -> None:
        """Couple the rig and the arm at the start, then take the arm's first samples again.

        The arm's first sensor sample (at its reset) must feel the held object's load.
        """
        self._reset_motion()
        q, v = self.arm.q, self.arm.v
        self._update_mount(q, v, np.zeros(self._nv))
        self._drive_rig()
        if self._object_contact:
            self._push_object()
        self._load_arm()
        self.arm.reset(q, v)

    def _push_object(self) -> None:
        """Hand the contact force on the held object to the rig (its base frame)."""
        truth = self.arm.contact_state
        fx, fz = truth[0], truth[1]
        rows = self._rotation.tolist()
        force = [rows[0][k] * fx + rows[2][k] * fz for k in range(3)]  # R^T (fx, 0, fz)
        self.end_effector.set_object_force(np.array(force))

    def _drive_rig(self) -> None:
        self.end_effector.carry(
            self._acceleration, self._rotation, self._angular_velocity, self._angular_acc
        )

    def _load_arm(self) -> None:
        """Write the object's force on the rig, ``m_o (g - a_o)``, on the mount's joint."""
        held = self.end_effector.held_object()
        external = self.arm.external_wrenches
        external[self._joint_row] = 0.0
        self._held = held.held
        if not held.held:
            self._object_load = np.zeros(3)
            return
        r = held.centre.tolist()
        w, wdot = self._angular_velocity.tolist(), self._angular_acc.tolist()
        rotation = self._rotation
        transposed = rotation.T.tolist()
        origin = matvec3(transposed, (GRAVITY_WORLD - self._acceleration).tolist())
        turning = rotation_terms(w, wdot, r)
        slip, axis, mass = held.slip_acceleration, held.axis.tolist(), held.mass
        # m_o (g - a_o) in the base frame: a_o the mount point's acceleration (origin, Euler,
        # centrifugal: base_motion.py's rigid-frame terms) plus the slip along the axis.
        load_base = [mass * (origin[k] - turning[k] - slip * axis[k]) for k in range(3)]
        self._object_load = rotation @ np.array(load_base)
        # The wrench about the joint's origin, in the joint's frame.
        force = matvec3(self._base_rotation, load_base)
        lever = matvec3(self._base_rotation, r)
        lever = [lever[k] + self._base_translation[k] for k in range(3)]
        row = external[self._joint_row]
        row[:3] = force
        row[3:] = cross3(lever, force)


_RESERVED = frozenset({"arm", "mount", "object"})
