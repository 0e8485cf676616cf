"""Batched trials of seed 000's gripper: N independent catches as arrays over the trials.

:class:`GripperTrials` takes a design, one :class:`~interact.sim.gripper_plant.GripperPlant`
and one controller (:class:`~interact.gripper.otoole.FuzzySlidingModeController` or
:class:`~interact.gripper.otoole.SlipPDController`), and what varies from trial to
trial: the object's mass and friction coefficients, the finger's inertia, the
controller's gains. :meth:`GripperTrials.run` runs every trial at once through the same
code as the scalar plant and controllers: the plant's compiled steps (eq 1-4 with
backlash, delay and LuGre) on each trial's coefficients in one call, and the eq 8
observer, the eq 15 surface and the law of eq 11-13 on arrays with one entry per
trial. :meth:`GripperTrials.trial` returns trial ``k`` as a scalar plant and
controller: :func:`interact.run` on them gives trial ``k`` of the batch (to 1e-9).

Per-trial metrics (:data:`METRICS`, those of ``otoole2010``): ``slip_mm`` (mm, at the
last control instant); ``peak_normal_force_n``, ``final_normal_force_n`` (N, the largest
``K dl`` and its mean over the last tenth); ``peak_finger_travel_mrad``;
``chatter_urad`` (RMS of the finger angle above 50 Hz over the 0.4 s after the release,
:func:`chatter_urad`); ``slip_settling_s`` (s, when the slip rate entered +-1 mm/s for
good; inf if never); ``dropped`` (1 if ``mu_s`` times the final normal force is below
``Mobj (alpha g + xddot_g)``); ``peak_torque_nm`` and ``saturated_fraction``.

The model has no random parts, so seeds do not enter. A batch refuses a base
acceleration that is a function of time and a sensor fault injector
(``SlipSensors.corrupt``); run those trials one by one with :func:`interact.run`.
Example and implementation notes: docs/design/otoole-gripper.md.
"""

from __future__ import annotations

import dataclasses
import time as wallclock
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import butter, sosfiltfilt

from interact.errors import ConfigurationError, check_positive, check_whole_steps
from interact.gripper.otoole import (
    Conditioner,
    FuzzySlidingModeController,
    RestPositionObserver,
    SlipPDController,
    sliding_mode_torque,
    slip_pd_torque,
)
from interact.sim.gripper_kernel import STATE_FIELDS, gripper_batch_steps, pack_constants
from interact.sim.gripper_plant import (
    _FLANK_EPS,
    _TIME_EPS,
    GripperPlant,
    GripperState,
    gripper_variant,
    model_constants,
    scaled_model,
    slip_drive_force,
)

__all__ = ["FSMC_SERIES", "METRICS", "SERIES", "GripperTrials", "TrialResults", "chatter_urad"]

FloatArray = NDArray[np.float64]
Controller = FuzzySlidingModeController | SlipPDController

METRICS = (
    "slip_mm",
    "peak_normal_force_n",
    "final_normal_force_n",
    "peak_finger_travel_mrad",
    "chatter_urad",
    "slip_settling_s",
    "dropped",
    "peak_torque_nm",
    "saturated_fraction",
)
"""The per-trial metrics of :meth:`GripperTrials.run` (see the module docstring)."""

SERIES = (
    "slip",
    "slip_rate",
    "normal_force",
    "finger_angle",
    "drive_angle",
    "applied_torque",
    "saturated",
    "effort",
)
"""The time series :meth:`GripperTrials.run` keeps on request: the truth of the same names
(m, m/s, N, rad, rad, N m; ``saturated`` 1.0 where the applied torque is at the motor's
limit, else 0.0) and the commanded torque ``effort`` (N m), at each control instant."""

FSMC_SERIES = ("rest_position", "slip_rate_gain")
"""The FSMC's diagnostics kept with the series (its ``ctrl.*`` of the same names): the eq 8
observer's rest position (rad) and the eq 15 slip-rate gain (rad/m), at each instant."""

