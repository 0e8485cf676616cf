"""Dubey, Crowder & Chappell 1999: fuzzy grasp with a photoelastic slip sensor (seed 001).

The DC-motor finger of Fig. 3 closes on the photoelastic sensor (PES) or on an object
pressed against it, under the Mamdani controller of sec 4 (Fig. 5's FAM, read from the
shipped ``urdf/dubey_grasp.fis``): slip from the PES through the processing of Fig. 4,
force from the FSR, motor torque out. Cases: no object (Fig. 8); the 0.063 kg steel bar,
let go by the hand at 2.5 s and pulled at 5-6 s, 7-9 s and 11 s (Fig. 9); the 0.075 kg
brass bar (Fig. 10); the brass bar pulled at 10-11 s under the force relaxation of
Fig. 11 (Fig. 12), and the steel bar likewise; the steel bar's case again with the
loop at the paper's 16 Hz. Each holding force is reported next to the paper's and next
to ``m g / mu`` for the simulated object, and the controller's achievable loop rate
next to the paper's 16 Hz.

Why each choice below, how the relaxation's steps were sized and revised, and the
findings in full: docs/experiments/dubey1999.md.

Parameters and sources (see :mod:`interact.sim.dubey_rig` and :mod:`interact.gripper.dubey`):
    Objects: 0.063 kg stainless steel, 0.075 kg brass (sec 5); shapes 50 x 25 x 6.4 mm
        and 50 x 25 x 7.0 mm bars (our choice). Friction: kinetic coefficients of the
        two faces summing to the paper's mu = 0.52 (sec 5), 0.26 each (our split);
        static 5 % higher (our choice). ``m g / mu`` below uses the paper's mu = 0.52:
        1.189 N (steel) and 1.415 N (brass). LuGre sigma0 = 1e4 N/m, sigma1 = 20 N s/m,
        sigma2 = 0.05 N s/m per face, vs = 1 mm/s (our choices; vs from Canudas de Wit
        et al. 1995).
    Finger: lever 56.1 mm and 0.069 N m offset (fitted to the paper's steady
        torque-force pairs of Figs. 8-10), split into a 0.064 N m return spring preload
        and 0.005 N m of gearhead Coulomb friction (break-away 1.3 times higher, our
        choice); torque limit 0.256 N m (3.33 N at the tip, sec 3); inertia 1e-3 kg m^2
        and gearhead viscous 0.03 N m s/rad (our choices); foam pad 3000 N/m,
        Hunt-Crossley 3 s/m (our choices).
    Sensors: PES range 1.7 N (sec 2), 12 bits, 0.4 mN noise, sampled at 2 kHz (our
        choice); slip signal amplitude 0.2 N_s (1 - exp(-v / 10 mm/s)), frequency
        200 Hz + v / 5 um up to 800 Hz (our model, :mod:`interact.sim.dubey_rig`); FSR
        30 ms response plus 10 % creep at 0.8 s (sec 5: steady "after around 2.5 s"),
        5 mN noise (our choices).
    Controller: Fig. 5's FAM, triangular evenly overlapping sets, max-min, centroid
        (sec 4); slip universe 0-0.15 N, force 0-2 N, torque peaks 80 mN m + 45 mN m k
        (our tuning on the no-object case); Fig. 4: a fourth-order 100 Hz high-pass for
        the AC/DC split, the rectified peak of each 10 ms block released at 10 ms
        between blocks, 2 mN noise floor (our choices). Control period 10 ms (100 Hz,
        our choice; the paper's 16 Hz runs in case ``steel_16hz``).
    Relaxation (Fig. 11; our choices, sized from the rig's physics against the claim's
        band 0.1 m g / mu = 0.119 N for steel): armed by a slip (above 5 mN of AC
        peak) after 3 s of stable grasp, relaxing after 3 s without slip (Fig. 12),
        back to the fuzzy loop after 0.3 s without slip; 3 mN m down every 2 s (the
        paper's 2-4 s); 1.8 mN m up every 10 ms period, the first step also crossing
        the gearhead's Coulomb friction (2 F_c = 10 mN m); a slip input above 0.15 N
        while relaxing hands over to the fuzzy loop, except in the increment loop
        (:class:`interact.gripper.dubey.ForceRelaxation`).
    Hand: lets the object go over 0.5 s from 2.5 s (our choice). Pulls (our choice, the
        paper gives none): 0.2 N at 5-6 s, 0.4 N at 7-9 s and 0.6 N at 11-11.3 s on the
        steel bar, 0.3 N at 10-11 s in the relaxation runs; raised-cosine edges of 0.1 s
        (0.05 s for the short 0.6 N pull).
    Durations: no object 6 s, steel 14 s, brass 8 s, relaxation runs 40 s; --quick
        shortens the first three to 4 s, 13 s and 6 s and keeps the relaxation runs
        (their claims need the whole relaxation).
    Seeds (5 with --quick, 20 without) draw the sensors' noise: the PES's 0.4 mN and
        the FSR's 5 mN (:class:`interact.sim.dubey_rig.RigSensors`, from
        ``default_rng(seed)``); the objects, the finger and the pulls are the same on
        every seed. Each paper claim must hold on >= 80 % of the seeds; the shipped
        .fis file's agreement (deterministic) on every seed.

What the simulation shows (seeds 0-19 full; the quick run's seeds 0-9 agree): 12 of
the 14 claims hold, 11 of them on every seed. The fuzzy grasp lands 1.2-6.6 % (brass)
and 3.4-10.0 % (steel) above ``m g / mu``, as the paper's 1.45 N and 1.25 N do; the
relaxation brings a pull-locked grasp (+25 % to +45 %) down to +2.3 to +7.7 % (brass)
and +6.8 to +10.2 % (steel). At the paper's 16 Hz two claims fail: the steel bar is
held within +25 % on only 12 of 20 seeds, and the 0.4 N pull at 7-9 s pulls it out of
the grip on every seed (one period of 62.5 ms between torque steps closes the finger
too late). At 100 Hz every claim holds.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from interact.experiments._plotting import legend_below, new_figure, plot_behind

from interact.experiment import (
    EVERY_SEED,
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.gripper.dubey import (
    ForceRelaxation,
    FuzzyGraspController,
    RelaxationMode,
    dubey_fuzzy_system,
    load_dubey_fis,
    shipped_fis,
)
from interact.log import Log
from interact.loop import run as run_loop
from interact.robot import load_robot
from interact.sim.dubey_rig import (
    FINGER_JOINT,
    DubeyRig,
    GraspedObject,
    Perturbation,
    RigParameters,
    brass_bar,
    steel_bar,
)
from interact.types import Command, Controller, Observation

NAME = "dubey1999"
GRAVITY = 9.81
PAPER_MU = 0.52
PAPER_LOOP_HZ = 16.0
CONTROL_PERIOD_S = 0.01
RELEASE_S = 2.5
STEEL_PULLS = (
    Perturbation(5.0, 1.0, 0.2),
    Perturbation(7.0, 2.0, 0.4),
    Perturbation(11.0, 0.3, 0.6, ramp_s=0.05),
)
RELAXATION_PULL = Perturbation(10.0, 1.0, 0.3)
HOLD_WINDOW_S = 1.0
RELAXATION_DURATION_S = 40.0  # a relaxation from +44 % in 3 mN m steps every 2 s ends by 35 s
RECOVERY_DELAY_S = 0.5
CASES = ("no_object", "steel", "brass", "brass_relaxation", "steel_relaxation", "steel_16hz")


@dataclass
class _TimedController:
    """A controller wrapper that records the wall time of each ``step`` (for the loop rate)."""

    inner: Controller

    def __post_init__(self) -> None:
        self.seconds: list[float] = []

    def reset(self, observation: Observation) -> None:
        self.inner.reset(observation)

    def step(self, t: float, observation: Observation) -> Command:
        started = wallclock.perf_counter()
        command = self.inner.step(t, observation)
        self.seconds.append(wallclock.perf_counter() - started)
        return command


def _simulate(
    grasped: GraspedObject | None,
    controller: Controller,
    duration: float,
    pulls: Sequence[Perturbation] = (),
    seed: int = 0,
    period: float = CONTROL_PERIOD_S,
    progress: bool = False,
) -> tuple[Log, _TimedController, DubeyRig]:
    rig = DubeyRig(
        grasped=grasped,
        parameters=RigParameters(release_time_s=RELEASE_S),
        perturbations=pulls,
        rng=np.random.default_rng(seed),
    )
    timed = _TimedController(controller)
    log = run_loop(rig, timed, duration, period, progress=progress, metadata={"seed": seed})
    return log, timed, rig


def _mean(log: Log, name: str, start: float, stop: float) -> float:
    values = log[name]
    values = values if values.ndim == 1 else values[:, 0]
    return float(np.mean(values[log.window(start, stop)]))


def _min_force(rig: DubeyRig) -> float:
    """``m g / mu`` with the paper's mu (N): its minimum holding force, sec 5."""
    return rig.object_mass * GRAVITY / PAPER_MU


