"""Capisani & Ferrara 2012: the SMART3-S2 meets unknown obstacles (Table II, Figs 6 and 8).

The arm follows an a-priori cubic path (eq 10-12) with a time law (eq 17) that does
not know about the obstacles; when the tip touches one, the hybrid position/force
scheme (eq 18-30) keeps a contact force R_d on it, the replanner (sec V-A) hands back
to the path when the contact vanishes or the path comes out of the obstacle, and the
arm ends at the goal. Three control laws (PD, first-order SM, sub-optimal second-order
SM, eq 32-39) run on two trajectories x two obstacles.

Why each choice below, how the tuning was settled, and the findings in full:
docs/experiments/capisani2012.md.

Parameters and sources (seed 004 sec VIII-A unless said otherwise; "ours": our choice):
    Setup: control period 1 ms; physics 0.1 ms (ours); force samples every 2 ms;
        sensor bias (0.9 N, -1.4 N, 0.03 N m) and noise (0.15 N, 0.15 N, 0.004 N m,
        1 sigma), ranges 130 N / 10 N m (ATI Gamma SI-130-10; bias and noise ours);
        quantised joint angles: 12-bit resolvers behind assumed 1:160/1:160/1:80
        reducers; drive velocity: backward difference + 100 Hz low-pass (ours); the
        force loop's rate chi_2 = -u . Pdot from an observer driven by the commanded
        acceleration (eq 25), poles at 40 Hz, for every law (hybrid.py step 5; ours);
        joint friction: the identified Fv, Fs (Calanca et al. 2011), Coulomb with
        sticking; contact: wheel of radius 15 mm, stiffness 2e4 N/m, damping 60 N s/m
        (ours).
    Controller's knowledge (ours, the issue's example): a nominal model with each
        link's mass and inertia off by up to +-10 % (the seed's draw) and friction
        identified at 90 % (the issue suggests 80 %); the tip dynamics identified by
        least squares from a 10 s free-space excitation (eq 5-6, accelerations from
        zero-phase Savitzky-Golay differentiation of the quantised joint angles and
        Pinocchio's frame acceleration of the sensor); a virtual spring K_s = 1.5e4 N/m
        (25 % below the true contact stiffness); the Coulomb term's sign on
        ``J^-1 Sigma_p (Pdot_r + beta e)`` with the laws' beta (ours).
    Task (the paper's Table I values were lost in extraction; ours):
        trajectory 1: (1.12, -0.52) -> (1.20, -0.68) -> (1.32, -0.68) -> (1.40, -0.52) m,
        phi = 2.79 rad throughout; trajectory 2: (1.10, -0.50, 2.70) -> (1.19, -0.70,
        2.76) -> (1.31, -0.72, 2.84) -> (1.40, -0.55, 2.88); s_i = 0, 1/3, 2/3, 1;
        speed profile: trapezoid, 0.06 m/s cruise, 0.5 s ramps;
        planar obstacle: a block with its top face at y = -0.64 m, x in [1.05, 1.39] m;
        curved obstacle: a cylinder of radius 0.34 m centred at (1.26, -0.98) m;
        R_d = 20 N, R_th = 4 N, R_TH = 8 N, N = 10 samples, V_max = 2 rad/s,
        delta = 0.5 s, arrival tolerance 2 mm (the paper prints no values for these);
        the replanner's other defaults (ours, :class:`Replanner`): temporary segments
        at 0.05 m/s with 0.1 s ramps, alignment within 12 deg, 0.1 s of position
        control after a direction jump, 1 mm crossing margin, and a 0.5 s rejoin
        timeout once a return segment has ended; each run lasts the time law's
        duration plus 2.5 s to settle at the goal.
    Measurement (ours): the tip excitation, 10 s of per-joint sines at 0.3, 0.45,
        0.7 Hz (amplitudes 0.08, 0.12, 0.35 rad, plus a 2.7x harmonic) about
        q = (135, -85, 80) deg under joint PD + gravity (Kp 20000/8000/800, Kd
        1500/400/30); the compensation check at 0.4, 0.6, 0.9 Hz; "sliding contact"
        for the +-10 % claim: the force loop on and more than 0.3 s from any switch of
        it; the momentum observer's gain K_O = 50 1/s (20 ms).
    Fair tuning (ours: the same closed-loop rate for all laws, each amplitude from the
        same measured and physical bounds):
        all laws: error decay rate beta = w = 40 rad/s, the position law per joint
        (eq 33), the force law along the normal; PD: Kp = w^2, Kd = 2 w, both loops;
        eta_joint: 99th percentile of |qddot - qddot_cmd| per joint, measured with the
        PD in free space on both paths; eta_normal: the same for the tip acceleration
        (the larger of x and y); breakaway: Fs / B_ii of the nominal model;
        first-order SM: U_M = 1.5 max(eta_joint, breakaway), boundary layer
        w_b = U_M / (2 w); sub-optimal SM: alpha* = 0.5, F = w eta, U_M = 2.5 x
        max(F / alpha*, 4 F / (3 - alpha*)) = 2.5 x 2F, the integrated output clamped
        at 3 eta, extremum hysteresis 5e-3 on the joint channels and none on the force
        law.
    Seeds (5 with --quick, 20 without) draw the nominal model's mass and inertia
        errors and the identification's and every run's sensor noise; --quick shortens
        only the compensation check (3 s of fast free motion instead of 5 s). The paper's
        claims must hold on >= 80 % of the seeds, the library's own checks on every one.

What the simulation shows (quick seeds 0-4, full seeds 0-19): 21 of the 25 claims
hold in both. On every seed the free-motion force is compensated (0.43-0.45 N RMS), the
goal reached (worst run 0.74-0.85 mm), and every run meets its obstacle and hands back.
On the cylinder the ranking second-order SM < first-order SM < PD holds in full on
85-100 % of the seeds; over the plane on trajectory 2 second-order SM beats first-order
SM on position on 12 of 20 seeds only (quick: 3 of 5, and on force 3 of 5). The tip
identification is within 5 % (bias, m, m l_g) and 10 % (I) on 10 of 20 seeds only, and
second-order SM over the plane demands up to 4.0x a joint's torque limit on seeds 13
and 19 (the command is clipped).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from interact.experiments._plotting import legend_below, new_figure, plot_behind

from interact.control.hybrid import ContactSettings, HybridForceMotionController
from interact.control.joint_pd import JointPDGravity
from interact.control.laws import PD, FirstOrderSlidingMode, Law, SuboptimalSlidingMode
from interact.errors import ConfigurationError
from interact.estimation.contact import contact_from_wrench
from interact.estimation.differentiation import FilteredDerivative, savgol_derivatives
from interact.estimation.momentum_observer import MomentumObserver, planar_wrench_from_residual
from interact.estimation.tip_dynamics import (
    THETA_NAMES,
    TipDynamics,
    identify_tip_dynamics,
    tip_motion,
)
from interact.experiment import (
    EVERY_SEED,
    MOST_SEEDS,
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.log import Log, rms
from interact.loop import run as run_loop
from interact.planning.path import CubicPath
from interact.planning.replanner import Replanner
from interact.planning.time_law import TrapezoidalSpeed
from interact.robot import Robot, load_robot
from interact.sim.arm import REFERENCE_PHYSICS_DT, Simulator
from interact.sim.obstacles import Disk, Environment, Polygon
from interact.sim.sensors import ForceTorqueSensor

NAME = "capisani2012"
PERIOD = 1e-3
PHYSICS_DT = REFERENCE_PHYSICS_DT
BANDWIDTH = 40.0
CRUISE = 0.06
RAMP = 0.5
SETTLE = 2.5
MASS_SCALE = 0.1
FRICTION_SCALE = 0.9
LAWS = ("pd", "fosm", "sosm")
LAW_NAMES = {"pd": "PD", "fosm": "first-order SM", "sosm": "second-order SM"}
TRAJECTORIES = {
    "traj1": (
        (0.0, 1.12, -0.52, 2.79),
        (1 / 3, 1.20, -0.68, 2.79),
        (2 / 3, 1.32, -0.68, 2.79),
        (1.0, 1.40, -0.52, 2.79),
    ),
    "traj2": (
        (0.0, 1.10, -0.50, 2.70),
        (1 / 3, 1.19, -0.70, 2.76),
        (2 / 3, 1.31, -0.72, 2.84),
        (1.0, 1.40, -0.55, 2.88),
    ),
}
OBSTACLES = {
    "planar": Polygon.box([1.22, -0.69], 0.34, 0.10),
    "curved": Disk([1.26, -0.98], 0.34),
}
SETTINGS = ContactSettings(
    desired_force=20.0,
    r_low=4.0,
    r_high=8.0,
    samples=10,
    spring_stiffness=1.5e4,
    tip_length=0.1,
    friction_error_rate=BANDWIDTH,
)
Q_GUESS = np.radians([138.0, -84.0, 105.0])
# The excitation swings about this pose by +-(0.11, 0.17, 0.49) rad at most, inside the
# joint limits with 10 deg to spare on the wrist (our choice).
EXCITATION_CENTRE = np.radians([135.0, -85.0, 80.0])
EXCITATION_HZ = (0.3, 0.45, 0.7)  # per joint; plus a 2.7x harmonic (our choice)
EXCITATION_RAD = (0.08, 0.12, 0.35)
VALIDATION_HZ = (0.4, 0.6, 0.9)  # the faster "fast free motion" of the compensation check
TRUE_TIP = np.array([0.9, -1.4, 0.03, 0.25, 3.1e-4 + 0.25 * 0.037**2, 0.25 * 0.037])


@dataclass(frozen=True)
class Tuning:
    """Measured disturbance bounds and the gains derived from them (module docstring).

    Attributes:
        eta_joint: 99th percentile of the joint-acceleration error per joint (rad/s^2):
            the bound the per-joint position laws must dominate.
        eta_normal: The same for the tip acceleration along the contact normal (m/s^2),
            the force loop's bound (the largest of the x and y task-space figures).
        breakaway_joint: ``Fs / B_ii`` of the nominal model (rad/s^2): what a bounded
            law must deliver to free a stuck joint.
    """

    eta_joint: np.ndarray
    eta_normal: float
    breakaway_joint: np.ndarray

    def laws(self, kind: str) -> tuple[Law, Law]:
        """(position law C1 per joint, force law C2 along the normal) for ``kind``."""
        w = BANDWIDTH
        if kind == "pd":
            return PD.critically_damped(w), PD.critically_damped(w, size=1)
        stalled = np.maximum(self.eta_joint, self.breakaway_joint)
        if kind == "fosm":

            def first(bound: np.ndarray, size: int) -> FirstOrderSlidingMode:
                amplitude = 1.5 * bound
                return FirstOrderSlidingMode(w, amplitude, amplitude / (2 * w), size=size)

            return first(stalled, 3), first(np.array([self.eta_normal]), 1)
        if kind == "sosm":

            def second(
                bound: np.ndarray, size: int, period: float, hysteresis: float
            ) -> SuboptimalSlidingMode:
                drift = w * bound
                return SuboptimalSlidingMode(
                    w,
                    2.5 * 2.0 * drift,
                    alpha_star=0.5,
                    period=period,
                    disturbance_bound=drift,
                    output_limit=3.0 * bound,
                    extremum_hysteresis=hysteresis,
                    size=size,
                )

            normal = np.array([self.eta_normal])
            return (
                second(self.eta_joint, 3, PERIOD, 5e-3),
                second(normal, 1, SETTINGS.force_period, 0.0),
            )
        raise ValueError(f"unknown law {kind!r}; choose from {LAWS}")


def _path(name: str) -> CubicPath:
    return CubicPath.through(TRAJECTORIES[name])


def _start(robot: Robot, path: CubicPath) -> np.ndarray:
    q0 = robot.solve_task_pose(path.pose(path.s_start), Q_GUESS)
    low, high = robot.position_limits
    for s in np.linspace(path.s_start, path.s_end, 41):
        q = robot.solve_task_pose(path.pose(s), q0)
        if np.any(q < low) or np.any(q > high):
            raise ValueError(f"the path leaves the joint limits at s = {s:.3f}")
    return q0


def _simulator(robot: Robot, environment: Environment, q0: np.ndarray, seed: int) -> Simulator:
    sensor = ForceTorqueSensor(bias=TRUE_TIP[:3], rng=np.random.default_rng(seed))
    return Simulator(robot, environment, q0=q0, force_sensor=sensor, physics_dt=PHYSICS_DT)


# ---------------------------------------------------------- tip identification


def _excitation(q0: np.ndarray, frequencies: Sequence[float], amplitudes: Sequence[float]):
    def reference(t: float) -> np.ndarray:
        ramp = min(t / 1.0, 1.0)
        phase = 2.0 * np.pi * np.asarray(frequencies) * t
        return q0 + ramp * np.asarray(amplitudes) * (
            np.sin(phase) + 0.4 * np.sin(2.7 * phase + 1.0)
        )

    return reference


def _free_motion(
    plant: Robot,
    nominal: Robot,
    duration: float,
    seed: int,
    frequencies: Sequence[float],
    amplitudes: Sequence[float],
) -> Log:
    q0 = EXCITATION_CENTRE
    sim = _simulator(plant, Environment(), q0, seed)
    controller = JointPDGravity(
        nominal,
        kp=[20000.0, 8000.0, 800.0],
        kd=[1500.0, 400.0, 30.0],
        reference=_excitation(q0, frequencies, amplitudes),
    )
    return run_loop(sim, controller, duration)


def identify_tip(
    plant: Robot, nominal: Robot, duration: float, seed: int
) -> tuple[TipDynamics, Log]:
    """Least-squares ``theta`` (eq 5-6) from a free-space excitation of ``duration`` s."""
    log = _free_motion(plant, nominal, duration, seed, EXCITATION_HZ, EXCITATION_RAD)
    q, dq, ddq = savgol_derivatives(log["obs.q"], PERIOD, window_s=0.03, order=3)
    fresh = _fresh_wrench_rows(log)
    keep = fresh & (log.time > 1.0)  # skip the PD's start-up
    motion = tip_motion(nominal, q[keep], dq[keep], ddq[keep])
    return identify_tip_dynamics(log["obs.wrench"][keep], motion), log


def _fresh_wrench_rows(log: Log) -> np.ndarray:
    wrench = log["obs.wrench"]
    changed = np.any(np.diff(wrench, axis=0) != 0.0, axis=1)
    return np.concatenate([[True], changed])


def compensation_check(
    plant: Robot, nominal: Robot, tip: TipDynamics, seed: int, duration: float
) -> dict[str, float]:
    """RMS of the estimated contact force in fast free motion, with and without eq 6.

    Uses the controller's own online pipeline: causal acceleration estimate, Pinocchio
    kinematics on the nominal model, eq 6 and eq 9.
    """
    log = _free_motion(plant, nominal, duration, seed + 1, VALIDATION_HZ, EXCITATION_RAD)
    derivative = FilteredDerivative(PERIOD, SETTINGS.acceleration_cutoff_hz, nominal.nv)
    derivative.reset(log["obs.dq"][0])
    fresh = _fresh_wrench_rows(log)
    compensated, raw = [], []
    bias_only = TipDynamics(np.concatenate([tip.theta[:3], np.zeros(3)]), tip.residual_rms, 1.0)
    for k, (q, dq, wrench) in enumerate(
        zip(log["obs.q"], log["obs.dq"], log["obs.wrench"], strict=True)
    ):
        ddq = derivative.update(dq)
        if not fresh[k] or log.time[k] < 1.0:
            continue
        motion = tip_motion(nominal, q, dq, ddq)
        for store, model in ((compensated, tip), (raw, bias_only)):
            f = model.compensate(wrench, motion)
            store.append(contact_from_wrench(f[:2], f[2], SETTINGS.tip_length).magnitude)
    tip_speed = np.linalg.norm(np.diff(log["true.tip_pose"][:, :2], axis=0), axis=1) / PERIOD
    return {
        "compensated_rms_n": rms(np.array(compensated), None),
        "uncompensated_rms_n": rms(np.array(raw), None),
        "peak_tip_speed_m_s": float(np.max(tip_speed)),
    }


# ---------------------------------------------------------- disturbance bound


def measure_disturbance(plant: Robot, nominal: Robot, tip: TipDynamics, seed: int) -> Tuning:
    """Measure the uncertain term of eq 25 with the PD in free space on both paths.

    Per joint: ``|qddot - qddot_cmd|`` with ``qddot_cmd`` the joint acceleration the
    inverse dynamics asked for (eq 24) and ``qddot`` the plant's; per task axis:
    ``|Pddot - y|``. Both zero-phase differentiated; the 99th percentile is the bound.
    """
    joint, task = [], []
    for trajectory in TRAJECTORIES:
        path = _path(trajectory)
        speed = TrapezoidalSpeed(path.length(), CRUISE, RAMP)
        sim = _simulator(plant, Environment(), _start(plant, path), seed)
        controller = HybridForceMotionController(
            nominal,
            tip,
            Replanner(path, speed, PERIOD),
            *Tuning(np.ones(3), 1.0, np.ones(3)).laws("pd"),
            SETTINGS,
        )
        log = run_loop(sim, controller, speed.duration)
        inside = (log.time > 0.1) & (log.time < log.time[-1] - 0.1)
        for store, actual_name, command_name in (
            (joint, "true.q", "ctrl.joint_acceleration"),
            (task, "true.tip_pose", "ctrl.auxiliary_input"),
        ):
            _, _, actual = savgol_derivatives(log[actual_name], PERIOD, window_s=0.03, order=3)
            command, _, _ = savgol_derivatives(log[command_name], PERIOD, window_s=0.03, order=3)
            store.append(np.abs(actual - command)[inside])
    eta_task = np.percentile(np.vstack(task), 99, axis=0)
    start = _start(nominal, _path("traj1"))
    breakaway = nominal.coulomb_friction / np.diag(nominal.mass_matrix(start))
    return Tuning(np.percentile(np.vstack(joint), 99, axis=0), float(max(eta_task[:2])), breakaway)


# ---------------------------------------------------------- one run


def run_case(
    plant: Robot,
    nominal: Robot,
    tip: TipDynamics,
    tuning: Tuning,
    trajectory: str,
    obstacle: str,
    law: str,
    seed: int,
) -> tuple[dict[str, float], Log, list]:
    """One trajectory x obstacle x law; returns the metrics, the log and the events."""
    path = _path(trajectory)
    speed = TrapezoidalSpeed(path.length(), CRUISE, RAMP)
    environment = Environment((OBSTACLES[obstacle],))
    sim = _simulator(plant, environment, _start(plant, path), seed)
    replanner = Replanner(path, speed, PERIOD)
    position_law, force_law = tuning.laws(law)
    controller = HybridForceMotionController(
        nominal, tip, replanner, position_law, force_law, SETTINGS
    )
    log = run_loop(
        sim,
        controller,
        speed.duration + SETTLE,
        metadata={"trajectory": trajectory, "obstacle": obstacle, "law": law, "seed": seed},
    )
    return _metrics(log, replanner, path, plant), log, list(replanner.events)


def _sliding_mask(log: Log, margin: float = 0.3) -> np.ndarray:
    """Hybrid samples more than ``margin`` s from any switch of the force loop."""
    hybrid = log["ctrl.hybrid"] > 0.5
    t = log.time
    switches = t[np.flatnonzero(np.diff(hybrid.astype(int)) != 0) + 1]
    mask = hybrid.copy()
    for switch in switches:
        mask &= np.abs(t - switch) > margin
    return mask


def _metrics(log: Log, replanner: Replanner, path: CubicPath, robot: Robot) -> dict[str, float]:
    error = log["ctrl.position_error"]
    hybrid = log["ctrl.hybrid"] > 0.5
    true_force = np.linalg.norm(log["true.contact_force"], axis=1)
    desired = SETTINGS.desired_force
    sliding = _sliding_mask(log)
    goal = path.pose(path.s_end)
    final = log["true.tip_pose"][-1]
    demand = np.abs(log["ctrl.torque_demand"]) / robot.torque_limits
    kinds = [event.kind for event in replanner.events]
    torque = log["cmd.effort"]
    chatter = rms(np.diff(torque, axis=0), 0) / robot.torque_limits
    deviation = (
        np.abs(true_force[sliding] - desired) / desired if sliding.any() else np.array([np.nan])
    )
    return {
        "rms_x_mm": 1e3 * rms(error[:, 0], None),
        "rms_y_mm": 1e3 * rms(error[:, 1], None),
        "rms_phi_mrad": 1e3 * rms(error[:, 2], None),
        "rms_position_mm": 1e3 * rms(np.linalg.norm(error[:, :2], axis=1), None),
        "rms_force_n": rms(true_force[hybrid] - desired, None) if hybrid.any() else float("nan"),
        "mean_force_n": float(np.mean(true_force[sliding])) if sliding.any() else float("nan"),
        "max_force_deviation": float(np.max(deviation)),
        "force_within_10pct": float(np.mean(deviation <= 0.1)),
        "contact_time_s": float(np.sum(hybrid) * PERIOD),
        "goal_error_mm": 1e3 * float(np.linalg.norm(final[:2] - goal[:2])),
        "max_torque_demand_ratio": float(np.max(demand)),
        "torque_step_rms_ratio": float(np.max(chatter)),
        "non_finite_torques": float(np.count_nonzero(~np.isfinite(torque))),
        "events": float(len(kinds)),
        "contact_events": float(kinds.count("contact_detected") + kinds.count("contact_regained")),
        "hand_backs": float(sum(kinds.count(k) for k in ("contact_lost", "path_crossed"))),
        "direction_jumps": float(kinds.count("direction_jump")),
    }


def observer_comparison(model: Robot, log: Log, gain: float = 50.0) -> dict[str, float]:
    """Estimate the contact force without the wrist sensor: De Luca's momentum observer.

    Runs :class:`MomentumObserver` on the logged encoder signals and commanded torques
    of one run, on ``model`` (the controller's nominal one; the plant's own to separate
    the model's errors from what the method leaves) with its friction (smoothed sign on
    the drive velocity) subtracted, maps the residual to a tip force through ``J^T`` and
    compares its magnitude with the sensor-based ``R`` (eq 9) while the force loop is
    on: RMS difference and the lag that maximises their cross-correlation.
    """
    coulomb, viscous = model.coulomb_friction, model.viscous_friction

    def friction(dq: np.ndarray) -> np.ndarray:
        return coulomb * np.tanh(dq / 0.02) + viscous * dq

    observer = MomentumObserver(model, gain, friction=friction)
    q, dq, torque = log["obs.q"], log["obs.dq"], log["cmd.effort"]
    observer.reset(q[0], dq[0])
    hybrid = log["ctrl.hybrid"] > 0.5
    magnitude = np.zeros(len(log))
    for k in range(1, len(log)):
        residual = observer.update(PERIOD, q[k], dq[k], torque[k - 1])
        if hybrid[k]:  # compared with the sensor only while the force loop is on
            magnitude[k] = np.linalg.norm(planar_wrench_from_residual(model, q[k], residual)[:2])
    sensor = log["ctrl.force_magnitude"]
    centred_obs = magnitude[hybrid] - np.mean(magnitude[hybrid])
    centred_sensor = sensor[hybrid] - np.mean(sensor[hybrid])
    lags = np.arange(0, 80)
    scores = [
        np.dot(centred_sensor[: len(centred_sensor) - lag], centred_obs[lag:]) for lag in lags
    ]
    return {
        "observer_rms_difference_n": rms(magnitude[hybrid] - sensor[hybrid], None),
        "observer_mean_n": float(np.mean(magnitude[hybrid])),
        "sensor_mean_n": float(np.mean(sensor[hybrid])),
        "observer_lag_ms": float(lags[int(np.argmax(scores))]) * 1e3 * PERIOD,
        "observer_gain_per_s": gain,
    }


# ---------------------------------------------------------- the experiment


SWEEP_PARAMETERS = {
    "mass_scale": "the controller's model error: each link's mass and inertia off by up to "
    "+- this fraction (in [0, 1); 0.1)",
    "friction_scale": "the share of the true joint friction the controller's model has (>= 0; 0.9)",
}
"""What ``interact sweep capisani2012 --param NAME=...`` may vary (run_seed's keywords)."""


def check_sweep_value(name: str, value: float) -> None:
    """Refuse a swept value :func:`run_seed` cannot take, before any task runs.

    Raises:
        ConfigurationError: ``mass_scale`` outside [0, 1) or a negative ``friction_scale``.
    """
    if name == "mass_scale" and not 0.0 <= value < 1.0:
        raise ConfigurationError("mass_scale", value, "must be in [0, 1)")
    if name == "friction_scale" and not value >= 0.0:
        raise ConfigurationError("friction_scale", value, "must be >= 0")


def run_seed(
    seed: int,
    *,
    quick: bool,
    keep_logs: bool,
    progress: bool,
    mass_scale: float = MASS_SCALE,
    friction_scale: float = FRICTION_SCALE,
) -> SeedRun:
    """Identify the tip, measure the bounds, then 2 trajectories x 2 obstacles x 3 laws.

    Everything random comes from ``seed``: the nominal model's mass and inertia errors,
    the identification's and every run's sensor noise. ``quick`` shortens only the
    compensation check (3 s instead of 5 s of fast free motion): the 10 s identification
    and the twelve task runs are what the claims are about, so they stay whole.
    ``mass_scale`` and ``friction_scale`` (:data:`SWEEP_PARAMETERS`) default to the
    experiment's values.
    """
    plant = load_robot("smart3s2")
    nominal = plant.perturbed(mass_scale=mass_scale, friction_scale=friction_scale, seed=seed)
    tip, _ = identify_tip(plant, nominal, 10.0, seed)
    compensation = compensation_check(plant, nominal, tip, seed, 3.0 if quick else 5.0)
    tuning = measure_disturbance(plant, nominal, tip, seed)
    cases: dict[str, dict[str, float]] = {}
    logs: dict[str, Log] = {}
    events: dict[str, list[tuple[float, str]]] = {}
    for trajectory in TRAJECTORIES:
        for obstacle in OBSTACLES:
            for law in LAWS:
                key = f"{trajectory}_{obstacle}_{law}"
                if progress:
                    print(f"{NAME}: seed {seed}, running {key}", flush=True)
                cases[key], logs[key], replanned = run_case(
                    plant, nominal, tip, tuning, trajectory, obstacle, law, seed
                )
                events[key] = [(round(event.time, 3), event.kind) for event in replanned]
    cases["identification"] = _identification_metrics(tip)
    cases["compensation"] = compensation
    cases["tuning"] = {f"eta_joint_{k + 1}": float(v) for k, v in enumerate(tuning.eta_joint)}
    cases["tuning"].update(
        {f"breakaway_joint_{k + 1}": float(v) for k, v in enumerate(tuning.breakaway_joint)}
    )
    cases["tuning"]["eta_normal"] = tuning.eta_normal
    cases["momentum_observer"] = observer_comparison(nominal, logs["traj1_planar_pd"])
    cases["momentum_observer_plant_model"] = observer_comparison(plant, logs["traj1_planar_pd"])
    cases["replanning"] = _replanning_metrics(events)
    return SeedRun(cases, logs if keep_logs else {}, {"events": events})


def _replanning_metrics(events: dict[str, list[tuple[float, str]]]) -> dict[str, float]:
    """Over the twelve runs: rejoin timeouts, runs not ending on the path, event order."""
    kinds = {key: [kind for _, kind in value] for key, value in events.items()}
    return {
        "rejoin_timeouts": float(sum(k.count("rejoin_timeout") for k in kinds.values())),
        "runs_not_ending_on_the_path": float(
            sum(1 for k in kinds.values() if not k or k[-1] != "path_rejoined")
        ),
        "runs_not_starting_with_contact": float(
            sum(1 for k in kinds.values() if not k or k[0] != "contact_detected")
        ),
        "runs_with_unsorted_events": float(
            sum(1 for value in events.values() if not _in_time_order(value))
        ),
    }


def _in_time_order(events: list[tuple[float, str]]) -> bool:
    times = [t for t, _ in events]
    return all(a <= b for a, b in zip(times, times[1:], strict=False))


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters (module docstring: sources)."""
    return {
        "period_s": PERIOD,
        "physics_dt_s": PHYSICS_DT,
        "bandwidth_rad_s": BANDWIDTH,
        "cruise_m_s": CRUISE,
        "mass_scale": MASS_SCALE,
        "friction_scale": FRICTION_SCALE,
        "desired_force_n": SETTINGS.desired_force,
        "r_low_n": SETTINGS.r_low,
        "r_high_n": SETTINGS.r_high,
        "spring_stiffness_n_m": SETTINGS.spring_stiffness,
        "compensation_check_s": 3.0 if quick else 5.0,
    }


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    """Figs. 6 and 8, Table II and the replay of the showcase seed, and its events."""
    figures = _figures(shown.logs, shown.extras["events"])
    figures["table2"] = _table_figure(shown.cases)
    replay = Replay(
        load_robot("smart3s2"), shown.logs["traj1_planar_sosm"], Environment((OBSTACLES["planar"],))
    )
    return Showcase(figures, replay, {"events": shown.extras["events"]})


def table2(cases: dict[str, dict[str, float]]) -> list[list[str]]:
    """Return the Table II analogue: RMS errors per case and law, and SO-SM / PD."""
    rows = [["case", "metric", *(LAW_NAMES[law] for law in LAWS), "SO/PD"]]
    for trajectory in TRAJECTORIES:
        for obstacle in OBSTACLES:
            base = f"{trajectory}_{obstacle}"
            for metric, label in (
                ("rms_x_mm", "x [mm]"),
                ("rms_y_mm", "y [mm]"),
                ("rms_phi_mrad", "phi [mrad]"),
                ("rms_force_n", "force [N]"),
            ):
                values = [cases[f"{base}_{law}"][metric] for law in LAWS]
                rows.append(
                    [base, label, *(f"{v:.3f}" for v in values), f"{values[2] / values[0]:.2f}"]
                )
    return rows


def _table_figure(cases: dict[str, dict[str, float]]):
    rows = table2(cases)
    figure = new_figure(9, 0.3 * len(rows) + 0.9)
    axis = figure.subplots()
    axis.axis("off")
    axis.table(cellText=rows[1:], colLabels=rows[0], loc="center", bbox=(0.0, 0.0, 1.0, 1.0))
    figure.suptitle(
        f"{PAPER}, Table II: RMS errors per case and law (projected position error;\n"
        "force error in contact); the last column is second-order SM over PD, as the paper's"
    )
    return figure


def _identification_metrics(tip: TipDynamics) -> dict[str, float]:
    metrics = {name: float(value) for name, value in zip(THETA_NAMES, tip.theta, strict=True)}
    for name, value, truth in zip(THETA_NAMES, tip.theta, TRUE_TIP, strict=True):
        metrics[f"{name}_error_pct"] = 100.0 * abs(value - truth) / abs(truth)
    metrics["condition"] = tip.condition
    return metrics


def _runs(cases: Cases, law: str | None = None) -> list[dict[str, float]]:
    """Return the twelve task runs' metrics (of one law)."""
    return [
        value
        for key, value in cases.items()
        if key.count("_") == 2 and (law is None or key.endswith(f"_{law}"))
    ]


def _ratio(case: str, metric: str, better: str, worse: str):
    """Return the per-seed ratio of ``metric`` of two laws on one case (< 1: ``better`` wins)."""

    def value(cases: Cases) -> float:
        return cases[f"{case}_{better}"][metric] / cases[f"{case}_{worse}"][metric]

    return value


def _claims() -> list[SeedClaim]:
    identified = [name for name in THETA_NAMES if name != "I"]
    claims = [
        SeedClaim.at_most(
            "tip identification: bias, m and m*l_g within 5 % of the plant's (worst, %)",
            lambda c: max(c["identification"][f"{n}_error_pct"] for n in identified),
            5.0,
            on=EVERY_SEED,
            reason="the torque bias and m l_g come from the sensor's torque channel, the "
            "tool's smallest signal; their errors move with the seed's noise and model",
        ),
        SeedClaim.at_most(
            "tip identification: inertia I within 10 % (%)",
            lambda c: c["identification"]["I_error_pct"],
            10.0,
            on=MOST_SEEDS,
            reason="as the bias: the inertia comes from the torque channel's smallest signal",
        ),
        SeedClaim.at_most(
            "fast free motion: compensated contact force below 5 % of R_d RMS (N)",
            lambda c: c["compensation"]["compensated_rms_n"],
            0.05 * SETTINGS.desired_force,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "every run ends within 2 mm of the goal (worst run, mm)",
            lambda c: max(v["goal_error_mm"] for v in _runs(c)),
            2.0,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "no commanded torque beyond the limits (worst demand / limit)",
            lambda c: max(v["max_torque_demand_ratio"] for v in _runs(c)),
            1.0,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "no NaN or infinite torque (count)",
            lambda c: sum(v["non_finite_torques"] for v in _runs(c)),
            0.0,
            on=EVERY_SEED,
        ),
        SeedClaim.at_most(
            "second-order SM: force within +-10 % of R_d in sliding contact"
            " (worst relative deviation over the runs)",
            lambda c: max(v["max_force_deviation"] for v in _runs(c, "sosm")),
            0.10,
            on=MOST_SEEDS,
        ),
        SeedClaim.at_least(
            "second-order SM: force within +-10 % of R_d for most of the sliding contact"
            " (smallest fraction of samples over the runs)",
            lambda c: min(v["force_within_10pct"] for v in _runs(c, "sosm")),
            0.95,
            on=MOST_SEEDS,
        ),
    ]
    for trajectory in TRAJECTORIES:
        for obstacle in OBSTACLES:
            case = f"{trajectory}_{obstacle}"
            for metric, label in (("rms_position_mm", "position"), ("rms_force_n", "force")):
                claims.append(
                    SeedClaim.at_most(
                        f"{case}: RMS {label} error second-order SM / first-order SM",
                        _ratio(case, metric, "sosm", "fosm"),
                        1.0,
                        on=MOST_SEEDS,
                        reason="over the plane the two sliding modes tie: which wins moves "
                        "with the seed (an encoder count flips the run)",
                    )
                )
                claims.append(
                    SeedClaim.at_most(
                        f"{case}: RMS {label} error first-order SM / PD",
                        _ratio(case, metric, "fosm", "pd"),
                        1.0,
                        on=MOST_SEEDS,
                    )
                )
    claims.append(
        SeedClaim.at_least(
            "every run meets an obstacle and hands back to the path (runs with both)",
            lambda c: sum(1 for v in _runs(c) if v["contact_events"] >= 1 and v["hand_backs"] >= 1),
            len(TRAJECTORIES) * len(OBSTACLES) * len(LAWS),
            on=EVERY_SEED,
        )
    )
    return claims


CLAIMS = _claims()


# ---------------------------------------------------------- figures


PAPER = "Capisani & Ferrara 2012"
FIG6_CASES = (("traj2", "planar"), ("traj1", "curved"))
"""Fig. 6's (and Fig. 8's) two runs: trajectory 2 on the planar, 1 on the curved obstacle."""
LAW_STYLES = {
    "pd": {"color": "tab:blue", "lw": 3.2, "alpha": 0.45, "zorder": 2},
    "fosm": {"color": "tab:orange", "lw": 1.5, "ls": "--", "zorder": 3},
    "sosm": {"color": "black", "lw": 0.8, "zorder": 4},
}
"""One style per law, thick and light under thin and dark, so that lines on one another show."""
TRUE_STYLE = {"color": "#f5b041", "lw": 4.0}
ESTIMATE_STYLE = {"color": "#1f3b73", "lw": 0.5, "zorder": 3}
"""Fig. 8's true signal (thick, light orange, behind) and its estimate (thin, dark blue)."""
ZOOM_S = 0.12
ZOOM_HALF_WIDTH_M = 0.003
"""The inset of Fig. 6: 6 mm square about Pd(0.12), in the free motion before the contact."""
Events = dict[str, list[tuple[float, str]]]


def _figures(logs: dict[str, Log], events: Events) -> dict[str, object]:
    return {
        "fig6_paths": _paths_figure(logs),
        "fig8_force": _force_figure(logs, events),
        "fig8_direction": _direction_figure(logs, events),
    }


def _paths_figure(logs: dict[str, Log]) -> Any:
    """Fig. 6: the tip paths of every law (top) and their position errors in time (bottom)."""
    figure = new_figure(12, 9)
    axes = figure.subplots(2, 2, height_ratios=(3, 2))
    for column, (trajectory, obstacle) in enumerate(FIG6_CASES):
        _draw_paths(axes[0, column], logs, trajectory, obstacle)
        _draw_position_errors(axes[1, column], logs, trajectory, obstacle)
    legend_below(figure, ncols=3, axes=[axes[0, 0]])
    figure.suptitle(
        f"{PAPER}, Fig. 6: desired and actual tip paths, every law "
        "(the paper shows second-order SM only)"
    )
    return figure


def _draw_paths(axis: Any, logs: dict[str, Log], trajectory: str, obstacle: str) -> None:
    outline = OBSTACLES[obstacle].outline()
    axis.fill(outline[:, 0], outline[:, 1], color="0.85", label="obstacle")
    _draw_path_lines(axis, logs, trajectory, obstacle)
    axis.set_xlim(1.05, 1.45)
    axis.set_ylim(-0.8, -0.45)
    axis.set_aspect("equal")
    axis.set_title(f"{trajectory} on the {obstacle} obstacle: wheel-centre paths")
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    _zoom_on_free_motion(axis, logs, trajectory, obstacle)


def _draw_path_lines(axis: Any, logs: dict[str, Log], trajectory: str, obstacle: str) -> None:
    desired = np.array([_path(trajectory).pose(v) for v in np.linspace(0.0, 1.0, 400)])
    axis.plot(desired[:, 0], desired[:, 1], "k:", lw=1.2, label="a-priori path Pd(s)")
    for law in LAWS:
        tip = logs[f"{trajectory}_{obstacle}_{law}"]["true.tip_pose"]
        axis.plot(tip[:, 0], tip[:, 1], label=f"actual, {LAW_NAMES[law]}", **LAW_STYLES[law])


def _zoom_on_free_motion(axis: Any, logs: dict[str, Log], trajectory: str, obstacle: str) -> None:
    """Inset a 6 mm window of the free motion, where the laws' paths part by tenths of a mm."""
    x, y, _ = _path(trajectory).pose(ZOOM_S)
    inset = axis.inset_axes((0.33, 0.56, 0.34, 0.36))
    _draw_path_lines(inset, logs, trajectory, obstacle)
    inset.set_xlim(x - ZOOM_HALF_WIDTH_M, x + ZOOM_HALF_WIDTH_M)
    inset.set_ylim(y - ZOOM_HALF_WIDTH_M, y + ZOOM_HALF_WIDTH_M)
    inset.set_aspect("equal")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.set_title("zoom, 6 mm x 6 mm of the free motion", fontsize=8)
    axis.indicate_inset_zoom(inset, edgecolor="0.3")


def _draw_position_errors(axis: Any, logs: dict[str, Log], trajectory: str, obstacle: str) -> None:
    """Draw each law's projected position error |Sigma_p (P_r - P)| (Table II's) in time."""
    for law in LAWS:
        log = logs[f"{trajectory}_{obstacle}_{law}"]
        error_mm = 1e3 * np.linalg.norm(log["ctrl.position_error"][:, :2], axis=1)
        axis.plot(log.time, error_mm, **{**LAW_STYLES[law], "lw": 0.5 * LAW_STYLES[law]["lw"]})
    axis.set_ylim(bottom=0.0)
    axis.set_title(f"{trajectory} on the {obstacle} obstacle: projected position error")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("|e_xy| [mm]")


def _run_grid(title: str) -> tuple[Any, dict[str, Any]]:
    """Return a figure titled ``title`` with one panel per run: a row per case, a law per column."""
    cases = [(t, o) for t in TRAJECTORIES for o in OBSTACLES]
    figure = new_figure(14, 11)
    axes = figure.subplots(len(cases), len(LAWS), sharex=True, sharey=True)
    panels = {}
    for row, (trajectory, obstacle) in enumerate(cases):
        for column, law in enumerate(LAWS):
            axis = axes[row, column]
            shown = (trajectory, obstacle) in FIG6_CASES and law == "sosm"
            axis.set_title(
                f"{trajectory}, {obstacle}, {LAW_NAMES[law]}" + (" (the paper's)" if shown else ""),
                fontsize=9,
            )
            panels[f"{trajectory}_{obstacle}_{law}"] = axis
    for axis in axes[-1]:
        axis.set_xlabel("time [s]")
    figure.suptitle(title)
    return figure, panels


def _draw_events(axis: Any, times: Sequence[float]) -> None:
    for time in times:
        axis.axvline(time, color="0.5", ls=":", lw=0.8, label="replanning event (sec V-A)")


def _force_figure(logs: dict[str, Log], events: Events) -> Any:
    """Fig. 8's first and third plots, for every run."""
    figure, panels = _run_grid(
        f"{PAPER}, Fig. 8 (first and third plots), every run: contact force magnitude"
    )
    for key, axis in panels.items():
        log = logs[key]
        t = log.time
        true = np.linalg.norm(log["true.contact_force"], axis=1)
        plot_behind(axis, t, true, "true |f_c|", **TRUE_STYLE)
        axis.plot(t, log["ctrl.force_magnitude"], label="estimated R (eq 9)", **ESTIMATE_STYLE)
        axis.axhline(SETTINGS.desired_force, color="k", ls="--", lw=0.8, label="R_d")
        cont = SETTINGS.desired_force * log["ctrl.hybrid"]
        axis.plot(t, cont, color="C3", lw=0.8, label="contact flag cont, x R_d")
        _draw_events(axis, [time for time, _ in events[key]])
        if axis.get_subplotspec().is_first_col():
            axis.set_ylabel("force [N]")
    legend_below(figure, ncols=5, axes=[panels["traj1_planar_pd"]])
    return figure


def _direction_figure(logs: dict[str, Log], events: Events) -> Any:
    """Fig. 8's second and fourth plots, for every run (the direction while in contact)."""
    figure, panels = _run_grid(
        f"{PAPER}, Fig. 8 (second and fourth plots), every run: contact force direction phi"
    )
    for key, axis in panels.items():
        log = logs[key]
        hybrid = log["ctrl.hybrid"] > 0.5
        # The estimate is an angle (atan2, wrapped at +-180 deg): unwrap it to plot it.
        estimate = np.degrees(np.unwrap(log["ctrl.force_direction"]))
        true = np.where(hybrid & (log["true.in_contact"] > 0.5), _true_phi(log, estimate), np.nan)
        plot_behind(axis, log.time, true, "true phi", **TRUE_STYLE)
        axis.plot(
            log.time,
            np.where(hybrid, estimate, np.nan),
            label="estimated phi (eq 8)",
            **ESTIMATE_STYLE,
        )
        _draw_events(axis, [time for time, _ in events[key]])
        if axis.get_subplotspec().is_first_col():
            axis.set_ylabel("phi [deg]")
    legend_below(figure, ncols=3, axes=[panels["traj1_planar_pd"]])
    return figure


def _true_phi(log: Log, estimate_deg: np.ndarray) -> np.ndarray:
    """Return the true direction (deg) on the estimate's branch of the angle.

    The tip pushes along ``[sin phi, cos phi] = -f_c / |f_c|``, ``f_c`` the obstacle's push.
    """
    force = log["true.contact_force"]
    true = np.degrees(np.arctan2(-force[:, 0], -force[:, 1]))
    return estimate_deg + (true - estimate_deg + 180.0) % 360.0 - 180.0


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: every run, then the estimators' and tuning's."""
    runs = [f"{t}_{o}_{law}" for t in TRAJECTORIES for o in OBSTACLES for law in LAWS]
    return [
        *runs,
        "identification",
        "compensation",
        "tuning",
        "momentum_observer",
        "momentum_observer_plant_model",
        "replanning",
    ]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run capisani2012 [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