CHATTER_CUTOFF_HZ = 50.0
CHATTER_WINDOW_S = 0.4
_CHATTER_PADDING = 15  # sosfiltfilt's default padding for a 4th-order filter (2 sections)
SETTLED_SLIP_RATE_M_PER_S = 1e-3
"""The band of ``slip_settling_s``: the slip rate within +-1 mm/s."""

_GAINS: dict[type, tuple[str, ...]] = {
    FuzzySlidingModeController: (
        "boundary_layer",
        "switching_gain",
        "linear_gains",
        "position_gain",
        "rate_gain",
        "torque_limit",
    ),
    SlipPDController: ("proportional_gain", "derivative_gain", "torque_limit"),
}


def chatter_urad(time: FloatArray, finger_angle: FloatArray, start: float) -> Any:
    """Return the chatter measure (urad): RMS of the finger angle above 50 Hz after ``start``.

    A 4th-order Butterworth high-pass at 50 Hz applied forwards and backwards (zero
    phase) at the series' sample rate, then the RMS over the 0.4 s from ``start`` (s):
    the ``otoole2010`` experiment's measure. ``finger_angle`` is one series (rad) or
    one column per trial (a float or an array over the trials is returned). NaN when
    the series is too short for the filter's padding (15 samples) or misses the window.
    """
    rate = 1.0 / float(np.median(np.diff(time)))
    sos = butter(4, CHATTER_CUTOFF_HZ, btype="highpass", fs=rate, output="sos")
    window = (time >= start) & (time < start + CHATTER_WINDOW_S)
    if len(time) <= _CHATTER_PADDING or not window.any():
        rms = np.full(np.shape(finger_angle)[1:], np.nan)  # too short to measure
    else:
        high = sosfiltfilt(sos, finger_angle, axis=0)
        rms = 1e6 * np.sqrt(np.mean(high[window] ** 2, axis=0))
    return float(rms) if np.ndim(rms) == 0 else rms


@dataclass(frozen=True)
class TrialResults:
    """What :meth:`GripperTrials.run` returns.

    Attributes:
        time: The control instants (s), ``(K,)``.
        metrics: Per-trial metrics by name (:data:`METRICS`), ``(N,)`` each.
        series: Time series by name (:data:`SERIES`, and :data:`FSMC_SERIES` for the
            FSMC), ``(K, N)`` each; empty unless asked for.
        wall_time_s: How long the run took (s).
    """

    time: FloatArray
    metrics: dict[str, FloatArray]
    series: dict[str, FloatArray]
    wall_time_s: float