def _no_object(duration: float, seed: int, progress: bool) -> tuple[dict[str, float], Log, float]:
    log, timed, _ = _simulate(None, FuzzyGraspController(), duration, seed=seed, progress=progress)
    end = log.time[-1] + CONTROL_PERIOD_S
    force = log["true.finger_force"]
    touch = float(log.time[np.argmax(force > 0.01)])
    torque = log["cmd.effort"][:, 0]
    metrics = {
        "steady_force_n": _mean(log, "true.finger_force", end - HOLD_WINDOW_S, end),
        "steady_fsr_n": _mean(log, "obs.fsr_force", end - HOLD_WINDOW_S, end),
        "steady_pes_force_n": _mean(log, "ctrl.pes_force", end - HOLD_WINDOW_S, end),
        "steady_torque_mnm": 1e3 * _mean(log, "cmd.effort", end - HOLD_WINDOW_S, end),
        "touch_time_s": touch,
        "impact_peak_torque_mnm": 1e3 * float(np.max(torque[log.time >= touch])),
        "paper_force_n": 1.0,
        "paper_torque_mnm": 125.0,
        "paper_impact_torque_mnm": 200.0,
    }
    return metrics, log, float(np.median(timed.seconds))


def _holding(log: Log, rig: DubeyRig, start: float, stop: float) -> dict[str, float]:
    minimum = _min_force(rig)
    force = _mean(log, "true.finger_force", start, stop)
    grasped = rig.grasped
    static = rig.object_mass * GRAVITY / grasped.mu_static if grasped is not None else float("nan")
    return {
        "holding_force_n": force,
        "holding_fsr_n": _mean(log, "obs.fsr_force", start, stop),
        "holding_torque_mnm": 1e3 * _mean(log, "cmd.effort", start, stop),
        "mg_over_mu_n": minimum,
        "static_minimum_n": static,
        "holding_excess_pct": 100.0 * (force / minimum - 1.0),
        "holding_slip_rate_mm_per_s": 1e3
        * float(np.max(np.abs(log["true.slip_rate"][log.window(start, stop)]))),
    }


