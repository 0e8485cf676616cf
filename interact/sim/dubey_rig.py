"""The grasp test rig of Dubey, Crowder & Chappell 1999 (seed 001, Fig. 3): finger, object, sensors.

A DC-motor-driven finger presses the object against a rigid support that carries the
photoelastic sensor (PES); the object hangs between the two by friction. The finger's
inertia, gearhead friction and torque limit, the frames and the gravity load come from
``urdf/dubey_finger.urdf`` through Pinocchio, under the effective gravity of the rig's
moving base (rotation terms at the object's first centre, :mod:`interact.sim.base_motion`).
Rig frame: x from the finger to the support (the contact normal), z up; ``theta`` grows
as the finger closes, the slip ``s`` is the object's displacement along -z, a positive
torque closes. Per physics step (semi-implicit Euler at ``physics_step_s``; compiled in
:mod:`interact.sim.dubey_kernel`, equal to :meth:`DubeyRig._physics_step` to the bit):

* finger: ``J thetaddot = tau_a - F_drive - b thetadot``, ``tau_a = tau - tau_spring(theta) +
  J_tip^T f_pad - g_theta``, ``tau`` saturated, ``tau_spring = preload + k theta``, ``F_drive``
  the gearhead's :class:`~interact.friction.Karnopp` stick-slip friction;
* pad (foam over the FSR), Hunt-Crossley: ``N_f = max(k_pad delta (1 + alpha deltadot), 0)``;
* support, quasi-static: ``N_s = max(N_f + P_n + m g_x, 0)``;
* slip: ``m sddot = f_gravity - H + P_t - F_pad - F_support``, each face a
  :class:`~interact.friction.NormalLoadLuGre` under its own load: the object holds while
  ``m g <= mu_s (N_f + N_s)`` (sec 5's ``m g / mu``); the hand's push ``H`` fades from the
  weight to 0 over ``release_duration_s`` from ``release_time_s``; past
  ``grip_length_m`` of slip the object has fallen out.

Sensors (:class:`RigSensors`, sec 2-3): the PES at every physics step, the support's load
plus the slip signal ``A sin(phi)``, ``A = a N_s (1 - exp(-|v| / v_a))``, ``phi' = 2 pi
min(f_0 + |v| / lambda, f_max)``, through ``R tanh(x / R)`` (``R = 1.7 N``), noise and
quantisation; the FSR, ``(1 - c) LP(N_f, tau_fast) + c LP(N_f, tau_creep)`` plus noise,
clipped. Observation: ``"fsr_force"`` (N), ``"pes_samples"`` (N, the last ``pes_window``
samples, oldest first), ``"pes_sample_count"``. Command: the motor torque ``[tau]`` (N m);
:meth:`DubeyRig.held_object` for a carrier. The model in full: docs/design/dubey-rig.md.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from interact.errors import ConfigurationError, check_count, check_nonnegative, check_positive
from interact.friction import FLOAT_MATH, Karnopp, NormalLoadLuGre, normal_load_lugre_step
from interact.robot import Robot, load_robot
from interact.sim.base_motion import BaseAcceleration
from interact.sim.dubey_kernel import STATE_FIELDS, dubey_steps, pack_constants, rig_geometry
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
    "SENSOR_FRAME",
    "SLIP_JOINT",
    "DubeyRig",
    "GraspedObject",
    "Perturbation",
    "RigParameters",
    "RigSensors",
    "brass_bar",
    "face_friction",
    "steel_bar",
]

FINGER_JOINT = "finger_joint"
SLIP_JOINT = "slip_joint"
FINGERTIP_FRAME = "fingertip"
SENSOR_FRAME = "sensor"
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def face_friction(mu_c: float, mu_s: float) -> NormalLoadLuGre:
    """LuGre friction of one face of the grasp (pad or support) under its normal load.

    ``sigma0 = 1e4 N/m`` (a 10 um presliding deflection at 0.1 N of shear, our choice for
    a foam-covered pad and a polished sensor face), ``sigma1 = 20 N s/m`` (about half the
    critical damping of a 63 g object on two such faces), ``sigma2 = 0.05 N s/m`` and
    ``vs = 1 mm/s`` (the Stribeck velocity of Canudas de Wit et al. 1995): our choices.

    Args:
        mu_c: Coulomb (kinetic) coefficient of the face.
        mu_s: Static coefficient of the face, >= ``mu_c``.
    """
    return NormalLoadLuGre(sigma0=1e4, sigma1=20.0, sigma2=0.05, mu_c=mu_c, mu_s=mu_s, vs=1e-3)


@dataclass(frozen=True)
class GraspedObject:
    """The object between the finger and the sensor.

    Attributes:
        name: For logs.
        mass_kg: ``m`` (kg), > 0; it replaces the URDF object's mass.
        thickness_m: Its size along the contact normal (m), > 0: the pad meets it where
            the sensor face minus this thickness is.
        pad_friction: Friction of the object on the finger's pad.
        support_friction: Friction of the object on the sensor's face.
    """

    name: str
    mass_kg: float
    thickness_m: float
    pad_friction: NormalLoadLuGre
    support_friction: NormalLoadLuGre

    def __post_init__(self) -> None:
        check_positive("mass_kg", self.mass_kg)
        check_positive("thickness_m", self.thickness_m)
        for name in ("pad_friction", "support_friction"):
            if not isinstance(getattr(self, name), NormalLoadLuGre):
                raise ConfigurationError(name, getattr(self, name), "must be a NormalLoadLuGre")

    @property
    def mu_static(self) -> float:
        """Both faces' static coefficients together: the object holds if ``m g <= mu N``."""
        return self.pad_friction.mu_s + self.support_friction.mu_s

    @property
    def mu_kinetic(self) -> float:
        """Both faces' kinetic coefficients together: a slip stops only above ``m g / mu``."""
        return self.pad_friction.mu_c + self.support_friction.mu_c