class GripperTrials:
    """N independent trials of one gripper design, run at once as arrays over the trials.

    Per-trial values are 1-D arrays (or sequences) of length N; whatever is not given
    is the design's. N comes from them, or from ``n_trials`` when nothing varies.

    Args:
        plant: The design's plant (its robot, friction, parameters, sensors and a
            constant base motion); it is not run.
        controller: The design's controller, an FSMC or a PD (it is not run).
        object_mass_kg: ``Mobj`` per trial (kg), > 0.
        finger_inertia: ``Je`` per trial (kg m^2), > 0.
        mu_s: Static friction coefficient per trial (``mu_s >= mu_d``).
        mu_d: Dynamic (Coulomb) coefficient per trial, > 0.
        gains: Controller gains per trial by constructor name: for the FSMC
            ``boundary_layer``, ``switching_gain``, ``position_gain``, ``rate_gain``,
            ``torque_limit`` and ``linear_gains`` (shape ``(N, 3)``); for the PD
            ``proportional_gain``, ``derivative_gain``, ``torque_limit``. The
            constructor's checks apply to each trial's values.
        n_trials: N when nothing varies.

    Raises:
        ConfigurationError: Arrays of different lengths, no N, bad values (named with
            the trial), an unknown gain, a controller of another kind, or a design the
            batch cannot run (a base motion that is a function of time, a sensor fault
            injector).
    """

    def __init__(
        self,
        plant: GripperPlant,
        controller: Controller,
        *,
        object_mass_kg: ArrayLike | None = None,
        finger_inertia: ArrayLike | None = None,
        mu_s: ArrayLike | None = None,
        mu_d: ArrayLike | None = None,
        gains: Mapping[str, ArrayLike] | None = None,
        n_trials: int | None = None,
    ):
        if not isinstance(plant, GripperPlant):
            raise ConfigurationError("plant", plant, "must be a GripperPlant")
        if type(controller) not in _GAINS:
            raise ConfigurationError(
                "controller", controller, "must be a FuzzySlidingModeController or SlipPDController"
            )
        if not plant.base_motion.is_constant:
            raise ConfigurationError(
                "plant", "base_acceleration(t)", "a batch needs a constant base motion"
            )
        if plant.sensors.corrupt is not None:
            raise ConfigurationError(
                "plant.sensors.corrupt",
                plant.sensors.corrupt,
                "a batch runs no fault injector; run such trials with interact.run",
            )
        self.plant = plant
        self.controller = controller
        gains = dict(gains or {})
        valid = _GAINS[type(controller)]
        for name in gains:
            if name not in valid:
                raise ConfigurationError(
                    "gains", name, f"must name gains of {type(controller).__name__}: {valid}"
                )
        varying: dict[str, FloatArray] = {}
        for name, values in (
            ("object_mass_kg", object_mass_kg),
            ("finger_inertia", finger_inertia),
            ("mu_s", mu_s),
            ("mu_d", mu_d),
            *gains.items(),
        ):
            if values is not None:
                varying[name] = _per_trial(name, values, 2 if name == "linear_gains" else 1)
        lengths = {name: len(values) for name, values in varying.items()}
        if n_trials is not None:
            lengths["n_trials"] = _count(n_trials)
        if not lengths:
            raise ConfigurationError("n_trials", None, "is needed when no parameter varies")
        if len(set(lengths.values())) != 1:
            raise ConfigurationError("per-trial values", lengths, "must all have one length N")
        self.n_trials = next(iter(lengths.values()))
        self._varying = varying
        self._gain_names = tuple(name for name in valid if name in gains)
        self._constants = self._plant_constants()
        self._gains = self._controller_gains()

    # ------------------------------------------------------------ the scalar twin

    def trial(self, k: int) -> tuple[GripperPlant, Controller]:
        """Return trial ``k`` as a scalar plant and controller, for :func:`interact.run`.

        Raises:
            ConfigurationError: ``k`` outside ``[0, N)``.
        """
        if not (isinstance(k, (int, np.integer)) and 0 <= k < self.n_trials):
            raise ConfigurationError("k", k, f"must be a trial index in [0, {self.n_trials})")
        design, v = self.plant, self._varying
        robot = design.robot
        inertia, mass = self._value("finger_inertia", k), self._value("object_mass_kg", k)
        if inertia is not None or mass is not None:
            robot = gripper_variant(robot, inertia, mass)
        motion = design.base_motion
        plant = GripperPlant(
            robot,
            self._friction(k),
            design.parameters,
            design.sensors,
            base_acceleration=motion.acceleration,
            base_rotation=motion.rotation,
        )
        overrides = {name: v[name][k] for name in self._gain_names}
        return plant, _controller_like(self.controller, overrides)

    def _value(self, name: str, k: int) -> float | None:
        values = self._varying.get(name)
        return None if values is None else float(values[k])

    def _friction(self, k: int) -> Any:
        friction = self.plant.friction
        mu_d, mu_s = self._value("mu_d", k), self._value("mu_s", k)
        return dataclasses.replace(
            friction,
            mu_c=friction.mu_c if mu_d is None else mu_d,
            mu_s=friction.mu_s if mu_s is None else mu_s,
        )

    # ------------------------------------------------------------ per-trial numbers

    def _plant_constants(self) -> Any:
        """Return the design's GripperConstants with per-trial arrays where trials differ."""
        design, v = self.plant, self._varying
        constants = design.constants
        n = self.n_trials
        self._drive: Any = design.truth()["slip_drive_force"]
        replaced: dict[str, Any] = {}
        names = [name for name in ("finger_inertia", "object_mass_kg") if name in v]
        if names:
            keys = np.column_stack([v[name] for name in names])
            unique, index = np.unique(keys, axis=0, return_inverse=True)
            values = np.empty((len(unique), 3))
            for row, key in enumerate(unique):
                scale = dict(zip(names, (float(x) for x in key), strict=True))
                # The design's own model carries the base's effective gravity.
                model = scaled_model(
                    design.model, scale.get("finger_inertia"), scale.get("object_mass_kg")
                )
                data = model.createData()
                found = model_constants(model, data)
                values[row] = (
                    found.finger_inertia,
                    found.object_mass,
                    slip_drive_force(model, data),
                )
            index = index.reshape(-1)
            replaced["finger_inertia"] = values[index, 0]
            replaced["object_mass"] = values[index, 1]
            self._drive = values[index, 2]
        if "mu_s" in v or "mu_d" in v:
            sigma0, sigma1, sigma2, mu_c, mu_s, vs = constants.friction
            pairs = np.column_stack(
                [v.get("mu_d", np.full(n, mu_c)), v.get("mu_s", np.full(n, mu_s))]
            )
            for k in np.unique(pairs, axis=0, return_index=True)[1]:
                self._friction(int(k))  # NormalLoadLuGre's checks, once per distinct pair
            replaced["friction"] = (
                sigma0,
                sigma1,
                sigma2,
                pairs[:, 0].copy(),
                pairs[:, 1].copy(),
                vs,
            )
        return constants._replace(**replaced)

    def _controller_gains(self) -> Any:
        """Return the design's gains, per-trial arrays checked row by row by the constructor."""
        names, v = self._gain_names, self._varying
        template = self.controller
        if names:
            rows = np.column_stack([v[name].reshape(self.n_trials, -1) for name in names])
            for k in np.unique(rows, axis=0, return_index=True)[1]:
                _controller_like(template, {name: v[name][k] for name in names})
        if isinstance(template, FuzzySlidingModeController):
            gains = template.gains
            replaced: dict[str, Any] = {name: v[name] for name in names if name != "linear_gains"}
            if "linear_gains" in v:
                replaced["linear_gains"] = tuple(v["linear_gains"][:, i].copy() for i in range(3))
            return gains._replace(**replaced)
        return tuple(
            v[name] if name in v else getattr(template, name)
            for name in ("proportional_gain", "derivative_gain", "torque_limit")
        )

    # ------------------------------------------------------------------- the run

    def run(
        self, duration: float, control_period: float, keep_series: bool = False
    ) -> TrialResults:
        """Run every trial for ``duration`` s with the controller every ``control_period`` s.

        As :func:`interact.run` would run each: the plant from its reset state, the
        controller reset on the first observation, ``K = round(duration /
        control_period)`` periods, metrics on the truth at each control instant.

        Args:
            duration: Length of each trial (s).
            control_period: The controller's period (s), a whole number of physics steps.
            keep_series: Also return the time series of :data:`SERIES` (and, for the
                FSMC, of :data:`FSMC_SERIES`).

        Raises:
            ConfigurationError: A duration or a period out of range (a period that is not
                a whole number of physics steps, a duration under two periods).
        """
        started = wallclock.perf_counter()
        check_positive("duration", duration)
        check_positive("control_period", control_period)
        design = self.plant
        p = design.parameters
        h = p.physics_step_s
        substeps = check_whole_steps("control_period", control_period, h, "physics_step_s")
        periods = int(round(duration / control_period))
        if periods < 2:
            raise ConfigurationError(
                "duration", duration, f"must cover two control periods ({control_period} s) or more"
            )
        n = self.n_trials
        c = self._constants
        every = design.sensors.period_s
        every_steps = None if every is None else int(round(every / h))
        state = _reset_state(p, c, self._drive, n)
        physics = _BatchPhysics(c, n, h)
        pending: deque[tuple[float, Any]] = deque()
        readings = _sense(design, state)
        law = (
            _BatchSlidingMode(self.controller, self._gains, readings)
            if isinstance(self.controller, FuzzySlidingModeController)
            else _BatchLaw(self.controller, self._gains, readings)
        )
        time = np.array([(k * substeps) * h for k in range(periods)])
        tail = time >= time[-1] - 0.1 * (time[-1] - time[0])
        record = _Record(periods, n, keep_series, isinstance(law, _BatchSlidingMode))
        step_index = 0
        fresh = True
        for k in range(periods):
            t = step_index * h
            u = law.step(t, readings if fresh else None)
            record.take(k, c, state, u, bool(tail[k]), law)
            pending.append((t + c.output_delay, u))
            fresh = False
            done = 0
            while done < substeps:  # in runs of steps up to each sensor sample
                steps = substeps - done
                if every_steps is not None:
                    steps = min(steps, every_steps - step_index % every_steps)
                state = physics.steps(state, pending, step_index, steps)
                step_index, done = step_index + steps, done + steps
                if every_steps is not None and step_index % every_steps == 0:
                    readings, fresh = _sense(design, state), True
            if every_steps is None:
                readings, fresh = _sense(design, state), True
        metrics = record.metrics(time, c, self._drive, p.release_time_s, int(tail.sum()))
        return TrialResults(time, metrics, record.series(), wallclock.perf_counter() - started)


