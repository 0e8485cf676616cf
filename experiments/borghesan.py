"""Friction compensation on a wire haptic interface: free space and a virtual wall.

Borghesan & Melchiorri, "Model and Modeless Friction Compensation: Application to a
Defective Haptic Interface" (seed 003), sec 4. A simulated user moves the thimble of the
one-finger rig (``interact.sim.haptic.HapticRig``) under four controllers
(``interact.gripper.friction_compensation``): the force loop alone (``none``), and with
the stick-slip (eq 1), Dahl (eq 3-4) or momentum-observer (eq 9-10) feed-forward.

* Free space (Fig. 5): a constant 0.4 N pretension while the hand strokes back and forth
  at up to 0.4 m/s. Reported: the RMS error of the wire tension about 0.4 N, its
  direction-dependent bias (mean tension at ``v > 0.15 m/s`` minus at
  ``v < -0.15 m/s``) and its RMS error near zero velocity (``|v| < 0.03 m/s``).
* Virtual wall (Fig. 6): 0.4 N + 3 N/mm beyond 60 mm; the hand pushes 7 mm past the
  wall, holds, and withdraws. Reported: the oscillation left at the end of the hold
  (peak-to-peak slider position over its last 0.5 s, settled below 5 encoder counts =
  20 um, and the peak-to-peak tension), the cone (RMS of the tension about the
  wall line ``0.4 + K_wall (x - 60 mm)`` from the first contact to the end of the hold)
  and the deepest penetration. Each seed draws where the wall sits against the
  cogging's period (the cogging phase), for all its runs.

How the seed's protocol and damaged numbers were read, the gains tried, and the
findings in full: docs/experiments/borghesan.md.

What the simulation shows (seeds 0-19, full run; the quick run's seeds 0-9 agree):
7 of the 8 claims hold on every seed. The penetration holds on 12 of 20 (60 %, short
of the 80 % the claim asks for; deepest-point ratio 0.967 to 1.033): holding still,
the depth is statics; the observer renders the wall line exactly (0.891 to 0.893 mm),
while Dahl's static tension error from cogging and stiction shifts its depth either
way with the seed's cogging phase (0.864 to 0.924 mm). The observer's free-space RMS
error is 0.61-0.85 of the best other scheme's, its direction bias at most 8 mN.

Parameters and sources ("seed": seed 003; its extraction dropped zeros, our readings
marked "printed"):
    force-loop gain K = 8: seed sec 4 (kept for every scheme).
    1 ms sampling and control, 4 um encoder: seed sec 2.
    drive friction: break-away 2 N, Coulomb 1.7 N (seed sec 2); viscous "negligible"
        (printed "F v N"): the plant keeps 0.5 N s/m, unknown to the compensators
        (our choice, see ``interact.sim.haptic.rig_friction`` for the LuGre values).
    cogging: 1 N (seed sec 2: "approximately 1 N", not compensated), 20 mm period (our
        choice), on in every run.
    moving mass 0.18 kg, force saturation 15 N: our choices (``urdf/linmot_haptic.urdf``);
        the controllers' nominal model has the mass scaled by a factor within +-5 %,
        drawn per seed.
    load cell: 0.01 N noise, first-order 100 Hz filter in the loop: our choices.
    stick-slip: F_c = 1.7 N, F_b = 2 N (seed), dead zone v_min = 5 mm/s (our choice).
    Dahl: F_c = 1.7 N (seed), alpha = 1 (seed), sigma = 5e4 N/m (our choice).
    momentum observer: L = 1000 rad/s (printed "L = 1 rad/s"; our reading: the limit
        that 1 kHz position sampling sets, sec 3.3; L T = 1).
    pretension 0.4 N, peak hand speed 0.4 m/s (printed ".4"): seed sec 4.1.
    free space 10 s (printed "1s"), 4 s when quick; strokes between 5 mm and 55 mm
        (our choice: left of the wall, as in Fig. 6(a)), 75-100 % of that length,
        peak speed 0.35-0.4 m/s, dwells up to 40 ms, drawn from ``seed``.
    wall at 60 mm (printed "6 mm"), 3 N/mm (printed "3 N/m" and "3 N/mm"): seed sec 4.2;
        3 s per run (seed); the hand rests at 50 mm until 0.3 s, reaches 67 mm at
        0.6 s (0.1 m/s peak), holds until 2.5 s and is back at 50 mm at 2.8 s (ours);
        the approach-speed repeats run the same 50 to 67 mm move from 0.3 s at 0.2, 0.3
        and 0.4 m/s peak for 1 s (ours, their settled depth the mean of the last 0.2 s).
    user: hand stiffness 500 N/m, damping 5 N s/m (``SimulatedHand``, our choice).
    metric windows: the direction bias from ``|v| > 0.15 m/s``, the near-zero-velocity
        error from ``|v| < 0.03 m/s``, both after the first 0.3 s (our choices).
    Seeds (5 with --quick, 20 without) draw the controllers' nominal mass, the
        free-space strokes and the load cell's noise (all from ``default_rng(seed)``),
        and the cogging phase, uniform in [0, 2 pi) from its own stream
        ``default_rng([seed, 3])`` (our choice: where the slider's travel sits against
        the magnet pitch is not known).
    Claims: each must hold on >= 80 % of the seeds.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from interact.experiments._plotting import (
    BEHIND_STYLE,
    legend_below,
    new_figure,
    plot_behind,
)

from interact.experiment import (
    Cases,
    Replay,
    SeedClaim,
    SeededExperiment,
    SeedRun,
    Showcase,
    experiment_main,
)
from interact.gripper.friction_compensation import (
    ConstantTension,
    DahlCompensation,
    ForceLoop,
    ForceReference,
    MomentumObserverCompensation,
    StickSlipCompensation,
    VirtualWall,
)
from interact.log import Log, rms
from interact.loop import run as run_loop
from interact.robot import Robot, load_robot
from interact.sim.haptic import Cogging, HandTrajectory, HapticRig, LoadCell, SimulatedHand

NAME = "borghesan"
GAIN = 8.0
PRETENSION = 0.4
PEAK_SPEED = 0.4
FREE_LOW, FREE_HIGH = 0.005, 0.055
WALL = VirtualWall(position=0.060, stiffness=3000.0, pretension=PRETENSION)
WALL_WAYPOINTS = ((0.0, 0.3, 0.6, 2.5, 2.8), (0.050, 0.050, 0.067, 0.067, 0.050))
WALL_DURATION = 3.0
HOLD_END = 2.5
LAST_OF_HOLD = 0.5
SETTLE_BAND_UM = 20.0
OBSERVER_BANDWIDTH = 1000.0
START_METRICS = 0.3
HIGH_SPEED = 0.15
ZERO_SPEED = 0.03
BIAS_BOUND = 0.02
MASS_SCALE = 0.05
PHASE_STREAM = 3  # the cogging phase's own random stream: default_rng([seed, 3])
APPROACH_SPEEDS = (0.2, 0.3, 0.4)
APPROACH_DURATION = 1.0
APPROACH_SETTLED = 0.2
APPROACHED = ("momentum_observer", "dahl")
SCHEMES: dict[str, Callable[..., ForceLoop]] = {
    "none": ForceLoop,
    "stick_slip": StickSlipCompensation,
    "dahl": DahlCompensation,
    "momentum_observer": lambda robot, reference, gain: MomentumObserverCompensation(
        robot, reference, gain, bandwidth=OBSERVER_BANDWIDTH
    ),
}
LABELS = {
    "none": "no compensation",
    "stick_slip": "Stick Slip",
    "dahl": "Dahl",
    "momentum_observer": "Mom. Obs.",
}


def _simulate(
    plant_robot: Robot,
    nominal: Robot,
    scheme: str,
    reference: ForceReference,
    trajectory: HandTrajectory,
    duration: float,
    seed: int,
    progress: bool,
    cogging_phase: float = 0.0,
) -> Log:
    rig = HapticRig(
        plant_robot,
        SimulatedHand(trajectory),
        cogging=Cogging(phase=cogging_phase),
        initial_tension=PRETENSION,
        load_cell=LoadCell(rng=np.random.default_rng(seed)),
    )
    controller = SCHEMES[scheme](nominal, reference, GAIN)
    return run_loop(
        rig,
        controller,
        duration,
        progress=progress,
        metadata={"scheme": scheme, "seed": seed, "cogging_phase": cogging_phase},
    )


def _free_space_metrics(log: Log) -> dict[str, float]:
    t, tension, velocity = log.time, log["true.tension"], log["true.velocity"]
    used = t >= START_METRICS
    error = tension - PRETENSION
    forward = used & (velocity > HIGH_SPEED)
    backward = used & (velocity < -HIGH_SPEED)
    slow = used & (np.abs(velocity) < ZERO_SPEED)
    return {
        "rms_force_error_n": float(rms(error[used], None)),
        "direction_bias_n": float(np.mean(tension[forward]) - np.mean(tension[backward])),
        "near_zero_velocity_rms_error_n": float(rms(error[slow], None)),
        "peak_force_error_n": float(np.max(np.abs(error[used]))),
        "peak_speed_m_per_s": float(np.max(np.abs(velocity))),
        "saturated_samples": float(np.sum(log["ctrl.saturated"])),
    }


def _wall_metrics(log: Log) -> dict[str, float]:
    t, tension, position = log.time, log["true.tension"], log["true.position"]
    inside = position > WALL.position
    contact = float(t[np.argmax(inside)]) if np.any(inside) else float("nan")
    pressing = (t >= contact) & (t < HOLD_END)
    last = (t >= HOLD_END - LAST_OF_HOLD) & (t < HOLD_END)
    wall_line = PRETENSION + WALL.stiffness * np.maximum(position - WALL.position, 0.0)
    deviation = tension - wall_line
    return {
        "first_contact_s": contact,
        "cone_rms_n": float(rms(deviation[pressing], None)),
        "cone_peak_n": float(np.max(np.abs(deviation[pressing]))),
        "final_oscillation_n": float(np.ptp(tension[last])),
        "final_oscillation_position_um": 1e6 * float(np.ptp(position[last])),
        "max_penetration_mm": 1e3 * float(np.max(position[pressing]) - WALL.position),
        "final_penetration_mm": 1e3 * float(np.mean(position[last]) - WALL.position),
        "overshoot_mm": 1e3 * float(np.max(position[pressing]) - np.mean(position[last])),
        "final_tension_n": float(np.mean(tension[last])),
        "saturated_samples": float(np.sum(log["ctrl.saturated"])),
    }


def _approach_metrics(log: Log) -> dict[str, float]:
    t, position = log.time, log["true.position"]
    settled = t >= t[-1] - APPROACH_SETTLED
    deepest = float(np.max(position)) - WALL.position
    return {
        "max_penetration_mm": 1e3 * deepest,
        "overshoot_mm": 1e3 * (deepest - float(np.mean(position[settled]) - WALL.position)),
        "saturated_samples": float(np.sum(log["ctrl.saturated"])),
    }


def _approach(speed: float) -> HandTrajectory:
    """Return the wall run's approach alone: 50 mm to 67 mm from 0.3 s, peak ``speed`` m/s."""
    (_, start, _, _, _), (low, _, high, _, _) = WALL_WAYPOINTS
    return HandTrajectory((0.0, start, start + 1.875 * (high - low) / speed), (low, low, high))


