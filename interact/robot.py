"""Robot: a Pinocchio model with its frames, task maps and dynamics, loaded by name or path.

A :class:`Robot` owns one ``pinocchio.Model`` and one private ``pinocchio.Data`` for
its query methods; anybody who needs their own workspace calls :meth:`Robot.make_data`.
Names resolve, in order, to the models shipped in ``urdf/`` (``"smart3s2"``, the
gripper and finger rigs), to example-robot-data robots (``"panda"``, ``"ur5"``...), or
to a URDF path. The planar task map of seed 004 (``P = [x, y, phi]``, eq 1) is offered
for robots that move in the world x-z plane with joints about +y.
"""

from __future__ import annotations

import importlib.resources
import math
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from interact.chain_kernel import FrameKinematics
from interact.errors import ModelError
from interact.urdf_checks import check_urdf

__all__ = [
    "PlanarTaskMap",
    "Robot",
    "TaskState",
    "TaskValues",
    "available_robots",
    "load_robot",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# Where FrameKinematics.out holds the frame's translation, velocity, classical
# acceleration and Jacobian.
_PX, _VX = FrameKinematics.TRANSLATION, FrameKinematics.VELOCITY
_AX, _JX = FrameKinematics.ACCELERATION, FrameKinematics.JACOBIAN

# example-robot-data robots: name -> (description folder, urdf file, joints to lock).
_EXAMPLE_ROBOTS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "panda": ("panda_description", "panda.urdf", ("panda_finger_joint1", "panda_finger_joint2")),
    "ur3": ("ur_description", "ur3_robot.urdf", ()),
    "ur5": ("ur_description", "ur5_robot.urdf", ()),
    "ur10": ("ur_description", "ur10_robot.urdf", ()),
    "z1": ("z1_description", "z1.urdf", ()),
    "double_pendulum": ("double_pendulum_description", "double_pendulum.urdf", ()),
}

# Rows of a 6D LOCAL_WORLD_ALIGNED quantity that make the paper's planar task vector:
# world x, world z (the paper's y) and the rotation about +y (the paper's phi).
_PLANAR_ROWS = np.array([0, 2, 4])


def _shipped_urdf_dir() -> Path:
    """Return the folder that holds the URDFs shipped with interact (installed or in a checkout)."""
    return Path(str(importlib.resources.files("interact.urdf")))


def _example_robot_data_dir() -> Path | None:
    """example-robot-data's ``robots`` folder in the installed cmeel prefix, if present."""
    try:
        import cmeel
    except ImportError:
        return None
    prefix = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix"
    robots = prefix / "share" / "example-robot-data" / "robots"
    return robots if robots.is_dir() else None


def available_robots() -> list[str]:
    """Names that :func:`load_robot` accepts besides URDF paths."""
    shipped = sorted(p.stem for p in _shipped_urdf_dir().glob("*.urdf"))
    extra = sorted(_EXAMPLE_ROBOTS) if _example_robot_data_dir() is not None else []
    return shipped + extra


@dataclass(frozen=True)
class TaskState:
    """The planar task quantities of seed 004 at one (q, qdot), all in the world frame.

    Attributes:
        pose: ``P = [x, y, phi]`` of eq 1 (m, m, rad); the paper's y is world z.
        velocity: ``Pdot = J qdot`` (m/s, m/s, rad/s).
        jacobian: The 3xN planar Jacobian ``J`` (rows vx, vz, wy of Pinocchio's
            LOCAL_WORLD_ALIGNED frame Jacobian).
        jdot_qdot: ``Jdot qdot`` (m/s^2, m/s^2, rad/s^2), from Pinocchio's classical
            frame acceleration at zero joint acceleration.
    """

    pose: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    jdot_qdot: np.ndarray