# --------------------------------------------------------------------- helpers


def _per_trial(name: str, values: ArrayLike, ndim: int) -> FloatArray:
    array = np.array(values, dtype=float)
    shape_ok = array.ndim == ndim and (ndim == 1 or array.shape[1] == 3)
    if not shape_ok or len(array) == 0:
        wanted = "(N,)" if ndim == 1 else "(N, 3)"
        raise ConfigurationError(
            name, np.shape(values), f"must be per-trial values of shape {wanted}"
        )
    if not np.all(np.isfinite(array)):
        k = int(np.flatnonzero(~np.isfinite(array).reshape(len(array), -1).all(axis=1))[0])
        raise ConfigurationError(f"{name}[{k}]", array[k], "must be finite")
    return array


def _count(n: int) -> int:
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ConfigurationError("n_trials", n, "must be an integer >= 1")
    return int(n)


def _controller_like(template: Controller, overrides: Mapping[str, Any]) -> Controller:
    """Build a controller of the template's kind and settings with some gains replaced."""
    values = {name: overrides.get(name, getattr(template, name)) for name in _GAINS[type(template)]}
    if "linear_gains" in values:
        values["linear_gains"] = tuple(float(g) for g in values["linear_gains"])
    if isinstance(template, FuzzySlidingModeController):
        controller = FuzzySlidingModeController(
            nominal=template.nominal,
            surface=template.surface,
            observer_pole=template.observer.pole,
            conditioning=template.conditioning,
            **values,
        )
        controller.observer = RestPositionObserver(
            template.nominal, template.observer.pole, template.observer.gain
        )
        return controller
    return SlipPDController(conditioning=template.conditioning, **values)