def cogging_phase(seed: int) -> float:
    """Return the seed's cogging phase (rad), uniform in [0, 2 pi) (module docstring)."""
    return float(np.random.default_rng([seed, PHASE_STREAM]).uniform(0.0, 2.0 * np.pi))


def _approach_tag(speed: float) -> str:
    return f"wall_approach_{1e3 * speed:.0f}mm_per_s"


def _free_duration(quick: bool) -> float:
    return 4.0 if quick else 10.0


def run_seed(seed: int, *, quick: bool, keep_logs: bool, progress: bool) -> SeedRun:
    """Free space and the wall for the four schemes, and the approach study, on ``seed``.

    The seed draws the controllers' nominal mass, the free-space strokes, the load
    cell's noise and the cogging phase (module docstring).
    """
    free_duration = _free_duration(quick)
    plant_robot = load_robot("linmot_haptic")
    nominal = plant_robot.perturbed(mass_scale=MASS_SCALE, seed=seed)
    phase = cogging_phase(seed)
    strokes = HandTrajectory.back_and_forth(
        FREE_LOW, FREE_HIGH, PEAK_SPEED, free_duration, np.random.default_rng(seed)
    )

    def simulate(
        scheme: str, reference: ForceReference, hand: HandTrajectory, length: float
    ) -> Log:
        return _simulate(
            plant_robot, nominal, scheme, reference, hand, length, seed, progress, phase
        )

    cases: Cases = {
        "draws": {
            "cogging_phase_deg": float(np.degrees(phase)),
            "nominal_mass_kg": float(nominal.mass_matrix(np.zeros(1))[0, 0]),
            "plant_mass_kg": float(plant_robot.mass_matrix(np.zeros(1))[0, 0]),
        }
    }
    logs: dict[str, Log] = {}
    for scheme in SCHEMES:
        free = simulate(scheme, ConstantTension(PRETENSION), strokes, free_duration)
        wall = simulate(scheme, WALL, HandTrajectory(*WALL_WAYPOINTS), WALL_DURATION)
        cases[f"free_{scheme}"] = _free_space_metrics(free)
        cases[f"wall_{scheme}"] = _wall_metrics(wall)
        if keep_logs:
            logs[f"free_{scheme}"], logs[f"wall_{scheme}"] = free, wall
    # The seed gives no approach speed for the wall: the approach alone (no hold) at
    # faster peak hand speeds, Dahl against the observer (no claim).
    for speed in APPROACH_SPEEDS:
        tag = _approach_tag(speed)
        for scheme in APPROACHED:
            log = simulate(scheme, WALL, _approach(speed), APPROACH_DURATION)
            cases[f"{tag}_{scheme}"] = _approach_metrics(log)
        observer, dahl = (cases[f"{tag}_{scheme}"]["max_penetration_mm"] for scheme in APPROACHED)
        cases[tag] = {
            "peak_hand_speed_m_per_s": speed,
            "depth_ratio_observer_to_dahl": observer / dahl,
        }
    return SeedRun(cases, logs)


