"""O'Toole et al. 2010: fuzzy sliding mode vs PD slip prevention (seed 000, Figs 4-8, sec 3.2).

The gripper holds an object at 0.5 N of normal force, lets it go at t = 10 ms, and its
controller must catch it from the slip signals with little slip and little grip force.
Cases: both controllers on the nominal model (Table 2); a plant finger inertia of 0.1
kg m^2 against the controllers' 0.05 (Fig 4, matched uncertainty); the FSMC with 2.4e-3
rad of backlash and a 1 ms output delay (Fig 5) and that case with the boundary layer
w = 10 (Fig 6); a heavier, smoother object (Fig 7), also under a sliding mode controller
whose surface is fixed at S11 = S_low (what the fuzzy schedule buys); the disturbance
observer's output for both objects (Fig 8); and the test rig of sec 3.2 (1 kHz
sampling, quantised sensors, second-order recursive filters and Euler differentiation,
saturated motor, no backlash) with w = 1 and w = 10 (Fig 10).

How the seed's damaged numbers were read, why the seeds draw the objects, and the
findings in full: docs/experiments/otoole2010.md.

Parameters and sources (damaged numbers of the seed decoded as DESIGN.md says):
    Mobj = 0.3 kg, mu_s = 0.8, mu_d = 0.6: Table 2. Heavy object 1 kg, 0.4, 0.2: the
        caption of Fig 8 (the object of Fig 7's runs).
    LuGre sigma0 = 1e5 N/m ("16105"), sigma1 = 1e2 N s/m ("16102"), sigma2 = 1 N s/m,
        vs = 1e-3 m/s: Table 2 (not the text's "same as" 1995). Ds = sigma2 = 1 N s/m
        counted once (the observer's nominal Ds is 1 N s/m).
    Je = 0.05 kg m^2 (Table 2 "J 0.05 kg m", from the URDF via Pinocchio's crba),
        De = 1 N m s/rad (Table 2 "D 1 N s/m", URDF damping), K = 5000 N/m, L = 0.1 m,
        n = 2e-6 m ("261026"): Table 2.
    backlash 1.2e-3 rad ("1.261023 rads"), output delay 0.1 ms: Table 2 / sec 3; Fig 5:
        2.4e-3 rad ("2.461023") and 1 ms.
    theta0 = 0.2 rad: our choice (only shifts the angle).
    FSMC: u_L = 8 xdot - 1000 (theta - theta_d) - 15 thetadot, u_N = -50 sat(s / w),
        s = S11 xdot + 300 (theta - theta_d) + thetadot, w = 1: Table 3, as printed
        (consistent with our conventions for S11 < 0, see interact.gripper.otoole).
    TS surface: Table 1 rules, product AND, weighted average (eq 15); sets and
        consequents (S_low, S_med, S_high) = (-10, -20, -40) rad/m over slip 0-10 mm and
        slip rate 0-0.2 m/s: our choices (the paper's Fig 3 is not in the seed); S_low is
        the gain for which eq 11 gives Table 3's u_L.
    PD: u = 0.7 xdot + 0.08 xddot: Table 3 with the signs flipped to close on a slip.
    Observer (eq 8): F = -50 1/s, E = 50 1/s: our choice (unit DC gain, 20 ms).
    Motor saturation 100 N m (URDF effort limit): our choice, 2 rho. Rig: 60 N m, "just
        above" rho (sec 3.2 sets rho just below saturation).
    Control: 0.1 ms (10 kHz; the paper's Simulink model is continuous-time), physics
        step 50 us. Rig: 1 kHz sampling and control (sec 3.2), encoder 3.14e-7 rad
        (3.14e-5 mm per count at the 0.1 m tip, "3.1461025"), slip sensor 0.04 mm steps,
        second-order Butterworth filters at 200 Hz (our choice) before each Euler
        difference, no backlash (the rig's spring preload removes it).
    Chatter measure: RMS of the true finger angle high-passed at 50 Hz (4th-order
        Butterworth, zero phase) over the 0.4 s after the release (urad).
    Durations: 1 s (0.5 s with --quick); every slip has stopped by 0.45 s.
    Seeds (5 with --quick, 20 without) draw the plant's objects, unknown to the
        controllers (they keep Table 2's nominal grasp): mass, mu_s and mu_d each scaled
        by its own factor uniform in [0.9, 1.1] (our choice), one draw for the nominal
        object and one for the heavy one, shared by every case that grasps it. Nothing
        else is random.
    Claims: each paper claim must hold on >= 80 % of the seeds.

What the simulation shows (seeds 0-19 full, 0-9 quick): 18 of the 19 claims hold, each
on every seed. The FSMC slips 4.3-5.3 mm; the PD slips 10.5-14.5 mm, not under the
10 mm specification, on every seed: its slip is the finger travel its drive needs to
close from 0.5 N to the ``M g / mu_d`` that arrests the slide, with Table 3's gain.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from interact.experiments._plotting import legend_below, new_figure
from scipy.signal import butter, sosfiltfilt

from interact.errors import ConfigurationError
from interact.experiment import (
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.gripper.otoole import (
    FuzzySlidingModeController,
    FuzzySlidingSurface,
    NominalGrasp,
    SignalConditioning,
    SlipPDController,
    linear_control_gains,
)
from interact.gripper.otoole_trials import FSMC_SERIES, SERIES, GripperTrials
from interact.log import Log, settling_time
from interact.loop import run as run_loop
from interact.sim.gripper_plant import (
    GripperParameters,
    GripperPlant,
    SlipSensors,
    otoole_gripper,
    table2_friction,
)
from interact.types import Controller

NAME = "otoole2010"
GRAVITY = 9.81
RELEASE_S = 0.01
CONTROL_PERIOD_S = 1e-4
RIG_PERIOD_S = 1e-3
SPEC_SLIP_M = 0.01
CHATTER_CUTOFF_HZ = 50.0
CHATTER_WINDOW_S = 0.4
PD_PROPORTIONAL_GAIN = 0.7
RIG_FILTER_HZ = 200.0
RIG_TORQUE_LIMIT_NM = 60.0
INVARIANCE_PERCENT = 5.0
# The final grip may exceed the force that arrests a slide, M g / mu_d, by this factor.
GRIP_MARGIN_OVER_ARREST = 1.5
# Relative half-width of each seed's draw of an object's mass, mu_s and mu_d.
OBJECT_SPREAD = 0.1


@dataclass(frozen=True)
class GraspedObject:
    """An object of the experiment: mass (kg), static and dynamic friction coefficients."""

    mass_kg: float
    mu_s: float
    mu_d: float

    @property
    def holding_force_n(self) -> float:
        """``M g / mu_s`` (N): the least normal force that holds the object still."""
        return self.mass_kg * GRAVITY / self.mu_s

    @property
    def arresting_force_n(self) -> float:
        """``M g / mu_d`` (N): the normal force whose sliding friction stops a slide."""
        return self.mass_kg * GRAVITY / self.mu_d

    def drawn(self, rng: np.random.Generator, spread: float = OBJECT_SPREAD) -> GraspedObject:
        """Return this object with mass, mu_s and mu_d each scaled by U[1 - spread, 1 + spread]."""
        mass, mu_s, mu_d = (
            value * (1.0 + rng.uniform(-spread, spread))
            for value in (self.mass_kg, self.mu_s, self.mu_d)
        )
        return GraspedObject(mass, mu_s, mu_d)


NOMINAL_OBJECT = GraspedObject(0.3, 0.8, 0.6)
HEAVY_OBJECT = GraspedObject(1.0, 0.4, 0.2)


@dataclass(frozen=True)
class Case:
    """One run: the controller, the object and the plant's deviations from Table 2."""

    controller: Literal["fsmc", "pd", "smc_fixed"]
    grasped: GraspedObject = NOMINAL_OBJECT
    finger_inertia: float = 0.05
    backlash_rad: float = 1.2e-3
    delay_s: float = 1e-4
    boundary_layer: float = 1.0
    rig: bool = False