def _reset_state(p: Any, c: Any, drive: Any, n: int) -> GripperState:
    """Return the held grasp of :meth:`GripperPlant.reset` for every trial."""
    finger = p.contact_angle_rad + p.initial_contact_force_n / (
        p.contact_stiffness_n_per_m * c.contact_radius
    )
    zeros = np.zeros(n)
    return GripperState(
        drive_angle=np.full(n, finger + 0.5 * p.backlash_rad),
        drive_rate=zeros,
        finger_angle=np.full(n, finger),
        finger_rate=zeros,
        slip=zeros,
        slip_rate=zeros,
        slip_acceleration=zeros,
        bristle=zeros,
        friction_force=zeros,
        torque=zeros,
        drive_force=zeros + drive,
    )


class _BatchPhysics:
    """Every trial's physics steps in one compiled call (:func:`gripper_batch_steps`).

    The steps are the scalar plant's (:mod:`~interact.sim.gripper_kernel`, equal to
    :func:`~interact.sim.gripper_plant.gripper_physics_step` on floats to the last bit),
    each trial on its own coefficients.
    """

    def __init__(self, c: Any, n: int, h: float):
        rows = [
            pack_constants(_trial_constants(c, k), _TIME_EPS, _FLANK_EPS, (0, 0, 0))
            for k in range(n)
        ]
        self.constants = np.array(rows)
        self.buffer = np.empty((len(STATE_FIELDS), n))
        self.h = h

    def steps(
        self, s: GripperState, pending: deque[tuple[float, Any]], first: int, steps: int
    ) -> GripperState:
        """Return the state after ``steps`` steps from step ``first``, taking due commands.

        ``pending`` holds ``(due time (s), torques (N m))`` in time order; at each step's
        start the newest command due acts (Table 2's output delay), as in the plant.
        """
        commands = np.full((steps, self.buffer.shape[1]), np.nan)
        for i in range(steps):
            t = (first + i) * self.h
            while pending and pending[0][0] <= t + _TIME_EPS:
                commands[i] = pending.popleft()[1]
        for row, name in enumerate(STATE_FIELDS):
            self.buffer[row] = getattr(s, name)
        gripper_batch_steps(self.constants, self.buffer, commands, first, self.h)
        after = self.buffer.copy()  # the state's arrays outlive the next call
        return GripperState(**dict(zip(STATE_FIELDS, after, strict=True)))