def _free_rms_over_best_other(c: Cases) -> float:
    others = [c[f"free_{s}"]["rms_force_error_n"] for s in SCHEMES if s != "momentum_observer"]
    return c["free_momentum_observer"]["rms_force_error_n"] / min(others)


CLAIMS = [
    SeedClaim.at_most(
        "free space: the momentum observer has the smallest RMS tension error about "
        "0.4 N (ratio to the best other scheme)",
        _free_rms_over_best_other,
        1.0,
    ),
    SeedClaim.at_most(
        "free space: the momentum observer has no direction-dependent bias, "
        "|mean F(v > 0.15) - mean F(v < -0.15)| (N; bound: a fifth of the seed's 0.1 N)",
        lambda c: abs(c["free_momentum_observer"]["direction_bias_n"]),
        BIAS_BOUND,
    ),
    SeedClaim.at_most(
        "free space: near zero velocity (|v| < 0.03 m/s) Dahl has the smaller RMS "
        "error of the two model-based schemes (ratio Dahl / stick-slip)",
        lambda c: (
            c["free_dahl"]["near_zero_velocity_rms_error_n"]
            / c["free_stick_slip"]["near_zero_velocity_rms_error_n"]
        ),
        1.0,
    ),
    SeedClaim.at_least(
        "virtual wall, K = 8: the stick-slip scheme keeps oscillating, peak-to-peak "
        "slider position over the last 0.5 s of the hold (um; bound: 5 counts)",
        lambda c: c["wall_stick_slip"]["final_oscillation_position_um"],
        SETTLE_BAND_UM,
    ),
    SeedClaim.at_most(
        "virtual wall: the Dahl scheme settles, peak-to-peak slider position over the "
        "last 0.5 s of the hold (um; bound: 5 counts)",
        lambda c: c["wall_dahl"]["final_oscillation_position_um"],
        SETTLE_BAND_UM,
    ),
    SeedClaim.at_most(
        "virtual wall: the momentum-observer scheme settles, peak-to-peak slider "
        "position over the last 0.5 s of the hold (um; bound: 5 counts)",
        lambda c: c["wall_momentum_observer"]["final_oscillation_position_um"],
        SETTLE_BAND_UM,
    ),
    SeedClaim.at_most(
        "virtual wall: the momentum observer has the narrower cone, ratio of its RMS "
        "tension about the wall line to Dahl's",
        lambda c: c["wall_momentum_observer"]["cone_rms_n"] / c["wall_dahl"]["cone_rms_n"],
        1.0,
    ),
    SeedClaim.at_most(
        "virtual wall: the momentum observer has the smaller penetration, ratio of its "
        "deepest point to Dahl's",
        lambda c: (
            c["wall_momentum_observer"]["max_penetration_mm"] / c["wall_dahl"]["max_penetration_mm"]
        ),
        1.0,
    ),
]
"""The seed's claims (sec 4.1-4.2), each a function of one seed's case metrics."""


