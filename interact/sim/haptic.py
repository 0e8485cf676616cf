"""The wire haptic rig of seed 003: a linear-motor slider, a load cell, a wire, a user.

Borghesan & Melchiorri, "Model and Modeless Friction Compensation: Application to a
Defective Haptic Interface" (seed 003), sec 2 and Fig. 1. One LinMot P01-23Sx80 slider
(``urdf/linmot_haptic.urdf``: a prismatic joint along world +z, 0.18 kg moving mass)
carries a load cell; a wire runs from the load cell over a pulley straight above it to
a thimble on the user's fingertip. The user is a position source
(:class:`HandTrajectory`) behind its own compliance (:class:`SimulatedHand`): the wire
tension is ``T = max(0, k_h (x_h - q) + c_h (xdot_h - qdot))`` while taut and 0 when
slack; ``x_h`` is in slider coordinates (the wire pays out one to one).

Physics (one step of ``physics_dt``, 0.2 ms by default), semi-implicit Euler:

1. the wire tension ``T`` and its generalised force ``J_anchor^T f_wire`` (Pinocchio's
   frame Jacobian of the anchor, constant, computed once);
2. the drive's friction from an :mod:`interact.friction` model stepped with the velocity
   held (default :class:`~interact.friction.LuGre`: break-away 2 N, Coulomb 1.7 N, seed
   003 sec 2), the optional cogging force (:class:`Cogging`) and the end stops;
3. ``a = ABA(q, v, f_motor + J^T f_wire - F_friction + F_cogging)`` (gravity is in
   Pinocchio's model), ``v+ = v + dt a``, ``q+ = q + dt v+``. The steps run compiled
   (:mod:`~interact.sim.haptic_kernel`, equal to the last bit) with the shipped hand,
   cogging and friction models, in Python with any other.

Sensors, both sampled every 1 ms (seed 003 sec 2) and held: the encoder (4 um counts,
:class:`~interact.sim.sensors.Encoders`) and the load cell (:class:`LoadCell`: tension
plus noise, clipped to its range, optional fault injector). Observation:
``"position"`` ((1,), m) and ``"load_cell"`` ((1,), N, positive when pulling; raw).
Command: the motor force on the slider along +z ((1,), N; negative pulls the wire
taut), clipped at the URDF's 15 N. More: docs/design/haptic-rig.md.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from interact.errors import ConfigurationError, check_nonnegative, check_positive, check_whole_steps
from interact.friction import FrictionModel, LuGre
from interact.robot import Robot
from interact.sim.effort import checked_effort
from interact.sim.haptic_kernel import (
    FRICTION_COEFFICIENTS,
    STATE_FIELDS,
    STATE_INPUTS,
    aba_terms,
    haptic_steps,
    pack_constants,
)
from interact.sim.sensors import Encoders
from interact.types import Command, Observation

__all__ = [
    "ENCODER_RESOLUTION",
    "Cogging",
    "HandTrajectory",
    "HapticRig",
    "LoadCell",
    "SimulatedHand",
    "rig_friction",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_PRISMATIC = frozenset(
    ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
)

ENCODER_RESOLUTION = 4e-6
"""One count of the slider's encoder (m), seed 003 sec 2."""

SAMPLE_PERIOD = 1e-3
"""Sampling of the encoder, the load cell and the controller (s), seed 003 sec 2."""


def rig_friction() -> LuGre:
    """Return the drive friction of the simulated rig: a LuGre model of the identified values.

    ``fs = 2 N`` (break-away) and ``fc = 1.7 N`` (Coulomb) are seed 003's identified
    values (sec 2). The rest are our choices: bristle stiffness ``sigma0 = 5e4 N/m``
    (a presliding range ``fs / sigma0 = 40 um``, ten encoder counts, plausible for the
    slider's polymer slide bearings); bristle damping ``sigma1 = 95 N s/m``, i.e.
    ``sqrt(sigma0 m)`` for the 0.18 kg slider, damping ratio 0.5 of the stuck mode as
    Canudas de Wit et al. (1995) choose it; Stribeck velocity ``vs = 5 mm/s``; viscous
    ``sigma2 = 0.5 N s/m``, "negligible" for the identification (under 0.03 N at
    5 cm/s) but 0.2 N at the experiment's 0.4 m/s, which no model-based compensator
    knows: it is one source of the direction-dependent force error of seed 003 Fig. 5.
    """
    return LuGre(sigma0=5.0e4, sigma1=95.0, sigma2=0.5, fc=1.7, fs=2.0, vs=5.0e-3)


