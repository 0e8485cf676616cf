"""The hybrid position/force controller of seed 004 (Fig. 2, eq 18-39).

One control period, on the controller's own nominal model and identified tip dynamics:

1. kinematics: ``P = C(q)``, ``Pdot = J qdot``, ``Jdot qdot`` (eq 1-3) from the encoders;
2. on a fresh force sample: ``fc = f - Phi theta_LS`` (eq 6), ``R`` and the direction
   ``phi`` (eq 8-9), its rate (eq 19-21) and the contact flag (two thresholds + count);
3. the replanner (sec V-A) picks the reference and whether the force loop is on;
4. projectors ``Sigma_p = r r^T``, ``r = [cos phi, -sin phi]`` (eq 26) on the position
   part of the task, the orientation always position-controlled;
5. errors (eq 18, 31): ``e_p = Sigma_p (P_r - P)``; the force error through the virtual
   spring along the normal ``u = [sin phi, cos phi]``, ``chi_1 = (R_d - R) / K_s`` (m),
   and its rate ``chi_2 = -u . Pdot`` (Assumption 5), ``Pdot`` from an observer driven
   by the commanded acceleration (eq 25) and corrected by the measured ``P``
   (``ContactSettings.rate_observer_hz``);
6. ``y = Sigma_p C1(e_p) + (I - Sigma_p) C2(chi) + Sigma_p Pddot_r + n_ff`` (eq 27-28,
   37, 39), ``n_ff`` the feed-forward of the acceleration normal to the surface; the
   position law acts per joint (eq 33), ``C1(e) = J C1_joint(J^-1 e, J^-1 edot)``, and in
   contact the joint that moves the tip most along the normal is slaved to the
   constraint, its channel carrying the normal coordinate (eq 36-37 per coordinate,
   ``y_p = Sigma_p y_c1``);
7. inverse dynamics (eq 23-24) with ``p J^T f_cd`` in contact.

Faults: a non-finite force sample is discarded (the estimate holds; after
``max_bad_samples`` in a row the contact is declared lost), a non-finite joint reading
is replaced by the last good one (counted as a bad force sample is), and a non-finite
torque is never returned. Units SI, the task ``P = [x, y, phi]`` in the arm's plane.
Why steps 5 and 6 are built so: docs/design/hybrid-controller.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from interact._small import inverse3, matvec3
from interact.control.hybrid_sensing import (
    DIRECTION,
    JOINTS_BAD,
    MAGNITUDE,
    POSE,
    TIP_VELOCITY,
    WRENCH_BAD,
    HybridSensing,
    closed_form_inverse,
    task_values,
)
from interact.control.inverse_dynamics import TaskInverseDynamics
from interact.control.laws import Law
from interact.control.qp_inverse_dynamics import QPInverseDynamics
from interact.errors import ConfigurationError, SignalError, check_nonnegative, check_positive
from interact.estimation.contact import ContactDetector, DirectionRate
from interact.estimation.tip_dynamics import TipDynamics
from interact.planning.replanner import Mode, ReferenceValues, Replanner
from interact.robot import Robot, TaskValues
from interact.signals import SignalLayout, SignalRecord
from interact.types import Command, Observation

__all__ = ["ContactSettings", "HybridForceMotionController"]

# Per mode: its index (ctrl.mode in logs) and Mode.hybrid, read in one look-up a period.
_MODE_FACTS = {mode: (float(index), mode.hybrid) for index, mode in enumerate(Mode)}


@dataclass(frozen=True)
class ContactSettings:
    """Force-loop and contact-detection settings of the hybrid scheme.

    Attributes:
        desired_force: ``R_d`` (N), the contact force to keep.
        r_low: ``R_th`` (N): contact is lost below it for ``samples`` samples.
        r_high: ``R_TH`` (N): contact is detected above it.
        samples: ``N`` of the vanishing-contact test.
        spring_stiffness: ``K_s`` (N/m), the virtual spring of the tip bending.
        tip_length: ``d = l_t`` (m) of eq 8-9.
        force_period: Force sample period ``h`` (s) (2 ms in seed 004).
        direction_cutoff_hz: Filter of the direction before eq 21 (Hz).
        acceleration_cutoff_hz: Filter of the joint acceleration used by the tip
            compensation (Hz).
        rate_observer_hz: Poles of the observer of the tip velocity that gives the force
            loop its rate ``chi_2`` (Hz, step 5; 40 Hz, the acceleration filter's).
            ``None``: the measured velocity ``J qdot``.
        max_bad_samples: Consecutive faulty force samples before contact is declared lost.
        friction_error_rate: ``k`` (1/s) of the velocity the Coulomb feed-forward's sign
            follows, ``J^-1 Sigma_p (Pdot_r + k (P_r - P))`` (see
            :class:`~interact.control.inverse_dynamics.TaskInverseDynamics`); the laws'
            ``beta`` puts it on their sliding surface. 0 (the default): the reference
            velocity alone. Why: docs/design/hybrid-controller.md.
    """

    desired_force: float = 20.0
    r_low: float = 4.0
    r_high: float = 8.0
    samples: int = 10
    spring_stiffness: float = 1.5e4
    tip_length: float = 0.1
    force_period: float = 2e-3
    direction_cutoff_hz: float = 8.0
    acceleration_cutoff_hz: float = 40.0
    rate_observer_hz: float | None = 40.0
    max_bad_samples: int = 5
    friction_error_rate: float = 0.0

    def __post_init__(self) -> None:
        check_positive("desired_force", self.desired_force)
        check_nonnegative("friction_error_rate", self.friction_error_rate)
        check_positive("spring_stiffness", self.spring_stiffness)
        check_positive("tip_length", self.tip_length)
        if not self.r_low < self.r_high < self.desired_force:
            raise ConfigurationError(
                "r_low, r_high", (self.r_low, self.r_high), "need R_th < R_TH < R_d"
            )


class HybridForceMotionController:
    """Seed 004's controller: estimation, replanning, hybrid laws, inverse dynamics.

    Args:
        robot: The nominal model (e.g. ``plant.perturbed(...)``), never the plant's.
        tip: The identified tip dynamics ``theta_LS`` (never the plant's true values).
        replanner: The a-priori path, its time law and the events.
        position_law: C1, a Law of 3 coordinates (one per joint, see step 6).
        force_law: C2, a Law of 1 coordinate: the deflection along the contact normal.
        settings: Force-loop and detection settings.
        period: Control period (s).
        frame: The tip frame (``P`` of eq 1).
        sensor_frame: The force sensor's frame.
        law_space: ``"joint"`` (the laws act per joint, step 6) or ``"task"`` (per task
            coordinate x, y, phi).
        inverse_dynamics: Step 7's layer: the analytic eq 23-24 (default) or
            :class:`~interact.control.qp_inverse_dynamics.QPInverseDynamics` (the same
            under torque, rate and joint limits).

    Diagnostics (``Command.diagnostics``, a :class:`~interact.signals.SignalRecord`):
    ``torque_demand`` (N m, before the limits), ``hybrid`` (0/1), ``mode`` (the index of
    the replanner's :class:`~interact.planning.replanner.Mode`), ``reference`` and
    ``pose`` (``P_r``, ``P``), ``position_error`` (``Sigma_p (P_r - P)``),
    ``reference_offset`` (``P_r - P``), ``force_magnitude`` (``R``, N),
    ``force_direction`` (``phi``, rad), ``direction_rate`` (rad/s), ``s`` (the path
    parameter), ``damping`` (the inverse's ``lambda``), ``auxiliary_input`` (``y``),
    ``joint_acceleration`` (eq 24), ``position_law_output``, ``slaved_joint`` (-1 when
    none), ``force_error`` (``R_d - R``, N; NaN outside hybrid control).
    """

    def __init__(
        self,
        robot: Robot,
        tip: TipDynamics,
        replanner: Replanner,
        position_law: Law,
        force_law: Law,
        settings: ContactSettings | None = None,
        period: float = 1e-3,
        frame: str = "tip",
        sensor_frame: str = "sensor",
        law_space: str = "joint",
        inverse_dynamics: TaskInverseDynamics | QPInverseDynamics | None = None,
    ):
        self.robot = robot
        self.tip = tip
        self.replanner = replanner
        self.position_law = position_law
        self.force_law = force_law
        self.settings = settings or ContactSettings()
        self.period = check_positive("period", period)
        self.frame = frame
        self.sensor_frame = sensor_frame
        if law_space not in ("joint", "task"):
            raise ConfigurationError("law_space", law_space, "must be 'joint' or 'task'")
        self.law_space = law_space
        if robot.nv != 3:
            raise ConfigurationError(
                "robot", robot.name, f"has {robot.nv} joints; the planar scheme needs 3"
            )
        s = self.settings
        self.sensing = HybridSensing(
            robot,
            frame,
            sensor_frame,
            tip,
            self.period,
            s.acceleration_cutoff_hz,
            None if s.rate_observer_hz is None else 2.0 * math.pi * s.rate_observer_hz,
            s.tip_length,
        )
        self.inverse_dynamics = (
            inverse_dynamics if inverse_dynamics is not None else TaskInverseDynamics(robot)
        )
        self.detector = ContactDetector(s.r_low, s.r_high, s.samples)
        self.direction_rate = DirectionRate(s.force_period, s.direction_cutoff_hz)
        self.torque_limits = robot.torque_limits
        self._limits = self.torque_limits.tolist()
        self._position_step = _law_step(position_law)
        self._force_step = _law_step(force_law)
        self._project_diagonal = getattr(position_law, "project_diagonal", None)
        self._last_joints: tuple[np.ndarray, np.ndarray] | None = None
        self.diagnostics_layout = SignalLayout(
            [
                ("torque_demand", robot.nv),
                ("hybrid", ()),
                ("mode", ()),
                ("reference", 3),
                ("pose", 3),
                ("position_error", 3),
                ("reference_offset", 3),
                ("force_magnitude", ()),
                ("force_direction", ()),
                ("direction_rate", ()),
                ("s", ()),
                ("damping", ()),
                ("auxiliary_input", 3),
                ("joint_acceleration", robot.nv),
                ("position_law_output", 3),
                ("slaved_joint", ()),
                ("force_error", ()),
            ]
        )

    def reset(self, observation: Observation) -> None:
        """Start the a-priori path from the beginning; clear estimators and laws."""
        self.replanner.reset()
        self.detector.reset()
        self.direction_rate.reset()
        self._direction_measured = False
        self.magnitude = 0.0
        self.direction = math.pi
        self._was_hybrid = False
        self._slaved = -1
        self.faults = 0
        self._last_joints = None
        self.resume(observation)

    def resume(self, observation: Observation) -> None:
        """Go on from ``observation`` after an interruption (a safety layer's safe mode).

        The path's progress, the replanner's mode and the contact estimate are kept; the
        laws, the inverse dynamics' state and the filters of the joint acceleration and
        the tip velocity restart from the present, as at a reset.
        """
        q, dq = self._read_joints(observation)
        if np.all(np.isfinite(q)) and np.all(np.isfinite(dq)):
            self._last_joints = (q, dq)
        else:
            q, dq = self._last_good_joints()
        if isinstance(self.inverse_dynamics, QPInverseDynamics):
            self.inverse_dynamics.reset()
        self.position_law.reset()
        self.force_law.reset()
        self.sensing.reset(q, dq)
        self._commanded = [0.0, 0.0]
        self._bad_samples = 0
        self._feedback = [0.0, 0.0, 0.0]
        self._force_output = 0.0

    # ---------------------------------------------------------------- sensing

    def _update_contact(self, values: list[float]) -> None:
        """Step 2 on a fresh force sample: the flag and the direction's rate, from eq 6-9.

        ``values``: :meth:`HybridSensing.update`'s, with ``R`` and ``phi'`` of the sample
        compensated by eq 6 (or its non-finite flag).
        """
        if values[WRENCH_BAD]:
            self.faults += 1
            self._bad_samples += 1
            if self._bad_samples >= self.settings.max_bad_samples:
                self.detector.reset(in_contact=False)
            return
        self._bad_samples = 0
        magnitude, direction = values[MAGNITUDE], values[DIRECTION]
        self.magnitude = magnitude
        in_contact = self.detector.update(magnitude)
        # In contact but at or below R_TH the direction is held, not measured: its last
        # rate says nothing about now (events 3 and the return's hand-back ignore it).
        self._direction_measured = in_contact and magnitude > self.settings.r_high
        if self._direction_measured:
            # The projectors use the low-passed direction of DirectionRate: a raw
            # per-sample direction carries the sensor noise (7 mrad at 20 N) into
            # Sigma_p, which leaks the reference's large normal offset into the
            # tangential error (a few mm per 10 mrad at 5 cm).
            tip_angle = values[POSE + 2]
            self.direction_rate.update(direction + tip_angle)  # world phi = phi' + phi_tip
            self.direction = float(self.direction_rate.direction or 0.0)
        elif not in_contact:
            self.direction_rate.reset()

    # ---------------------------------------------------------------- control

    def step(self, t: float, observation: Observation) -> Command:
        """Return the torques for one control period (the module docstring's steps 1-7)."""
        q, dq, values = self._sense(observation)  # steps 1, 2 (eq 5-9) and 5
        task = task_values(values)
        chi_rate_velocity = values[TIP_VELOCITY : TIP_VELOCITY + 2]
        fresh = "wrench" in observation.fresh
        if fresh:  # step 2
            self._update_contact(values)
        reference, rate = self._replan(t, task)  # step 3
        mode_index, hybrid = _MODE_FACTS[reference.mode]
        switched = hybrid != self._was_hybrid
        self._was_hybrid = hybrid
        push = (math.sin(self.direction), math.cos(self.direction))
        tangent = (push[1], -push[0])  # eq 26: r = [cos phi, -sin phi]
        project = _projector(tangent) if hybrid else _identity  # step 4
        inverse, damping = self.inverse_dynamics.inverse_values(
            task.jacobian, closed_form_inverse(values)
        )
        if switched and hybrid:
            # Bumpless transfer: the force loop starts from the normal part of the
            # feedback the position loop was giving, so y and the torque stay continuous.
            normal_feedback = push[0] * self._feedback[0] + push[1] * self._feedback[1]
            self.force_law.reset(np.array([normal_feedback]))
        (rx, ry, rphi), (px, py, pphi) = reference.pose, task.pose
        offset = [rx - px, ry - py, rphi - pphi]
        feedback, law_output, position_error = self._position_feedback(  # step 6
            task, reference, offset, project, push, tangent, inverse, hybrid, switched
        )
        ax, ay, aphi = project(reference.acceleration)
        y = [feedback[0] + ax, feedback[1] + ay, feedback[2] + aphi]  # eq 28
        desired_force = None
        if hybrid:
            desired_force = self._add_force_loop(
                y, feedback, reference, push, tangent, chi_rate_velocity, fresh or switched
            )
        self._feedback = feedback
        self._commanded = [y[0], y[1]]
        demand, joint_acceleration, torque = self._torques(  # step 7
            q, dq, task, y, inverse, desired_force, reference, offset, project
        )
        diagnostics = [
            *demand,
            float(hybrid),
            mode_index,
            *reference.pose,
            *task.pose,
            *position_error,
            *offset,
            self.magnitude,
            self.direction,
            rate,
            reference.s,
            damping,
            *y,
            *joint_acceleration,
            *law_output,
            float(self._slaved),
            self.settings.desired_force - self.magnitude if hybrid else math.nan,
        ]
        record = SignalRecord(self.diagnostics_layout, np.array(diagnostics))
        return Command(np.array(torque), record)

    def _sense(self, observation: Observation) -> tuple[np.ndarray, np.ndarray, list[float]]:
        """Run steps 1, 2 (eq 5-9) and 5 in one compiled call; return ``q``, ``qdot``, the values.

        A non-finite joint reading is replaced by the last good one (the two together) and
        counts as a fault (``faults``), as a bad force sample does.

        Raises:
            SignalError: ``q`` or ``dq`` missing.
            ConfigurationError: A wrench of another shape than ``(3,)``; a non-finite
                joint reading with no good one before it (the run's first observation).
        """
        q, dq = self._read_joints(observation)
        wrench = None
        if "wrench" in observation.fresh:
            wrench = observation.signals["wrench"]  # fresh, so present
            if wrench.shape != (3,):
                raise ConfigurationError(
                    "wrench", wrench.shape, "must have shape (3,): [f_x, f_y, tau] (N, N, N m)"
                )
        values = self.sensing.update(q, dq, wrench, self._commanded)
        if values[JOINTS_BAD]:
            q, dq = self._last_good_joints()
            values = self.sensing.update(q, dq, wrench, self._commanded)
        else:
            self._last_joints = (q, dq)
        return q, dq, values

    def _read_joints(self, observation: Observation) -> tuple[np.ndarray, np.ndarray]:
        try:
            return observation.signals["q"], observation.signals["dq"]
        except KeyError as missing:
            raise SignalError(str(missing.args[0]), observation.signals) from None

    def _last_good_joints(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the last finite ``(q, qdot)`` for a non-finite reading (a fault)."""
        if self._last_joints is None:
            raise ConfigurationError(
                "observation", "q, dq", "must be finite at the start of a run (NaN or inf read)"
            )
        self.faults += 1
        return self._last_joints

    def _add_force_loop(
        self,
        y: list[float],
        feedback: list[float],
        reference: ReferenceValues,
        push: tuple[float, float],
        tangent: tuple[float, float],
        velocity: list[float],
        update: bool,
    ) -> tuple[float, float]:
        """Add the force loop and the normal feed-forward to ``y`` (eq 27-28, 39).

        Returns ``f_cd = R_d [sin phi, cos phi]``, the force the tip is to apply.
        """
        y_c2 = self._force_feedback(velocity, push, update)
        feedback[0] += y_c2 * push[0]  # eq 27 / 39: y_f = (I - Sigma_p) y_c2
        feedback[1] += y_c2 * push[1]
        y[0] += y_c2 * push[0]
        y[1] += y_c2 * push[1]
        # eq 28, normal feed-forward: sliding at speed r . Pdot_r while the normal
        # turns at phidot bends the velocity by -phidot (r . Pdot_r) along push.
        tangential_speed = tangent[0] * reference.velocity[0] + tangent[1] * reference.velocity[1]
        bend = self.direction_rate.rate * tangential_speed
        y[0] -= bend * push[0]
        y[1] -= bend * push[1]
        desired = self.settings.desired_force
        return desired * push[0], desired * push[1]

    def _torques(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        task: TaskValues,
        y: list[float],
        inverse: list[list[float]],
        desired_force: tuple[float, float] | None,
        reference: ReferenceValues,
        offset: list[float],
        project: Callable[[Sequence[float]], list[float]],
    ) -> tuple[list[float], list[float], list[float]]:
        """Step 7: inverse dynamics (eq 23-24); the demand, ``qddot`` and limited torques.

        The Coulomb term's sign follows the velocity the controller asks for,
        ``J^-1 Sigma_p (Pdot_r + k (P_r - P))``; a non-finite demand falls back to
        gravity compensation (counted in :attr:`faults`).
        """
        k = self.settings.friction_error_rate
        (vx, vy, vphi), (ex, ey, ephi) = reference.velocity, offset
        wanted = matvec3(inverse, project([vx + k * ex, vy + k * ey, vphi + k * ephi]))
        demand, joint_acceleration = self.inverse_dynamics.torque_values(
            q, dq, task, y, inverse, desired_force, wanted
        )
        if not all(map(math.isfinite, demand)):
            self.faults += 1
            demand = self.robot.gravity(q).tolist()
        (d1, d2, d3), (l1, l2, l3) = demand, self._limits
        torque = [min(max(d1, -l1), l1), min(max(d2, -l2), l2), min(max(d3, -l3), l3)]
        return demand, joint_acceleration, torque

    def _replan(self, t: float, task: TaskValues) -> tuple[ReferenceValues, float]:
        """Step 3: the reference and the direction rate the replanner was given."""
        in_contact = self.detector.in_contact
        rate = self.direction_rate.rate if in_contact and self._direction_measured else 0.0
        return self.replanner.update_values(t, task.pose, in_contact, self.direction, rate), rate

    def _position_feedback(
        self,
        task: TaskValues,
        reference: ReferenceValues,
        offset: list[float],
        project: Callable[[Sequence[float]], list[float]],
        push: tuple[float, float],
        tangent: tuple[float, float],
        inverse_jacobian: list[list[float]],
        hybrid: bool,
        switched: bool,
    ) -> tuple[list[float], list[float], list[float]]:
        """``y_p = Sigma_p C1(e_p)`` (eq 18, 27, 31, 37), ``e_p`` from ``offset = P_r - P``.

        Returns it with C1's output in the law's coordinates and ``e_p``.
        """
        position_error = project(offset)
        (rx, ry, rphi), (vx, vy, vphi) = reference.velocity, task.velocity
        position_rate = project([rx - vx, ry - vy, rphi - vphi])
        if hybrid:
            # d/dt (Sigma_p e) = Sigma_p edot + Sigma_p_dot e (the terms of eq 29): with
            # r_dot = -phidot u, Sigma_p_dot = -phidot (u r^T + r u^T). On a curved
            # surface the reference's large normal offset makes the second term matter;
            # without it the error fed to C1 and its rate disagree.
            turning = self.direction_rate.rate
            along = tangent[0] * offset[0] + tangent[1] * offset[1]
            across = push[0] * offset[0] + push[1] * offset[1]
            position_rate[0] -= turning * (push[0] * along + tangent[0] * across)
            position_rate[1] -= turning * (push[1] * along + tangent[1] * across)
        to_law, to_task, slaved = self._law_coordinates(
            task, project, push, inverse_jacobian, hybrid
        )
        keep = [slaved != 0, slaved != 1, slaved != 2]  # three joints: no comprehension
        if switched and not hybrid:
            # Bumpless transfer back to position control: start from the last feedback.
            self.position_law.reset(np.array(matvec3(to_law, self._feedback)))
        if slaved >= 0 and (switched or slaved != self._slaved):
            # New law coordinates: restart the position law from the feedback it gave
            # (expressed in them), with a fresh extremum memory.
            start = [
                v if kept else 0.0
                for v, kept in zip(matvec3(to_law, self._feedback), keep, strict=True)
            ]
            self.position_law.reset(np.array(start))
        self._slaved = slaved
        self._project_law(hybrid, keep, project)
        law_error, law_rate = matvec3(to_law, position_error), matvec3(to_law, position_rate)
        if slaved >= 0:
            # u . (Sigma_p_dot e) is not a position error: keep the normal channel silent.
            law_error[slaved] = law_rate[slaved] = 0.0
        law_output = self._position_step(law_error, law_rate)
        return project(matvec3(to_task, law_output)), law_output, position_error

    def _project_law(
        self, hybrid: bool, keep: list[bool], project: Callable[[Sequence[float]], list[float]]
    ) -> None:
        """Eq 37/39: the law keeps only the output state in the coordinates it controls."""
        if self.law_space == "task":
            if hybrid:
                rows = [project([1.0 if i == j else 0.0 for i in range(3)]) for j in range(3)]
                self.position_law.project(np.array(rows).T)
        elif all(keep):
            return  # the identity keeps everything
        elif self._project_diagonal is not None:
            self._project_diagonal(keep)
        else:
            self.position_law.project(np.diag(np.array(keep, dtype=float)))

    def _law_coordinates(
        self,
        task: TaskValues,
        project: Callable[[Sequence[float]], list[float]],
        push: tuple[float, float],
        inverse_jacobian: list[list[float]],
        hybrid: bool,
    ) -> tuple[list[list[float]], list[list[float]], int]:
        """Return the maps task -> law coordinates and back, and the slaved joint.

        Per joint (step 6): ``J^-1`` and ``J`` in free space; in contact the joint that
        moves the tip most along the normal follows the constraint and its row becomes
        the normal coordinate, so that ``Sigma_p`` is a plain selection (every channel
        but the slaved one's). Per task coordinate: identities.
        """
        if self.law_space != "joint":
            return _IDENTITY, _IDENTITY, -1
        if not hybrid:
            return inverse_jacobian, task.jacobian, -1
        jx, jy = task.jacobian[0], task.jacobian[1]
        ux, uy = push
        reach = [
            abs(jx[0] * ux + jy[0] * uy),
            abs(jx[1] * ux + jy[1] * uy),
            abs(jx[2] * ux + jy[2] * uy),
        ]
        slaved = reach.index(max(reach))
        # Rows of J^-1 Sigma_p: Sigma_p is symmetric, so row i is Sigma_p (J^-1)_i.
        to_law = [
            project(inverse_jacobian[0]),
            project(inverse_jacobian[1]),
            project(inverse_jacobian[2]),
        ]
        to_law[slaved] = [push[0], push[1], 0.0]
        return to_law, inverse3(to_law), slaved

    def _force_feedback(
        self, velocity: list[float], push: tuple[float, float], update: bool
    ) -> float:
        """``y_c2`` along the normal (eq 38-39), on the virtual spring's deflection error.

        ``chi = (R_d - R) / K_s`` (m) and its rate ``-u . Pdot`` (``velocity``: the
        observer's, see ``ContactSettings.rate_observer_hz``); C2 runs at the force
        sample rate (its input is only new every 2 ms) and its output is held between.
        """
        if update:
            deflection_error = (
                self.settings.desired_force - self.magnitude
            ) / self.settings.spring_stiffness
            deflection_rate = -(push[0] * velocity[0] + push[1] * velocity[1])
            self._force_output = float(self._force_step([deflection_error], [deflection_rate])[0])
        return self._force_output


_IDENTITY = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def _identity(vector: Sequence[float]) -> list[float]:
    return list(vector)


def _projector(tangent: tuple[float, float]) -> Callable[[Sequence[float]], list[float]]:
    """``v -> Sigma_p v`` with ``Sigma_p = r r^T`` on the position part (eq 26), 1 on phi."""
    tx, ty = tangent
    xx, xy, yy = tx * tx, tx * ty, ty * ty

    def project(vector: Sequence[float]) -> list[float]:
        return [xx * vector[0] + xy * vector[1], xy * vector[0] + yy * vector[1], vector[2]]

    return project


def _law_step(law: Law) -> Callable[[list[float], list[float]], list[float]]:
    """Return the law's step on lists of floats: its ``step_values``, or its call on arrays."""
    step_values = getattr(law, "step_values", None)
    if step_values is not None:
        return step_values

    def step(error: list[float], error_rate: list[float]) -> list[float]:
        return np.asarray(law(np.array(error), np.array(error_rate)), dtype=float).tolist()

    return step