def steel_bar(static_to_kinetic: float = 1.05) -> GraspedObject:
    """Return the 0.063 kg stainless steel object of Fig. 9 (a 50 x 25 x 6.4 mm bar).

    The kinetic coefficients of the two faces add up to the paper's ``mu = 0.52`` (sec 5,
    from the 1.2 N at which the fuzzy loop arrested a slip: an arresting, kinetic,
    coefficient); we split it equally (0.26 each). The static coefficients are
    ``static_to_kinetic`` times larger: 5 % by default, because in Fig. 12 the force that
    had arrested a slip was already the least that held (the relaxation could not lower
    it by a step).
    """
    return _bar("steel 0.063 kg", 0.063, 0.0064, static_to_kinetic)


def brass_bar(static_to_kinetic: float = 1.05) -> GraspedObject:
    """Return the 0.075 kg brass object of Figs. 10 and 12 (a 50 x 25 x 7.0 mm bar).

    Friction as :func:`steel_bar`: the paper takes the same coefficient for it (sec 5).
    """
    return _bar("brass 0.075 kg", 0.075, 0.0070, static_to_kinetic)


def _bar(name: str, mass: float, thickness: float, ratio: float) -> GraspedObject:
    if not (ratio >= 1.0 and math.isfinite(ratio)):
        raise ConfigurationError("static_to_kinetic", ratio, "must be finite and >= 1")
    face = face_friction(0.26, 0.26 * ratio)
    return GraspedObject(name, mass, thickness, face, face)