def _steel(
    duration: float, seed: int, progress: bool, period: float = CONTROL_PERIOD_S
) -> tuple[dict[str, float], Log]:
    log, _, rig = _simulate(
        steel_bar(), FuzzyGraspController(), duration, STEEL_PULLS, seed, period, progress
    )
    metrics = _holding(log, rig, STEEL_PULLS[0].start_s - HOLD_WINDOW_S, STEEL_PULLS[0].start_s)
    metrics["control_rate_hz"] = 1.0 / period
    metrics["paper_holding_n"] = 1.25
    metrics["paper_minimum_n"] = 1.2
    metrics["release_slip_mm"] = 1e3 * float(log["true.slip"][log.window(0.0, 5.0)][-1])
    torque = log["cmd.effort"][:, 0]
    slip = log["true.slip"]
    for k, pull in enumerate(STEEL_PULLS, start=1):
        start, end = pull.start_s, pull.start_s + pull.duration_s
        before = log.window(start - 0.5, start)
        during = log.window(start, end + 0.3)
        after = log.window(end + RECOVERY_DELAY_S, end + RECOVERY_DELAY_S + 0.4)
        metrics[f"pull{k}_n"] = pull.tangential_n
        metrics[f"pull{k}_torque_before_mnm"] = 1e3 * float(np.mean(torque[before]))
        metrics[f"pull{k}_torque_peak_mnm"] = 1e3 * float(np.max(torque[during]))
        metrics[f"pull{k}_slip_mm"] = 1e3 * float(slip[during][-1] - slip[before][-1])
        metrics[f"pull{k}_slip_rate_after_mm_per_s"] = 1e3 * float(
            np.max(np.abs(log["true.slip_rate"][after]))
        )
        metrics[f"pull{k}_force_after_n"] = float(np.mean(log["true.finger_force"][after]))
    metrics["dropped"] = float(log["true.dropped"][-1])
    return metrics, log