class Robot:
    """A Pinocchio model, its frames, kinematics and dynamics.

    Args:
        model: The Pinocchio model. The Robot takes ownership.
        urdf_path: The file the model came from.
        name: A short name for logs and messages.
        package_dirs: Folders where ``package://`` mesh URIs resolve (for viewers).

    Attributes:
        model: The ``pinocchio.Model``.
        urdf_path: The URDF file it was built from.
        name: The robot's name.
        package_dirs: Mesh search folders.
    """

    def __init__(
        self,
        model: pin.Model,
        urdf_path: Path,
        name: str,
        package_dirs: Sequence[Path] = (),
    ):
        self.model = model
        self.urdf_path = Path(urdf_path)
        self.name = name
        self.package_dirs = tuple(Path(p) for p in package_dirs)
        self._data = model.createData()
        self._planar_error = _planar_error(model, name)
        self._task_maps: dict[str, PlanarTaskMap] = {}

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, urdf={str(self.urdf_path)!r})"

    # ---------------------------------------------------------------- structure

    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Size of the velocity vector (number of degrees of freedom)."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the moving joints, in velocity order."""
        return [str(n) for n in list(self.model.names)[1:]]

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return [str(f.name) for f in self.model.frames]

    def make_data(self) -> pin.Data:
        """Return a fresh ``pinocchio.Data`` for this model, owned by the caller."""
        return self.model.createData()

    def frame_id(self, frame: str) -> int:
        """Index of the frame named ``frame``.

        Raises:
            ModelError: If the model has no such frame; the message lists the frames.
        """
        if not isinstance(frame, str) or not self.model.existFrame(frame):
            raise ModelError(f"robot {self.name!r} has no frame {frame!r}", frame, self.frame_names)
        return int(self.model.getFrameId(frame))

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint position limits (rad or m)."""
        return self.model.lowerPositionLimit.copy(), self.model.upperPositionLimit.copy()

    @property
    def velocity_limits(self) -> np.ndarray:
        """Joint speed limits (rad/s or m/s)."""
        return self.model.velocityLimit.copy()

    @property
    def torque_limits(self) -> np.ndarray:
        """Joint effort limits (N m or N)."""
        return self.model.effortLimit.copy()

    @property
    def declared_position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """:attr:`position_limits`, with ``-inf, inf`` where the URDF declares none.

        A URDF without a range gives a zero-width one (``[0, 0]``).
        """
        lower, upper = self.position_limits
        declared = upper > lower
        return np.where(declared, lower, -np.inf), np.where(declared, upper, np.inf)

    @property
    def declared_velocity_limits(self) -> np.ndarray:
        """:attr:`velocity_limits`, ``inf`` where the URDF declares none (0)."""
        limits = self.velocity_limits
        return np.where(limits > 0.0, limits, np.inf)

    @property
    def declared_torque_limits(self) -> np.ndarray:
        """:attr:`torque_limits`, ``inf`` where the URDF declares none (0)."""
        limits = self.torque_limits
        return np.where(limits > 0.0, limits, np.inf)

    @property
    def viscous_friction(self) -> np.ndarray:
        """Viscous joint friction ``Fv`` (N m s/rad), from the URDF ``<dynamics damping>``."""
        return self.model.damping.copy()

    @property
    def coulomb_friction(self) -> np.ndarray:
        """Coulomb joint friction ``Fs`` (N m), from the URDF ``<dynamics friction>``."""
        return self.model.friction.copy()

    def neutral(self) -> np.ndarray:
        """Return the neutral configuration."""
        return pin.neutral(self.model)

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """Return a configuration drawn uniformly inside the joint limits."""
        low, high = self.position_limits
        return rng.uniform(low, high)

    # ------------------------------------------------------------- validation

    def check_configuration(
        self, q: np.ndarray, name: str = "q", finite: bool = True
    ) -> np.ndarray:
        """Return ``q`` as a float array of size nq, or raise ModelError naming it.

        ``finite=False`` lets NaN and infinite entries through (a faulty sample the
        caller holds over), still checking the type and the size.
        """
        return self._check_vector(q, self.nq, name, finite)

    def check_velocity(self, v: np.ndarray, name: str = "v", finite: bool = True) -> np.ndarray:
        """Return ``v`` as a float array of size nv (``finite`` as for configurations)."""
        return self._check_vector(v, self.nv, name, finite)

    def _check_vector(self, x: np.ndarray, size: int, name: str, finite: bool) -> np.ndarray:
        try:
            array = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as error:
            raise ModelError(
                f"{name}={x!r} is not numeric: robot {self.name!r} needs {size} numbers, "
                f"shape ({size},)",
                x,
            ) from error
        if array.shape != (size,):
            raise ModelError(
                f"{name} has shape {array.shape} but robot {self.name!r} needs shape ({size},)",
                array.shape,
            )
        if finite and not np.all(np.isfinite(array)):
            raise ModelError(f"{name} contains NaN or infinite values: {array}", array)
        return array

    # ------------------------------------------------------------- kinematics

    def frame_placement(self, q: np.ndarray, frame: str) -> pin.SE3:
        """World placement of ``frame`` at configuration ``q``."""
        q = self.check_configuration(q)
        fid = self.frame_id(frame)
        pin.framesForwardKinematics(self.model, self._data, q)
        return self._data.oMf[fid].copy()

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        """World position of ``frame`` (m)."""
        return self.frame_placement(q, frame).translation.copy()

    def forward_kinematics(self, q: np.ndarray) -> dict[str, pin.SE3]:
        """World placement of every frame at ``q``, by frame name."""
        q = self.check_configuration(q)
        pin.framesForwardKinematics(self.model, self._data, q)
        return {str(f.name): self._data.oMf[i].copy() for i, f in enumerate(self.model.frames)}

    def frame_jacobian(
        self,
        q: np.ndarray,
        frame: str,
        reference: pin.ReferenceFrame = _LWA,
    ) -> np.ndarray:
        """Return the 6xN frame Jacobian (linear rows first), in ``reference`` (default LWA)."""
        q = self.check_configuration(q)
        fid = self.frame_id(frame)
        return pin.computeFrameJacobian(self.model, self._data, q, fid, reference).copy()

    def frame_velocity(
        self, q: np.ndarray, v: np.ndarray, frame: str, reference: pin.ReferenceFrame = _LWA
    ) -> np.ndarray:
        """Return the 6D spatial velocity of ``frame`` (linear first), in ``reference``."""
        q, v = self.check_configuration(q), self.check_velocity(v)
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self._data, q, v)
        return pin.getFrameVelocity(self.model, self._data, fid, reference).vector.copy()

    # --------------------------------------------- the planar task map (seed 004)

    def _check_planar(self) -> None:
        if self._planar_error is not None:
            raise ModelError(self._planar_error, self.name)

    def planar_task_map(self, frame: str = "tip", data: pin.Data | None = None) -> PlanarTaskMap:
        """Return the planar task map of ``frame`` (eq 1-3) for a control loop.

        Args:
            frame: The frame whose task coordinates ``P = [x, y, phi]`` it computes.
            data: The ``pin.Data`` it works in; a fresh one by default (each Data has
                one owner: pass one only if nothing else uses it).

        Raises:
            ModelError: The robot is not a planar x-z arm, or has no such frame.
        """
        self._check_planar()
        return PlanarTaskMap(self, frame, data)

    def _task_map(self, frame: str) -> PlanarTaskMap:
        task_map = self._task_maps.get(frame)
        if task_map is None:
            task_map = self._task_maps[frame] = self.planar_task_map(frame, self._data)
        return task_map

    def task_pose(self, q: np.ndarray, frame: str = "tip") -> np.ndarray:
        """Return the paper's task coordinates ``P = C(q) = [x, y, phi]`` (seed 004 eq 1).

        ``x`` and ``y`` are the world x and z of ``frame`` (m); ``phi`` is the rotation
        about +y (rad), equal to ``q1 + q2 + q3`` for the SMART3-S2 (continuous, not
        wrapped to (-pi, pi]).
        """
        task_map = self._task_map(frame)
        q = self.check_configuration(q)
        return np.array(task_map.pose_values(q))

    def task_state(self, q: np.ndarray, v: np.ndarray, frame: str = "tip") -> TaskState:
        """Pose, velocity, 3xN Jacobian and ``Jdot qdot`` of the planar task (eq 1-3).

        One pass of Pinocchio's kinematics; ``Jdot qdot`` is the classical acceleration
        of ``frame`` at zero joint acceleration (no finite differences).
        """
        task_map = self._task_map(frame)
        q, v = self.check_configuration(q), self.check_velocity(v)
        return task_map.state(q, v)

    def task_jacobian(self, q: np.ndarray, frame: str = "tip") -> np.ndarray:
        """Return the 3xN planar Jacobian ``dP/dq`` of eq 1 (rows x, y, phi)."""
        self._check_planar()
        return self.frame_jacobian(q, frame)[_PLANAR_ROWS]

    def solve_task_pose(
        self,
        pose: np.ndarray,
        q_guess: np.ndarray,
        frame: str = "tip",
        tolerance: float = 1e-10,
        max_iterations: int = 100,
    ) -> np.ndarray:
        """Joint angles whose planar task pose (eq 1) is ``pose``: damped Newton from q_guess.

        Raises:
            ModelError: If ``pose`` is not 3 finite numbers ``[x, y, phi]`` (m, m, rad), or
                no solution within ``tolerance`` is found (out of reach).
        """
        target = self._check_vector(pose, 3, "pose", finite=True)
        q = self.check_configuration(q_guess, "q_guess").copy()
        damping = 1e-6
        for _ in range(max_iterations):
            error = target - self.task_pose(q, frame)
            if float(np.max(np.abs(error))) < tolerance:
                return q
            jacobian = self.task_jacobian(q, frame)
            step = jacobian.T @ np.linalg.solve(
                jacobian @ jacobian.T + damping * np.eye(len(target)), error
            )
            q = q + step
        raise ModelError(
            f"no configuration of {self.name!r} reaches task pose {target} from {q_guess}", target
        )

    # ---------------------------------------------------------------- dynamics

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Return the joint-space inertia matrix ``B(q)`` (symmetric, from ``pin.crba``)."""
        q = self.check_configuration(q)
        M = pin.crba(self.model, self._data, q)
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coriolis, centrifugal and gravity torques ``C(q, v) v + g(q)`` (N m)."""
        q, v = self.check_configuration(q), self.check_velocity(v)
        return pin.nonLinearEffects(self.model, self._data, q, v).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques ``g(q)`` (N m): the torque that holds the robot still at q."""
        q = self.check_configuration(q)
        return pin.computeGeneralizedGravity(self.model, self._data, q).copy()

    def coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Return the Coriolis matrix ``C(q, v)`` with ``Bdot - 2 C`` skew-symmetric."""
        q, v = self.check_configuration(q), self.check_velocity(v)
        return pin.computeCoriolisMatrix(self.model, self._data, q, v).copy()

    def kinetic_energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic energy ``0.5 v^T B(q) v`` (J)."""
        q, v = self.check_configuration(q), self.check_velocity(v)
        return float(pin.computeKineticEnergy(self.model, self._data, q, v))

    def potential_energy(self, q: np.ndarray) -> float:
        """Gravitational potential energy (J), zero at the world origin's height."""
        q = self.check_configuration(q)
        return float(pin.computePotentialEnergy(self.model, self._data, q))

    # ------------------------------------------------------------- nominal models

    def perturbed(
        self,
        mass_scale: float = 0.0,
        com_shift: float = 0.0,
        friction_scale: float = 1.0,
        seed: int | np.random.Generator | None = None,
    ) -> Robot:
        """Return an independent copy whose dynamic parameters differ from this robot's.

        Use it as a controller's nominal model: the plant keeps the true parameters.
        Each body's mass and rotational inertia are scaled by its own factor drawn
        uniformly from ``[1 - mass_scale, 1 + mass_scale]``; each centre of mass moves
        by a vector drawn uniformly from the cube of half-side ``com_shift`` (m); joint
        friction (``model.damping``, ``model.friction``) is multiplied by
        ``friction_scale`` (e.g. 0.8 for friction identified at 80 %).

        Args:
            mass_scale: Relative half-width of the mass error, in [0, 1).
            com_shift: Half-side of the centre-of-mass shift (m), finite, >= 0.
            friction_scale: Factor on joint friction, finite, >= 0.
            seed: Seed or generator for the draws (None draws a fresh seed).

        Raises:
            ModelError: On a parameter outside its range.
        """
        if not 0.0 <= mass_scale < 1.0:
            raise ModelError(f"mass_scale={mass_scale} must be finite and in [0, 1)", mass_scale)
        if not 0.0 <= com_shift < np.inf:
            raise ModelError(f"com_shift={com_shift} must be finite and >= 0 (metres)", com_shift)
        if not 0.0 <= friction_scale < np.inf:
            raise ModelError(
                f"friction_scale={friction_scale} must be finite and >= 0", friction_scale
            )
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        model = self.model.copy()
        for index in range(1, model.njoints):
            inertia = model.inertias[index]
            factor = 1.0 + rng.uniform(-mass_scale, mass_scale)
            shift = rng.uniform(-com_shift, com_shift, size=3)
            model.inertias[index] = pin.Inertia(
                inertia.mass * factor, inertia.lever + shift, inertia.inertia * factor
            )
        model.damping = model.damping * friction_scale
        model.friction = model.friction * friction_scale
        return Robot(model, self.urdf_path, f"{self.name}~perturbed", self.package_dirs)