CASES: dict[str, Case] = {
    "pd_nominal": Case("pd"),
    "fsmc_nominal": Case("fsmc"),
    "pd_inertia": Case("pd", finger_inertia=0.1),
    "fsmc_inertia": Case("fsmc", finger_inertia=0.1),
    "fsmc_backlash_delay": Case("fsmc", backlash_rad=2.4e-3, delay_s=1e-3),
    "fsmc_backlash_delay_w10": Case("fsmc", backlash_rad=2.4e-3, delay_s=1e-3, boundary_layer=10.0),
    "pd_heavy": Case("pd", grasped=HEAVY_OBJECT),
    "fsmc_heavy": Case("fsmc", grasped=HEAVY_OBJECT),
    "smc_fixed_heavy": Case("smc_fixed", grasped=HEAVY_OBJECT),
    "rig_w1": Case("fsmc", backlash_rad=0.0, rig=True),
    "rig_w10": Case("fsmc", backlash_rad=0.0, boundary_layer=10.0, rig=True),
}


def build(case: Case) -> tuple[GripperPlant, Controller, float]:
    """Return the plant, the controller and the control period (s) of ``case``."""
    robot = otoole_gripper(finger_inertia=case.finger_inertia, object_mass=case.grasped.mass_kg)
    parameters = GripperParameters(
        backlash_rad=case.backlash_rad,
        output_delay_s=case.delay_s,
        release_time_s=RELEASE_S,
        torque_limit_nm=RIG_TORQUE_LIMIT_NM if case.rig else None,
    )
    if case.rig:
        sensors = SlipSensors(
            period_s=RIG_PERIOD_S,
            angle_resolution_rad=3.14e-7,
            slip_resolution_m=4e-5,
            rates=False,
        )
        conditioning = SignalConditioning(cutoff_hz=RIG_FILTER_HZ, sample_period_s=RIG_PERIOD_S)
    else:
        sensors, conditioning = SlipSensors(), SignalConditioning()
    plant = GripperPlant(
        robot, table2_friction(case.grasped.mu_s, case.grasped.mu_d), parameters, sensors
    )
    controller: Controller
    if case.controller == "pd":
        controller = SlipPDController(PD_PROPORTIONAL_GAIN, conditioning=conditioning)
    else:
        surface = FuzzySlidingSurface()
        if case.controller == "smc_fixed":
            surface = FuzzySlidingSurface(gains=(surface.gains[0],) * 3)
        controller = FuzzySlidingModeController(
            surface=surface, boundary_layer=case.boundary_layer, conditioning=conditioning
        )
    return plant, controller, RIG_PERIOD_S if case.rig else CONTROL_PERIOD_S