@dataclass(frozen=True)
class Perturbation:
    """An external pull on the grasped object: a plateau with raised-cosine edges.

    Sec 5: the object is perturbed "by applying an external force to pull the object from
    the grip".

    Attributes:
        start_s: When the pull begins (s).
        duration_s: From start to end (s), > 0, including both edges.
        tangential_n: Pull along the slip direction (N, positive downwards).
        normal_n: Push towards the support (N); it loads the sensor, not the pad.
        ramp_s: Length of each raised-cosine edge (s), at most half the duration.
    """

    start_s: float
    duration_s: float
    tangential_n: float
    normal_n: float = 0.0
    ramp_s: float = 0.1

    def __post_init__(self) -> None:
        check_nonnegative("start_s", self.start_s)
        check_positive("duration_s", self.duration_s)
        for name in ("tangential_n", "normal_n"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigurationError(name, getattr(self, name), "must be finite")
        check_positive("ramp_s", self.ramp_s)
        if self.ramp_s > 0.5 * self.duration_s:
            raise ConfigurationError("ramp_s", self.ramp_s, "must be at most half of duration_s")

    def profile(self, t: float) -> float:
        """Return the pull's share of its full size at time ``t`` (s), in [0, 1]."""
        u = t - self.start_s
        if u <= 0.0 or u >= self.duration_s:
            return 0.0
        edge = min(u, self.duration_s - u)
        if edge >= self.ramp_s:
            return 1.0
        return 0.5 * (1.0 - math.cos(math.pi * edge / self.ramp_s))


@dataclass(frozen=True)
class RigParameters:
    """The rig's lumped parameters that are not in the URDF.

    Attributes:
        pad_stiffness_n_per_m: ``k_pad`` of the foam pad over the FSR (3000 N/m: 0.5 mm
            at 1.5 N; our choice).
        pad_damping_s_per_m: Hunt-Crossley ``alpha`` (3 s/m: 4.5 N s/m of damping at
            0.5 mm of penetration; our choice).
        spring_preload_nm: Return-spring torque at ``theta = 0`` (N m): 0.064, which with
            the gearhead's 0.005 N m gives the 0.069 N m offset of the paper's steady
            torque-force pairs (see the URDF).
        spring_stiffness_nm_per_rad: Return-spring rate (N m/rad): 0.003, a soft,
            nearly constant-torque spring (our choice).
        drive_static_ratio: The gearhead's break-away torque over its Coulomb torque
            (1.3, our choice: a gear train starts harder than it runs).
        drive_stick_rad_per_s: Half-width of the gearhead's stick band (rad/s; 1e-3).
        open_angle_rad: Finger angle at the start, at rest (-0.25 rad: the pad 14 mm
            from the bars, 21 mm from the bare sensor; our choice).
        release_time_s: When the hand starts to let the object go (s).
        release_duration_s: How long the hand takes to let go (s; 0.5, our choice).
        grip_length_m: Slip after which the object has fallen out of the grip (m; 0.02,
            our choice for a 50 mm bar on a 30 mm tall sensor).
        torque_limit_nm: Motor saturation (N m); None takes the URDF's effort limit.
        physics_step_s: Integration step (s), also the PES sample period (0.5 ms: a
            2 kHz acquisition; the paper's card ran at 100 kHz). The rig advances in
            whole steps: a control period must be a multiple of it.
    """

    pad_stiffness_n_per_m: float = 3000.0
    pad_damping_s_per_m: float = 3.0
    spring_preload_nm: float = 0.064
    spring_stiffness_nm_per_rad: float = 0.003
    drive_static_ratio: float = 1.3
    drive_stick_rad_per_s: float = 1e-3
    open_angle_rad: float = -0.25
    release_time_s: float = 0.0
    release_duration_s: float = 0.5
    grip_length_m: float = 0.02
    torque_limit_nm: float | None = None
    physics_step_s: float = 5e-4

    def __post_init__(self) -> None:
        check_positive("pad_stiffness_n_per_m", self.pad_stiffness_n_per_m)
        check_nonnegative("pad_damping_s_per_m", self.pad_damping_s_per_m)
        check_nonnegative("spring_preload_nm", self.spring_preload_nm)
        check_nonnegative("spring_stiffness_nm_per_rad", self.spring_stiffness_nm_per_rad)
        if not (self.drive_static_ratio >= 1.0 and math.isfinite(self.drive_static_ratio)):
            raise ConfigurationError(
                "drive_static_ratio", self.drive_static_ratio, "must be finite and >= 1"
            )
        check_positive("drive_stick_rad_per_s", self.drive_stick_rad_per_s)
        if not math.isfinite(self.open_angle_rad):
            raise ConfigurationError("open_angle_rad", self.open_angle_rad, "must be finite")
        check_nonnegative("release_time_s", self.release_time_s)
        check_nonnegative("release_duration_s", self.release_duration_s)
        check_positive("grip_length_m", self.grip_length_m)
        if self.torque_limit_nm is not None:
            check_positive("torque_limit_nm", self.torque_limit_nm)
        check_positive("physics_step_s", self.physics_step_s)


@dataclass(frozen=True)
class RigSensors:
    """The photoelastic sensor and the FSR (sec 2-3; the slip-signal model of the module).

    Attributes:
        pes_range_n: The PES's narrow force range ``R`` (sec 2: 1.7 N): its response is
            ``R tanh(x / R)``, readings are quantised over ``[0, R]``.
        pes_bits: Quantisation of the acquisition over that range (12 bits).
        pes_noise_n: Standard deviation of the PES noise (N; 0.4 mN, our choice).
        slip_gain: ``a``: the slip signal's amplitude per newton of normal load at a fast
            slip (0.2, our choice).
        slip_rate_scale_m_per_s: ``v_a``, the slip rate at which the amplitude reaches
            63 % of ``a N_s`` (10 mm/s, our choice); with the defaults a slip of 0.1 mm/s
            under 1.2 N gives 2.4 mN, the paper's sensitivity threshold (sec 2).
        onset_frequency_hz: ``f_0``, the contact layer's stick-slip frequency as a
            slip starts (200 Hz, our choice).
        texture_period_m: ``lambda``, the asperity spacing that raises the frequency
            with the slip rate (5 um: +120 Hz at 0.6 mm/s; our choice).
        max_frequency_hz: Bandwidth of the support and sensor (800 Hz, below the 1 kHz
            Nyquist rate of the default acquisition; our choice).
        pes_window: PES samples in each observation (200: 0.1 s at 2 kHz).
        fsr_fast_s: Time constant of the FSR's fast response (s; 0.03, our choice).
        fsr_creep_s: Time constant of its creep (s; 0.8, steady after about 2.5 s).
        fsr_creep_fraction: Share of a step that arrives by creep (0.1, our choice).
        fsr_noise_n: Standard deviation of the FSR noise (N; 5 mN, our choice).
        fsr_range_n: FSR readings clip to ``[0, fsr_range_n]`` (5 N).
        corrupt: Optional fault injector ``(t, readings) -> readings`` applied to each
            observation's ``{"fsr_force": float, "pes_samples": array}`` (NaN, spikes,
            dropouts), for robustness tests.
    """

    pes_range_n: float = 1.7
    pes_bits: int = 12
    pes_noise_n: float = 4e-4
    slip_gain: float = 0.2
    slip_rate_scale_m_per_s: float = 0.01
    onset_frequency_hz: float = 200.0
    texture_period_m: float = 5e-6
    max_frequency_hz: float = 800.0
    pes_window: int = 200
    fsr_fast_s: float = 0.03
    fsr_creep_s: float = 0.8
    fsr_creep_fraction: float = 0.1
    fsr_noise_n: float = 5e-3
    fsr_range_n: float = 5.0
    corrupt: Callable[[float, dict[str, Any]], Mapping[str, Any]] | None = None

    def __post_init__(self) -> None:
        check_positive("pes_range_n", self.pes_range_n)
        if not (isinstance(self.pes_bits, int) and 1 <= self.pes_bits <= 32):
            raise ConfigurationError("pes_bits", self.pes_bits, "must be an integer in [1, 32]")
        check_nonnegative("pes_noise_n", self.pes_noise_n)
        check_nonnegative("slip_gain", self.slip_gain)
        check_positive("slip_rate_scale_m_per_s", self.slip_rate_scale_m_per_s)
        check_nonnegative("onset_frequency_hz", self.onset_frequency_hz)
        check_positive("texture_period_m", self.texture_period_m)
        check_positive("max_frequency_hz", self.max_frequency_hz)
        check_count("pes_window", self.pes_window)
        check_positive("fsr_fast_s", self.fsr_fast_s)
        check_positive("fsr_creep_s", self.fsr_creep_s)
        if not 0.0 <= self.fsr_creep_fraction <= 1.0:
            raise ConfigurationError(
                "fsr_creep_fraction", self.fsr_creep_fraction, "must be in [0, 1]"
            )
        check_nonnegative("fsr_noise_n", self.fsr_noise_n)
        check_positive("fsr_range_n", self.fsr_range_n)

    def slip_amplitude(self, slip_rate: float, normal_force: float) -> float:
        """Return the AC part's amplitude ``A = a N_s (1 - exp(-|v| / v_a))`` (N)."""
        return (
            self.slip_gain
            * max(normal_force, 0.0)
            * -math.expm1(-abs(slip_rate) / self.slip_rate_scale_m_per_s)
        )

    def slip_frequency(self, slip_rate: float) -> float:
        """Return the AC part's frequency ``f = min(f_0 + |v| / lambda, f_max)`` (Hz)."""
        frequency = self.onset_frequency_hz + abs(slip_rate) / self.texture_period_m
        return min(frequency, self.max_frequency_hz)


@dataclass
class _State:
    """The rig's true state and the forces of the last step (SI units).

    ``kernel_buffer`` is the compiled steps' buffer (:data:`STATE_FIELDS`, then the PES
    samples, :mod:`~interact.sim.dubey_kernel`); the samples live there for both paths.
    """

    finger_angle: float
    finger_rate: float = 0.0
    slip: float = 0.0
    slip_rate: float = 0.0
    slip_acceleration: float = 0.0
    pad_bristle: float = 0.0
    support_bristle: float = 0.0
    pad_force: float = 0.0
    support_force: float = 0.0
    pad_friction: float = 0.0
    support_friction: float = 0.0
    drive_friction: float = 0.0
    gravity_load: float = 0.0
    hand: float = 0.0
    pull_tangential: float = 0.0
    pull_normal: float = 0.0
    slip_amplitude: float = 0.0
    phase: float = 0.0
    fsr_fast: float = 0.0
    fsr_creep: float = 0.0
    dropped: bool = False
    pes_count: int = 0
    kernel_buffer: np.ndarray = field(default_factory=lambda: np.zeros(len(STATE_FIELDS) + 1))

    @property
    def pes_buffer(self) -> np.ndarray:
        """The last ``pes_window`` PES samples, a ring (a view of the kernel's buffer)."""
        return self.kernel_buffer[len(STATE_FIELDS) :]


class DubeyRig(RigPlant):
    """The rig of Fig. 3 with or without an object: the Plant of :func:`interact.run`.

    Args:
        robot: The rig model (``load_robot("dubey_finger")``); it supplies the finger
            inertia, gearhead friction, torque limit, fingertip and sensor frames and the
            slip axis. The plant works on its own copy.
        grasped: The object (:func:`steel_bar`, :func:`brass_bar`), or None for the
            no-object test of Fig. 8 (the finger presses on the sensor itself).
        parameters: The lumped parameters.
        sensors: PES and FSR.
        perturbations: Pulls on the object (ignored without an object).
        base_acceleration: The rig's linear acceleration in the world (m/s^2, 3 values):
            a constant or a function of time; :meth:`set_base_motion` changes it (and
            sets the base's angular rates) between control periods (the arm carrying
            the rig on its end effector).
        base_rotation: The rig frame's orientation in the world (3x3); identity upright.
        rng: Random generator for the sensor noise (seeded by the caller).

    Raises:
        ConfigurationError: Bad parameters, or a robot without the rig's joints/frames.
    """

    def __init__(
        self,
        robot: Robot | None = None,
        grasped: GraspedObject | None = None,
        parameters: RigParameters | None = None,
        sensors: RigSensors | None = None,
        perturbations: Sequence[Perturbation] = (),
        base_acceleration: BaseAcceleration = (0.0, 0.0, 0.0),
        base_rotation: ArrayLike | None = None,
        rng: np.random.Generator | None = None,
    ):
        robot = robot if robot is not None else load_robot("dubey_finger")
        check_rig_model(
            robot, (FINGER_JOINT, SLIP_JOINT), (FINGERTIP_FRAME, SENSOR_FRAME), "dubey_finger.urdf"
        )
        if grasped is not None and not isinstance(grasped, GraspedObject):
            raise ConfigurationError("grasped", grasped, "must be a GraspedObject or None")
        for item in perturbations:
            if not isinstance(item, Perturbation):
                raise ConfigurationError("perturbations", item, "must be Perturbation objects")
        self.robot = robot
        self.grasped = grasped
        self.parameters = parameters if parameters is not None else RigParameters()
        self.sensors = sensors if sensors is not None else RigSensors()
        self.perturbations = tuple(perturbations)
        self._rng = rng if rng is not None else np.random.default_rng(0)
        model = robot.model.copy()
        finger = model.joints[model.getJointId(FINGER_JOINT)]
        slip = model.joints[model.getJointId(SLIP_JOINT)]
        self._iq_f, self._iv_f = finger.idx_q, finger.idx_v
        self._iq_s, self._iv_s = slip.idx_q, slip.idx_v
        if grasped is not None:
            index = model.getJointId(SLIP_JOINT)
            inertia = model.inertias[index]
            scale = grasped.mass_kg / inertia.mass
            model.inertias[index] = pin.Inertia(
                grasped.mass_kg, inertia.lever, inertia.inertia * scale
            )
        p = self.parameters
        self._object_centre = body_centre(model, SLIP_JOINT)
        self._slip_axis = prismatic_axis(model, SLIP_JOINT)
        super().__init__(
            model,
            p.physics_step_s,
            "physics_step_s",
            None,
            "the rig",
            reference_point=self._object_centre,
            object_joint=SLIP_JOINT,
        )
        self._data = self._model.createData()
        mass = pin.crba(self._model, self._data, pin.neutral(self._model))
        self.finger_inertia = check_positive("finger inertia", float(mass[self._iv_f, self._iv_f]))
        self.object_mass = float(mass[self._iv_s, self._iv_s])
        limit = p.torque_limit_nm
        self.torque_limit = float(self._model.effortLimit[self._iv_f]) if limit is None else limit
        coulomb = float(self._model.friction[self._iv_f])
        self.drive_friction = Karnopp(
            fc=coulomb, fb=coulomb * p.drive_static_ratio, v_min=p.drive_stick_rad_per_s
        )
        self.drive_damping = float(self._model.damping[self._iv_f])
        self._tip_id = self._model.getFrameId(FINGERTIP_FRAME)
        sensor_id = self._model.getFrameId(SENSOR_FRAME)
        pin.framesForwardKinematics(self._model, self._data, pin.neutral(self._model))
        self.sensor_face_x = float(self._data.oMf[sensor_id].translation[0])
        self._lower = float(self._model.lowerPositionLimit[self._iq_f])
        self._upper = float(self._model.upperPositionLimit[self._iq_f])
        self._quantum = self.sensors.pes_range_n / 2**self.sensors.pes_bits
        self._q = np.zeros(self._model.nq)
        geometry = rig_geometry(self._model, finger.id, slip.id, self._tip_id)
        self._packed_constants = (
            None
            if geometry is None
            else pack_constants(self, (self._lower, self._upper), self._quantum, geometry)
        )
        self._inputs: dict[int, np.ndarray] = {}
        self.set_base_motion(base_acceleration, base_rotation)
        self.reset()

    @property
    def face_x(self) -> float:
        """Where the pad meets its counter-face along x (m): the object's, or the sensor's."""
        if self.grasped is None or self._state.dropped:
            return self.sensor_face_x
        return self.sensor_face_x - self.grasped.thickness_m

    def configuration(self) -> np.ndarray:
        """Return the Pinocchio configuration ``[theta, s]`` now (rad, m)."""
        q = np.zeros(self._model.nq)
        q[self._iq_f], q[self._iq_s] = self._state.finger_angle, self._state.slip
        return q

    def held_object(self) -> HeldObject:
        """Return the object: its mass, centre (moved by the slip), slip axis and grip.

        ``centre`` is the centre of ``slip_joint``'s body moved by ``s`` along the slip
        axis (-z: the slip is positive downwards); ``slip_acceleration`` is ``sddot`` of
        the last physics step (0 while the hand holds the object still or once it has
        fallen); ``held`` is False once the slip has exceeded ``grip_length_m`` (the
        object has fallen out), and always without an object.
        """
        s = self._state
        return HeldObject(
            mass=self.object_mass,
            centre=self._object_centre + s.slip * self._slip_axis,
            axis=self._slip_axis.copy(),
            slip_acceleration=float(s.slip_acceleration),
            held=self.grasped is not None and not s.dropped,
        )

    # ------------------------------------------------------------- Plant protocol

    def truth(self) -> dict[str, float | np.ndarray]:
        """Return the true signals for logs and metrics (never shown to a controller).

        Forces in N, the torque in N m; ``q`` is the Pinocchio configuration
        ``[theta, s]`` (for replays); ``contact_point`` (m) and ``contact_force`` (N, the
        pad's push and drag on the object) are in the rig's x-z plane; ``holding_capacity``
        is the static friction the
        two faces could give, ``mu_s,pad N_f + mu_s,support N_s`` (N), against the
        ``gravity_load`` ``m g`` (N) and the pull.
        """
        s = self._state
        q = np.zeros(self._model.nq)
        q[self._iq_f], q[self._iq_s] = s.finger_angle, s.slip
        present = self.grasped is not None and not s.dropped
        capacity = 0.0
        if present and self.grasped is not None:
            capacity = (
                self.grasped.pad_friction.mu_s * s.pad_force
                + self.grasped.support_friction.mu_s * s.support_force
            )
        pin.framesForwardKinematics(self._model, self._data, q)
        tip = self._data.oMf[self._tip_id].translation
        return {
            "q": q,
            "contact_point": np.array([tip[0], tip[2]]),
            "contact_force": np.array([s.pad_force, s.pad_friction]),
            "finger_angle": s.finger_angle,
            "finger_rate": s.finger_rate,
            "slip": s.slip,
            "slip_rate": s.slip_rate,
            "finger_force": s.pad_force,
            "support_force": s.support_force,
            "pad_friction": s.pad_friction,
            "support_friction": s.support_friction,
            "drive_friction": s.drive_friction,
            "gravity_load": s.gravity_load,
            "hand_support": s.hand,
            "holding_capacity": capacity,
            "pull_tangential": s.pull_tangential,
            "pull_normal": s.pull_normal,
            "slip_amplitude": s.slip_amplitude,
            "fsr_reading": self._fsr_reading,
            "applied_torque": self._torque,
            "saturated": float(abs(self._torque) >= self.torque_limit),
            "object_present": float(present),
            "dropped": float(s.dropped),
        }

    # ------------------------------------------------------------------ the rig

    def _reset_state(self) -> None:
        """Finger open at rest, object held by the hand, sensors relaxed."""
        self._state = _State(
            finger_angle=self.parameters.open_angle_rad,
            kernel_buffer=np.zeros(len(STATE_FIELDS) + self.sensors.pes_window),
        )
        self._fsr_reading = 0.0

    def _read_sensors(self) -> dict[str, np.ndarray]:
        """Read the FSR (with its noise) and take the last PES samples, oldest first."""
        s, sensors = self._state, self.sensors
        fsr = (
            1.0 - sensors.fsr_creep_fraction
        ) * s.fsr_fast + sensors.fsr_creep_fraction * s.fsr_creep
        fsr += sensors.fsr_noise_n * float(self._rng.standard_normal())
        self._fsr_reading = min(max(fsr, 0.0), sensors.fsr_range_n)
        k = s.pes_count % sensors.pes_window
        samples = np.concatenate([s.pes_buffer[k:], s.pes_buffer[:k]])
        readings: dict[str, Any] = {"fsr_force": self._fsr_reading, "pes_samples": samples}
        if sensors.corrupt is not None:
            readings = dict(sensors.corrupt(self._time, readings))
        return {
            "fsr_force": np.array(float(readings["fsr_force"])),
            "pes_samples": np.array(readings["pes_samples"], dtype=float),
            "pes_sample_count": np.array(float(s.pes_count)),
        }

    def _pull(self, t: float) -> tuple[float, float]:
        tangential = normal = 0.0
        for item in self.perturbations:
            share = item.profile(t)
            tangential += share * item.tangential_n
            normal += share * item.normal_n
        return tangential, normal

    def _hand_share(self, t: float) -> float:
        """Share of the object's weight the letting-go hand still carries at ``t`` (s)."""
        p = self.parameters
        if p.release_duration_s <= 0.0:
            return 0.0
        u = (t - p.release_time_s) / p.release_duration_s
        return 0.0 if u >= 1.0 else 0.5 * (1.0 + math.cos(math.pi * max(u, 0.0)))

    def _physics_step(self, t: float, h: float) -> None:
        """One physics step of ``h`` s from ``t`` on Python floats, through Pinocchio.

        The reference of the compiled steps (:meth:`_physics_steps`, which take every
        step of :meth:`advance` for the shipped model); ``tests/test_dubey_kernel.py``
        compares the two.
        """
        s, p = self._state, self.parameters
        noise = self.sensors.pes_noise_n * float(self._rng.standard_normal())
        self._gravity.refresh(t)
        model, data = self._model, self._data
        q = self._q
        q[self._iq_f], q[self._iq_s] = s.finger_angle, s.slip
        jacobian = pin.computeFrameJacobian(model, data, q, self._tip_id, _LWA)[:, self._iv_f]
        tip_x = float(data.oMf[self._tip_id].translation[0])
        gravity = pin.computeGeneralizedGravity(model, data, q)
        tip_rate_x = float(jacobian[0]) * s.finger_rate
        tip_rate_z = float(jacobian[2]) * s.finger_rate
        # Pad contact: Hunt-Crossley foam, unilateral.
        penetration = tip_x - self.face_x
        pad = 0.0
        if penetration > 0.0:
            spring = p.pad_stiffness_n_per_m * penetration
            pad = max(spring * (1.0 + p.pad_damping_s_per_m * tip_rate_x), 0.0)
        present = self.grasped is not None and not s.dropped
        s.pull_tangential, s.pull_normal = self._pull(t) if present else (0.0, 0.0)
        s.gravity_load = -float(gravity[self._iv_s]) if present else 0.0
        pad_friction = 0.0
        if present and self.grasped is not None:
            mass_normal = self.object_mass * float(self._gravity.effective[0])
            support = max(pad + s.pull_normal + mass_normal, 0.0)
            slip_speed = s.slip_rate
            if t >= p.release_time_s:
                s.pad_bristle, pad_friction = normal_load_lugre_step(
                    FLOAT_MATH,
                    s.pad_bristle,
                    slip_speed + tip_rate_z,
                    h,
                    pad,
                    *self.grasped.pad_friction.coefficients,
                )
                s.support_bristle, support_friction = normal_load_lugre_step(
                    FLOAT_MATH,
                    s.support_bristle,
                    slip_speed,
                    h,
                    support,
                    *self.grasped.support_friction.coefficients,
                )
                s.hand = s.gravity_load * self._hand_share(t)
                acceleration = (
                    s.gravity_load - s.hand + s.pull_tangential - pad_friction - support_friction
                ) / self.object_mass
                s.slip_rate += h * acceleration
                s.slip += h * s.slip_rate
                s.slip_acceleration = acceleration
                if s.slip > p.grip_length_m:
                    s.dropped = True
            else:
                s.hand = s.gravity_load + s.pull_tangential
                support_friction = 0.0
                s.slip_acceleration = 0.0
            s.pad_friction, s.support_friction = pad_friction, support_friction
        else:
            support = pad
            s.pad_friction = s.support_friction = 0.0
            s.slip_acceleration = 0.0
        s.pad_force, s.support_force = pad, support
        # Finger: motor, return spring, gearhead friction, the pad's push and drag.
        spring = p.spring_preload_nm + p.spring_stiffness_nm_per_rad * s.finger_angle
        contact = -float(jacobian[0]) * pad - float(jacobian[2]) * pad_friction
        applied = self._torque - spring + contact - float(gravity[self._iv_f])
        _, s.drive_friction = self.drive_friction.step_values((), s.finger_rate, h, applied)
        rate = s.finger_rate + h * (
            applied - s.drive_friction - self.drive_damping * s.finger_rate
        ) / (self.finger_inertia)
        if rate * s.finger_rate < 0.0 and abs(applied) <= self.drive_friction.fb:
            rate = 0.0  # the velocity crosses zero inside the stick band: the gearhead sticks
        s.finger_rate = rate
        angle = s.finger_angle + h * s.finger_rate
        if not self._lower <= angle <= self._upper:
            angle = min(max(angle, self._lower), self._upper)
            s.finger_rate = 0.0
        s.finger_angle = angle
        # Sensors: one PES sample (DC load + slip signal + noise), the FSR's lags.
        sensors = self.sensors
        sliding = present and t >= p.release_time_s
        rate = s.slip_rate if sliding else 0.0
        s.slip_amplitude = sensors.slip_amplitude(rate, support) if sliding else 0.0
        s.phase = (s.phase + 2.0 * math.pi * sensors.slip_frequency(rate) * h) % (2.0 * math.pi)
        stress = support + s.slip_amplitude * math.sin(s.phase)
        raw = sensors.pes_range_n * math.tanh(stress / sensors.pes_range_n) + noise
        raw = min(max(raw, 0.0), sensors.pes_range_n)
        s.pes_buffer[s.pes_count % sensors.pes_window] = quantise(raw, self._quantum)
        s.pes_count += 1
        s.fsr_fast += (pad - s.fsr_fast) * -math.expm1(-h / sensors.fsr_fast_s)
        s.fsr_creep += (pad - s.fsr_creep) * -math.expm1(-h / sensors.fsr_creep_s)

    def _physics_steps(self, steps: int) -> None:
        """Take ``steps`` physics steps in one compiled call (:mod:`~interact.sim.dubey_kernel`).

        The PES noise draws (one standard normal a step, in the float path's order) and
        the base's effective gravity of each step (one value for a constant base motion)
        are worked out here, the steps there. A model of another structure than the
        shipped one (:func:`~interact.sim.dubey_kernel.rig_geometry`) steps through
        :meth:`_physics_step`.
        """
        constants = self._packed_constants
        if constants is None:
            super()._physics_steps(steps)
            return
        first, h = self._step_index, self._h
        inputs = self._inputs.get(steps)
        if inputs is None:
            inputs = self._inputs[steps] = np.empty((4, steps))
        self._rng.standard_normal(out=inputs[0])
        gravity = self._gravity
        if gravity.is_constant:
            inputs[1:] = gravity.effective[:, None]
        else:
            for i in range(steps):
                gravity.refresh((first + i) * h)
                inputs[1:, i] = gravity.effective
        s = self._state
        buffer = s.kernel_buffer
        buffer[: len(STATE_FIELDS)] = (*_read_state(s), self._torque)
        dubey_steps(constants, buffer, inputs, first, h)
        *floats, dropped, count = buffer[: len(STATE_FIELDS) - 1].tolist()
        vars(s).update(zip(_STATE_FLOATS, floats, strict=True))
        s.dropped, s.pes_count = dropped != 0.0, int(count)
        self._step_index = first + steps
        self._time = self._step_index * h


# The float fields of _State, first in the kernel's buffer (then dropped, pes_count, torque),
# and all of its fields there.
_STATE_FLOATS = STATE_FIELDS[:-3]
_read_state = operator.attrgetter(*STATE_FIELDS[:-1])
