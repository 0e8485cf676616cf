"""The slip-prevention gripper of O'Toole et al. 2010 (seed 000): finger, object, sensors.

The finger and the object come from ``urdf/otoole_gripper.urdf`` through Pinocchio:
``Je`` and ``Mobj`` the diagonal of ``pin.crba``, ``De`` and the torque limit the finger
joint's ``<dynamics damping>`` and ``<limit effort>``, the contact radius ``L`` the
``fingertip`` frame's distance from the finger axis, and the force that drives the slip
(``alpha g + xddot_g`` of eq 4) the slip joint's generalised gravity under the effective
gravity ``R^T (g - a_base)`` of the gripper's frame. The rest are 1-D models:

* finger, eq 1: ``Je thetaddot_m = tau(t - T_d) - De thetadot_m - n K dl``, ``tau``
  saturated at the effort limit and delayed by ``T_d`` (Table 2: 0.1 ms);
* backlash of total width ``b`` between drive and finger (Table 2: 1.2e-3 rad), the
  play operator of Simulink's Backlash block;
* contact, eq 2: ``dl = L (theta - theta0)``, ``N = K max(dl, 0)``;
* object, eq 3-4: ``Mobj xddot = f_drive - F_LuGre(z, xdot; N)``, ``f_drive = Mobj (alpha
  g + xddot_g)``, :class:`~interact.friction.NormalLoadLuGre` under ``N`` (its ``sigma2
  xdot`` is eq 3's ``Ds xdot``, not added again); held still before ``release_time``;
  optionally stopped by a palm ``palm_gap_m`` into the hand.

Conventions: ``theta`` (rad) grows as the finger closes, ``x`` (m) is the object's slip
relative to the gripper, positive downwards when the gripper stands upright, a positive
torque closes. Semi-implicit Euler at ``physics_step_s`` (50 us by default), the bristle
state on its exact exponential step. One step is :func:`gripper_physics_step`; the plant
and the batched trials (:mod:`interact.gripper.otoole_trials`) run its compiled twin
:mod:`interact.sim.gripper_kernel`, equal to the last bit.

Observation (:class:`SlipSensors`, held between samples): ``"finger_angle"`` (rad),
``"slip"`` (m) and, with rates, ``"finger_rate"`` (rad/s) and ``"slip_rate"`` (m/s).
Command: the motor torque ``[tau]`` (N m). More: docs/design/otoole-gripper.md.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import (
    ConfigurationError,
    check_nonnegative,
    check_positive,
    check_whole_steps,
)
from interact.friction import FLOAT_MATH, NormalLoadLuGre, normal_load_lugre_step
from interact.robot import Robot, load_robot
from interact.signals import ArrayRecord, SignalLayout, SignalRecord
from interact.sim.base_motion import BaseAcceleration
from interact.sim.gripper_kernel import (
    STATE_FIELDS,
    TRUTH_START,
    fingertip_geometry,
    gripper_steps,
    gripper_truth,
    pack_constants,
)
from interact.sim.rig import (
    HeldObject,
    RigPlant,
    body_centre,
    check_rig_model,
    prismatic_axis,
)
from interact.sim.sensors import quantise

__all__ = [
    "FINGERTIP_FRAME",
    "FINGER_JOINT",
    "SLIP_JOINT",
    "GripperConstants",
    "GripperParameters",
    "GripperPlant",
    "GripperState",
    "ModelConstants",
    "SlipSensors",
    "gripper_physics_step",
    "gripper_variant",
    "model_constants",
    "otoole_gripper",
    "scaled_model",
    "slip_drive_force",
    "table2_friction",
]

FINGER_JOINT = "finger_joint"
SLIP_JOINT = "slip_joint"
FINGERTIP_FRAME = "fingertip"
# Tolerance (s) when comparing times (the due time of a delayed command, the release).
_TIME_EPS = 1e-9
# Tolerance (rad) of "the drive is on the closing flank of the backlash".
_FLANK_EPS = 1e-12


def table2_friction(mu_s: float = 0.8, mu_d: float = 0.6) -> NormalLoadLuGre:
    """LuGre friction of seed 000 Table 2 under the normal load ``K dl``.

    ``sigma0 = 1e5 N/m``, ``sigma1 = 1e2 N s/m``, ``sigma2 = 1 N s/m`` (the extraction's
    ``16105``, ``16102``), ``vs = 1e-3 m/s``: Table 2's own numbers. The text says "the
    same as" Canudas de Wit et al. 1995, whose ``sigma1 = sqrt(1e5)`` and
    ``sigma2 = 0.4``; we keep the table's. ``mu_s`` and ``mu_d`` (``mu_c`` of the model)
    are the static and dynamic coefficients (nominal object: 0.8 and 0.6).
    """
    return NormalLoadLuGre(sigma0=1e5, sigma1=1e2, sigma2=1.0, mu_c=mu_d, mu_s=mu_s, vs=1e-3)


def otoole_gripper(finger_inertia: float | None = None, object_mass: float | None = None) -> Robot:
    """``load_robot("otoole_gripper")``, optionally with another finger inertia or object.

    Args:
        finger_inertia: ``Je`` about the finger axis (kg m^2), > 0; the finger link's
            rotational inertia is scaled to it (Fig 4's mismatch: 0.1 against 0.05).
        object_mass: ``Mobj`` (kg), > 0 (Fig 7's heavy object: 1 kg).

    Returns:
        An independent Robot whose Pinocchio model carries those inertias.
    """
    robot = load_robot("otoole_gripper")
    if finger_inertia is None and object_mass is None:
        return robot
    return gripper_variant(robot, finger_inertia, object_mass)


def gripper_variant(
    robot: Robot, finger_inertia: float | None = None, object_mass: float | None = None
) -> Robot:
    """Return a copy of a gripper model with another finger inertia or object mass.

    Args:
        robot: A gripper model (:func:`otoole_gripper`); it is not changed.
        finger_inertia: ``Je`` about the finger axis (kg m^2), > 0; the finger link's
            rotational inertia is scaled to it. None keeps the model's.
        object_mass: ``Mobj`` (kg), > 0; the object link's inertia is scaled to it.
            None keeps the model's.

    Raises:
        ConfigurationError: A value that is not finite and > 0.
    """
    model = scaled_model(robot.model, finger_inertia, object_mass)
    name = f"{robot.name}(J={finger_inertia}, M={object_mass})"
    return Robot(model, robot.urdf_path, name, robot.package_dirs)


def scaled_model(
    model: pin.Model, finger_inertia: float | None = None, object_mass: float | None = None
) -> pin.Model:
    """Return a copy of a gripper's Pinocchio model with its inertias scaled as asked.

    The Pinocchio part of :func:`gripper_variant` (same arguments, same errors).
    """
    model = model.copy()
    if finger_inertia is not None:
        index = model.getJointId(FINGER_JOINT)
        inertia = model.inertias[index]
        axis = _joint_axis(model, index)
        about_axis = float(axis @ inertia.inertia @ axis)
        scale = check_positive("finger_inertia", finger_inertia) / about_axis
        model.inertias[index] = pin.Inertia(inertia.mass, inertia.lever, inertia.inertia * scale)
    if object_mass is not None:
        index = model.getJointId(SLIP_JOINT)
        inertia = model.inertias[index]
        scale = check_positive("object_mass", object_mass) / inertia.mass
        model.inertias[index] = pin.Inertia(
            inertia.mass * scale, inertia.lever, inertia.inertia * scale
        )
    return model


def _joint_axis(model: pin.Model, index: int) -> np.ndarray:
    """Return the unit axis of a one-DoF joint in its frame (its velocity at unit rate)."""
    data = model.createData()
    v = np.zeros(model.nv)
    v[model.joints[index].idx_v] = 1.0
    pin.forwardKinematics(model, data, pin.neutral(model), v)
    motion = data.v[index]
    vector = motion.angular if np.linalg.norm(motion.angular) > 0.0 else motion.linear
    return np.asarray(vector) / float(np.linalg.norm(vector))


@dataclass(frozen=True)
class GripperParameters:
    """The 1-D parts of the gripper model (seed 000 eq 1-4, Table 2).

    Attributes:
        contact_stiffness_n_per_m: ``K``, combined object and fingertip stiffness
            (Table 2: 5000 N/m).
        transmission_m: ``n`` of eq 1, the load transmission constant (m: the drive
            torque per newton of contact force). Table 2's damaged ``261026`` is 2e-6.
        contact_angle_rad: ``theta0``, the finger angle at first contact (our choice:
            0.2 rad; it only shifts the angle).
        backlash_rad: Total play ``b`` between drive and finger (Table 2's damaged
            ``1.261023 rads`` is 1.2e-3 rad; Fig 5 doubles it to 2.4e-3 rad).
        output_delay_s: Delay ``T_d`` of the torque command (Table 2: 0.1 ms; Fig 5: 1 ms).
        initial_contact_force_n: Normal force of the held grasp before release (sec 3:
            0.5 N).
        release_time_s: When the object is let go (s); before it the object is held.
        palm_gap_m: How far the object can slide into the hand, against the slip's
            positive direction, before it meets the palm (m; None: no palm, Table 2's
            model, where gravity only ever pulls the object out).
        grip_length_m: Slip after which the object has left the fingers (m; 0.03, half
            the 60 mm object of the URDF, our choice): :meth:`GripperPlant.held_object`
            then reports it dropped (a carrier stops feeling it; the slip model runs on,
            and only the slip up to the drop means anything).
        torque_limit_nm: Motor saturation (N m); ``None`` takes the URDF's effort limit.
        physics_step_s: Integration step (s); the plant advances in whole steps, so a
            control period (and a sensor period) must be a multiple of it.
    """

    contact_stiffness_n_per_m: float = 5000.0
    transmission_m: float = 2e-6
    contact_angle_rad: float = 0.2
    backlash_rad: float = 1.2e-3
    output_delay_s: float = 1e-4
    initial_contact_force_n: float = 0.5
    release_time_s: float = 0.0
    grip_length_m: float = 0.03
    palm_gap_m: float | None = None
    torque_limit_nm: float | None = None
    physics_step_s: float = 5e-5

    def __post_init__(self) -> None:
        check_positive("contact_stiffness_n_per_m", self.contact_stiffness_n_per_m)
        check_nonnegative("transmission_m", self.transmission_m)
        check_nonnegative("contact_angle_rad", self.contact_angle_rad)
        check_nonnegative("backlash_rad", self.backlash_rad)
        check_nonnegative("output_delay_s", self.output_delay_s)
        check_nonnegative("initial_contact_force_n", self.initial_contact_force_n)
        check_nonnegative("release_time_s", self.release_time_s)
        check_positive("grip_length_m", self.grip_length_m)
        if self.palm_gap_m is not None:
            check_nonnegative("palm_gap_m", self.palm_gap_m)
        if self.torque_limit_nm is not None:
            check_positive("torque_limit_nm", self.torque_limit_nm)
        check_positive("physics_step_s", self.physics_step_s)


@dataclass(frozen=True)
class SlipSensors:
    """The finger encoder and the slip sensor: sample rate, quantisation, rate outputs.

    The default is the simulation of sec 3 (every signal exact, sampled at each
    observation). Sec 3.2's rig: ``period_s=1e-3``, ``angle_resolution_rad=3.14e-7``
    (3.14e-5 mm per count at the 0.1 m tip), ``slip_resolution_m=4e-5`` (0.04 mm, the
    effective quantisation of the 12-bit potentiometer channel) and ``rates=False``
    (the controller differentiates).

    Attributes:
        period_s: Sample period (s); ``None`` samples at every observation.
        angle_resolution_rad: One encoder count (rad); 0 for an exact reading.
        slip_resolution_m: One slip-sensor step (m); 0 for an exact reading.
        rates: Whether ``"finger_rate"`` and ``"slip_rate"`` are sensed too.
        corrupt: Optional fault injector ``(t, readings) -> readings`` applied to each
            sample (NaN, spikes, dropouts), for robustness tests.
    """

    period_s: float | None = None
    angle_resolution_rad: float = 0.0
    slip_resolution_m: float = 0.0
    rates: bool = True
    corrupt: Callable[[float, dict[str, float]], Mapping[str, float]] | None = None

    def __post_init__(self) -> None:
        if self.period_s is not None:
            check_positive("period_s", self.period_s)
        check_nonnegative("angle_resolution_rad", self.angle_resolution_rad)
        check_nonnegative("slip_resolution_m", self.slip_resolution_m)

    @property
    def layout(self) -> SignalLayout:
        """The signals of a sample, in order: ``finger_angle``, ``slip`` (and the rates)."""
        return _READINGS_WITH_RATES if self.rates else _READINGS

    def sample(
        self, finger_angle: float, slip: float, finger_rate: float, slip_rate: float
    ) -> list[float]:
        """Return one sample of the true signals (uncorrupted), in :attr:`layout`'s order."""
        angle = quantise(finger_angle, self.angle_resolution_rad)
        position = quantise(slip, self.slip_resolution_m)
        return [angle, position, finger_rate, slip_rate] if self.rates else [angle, position]

    def read(self, t: float, truth: Mapping[str, float]) -> dict[str, float]:
        """One sample of the true ``finger_angle``, ``slip`` (and rates) at time ``t``."""
        rates = (truth["finger_rate"], truth["slip_rate"]) if self.rates else (math.nan,) * 2
        values = self.sample(truth["finger_angle"], truth["slip"], *rates)
        readings = dict(zip(self.layout.names, values, strict=True))
        if self.corrupt is not None:
            readings = {name: float(value) for name, value in self.corrupt(t, readings).items()}
        return readings


_READINGS = SignalLayout([("finger_angle", ()), ("slip", ())])
_READINGS_WITH_RATES = SignalLayout(
    [("finger_angle", ()), ("slip", ()), ("finger_rate", ()), ("slip_rate", ())]
)

Values = Any
"""A float (one gripper) or an array over the trials of a batch."""


@dataclass(slots=True)
class GripperState:
    """The true state of the gripper (floats), or of a batch of trials (arrays, one per trial).

    Attributes:
        drive_angle: ``theta_m`` (rad), the drive side of the backlash.
        drive_rate: ``thetadot_m`` (rad/s).
        finger_angle: ``theta`` (rad), the finger side.
        finger_rate: ``thetadot`` (rad/s), over the last step.
        slip: ``x`` (m).
        slip_rate: ``xdot`` (m/s).
        slip_acceleration: ``xddot`` (m/s^2) of the last step.
        bristle: LuGre's ``z`` (m).
        friction_force: The mean friction over the last step (N).
        torque: The motor torque acting (N m), after the delay and the saturation.
        drive_force: ``Mobj (alpha g + xddot_g)`` (N), what drives the slip.
    """

    drive_angle: Values
    drive_rate: Values
    finger_angle: Values
    finger_rate: Values
    slip: Values = 0.0
    slip_rate: Values = 0.0
    slip_acceleration: Values = 0.0
    bristle: Values = 0.0
    friction_force: Values = 0.0
    torque: Values = 0.0
    drive_force: Values = 0.0


class GripperConstants(NamedTuple):
    """The coefficients of one physics step (floats, or arrays with one value per trial).

    Attributes:
        finger_inertia: ``Je`` (kg m^2), eq 1.
        finger_damping: ``De`` (N m s/rad), eq 1.
        transmission: ``n`` (m), eq 1.
        stiffness: ``K`` (N/m), eq 2.
        contact_radius: ``L`` (m), eq 2.
        contact_angle: ``theta0`` (rad), eq 2.
        half_gap: Half the backlash, ``b / 2`` (rad).
        object_mass: ``Mobj`` (kg), eq 3.
        friction: :attr:`NormalLoadLuGre.coefficients` of the object's friction, eq 3.
        torque_limit: Motor saturation (N m).
        output_delay: ``T_d`` (s), one value for every trial.
        release_time: When the object is let go (s), one value for every trial.
        palm_gap: How far the object can slide into the hand before it meets the palm
            (m, a slip of ``-palm_gap``); infinite for no palm (Table 2's model).
    """

    finger_inertia: Values
    finger_damping: Values
    transmission: Values
    stiffness: Values
    contact_radius: Values
    contact_angle: Values
    half_gap: Values
    object_mass: Values
    friction: tuple[Values, ...]
    torque_limit: Values
    output_delay: float
    release_time: float
    palm_gap: float = math.inf


def gripper_physics_step(
    xp: Any,
    c: GripperConstants,
    s: GripperState,
    pending: deque[tuple[float, Values]],
    t: float,
    h: float,
) -> None:
    """Advance ``s`` in place by one physics step of ``h`` s from time ``t`` (seed 000).

    The same operations for one gripper (floats, ``xp = FLOAT_MATH``) and for a batch of
    trials (arrays, ``xp = numpy``). ``s.drive_force`` must hold the slip's drive force
    at ``t``; ``pending`` holds the commanded torques ``(due time (s), torque (N m))``
    in time order, and those due by ``t`` are taken from it.
    """
    # Seed 000 Table 2's output delay T_d: the newest command that is due acts, saturated.
    while pending and pending[0][0] <= t + _TIME_EPS:
        command = pending.popleft()[1]
        s.torque = xp.minimum(xp.maximum(command, -c.torque_limit), c.torque_limit)
    # Seed 000 eq 2: contact deflection dl = L (theta - theta0), normal load N = K max(dl, 0).
    deflection = c.contact_radius * (s.finger_angle - c.contact_angle)
    normal = c.stiffness * xp.maximum(deflection, 0.0)
    # Backlash (seed 000 Table 2): the contact torque n K dl of eq 1 reaches the drive only
    # on the closing flank.
    loaded = s.drive_angle - s.finger_angle >= c.half_gap - _FLANK_EPS
    load = c.transmission * normal * loaded  # n K dl (>= 0) on the flank, else 0
    # Seed 000 eq 1: Je thetaddot_m = tau(t - T_d) - De thetadot_m - n K dl (semi-implicit Euler).
    acceleration = (s.torque - c.finger_damping * s.drive_rate - load) / c.finger_inertia
    s.drive_rate = s.drive_rate + h * acceleration
    s.drive_angle = s.drive_angle + h * s.drive_rate
    # Backlash: the play operator of Simulink's Backlash block, total width b.
    finger = xp.minimum(
        xp.maximum(s.finger_angle, s.drive_angle - c.half_gap), s.drive_angle + c.half_gap
    )
    s.finger_rate = (finger - s.finger_angle) / h
    s.finger_angle = finger
    if t + _TIME_EPS >= c.release_time:
        # Seed 000 eq 3-4: Mobj xddot = Mobj (alpha g + xddot_g) - F_LuGre(z, xdot; N), the
        # LuGre friction under the load N at the step's start (its sigma2 xdot is Ds xdot).
        s.bristle, s.friction_force = normal_load_lugre_step(
            xp, s.bristle, s.slip_rate, h, normal, *c.friction
        )
        s.slip_acceleration = (s.drive_force - s.friction_force) / c.object_mass
        s.slip_rate = s.slip_rate + h * s.slip_acceleration
        s.slip = s.slip + h * s.slip_rate
        if c.palm_gap != math.inf:
            # The palm: a rigid stop the object meets after sliding palm_gap into the hand
            # (an inelastic contact; it carries whatever pushes the object further).
            stopped = s.slip <= -c.palm_gap
            s.slip = xp.maximum(s.slip, -c.palm_gap)
            s.slip_rate = xp.where(stopped, xp.maximum(s.slip_rate, 0.0), s.slip_rate)
            s.slip_acceleration = xp.where(
                stopped, xp.maximum(s.slip_acceleration, 0.0), s.slip_acceleration
            )
    else:
        s.friction_force = s.drive_force  # the held object: the hand takes the drive force


class ModelConstants(NamedTuple):
    """What the gripper takes from its Pinocchio model (:func:`model_constants`).

    Attributes:
        finger_inertia: ``Je``, the finger's diagonal entry of ``pin.crba`` (kg m^2).
        object_mass: ``Mobj``, the slip joint's diagonal entry of ``pin.crba`` (kg).
        finger_damping: ``De``, the finger joint's ``<dynamics damping>`` (N m s/rad).
        effort_limit: The finger joint's ``<limit effort>`` (N m).
        contact_radius: ``L``, the distance of the fingertip frame from the axis (m).
    """

    finger_inertia: float
    object_mass: float
    finger_damping: float
    effort_limit: float
    contact_radius: float


def model_constants(model: pin.Model, data: pin.Data | None = None) -> ModelConstants:
    """Return the gripper's Pinocchio-derived constants (a model with the gripper's joints).

    Args:
        model: The gripper's model.
        data: Its data, to work in (a new one if None).

    Raises:
        ConfigurationError: A zero inertia, mass or contact radius.
    """
    iv_finger = model.joints[model.getJointId(FINGER_JOINT)].idx_v
    iv_slip = model.joints[model.getJointId(SLIP_JOINT)].idx_v
    data = data if data is not None else model.createData()
    mass = pin.crba(model, data, pin.neutral(model))
    tip = model.frames[model.getFrameId(FINGERTIP_FRAME)]
    return ModelConstants(
        finger_inertia=check_positive("finger inertia Je", float(mass[iv_finger, iv_finger])),
        object_mass=check_positive("object mass Mobj", float(mass[iv_slip, iv_slip])),
        finger_damping=float(model.damping[iv_finger]),
        effort_limit=float(model.effortLimit[iv_finger]),
        contact_radius=check_positive(
            "fingertip distance L", float(np.linalg.norm(tip.placement.translation))
        ),
    )


def slip_drive_force(model: pin.Model, data: pin.Data) -> float:
    """``Mobj (alpha g + xddot_g)`` of eq 3-4 (N) under ``model.gravity``.

    The gripper frame is non-inertial: its bodies feel the effective gravity
    ``R^T (g - a_base)`` held in the model's gravity; the force along the slip joint is
    minus Pinocchio's generalised gravity term of that joint.
    """
    torques = pin.computeGeneralizedGravity(model, data, pin.neutral(model))
    return -float(torques[model.joints[model.getJointId(SLIP_JOINT)].idx_v])


class GripperPlant(RigPlant):
    """The gripper of seed 000 grasping one object: the Plant of :func:`interact.run`.

    Args:
        robot: The gripper model (:func:`otoole_gripper`); it supplies ``Je``, ``De``,
            the torque limit, ``L``, ``Mobj`` and the slip axis.
        friction: The object-finger friction under the normal load (:func:`table2_friction`).
        parameters: The 1-D parts of the model.
        sensors: What the controller is told; a sample period must be a whole number of
            physics steps.
        base_acceleration: The gripper's linear acceleration in the world (m/s^2, 3
            values): a constant or a function of time; :meth:`set_base_motion` changes it
            between control periods (e.g. from the arm carrying the gripper).
        base_rotation: The gripper frame's orientation in the world (3x3); identity for
            an upright gripper (``alpha = 1``).

    Raises:
        ConfigurationError: Bad parameters, or a robot without the gripper's joints.
    """

    def __init__(
        self,
        robot: Robot,
        friction: NormalLoadLuGre,
        parameters: GripperParameters | None = None,
        sensors: SlipSensors | None = None,
        base_acceleration: BaseAcceleration = (0.0, 0.0, 0.0),
        base_rotation: ArrayLike | None = None,
    ):
        if not isinstance(friction, NormalLoadLuGre):
            raise ConfigurationError("friction", friction, "must be a NormalLoadLuGre")
        check_rig_model(
            robot, (FINGER_JOINT, SLIP_JOINT), (FINGERTIP_FRAME,), "otoole_gripper.urdf"
        )
        self.robot = robot
        self.friction = friction
        self.parameters = p = parameters if parameters is not None else GripperParameters()
        self.sensors = sensors if sensors is not None else SlipSensors()
        period = self.sensors.period_s
        every = (
            None
            if period is None
            else check_whole_steps("period_s", period, p.physics_step_s, "physics_step_s")
        )
        self._object_centre = body_centre(robot.model, SLIP_JOINT)
        self._slip_axis = prismatic_axis(robot.model, SLIP_JOINT)
        super().__init__(
            robot.model.copy(),
            p.physics_step_s,
            "physics_step_s",
            every,
            "the gripper",
            reference_point=self._object_centre,
            object_joint=SLIP_JOINT,
        )
        model = self._model
        self._data = model.createData()
        finger = model.joints[model.getJointId(FINGER_JOINT)]
        slip = model.joints[model.getJointId(SLIP_JOINT)]
        self._iq_finger, self._iq_slip = finger.idx_q, slip.idx_q
        constants = model_constants(model, self._data)
        self.finger_inertia = constants.finger_inertia
        self.object_mass = constants.object_mass
        self.finger_damping = constants.finger_damping
        self.contact_radius = constants.contact_radius
        limit = p.torque_limit_nm
        self.torque_limit = constants.effort_limit if limit is None else limit
        self._constants = GripperConstants(
            finger_inertia=self.finger_inertia,
            finger_damping=self.finger_damping,
            transmission=p.transmission_m,
            stiffness=p.contact_stiffness_n_per_m,
            contact_radius=self.contact_radius,
            contact_angle=p.contact_angle_rad,
            half_gap=0.5 * p.backlash_rad,
            object_mass=self.object_mass,
            friction=friction.coefficients,
            torque_limit=self.torque_limit,
            output_delay=p.output_delay_s,
            release_time=p.release_time_s,
            palm_gap=math.inf if p.palm_gap_m is None else p.palm_gap_m,
        )
        self._tip_id = model.getFrameId(FINGERTIP_FRAME)
        fingertip = fingertip_geometry(model, model.getJointId(FINGER_JOINT), self._tip_id)
        self._kernel_fingertip = fingertip is not None
        self._truth_layout = layout = _truth_layout(model.nq)
        q_entry = layout.entry("q")
        q_slots = (q_entry.start + self._iq_finger, q_entry.start + self._iq_slip, q_entry.stop)
        self._packed_constants = pack_constants(
            self._constants, _TIME_EPS, _FLANK_EPS, q_slots, fingertip
        )
        # The kernel's buffer: the state (GripperState's fields) and the truth it implies.
        self._buffer = np.zeros(TRUTH_START + layout.size)
        self._x = self._buffer[:TRUTH_START]
        self._truth = self._buffer[TRUTH_START:]
        self._q = self._truth[q_entry.start : q_entry.stop]  # Pinocchio's configuration
        contact = layout.entry("contact_point")
        self._contact_slots = (contact.start, contact.start + 1)
        sensors = self.sensors
        self._exact_sensors = sensors.angle_resolution_rad == sensors.slip_resolution_m == 0.0
        self._readings_layout = sensors.layout
        self._reading_slots = np.array([layout.entry(n).start for n in sensors.layout.names])
        self._pending: deque[tuple[float, float]] = deque()
        self._inputs: dict[int, np.ndarray] = {}  # steps -> the kernel's (2, steps) inputs
        self._constant_drive: float | None = None
        self._object_push = 0.0
        self.set_base_motion(base_acceleration, base_rotation)
        self.reset()

    @property
    def constants(self) -> GripperConstants:
        """The coefficients of :func:`gripper_physics_step` for this gripper."""
        return self._constants

    takes_object_force = True

    def set_object_force(self, force: np.ndarray) -> None:
        """Apply an external force to the object (N, gripper frame): its slip-axis part drives it.

        It adds to eq 3-4's drive force ``Mobj (alpha g + xddot_g)`` (e.g. a surface the
        carried object is pressed on); the jaws carry the rest.
        """
        push = np.asarray(force, dtype=float).tolist()
        self._object_push = sum(f * a for f, a in zip(push, self._slip_axis.tolist(), strict=True))
        self._drive_changed()

    def _base_motion_changed(self) -> None:
        """Recompute the slip's drive force: the object's share of the effective gravity.

        Eq 4's ``alpha g + xddot_g``, with the rotation terms of a turning base; computed
        once for a constant motion, at every physics step for a function of time.
        """
        self._constant_drive = (
            slip_drive_force(self._model, self._data) if self._gravity.is_constant else None
        )
        self._drive_changed()

    def _drive_changed(self) -> None:
        """Forget the kernel's inputs: they hold the drive force of a constant base motion."""
        self._inputs = {}

    @property
    def state(self) -> GripperState:
        """The true state now (a copy: changing it changes nothing)."""
        return GripperState(*self._x.tolist())

    def configuration(self) -> np.ndarray:
        """Return the Pinocchio configuration ``[theta, x]`` now (rad, m)."""
        s = self.state
        q = np.zeros(self._model.nq)
        q[self._iq_finger], q[self._iq_slip] = s.finger_angle, s.slip
        return q

    def held_object(self) -> HeldObject:
        """Return the object: its mass, its centre moved by the slip, the slip axis, its grip."""
        s = self.state
        return HeldObject(
            mass=self.object_mass,
            centre=self._object_centre + s.slip * self._slip_axis,
            axis=self._slip_axis.copy(),
            slip_acceleration=float(s.slip_acceleration),
            held=bool(abs(s.slip) < self.parameters.grip_length_m),
        )

    # ------------------------------------------------------------- Plant protocol

    def truth(self) -> SignalRecord:
        """Return the true signals for logs and metrics (never shown to a controller).

        ``q`` is the Pinocchio configuration ``[theta, x]`` (for replays); forces in N,
        angles in rad, ``contact_point``/``contact_force`` in the gripper's x-z plane
        (the force of the finger on the object: normal along +x, friction along z).
        One :class:`~interact.signals.SignalRecord` (names as :func:`_truth_layout`).
        """
        # The kernel's (gripper_kernel.gripper_truth), the contact point too if it can.
        if self._kernel_fingertip:
            return SignalRecord(self._truth_layout, self._truth.copy())
        pin.forwardKinematics(self._model, self._data, self._q)
        tip_x, _, tip_z = pin.updateFramePlacement(
            self._model, self._data, self._tip_id
        ).translation.tolist()
        values = self._truth.copy()
        x_slot, z_slot = self._contact_slots
        values[x_slot], values[z_slot] = tip_x, tip_z
        return SignalRecord(self._truth_layout, values)

    # ------------------------------------------------------------------ the rig

    def _reset_state(self) -> None:
        """Go back to the held grasp at ``initial_contact_force_n``, nothing commanded."""
        p = self.parameters
        finger = p.contact_angle_rad + p.initial_contact_force_n / (
            p.contact_stiffness_n_per_m * self.contact_radius
        )
        self._pending.clear()
        state = GripperState(
            drive_angle=finger + 0.5 * p.backlash_rad,
            drive_rate=0.0,
            finger_angle=finger,
            finger_rate=0.0,
            drive_force=self._drive_force(0.0),
        )
        self._x[:] = [getattr(state, name) for name in STATE_FIELDS]
        gripper_truth(self._packed_constants, self._buffer)

    def _hold_torque(self, torque: float) -> None:
        """Queue ``torque`` (N m): it acts ``output_delay_s`` from now, saturated."""
        self._pending.append((self._time + self._constants.output_delay, torque))

    def _drive_force(self, t: float) -> float:
        if self._constant_drive is not None:
            return self._constant_drive + self._object_push
        self._gravity.refresh(t)
        return slip_drive_force(self._model, self._data) + self._object_push

    def _physics_step(self, t: float, h: float) -> None:
        """One step of the float path (:func:`gripper_physics_step`): the kernel's reference.

        :meth:`_physics_steps` (the kernel) takes every step of :meth:`advance`; this one
        is what ``tests/test_gripper_kernel.py`` compares it with.
        """
        s = self.state
        s.drive_force = self._drive_force(t)
        gripper_physics_step(FLOAT_MATH, self._constants, s, self._pending, t, h)
        self._x[:] = [getattr(s, name) for name in STATE_FIELDS]
        gripper_truth(self._packed_constants, self._buffer)

    def _physics_steps(self, steps: int) -> None:
        """Take ``steps`` physics steps in one compiled call (:mod:`~interact.sim.gripper_kernel`).

        The delayed commands due at each step's start and the drive force of each step
        (one value for a constant base motion) are worked out here, the steps there.
        """
        first, h = self._step_index, self._h
        inputs = self._inputs.get(steps)
        if inputs is None:
            inputs = self._inputs[steps] = np.empty((2, steps))
            if self._constant_drive is not None:
                inputs[1] = self._constant_drive + self._object_push
        pending = self._pending
        for i in range(steps):
            # Table 2's output delay: the newest command due by the step's start acts.
            due = math.nan
            t = (first + i) * h
            while pending and pending[0][0] <= t + _TIME_EPS:
                due = pending.popleft()[1]
            inputs[0, i] = due
        if self._constant_drive is None:
            inputs[1] = [self._drive_force((first + i) * h) for i in range(steps)]
        gripper_steps(self._packed_constants, self._buffer, inputs, first, h)
        self._step_index = first + steps
        self._time = self._step_index * h

    def _read_sensors(self) -> Mapping[str, np.ndarray]:
        """One sample: an :class:`~interact.signals.ArrayRecord`, or arrays by name if corrupted.

        A fault injector may drop a signal, so its samples stay a dict.
        """
        sensors = self.sensors
        if sensors.corrupt is None:
            if self._exact_sensors:  # the truth's signals as they are, in the layout's order
                return ArrayRecord(self._readings_layout, self._truth[self._reading_slots])
            finger_angle, finger_rate, slip, slip_rate = self._truth[:4].tolist()
            values = sensors.sample(finger_angle, slip, finger_rate, slip_rate)
            return ArrayRecord(self._readings_layout, np.array(values))
        finger_angle, finger_rate, slip, slip_rate = self._truth[:4].tolist()
        truth = {
            "finger_angle": finger_angle,
            "finger_rate": finger_rate,
            "slip": slip,
            "slip_rate": slip_rate,
        }
        readings = sensors.read(self._time, truth)
        return {name: np.array(value) for name, value in readings.items()}


def _truth_layout(nq: int) -> SignalLayout:
    """Return the names and shapes of :meth:`GripperPlant.truth` (``q``: ``nq`` values)."""
    return SignalLayout(
        [
            ("finger_angle", ()),
            ("finger_rate", ()),
            ("slip", ()),
            ("slip_rate", ()),
            ("normal_force", ()),
            ("q", nq),
            ("drive_angle", ()),
            ("slip_acceleration", ()),
            ("bristle_deflection", ()),
            ("friction_force", ()),
            ("slip_drive_force", ()),
            ("applied_torque", ()),
            ("saturated", ()),
            ("contact_point", 2),
            ("contact_force", 2),
        ]
    )