def chatter(time: np.ndarray, finger_angle: np.ndarray, start: float = RELEASE_S) -> float:
    """Return the chatter measure (urad): RMS of the finger angle above 50 Hz after ``start``.

    A 4th-order Butterworth high-pass at :data:`CHATTER_CUTOFF_HZ`, applied forwards and
    backwards (zero phase) at the log's sample rate, then the RMS over the
    :data:`CHATTER_WINDOW_S` seconds from ``start`` (the same window in both durations).
    """
    rate = 1.0 / float(np.median(np.diff(time)))
    sos = butter(4, CHATTER_CUTOFF_HZ, btype="highpass", fs=rate, output="sos")
    high = sosfiltfilt(sos, finger_angle)
    window = (time >= start) & (time < start + CHATTER_WINDOW_S)
    return 1e6 * float(np.sqrt(np.mean(high[window] ** 2)))


def simulate(case: Case, duration: float, progress: bool = False) -> Log:
    """Run ``case`` for ``duration`` seconds through :func:`interact.run`."""
    plant, controller, period = build(case)
    metadata = {"finger_damping": plant.finger_damping, "object_mass": plant.object_mass}
    return run_loop(plant, controller, duration, period, progress=progress, metadata=metadata)


TRUTH_SERIES = tuple(name for name in SERIES if name != "effort")
"""The truth (``true.*``) the case metrics are computed from."""