def _planar_error(model: pin.Model, name: str) -> str | None:
    """Why ``model`` is not a planar x-z arm (every joint revolute about world +y), or None."""
    for index, joint in enumerate(model.joints[1:], start=1):
        if joint.shortname() != "JointModelRY":
            return (
                f"robot {name!r} is not a planar x-z arm: joint {model.names[index]!r} is "
                f"{joint.shortname()}, not a revolute joint about +y"
            )
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    for index in range(1, model.njoints):
        axis = data.oMi[index].rotation[:, 1]
        if abs(float(axis[1]) - 1.0) > 1e-9:
            return (
                f"robot {name!r} is not a planar x-z arm: joint {model.names[index]!r} turns "
                f"about world {np.round(axis, 6).tolist()}, not +y"
            )
    return None


def _planar_pitch(rotation: np.ndarray) -> float:
    """Return the rotation about +y of a frame of a planar arm (rad, in (-pi, pi]).

    Read from whichever local axis lies in the x-z plane.
    """
    if abs(rotation[1, 0]) < 0.5:
        return float(np.arctan2(-rotation[2, 0], rotation[0, 0]))
    return float(np.arctan2(rotation[0, 2], rotation[2, 2]))


class PlanarTaskMap:
    """The planar task map ``P = C(q) = [x, y, phi]`` of one frame (seed 004 eq 1-3).

    For a planar x-z arm (every joint revolute about world +y): ``x``, ``y`` are the
    frame's world x and z (m), ``phi = q1 + ... + qn + phi_0`` (rad) its rotation about
    +y, continuous in ``q`` (``phi_0`` the frame's constant offset, read once). The
    Jacobian ``J`` is rows (vx, vz, wy) of Pinocchio's LOCAL_WORLD_ALIGNED frame
    Jacobian and ``Jdot qdot`` the frame's classical acceleration at zero joint
    acceleration (eq 3). Nothing is validated here: a control loop calls it every
    period with the arrays it was given (``Robot.task_state`` checks its inputs first).

    Args:
        robot: A planar arm (:meth:`Robot.planar_task_map` checks it).
        frame: The frame.
        data: The ``pin.Data`` to work in (a fresh one by default).
    """

    def __init__(self, robot: Robot, frame: str, data: pin.Data | None = None):
        self.model = robot.model
        self.data = data if data is not None else robot.make_data()
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self._zero = np.zeros(robot.nv)
        self._kinematics = FrameKinematics(robot.model, self.frame_id)
        q = robot.neutral()
        pin.framesForwardKinematics(self.model, self.data, q)
        self.pitch_offset = _planar_pitch(self.data.oMf[self.frame_id].rotation) - float(np.sum(q))

    def pose_values(self, q: np.ndarray) -> tuple[float, float, float]:
        """``P = [x, y, phi]`` (m, m, rad) at ``q``, as floats."""
        pin.framesForwardKinematics(self.model, self.data, q)
        x, _, z = self.data.oMf[self.frame_id].translation.tolist()
        return x, z, sum(q.tolist()) + self.pitch_offset

    def values(self, q: np.ndarray, v: np.ndarray) -> TaskValues:
        """Pose, velocity, Jacobian rows and ``Jdot qdot`` at ``(q, v)``, as floats.

        One compiled pass (:class:`~interact.chain_kernel.FrameKinematics`, held to
        Pinocchio's frame kinematics in the tests): the frame's world placement, its
        velocity ``Pdot = J qdot``, its classical acceleration at zero joint
        acceleration and its Jacobian.
        """
        n = len(self._zero)
        values = self._kinematics.compute(q, v, self._zero, True).tolist()
        # Rows (vx, vz, wy) of the world-axes velocity, classical acceleration and Jacobian.
        velocity = (values[_VX], values[_VX + 2], values[_VX + 4])
        bias = [values[_AX], values[_AX + 2], values[_AX + 4]]
        jacobian = [values[_JX : _JX + n], values[_JX + 2 * n : _JX + 3 * n]]
        jacobian.append(values[_JX + 4 * n : _JX + 5 * n])
        pose = (values[_PX], values[_PX + 2], sum(q.tolist()) + self.pitch_offset)
        return TaskValues(pose, velocity, jacobian, bias)

    def state(self, q: np.ndarray, v: np.ndarray) -> TaskState:
        """:meth:`values` as a :class:`TaskState` of arrays."""
        pose, velocity, jacobian, bias = self.values(q, v)
        return TaskState(
            pose=np.array(pose),
            velocity=np.array(velocity),
            jacobian=np.array(jacobian),
            jdot_qdot=np.array(bias),
        )