def _parameters(quick: bool) -> dict[str, Any]:
    """Return the run's parameters: free space 10 s (4 s when ``quick``), the 3 s virtual wall."""
    parameters: dict[str, Any] = {
        "gain": GAIN,
        "pretension_n": PRETENSION,
        "peak_hand_speed_m_per_s": PEAK_SPEED,
        "free_space_s": _free_duration(quick),
        "free_range_m": [FREE_LOW, FREE_HIGH],
        "wall_position_m": WALL.position,
        "wall_stiffness_n_per_m": WALL.stiffness,
        "wall_hand_waypoints": [list(WALL_WAYPOINTS[0]), list(WALL_WAYPOINTS[1])],
        "observer_bandwidth_rad_per_s": OBSERVER_BANDWIDTH,
        "nominal_mass_scale": MASS_SCALE,
        "wall_approach_speeds_m_per_s": list(APPROACH_SPEEDS),
        "quick": quick,
    }
    return parameters


def _showcase(shown: SeedRun, quick: bool) -> Showcase:
    plant_robot = load_robot("linmot_haptic")
    return Showcase(_figures(shown.logs), Replay(plant_robot, shown.logs["wall_momentum_observer"]))


PAPER = "Borghesan & Melchiorri"
WALL_WINDOW_MM = (1e3 * WALL.position - 5.0, 1e3 * WALL.position + 1.5)
"""The positions the wall figures show (mm): the last 5 mm before the wall and inside it."""