def case_metrics(case: Case, log: Log) -> dict[str, float]:
    """Return the numbers each case reports, from its log."""
    series = {name: log[f"true.{name}"] for name in TRUTH_SERIES}
    if case.controller != "pd":
        series |= {name: log[f"ctrl.{name}"] for name in FSMC_SERIES}
    return series_metrics(case, log.time, series, float(log.metadata["finger_damping"]))


def series_metrics(
    case: Case, t: np.ndarray, series: Mapping[str, np.ndarray], finger_damping: float
) -> dict[str, float]:
    """Return the numbers each case reports, from its series at the control instants.

    Args:
        case: The case (its object gives the holding and arresting forces).
        t: The control instants (s).
        series: The truth of :data:`TRUTH_SERIES` and, for the FSMC and the fixed-gain
            SMC, the controller's :data:`~interact.gripper.otoole_trials.FSMC_SERIES`.
        finger_damping: ``De`` (N m s/rad).
    """
    slip = series["slip"]
    force = series["normal_force"]
    angle = series["finger_angle"]
    tail = t >= t[-1] - 0.1 * (t[-1] - t[0])
    final_force = float(np.mean(force[tail]))
    grasped = case.grasped
    metrics = {
        "slip_mm": 1e3 * float(slip[-1]),
        "peak_normal_force_n": float(np.max(force)),
        "final_normal_force_n": final_force,
        "holding_force_n": grasped.holding_force_n,
        "arresting_force_n": grasped.arresting_force_n,
        "grip_over_holding": final_force / grasped.holding_force_n,
        "grip_over_margin": final_force / (GRIP_MARGIN_OVER_ARREST * grasped.arresting_force_n),
        "object_mass_kg": grasped.mass_kg,
        "object_mu_s": grasped.mu_s,
        "object_mu_d": grasped.mu_d,
        "peak_finger_travel_mrad": 1e3 * float(np.max(angle) - angle[0]),
        "chatter_urad": chatter(t, angle),
        "slip_settling_s": settling_time(t, series["slip_rate"], 0.0, 1e-3),
        "peak_torque_nm": float(np.max(np.abs(series["applied_torque"]))),
        "saturated_fraction": float(np.mean(series["saturated"])),
    }
    if case.controller == "pd":
        # Integrating eq 1 under the PD from rest to rest: k_p x_end = De (theta_m,end -
        # theta_m,start) (+ the n K dl impulse, < 1e-5 N m s): the slip is set by how far
        # the drive must travel to reach a grip that stops the slide.
        drive = series["drive_angle"]
        travel = float(drive[-1] - drive[0])
        metrics["slip_from_drive_travel_mm"] = 1e3 * finger_damping * travel / PD_PROPORTIONAL_GAIN
    else:
        rest = series["rest_position"]
        change = float(rest[-1] - rest[0])
        theta0 = NominalGrasp().contact_angle_rad
        metrics["rest_position_final_mrad"] = 1e3 * float(rest[-1] - theta0)
        metrics["rest_position_settling_s"] = settling_time(
            t, rest, float(rest[-1]), 0.05 * abs(change)
        )
        metrics["peak_slip_rate_gain"] = float(np.min(series["slip_rate_gain"]))
    return metrics


def _change_percent(new: float, old: float) -> float:
    return 100.0 * (new - old) / old


def _ratio(case: str, other: str, metric: str) -> Callable[[Cases], float]:
    """Return the per-seed value ``cases[case][metric] / cases[other][metric]``."""
    return lambda c: c[case][metric] / c[other][metric]


def _change(
    case: str, other: str, metric: str, magnitude: bool = False
) -> Callable[[Cases], float]:
    """Return the per-seed change (%) of ``metric`` from ``other`` to ``case`` (or its size)."""

    def change(c: Cases) -> float:
        percent = _change_percent(c[case][metric], c[other][metric])
        return abs(percent) if magnitude else percent

    return change