@dataclass(frozen=True)
class Cogging:
    """Position-dependent cogging (detent) force of the permanent-magnet slider.

    ``F_cog(q) = amplitude sin(2 pi q / pitch + phase)`` (N, along +z). Seed 003 sec 2
    reports "approximately 1 N" and leaves it uncompensated; the 20 mm period is our
    choice (the order of a LinMot P01 slider's magnetic pitch).

    Attributes:
        amplitude: Peak force (N), >= 0.
        pitch: Spatial period (m), > 0.
        phase: Phase at q = 0 (rad).
    """

    amplitude: float = 1.0
    pitch: float = 0.02
    phase: float = 0.0

    def __post_init__(self) -> None:
        check_nonnegative("amplitude", self.amplitude)
        check_positive("pitch", self.pitch)
        if not np.isfinite(self.phase):
            raise ConfigurationError("phase", self.phase, "must be finite (rad)")

    def force(self, position: float) -> float:
        """Cogging force (N, along +z) at slider position ``position`` (m)."""
        return self.amplitude * math.sin(2.0 * math.pi * position / self.pitch + self.phase)


class HandTrajectory:
    """The user's hand as a position source: rest-to-rest minimum-jerk moves.

    Between consecutive waypoints ``(t_i, x_i)`` the hand follows the minimum-jerk
    profile ``x = x_i + (x_(i+1) - x_i) (10 s^3 - 15 s^4 + 6 s^5)``,
    ``s = (t - t_i) / (t_(i+1) - t_i)`` (Flash & Hogan 1985, the model of human
    point-to-point reaching), whose peak speed is ``1.875 |dx| / dt``; equal
    consecutive positions make a dwell. Before the first and after the last waypoint
    the hand rests.

    Args:
        times: Increasing waypoint times (s), at least one.
        positions: Hand positions in slider coordinates (m), one per time.

    Raises:
        ConfigurationError: Mismatched lengths, non-increasing times or NaN.
    """

    def __init__(self, times: Sequence[float], positions: Sequence[float]):
        t = np.asarray(times, dtype=float)
        x = np.asarray(positions, dtype=float)
        if t.ndim != 1 or t.size < 1 or t.shape != x.shape:
            raise ConfigurationError(
                "positions", x.shape, f"needs one position per time ({t.shape} times)"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise ConfigurationError("times/positions", "NaN", "must be finite")
        if np.any(np.diff(t) <= 0.0):
            raise ConfigurationError("times", times, "must be strictly increasing")
        self.times = t
        self.positions = x
        self._time_list = np.asarray(t, dtype=float).tolist()
        self._position_list = np.asarray(x, dtype=float).tolist()

    @classmethod
    def back_and_forth(
        cls,
        low: float,
        high: float,
        peak_speed: float,
        duration: float,
        rng: np.random.Generator,
        start: float = 0.3,
        spread: float = 0.25,
        dwell: float = 0.04,
    ) -> HandTrajectory:
        """Strokes between ``low`` and ``high`` (m), as a user exploring free space.

        Each stroke goes from one end of the range to a point near the other: its
        length is ``(1 - u spread)`` of the range and its peak speed ``(1 - u spread / 2)``
        of ``peak_speed`` (m/s), ``u`` uniform in [0, 1) from ``rng``; after each stroke
        the hand dwells up to ``dwell`` s (uniform). The hand rests at ``low`` until
        ``start`` s and keeps stroking until ``duration`` s.
        """
        check_positive("peak_speed", peak_speed)
        check_positive("duration", duration)
        if not high > low:
            raise ConfigurationError("high", high, f"must be > low={low}")
        span = high - low
        times, positions = [0.0, start], [low, low]
        going_up = True
        while times[-1] < duration:
            length = span * (1.0 - spread * rng.uniform())
            speed = peak_speed * (1.0 - 0.5 * spread * rng.uniform())
            target = low + length if going_up else high - length
            travel = abs(target - positions[-1])
            times.append(times[-1] + 1.875 * travel / speed)
            positions.append(target)
            rest = dwell * rng.uniform()
            if rest > 0.0:
                times.append(times[-1] + rest)
                positions.append(target)
            going_up = not going_up
        return cls(times, positions)

    def sample(self, t: float) -> tuple[float, float]:
        """Hand position (m) and velocity (m/s) at time ``t`` (s)."""
        times, positions = self._time_list, self._position_list
        if t <= times[0]:
            return positions[0], 0.0
        if t >= times[-1]:
            return positions[-1], 0.0
        i = bisect.bisect_right(times, t) - 1
        length = times[i + 1] - times[i]
        s = (t - times[i]) / length
        move = positions[i + 1] - positions[i]
        shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
        rate = 30.0 * s * s * (1.0 - s) * (1.0 - s) / length
        return positions[i] + move * shape, move * rate


@dataclass(frozen=True)
class SimulatedHand:
    """The user: a position source behind the compliance of finger pad and wire.

    ``T = k_h (x_h - q) + c_h (xdot_h - qdot)`` while the wire is stretched
    (``x_h > q``) and that is positive, else 0: the wire only pulls. Stiffness and
    damping are our choices for a relaxed fingertip pulled through a thimble (finger
    joints and pad in series with the stiff Kevlar wire): 500 N/m and 5 N s/m.

    Attributes:
        trajectory: Where the hand holds the thimble (slider coordinates, m).
        stiffness: ``k_h`` (N/m), > 0.
        damping: ``c_h`` (N s/m), >= 0.
    """

    trajectory: HandTrajectory
    stiffness: float = 500.0
    damping: float = 5.0

    def __post_init__(self) -> None:
        check_positive("stiffness", self.stiffness)
        check_nonnegative("damping", self.damping)

    def tension(self, t: float, position: float, velocity: float) -> float:
        """Wire tension (N) at time ``t`` with the slider at ``position`` m, ``velocity`` m/s."""
        hand_position, hand_velocity = self.trajectory.sample(t)
        stretch = hand_position - position
        if stretch <= 0.0:
            return 0.0
        return max(0.0, self.stiffness * stretch + self.damping * (hand_velocity - velocity))


@dataclass
class LoadCell:
    """The load cell on the slider: wire tension plus noise, clipped to its range.

    Defaults (our choices): a 20 N cell with 0.01 N (1 sigma) of noise, sampled every
    1 ms like the rest of the rig (seed 003 sec 2: 1 ms sampling).

    Args:
        period: Sample period (s).
        noise_std: Noise standard deviation (N), >= 0.
        measuring_range: Saturation of the reading (N), > 0.
        rng: Noise generator.
        corrupt: Optional fault injector ``(t, reading) -> reading`` (NaN, dropouts,
            spikes), applied after noise and clipping, for robustness tests.
    """

    period: float = SAMPLE_PERIOD
    noise_std: float = 0.01
    measuring_range: float = 20.0
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    corrupt: Callable[[float, float], float] | None = None

    def __post_init__(self) -> None:
        check_positive("period", self.period)
        check_nonnegative("noise_std", self.noise_std)
        check_positive("measuring_range", self.measuring_range)

    def sample(self, t: float, tension: float) -> float:
        """Return the reading (N) for the true wire tension ``tension`` (N) at time ``t``."""
        reading = tension + self.noise_std * float(self.rng.standard_normal())
        reading = min(max(reading, -self.measuring_range), self.measuring_range)
        if self.corrupt is not None:
            reading = float(self.corrupt(t, reading))
        return reading


class HapticRig:
    """The true plant of the one-finger wire haptic interface (seed 003, Fig. 1).

    Its hand, friction, cogging, stops and step are taken at construction (the compiled
    steps hold a copy of their coefficients): build a new rig to change them.

    Args:
        robot: The rig's model (``load_robot("linmot_haptic")``); the plant owns its own
            ``pin.Data``. Its one joint must be prismatic.
        hand: The simulated user.
        friction: Drive friction, any :class:`~interact.friction.FrictionModel`; default
            :func:`rig_friction` (LuGre). It receives the applied non-friction force, so
            the Karnopp model's stick branch works too.
        cogging: Cogging force, or None for none.
        q0: Initial slider position (m); default: where the wire carries
            ``initial_tension`` at the hand's initial position.
        initial_tension: Wire tension at the default ``q0`` (N), >= 0.
        physics_dt: Physics step (s); the encoder and load-cell periods must be whole
            multiples of it.
        encoder: The slider's encoder; default 4 um counts at 1 kHz.
        load_cell: The load cell; default :class:`LoadCell` ().
        anchor_frame: Frame where the wire is tied.
        pulley_frame: Frame of the pulley the wire runs to.
        stop_stiffness: End stops beyond the stroke limits (N/m), > 0.
        stop_damping: End-stop damping (N s/m), >= 0.

    Raises:
        ConfigurationError: A robot that is not one prismatic joint, a bad parameter,
            or a sensor period that is not a whole number of physics steps.
        ModelError: A missing frame.
    """

    def __init__(
        self,
        robot: Robot,
        hand: SimulatedHand,
        friction: FrictionModel | None = None,
        cogging: Cogging | None = None,
        q0: float | None = None,
        initial_tension: float = 0.0,
        physics_dt: float = 2e-4,
        encoder: Encoders | None = None,
        load_cell: LoadCell | None = None,
        anchor_frame: str = "wire_anchor",
        pulley_frame: str = "pulley",
        stop_stiffness: float = 1.0e5,
        stop_damping: float = 100.0,
    ):
        if robot.nv != 1 or robot.model.joints[1].shortname() not in _PRISMATIC:
            raise ConfigurationError("robot", robot.name, "must have one prismatic joint")
        self.robot = robot
        self.model = robot.model
        self.data = robot.make_data()
        self.hand = hand
        self.friction: FrictionModel = friction if friction is not None else rig_friction()
        step_values = getattr(self.friction, "step_values", None)
        self._friction_step = step_values if step_values is not None else self._step_friction
        self.cogging = cogging
        self.physics_dt = check_positive("physics_dt", physics_dt)
        self.encoder = encoder or Encoders(np.array([ENCODER_RESOLUTION]), period=SAMPLE_PERIOD)
        self.load_cell = load_cell or LoadCell()
        self.anchor_id = robot.frame_id(anchor_frame)
        self.pulley_world = robot.frame_position(robot.neutral(), pulley_frame)
        # One prismatic joint: the anchor's Jacobian (its world axis of travel) and the
        # generalised gravity force do not depend on q, so Pinocchio computes them once.
        zero = np.zeros(1)
        jacobian = pin.computeFrameJacobian(self.model, self.data, zero, self.anchor_id, _LWA)
        self._anchor_axis = np.asarray(jacobian, dtype=float).reshape(6, 1)[:3, 0].copy()
        self._anchor_at_zero = self.data.oMf[self.anchor_id].translation.copy()
        self._anchor_floats = self._anchor_at_zero.tolist()
        self._axis_floats = self._anchor_axis.tolist()
        self._pulley_floats = np.asarray(self.pulley_world, dtype=float).tolist()
        self._gravity = float(pin.computeGeneralizedGravity(self.model, self.data, zero)[0])
        self.force_limit = float(robot.torque_limits[0])
        self.stop_stiffness = check_positive("stop_stiffness", stop_stiffness)
        self.stop_damping = check_nonnegative("stop_damping", stop_damping)
        self._lower, self._upper = (float(v[0]) for v in robot.position_limits)
        self._steps_per_encoder = self._steps_per(self.encoder.period, "encoder.period")
        self._steps_per_load_cell = self._steps_per(self.load_cell.period, "load_cell.period")
        self._last_duration, self._last_steps = math.nan, 0
        self._constants = self._kernel_constants()
        self._state = np.zeros(len(STATE_FIELDS))  # the kernel's buffer
        self._encoder_io = np.zeros(1), np.zeros(2)  # the encoder's q and reading
        check_nonnegative("initial_tension", initial_tension)
        if q0 is None:
            q0 = hand.trajectory.sample(0.0)[0] - initial_tension / hand.stiffness
        self.reset(q0)

    def _steps_per(self, period: float, name: str) -> int:
        return check_whole_steps(name, period, self.physics_dt, "physics_dt")

    def _kernel_constants(self) -> np.ndarray | None:
        """Return the kernel's coefficients, or None if the rig must take the float path.

        The kernel knows the shipped hand, trajectory and cogging and the friction models
        of :data:`~interact.sim.haptic_kernel.FRICTION_COEFFICIENTS`, of exactly those
        types (a subclass may change what a step does).
        """
        hand, cogging = self.hand, self.cogging
        if (
            type(hand) is not SimulatedHand
            or type(hand.trajectory) is not HandTrajectory
            or not (cogging is None or type(cogging) is Cogging)
            or type(self.friction) not in FRICTION_COEFFICIENTS
        ):
            return None
        return pack_constants(
            self.physics_dt,
            aba_terms(self.model, self.data),
            self._gravity,
            (self._lower, self._upper, self.stop_stiffness, self.stop_damping),
            (self._anchor_floats, self._axis_floats, self._pulley_floats),
            hand,
            cogging,
            self.friction,
        )

    # ---------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Plant time (s)."""
        return self._time

    @property
    def position(self) -> float:
        """True slider position (m). For tests and metrics; controllers never see it."""
        return self._q

    @property
    def velocity(self) -> float:
        """True slider velocity (m/s)."""
        return self._v

    def reset(self, q0: float, v0: float = 0.0) -> Observation:
        """Put the slider at ``q0`` m moving at ``v0`` m/s, time 0, relaxed friction.

        Raises:
            ConfigurationError: ``q0`` outside the stroke, or ``q0`` or ``v0`` not finite.
        """
        if not self._lower <= q0 <= self._upper:
            raise ConfigurationError(
                "q0", q0, f"must lie in the stroke [{self._lower}, {self._upper}] m"
            )
        if not math.isfinite(v0):
            raise ConfigurationError("v0", v0, "must be finite (m/s)")
        self._q, self._v = float(q0), float(v0)
        self._time = 0.0
        self._step_index = 0
        self._applied = 0.0
        self._friction_state = tuple(self.friction.initial_state().tolist())
        self._friction_force = 0.0
        self._update_state()
        self._applied_cogging = self._cogging_force
        self._disturbance = -self._gravity + self._cogging_force
        position, _ = self.encoder.reset(np.array([self._q]), np.array([self._v]))
        self._position_meas = float(position[0])
        self._load_cell_meas = self.load_cell.sample(0.0, self._tension)
        self._fresh = {"position", "load_cell"}
        return self.observe()

    # ------------------------------------------------------------ interface

    def observe(self) -> Observation:
        """Return the held readings; ``fresh`` names those sampled since the last call."""
        observation = Observation(
            time=self._time,
            signals={
                "position": np.array([self._position_meas]),
                "load_cell": np.array([self._load_cell_meas]),
            },
            fresh=frozenset(self._fresh),
        )
        self._fresh = set()
        return observation

    def apply(self, command: Command) -> None:
        """Hold the motor force of ``command`` (N, along +z), clipped at the force limit.

        Raises:
            ControllerError: Wrong size or a non-finite force.
        """
        effort = checked_effort(command, 1, "the rig", limit=self.force_limit)
        self._applied = float(effort[0])

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` s (a whole number of physics steps).

        The steps up to each sensor sample go in one go (:meth:`_physics_steps`).

        Raises:
            ConfigurationError: ``duration`` is not a whole multiple (>= 1) of ``physics_dt``.
        """
        if duration != self._last_duration:
            self._last_steps = self._steps_per(duration, "duration")
            self._last_duration = duration
        encoder, load_cell = self._steps_per_encoder, self._steps_per_load_cell
        remaining = self._last_steps
        while remaining:
            k = self._step_index
            steps = min(remaining, encoder - k % encoder, load_cell - k % load_cell)
            self._physics_steps(steps)
            remaining -= steps
            self._sample()

    def truth(self) -> dict[str, float | np.ndarray]:
        """Return the true signals for logs and metrics (SI, forces along +z unless stated).

        ``q`` (shape (1,), for replays), ``position`` (m), ``velocity`` (m/s),
        ``tension`` (N: the wire tension, the force the user feels), ``motor_force``
        (N, applied after saturation), ``friction`` (N, the drive friction against the
        motion, positive along +v, mean over the last step), ``cogging`` (N, over the
        last step), ``disturbance`` (N: every force on the slider the controller does
        not command or measure: gravity, friction, cogging, end stops, summed along
        +z), ``hand_position`` (m), and,
        for the replay's force arrow, ``contact_point`` (the anchor, world [x, z], m)
        and ``contact_force`` (the wire's pull on the slider, world [x, z], N).
        """
        hand_position, _ = self.hand.trajectory.sample(self._time)
        anchor = self._anchor_world
        pull = [self._tension * d for d in self._wire_direction]
        return {
            "q": np.array([self._q]),
            "position": self._q,
            "velocity": self._v,
            "tension": self._tension,
            "motor_force": self._applied,
            "friction": self._friction_force,
            "cogging": self._applied_cogging,
            "disturbance": self._disturbance,
            "hand_position": hand_position,
            "contact_point": np.array([anchor[0], anchor[2]]),
            "contact_force": np.array([pull[0], pull[2]]),
        }

    # --------------------------------------------------------------- physics

    def _cogging_at(self, position: float) -> float:
        return 0.0 if self.cogging is None else self.cogging.force(position)

    def _update_state(self) -> None:
        """Wire tension and its generalised force, and cogging, at the current state."""
        q = self._q
        anchor = [a + q * e for a, e in zip(self._anchor_floats, self._axis_floats, strict=True)]
        towards = [p - a for p, a in zip(self._pulley_floats, anchor, strict=True)]
        length = math.sqrt(
            towards[0] * towards[0] + towards[1] * towards[1] + towards[2] * towards[2]
        )
        direction = [d / length for d in towards]
        self._anchor_world, self._wire_direction = anchor, direction
        self._tension = self.hand.tension(self._time, q, self._v)
        axis = self._axis_floats
        along = axis[0] * direction[0] + axis[1] * direction[1] + axis[2] * direction[2]
        self._wire_force = self._tension * along
        self._cogging_force = self._cogging_at(q)

    def _stop_force(self) -> float:
        beyond = min(self._q - self._lower, 0.0) + max(self._q - self._upper, 0.0)
        if beyond == 0.0:
            return 0.0
        return -(self.stop_stiffness * beyond + self.stop_damping * self._v)

    def _step_friction(
        self, state: tuple[float, ...], velocity: float, dt: float, applied: float
    ) -> tuple[tuple[float, ...], float]:
        """Step a friction model that has no float step through its array ``step``."""
        new, force = self.friction.step(np.array(state), velocity, dt, applied_force=applied)
        return tuple(np.asarray(new, dtype=float).ravel().tolist()), float(force)

    def _physics_step(self) -> None:
        """One step of the float path: the kernel's reference (tests/test_haptic_kernel.py)."""
        dt = self.physics_dt
        stop = self._stop_force()
        applied = self._applied + self._wire_force + self._cogging_force + stop
        self._friction_state, self._friction_force = self._friction_step(
            self._friction_state, self._v, dt, applied - self._gravity
        )
        self._applied_cogging = self._cogging_force
        self._disturbance = -self._gravity - self._friction_force + self._cogging_force + stop
        tau = np.array([applied - self._friction_force])
        acceleration = pin.aba(self.model, self.data, np.array([self._q]), np.array([self._v]), tau)
        self._v = self._v + dt * float(acceleration[0])
        self._q = self._q + dt * self._v
        self._step_index += 1
        self._time = self._step_index * dt
        self._update_state()

    def _physics_steps(self, steps: int) -> None:
        """Take ``steps`` physics steps: one compiled call, or the float path's steps."""
        constants = self._constants
        if constants is None:
            for _ in range(steps):
                self._physics_step()
            return
        state, friction_state = self._state, self._friction_state
        state[:STATE_INPUTS] = (
            self._q,
            self._v,
            self._applied,
            friction_state[0] if friction_state else 0.0,
            self._wire_force,
            self._cogging_force,
        )
        haptic_steps(constants, state, steps, self._step_index)
        (
            self._q,
            self._v,
            _,
            new_friction_state,
            self._wire_force,
            self._cogging_force,
            self._friction_force,
            self._applied_cogging,
            self._disturbance,
            self._tension,
            *wire,
        ) = state.tolist()
        self._anchor_world, self._wire_direction = wire[:3], wire[3:]
        if friction_state:
            self._friction_state = (new_friction_state,)
        self._step_index += steps
        self._time = self._step_index * self.physics_dt

    def _sample(self) -> None:
        """Sample the sensors that are due at this step (every one at its own period)."""
        if self._step_index % self._steps_per_encoder == 0:
            q, reading = self._encoder_io
            q[0] = self._q
            self.encoder.sample_into(q, reading)  # the quantised position, then the velocity
            self._position_meas = float(reading[0])
            self._fresh.add("position")
        if self._step_index % self._steps_per_load_cell == 0:
            self._load_cell_meas = self.load_cell.sample(self._time, self._tension)
            self._fresh.add("load_cell")