class TaskValues(NamedTuple):
    """:class:`TaskState` as floats: tuples, the Jacobian a tuple of its three rows."""

    pose: tuple[float, float, float]
    velocity: tuple[float, float, float]
    jacobian: list[list[float]]
    jdot_qdot: list[float]


# ------------------------------------------------------------------ loading


def _check_urdf_file(path: Path) -> None:
    if path.is_dir():
        raise ModelError(
            f"URDF path {str(path)!r} is a directory: pass the path of a .urdf file", str(path)
        )
    if not path.is_file():
        raise ModelError(f"URDF file {str(path)!r} does not exist", str(path))
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise ModelError(
            f"URDF file {str(path)!r} is not well-formed XML: {error}", str(path)
        ) from error
    if root.tag != "robot":
        raise ModelError(
            f"URDF file {str(path)!r} has root element <{root.tag}>, expected <robot>", str(path)
        )
    _check_urdf_numbers(root, path)


# The numeric attributes of URDF elements that the dynamics read. The URDF parser drops
# an element whose number does not parse (an unparsable <mass> leaves a massless link)
# and only prints a warning, so they are checked here first.
_NUMERIC_ATTRIBUTES = {
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "limit": ("lower", "upper", "effort", "velocity"),
    "dynamics": ("damping", "friction"),
}


