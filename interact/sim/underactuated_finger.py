"""The underactuated MARS finger of seed 002 grasping an object: the Plant of interact.run.

Birglen & Gosselin, "Fuzzy Enhanced Control of an Underactuated Finger Using Tactile
and Position Sensors", ICRA 2005: one motor closes three phalanges through an
underactuated transmission (sec II); joint friction makes the drive almost
non-backdrivable (sec IV-B); eight FSR taxels, two potentiometers and the motor's
encoder are the sensors. One physics step (``h``, default 0.5 ms), semi-implicit Euler:

* phalanges: ``urdf/mars_finger.urdf``, a planar 3R chain in the finger's x-z plane
  (joints about +y, ``q = 0`` extended along +z, ``q > 0`` flexes towards +x), Pinocchio's
  ABA with one external contact force per phalanx;
* transmission: drive coordinate ``s = t . q`` (rad), ``t = (1, R2, R3)``, motor torque
  ``Ta`` (N m, positive closes) entering as ``tau = t Ta``, rotor inertia ``Jm t t^T``
  added to the mass matrix; motion in the null space of ``t`` is the shape adaptation;
* preloaded torsion springs on joints 2-3, penalty end stops at the URDF limits;
* drive friction: set-valued Coulomb with sticking on ``s``, bound
  ``Fc + (Fs - Fc) exp(-(sdot / vs)^2)``; viscous pivot damping from the URDF;
* object: a cylinder normal to the finger's plane, wrapped (power grasp) or pinched by
  the distal phalanx; contact with each phalanx capsule ``N = max(0, k delta + c
  deltadot)``, frictionless in the plane; along its axis (finger +y) a
  :class:`~interact.friction.NormalLoadLuGre` under ``sum N_i + |sum N_i n_i|``; an
  optional taper and a receding ``deformation(t)``;
* base motion: effective gravity ``R^T (g - a)`` plus the rotation terms at the
  cylinder's starting centre (:mod:`interact.sim.base_motion`).

Observation (every ``FingerSensors.period_s``, held): ``"fsr_voltage"`` (8,) V, proximal
1-3, intermediate 1-2, distal 1-3; ``"actuator_angle"`` (1,) rad, ``s``;
``"potentiometers"`` (2,) rad, ``q2`` and ``q3``. Command: the motor torque ``[Ta]`` (N m),
saturated. :meth:`UnderactuatedFinger.held_object` serves a carrier (``held`` stays True).
The model in full and why: docs/design/mars-finger.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import ConfigurationError, check_nonnegative, check_positive
from interact.friction import NormalLoadLuGre
from interact.robot import Robot
from interact.signals import ArrayRecord, SignalLayout, SignalRecord
from interact.sim.base_motion import BaseAcceleration
from interact.sim.fsr import (
    DISTAL_AMPLIFIER,
    DISTAL_CURVE,
    PROXIMAL_AMPLIFIER,
    PROXIMAL_CURVE,
    TactileSkin,
    Taxel,
)
from interact.sim.rig import HeldObject, RigPlant
from interact.sim.sensors import quantise

__all__ = [
    "HORIZONTAL_FINGER",
    "JOINTS",
    "PHALANGES",
    "TAXEL_FRAMES",
    "Cylinder",
    "FingerSensors",
    "GraspedObject",
    "Transmission",
    "UnderactuatedFinger",
    "mars_skin",
    "object_friction",
]

PHALANGES = ("proximal", "intermediate", "distal")
JOINTS = ("proximal_joint", "intermediate_joint", "distal_joint")
TAXEL_FRAMES = (
    "taxel_proximal_1",
    "taxel_proximal_2",
    "taxel_proximal_3",
    "taxel_intermediate_1",
    "taxel_intermediate_2",
    "taxel_distal_1",
    "taxel_distal_2",
    "taxel_distal_3",
)
_TIP_FRAME = "fingertip"

HORIZONTAL_FINGER = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
"""Base orientation with the finger's plane horizontal and its y axis pointing down:
the object's axis is vertical and its weight pulls it along +y (a bottle grasped from
the side)."""


# ----------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Transmission:
    """The single motor, the underactuated transmission, its springs and its friction.

    Every value is our choice (the paper gives none), picked so that the finger closes
    as one body until contact, wraps a cylinder, presses hardest with the proximal
    phalanx (sec III: "the contact force on the last phalanx ... is always much
    smaller than the force on the first one"), and keeps about half of its grasp force
    when the torque is removed after closing (sec IV-B).

    Attributes:
        ratios: ``t = (1, R2, R3)``, joint torque per unit motor torque (the tendon's
            moment-arm ratios); the first must be 1 (``s`` is measured at joint 1).
        spring_stiffness_nm_per_rad: Torsion springs of joints 2 and 3 (N m/rad).
        spring_preload_nm: Their torque at the extension stop ``q = 0`` (N m).
        rotor_inertia_kg_m2: ``Jm``, the motor's inertia reflected to ``s``.
        drive_damping_nms_per_rad: Viscous friction of the drive on ``s`` (the reducer's
            lubricant and the motor's losses; it bounds the closing speed near
            ``(Ta - Fc) / b``).
        coulomb_nm: ``Fc``, the drive's sliding friction (N m).
        static_nm: ``Fs``, its break-away friction (N m), >= ``Fc``.
        stribeck_rad_per_s: ``vs`` of the Stribeck bound (rad/s).
        torque_limit_nm: Motor torque saturation (N m).
        stop_stiffness_nm_per_rad: End-stop penalty stiffness (N m/rad).
        stop_damping_nms_per_rad: End-stop damping (N m s/rad), acting only beyond a limit.
    """

    ratios: tuple[float, float, float] = (1.0, 0.45, 0.2)
    spring_stiffness_nm_per_rad: tuple[float, float] = (0.03, 0.015)
    spring_preload_nm: tuple[float, float] = (0.04, 0.02)
    rotor_inertia_kg_m2: float = 1.5e-3
    drive_damping_nms_per_rad: float = 0.3
    coulomb_nm: float = 0.3
    static_nm: float = 0.4
    stribeck_rad_per_s: float = 0.01
    torque_limit_nm: float = 2.5
    stop_stiffness_nm_per_rad: float = 10.0
    stop_damping_nms_per_rad: float = 0.005

    def __post_init__(self) -> None:
        ratios = tuple(float(r) for r in self.ratios)
        if len(ratios) != 3 or ratios[0] != 1.0 or not all(0.0 <= r < 10.0 for r in ratios):
            raise ConfigurationError("ratios", self.ratios, "must be (1, R2, R3) with 0 <= Ri < 10")
        object.__setattr__(self, "ratios", ratios)
        for name in ("spring_stiffness_nm_per_rad", "spring_preload_nm"):
            values = tuple(float(v) for v in getattr(self, name))
            if len(values) != 2 or not all(v >= 0.0 and math.isfinite(v) for v in values):
                raise ConfigurationError(
                    name, getattr(self, name), "must be two finite values >= 0"
                )
            object.__setattr__(self, name, values)
        check_nonnegative("rotor_inertia_kg_m2", self.rotor_inertia_kg_m2)
        check_nonnegative("drive_damping_nms_per_rad", self.drive_damping_nms_per_rad)
        check_nonnegative("coulomb_nm", self.coulomb_nm)
        if not (self.static_nm >= self.coulomb_nm and math.isfinite(self.static_nm)):
            raise ConfigurationError(
                "static_nm", self.static_nm, f"must be >= coulomb_nm={self.coulomb_nm}"
            )
        check_positive("stribeck_rad_per_s", self.stribeck_rad_per_s)
        check_positive("torque_limit_nm", self.torque_limit_nm)
        check_positive("stop_stiffness_nm_per_rad", self.stop_stiffness_nm_per_rad)
        check_nonnegative("stop_damping_nms_per_rad", self.stop_damping_nms_per_rad)

    @property
    def jacobian(self) -> np.ndarray:
        """``t = ds/dq`` (1x3 as a vector): the transmission Jacobian."""
        return np.array(self.ratios)

    def drive_friction_bound(self, drive_rate: float) -> float:
        """Return the Stribeck bound ``Fc + (Fs - Fc) exp(-(sdot / vs)^2)`` (N m)."""
        x = drive_rate / self.stribeck_rad_per_s
        return self.coulomb_nm + (self.static_nm - self.coulomb_nm) * math.exp(-x * x)


def object_friction(mu_s: float = 0.6, mu_c: float = 0.45) -> NormalLoadLuGre:
    """LuGre friction between the skin and the object, along its axis, under the normal load.

    ``sigma0 = 1e5 N/m``, ``sigma1 = 1e2 N s/m``, ``sigma2 = 1 N s/m``, ``vs = 1e-3 m/s``:
    the LuGre values of seed 000's Table 2 (the only identified set in our seeds).
    ``mu_s = 0.6``, ``mu_c = 0.45``: our choice, a rubber skin on a smooth plastic bottle.
    """
    return NormalLoadLuGre(sigma0=1e5, sigma1=1e2, sigma2=1.0, mu_c=mu_c, mu_s=mu_s, vs=1e-3)


@dataclass(frozen=True)
class Cylinder:
    """A cylinder whose axis is normal to the finger's plane.

    A large one wrapped by the three phalanges is the power grasp; a small one that
    only the distal phalanx touches, held against the thumb, is the pinch.

    Attributes:
        center_m: Its axis in the finger's plane ``(x, z)`` (m).
        radius_m: Its radius at the finger's plane when the grasp starts (m), > 0.
    """

    center_m: tuple[float, float]
    radius_m: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _check_point("center_m", self.center_m))
        check_positive("radius_m", self.radius_m)

    def contact(
        self, start: tuple[float, float], end: tuple[float, float], radius: float, recession: float
    ) -> tuple[float, float, float, float, float]:
        """Exact contact of the cylinder with a phalanx, a capsule about a segment.

        The closest point of the segment to the cylinder's axis decides: the
        penetration is ``r - recession + w - distance``.

        Args:
            start: The phalanx axis segment's start ``(x, z)`` (m), at its joint.
            end: Its end (m), at the next joint or the fingertip.
            radius: The phalanx capsule's radius ``w`` (m).
            recession: How far the surface has receded (m): taper and deformation.

        Returns:
            ``(depth, px, pz, nx, nz)``: penetration (m, <= 0 when apart), the point on
            the segment (m) and the unit normal from the cylinder to the phalanx.
        """
        cx, cz = self.center_m
        sx, sz = start
        ax, az = end[0] - sx, end[1] - sz
        u = ((cx - sx) * ax + (cz - sz) * az) / (ax * ax + az * az)
        u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
        px, pz = sx + u * ax, sz + u * az
        dx, dz = px - cx, pz - cz
        distance = math.hypot(dx, dz)
        if distance < 1e-12:
            return self.radius_m - recession + radius, px, pz, -1.0, 0.0
        return self.radius_m - recession + radius - distance, px, pz, dx / distance, dz / distance

    def outline(self) -> np.ndarray:
        """Return the circle sampled at 181 points."""
        angles = np.linspace(0.0, 2.0 * np.pi, 181)
        return np.asarray(self.center_m) + self.radius_m * np.column_stack(
            [np.cos(angles), np.sin(angles)]
        )


def _check_point(name: str, value: Any) -> tuple[float, float]:
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (2,) or not np.all(np.isfinite(array)):
        raise ConfigurationError(name, value, "must be two finite numbers [x, z] (m)")
    return float(array[0]), float(array[1])


@dataclass(frozen=True)
class GraspedObject:
    """The grasped object, its contact with the skin and its slip along its axis.

    Attributes:
        shape: The cylinder, where the grasp starts.
        mass_kg: ``m_o`` (kg), > 0 (default: a half-litre bottle).
        friction: Skin-object friction along the axis (:func:`object_friction`).
        taper_rad: Half-angle by which the object narrows along +y (rad, >= 0): a slip
            ``y`` recedes its surface by ``y tan(taper)``.
        contact_stiffness_n_per_m: ``k`` of the penalty contact (our choice 5e3 N/m: a
            rubber skin over the pads and a rigid object).
        contact_damping_n_s_per_m: ``c`` (our choice 15 N s/m).
        deformation: ``t -> recession (m)`` of the surface by a local deformation, or None.
        release_time_s: Until then the object is supported (a table under it, the
            experimenter's hand) and does not slip (s).
    """

    shape: Cylinder
    mass_kg: float = 0.5
    friction: NormalLoadLuGre = field(default_factory=object_friction)
    taper_rad: float = 0.0
    contact_stiffness_n_per_m: float = 5e3
    contact_damping_n_s_per_m: float = 15.0
    deformation: Callable[[float], float] | None = None
    release_time_s: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.shape, Cylinder):
            raise ConfigurationError("shape", self.shape, "must be a Cylinder")
        check_positive("mass_kg", self.mass_kg)
        if not isinstance(self.friction, NormalLoadLuGre):
            raise ConfigurationError("friction", self.friction, "must be a NormalLoadLuGre")
        if not 0.0 <= self.taper_rad < 0.5:
            raise ConfigurationError("taper_rad", self.taper_rad, "must be in [0, 0.5) rad")
        check_positive("contact_stiffness_n_per_m", self.contact_stiffness_n_per_m)
        check_nonnegative("contact_damping_n_s_per_m", self.contact_damping_n_s_per_m)
        check_nonnegative("release_time_s", self.release_time_s)


@dataclass(frozen=True)
class FingerSensors:
    """The finger's sensors: the taxel board, the encoder, the potentiometers.

    Attributes:
        skin: The eight FSRs and their board (:func:`mars_skin`).
        period_s: Sample period of every channel (sec IV-B: 1 kHz), > 0.
        encoder_resolution_rad: One count of the motor encoder at ``s`` (rad; our
            choice 1e-4 rad, a 500-line encoder behind a 30:1 reducer).
        potentiometer_resolution_rad: One step of the potentiometers' 12-bit channel
            over ``[0, 1.75]`` rad (our choice).
        potentiometer_noise_std_rad: Their electrical noise (rad, our choice 5e-4).
        seed: Seed of the sensors' random draws (device spread, noise).
        corrupt: Optional fault injector ``(t, readings) -> readings`` applied to each
            sample (NaN, spikes, dropouts), for robustness tests.
    """

    skin: TactileSkin
    period_s: float = 1e-3
    encoder_resolution_rad: float = 1e-4
    potentiometer_resolution_rad: float = 1.75 / 4095
    potentiometer_noise_std_rad: float = 5e-4
    seed: int = 0
    corrupt: Callable[[float, dict[str, np.ndarray]], Mapping[str, ArrayLike]] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.skin, TactileSkin):
            raise ConfigurationError("skin", self.skin, "must be a TactileSkin (see mars_skin)")
        check_positive("period_s", self.period_s)
        check_nonnegative("encoder_resolution_rad", self.encoder_resolution_rad)
        check_nonnegative("potentiometer_resolution_rad", self.potentiometer_resolution_rad)
        check_nonnegative("potentiometer_noise_std_rad", self.potentiometer_noise_std_rad)


def mars_skin(robot: Robot, power_grasp: bool = True, **options: Any) -> TactileSkin:
    """Build the eight taxels of sec II (3 proximal, 2 intermediate, 3 distal).

    They sit at the URDF's taxel frames. Distal pads use the distal curve and board
    (eq 4, 8 mm pads), the others the proximal ones (12 mm pads). ``options`` go to
    :class:`TactileSkin`.

    Raises:
        ConfigurationError: The model lacks a taxel frame.
    """
    model = robot.model
    joint_of = {model.getJointId(name): index for index, name in enumerate(JOINTS)}
    taxels = []
    for name in TAXEL_FRAMES:
        if not model.existFrame(name):
            raise ConfigurationError("robot", robot.name, f"needs the taxel frame {name!r}")
        frame = model.frames[model.getFrameId(name)]
        phalanx = joint_of[frame.parentJoint]
        distal = phalanx == 2
        taxels.append(
            Taxel(
                name=name,
                phalanx=phalanx,
                position_m=float(frame.placement.translation[2]),
                pad_length_m=0.008 if distal else 0.012,
                curve=DISTAL_CURVE if distal else PROXIMAL_CURVE,
                amplifier=DISTAL_AMPLIFIER if distal else PROXIMAL_AMPLIFIER,
            )
        )
    return TactileSkin(tuple(taxels), power_grasp=power_grasp, **options)


# ------------------------------------------------------------------- the plant


class _Contact(NamedTuple):
    """One phalanx's contact at one instant (finger plane, SI units).

    ``force`` is the normal force on the phalanx (N) along ``(nx, nz)`` (from the
    object to the phalanx), acting through ``(px, pz)`` on the phalanx axis (m);
    ``face_force`` is its component pressing the inner face, where the pads are, and
    ``position_m`` where that is along the phalanx (m).
    """

    force: float
    px: float
    pz: float
    nx: float
    nz: float
    face_force: float
    position_m: float


Placement = tuple[float, float, float, float, float, float]
"""A joint's placement in the finger's plane: ``(R_xx, R_xz, R_zx, R_zz, x, z)``."""

_NO_CONTACT = _Contact(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def planar_placements(q: Sequence[float], offsets: Sequence[float]) -> list[Placement]:
    """Each joint's placement in the finger's plane, as Pinocchio's forward kinematics.

    ``oMi = oMi[parent] * (offset along z) * R_y(q_i)`` with Pinocchio's SE3 products in
    its order of operations (the y row and column drop out exactly), so the values are
    ``data.oMi``'s to the bit (``tests/test_underactuated_finger.py``), without its
    per-joint Python objects.

    Args:
        q: The joint angles (rad).
        offsets: Each joint's origin along its parent's +z (m; :func:`_joint_offsets`).

    Returns:
        One ``(R_xx, R_xz, R_zx, R_zz, x, z)`` per joint: the rotation's in-plane
        entries and the origin (m, finger frame).
    """
    placements = []
    xx, xz, zx, zz, x, z = 1.0, 0.0, 0.0, 1.0, 0.0, 0.0
    for angle, offset in zip(q, offsets, strict=True):
        c, s = math.cos(angle), math.sin(angle)
        x, z = x + xz * offset, z + zz * offset
        xx, xz, zx, zz = xx * c + xz * -s, xx * s + xz * c, zx * c + zz * -s, zx * s + zz * c
        placements.append((xx, xz, zx, zz, x, z))
    return placements


def _joint_offsets(robot: Robot) -> list[float]:
    """Return each joint's origin along its parent's +z (m), checking the planar chain.

    Raises:
        ConfigurationError: A joint that does not turn about +y, or is placed off its
            parent's z axis or turned relative to it.
    """
    model = robot.model
    offsets = []
    for name in JOINTS:
        index = model.getJointId(name)
        placement = model.jointPlacements[index]
        x, y, z = placement.translation.tolist()
        if (
            model.joints[index].shortname() != "JointModelRY"
            or x != 0.0
            or y != 0.0
            or not np.array_equal(placement.rotation, np.eye(3))
        ):
            raise ConfigurationError(
                "robot", robot.name, f"{name!r} must turn about +y on its parent's z axis"
            )
        offsets.append(z)
    return offsets


class UnderactuatedFinger(RigPlant):
    """The MARS finger holding an object: the Plant of :func:`interact.run`.

    Args:
        robot: ``load_robot("mars_finger")``; the plant keeps its own model and data.
        grasped: The object and its contact.
        transmission: Motor, transmission, springs and drive friction.
        sensors: What the controller is told; default the sensors of sec II-IV with
            :func:`mars_skin` in the power-grasp range.
        phalanx_radius_m: ``w``, half the phalanges' thickness (m; URDF: 10 mm).
        physics_step_s: Integration step of the finger (s), dividing the sensor
            period. The object's axial slip is integrated once per sensor period
            (LuGre's exact step with semi-implicit Euler is stable up to
            ``2 sqrt(m_o / sigma0)``, 3.7 ms for the default object).
        base_acceleration: The finger base's linear acceleration in the world (m/s^2):
            3 values or a function of time.
        base_rotation: The base frame's orientation in the world (3x3), e.g.
            :data:`HORIZONTAL_FINGER`; identity by default.
        q0: Initial joint angles (rad); extended by default.

    Raises:
        ConfigurationError: Bad parameters or a model without the finger's joints.
    """

    def __init__(
        self,
        robot: Robot,
        grasped: GraspedObject,
        transmission: Transmission | None = None,
        sensors: FingerSensors | None = None,
        phalanx_radius_m: float = 0.01,
        physics_step_s: float = 5e-4,
        base_acceleration: BaseAcceleration = (0.0, 0.0, 0.0),
        base_rotation: ArrayLike | None = None,
        q0: ArrayLike | None = None,
    ):
        model = robot.model
        names = [str(n) for n in list(model.names)[1:]]
        if names != list(JOINTS):
            raise ConfigurationError(
                "robot", robot.name, f"must have the joints {JOINTS} (mars_finger.urdf)"
            )
        if not model.existFrame(_TIP_FRAME):
            raise ConfigurationError("robot", robot.name, f"needs a frame {_TIP_FRAME!r}")
        if not isinstance(grasped, GraspedObject):
            raise ConfigurationError("grasped", grasped, "must be a GraspedObject")
        self.robot = robot
        self.grasped = grasped
        self.transmission = transmission if transmission is not None else Transmission()
        self.sensors = sensors if sensors is not None else FingerSensors(mars_skin(robot))
        self.phalanx_radius = check_positive("phalanx_radius_m", phalanx_radius_m)
        self.physics_step = check_positive("physics_step_s", physics_step_s)
        steps = self.sensors.period_s / self.physics_step
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ConfigurationError(
                "physics_step_s",
                physics_step_s,
                f"must divide the sensor period {self.sensors.period_s} s",
            )
        self._steps_per_sample = int(round(steps))
        cx, cz = grasped.shape.center_m
        self._object_centre = np.array([cx, 0.0, cz])
        super().__init__(
            model.copy(),
            physics_step_s,
            "physics_step_s",
            self._steps_per_sample,
            "the finger",
            reference_point=self._object_centre,
            object_joint=None,
        )
        self.torque_limit = self.transmission.torque_limit_nm
        self._data = self._model.createData()
        self._lower = self._model.lowerPositionLimit.tolist()
        self._upper = self._model.upperPositionLimit.tolist()
        self._damping_list = self._model.damping.tolist()
        self._t = self.transmission.jacobian
        self._t_list = self._t.tolist()
        tip = model.frames[model.getFrameId(_TIP_FRAME)]
        if tip.parentJoint != model.getJointId(JOINTS[2]):
            raise ConfigurationError(
                "robot", robot.name, f"{_TIP_FRAME!r} must be on the distal phalanx"
            )
        self._tip_length = float(tip.placement.translation[2])
        self._offsets = _joint_offsets(robot)
        self._fext = pin.StdVec_Force()
        for _ in range(self._model.njoints):
            self._fext.append(pin.Force.Zero())
        # Views of the phalanges' external forces, written in place each step.
        self._fext_vectors = [self._fext[joint].vector for joint in (1, 2, 3)]
        self._contacts_step = -1
        taxels = len(self.sensors.skin.taxels)
        self._readings_layout = SignalLayout(
            [("fsr_voltage", taxels), ("actuator_angle", 1), ("potentiometers", 2)]
        )
        self._truth_layout = _truth_layout(taxels)
        self.set_base_motion(base_acceleration, base_rotation)
        self._q0 = np.zeros(3) if q0 is None else robot.check_configuration(np.asarray(q0), "q0")
        self.reset()

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore a copy (``copy.deepcopy``, pickle), its force views on its own ``fext``.

        A copied view would be an array of its own, which the copy's ABA never reads.
        """
        self.__dict__.update(state)
        self._fext_vectors = [self._fext[joint].vector for joint in (1, 2, 3)]

    # ------------------------------------------------------------- configuration

    def configuration(self) -> np.ndarray:
        """Return the joint angles ``q`` now (rad): the Pinocchio configuration."""
        return self._q.copy()

    def held_object(self) -> HeldObject:
        """Return the object: its mass, centre (moved by the slip), slip axis and grip.

        ``centre`` is the cylinder's axis point ``(x, 0, z)`` moved by the slip along the
        finger frame's +y (the object's axis; a positive slip is along ``g_eff,y``);
        ``slip_acceleration`` is that of the last slide (once per sensor period; 0 while
        the object is supported). ``held`` is always True: the object has no contact
        length along its axis in this model, so it never leaves the grip.
        """
        return HeldObject(
            mass=self.grasped.mass_kg,
            centre=self._object_centre + np.array([0.0, self._slip, 0.0]),
            axis=np.array([0.0, 1.0, 0.0]),
            slip_acceleration=self._slip_acceleration,
            held=True,
        )

    # ------------------------------------------------------------- Plant protocol

    def truth(self) -> SignalRecord:
        """Return the true signals for logs and metrics (never shown to a controller).

        ``q`` (rad) and ``dq`` (rad/s) of the joints; ``drive_angle`` ``s`` (rad);
        ``contact_forces`` (3,) the normal force on each phalanx (N) and ``grasp_force``
        their sum; ``taxel_forces`` (8,) the force on each pad (N) and ``sensed_force``
        their sum; ``holder_force`` the palm's (or thumb's) reaction (N); ``slip`` (m)
        and ``slip_rate`` (m/s) of the object along its axis, ``axial_friction`` and
        ``axial_load`` (N); ``applied_torque`` and ``drive_friction`` (N m);
        ``contact_point`` / ``contact_force`` the force-weighted contact point and the
        finger's resultant force on the object in the finger's plane (m, N). One
        :class:`~interact.signals.SignalRecord` (logged as one block).
        """
        a, b, c = self._contacts
        forces = [a.force, b.force, c.force]
        total = float(np.array(forces).sum())
        # Sums from 0.0 in order, as the builtin sum of floats.
        fx = -(0.0 + a.force * a.nx + b.force * b.nx + c.force * c.nx)
        fz = -(0.0 + a.force * a.nz + b.force * b.nz + c.force * c.nz)
        if total > 0.0:
            px = (0.0 + a.force * a.px + b.force * b.px + c.force * c.px) / total
            pz = (0.0 + a.force * a.pz + b.force * b.pz + c.force * c.pz) / total
        else:
            px = pz = 0.0
        taxels = self._pads
        values = [
            *self._q_list,
            *self._v_list,
            float(self._t @ self._q),
            *forces,
            total,
            *taxels,
            float(np.array(taxels).sum()),
            math.hypot(fx, fz),
            self._slip,
            self._slip_rate,
            self._axial_friction,
            self._axial_load,
            self._torque,
            self._drive_friction,
            px,
            pz,
            fx,
            fz,
        ]
        return SignalRecord(self._truth_layout, np.array(values))

    def outline(self) -> np.ndarray:
        """Return the object's section in the finger's plane (for drawing)."""
        return self.grasped.shape.outline()

    # ------------------------------------------------------------------ the rig

    def _reset_state(self) -> None:
        """Back to ``q0`` at rest, the object unslipped, the sensors' draws from their seed."""
        self._q = self._q0.copy()
        self._v = np.zeros(3)
        self._q_list, self._v_list = self._q.tolist(), self._v.tolist()
        self._drive_friction = 0.0
        self._slip = 0.0
        self._slip_rate = 0.0
        self._slip_acceleration = 0.0
        self._bristle = self.grasped.friction.initial_state()
        self._axial_friction = 0.0
        self._axial_load = 0.0
        self._rng = np.random.default_rng(self.sensors.seed)
        self._board = self.sensors.skin.draw_board(self._rng)
        self._gravity.refresh(0.0)
        self._refresh_contacts(0, 0.0)

    # ------------------------------------------------------------------ physics

    def _recession(self, t: float) -> float:
        """How far the object's surface under the finger has receded at ``t`` (m)."""
        g = self.grasped
        recession = self._slip * math.tan(g.taper_rad)
        if g.deformation is not None:
            recession += float(g.deformation(t))
        return recession

    def _refresh_contacts(self, step: int, t: float) -> None:
        """Compute the joints' placements and the contacts at step ``step`` (time ``t``)."""
        self._frames = planar_placements(self._q_list, self._offsets)
        self._contacts = self._contacts_now(t)
        self._contacts_step = step

    def _contacts_now(self, t: float) -> list[_Contact]:
        """Contacts of the three phalanges at ``t`` from the placements in ``self._frames``.

        Each phalanx is the capsule about the segment from its joint to the next (the
        fingertip for the distal one). The normal rate of the penalty law is that of
        the phalanx point, from the joint rates: in the plane, joint ``k`` moves a
        point ``p`` at ``qdot_k (p_z - o_kz, -(p_x - o_kx))`` (rotation about +y).
        """
        g, w = self.grasped, self.phalanx_radius
        shape, stiffness, damping = (
            g.shape,
            g.contact_stiffness_n_per_m,
            g.contact_damping_n_s_per_m,
        )
        recession = self._recession(t)
        frames = self._frames
        proximal, intermediate, distal = frames
        origins = (
            (proximal[4], proximal[5]),
            (intermediate[4], intermediate[5]),
            (distal[4], distal[5]),
        )
        tip = (distal[4] + self._tip_length * distal[1], distal[5] + self._tip_length * distal[3])
        ends = (origins[1], origins[2], tip)
        v = self._v_list
        contacts = []
        for k in range(3):
            depth, px, pz, nx, nz = shape.contact(origins[k], ends[k], w, recession)
            if depth <= 0.0:
                contacts.append(_NO_CONTACT)
                continue
            vx = vz = 0.0
            for j in range(k + 1):
                ox, oz = origins[j]
                vx += v[j] * (pz - oz)
                vz -= v[j] * (px - ox)
            rate = -(vx * nx + vz * nz)
            force = stiffness * depth + damping * rate
            if force <= 0.0:
                contacts.append(_NO_CONTACT)
                continue
            xx, xz, zx, zz, sx, sz = frames[k]
            # The inner face's outward normal is the phalanx's local +x, its axis local +z.
            pressing = -(nx * xx + nz * zx)
            position = (px - sx) * xz + (pz - sz) * zz
            face = force * pressing if pressing > 0.0 else 0.0  # force * max(0, pressing)
            contacts.append(_Contact(force, px, pz, nx, nz, face, position))
        return contacts

    def _physics_step(self, t: float, h: float) -> None:
        """One semi-implicit Euler step of the finger from ``t`` (see the module docstring).

        The 3-vector arithmetic around Pinocchio's ABA and ``M^-1`` is plain Python on
        floats: for three joints NumPy's per-call cost would dominate the step. At the
        end of each sensor period the object slides (over the whole period) and the
        contacts are refreshed for the sample; the next step starts from them.
        """
        tr = self.transmission
        model, data = self._model, self._data
        self._gravity.refresh(t)
        t0, t1, t2 = self._t_list
        if self._contacts_step != self._step_index:
            self._refresh_contacts(self._step_index, t)
        contacts = self._contacts
        for c, r, f in zip(contacts, self._frames, self._fext_vectors, strict=True):
            if c.force > 0.0:
                # The contact force in the joint's frame: R^T f, and its moment about the
                # joint, (p - o) x f, which lies along y (R, a rotation about y, keeps it).
                fx, fz = c.force * c.nx, c.force * c.nz
                f[0] = r[0] * fx + r[2] * fz
                f[2] = r[1] * fx + r[3] * fz
                f[4] = (c.pz - r[5]) * fx - (c.px - r[4]) * fz
            else:
                f[0] = f[2] = f[4] = 0.0
        v0, v1, v2 = self._v_list
        drive_rate = t0 * v0 + t1 * v1 + t2 * v2
        drive = self._torque - tr.drive_damping_nms_per_rad * drive_rate
        p0, p1, p2 = self._passive_torques()
        d0, d1, d2 = self._damping_list
        tau = np.array(
            [t0 * drive + p0 - d0 * v0, t1 * drive + p1 - d1 * v1, t2 * drive + p2 - d2 * v2]
        )
        q = self._q
        a0, a1, a2 = pin.aba(model, data, q, self._v, tau, self._fext).tolist()
        m0, m1, m2 = pin.computeMinverse(model, data, q).tolist()
        u0 = m0[0] * t0 + m0[1] * t1 + m0[2] * t2
        u1 = m1[0] * t0 + m1[1] * t1 + m1[2] * t2
        u2 = m2[0] * t0 + m2[1] * t1 + m2[2] * t2
        w_drive = t0 * u0 + t1 * u1 + t2 * u2
        jm = tr.rotor_inertia_kg_m2
        if jm > 0.0:
            # (M + Jm t t^T)^-1 by Sherman-Morrison: the rotor on the drive coordinate.
            beta = jm / (1.0 + jm * w_drive)
            along = beta * (t0 * a0 + t1 * a1 + t2 * a2)
            a0, a1, a2 = a0 - along * u0, a1 - along * u1, a2 - along * u2
            scale = 1.0 - beta * w_drive
            u0, u1, u2 = scale * u0, scale * u1, scale * u2
            w_drive *= scale
        f0, f1, f2 = v0 + h * a0, v1 + h * a1, v2 + h * a2
        # Drive friction: the one-coordinate case of joint_friction's LCP, in closed form:
        # the impulse that stops the drive if it is within the Stribeck bound, else the bound.
        drive_free = t0 * f0 + t1 * f1 + t2 * f2
        bound = tr.drive_friction_bound(drive_rate)
        stopping = drive_free / (h * w_drive)
        friction = stopping if abs(stopping) <= bound else math.copysign(bound, stopping)
        self._drive_friction = friction
        impulse = h * friction
        v_next = [f0 - impulse * u0, f1 - impulse * u1, f2 - impulse * u2]
        q0, q1, q2 = self._q_list
        q_next = [q0 + h * v_next[0], q1 + h * v_next[1], q2 + h * v_next[2]]
        self._v_list, self._q_list = v_next, q_next
        self._v, self._q = np.array(v_next), np.array(q_next)
        end = self._step_index + 1
        if end % self._steps_per_sample == 0:
            t_end = end * h
            self._slide_object(self.sensors.period_s, contacts, t_end)
            self._refresh_contacts(end, t_end)

    def _passive_torques(self) -> list[float]:
        """Springs (joints 2, 3) and end stops (beyond a joint limit only), N m."""
        tr = self.transmission
        (k2, k3), (p2, p3) = tr.spring_stiffness_nm_per_rad, tr.spring_preload_nm
        q, v = self._q_list, self._v_list
        torques = [0.0, -(p2 + k2 * q[1]), -(p3 + k3 * q[2])]
        lo, hi = self._lower, self._upper
        if lo[0] < q[0] < hi[0] and lo[1] < q[1] < hi[1] and lo[2] < q[2] < hi[2]:
            return torques  # within every limit (q - lower > 0 and q - upper < 0)
        for j, (angle, lower, upper) in enumerate(zip(q, self._lower, self._upper, strict=True)):
            # min(q - lower, 0) + max(q - upper, 0), NaN kept, without the builtins' calls.
            below, above = angle - lower, angle - upper
            beyond = (0.0 if below > 0.0 else below) + (0.0 if above < 0.0 else above)
            if beyond != 0.0:
                torques[j] -= (
                    tr.stop_stiffness_nm_per_rad * beyond + tr.stop_damping_nms_per_rad * v[j]
                )
        return torques

    def _slide_object(self, h: float, contacts: list[_Contact], t: float) -> None:
        """Slide the object for ``h`` up to ``t``: LuGre under ``sum N_i + |sum N_i n_i|``."""
        g = self.grasped
        self._axial_load = g.mass_kg * float(self._gravity.effective[1])
        if t < g.release_time_s:
            self._axial_friction = self._axial_load
            self._slip_acceleration = 0.0
            return
        a, b, c = contacts
        # Sums from 0.0 in order, as the builtin sum of floats.
        fx = 0.0 + a.force * a.nx + b.force * b.nx + c.force * c.nx
        fz = 0.0 + a.force * a.nz + b.force * b.nz + c.force * c.nz
        normal_load = (0.0 + a.force + b.force + c.force) + math.hypot(fx, fz)
        state, friction = g.friction.step(
            self._bristle, self._slip_rate, h, normal_force=normal_load
        )
        self._bristle = state
        self._axial_friction = float(friction)
        self._slip_acceleration = (self._axial_load - self._axial_friction) / g.mass_kg
        self._slip_rate += h * (self._axial_load - self._axial_friction) / g.mass_kg
        self._slip += h * self._slip_rate

    # ----------------------------------------------------------------- sensors

    def _read_sensors(self) -> Mapping[str, np.ndarray]:
        """Sample every sensor from the present contacts and joints.

        One :class:`~interact.signals.ArrayRecord`, or arrays by name if a fault
        injector corrupts them (it may drop a signal).
        """
        s = self.sensors
        contacts = self._contacts
        rng = self._rng
        a, b, c = contacts
        self._pads = self._board.pad_forces(
            [a.face_force, b.face_force, c.face_force], [a.position_m, b.position_m, c.position_m]
        )
        volts = self._board.read(self._pads, rng)
        angle = quantise(float(self._t @ self._q), s.encoder_resolution_rad)
        noise = rng.normal(0.0, s.potentiometer_noise_std_rad, size=2).tolist()
        resolution = s.potentiometer_resolution_rad
        q = self._q_list
        pots = [quantise(q[1] + noise[0], resolution), quantise(q[2] + noise[1], resolution)]
        if s.corrupt is None:
            return ArrayRecord(self._readings_layout, np.array([*volts, angle, *pots]))
        readings: dict[str, np.ndarray] = {
            "fsr_voltage": np.array(volts),
            "actuator_angle": np.array([angle]),
            "potentiometers": np.array(pots),
        }
        corrupted = s.corrupt(self._time, dict(readings))
        return {
            name: np.array(corrupted.get(name, value), dtype=float).reshape(value.shape)
            for name, value in readings.items()
        }


def _truth_layout(taxels: int) -> SignalLayout:
    """Return the names and shapes of :meth:`UnderactuatedFinger.truth` (``taxels`` pads)."""
    return SignalLayout(
        [
            ("q", 3),
            ("dq", 3),
            ("drive_angle", ()),
            ("contact_forces", 3),
            ("grasp_force", ()),
            ("taxel_forces", taxels),
            ("sensed_force", ()),
            ("holder_force", ()),
            ("slip", ()),
            ("slip_rate", ()),
            ("axial_friction", ()),
            ("axial_load", ()),
            ("applied_torque", ()),
            ("drive_friction", ()),
            ("contact_point", 2),
            ("contact_force", 2),
        ]
    )