CLAIMS = [
    SeedClaim.at_most(
        "nominal: the PD keeps the slip below the 0.01 m specification (mm)",
        lambda c: c["pd_nominal"]["slip_mm"],
        1e3 * SPEC_SLIP_M,
        reason="its slip is the finger travel that Table 3's gain needs to close from 0.5 N "
        "to M g / mu_d (k_p x = De dtheta_m, to 0.01 %)",
    ),
    SeedClaim.at_most(
        "nominal: the FSMC keeps the slip below the 0.01 m specification (mm)",
        lambda c: c["fsmc_nominal"]["slip_mm"],
        1e3 * SPEC_SLIP_M,
    ),
    SeedClaim.at_least(
        "nominal: the PD's peak contact force exceeds the FSMC's (ratio PD / FSMC)",
        _ratio("pd_nominal", "fsmc_nominal", "peak_normal_force_n"),
        1.0,
    ),
    SeedClaim.at_most(
        "J = 0.1 (Fig 4): the FSMC's slip changes by less than 5 % (|change| %)",
        _change("fsmc_inertia", "fsmc_nominal", "slip_mm", magnitude=True),
        INVARIANCE_PERCENT,
    ),
    SeedClaim.at_most(
        "J = 0.1 (Fig 4): the FSMC's peak contact force changes by less than 5 % (|change| %)",
        _change("fsmc_inertia", "fsmc_nominal", "peak_normal_force_n", magnitude=True),
        INVARIANCE_PERCENT,
    ),
    SeedClaim.at_least(
        "J = 0.1 (Fig 4): the PD's slip grows, by more than 5 % (change %)",
        _change("pd_inertia", "pd_nominal", "slip_mm"),
        INVARIANCE_PERCENT,
    ),
    SeedClaim.at_least(
        "J = 0.1 (Fig 4): the PD's peak contact force grows, by more than 5 % (change %)",
        _change("pd_inertia", "pd_nominal", "peak_normal_force_n"),
        INVARIANCE_PERCENT,
    ),
    SeedClaim.at_most(
        "heavy smooth object (Fig 7): the FSMC slips less than the PD (ratio FSMC / PD)",
        _ratio("fsmc_heavy", "pd_heavy", "slip_mm"),
        1.0,
    ),
    SeedClaim.at_most(
        "heavy smooth object: the fuzzy surface slips less than S11 fixed at S_low (ratio)",
        _ratio("fsmc_heavy", "smc_fixed_heavy", "slip_mm"),
        1.0,
    ),
    SeedClaim.at_least(
        "Fig 5: 2.4e-3 rad backlash + 1 ms delay raise the chatter measure (ratio to Table 2)",
        _ratio("fsmc_backlash_delay", "fsmc_nominal", "chatter_urad"),
        1.0,
    ),
    SeedClaim.at_least(
        "Fig 5: ... and slightly raise the slip (ratio to Table 2)",
        _ratio("fsmc_backlash_delay", "fsmc_nominal", "slip_mm"),
        1.0,
    ),
    SeedClaim.at_most(
        "Fig 6: the boundary layer w = 10 reduces the chatter of w = 1 (ratio w10 / w1)",
        _ratio("fsmc_backlash_delay_w10", "fsmc_backlash_delay", "chatter_urad"),
        1.0,
    ),
    SeedClaim.at_least(
        "Fig 6: ... at the cost of some invariance: more slip (ratio w10 / w1)",
        _ratio("fsmc_backlash_delay_w10", "fsmc_backlash_delay", "slip_mm"),
        1.0,
    ),
    SeedClaim.at_least(
        "soft grasp, nominal object: the FSMC's final grip holds it (final / (M g / mu_s))",
        lambda c: c["fsmc_nominal"]["grip_over_holding"],
        1.0,
    ),
    SeedClaim.at_most(
        "soft grasp, nominal object: final grip <= 1.5 M g / mu_d (final / (1.5 M g / mu_d))",
        lambda c: c["fsmc_nominal"]["grip_over_margin"],
        1.0,
    ),
    SeedClaim.at_least(
        "soft grasp, heavy object: the FSMC's final grip holds it (final / (M g / mu_s))",
        lambda c: c["fsmc_heavy"]["grip_over_holding"],
        1.0,
    ),
    SeedClaim.at_most(
        "soft grasp, heavy object: final grip <= 1.5 M g / mu_d (final / (1.5 M g / mu_d))",
        lambda c: c["fsmc_heavy"]["grip_over_margin"],
        1.0,
    ),
    SeedClaim.at_least(
        "Fig 8: the observer settles more slowly for the heavy smooth object (ratio)",
        _ratio("fsmc_heavy", "fsmc_nominal", "rest_position_settling_s"),
        1.0,
    ),
    SeedClaim.at_most(
        "sec 3.2 rig (Fig 10): the boundary layer w = 10 reduces chatter (ratio w10 / w1)",
        _ratio("rig_w10", "rig_w1", "chatter_urad"),
        1.0,
    ),
]
"""The paper's claims, each a function of one seed's case metrics."""