def _check_urdf_numbers(root: ElementTree.Element, path: Path) -> None:
    """Refuse a URDF number that is not finite, naming the element and its owner."""
    for owner in root:
        for element in owner.iter():
            for attribute in _NUMERIC_ATTRIBUTES.get(element.tag, ()):
                text = element.get(attribute)
                if text is None:
                    continue
                try:
                    values = [float(token) for token in text.split()]
                except ValueError:
                    values = [math.nan]
                if not values or not all(math.isfinite(v) for v in values):
                    raise ModelError(
                        f"URDF file {str(path)!r}: <{element.tag} {attribute}={text[:40]!r}> "
                        f"in {owner.tag} {owner.get('name')!r} is not a finite number",
                        str(path),
                    )


def _repair_parent_frames(reduced: pin.Model, original: pin.Model) -> None:
    """Give each locked joint's frame its parent frame back (in place).

    Pinocchio 4.1's ``buildReducedModel`` makes a locked joint's new fixed frame its own
    parent; the frame it hung from in ``original`` is the true one (the tool inertia
    beyond a sensor frame walks these links: ``interact.sim.arm``).
    """
    for index, frame in enumerate(reduced.frames):
        if frame.parentFrame != index or not original.existFrame(frame.name):
            continue
        parent = original.frames[original.frames[original.getFrameId(frame.name)].parentFrame]
        if reduced.existFrame(parent.name):
            frame.parentFrame = reduced.getFrameId(parent.name)
            reduced.frames[index] = frame