def _trial_constants(c: Any, k: int) -> Any:
    """Return trial ``k``'s coefficients (floats) from ``c`` (floats or per-trial arrays)."""

    def pick(value: Any) -> Any:
        return float(value[k]) if isinstance(value, np.ndarray) else value

    return c._replace(
        **{
            name: tuple(map(pick, value)) if isinstance(value, tuple) else pick(value)
            for name, value in c._asdict().items()
        }
    )


def _sense(plant: GripperPlant, s: GripperState) -> dict[str, FloatArray]:
    """One sample of :class:`~interact.sim.gripper_plant.SlipSensors`, for every trial."""
    sensors = plant.sensors
    readings = {
        "finger_angle": _quantise(s.finger_angle, sensors.angle_resolution_rad),
        "slip": _quantise(s.slip, sensors.slip_resolution_m),
    }
    if sensors.rates:
        readings["finger_rate"] = s.finger_rate
        readings["slip_rate"] = s.slip_rate
    return readings


def _quantise(values: FloatArray, step: float) -> FloatArray:
    """:func:`interact.sim.sensors.quantise` on arrays (round half to even, as it)."""
    return step * np.rint(values / step) if step > 0.0 else values


class _BatchLaw:
    """The controller's front end and law on arrays over the trials (the PD's, by default)."""

    def __init__(self, template: Controller, gains: Any, readings: Mapping[str, FloatArray]):
        self.template = template
        self.gains = gains
        self.front = Conditioner(template.conditioning, readings, 0.0, np)

    def step(self, t: float, readings: Mapping[str, FloatArray] | None) -> Any:
        """Return every trial's torque command at ``t`` (N m); ``readings`` when fresh."""
        front = self.front
        if readings is not None and t > front.time:
            front.advance(t, readings)
        return self._torque(t)

    def _torque(self, t: float) -> Any:
        kp, kd, limit = self.gains
        front = self.front
        return slip_pd_torque(np, kp, kd, limit, front.slip_rate, front.slip_acceleration)