def _figures(logs: dict[str, Log]) -> dict[str, Any]:
    return {
        "fig5_free_space": _free_space_figure(logs),
        "fig6a_wall_force_position": _wall_force_figure(logs),
        "fig6b_wall_position_time": _wall_position_figure(logs),
    }


def _scheme_panels(title: str) -> tuple[Any, dict[str, Any]]:
    """Return a figure titled ``title`` with one panel per scheme, stacked, by scheme."""
    figure = new_figure(6.5, 9.5)
    axes = figure.subplots(len(SCHEMES), 1, sharex=True, sharey=True)
    for axis, scheme in zip(axes, SCHEMES, strict=True):
        baseline = " (a baseline, not in the paper)" if scheme == "none" else ""
        axis.set_title(LABELS[scheme] + baseline, fontsize=10)
    figure.suptitle(title)
    return figure, dict(zip(SCHEMES, axes, strict=True))


def _free_space_figure(logs: dict[str, Log]) -> Any:
    figure, axes = _scheme_panels(f"{PAPER}, Fig. 5: free space, load-cell force against velocity")
    for scheme, axis in axes.items():
        log = logs[f"free_{scheme}"]
        used = log.time >= START_METRICS
        axis.plot(
            log["ctrl.velocity"][used],
            log["obs.load_cell"][used, 0],
            lw=0.4,
            label="F_cell, measured",
        )
        axis.axhline(PRETENSION, label="ideal: the 0.4 N pretension", **BEHIND_STYLE)
        axis.set_ylabel("F_cell [N]")
    axis.set_xlabel("velocity (encoder difference) [m/s]")
    legend_below(figure, ncols=2, axes=[axis])
    return figure


def _wall_force_figure(logs: dict[str, Log]) -> Any:
    figure, axes = _scheme_panels(
        f"{PAPER}, Fig. 6(a): virtual wall at 60 mm, load-cell force against position"
    )
    line = np.linspace(*WALL_WINDOW_MM, 50)
    for scheme, axis in axes.items():
        log = logs[f"wall_{scheme}"]
        axis.plot(
            1e3 * log["obs.position"][:, 0],
            log["obs.load_cell"][:, 0],
            lw=0.5,
            label="F_cell, measured",
        )
        plot_behind(axis, line, [WALL(0.0, x / 1e3) for x in line], "the wall's force law (ideal)")
        axis.set_ylabel("F_cell [N]")
    axis.set_xlim(*WALL_WINDOW_MM)
    axis.set_xlabel("position [mm]")
    legend_below(figure, ncols=2, axes=[axis])
    return figure


def _wall_position_figure(logs: dict[str, Log]) -> Any:
    figure, axes = _scheme_panels(
        f"{PAPER}, Fig. 6(b): virtual wall at 60 mm, position against time\n"
        "(the approach from 50 mm starts below the window shown)"
    )
    for scheme, axis in axes.items():
        log = logs[f"wall_{scheme}"]
        axis.plot(log.time, 1e3 * log["obs.position"][:, 0], lw=0.7, label="position (encoder)")
        axis.axhline(1e3 * WALL.position, color="k", lw=0.8, ls="--", label="wall surface")
        axis.set_ylabel("position [mm]")
    axis.set_ylim(*WALL_WINDOW_MM)
    axis.set_xlabel("time [s]")
    legend_below(figure, ncols=2, axes=[axis])
    return figure


def case_names(quick: bool) -> list[str]:
    """Return the cases each seed reports: the draws, each scheme's runs, the approaches."""
    names = ["draws", *(f"{kind}_{scheme}" for scheme in SCHEMES for kind in ("free", "wall"))]
    for speed in APPROACH_SPEEDS:
        tag = _approach_tag(speed)
        names += [*(f"{tag}_{scheme}" for scheme in APPROACHED), tag]
    return names


run = SeededExperiment(NAME, run_seed, CLAIMS, _parameters, _showcase, case_names).run


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``interact run borghesan [--quick] [--out DIR]``."""
    return experiment_main(NAME, run, argv, description=(__doc__ or NAME).splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