def _build(path: Path, name: str, package_dirs: Sequence[Path], lock: Sequence[str]) -> Robot:
    _check_urdf_file(path)
    check_urdf(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as error:
        raise ModelError(f"Pinocchio could not build {str(path)!r}: {error}", str(path)) from error
    if lock:
        missing = [j for j in lock if not model.existJointName(j)]
        if missing:
            raise ModelError(
                f"cannot lock joints {missing} of {str(path)!r}: no such joints",
                missing,
                [str(n) for n in list(model.names)[1:]],
            )
        ids = [model.getJointId(j) for j in lock]
        reduced = pin.buildReducedModel(model, ids, pin.neutral(model))
        _repair_parent_frames(reduced, model)
        model = reduced
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0]))
    return Robot(model, path, name, package_dirs)


def load_robot(name_or_path: str | Path, lock_joints: Sequence[str] | None = None) -> Robot:
    """Load a robot by name or from a URDF path.

    Args:
        name_or_path: A model shipped in ``urdf/`` (``"smart3s2"``...), an
            example-robot-data robot (``"panda"``, ``"ur5"``...; the Panda's two
            finger joints are locked by default, giving a 7-DOF arm), or a path to a
            URDF file.
        lock_joints: Joints to lock at their neutral value (``pin.buildReducedModel``);
            None keeps the default for the name.

    Returns:
        The Robot, with gravity -9.81 m/s^2 along world z.

    Raises:
        ModelError: Unknown name (the message lists the valid names), missing file (or a
            directory; a missing ``"<name>.urdf"`` suggests the name), malformed XML, a
            URDF Pinocchio rejects, or an unknown joint to lock.
    """
    text = str(name_or_path)
    looks_like_path = isinstance(name_or_path, Path) or text.endswith(".urdf") or "/" in text
    if looks_like_path:
        path = Path(text).expanduser()
        if len(path.parts) == 1 and not path.exists() and path.stem in available_robots():
            raise ModelError(
                f"URDF file {text!r} does not exist; {path.stem!r} is a robot name: "
                f"call load_robot({path.stem!r})",
                text,
            )
        return _build(path, path.stem, (path.parent,), lock_joints or ())
    shipped = _shipped_urdf_dir() / f"{text}.urdf"
    if shipped.is_file():
        return _build(shipped, text, (shipped.parent,), lock_joints or ())
    robots_dir = _example_robot_data_dir()
    if text in _EXAMPLE_ROBOTS and robots_dir is not None:
        folder, urdf_file, default_lock = _EXAMPLE_ROBOTS[text]
        path = robots_dir / folder / "urdf" / urdf_file
        lock = default_lock if lock_joints is None else lock_joints
        # package://example-robot-data/robots/... resolves against the share folder.
        return _build(path, text, (robots_dir.parent.parent, robots_dir.parent, robots_dir), lock)
    raise ModelError(f"unknown robot {text!r}", text, available_robots())
