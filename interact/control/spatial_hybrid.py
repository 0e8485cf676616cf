"""Seed 004's hybrid position/force scheme (Fig. 2) on a redundant arm in space.

One control period, on the controller's nominal model and the identified tool load:

1. task (eq 1-3 in space, :mod:`interact.control.spatial_task`): the tool frame's
   position ``P`` and orientation ``R``, ``J`` (6 x nv, LOCAL_WORLD_ALIGNED) and the bias;
2. on a fresh 6-axis sample: ``w_c = w - Phi theta`` (eq 6,
   :class:`~interact.estimation.spatial_tip_dynamics.SpatialTipDynamics`), the contact
   force, point and normal ``n`` on the ball tip (eq 7-9 in space,
   :func:`~interact.estimation.spatial_contact.spatial_contact_from_wrench`), the
   contact flag on ``|f_c|`` (:class:`~interact.estimation.contact.ContactDetector`,
   sec V-A.1), ``n`` low-passed and its rate ``ndot`` (eq 19-21 in space,
   :class:`~interact.estimation.contact.NormalRate`; ``n`` points into the surface);
3. the replanner (sec V-A, :class:`~interact.planning.replanner.Replanner` on a 3-D
   path) picks the reference ``P_r`` and whether the force loop is on: the four events
   (contact lost, alignment, direction jump on ``|ndot|``, path crossed) with ``n``;
4. projectors ``Sigma_p = I - n n^T`` on the position (eq 26 in space), the orientation
   always motion-controlled;
5. errors: ``e = [Sigma_p (P_r - P); log3(R_d R^T)]`` and rates ``[Sigma_p (Pdot_r -
   Pdot) + Sigma_p_dot (P_r - P); -omega]`` (eq 18, 29, 31); the force error on the
   virtual spring along ``n``, ``chi = (R_d - R) / K_s`` (m), its rate ``-n . Pdot``;
6. ``y = diag(Sigma_p, I) C1(e) + n C2(chi) + [Sigma_p Pddot_r - (ndot . Pdot_r) n; 0]``
   (eq 27-28, 37, 39; the last term keeps the tip on a curved surface);
7. inverse dynamics (:class:`~interact.control.spatial_inverse_dynamics.
   SpatialQPInverseDynamics`, eq 23-24) with ``f_cd = R_d n`` in contact.

Faults (each counted in ``faults``): a non-finite wrench or acceleration estimate is
discarded (``max_bad_samples`` in a row: contact lost), a non-finite joint reading
replaced by the last good one, a non-finite torque by gravity compensation. Units SI,
world axes. Why: docs/design/spatial-hybrid.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from interact.control.laws import Law
from interact.control.spatial_inverse_dynamics import SpatialQPInverseDynamics
from interact.control.spatial_task import (
    SpatialTaskMap,
    SpatialTaskValues,
    motion_selection,
    tangent_projector,
)
from interact.errors import ConfigurationError, SignalError, check_nonnegative, check_positive
from interact.estimation.contact import ContactDetector, NormalRate
from interact.estimation.differentiation import FilteredDerivative
from interact.estimation.spatial_contact import BallTip, spatial_contact_from_wrench
from interact.estimation.spatial_tip_dynamics import SpatialTipDynamics, spatial_tip_motion
from interact.planning.replanner import Mode, ReferenceValues, Replanner
from interact.robot import Robot
from interact.signals import SignalLayout, SignalRecord
from interact.types import Command, Observation

__all__ = ["SpatialContactSettings", "SpatialHybridController"]


@dataclass(frozen=True)
class SpatialContactSettings:
    """Force-loop and contact-detection settings of the spatial scheme.

    Attributes:
        desired_force: ``R_d`` (N), the normal force to keep.
        r_low: ``R_th`` (N): contact is lost below it for ``samples`` samples.
        r_high: ``R_TH`` (N): contact is detected above it.
        samples: ``N`` of the vanishing-contact test.
        spring_stiffness: ``K_s`` (N/m), the virtual spring of the force error.
        ball_radius: The ball tip's radius (m), centred on the task frame.
        normal_cutoff_hz: Low-pass of the estimated normal and its rate (Hz); 2 Hz: a
            10 N push reads a per-sample normal noisy by ~10 deg
            (docs/design/spatial-hybrid.md).
        force_period: The 6-axis sensor's sample period (s), ``h`` of eq 21.
        normal_settle_time: After a touchdown the replanner's direction events (2-4)
            wait until the normal filter has had this many seconds' worth of measured
            samples (a force dip below ``r_high`` lengthens the wait): a touchdown's
            first estimates are tilted by 30-50 deg (impact on the tool-load
            compensation), and the filter's convergence from them reads as a jump.
        acceleration_cutoff_hz: Filter of ``qddot`` for the tool-load compensation (Hz).
        max_bad_samples: Consecutive faulty wrenches before contact is declared lost.
    """

    desired_force: float = 10.0
    r_low: float = 2.0
    r_high: float = 4.0
    samples: int = 10
    spring_stiffness: float = 2.0e4
    ball_radius: float = 0.01
    normal_cutoff_hz: float = 2.0
    force_period: float = 2e-3
    normal_settle_time: float = 0.3
    acceleration_cutoff_hz: float = 40.0
    max_bad_samples: int = 5

    def __post_init__(self) -> None:
        for name in ("desired_force", "spring_stiffness", "ball_radius", "normal_cutoff_hz"):
            check_positive(name, getattr(self, name))
        check_positive("force_period", self.force_period)
        check_nonnegative("normal_settle_time", self.normal_settle_time)
        check_positive("acceleration_cutoff_hz", self.acceleration_cutoff_hz)
        if not 0.0 < self.r_low < self.r_high < self.desired_force:
            raise ConfigurationError(
                "r_low, r_high", (self.r_low, self.r_high), "need 0 < R_th < R_TH < R_d"
            )
        if self.samples < 1 or self.max_bad_samples < 1:
            raise ConfigurationError(
                "samples, max_bad_samples", (self.samples, self.max_bad_samples), "must be >= 1"
            )


class SpatialHybridController:
    """Seed 004's scheme in space: estimation, hybrid laws, QP inverse dynamics.

    Args:
        robot: The nominal model (never the plant's).
        tip: The tool's load beyond the sensor (identified or known), with its bias.
        replanner: The a-priori 3-D path of the task frame's position (a
            :class:`~interact.planning.path3d.SpatialCubicPath`), its speed profile and
            the event thresholds (its ``events`` list what happened).
        position_law: C1, a Law of 6 coordinates (3 position, 3 orientation, task space).
        force_law: C2, a Law of 1 coordinate (the deflection error along ``n``).
        inverse_dynamics: The QP layer (its posture task and limits).
        settings: Force-loop and detection settings.
        period: Control period (s).
        frame: The task frame, at the ball tip's centre.
        sensor_frame: The 6-axis sensor's frame.
        orientation: ``R_d`` (3 x 3, world); default the tool's orientation at reset.

    Diagnostics: ``torque_demand`` (N m), ``hybrid`` (0/1), ``mode`` (the replanner's:
    0 free, 1 contact, 2 return, 3 detour), ``reference`` and ``position`` (m),
    ``position_error`` (``Sigma_p (P_r - P)``), ``orientation_error`` (rad), ``normal``
    (world), ``normal_rate`` (``|ndot|`` given to the replanner, rad/s; 0 while the
    normal is held), ``normal_force`` (``R``, N),
    ``force_magnitude`` (``|f_c|``, N), ``force_error`` (``R_d - R``; NaN outside the
    force loop), ``s``, ``auxiliary_input`` (``y``), ``joint_acceleration``.
    """

    def __init__(
        self,
        robot: Robot,
        tip: SpatialTipDynamics,
        replanner: Replanner,
        position_law: Law,
        force_law: Law,
        inverse_dynamics: SpatialQPInverseDynamics,
        settings: SpatialContactSettings | None = None,
        period: float = 1e-3,
        frame: str = "panda_hand_tcp",
        sensor_frame: str = "panda_link8",
        orientation: np.ndarray | None = None,
    ):
        if replanner.axes != 3:
            raise ConfigurationError(
                "replanner",
                type(replanner.path).__name__,
                "needs a path in space (a SpatialCubicPath of x, y, z)",
            )
        self.robot, self.tip, self.replanner = robot, tip, replanner
        self.position_law, self.force_law = position_law, force_law
        self.inverse_dynamics = inverse_dynamics
        self.settings = s = settings or SpatialContactSettings()
        self.period = check_positive("period", period)
        self.task_map = SpatialTaskMap(robot, frame)
        self.sensor_frame = sensor_frame
        sensor_id = robot.frame_id(sensor_frame)
        if (
            robot.model.frames[sensor_id].parentJoint
            != robot.model.frames[self.task_map.frame_id].parentJoint
        ):
            raise ConfigurationError(
                "sensor_frame", sensor_frame, f"must be on the same body as frame {frame!r}"
            )
        self._sensor_id = sensor_id
        q0 = robot.neutral()
        centre = robot.frame_placement(q0, sensor_frame).actInv(robot.frame_placement(q0, frame))
        self.ball = BallTip(centre.translation, s.ball_radius)
        self.orientation = None if orientation is None else _rotation(orientation)
        self.detector = ContactDetector(s.r_low, s.r_high, s.samples)
        self.acceleration = FilteredDerivative(period, s.acceleration_cutoff_hz, robot.nv)
        self.normal_rate = NormalRate(s.force_period, s.normal_cutoff_hz)
        self._data = robot.make_data()
        self.torque_limits = robot.torque_limits
        self.diagnostics_layout = SignalLayout(
            [
                ("torque_demand", robot.nv),
                ("hybrid", ()),
                ("mode", ()),
                ("reference", 3),
                ("position", 3),
                ("position_error", 3),
                ("orientation_error", 3),
                ("normal", 3),
                ("normal_rate", ()),
                ("normal_force", ()),
                ("force_magnitude", ()),
                ("force_error", ()),
                ("s", ()),
                ("auxiliary_input", 6),
                ("joint_acceleration", robot.nv),
            ]
        )

    def reset(self, observation: Observation) -> None:
        """Start the path from its beginning; clear the estimators and the laws."""
        q, dq = self._read_joints(observation, first=True)
        task = self.task_map.values(q, dq)
        self._target = task.rotation.copy() if self.orientation is None else self.orientation
        self.replanner.reset()
        self.detector.reset()
        self.normal_rate.reset()
        self.acceleration.reset(dq)
        self.inverse_dynamics.reset()
        self.position_law.reset()
        self.force_law.reset()
        self.normal = np.array([0.0, 0.0, -1.0])
        self.normal_force = self.magnitude = 0.0
        self.faults = self._bad_samples = 0
        self._was_hybrid = self._normal_measured = False
        self._rate = 0.0
        self._feedback = np.zeros(6)
        self._force_output = 0.0

    # ---------------------------------------------------------------- sensing

    def _read_joints(
        self, observation: Observation, first: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """``q``, ``qdot``; a non-finite reading is replaced by the last good one (a fault)."""
        try:
            q, dq = observation.signals["q"], observation.signals["dq"]
        except KeyError as missing:
            raise SignalError(str(missing.args[0]), observation.signals) from None
        if np.isfinite(q).all() and np.isfinite(dq).all():
            self._last_joints = (q, dq)
            return q, dq
        if first:
            raise ConfigurationError("observation", "q, dq", "must be finite at the start")
        self.faults += 1
        return self._last_joints

    def _update_contact(self, wrench: np.ndarray, q: np.ndarray, dq: np.ndarray) -> None:
        """Step 2 on a fresh sample: eq 6, eq 7-9 in space, the flag and the normal."""
        if wrench.shape != (6,):
            raise ConfigurationError("wrench6", wrench.shape, "must be [f; tau], shape (6,)")
        ddq = self.acceleration.derivative
        # a faulty wrench, or an acceleration estimate that overflowed (a plant running
        # away): the sample cannot be compensated (eq 6), so it is discarded
        if not (np.isfinite(wrench).all() and np.isfinite(ddq).all()):
            self.faults += 1
            self._bad_samples += 1
            if self._bad_samples >= self.settings.max_bad_samples:
                self.detector.reset(in_contact=False)
            return
        self._bad_samples = 0
        motion = spatial_tip_motion(self.robot, q, dq, ddq, self.sensor_frame, self._data)
        compensated = self.tip.compensate(wrench, motion)  # seed 004 eq 6
        estimate = spatial_contact_from_wrench(compensated, self.ball, self.settings.r_low)
        self.magnitude = estimate.magnitude  # seed 004 eq 9: R = |f_c|, the detector's input
        was_in_contact = self.detector.in_contact
        in_contact = self.detector.update(estimate.magnitude)
        rotation = self._data.oMf[self._sensor_id].rotation  # placed by spatial_tip_motion
        # In contact but at or below R_TH the normal is held, not measured (its estimate
        # is noisy there), and its rate reads zero; a new contact restarts the filter.
        self._normal_measured = (
            in_contact
            and estimate.status == "contact"
            and estimate.magnitude > self.settings.r_high
        )
        if in_contact and not was_in_contact:  # a touchdown: the filter and gate restart
            self.normal_rate.reset()
        if self._normal_measured:
            self.normal = self.normal_rate.update(rotation @ estimate.normal)
        self.normal_force = (
            -float(estimate.force @ (rotation.T @ self.normal)) if in_contact else 0.0
        )

    # ---------------------------------------------------------------- control

    def step(self, t: float, observation: Observation) -> Command:
        """Return the torques for one control period (the module docstring's steps 1-7)."""
        q, dq = self._read_joints(observation)
        self.acceleration.update_values(dq.tolist())
        task = self.task_map.values(q, dq)  # step 1
        fresh = "wrench6" in observation.fresh
        if fresh:  # step 2
            self._update_contact(observation["wrench6"], q, dq)
        reference = self._replan(t, task)  # step 3
        hybrid = reference.mode.hybrid
        switched = hybrid != self._was_hybrid
        self._was_hybrid = hybrid
        # step 4; motion control alone: the constant I_3 and I_6
        projector = tangent_projector(self.normal) if hybrid else _IDENTITY3
        selection = motion_selection(projector) if hybrid else _IDENTITY6
        y, error = self._motion_loop(task, reference, selection, switched)
        desired_force = None
        if hybrid:  # seed 004 eq 27, 39: y_f = (I - Sigma_p) C2 along n; f_cd = R_d n
            y[:3] += self._force_loop(task, fresh or switched, switched) * self.normal
            # seed 004 eq 28 in space: sliding at Pdot_r while n turns at ndot,
            # n . Pddot = -ndot . Pdot keeps the tip on the surface
            tangential = projector @ np.asarray(reference.velocity)
            y[:3] -= float(self._normal_velocity() @ tangential) * self.normal
            desired_force = self.settings.desired_force * self.normal
        demand, qdd = self.inverse_dynamics.torque_values(q, dq, task, y, desired_force)
        if not np.isfinite(demand).all():  # step 7's fallback: gravity compensation
            self.faults += 1
            demand = self.robot.gravity(q)
        torque = np.clip(demand, -self.torque_limits, self.torque_limits)
        force_error = self.settings.desired_force - self.normal_force if hybrid else math.nan
        diagnostics = np.concatenate(
            [
                demand,
                [float(hybrid), _MODE_CODES[reference.mode]],
                reference.pose,
                task.position,
                error[:3],
                error[3:],
                self.normal,
                [self._rate, self.normal_force, self.magnitude, force_error],
                [reference.s],
                y,
                qdd,
            ]
        )
        return Command(torque, SignalRecord(self.diagnostics_layout, diagnostics))

    def _replan(self, t: float, task: SpatialTaskValues) -> ReferenceValues:
        """Step 3: the replanner's events on the measured ``P``, the flag, ``n``, ``|ndot|``."""
        in_contact = self.detector.in_contact
        # the rate of a normal held (not measured) this sample is zero, as in the planar step
        self._rate = rate = self.normal_rate.rate if in_contact and self._normal_measured else 0.0
        estimated = self.normal_rate.samples * self.normal_rate.sample_period
        position = task.position
        return self.replanner.update_push(
            t,
            (float(position[0]), float(position[1]), float(position[2])),
            in_contact,
            self.normal,
            rate,
            settled=estimated >= self.settings.normal_settle_time,
        )

    def _normal_velocity(self) -> np.ndarray:
        """``ndot`` (1/s, world) of this sample's normal; zero while the normal is held."""
        return self.normal_rate.velocity if self._normal_measured else _ZERO3

    def _motion_loop(
        self,
        task: SpatialTaskValues,
        reference: ReferenceValues,
        selection: np.ndarray,
        switched: bool,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``y_p = diag(Sigma_p, I) (C1(e) + [Pddot_r; 0])`` (eq 18, 27-29, 31); and ``e``.

        ``reference``: ``P_r``, ``Pdot_r``, ``Pddot_r``; ``switched``: the force loop has
        just come on or gone off (it is on when ``self._was_hybrid``).
        """
        # seed 004 eq 18 / 31 in space: projected position error, log3 orientation error
        offset = np.asarray(reference.pose) - task.position
        error = np.concatenate([offset, pin.log3(self._target @ task.rotation.T)])
        rate = np.concatenate(
            [np.asarray(reference.velocity) - task.velocity[:3], -task.velocity[3:]]
        )
        error, rate = selection @ error, selection @ rate
        if self._was_hybrid:
            # seed 004 eq 29 in space: d/dt (Sigma_p e) = Sigma_p edot + Sigma_p_dot e, with
            # Sigma_p_dot = -(ndot n^T + n ndot^T); on a curved surface the reference's
            # offset into it makes the second term matter.
            n, n_dot = self.normal, self._normal_velocity()
            rate[:3] -= n_dot * float(n @ offset) + n * float(n_dot @ offset)
        if switched and not self._was_hybrid:
            self.position_law.reset(self._feedback)  # bumpless return to motion control
        if self._was_hybrid:
            self.position_law.project(selection)  # seed 004 eq 37, 39: keep the motion part
        feedback = selection @ np.asarray(self.position_law(error, rate), dtype=float)
        self._feedback = feedback
        feed_forward = np.zeros(6)
        feed_forward[:3] = reference.acceleration
        return feedback + selection @ feed_forward, error

    def _force_loop(self, task: SpatialTaskValues, update: bool, switched: bool) -> float:
        """``C2`` on ``chi = (R_d - R) / K_s``, ``-n . Pdot`` (eq 38-39), held between samples."""
        if switched:  # bumpless: start from the normal part of the motion loop's feedback
            self.force_law.reset(np.array([float(self.normal @ self._feedback[:3])]))
        if update:
            s = self.settings
            chi = (s.desired_force - self.normal_force) / s.spring_stiffness
            chi_rate = -float(self.normal @ task.velocity[:3])
            self._force_output = float(self.force_law(np.array([chi]), np.array([chi_rate]))[0])
        return self._force_output


_MODE_CODES = {Mode.FREE: 0.0, Mode.CONTACT: 1.0, Mode.RETURN: 2.0, Mode.DETOUR: 3.0}


def _constant(value: np.ndarray) -> np.ndarray:
    """``value`` made read-only: a constant shared by every step."""
    value.flags.writeable = False
    return value


_IDENTITY3 = _constant(np.eye(3))
_IDENTITY6 = _constant(motion_selection(np.eye(3)))  # diag(I, I): no force loop
_ZERO3 = _constant(np.zeros(3))


def _rotation(value: np.ndarray) -> np.ndarray:
    rotation = np.asarray(value, dtype=float)
    if rotation.shape != (3, 3) or not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6):
        raise ConfigurationError("orientation", value, "must be a 3 x 3 rotation matrix")
    return rotation.copy()
