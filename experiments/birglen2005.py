"""Birglen & Gosselin 2005: fuzzy force control and slip reflex of the underactuated MARS finger.

Seed 002 ("Fuzzy Enhanced Control of an Underactuated Finger Using Tactile and
Position Sensors", ICRA 2005) on the simulated finger of
:mod:`interact.sim.underactuated_finger` (Pinocchio phalanges, tendon transmission with
springs and limits, almost non-backdrivable drive, eight FSR taxels with the eq 3-6
board), controlled from its sensors only by :mod:`interact.gripper.birglen`. The hand
holds a bottle from the side (finger plane horizontal, the bottle's axis vertical).
Cases: ``release`` (constant-torque closing, then zero torque: the drive's friction keeps
"almost 50 %" of the grasp force, sec IV-B); ``step_test`` (the open-loop torque step
that tunes the PID); ``fuzzy`` and ``pid`` (Fig. 6's square-wave force command, the
fuzzy controller in the complete scheme of Fig. 8 with the slip reflex armed, the PID
the baseline); ``small_step_fuzzy`` and ``small_step_pid`` (a 1 N correction, smaller
than the drive's stick-slip step; metrics only); ``slip_reflex`` and
``slip_no_reflex`` (Fig. 7: the arm jerks the hand upward, the tapered bottle slips
and the phalanx forces drop at a constant torque, sec IV-C; with and without the
10 % reflex, and when not ``quick`` for two more jerk amplitudes); ``deformation``
(the bottle's surface slowly recedes: the reflex must not fire); ``pinch`` (a light
pinch of an egg's 44 mm section by the distal phalanx, the precision range, sec V,
Fig. 9).

Why each choice below and the findings in full: docs/experiments/birglen2005.md.

Parameters and sources:
    Finger, transmission, springs, drive friction, skin: the defaults of
        :mod:`interact.sim.underactuated_finger` and ``urdf/mars_finger.urdf`` (our
        choices where the paper is silent; the drive's friction ``Fc = 0.3``,
        ``Fs = 0.4 N m`` sized after sec IV-B's "almost 50 %").
    FSR calibration: eq 4 (``p1 = 0.89``, ``q1 = -1.18`` distal; ``6.95``, ``-4.51``
        otherwise), the board's ranges 0-2 / 0-10 kg (sec III; distal 0-1 / 0-5 kg, our
        choice), the power-grasp range (``mu = 1``) for the bottle, the precision range
        (``mu = 0``) for the pinch; gains ``G = 1`` (eq 5) against a 5 % spread of the
        devices.
    Control: 1 kHz loop and sampling (sec IV-B), eq 8's 4-sample average, eq 9's
        50-sample derivative, the 4th-order elliptic filter of sec III (40 Hz, about
        10 ms of lag: "inferior to 20 ms"), min AND and centroid (sec IV-B); membership
        functions and rules: :func:`interact.gripper.birglen.force_fuzzy_system` (our
        reading of Fig. 4-5, which print no numbers).
    Square wave: 4 N <-> 10 N of taxel force (our choice: light power grasps within
        the 0-10 kg range), half period 2 s (1.5 s with ``quick``), after 0.8 s of
        closing at 0.8 N m and 1 s at 4 N.
    PID: tuned as a practitioner would, from the ``step_test`` response (a torque step
        0.7 -> 0.9 N m on the closed finger): gain ``k``, time constant ``tau`` and
        dead time ``theta`` by Smith's two-point method (28 % and 63 % times), then the
        IMC-PID rule for a first-order-plus-dead-time process (Rivera, Morari &
        Skogestad 1986): ``Kc = (tau + theta/2) / (k (lambda + theta/2))``,
        ``tau_I = tau + theta/2``, ``tau_D = tau theta / (2 tau + theta)``, with the
        closed-loop time constant ``lambda = t_r / 2.2`` chosen so that its nominal
        10-90 % rise time equals the fuzzy controller's measured one ``t_r``. Derivative
        on the measured force (eq 9), conditional-integration anti-windup, bumpless
        start at the closing torque.
    Slip episode: a 0.5 kg bottle, radius 35 mm at the finger, centred at (50, 45) mm
        in the finger's base frame, where the closing finger wraps it, a 1 deg draft (our
        choice: a moulded bottle's), skin friction mu_s 0.6 / mu_c 0.45 with seed
        000's LuGre bristles; closed at 0.7 N m for 1 s (about 7 N; the bottle let go
        at 0.85 s, once wrapped), then held at the force the sensors measure then
        (sweep: also 0.5 N lower, which lowers the torque); upward base acceleration
        of 4 m/s^2 for 0.3 s with 30 ms cosine ramps (sweep: 3 and 6 m/s^2).
        Detector (our choice, the paper gives none): a drop of at least 3 % and
        0.1 N within 30 ms, no torque decrease beyond 5e-3 N m and no motion
        (encoder 2e-4 rad, potentiometers 2e-3 rad) within 80 ms.
    Deformation: the surface recedes by 0.3 mm along a cosine ramp over 2 s (our
        choice).
    Pinch: egg section of radius 22 mm where the straight finger's distal phalanx
        meets it at 25 deg (our choice), closed at 0.6 N m (the impact leaves about
        2.2 N), then held at 3 N.
    Seeds (5 with --quick, 20 without) draw the sensors of every case: each FSR
        device's sensitivity ``p1`` within +-5 % (what eq 5's gain ``G`` is there to
        tune out; the controllers keep the nominal calibration), the board's 5 mV of
        electrical noise and the potentiometers' 5e-4 rad (the defaults of
        :mod:`interact.sim.fsr` and :class:`FingerSensors`), one board for every case
        of the seed.
    Claims: each paper claim must hold on >= 80 % of the seeds.

What the simulation shows (seeds 0-19 full, 0-9 quick): every claim holds on every
seed. The release keeps 56 % of a 10.2 N grasp. Over the square wave the fuzzy
controller overshoots by at most 1.5 % against the PID's 12.6-19.1 % and holds its
plateaus still (the PID hunts by 1.5-2.0 N in the drive's stick-slip limit cycle). The
reflex fires 58-63 ms after the jerk and cuts the slip to 0.11-0.13 of the slip without
it; it never fires on the wave's steps nor on the deformation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from interact.experiments._plotting import legend_below, new_figure

from interact.experiment import (
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.gripper.birglen import (
    FuzzyForceController,
    GraspForceEstimator,
    PIDForceController,
    SlipDetector,
    SlipReflexController,
    TactileCalibration,
    square_wave,
)
from interact.log import Log
from interact.loop import run as run_loop
from interact.robot import Robot, load_robot
from interact.sim.obstacles import Disk, Environment
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    Cylinder,
    FingerSensors,
    GraspedObject,
    UnderactuatedFinger,
    mars_skin,
)
from interact.types import Command, Controller, Observation

NAME = "birglen2005"

BOTTLE = Cylinder((0.05, 0.045), 0.035)
BOTTLE_TAPER_RAD = math.radians(1.0)
PINCH_EGG = Cylinder((0.0874, 0.1115), 0.022)
# Square wave (Fig. 6): closing, then 4 N <-> 10 N.
WAVE_CLOSING = (0.8, 0.8)  # torque (N m), duration (s)
LOW_N, HIGH_N = 4.0, 10.0
# Holding the bottle (Fig. 7): closing, then hold the closing force.
HOLD_CLOSING = (0.7, 1.0)
BOTTLE_RELEASE_S = 0.85  # let go once wrapped; force control starts at 1 s
LOWER_HOLD_N = 0.5
BOTTLE_MASS_KG = 0.5
PULSE_M_S2 = 4.0
PULSE_SWEEP_M_S2 = (3.0, 6.0)
PULSE_START_S, PULSE_LENGTH_S, PULSE_RAMP_S = 2.2, 0.3, 0.03
DEFORMATION_M, DEFORMATION_START_S, DEFORMATION_S = 3e-4, 1.5, 2.0
# Pinch (sec V, Fig. 9).
PINCH_CLOSING = (0.6, 0.6)
PINCH_N = 3.0
STEP_TEST = (0.7, 0.9)
SMALL_STEP_N = 8.0


# ----------------------------------------------------------------- the parts


def _finger(
    robot: Robot,
    grasped: GraspedObject,
    seed: int,
    power_grasp: bool = True,
    base_acceleration: Any = (0.0, 0.0, 0.0),
) -> UnderactuatedFinger:
    sensors = FingerSensors(mars_skin(robot, power_grasp=power_grasp), seed=seed)
    return UnderactuatedFinger(
        robot,
        grasped,
        sensors=sensors,
        base_rotation=HORIZONTAL_FINGER,
        base_acceleration=base_acceleration,
    )


def _bottle(release_s: float, deformation: Callable[[float], float] | None = None) -> GraspedObject:
    return GraspedObject(
        BOTTLE,
        mass_kg=BOTTLE_MASS_KG,
        taper_rad=BOTTLE_TAPER_RAD,
        deformation=deformation,
        release_time_s=release_s,
    )


def _close(plant: UnderactuatedFinger, closing: tuple[float, float]) -> None:
    """Close the finger before force control: a constant torque, open loop."""
    plant.apply(Command(np.array([closing[0]])))
    plant.advance(closing[1])


def _estimator(plant: UnderactuatedFinger) -> GraspForceEstimator:
    """Build a controller's own estimator, from the nominal calibration of the layout."""
    return GraspForceEstimator(TactileCalibration(plant.sensors.skin), plant.sensors.period_s)