SWEEP_PARAMETERS = {
    "object_spread": "the half-width of each seed's draw of the objects' mass, mu_s and mu_d, "
    "relative to the nominal objects (fraction in [0, 1); 0.1)",
}
"""What ``interact sweep otoole2010 --param NAME=...`` may vary (run_seed's keywords)."""

SWEEP_BATCH = 50
"""Seeds per sweep task: :func:`run_batch` runs a task's seeds as one batch per case."""


def check_sweep_value(name: str, value: float) -> None:
    """Refuse a swept value :func:`run_seed` cannot take (``object_spread`` in [0, 1)).

    Raises:
        ConfigurationError: The value, named.
    """
    if name == "object_spread" and not 0.0 <= value < 1.0:
        raise ConfigurationError("object_spread", value, "must be in [0, 1)")


def seed_cases(seed: int, object_spread: float = OBJECT_SPREAD) -> dict[str, Case]:
    """Return every case with the objects drawn for ``seed`` (module docstring).

    Raises:
        ConfigurationError: ``object_spread`` outside ``[0, 1)``.
    """
    check_sweep_value("object_spread", object_spread)
    rng = np.random.default_rng(seed)
    objects = {
        NOMINAL_OBJECT: NOMINAL_OBJECT.drawn(rng, object_spread),
        HEAVY_OBJECT: HEAVY_OBJECT.drawn(rng, object_spread),
    }
    return {name: replace(case, grasped=objects[case.grasped]) for name, case in CASES.items()}


def _duration(quick: bool) -> float:
    return 0.5 if quick else 1.0


def run_seed(
    seed: int,
    *,
    quick: bool,
    keep_logs: bool,
    progress: bool,
    object_spread: float = OBJECT_SPREAD,
) -> SeedRun:
    """Run every case on the objects drawn for ``seed``; the logs when ``keep_logs``."""
    duration = _duration(quick)
    cases: Cases = {}
    logs: dict[str, Log] = {}
    for name, case in seed_cases(seed, object_spread).items():
        log = simulate(case, duration, progress)
        cases[name] = case_metrics(case, log)
        if keep_logs:
            logs[name] = log
    return SeedRun(cases, logs)


def run_batch(
    seeds: Sequence[int], *, quick: bool, object_spread: float = OBJECT_SPREAD
) -> list[Cases]:
    """Return :func:`run_seed`'s case metrics for each seed, each case one batch over the seeds.

    The trials of a case differ only in the drawn object, so each case runs as one
    :class:`~interact.gripper.otoole_trials.GripperTrials` batch over ``seeds``: the same
    operations as the scalar trials on arrays (to 1e-9 wherever a run does not amplify
    the last bit; the cases that chatter on the backlash part within the spread of the
    seeds). Worth it from ~10 seeds a batch on: a batch's cost is nearly flat in its size.
    """
    return batch_cases(seeds, _duration(quick), object_spread)