def _brass(duration: float, seed: int, progress: bool) -> tuple[dict[str, float], Log]:
    log, _, rig = _simulate(
        brass_bar(), FuzzyGraspController(), duration, seed=seed, progress=progress
    )
    end = log.time[-1] + CONTROL_PERIOD_S
    metrics = _holding(log, rig, end - HOLD_WINDOW_S, end)
    metrics["paper_holding_n"] = 1.45
    metrics["dropped"] = float(log["true.dropped"][-1])
    return metrics, log


def _gearhead_friction_nm() -> float:
    """Return the finger's gearhead Coulomb friction (N m), the URDF's ``<dynamics friction>``."""
    model = load_robot("dubey_finger").model
    return float(model.friction[model.joints[model.getJointId(FINGER_JOINT)].idx_v])


def _relaxation(
    grasped: GraspedObject,
    duration: float,
    seed: int,
    progress: bool,
    drive_friction_nm: float | None = None,
) -> tuple[dict[str, float], Log]:
    """Run a relaxation case; ``drive_friction_nm`` None reads the gearhead's from the URDF."""
    friction = _gearhead_friction_nm() if drive_friction_nm is None else drive_friction_nm
    controller = ForceRelaxation(drive_friction_nm=friction)
    log, _, rig = _simulate(
        grasped, controller, duration, (RELAXATION_PULL,), seed, progress=progress
    )
    end = log.time[-1] + CONTROL_PERIOD_S
    pull_end = RELAXATION_PULL.start_s + RELAXATION_PULL.duration_s
    minimum = _min_force(rig)
    mode = log["ctrl.mode"]
    relaxing = np.flatnonzero(mode != RelaxationMode.FUZZY)
    start = float(log.time[relaxing[0]]) if relaxing.size else float("nan")
    stop = float(log.time[relaxing[-1]]) if relaxing.size else float("nan")
    slip = log["true.slip"]
    in_relaxation = slip[relaxing] if relaxing.size else np.zeros(1)
    rate = np.abs(log["true.slip_rate"][relaxing]) if relaxing.size else np.zeros(1)
    metrics = _holding(log, rig, end - HOLD_WINDOW_S, end)
    before = _mean(
        log, "true.finger_force", RELAXATION_PULL.start_s - HOLD_WINDOW_S, RELAXATION_PULL.start_s
    )
    after = _mean(log, "true.finger_force", pull_end + 1.5, pull_end + 2.5)
    metrics.update(
        {
            "force_before_pull_n": before,
            "force_after_pull_n": after,
            "excess_after_pull_pct": 100.0 * (after / minimum - 1.0),
            "relaxed_force_n": metrics["holding_force_n"],
            "relaxed_excess_pct": metrics["holding_excess_pct"],
            "relaxation_start_s": start,
            "relaxation_end_s": stop,
            "relaxation_slip_mm": 1e3 * float(in_relaxation[-1] - in_relaxation[0]),
            "relaxation_peak_slip_rate_mm_per_s": 1e3 * float(np.max(rate)),
            "relaxations": float(np.count_nonzero(np.diff(relaxing) > 1) + bool(relaxing.size)),
            "dropped": float(log["true.dropped"][-1]),
        }
    )
    if grasped.mass_kg == brass_bar().mass_kg:
        metrics.update({"paper_force_before_n": 1.5, "paper_force_after_n": 1.4})
    return metrics, log