def _fuzzy(
    plant: UnderactuatedFinger, reference: Any, closing_torque: float, reflex: bool = True
) -> Controller:
    force = FuzzyForceController(reference, _estimator(plant), initial_torque_nm=closing_torque)
    if not reflex:
        return force
    return SlipReflexController(force, SlipDetector(plant.sensors.period_s))


def _measured(plant: UnderactuatedFinger) -> float:
    """Return the grasp force the sensors report now (eq 8 on one sample), N."""
    return _estimator(plant).reset(plant.observe()).measured


def _smooth(t: float, start: float, length: float) -> float:
    s = min(max((t - start) / length, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)


def _pulse(amplitude: float) -> Callable[[float], tuple[float, float, float]]:
    """Return the arm's upward jerk: world +z acceleration, cosine ramps (m/s^2)."""

    def acceleration(t: float) -> tuple[float, float, float]:
        rise = _smooth(t, PULSE_START_S, PULSE_RAMP_S)
        fall = _smooth(t, PULSE_START_S + PULSE_LENGTH_S - PULSE_RAMP_S, PULSE_RAMP_S)
        return (0.0, 0.0, amplitude * (rise - fall))

    return acceleration


# ------------------------------------------------------------------ metrics


def _square_wave_metrics(log: Log, start: float, half_period: float) -> dict[str, float]:
    """Rise time, overshoot and steady oscillation of each step after the first plateau.

    The force is the true sum of the pads' forces (the regulated quantity, noise-free).
    Overshoot: largest excursion beyond the new target, in % of the step. Steady
    oscillation: peak-to-peak over the plateau's second half; steady error: mean
    ``|F - F_d|`` there. Rise time: 10 % to 90 % of the step.
    """
    t, force = log.time, log["true.sensed_force"]
    steps = int(round((t[-1] + 1e-9 - start) / half_period))
    rise, overshoot, oscillation, error = [], [], [], []
    for k in range(steps):
        t0 = start + k * half_period
        new, old = (HIGH_N, LOW_N) if k % 2 == 0 else (LOW_N, HIGH_N)
        step = new - old
        plateau = (t >= t0) & (t < t0 + half_period)
        f, tp = force[plateau], t[plateau]
        progress = (f - old) / step
        t10 = tp[np.argmax(progress >= 0.1)] if np.any(progress >= 0.1) else math.inf
        t90 = tp[np.argmax(progress >= 0.9)] if np.any(progress >= 0.9) else math.inf
        rise.append(t90 - t10)
        overshoot.append(100.0 * max(0.0, float(np.max((f - new) * np.sign(step)))) / abs(step))
        second = tp >= t0 + 0.5 * half_period
        oscillation.append(float(np.ptp(f[second])))
        error.append(float(np.mean(np.abs(f[second] - new))))
    return {
        "rise_time_s": float(np.mean(rise)),
        "overshoot_pct": float(np.mean(overshoot)),
        "max_overshoot_pct": float(np.max(overshoot)),
        "steady_oscillation_n": float(np.mean(oscillation)),
        "max_steady_oscillation_n": float(np.max(oscillation)),
        "steady_error_n": float(np.mean(error)),
        "palpations": float(_reversals(force[t >= start], 0.3)),
        "slip_events": _events(log),
    }


def _reversals(values: np.ndarray, hysteresis: float) -> int:
    """Direction reversals of a signal, ignoring moves smaller than ``hysteresis``."""
    count, direction, anchor = 0, 0, float(values[0])
    for value in values[1:]:
        move = float(value) - anchor
        if direction >= 0 and move <= -hysteresis:
            count += direction > 0
            direction, anchor = -1, float(value)
        elif direction <= 0 and move >= hysteresis:
            count += direction < 0
            direction, anchor = 1, float(value)
        elif (direction > 0 and value > anchor) or (direction < 0 and value < anchor):
            anchor = float(value)
    return count


def _events(log: Log) -> float:
    return float(np.nansum(log["ctrl.slip_event"])) if "ctrl.slip_event" in log else 0.0


def _deformation_metrics(log: Log, detector: SlipDetector) -> dict[str, float]:
    """Measure what the detector sees of the slow deformation, at constant torque and after.

    Until the fuzzy loop first moves the torque (by more than the detector's tolerance),
    the deformation is the detector's own case, a force falling at a constant torque
    with the finger still, and only the size of the drop within one window can tell it
    from a slip: ``largest_drop_at_constant_torque_n`` against ``drop_bound_n``. After
    that the drive's stick-slip makes the loop hunt, and every drop that follows comes
    after a commanded decrease (the detector's condition 2).
    """
    t, force = log.time, log["true.sensed_force"]
    torque = log["cmd.effort"][:, 0]
    window = detector.window
    during = (t >= DEFORMATION_START_S) & (t < DEFORMATION_START_S + DEFORMATION_S)
    start = int(np.argmax(during))
    moved = np.abs(torque[start:] - torque[start]) > detector.torque_tolerance
    constant_end = start + (int(np.argmax(moved)) if moved.any() else len(moved))
    drops = np.full(len(t), -np.inf)
    drops[window:] = force[:-window] - force[window:]  # the fall over the window ending here
    at_constant = slice(start + window, constant_end)
    return {
        "slip_events": _events(log),
        "recession_mm": 1e3 * DEFORMATION_M,
        "constant_torque_s": float(t[constant_end - 1] - t[start]),
        "largest_drop_at_constant_torque_n": float(np.max(drops[at_constant])),
        "drop_bound_n": max(detector.min_drop, detector.drop_fraction * float(force[start])),
        "largest_drop_in_30ms_n": float(np.max(drops[during])),
        "torque_change_nm": float(torque[during][-1] - torque[during][0]),
        "slip_mm": 1e3 * float(log["true.slip"][-1] - log["true.slip"][0]),
    }


def _identify(log: Log, step_time: float, torques: tuple[float, float]) -> dict[str, float]:
    """Gain, time constant and dead time of the step response (Smith's two-point method)."""
    t, force = log.time, log["ctrl.measured_force"]
    before = force[(t >= step_time - 0.1) & (t < step_time)].mean()
    after = force[t >= t[-1] - 0.1].mean()
    progress = (force - before) / (after - before)
    later = t >= step_time
    t28 = t[later][np.argmax(progress[later] >= 0.283)] - step_time
    t63 = t[later][np.argmax(progress[later] >= 0.632)] - step_time
    tau = 1.5 * (t63 - t28)
    return {
        "gain_n_per_nm": float((after - before) / (torques[1] - torques[0])),
        "time_constant_s": float(tau),
        "dead_time_s": float(max(t63 - tau, 0.0)),
        "force_before_n": float(before),
        "force_after_n": float(after),
    }


def imc_pid(
    gain: float, time_constant: float, dead_time: float, closed_loop_s: float
) -> tuple[float, float, float]:
    """IMC-PID for a first-order-plus-dead-time process (Rivera, Morari & Skogestad 1986).

    Returns:
        ``(Kp, Ki, Kd)`` in N m/N, N m/(N s), N m s/N.
    """
    kc = (time_constant + 0.5 * dead_time) / (gain * (closed_loop_s + 0.5 * dead_time))
    integral_time = time_constant + 0.5 * dead_time
    derivative_time = time_constant * dead_time / (2.0 * time_constant + dead_time)
    return kc, kc / integral_time, kc * derivative_time


# -------------------------------------------------------------------- cases


class _OpenLoop:
    """A torque profile with the practitioner's force estimator (for the step test)."""

    def __init__(self, estimator: GraspForceEstimator, torque: Callable[[float], float]):
        self.estimator, self.torque = estimator, torque

    def reset(self, observation: Observation) -> None:
        self.estimator.reset(observation)

    def step(self, t: float, observation: Observation) -> Command:
        forces = self.estimator.update(observation)
        return Command(np.array([self.torque(t)]), {"measured_force": forces.measured})


@dataclass
class _Trial:
    """What the cases of one seed share: the finger model, the seed, the run's length."""

    robot: Robot
    seed: int
    quick: bool
    progress: bool
    cases: Cases = field(default_factory=dict)
    logs: dict[str, Log] = field(default_factory=dict)

    def finger(
        self,
        grasped: GraspedObject,
        power_grasp: bool = True,
        base_acceleration: Any = (0.0, 0.0, 0.0),
    ) -> UnderactuatedFinger:
        """Return a fresh finger grasping ``grasped``, its sensors drawn from the seed."""
        return _finger(self.robot, grasped, self.seed, power_grasp, base_acceleration)

    def closed(self, closing: tuple[float, float]) -> UnderactuatedFinger:
        """Return a fresh finger closed on the standing bottle (it cannot slip)."""
        plant = self.finger(_bottle(release_s=1e3))
        _close(plant, closing)
        return plant

    def loop(
        self, name: str, plant: UnderactuatedFinger, controller: Controller, length: float
    ) -> Log:
        """Run one case through :func:`interact.run` and keep its log under ``name``."""
        log = run_loop(
            plant,
            controller,
            length,
            plant.sensors.period_s,
            progress=self.progress,
            metadata={"case": name, "seed": self.seed},
        )
        self.logs[name] = log
        return log

    def pid(self, plant: UnderactuatedFinger, reference: Any, closing_torque: float) -> Controller:
        """Return the PID tuned by :func:`_square_wave` (its gains: ``cases["pid"]``)."""
        pid = self.cases["pid"]
        return PIDForceController(
            reference,
            _estimator(plant),
            pid["kp_nm_per_n"],
            pid["ki_nm_per_n_s"],
            pid["kd_nm_s_per_n"],
            initial_torque_nm=closing_torque,
        )


def _half_period(quick: bool) -> float:
    return 1.5 if quick else 2.0


def _reference(quick: bool) -> Callable[[float], float]:
    return square_wave(LOW_N, HIGH_N, _half_period(quick), start_s=WAVE_CLOSING[1] + 1.0)


def _release(trial: _Trial) -> None:
    """Release (sec IV-B): close at a constant torque, then zero torque."""
    plant = trial.finger(_bottle(release_s=1e3))
    _close(plant, (0.8, 1.0))
    grasp = float(plant.truth()["grasp_force"])
    _close(plant, (0.0, 1.0))
    residual = float(plant.truth()["grasp_force"])
    trial.cases["release"] = {
        "grasp_force_n": grasp,
        "residual_force_n": residual,
        "residual_fraction": residual / grasp,
    }


def _step_test(trial: _Trial) -> None:
    """Run the PID's tuning experiment: a torque step on the closed finger (no slip)."""
    plant = trial.closed((STEP_TEST[0], 1.0))
    step_time = plant.time + 0.2
    controller = _OpenLoop(
        _estimator(plant), lambda t: STEP_TEST[1] if t >= step_time else STEP_TEST[0]
    )
    log = trial.loop("step_test", plant, controller, 0.7)
    trial.cases["step_test"] = _identify(log, step_time, STEP_TEST)


def _square_wave(trial: _Trial) -> None:
    """Fig. 6: fuzzy (Fig. 8's scheme) first, then the PID tuned to its rise time."""
    half_period = _half_period(trial.quick)
    wave_start = WAVE_CLOSING[1] + 1.0
    duration = 1.0 + (4 if trial.quick else 6) * half_period
    reference = _reference(trial.quick)
    plant = trial.closed(WAVE_CLOSING)
    log = trial.loop("fuzzy", plant, _fuzzy(plant, reference, WAVE_CLOSING[0]), duration)
    trial.cases["fuzzy"] = _square_wave_metrics(log, wave_start, half_period)
    model = trial.cases["step_test"]
    closed_loop = trial.cases["fuzzy"]["rise_time_s"] / 2.2
    gains = imc_pid(
        model["gain_n_per_nm"], model["time_constant_s"], model["dead_time_s"], closed_loop
    )
    trial.cases["pid"] = {
        "kp_nm_per_n": gains[0],
        "ki_nm_per_n_s": gains[1],
        "kd_nm_s_per_n": gains[2],
        "closed_loop_time_constant_s": closed_loop,
    }
    plant = trial.closed(WAVE_CLOSING)
    log = trial.loop("pid", plant, trial.pid(plant, reference, WAVE_CLOSING[0]), duration)
    trial.cases["pid"].update(_square_wave_metrics(log, wave_start, half_period))


def _small_steps(trial: _Trial) -> None:
    """Correct 1 N above the closing force: less than the drive's stick-slip step."""
    for name in ("small_step_fuzzy", "small_step_pid"):
        plant = trial.closed(HOLD_CLOSING)
        if name == "small_step_fuzzy":
            controller = _fuzzy(plant, SMALL_STEP_N, HOLD_CLOSING[0], reflex=False)
        else:
            controller = trial.pid(plant, SMALL_STEP_N, HOLD_CLOSING[0])
        log = trial.loop(name, plant, controller, 2.0)
        force = log["true.sensed_force"]
        settled = log.time >= log.time[-1] - 1.0
        trial.cases[name] = {
            "palpations": float(_reversals(force, 0.3)),
            "steady_oscillation_n": float(np.ptp(force[settled])),
            "steady_error_n": float(np.mean(np.abs(force[settled] - SMALL_STEP_N))),
        }


def _slip_episodes(trial: _Trial) -> None:
    """Fig. 7, with and without the reflex: hold the force the closing reached (measured).

    When not quick, also a sweep of the jerk, and a hold 0.5 N lower, which sends the
    torque down into the drive's friction band.
    """
    episode = PULSE_START_S + PULSE_LENGTH_S + 0.7 - HOLD_CLOSING[1]
    variants = [("", PULSE_M_S2, 0.0)]
    if not trial.quick:
        variants += [(f"_{a:g}mps2", a, 0.0) for a in PULSE_SWEEP_M_S2]
        variants += [("_lower_hold", PULSE_M_S2, LOWER_HOLD_N)]
    for suffix, amplitude, lower in variants:
        for reflex in (True, False):
            name = f"slip_{'reflex' if reflex else 'no_reflex'}{suffix}"
            bottle = _bottle(release_s=BOTTLE_RELEASE_S)
            plant = trial.finger(bottle, base_acceleration=_pulse(amplitude))
            _close(plant, HOLD_CLOSING)
            hold = _measured(plant) - lower
            log = trial.loop(name, plant, _fuzzy(plant, hold, HOLD_CLOSING[0], reflex), episode)
            trial.cases[name] = {**_slip_metrics(log, amplitude), "hold_force_n": hold}


def _deformation(trial: _Trial) -> None:
    """Hold the bottle while its surface slowly recedes, the reflex armed."""

    def recede(t: float) -> float:
        return DEFORMATION_M * _smooth(t, DEFORMATION_START_S, DEFORMATION_S)

    plant = trial.finger(_bottle(BOTTLE_RELEASE_S, recede))
    _close(plant, HOLD_CLOSING)
    hold = _measured(plant)
    tail = 0.3 if trial.quick else 1.5
    length = DEFORMATION_START_S + DEFORMATION_S + tail - HOLD_CLOSING[1]
    log = trial.loop("deformation", plant, _fuzzy(plant, hold, HOLD_CLOSING[0]), length)
    trial.cases["deformation"] = _deformation_metrics(log, SlipDetector(plant.sensors.period_s))


def _pinch(trial: _Trial) -> None:
    """Pinch an egg's section with the distal phalanx only (a precision grasp)."""
    plant = trial.finger(GraspedObject(PINCH_EGG, release_time_s=1e3), power_grasp=False)
    _close(plant, PINCH_CLOSING)
    controller = _fuzzy(plant, PINCH_N, PINCH_CLOSING[0], reflex=False)
    log = trial.loop("pinch", plant, controller, 2.0)
    settled = log.time >= log.time[-1] - 0.5
    force = log["true.sensed_force"]
    share = log["true.contact_forces"][settled, 2] / np.maximum(
        log["true.grasp_force"][settled], 1e-9
    )
    trial.cases["pinch"] = {
        "palpations": float(_reversals(force, 0.3)),
        "steady_error_n": float(np.mean(np.abs(force[settled] - PINCH_N))),
        "peak_force_n": float(np.max(force)),
        "distal_share": float(np.mean(share)),
    }


CASE_GROUPS: tuple[Callable[[_Trial], None], ...] = (
    _release,
    _step_test,
    _square_wave,
    _small_steps,
    _slip_episodes,
    _deformation,
    _pinch,
)
"""The cases, in order (the PID's tuning needs the step test and the fuzzy square wave)."""


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Run every case on ``seed`` (the FSR devices' spread and every sensor's noise)."""
    trial = _Trial(load_robot("mars_finger"), seed, quick, progress)
    for group in CASE_GROUPS:
        group(trial)
    return SeedRun(trial.cases, trial.logs if keep_logs else {})


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters.

    ``quick`` shortens the square wave (4 plateaus of 1.5 s instead of 6 of 2 s) and the
    deformation, and skips the sweep of the slip disturbance; every claim is still
    checked.
    """
    parameters = {
        "square_wave_n": [LOW_N, HIGH_N],
        "half_period_s": _half_period(quick),
        "plateaus": 4 if quick else 6,
        "wave_closing": list(WAVE_CLOSING),
        "hold_closing": list(HOLD_CLOSING),
        "lower_hold_n": LOWER_HOLD_N,
        "pinch_force_n": PINCH_N,
        "pulse_m_s2": PULSE_M_S2,
        "pulse_length_s": PULSE_LENGTH_S,
        "bottle_taper_deg": math.degrees(BOTTLE_TAPER_RAD),
        "bottle_mass_kg": BOTTLE_MASS_KG,
        "deformation_mm": 1e3 * DEFORMATION_M,
        "quick": quick,
    }

    return parameters


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    environment = Environment((Disk(np.asarray(BOTTLE.center_m), BOTTLE.radius_m),))
    replay = Replay(load_robot("mars_finger"), shown.logs["fuzzy"], environment)
    return Showcase(_figures(shown.logs, _reference(quick)), replay)


def _slip_metrics(log: Log, amplitude: float) -> dict[str, float]:
    t, slip = log.time, log["true.slip"]
    onset = t >= PULSE_START_S
    events = t[log["ctrl.slip_event"] > 0] if "ctrl.slip_event" in log else np.array([])
    force = log["true.sensed_force"][onset]
    return {
        "pulse_m_s2": amplitude,
        "slip_mm": 1e3 * float(slip[-1] - slip[onset][0]),
        "peak_slip_rate_mm_per_s": 1e3 * float(np.max(np.abs(log["true.slip_rate"][onset]))),
        "force_drop_n": float(force[0] - np.min(force)),
        "slip_events": _events(log),
        "detection_delay_ms": 1e3 * float(events[0] - PULSE_START_S) if events.size else math.inf,
    }


CLAIMS = [
    SeedClaim.at_most(
        "release: zero torque after closing keeps about half of the grasp force "
        "(|residual fraction - 0.5|)",
        lambda c: abs(c["release"]["residual_fraction"] - 0.5),
        0.15,
    ),
    SeedClaim.at_most(
        "square wave: the fuzzy controller's overshoot is below the PID's "
        "(fuzzy - PID, percentage points)",
        lambda c: c["fuzzy"]["overshoot_pct"] - c["pid"]["overshoot_pct"],
        0.0,
    ),
    SeedClaim.at_most(
        "square wave: the fuzzy controller's steady oscillation is below the PID's "
        "(fuzzy - PID, N peak-to-peak)",
        lambda c: c["fuzzy"]["steady_oscillation_n"] - c["pid"]["steady_oscillation_n"],
        0.0,
    ),
    SeedClaim.at_least(
        "square wave: the PID palpates, more than twice the fuzzy controller's force "
        "reversals (PID - (2 fuzzy + 1), reversals over the wave)",
        lambda c: c["pid"]["palpations"] - (2.0 * c["fuzzy"]["palpations"] + 1.0),
        0.0,
    ),
    SeedClaim.at_most(
        "square wave: the reflex never fires on commanded steps (events)",
        lambda c: c["fuzzy"]["slip_events"],
        0.0,
    ),
    SeedClaim.at_least(
        "slip episode: the reflex fires (events)", lambda c: c["slip_reflex"]["slip_events"], 1.0
    ),
    SeedClaim.at_most(
        "slip episode: with the reflex the object slips less than without (ratio of slips)",
        lambda c: c["slip_reflex"]["slip_mm"] / c["slip_no_reflex"]["slip_mm"],
        1.0,
    ),
    SeedClaim.at_most(
        "slow local deformation: the reflex does not fire (events)",
        lambda c: c["deformation"]["slip_events"],
        0.0,
    ),
    SeedClaim.at_most(
        "pinch: fuzzy control holds the light pinch within 10 % (mean |error|, N)",
        lambda c: c["pinch"]["steady_error_n"],
        0.1 * PINCH_N,
    ),
]
"""The paper's claims, each a function of one seed's case metrics."""


CASE_STYLES = {
    "pid": {"color": "tab:red", "lw": 0.9, "label": "PID"},
    "fuzzy": {"color": "tab:blue", "lw": 0.9, "label": "fuzzy (eq 7-9)"},
    "slip_no_reflex": {"color": "tab:red", "lw": 2.2, "alpha": 0.45, "label": "without the reflex"},
    "slip_reflex": {"color": "tab:blue", "lw": 0.9, "label": "with the reflex"},
}
"""How the figures draw each case: without the reflex thick and light, behind the other."""


def _figures(logs: dict[str, Log], reference: Callable[[float], float]) -> dict[str, Any]:
    return {
        "fig6_square_wave": _square_wave_figure(logs, reference),
        "fig7_slip": _slip_figure(logs),
    }


def _square_wave_figure(logs: dict[str, Log], reference: Callable[[float], float]) -> Any:
    figure = new_figure(8, 6.5)
    force_axis, torque_axis = figure.subplots(2, 1, sharex=True)
    t = logs["fuzzy"].time
    force_axis.plot(t, [reference(x) for x in t], "k--", lw=0.9, label="command F_d")
    for name in ("pid", "fuzzy"):
        log = logs[name]
        force_axis.plot(log.time, log["ctrl.measured_force"], **CASE_STYLES[name])
        torque_axis.plot(log.time, log["cmd.effort"][:, 0], **CASE_STYLES[name])
    force_axis.set_ylabel("grasp force [N]")
    force_axis.set_title("measured grasp force F_m (eq 8) against the command")
    torque_axis.set_ylabel("actuator torque [N m]")
    torque_axis.set_title("actuator torque")
    torque_axis.set_xlabel("time [s]")
    legend_below(figure, ncols=3)
    figure.suptitle("Birglen & Gosselin 2005, Fig. 6: square-wave force command, fuzzy against PID")
    return figure


def _slip_figure(logs: dict[str, Log]) -> Any:
    figure = new_figure(8, 8)
    voltage_axis, force_axis, slip_axis = figure.subplots(3, 1, sharex=True)
    for name in ("slip_no_reflex", "slip_reflex"):
        log, style = logs[name], CASE_STYLES[name]
        voltage_axis.plot(log.time, log["obs.fsr_voltage"], **{**style, "lw": 0.6 * style["lw"]})
        force_axis.plot(log.time, log["true.sensed_force"], **style)
        slip_axis.plot(log.time, 1e3 * log["true.slip"], **style)
    reflex = logs["slip_reflex"]
    for axis in (voltage_axis, force_axis, slip_axis):
        for event in reflex.time[reflex["ctrl.slip_event"] > 0]:
            axis.axvline(
                event, color="0.4", ls=":", lw=1.0, label="slip detected: the reflex fires"
            )
    voltage_axis.set_ylabel("FSR output [V]")
    voltage_axis.set_title("FSR outputs (one line per sensor)")
    force_axis.set_ylabel("taxel force sum [N]")
    force_axis.set_title("grasp force on the phalanges (sum of the taxels, true)")
    slip_axis.set_ylabel("slip [mm]")
    slip_axis.set_title("object slip (true)")
    slip_axis.set_xlabel("time [s]")
    legend_below(figure, ncols=3, axes=[force_axis])
    figure.suptitle(
        "Birglen & Gosselin 2005, Fig. 7: sensor outputs during a slippage, "
        "with and without the reflex"
    )
    return figure


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports (the full run adds the slip sweep's variants)."""
    suffixes = [""]
    if not quick:
        suffixes += [f"_{a:g}mps2" for a in PULSE_SWEEP_M_S2] + ["_lower_hold"]
    slips = [f"slip_{r}{suffix}" for suffix in suffixes for r in ("reflex", "no_reflex")]
    return [
        "release",
        "step_test",
        "fuzzy",
        "pid",
        "small_step_fuzzy",
        "small_step_pid",
        *slips,
        "deformation",
        "pinch",
    ]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run birglen2005 [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=(__doc__ or NAME).splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