def batch_cases(
    seeds: Sequence[int],
    duration: float,
    object_spread: float = OBJECT_SPREAD,
    names: Sequence[str] | None = None,
) -> list[Cases]:
    """Return the metrics of the cases ``names`` (default all) per seed, each case one batch."""
    drawn = [seed_cases(seed, object_spread) for seed in seeds]
    per_seed: list[Cases] = [{} for _ in seeds]
    for name in names if names is not None else CASES:
        plant, controller, period = build(CASES[name])
        objects = [cases[name].grasped for cases in drawn]
        trials = GripperTrials(
            plant,
            controller,
            object_mass_kg=[o.mass_kg for o in objects],
            mu_s=[o.mu_s for o in objects],
            mu_d=[o.mu_d for o in objects],
        )
        results = trials.run(duration, period, keep_series=True)
        for k, cases in enumerate(drawn):
            series = {key: values[:, k] for key, values in results.series.items()}
            per_seed[k][name] = series_metrics(
                cases[name], results.time, series, plant.finger_damping
            )
    return per_seed


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters: every case runs 1 s (0.5 s when ``quick``)."""
    gains = linear_control_gains(NominalGrasp(), (-10.0, 300.0, 1.0), -20.0)
    parameters: dict[str, Any] = {
        "duration_s": _duration(quick),
        "release_s": RELEASE_S,
        "control_period_s": CONTROL_PERIOD_S,
        "rig_period_s": RIG_PERIOD_S,
        "object_spread": OBJECT_SPREAD,
        "cases": {
            name: vars(case) | {"grasped": vars(case.grasped)} for name, case in CASES.items()
        },
        "eq11_gains_for_S_low": gains.tolist(),
        "chatter_cutoff_hz": CHATTER_CUTOFF_HZ,
        "rig_filter_hz": RIG_FILTER_HZ,
        "rig_torque_limit_nm": RIG_TORQUE_LIMIT_NM,
    }
    return parameters


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    return Showcase(_figures(shown.logs), Replay(otoole_gripper(), shown.logs["fsmc_nominal"]))


PAPER = "O'Toole et al. 2010"
BLACK = {"color": "black", "lw": 1.0, "zorder": 3}
LIGHT_GREY = {"color": "0.7", "lw": 2.4, "zorder": 1}
BLUE = {"color": "tab:blue", "lw": 1.2, "zorder": 2}
"""The paper's black and light grey lines; light grey drawn thick behind, so both show."""

Run = tuple[str, str, dict[str, Any]]
"""One line of a figure: (case, legend label, line style)."""


def _figures(logs: dict[str, Log]) -> dict[str, Any]:
    figures = {
        stem: _position_and_slip(logs, title, panels) for stem, (title, panels) in _PANELS.items()
    }
    figures["fig8_observer"] = _observer_figure(logs)
    return figures