def _fis_agreement() -> float:
    """Largest |torque| difference (N m) between the shipped .fis and the in-code system."""
    slip, force = np.meshgrid(np.linspace(0.0, 0.2, 81), np.linspace(0.0, 2.5, 81))
    with_file = load_dubey_fis().evaluate({"slip": slip, "force": force})["torque"]
    in_code = dubey_fuzzy_system().evaluate({"slip": slip, "force": force})["torque"]
    return float(np.max(np.abs(with_file - in_code)))


def _durations(quick: bool) -> dict[str, float]:
    """Durations (s) of the no-object, steel and brass runs (module docstring)."""
    if quick:
        return {"no_object": 4.0, "steel": 13.0, "brass": 6.0}
    return {"no_object": 6.0, "steel": 14.0, "brass": 8.0}


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Run the six cases (Figs. 8-12, and steel at the paper's 16 Hz) with ``seed``'s noise."""
    durations = _durations(quick)
    cases: Cases = {}
    logs: dict[str, Log] = {}
    cases["no_object"], logs["no_object"], step_s = _no_object(
        durations["no_object"], seed, progress
    )
    cases["steel"], logs["steel"] = _steel(durations["steel"], seed, progress)
    cases["steel_16hz"], logs["steel_16hz"] = _steel(
        durations["steel"], seed, progress, period=1.0 / PAPER_LOOP_HZ
    )
    cases["brass"], logs["brass"] = _brass(durations["brass"], seed, progress)
    for case, grasped in (("brass_relaxation", brass_bar()), ("steel_relaxation", steel_bar())):
        cases[case], logs[case] = _relaxation(grasped, RELAXATION_DURATION_S, seed, progress)
    mu_from_steel = steel_bar().mass_kg * GRAVITY / cases["steel"]["holding_force_n"]
    cases["loop"] = {
        "control_rate_hz": 1.0 / CONTROL_PERIOD_S,
        "paper_loop_rate_hz": PAPER_LOOP_HZ,
        "controller_step_us": 1e6 * step_s,
        "achievable_rate_hz": 1.0 / step_s,
        "fis_max_difference_nm": _fis_agreement(),
        "mu_from_steel": mu_from_steel,
        "brass_mass_back_calculated_kg": cases["brass"]["holding_force_n"]
        * mu_from_steel
        / GRAVITY,
        "paper_brass_mass_back_calculated_kg": 0.0768,
    }
    return SeedRun(cases, logs if keep_logs else {})


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters (``quick``: shorter no-object, steel and brass runs)."""
    parameters: dict[str, Any] = {
        "quick": quick,
        "control_period_s": CONTROL_PERIOD_S,
        "release_s": RELEASE_S,
        "paper_mu": PAPER_MU,
        "steel_pulls": [(p.start_s, p.duration_s, p.tangential_n) for p in STEEL_PULLS],
        "relaxation_pull": (
            RELAXATION_PULL.start_s,
            RELAXATION_PULL.duration_s,
            RELAXATION_PULL.tangential_n,
        ),
        "fis": str(shipped_fis()),
        "durations_s": {**_durations(quick), "relaxation": RELAXATION_DURATION_S},
    }
    return parameters


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    figures = {f"dubey1999_{case}": _figure(log, case) for case, log in shown.logs.items()}
    return Showcase(figures, Replay(load_robot("dubey_finger"), shown.logs["steel"]))


def _recovery(steel: dict[str, float]) -> float:
    """Largest slip rate 0.5-0.9 s after a pull (mm/s); infinite once the bar is dropped."""
    if steel["dropped"] != 0.0:
        return float("inf")
    return max(steel[f"pull{k}_slip_rate_after_mm_per_s"] for k in range(1, len(STEEL_PULLS) + 1))


def _smallest_torque_rise(steel: dict[str, float]) -> float:
    """Return the smallest rise of the motor torque over the pulls on steel (mN m)."""
    return min(
        steel[f"pull{k}_torque_peak_mnm"] - steel[f"pull{k}_torque_before_mnm"]
        for k in range(1, len(STEEL_PULLS) + 1)
    )


def _relaxation_slip(relaxation: dict[str, float]) -> float:
    """Return the slip during a relaxation (mm); infinite once the object is dropped."""
    return relaxation["relaxation_slip_mm"] if relaxation["dropped"] == 0.0 else float("inf")


def _relaxation_claims(case: str, figure: str) -> list[SeedClaim]:
    name = case.split("_")[0]
    return [
        SeedClaim.at_most(
            f"relaxation, {name} ({figure}): holding force within +10 % of m g / mu (%)",
            lambda c: c[case]["relaxed_excess_pct"],
            10.0,
        ),
        SeedClaim.at_most(
            f"relaxation, {name}: the object is not dropped (slip during relaxation, mm)",
            lambda c: _relaxation_slip(c[case]),
            RigParameters().grip_length_m * 1e3,
        ),
    ]


CLAIMS = [
    SeedClaim.at_most(
        "fuzzy grasp, steel (Fig. 9): steady holding force within +25 % of m g / mu (%)",
        lambda c: c["steel"]["holding_excess_pct"],
        25.0,
    ),
    SeedClaim.at_most(
        "fuzzy grasp, brass (Fig. 10): steady holding force within +25 % of m g / mu (%)",
        lambda c: c["brass"]["holding_excess_pct"],
        25.0,
    ),
    SeedClaim.at_most(
        "fuzzy grasp: the object is held, not creeping (largest slip rate while holding, mm/s)",
        lambda c: max(
            c["steel"]["holding_slip_rate_mm_per_s"], c["brass"]["holding_slip_rate_mm_per_s"]
        ),
        0.1,
    ),
    SeedClaim.at_least(
        "the heavier object gets the larger force (brass - steel holding force, N)",
        lambda c: c["brass"]["holding_force_n"] - c["steel"]["holding_force_n"],
        0.0,
    ),
    SeedClaim.at_least(
        "each pull on the steel bar raises the motor torque (smallest rise, mN m)",
        lambda c: _smallest_torque_rise(c["steel"]),
        5.0,
    ),
    SeedClaim.at_most(
        "the grasp recovers after each pull (largest slip rate 0.5-0.9 s after a pull, mm/s)",
        lambda c: _recovery(c["steel"]),
        0.1,
    ),
    SeedClaim.at_most(
        "at the paper's 16 Hz loop, steel: steady holding force within +25 % of m g / mu (%)",
        lambda c: c["steel_16hz"]["holding_excess_pct"],
        25.0,
        reason="one 62.5 ms period between torque steps: the loop overshoots the holding "
        "force before the slip signal comes back (at 100 Hz it holds)",
    ),
    SeedClaim.at_most(
        "at the paper's 16 Hz loop, the grasp recovers after each pull (as above, mm/s)",
        lambda c: _recovery(c["steel_16hz"]),
        0.1,
        reason="the 0.4 N pull (our choice) pulls the bar out of the grip: at 16 Hz the "
        "finger closes too late",
    ),
    *_relaxation_claims("brass_relaxation", "Fig. 12"),
    *_relaxation_claims("steel_relaxation", "Fig. 11"),
    SeedClaim.at_most(
        "the shipped dubey_grasp.fis gives the in-code rule base's torques (max diff., N m)",
        lambda c: c["loop"]["fis_max_difference_nm"],
        1e-12,
        on=EVERY_SEED,
    ),
    SeedClaim.at_least(
        "the fuzzy controller keeps up with the paper's 16 Hz loop (achievable rate, Hz)",
        lambda c: c["loop"]["achievable_rate_hz"],
        PAPER_LOOP_HZ,
    ),
]
"""The paper's claims, each a function of one seed's case metrics."""


PAPER = "Dubey et al. 1999"
CASE_TITLES = {
    "no_object": f"{PAPER}, Fig. 8: controller characteristics, no object, no slip",
    "steel": f"{PAPER}, Fig. 9: controller characteristics, holding the 0.063 kg steel bar",
    "brass": f"{PAPER}, Fig. 10: controller characteristics, holding the 0.075 kg brass bar",
    "brass_relaxation": f"{PAPER}, Fig. 12: the brass bar with force relaxation (Fig. 11)",
    "steel_relaxation": f"{PAPER}, Figs. 11-12's force relaxation on the steel bar "
    "(not in the paper)",
    "steel_16hz": f"{PAPER}, Fig. 9's steel bar with the loop at the paper's 16 Hz",
}
"""Each case's figure title: the paper figure it reproduces."""


def _figure(log: Log, case: str) -> Any:
    figure = new_figure(8, 9.5)
    torque_axis, pes_axis, fsr_axis, slip_axis = figure.subplots(4, 1, sharex=True)
    _draw_torque(torque_axis, log)
    _draw_measured_and_true(
        pes_axis, log, ("ctrl.pes_force", "PES force, DC part", "C0"), "true.support_force"
    )
    pes_axis.set_ylabel("PES force [N]")
    pes_axis.set_title("force on the photoelastic sensor (PES): measured against true load")
    _draw_measured_and_true(
        fsr_axis, log, ("obs.fsr_force", "FSR force", "C3"), "true.finger_force"
    )
    fsr_axis.set_ylabel("fingertip force [N]")
    fsr_axis.set_title("fingertip force: FSR against the true pad force")
    _draw_slip(slip_axis, log)
    legend_below(figure, ncols=4, axes=[*figure.axes])
    figure.suptitle(CASE_TITLES[case])
    return figure


def _draw_torque(axis: Any, log: Log) -> None:
    """Draw the motor torque, and the force relaxation's spans when it ran."""
    t = log.time
    axis.plot(t, 1e3 * log["cmd.effort"][:, 0], color="k", lw=0.8, label="motor torque")
    if "ctrl.mode" in log and np.any(log["ctrl.mode"] != RelaxationMode.FUZZY):
        axis.fill_between(
            t,
            0,
            1,
            where=log["ctrl.mode"] != RelaxationMode.FUZZY,
            color="orange",
            alpha=0.2,
            transform=axis.get_xaxis_transform(),
            label="force relaxation (Fig. 11)",
        )
    axis.set_ylabel("motor torque [mN m]")
    axis.set_title("motor torque (the fuzzy controller's output)")


def _draw_measured_and_true(
    axis: Any, log: Log, measured: tuple[str, str, str], true_signal: str
) -> None:
    """Draw a true force thick and light, the measured ``(signal, label, colour)`` on top."""
    plot_behind(axis, log.time, log[true_signal], "true force (support load, pad force)")
    signal, label, colour = measured
    axis.plot(log.time, log[signal], color=colour, lw=0.7, label=label)


def _draw_slip(axis: Any, log: Log) -> None:
    """Draw the slip input (AC peak of the PES) and, on a second y axis, the true slip."""
    axis.plot(log.time, log["ctrl.slip"], color="C2", lw=0.8, label="slip input (AC peak)")
    axis.set_ylabel("slip signal [N]")
    axis.set_xlabel("time [s]")
    axis.set_title("slip: the controller's input (left axis) and the true slip (right axis)")
    true_axis = axis.twinx()
    true_axis.plot(
        log.time, 1e3 * log["true.slip"], color="0.35", ls="--", lw=0.9, label="true slip"
    )
    true_axis.set_ylabel("true slip [mm]")


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: the six runs and the loop's own numbers."""
    return [*CASES, "loop"]


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run dubey1999 [--quick] [--out DIR] [--no-replay]``."""
    return experiment_main(NAME, run, argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