class _BatchSlidingMode(_BatchLaw):
    """The FSMC's front end, eq 8 observer, eq 15 surface and eq 11-13 law on arrays."""

    def __init__(
        self,
        template: FuzzySlidingModeController,
        gains: Any,
        readings: Mapping[str, FloatArray],
    ):
        super().__init__(template, gains, readings)
        self.surface = template.surface
        observer = template.observer
        self.observer = RestPositionObserver(template.nominal, observer.pole, observer.gain)
        self.observer.reset(self.front.finger_angle)
        self.time = 0.0
        self.rest_position: Any = self.observer.rest_position
        self.slip_rate_gain: Any = np.nan

    def _torque(self, t: float) -> Any:
        front, observer = self.front, self.observer
        dt = max(t - self.time, 0.0)
        self.time = t
        rest = (
            observer.update(front.slip_rate, front.slip_acceleration, front.finger_angle, dt)
            if dt > 0.0
            else observer.rest_position
        )
        gain = self.surface.slip_rate_gain(front.slip, front.slip_rate)
        self.rest_position, self.slip_rate_gain = rest, gain
        *_, u = sliding_mode_torque(
            np, self.gains, front.slip_rate, front.finger_angle, front.finger_rate, rest, gain
        )
        return u


class _Record:
    """What the metrics need from each control instant, and the series asked for."""

    def __init__(self, periods: int, n: int, keep: bool, sliding_mode: bool):
        self.keep = keep
        names = (SERIES + FSMC_SERIES if sliding_mode else SERIES) if keep else ("finger_angle",)
        self._series = {name: np.empty((periods, n)) for name in names}
        self.peak_force = np.full(n, -np.inf)
        self.tail_force = np.zeros(n)
        self.peak_angle = np.full(n, -np.inf)
        self.peak_torque = np.zeros(n)
        self.saturated = np.zeros(n)
        self.last_outside = np.full(n, -1)
        self.slip = np.zeros(n)
        self.slip_rate = np.zeros(n)

    def take(self, k: int, c: Any, s: GripperState, u: Any, tail: bool, law: _BatchLaw) -> None:
        normal = c.stiffness * np.maximum(
            c.contact_radius * (s.finger_angle - c.contact_angle), 0.0
        )
        np.maximum(self.peak_force, normal, out=self.peak_force)
        if tail:
            self.tail_force += normal
        np.maximum(self.peak_angle, s.finger_angle, out=self.peak_angle)
        torque = np.abs(s.torque)
        np.maximum(self.peak_torque, torque, out=self.peak_torque)
        saturated = torque >= c.torque_limit
        self.saturated += saturated
        outside = np.abs(s.slip_rate) > SETTLED_SLIP_RATE_M_PER_S
        self.last_outside[outside] = k
        self.slip, self.slip_rate = s.slip, s.slip_rate
        series = self._series
        series["finger_angle"][k] = s.finger_angle
        if self.keep:
            series["slip"][k] = s.slip
            series["slip_rate"][k] = s.slip_rate
            series["normal_force"][k] = normal
            series["drive_angle"][k] = s.drive_angle
            series["applied_torque"][k] = s.torque
            series["saturated"][k] = saturated
            series["effort"][k] = u
            if isinstance(law, _BatchSlidingMode):
                series["rest_position"][k] = law.rest_position
                series["slip_rate_gain"][k] = law.slip_rate_gain

    def metrics(
        self, time: FloatArray, c: Any, drive: Any, release: float, tail_count: int
    ) -> dict[str, Any]:
        angle = self._series["finger_angle"]
        final_force = self.tail_force / tail_count
        mu_s = c.friction[4]
        last = len(time) - 1
        settled_at = time[np.minimum(self.last_outside + 1, last)]
        settled_at = np.where(self.last_outside < 0, time[0], settled_at)
        settling = np.where(np.abs(self.slip_rate) > SETTLED_SLIP_RATE_M_PER_S, np.inf, settled_at)
        return {
            "slip_mm": 1e3 * self.slip,
            "peak_normal_force_n": self.peak_force,
            "final_normal_force_n": final_force,
            "peak_finger_travel_mrad": 1e3 * (self.peak_angle - angle[0]),
            "chatter_urad": chatter_urad(time, angle, release),
            "slip_settling_s": settling,
            "dropped": (mu_s * final_force < drive).astype(float),
            "peak_torque_nm": self.peak_torque,
            "saturated_fraction": self.saturated / len(time),
        }

    def series(self) -> dict[str, FloatArray]:
        return self._series if self.keep else {}