_PANELS: dict[str, tuple[str, Sequence[tuple[str, Sequence[Run]]]]] = {
    "fig4_inertia_mismatch": (
        f"{PAPER}, Fig. 4: FSMC and PD, the plant's finger inertia J at the model's and twice it",
        [
            (
                "FSMC",
                [
                    ("fsmc_nominal", "J = 0.05 kg m^2", BLACK),
                    ("fsmc_inertia", "J = 0.1 kg m^2", LIGHT_GREY),
                ],
            ),
            (
                "PD",
                [
                    ("pd_nominal", "J = 0.05 kg m^2", BLACK),
                    ("pd_inertia", "J = 0.1 kg m^2", LIGHT_GREY),
                ],
            ),
        ],
    ),
    "fig5_backlash_delay": (
        f"{PAPER}, Fig. 5: FSMC with a larger backlash and delay",
        [
            (
                "FSMC",
                [
                    ("fsmc_nominal", "backlash 1.2e-3 rad, delay 0.1 ms", BLACK),
                    ("fsmc_backlash_delay", "backlash 2.4e-3 rad, delay 1 ms", LIGHT_GREY),
                ],
            ),
        ],
    ),
    "fig6_boundary_layer": (
        f"{PAPER}, Fig. 6: a wider boundary layer w against the larger backlash and delay",
        [
            (
                "FSMC, 2.4e-3 rad, 1 ms",
                [
                    ("fsmc_backlash_delay", "w = 1", LIGHT_GREY),
                    ("fsmc_backlash_delay_w10", "w = 10", BLACK),
                ],
            ),
        ],
    ),
    "fig7_objects": (
        f"{PAPER}, Fig. 7: FSMC and PD on the nominal and on a heavy, smooth object",
        [
            (
                "0.3 kg, mu_s 0.8, mu_d 0.6",
                [("fsmc_nominal", "FSMC", LIGHT_GREY), ("pd_nominal", "PD", BLACK)],
            ),
            (
                "1 kg, mu_s 0.4, mu_d 0.2",
                [
                    ("fsmc_heavy", "FSMC", LIGHT_GREY),
                    ("pd_heavy", "PD", BLACK),
                    ("smc_fixed_heavy", "SMC, S11 = S_low", BLUE),
                ],
            ),
        ],
    ),
    "fig10_rig": (
        f"{PAPER}, Fig. 10 analogue: the simulated rig, w = 1 and 10",
        [
            (
                "FSMC, rig at 1 kHz, quantised, filtered",
                [("rig_w1", "w = 1", BLACK), ("rig_w10", "w = 10", LIGHT_GREY)],
            )
        ],
    ),
}
"""Figs. 4-7 and 10: (title, [(panel title, its runs)]), one column of panels each."""


def _position_and_slip(
    logs: dict[str, Log], title: str, panels: Sequence[tuple[str, Sequence[Run]]]
) -> Any:
    """Return gripper position (top) and object slip (bottom), one column per panel."""
    theta0 = NominalGrasp().contact_angle_rad
    figure = new_figure(max(6.5, 5.5 * len(panels)), 6.5)
    axes = figure.subplots(2, len(panels), squeeze=False, sharex=True)
    for column, (panel, runs) in enumerate(panels):
        position_axis, slip_axis = axes[:, column]
        for case, label, style in runs:
            log = logs[case]
            position = 1e3 * (log["true.finger_angle"] - theta0)
            position_axis.plot(log.time, position, label=label, **style)
            slip_axis.plot(log.time, 1e3 * log["true.slip"], label=label, **style)
        position_axis.set_title(f"{panel}: gripper position")
        position_axis.set_ylabel("theta - theta0 [mrad]")
        slip_axis.set_title(f"{panel}: object slip")
        slip_axis.set_ylabel("slip [mm]")
        slip_axis.set_xlabel("time [s]")
    legend_below(figure, ncols=3)
    figure.suptitle(title)
    return figure


def _observer_figure(logs: dict[str, Log]) -> Any:
    theta0 = NominalGrasp().contact_angle_rad
    figure = new_figure(7, 4.5)
    axis = figure.subplots()
    for case, label, style in (
        ("fsmc_nominal", "0.3 kg, mu_s 0.8, mu_d 0.6", BLACK),
        ("fsmc_heavy", "1 kg, mu_s 0.4, mu_d 0.2", LIGHT_GREY),
    ):
        log = logs[case]
        axis.plot(log.time, 1e3 * (log["ctrl.rest_position"] - theta0), label=label, **style)
    axis.set_xlabel("time [s]")
    axis.set_ylabel("observer output theta_d - theta0 [mrad]")
    legend_below(figure, ncols=2)
    figure.suptitle(f"{PAPER}, Fig. 8: disturbance observer output (eq 6-8), FSMC, two objects")
    return figure


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports (both durations run the same cases)."""
    return list(CASES)


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run otoole2010 [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
